#include "wvs/verification/sweep_writers.hpp"

#include <fstream>

#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"

namespace wvs {
namespace {
// A CSV field body: double quotes doubled.
std::string quoted(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out;
}
}  // namespace

std::vector<std::filesystem::path> write_sweep_csv(const SweepResult& r, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  const std::filesystem::path samples = dir / "sweep.csv", bins = dir / "sweep-by-amplitude.csv";
  std::ofstream out(samples);
  if (!out) throw InvalidInput(samples.string(), "a writable CSV file", "cannot open it");
  out.precision(10);
  out << "sample,law,amplitude,direction_angle,focal_scale,lambda,n,m,completed,positive,converged,min_eigenvalue,"
         "final_error,failure,stop_reason\n";
  for (const SweepSample& s : r.samples)
    for (std::size_t l = 0; l < r.laws.size(); ++l) {
      const SweepOutcome& o = s.outcomes[l];
      out << s.variant.index << ',' << law_name(r.laws[l]) << ',' << s.variant.amplitude << ','
          << s.variant.direction_rotation.norm() << ',' << s.variant.focal_scale << ',' << s.variant.lambda << ','
          << s.variant.n << ',' << s.variant.m << ',' << o.completed << ',' << o.positive << ',' << o.converged
          << ',' << o.min_eigenvalue << ',' << o.final_error << ',' << failure_name(o.failure) << ",\""
          << quoted(o.stop_reason) << "\"\n";
    }
  std::ofstream table(bins);
  if (!table) throw InvalidInput(bins.string(), "a writable CSV file", "cannot open it");
  table << "law,amplitude_min,amplitude_max,samples,positive,converged,stable\n";
  for (std::size_t l = 0; l < r.laws.size(); ++l)
    for (std::size_t b = 0; b < r.by_amplitude[l].size(); ++b) {
      const SweepFractions& f = r.by_amplitude[l][b];
      table << law_name(r.laws[l]) << ',' << r.bin_edges[b] << ',' << r.bin_edges[b + 1] << ',' << f.samples << ','
            << f.positive << ',' << f.converged << ',' << f.stable << '\n';
    }
  // Failure classes per law (SweepFailure), overall and per amplitude bin.
  const std::filesystem::path failures = dir / "sweep-failures.csv";
  std::ofstream classes(failures);
  if (!classes) throw InvalidInput(failures.string(), "a writable CSV file", "cannot open it");
  classes << "law";
  for (int c = 0; c < kSweepFailureCount; ++c) classes << ',' << failure_name(static_cast<SweepFailure>(c));
  classes << '\n';
  for (std::size_t l = 0; l < r.laws.size(); ++l) {
    classes << law_name(r.laws[l]);
    for (int c = 0; c < kSweepFailureCount; ++c) classes << ',' << r.failures[l][static_cast<std::size_t>(c)];
    classes << '\n';
  }
  return {samples, bins, failures};
}

std::filesystem::path write_sweep_plot(const SweepResult& r, const std::filesystem::path& dir) {
  Figure fig;
  fig.title = r.scenario + ": stable (positive and converged) fraction against the perturbation amplitude";
  fig.x_label = "perturbation amplitude (factor on the scenario's twist)";
  fig.y_label = "fraction of variants";
  fig.y_range = std::pair{-0.02, 1.02};
  fig.commands.push_back("set key bottom left");
  for (std::size_t l = 0; l < r.laws.size(); ++l) {
    Series s;
    s.label = std::string(law_name(r.laws[l]));
    s.style = "linespoints lw 2 pt 7";
    for (std::size_t b = 0; b < r.by_amplitude[l].size(); ++b) {
      s.x.push_back(0.5 * (r.bin_edges[b] + r.bin_edges[b + 1]));
      s.y.push_back(r.by_amplitude[l][b].stable);
    }
    fig.series.push_back(std::move(s));
  }
  return write_png(dir / "sweep-stability.png", fig);
}

}  // namespace wvs
