#include "wvs/verification/sweep_writers.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "wvs/errors.hpp"
#include "wvs/io/names.hpp"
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

void create_folder(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
}

std::ofstream open_csv(const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw InvalidInput(file.string(), "a writable CSV file", "cannot open it");
  out.precision(10);
  return out;
}
}  // namespace

std::vector<std::filesystem::path> write_sweep_csv(const SweepResult& r, const std::filesystem::path& dir,
                                                   const std::string& replay_command) {
  create_folder(dir);
  const std::filesystem::path samples = dir / "sweep.csv", bins = dir / "sweep-by-amplitude.csv";
  std::ofstream out = open_csv(samples);
  out << "sample,law,amplitude,direction_angle,focal_scale,lambda,n,m,completed,positive,converged,min_eigenvalue,"
         "final_error,steps,failure,stop_reason,fewest_measured,point_left\n";
  for (const SweepSample& s : r.samples)
    for (std::size_t l = 0; l < r.laws.size(); ++l) {
      const SweepOutcome& o = s.outcomes[l];
      out << s.variant.index << ',' << law_name(r.laws[l]) << ',' << s.variant.amplitude << ','
          << s.variant.direction_rotation.norm() << ',' << s.variant.focal_scale << ',' << s.variant.lambda << ','
          << s.variant.n << ',' << s.variant.m << ',' << o.completed << ',' << o.positive << ',' << o.converged
          << ',' << o.min_eigenvalue << ',' << o.final_error << ',' << o.steps << ',' << failure_name(o.failure) << ",\""
          << quoted(o.stop_reason) << "\"," << o.fewest_measured << ',' << o.point_left << '\n';
    }
  std::ofstream table = open_csv(bins);
  table << "law,amplitude_min,amplitude_max,samples,positive,converged,stable,point_left\n";
  for (std::size_t l = 0; l < r.laws.size(); ++l)
    for (std::size_t b = 0; b < r.by_amplitude[l].size(); ++b) {
      const SweepFractions& f = r.by_amplitude[l][b];
      table << law_name(r.laws[l]) << ',' << r.bin_edges[b] << ',' << r.bin_edges[b + 1] << ',' << f.samples << ','
            << f.positive << ',' << f.converged << ',' << f.stable << ',' << f.point_left << '\n';
    }
  // Failure classes per law (SweepFailure), overall and per amplitude bin.
  const std::filesystem::path failures = dir / "sweep-failures.csv";
  std::ofstream classes = open_csv(failures);
  classes << "law";
  for (int c = 0; c < kSweepFailureCount; ++c) classes << ',' << failure_name(static_cast<SweepFailure>(c));
  classes << '\n';
  for (std::size_t l = 0; l < r.laws.size(); ++l) {
    classes << law_name(r.laws[l]);
    for (int c = 0; c < kSweepFailureCount; ++c) classes << ',' << r.failures[l][static_cast<std::size_t>(c)];
    classes << '\n';
  }
  // Every run that did not end stable, by law and class, with the command that replays it.
  const std::filesystem::path failed = dir / "sweep-failed-runs.csv";
  std::ofstream runs = open_csv(failed);
  runs << "law,failure,sample,amplitude,final_error,steps,stop_reason,replay\n";
  for (std::size_t l = 0; l < r.laws.size(); ++l)
    for (int c = 1; c < kSweepFailureCount; ++c)
      for (const SweepSample& s : r.samples) {
        const SweepOutcome& o = s.outcomes[l];
        if (static_cast<int>(o.failure) != c) continue;
        const std::string replay = (replay_command.empty() ? "" : replay_command + " ") + "--replay " +
                                   std::to_string(s.variant.index) + " --laws " + std::string(law_name(r.laws[l]));
        runs << law_name(r.laws[l]) << ',' << failure_name(o.failure) << ',' << s.variant.index << ','
             << s.variant.amplitude << ',' << o.final_error << ',' << o.steps << ",\"" << quoted(o.stop_reason) << "\",\""
             << quoted(replay) << "\"\n";
      }
  return {samples, bins, failures, failed};
}

std::filesystem::path write_sweep_plot(const SweepResult& r, const std::filesystem::path& dir) {
  Figure fig;
  fig.title = r.scenario + ": stable (positive and converged) fraction against the perturbation amplitude";
  fig.x_label = "perturbation amplitude (factor on the scenario's twist)";
  fig.y_label = "fraction of variants";
  fig.y_range = std::pair{-0.02, 1.02};
  // Up to twelve laws: a colour and dash type each, and the legend outside the curves.
  fig.commands.push_back("set key outside right top");
  fig.width_px = 1200;
  for (std::size_t l = 0; l < r.laws.size(); ++l) {
    Series s;
    s.label = std::string(law_name(r.laws[l]));
    s.style = line_style(l, "linespoints lw 2 pt " + std::to_string(4 + 2 * static_cast<int>(l % 6)));
    for (std::size_t b = 0; b < r.by_amplitude[l].size(); ++b) {
      s.x.push_back(0.5 * (r.bin_edges[b] + r.bin_edges[b + 1]));
      s.y.push_back(r.by_amplitude[l][b].stable);
    }
    fig.series.push_back(std::move(s));
  }
  return write_png(dir / "sweep-stability.png", fig);
}

std::vector<std::filesystem::path> write_replay_csv(const SweepReplay& replay, const std::filesystem::path& dir) {
  create_folder(dir);
  std::vector<std::filesystem::path> files;
  for (const LawReplay& law : replay.laws) {
    const std::filesystem::path file = dir / ("replay-" + std::string(law_name(law.kind)) + ".csv");
    std::ofstream out = open_csv(file);
    out << "t,measured,weighted,rank,controlled_dof,mode,invariant_blend,closed_loop_min_eigenvalue\n";
    for (const ReplayStep& step : law.steps)
      out << step.t << ',' << step.measured << ',' << step.weighted << ',' << step.rank << ',' << step.controlled_dof
          << ',' << name_of(kLawModeNames, step.mode) << ',' << step.invariant_blend << ','
          << step.closed_loop_min_eigenvalue << '\n';
    if (!out.flush()) throw InvalidInput(file.string(), "a CSV file that can be written", "a failed write");
    files.push_back(file);
  }
  return files;
}

std::vector<std::filesystem::path> write_replay_plots(const SweepReplay& replay, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const LawReplay& law : replay.laws) {
    const std::string name(law_name(law.kind));
    Figure fig;
    fig.title = replay.scenario.name + ", variant " + std::to_string(replay.variant.index) + ", " + name + ": " +
                std::string(failure_name(law.outcome.failure));
    fig.x_label = "t [s]";
    fig.y_label = "points, dof";
    fig.y_range = std::pair{-0.2, std::max(6.0, static_cast<double>(replay.scenario.object_points.cols())) + 0.5};
    fig.commands.push_back("set y2label 'closed-loop lambda_min, blend beta'");
    fig.commands.push_back("set y2tics");
    fig.commands.push_back("set ytics nomirror");
    // The legend at the right, outside the data and clear of the time axis's label.
    fig.commands.push_back("set key outside right top");
    fig.width_px = 1200;
    // A quantity undefined throughout (lambda_min of a continuous law, beta of a law that does
    // not blend) draws no curve: gnuplot refuses a series without a finite point.
    const auto series = [&](const std::string& label, const std::string& style, auto value) {
      Series s{label, {}, {}, style};
      bool defined = false;
      for (const ReplayStep& step : law.steps) {
        s.x.push_back(step.t);
        s.y.push_back(value(step));
        defined = defined || std::isfinite(s.y.back());
      }
      if (defined) fig.series.push_back(std::move(s));
    };
    series("measured points", line_style(0, "steps lw 2"), [](const ReplayStep& s) { return static_cast<double>(s.measured); });
    series("weighted points", line_style(1, "steps lw 2"), [](const ReplayStep& s) { return static_cast<double>(s.weighted); });
    series("rank of W L-hat", line_style(2, "steps lw 2"), [](const ReplayStep& s) { return static_cast<double>(s.rank); });
    series("controlled dof", line_style(3, "steps lw 2"), [](const ReplayStep& s) { return static_cast<double>(s.controlled_dof); });
    // Solid lines on the right axis (a dashed line on a noisy lambda_min reads as noise), with
    // ticks that tell 0.9999 from 1.
    fig.commands.push_back("set format y2 '%.4g'");
    series("closed-loop lambda_min (right)", "lines lw 1.5 lc rgb '#0072b2' axes x1y2",
           [](const ReplayStep& s) { return s.closed_loop_min_eigenvalue; });
    series("invariant blend beta (right)", "lines lw 1.5 lc rgb '#d55e00' axes x1y2",
           [](const ReplayStep& s) { return s.invariant_blend; });
    files.push_back(write_png(dir / ("replay-" + name + "-checks.png"), fig));
  }
  return files;
}

}  // namespace wvs
