// wvs tune --objective basin --scenario S [--samples N] [--seed K] [--tune-lambda] [--alpha A --beta B]
#include "tune_basin.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "default_scenario.hpp"
#include "output_folder.hpp"
#include "progress_line.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/parallel/runs.hpp"
#include "wvs/tuning/basin_tuning.hpp"

namespace wvs::detail {
namespace {

namespace fs = std::filesystem;

std::string percent(double f) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << 100.0 * f << " %";
  return os.str();
}

fs::path write_evaluations_csv(const BasinTuningResult& r, const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  const fs::path file = dir / "basin-evaluations.csv";
  std::ofstream out(file);
  if (!out) throw InvalidInput(file.string(), "a writable CSV file", "cannot open it");
  out.precision(17);
  out << "evaluation,label,n,m,lambda,stable_fraction,continuity_ratio,continuous,satisfies_eq2,feasible,objective\n";
  auto row = [&](const BasinEvaluation& e) {
    out << e.index << ',' << e.label << ',' << e.n << ',' << e.m << ',' << e.lambda << ',' << e.stable_fraction << ','
        << e.continuity_ratio << ',' << e.continuous << ','
        << (e.satisfies_eq2 ? (*e.satisfies_eq2 ? "1" : "0") : "") << ',' << e.feasible << ',' << e.objective << '\n';
  };
  for (const BasinEvaluation& e : r.evaluations) row(e);
  for (const BasinEvaluation& e : r.references) row(e);
  out.close();
  if (!out) throw InvalidInput(file.string(), "a CSV file that can be written", "a write error");
  return file;
}

// The evaluations over (n, m): feasible ones by stable fraction, in bands of 2.5 to 25 points that
// span the fractions found (at most seven, red to green, so that the few points that separate
// candidates show), infeasible ones as crosses, the answer and the references on top.
// " (lambda = 2.5)" when lambda is tuned (the point's lambda is then part of what it shows).
std::string lambda_text(const BasinEvaluation& e, bool tune_lambda) {
  if (!tune_lambda) return "";
  std::ostringstream os;
  os << std::setprecision(3) << " (lambda = " << e.lambda << " 1/s)";
  return os.str();
}

fs::path write_basin_plot(const BasinTuningResult& r, double min_order, double max_order, bool tune_lambda,
                          const fs::path& dir) {
  Figure f;
  f.x_range = {{min_order, max_order}};  // the box searched
  f.y_range = {{min_order, max_order}};
  f.title = "Basin tuning of " + std::string(law_name(r.law)) + " on " + r.scenario +
            ": stable fraction over (n, m)" + (tune_lambda ? ", lambda tuned" : "");
  f.x_label = "n";
  f.y_label = "m";
  double lo = 1.0, hi = 0.0;
  for (const BasinEvaluation& e : r.evaluations) {
    if (!e.feasible) continue;
    lo = std::min(lo, e.stable_fraction);
    hi = std::max(hi, e.stable_fraction);
  }
  constexpr int kMaxBands = 7;
  const double step = [&] {
    for (double w : {0.025, 0.05, 0.1, 0.25})
      if (std::floor(hi / w) - std::floor(lo / w) + 1 <= kMaxBands) return w;
    return 0.25;
  }();
  const int first = hi >= lo ? static_cast<int>(std::floor(lo / step + 1e-9)) : 0;
  const int bands_used = hi >= lo ? static_cast<int>(std::floor(hi / step + 1e-9)) - first + 1 : 1;
  const char* colours[kMaxBands] = {"#d62728", "#ff7f0e", "#e0b000", "#bcbd22", "#8cc63f", "#2ca02c", "#006d2c"};
  std::vector<Series> bands(static_cast<std::size_t>(bands_used));
  for (int b = 0; b < bands_used; ++b) {
    const int colour = bands_used == 1 ? kMaxBands - 1 : b * (kMaxBands - 1) / (bands_used - 1);
    // A fraction is at most 100 %: the top band of a sweep where every variant was stable is 100 % alone.
    const double low = (first + b) * step, high = std::min(1.0, (first + b + 1) * step);
    bands[b] = {low >= 1.0 ? percent(1.0) : percent(low) + " to " + (high >= 1.0 ? percent(1.0) : "below " + percent(high)),
                {}, {}, std::string("points pt 7 ps 1.3 lc rgb '") + colours[colour] + "'"};
  }
  Series infeasible{"infeasible (continuity or Eq. (2))", {}, {}, "points pt 2 ps 1.2 lc rgb 'gray40'"};
  for (const BasinEvaluation& e : r.evaluations) {
    if (!e.feasible) {
      infeasible.x.push_back(e.n);
      infeasible.y.push_back(e.m);
      continue;
    }
    const int b = std::clamp(static_cast<int>(std::floor(e.stable_fraction / step + 1e-9)) - first, 0, bands_used - 1);
    bands[b].x.push_back(e.n);
    bands[b].y.push_back(e.m);
  }
  for (const Series& s : bands)
    if (!s.x.empty()) f.series.push_back(s);
  if (!infeasible.x.empty()) f.series.push_back(infeasible);
  // One marker and colour per reference (open circle, square, triangle, diamond).
  constexpr const char* kReferenceMarkers[] = {"pt 6 ps 2.5 lw 2 lc rgb '#0072b2'", "pt 4 ps 2.5 lw 2 lc rgb '#cc79a7'",
                                               "pt 8 ps 2.5 lw 2 lc rgb '#e69f00'", "pt 12 ps 2.5 lw 2 lc rgb '#56b4e9'"};
  for (std::size_t k = 0; k < r.references.size(); ++k) {
    const BasinEvaluation& e = r.references[k];
    f.series.push_back({e.label + ": " + percent(e.stable_fraction) + lambda_text(e, tune_lambda) +
                            (e.feasible ? "" : " (infeasible)"),
                        {e.n},
                        {e.m},
                        std::string("points ") + kReferenceMarkers[k % std::size(kReferenceMarkers)]});
  }
  if (r.usable)
    f.series.push_back({"tuned: " + percent(r.best.stable_fraction) + lambda_text(r.best, tune_lambda), {r.best.n}, {r.best.m},
                        "points pt 3 ps 3 lw 2 lc rgb '#000000'"});
  f.commands.push_back("set key outside right top");
  f.width_px = 1100;
  f.height_px = 700;
  return write_png(dir / "basin.png", f);
}

nlohmann::json to_json(const BasinEvaluation& e) {
  nlohmann::json j{{"n", e.n},
                   {"m", e.m},
                   {"lambda", e.lambda},
                   {"stable_fraction", e.stable_fraction},
                   {"continuity_ratio", e.continuity_ratio},
                   {"continuous", e.continuous},
                   {"feasible", e.feasible},
                   {"objective", e.objective}};
  if (e.satisfies_eq2) j["satisfies_eq2"] = *e.satisfies_eq2;
  if (!e.label.empty()) j["label"] = e.label;
  return j;
}

}  // namespace

std::pair<double, double> parse_pair(const std::string& option, const std::string& value, const char* shape) {
  const auto number = [&](std::string_view part) {
    double x = 0.0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), x);
    if (ec != std::errc() || end != part.data() + part.size() || !std::isfinite(x))
      throw InvalidInput(option, std::string(shape) + " (two finite numbers)", "'" + value + "'");
    return x;
  };
  const auto comma = value.find(',');
  if (comma == std::string::npos) throw InvalidInput(option, shape, "'" + value + "'");
  const std::string_view text(value);
  return {number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

int run_tune_basin(const BasinArguments& args) {
  const fs::path file = args.scenario.empty() ? default_scenario("--scenario") : fs::path(args.scenario);
  const Scenario scenario = load_scenario(file);
  scenario.validate();
  BasinTuningOptions options;
  const auto law = parse_law_name(args.law);
  if (!law) {
    std::string weighted;
    for (LawKind kind : kAllLawVariants)
      if (is_weighted(kind)) weighted += (weighted.empty() ? "" : ", ") + std::string(law_name(kind));
    throw InvalidInput("--law", "a weighted law among " + weighted, "'" + args.law + "'");
  }
  options.law = *law;
  options.sweep.samples = args.samples;
  options.sweep.seed = args.seed;
  options.sweep.threads = args.threads;
  options.sweep.max_amplitude = args.max_amplitude;
  options.tune_lambda = args.tune_lambda;
  if (args.tune_lambda) options.sweep.gain_spread = 1.0;  // lambda is a decision variable, not drawn
  options.min_order = args.min_order;
  options.max_order = args.max_order;
  options.max_evaluations = args.evaluations;
  options.holdout_seed = args.holdout_seed;
  if (args.alpha.has_value() != args.beta.has_value())
    throw InvalidInput(args.alpha ? "--beta" : "--alpha", "both --alpha and --beta, or neither", "one of them");
  if (args.alpha) {
    TuningProblem problem;
    problem.alpha = *args.alpha;
    problem.beta = *args.beta;
    std::tie(problem.x_min, problem.x_max) = parse_pair("--range", args.range, "X_MIN,X_MAX");
    options.eq2 = problem;
  }
  ProgressCount progress("wvs tune --objective basin", "evaluations (at most)");
  if (!args.quiet)
    options.progress = [&progress](int done, int total) {
      if (Processes::is_root()) progress.update(done, total);
    };
  options.validate();
  const OutputFolder folder(args.out.empty() ? fs::path("wvs-output") / ("tune-basin-" + scenario.name) : fs::path(args.out),
                            args.force, Processes::is_root());
  const fs::path& out = folder.path();
  const BasinTuningResult r = tune_basin(scenario, options);
  if (!args.quiet && Processes::is_root()) progress.finish();
  if (!Processes::is_root()) return r.usable ? 0 : 1;
  const fs::path csv = write_evaluations_csv(r, out);
  std::optional<fs::path> png;
  if (!args.no_plots) png = write_basin_plot(r, args.min_order, args.max_order, args.tune_lambda, out);

  if (args.json) {
    nlohmann::json j{{"scenario", r.scenario},
                     {"law", std::string(law_name(r.law))},
                     {"samples", args.samples},
                     {"seed", args.seed},
                     {"method", r.method},
                     {"status", r.status},
                     {"usable", r.usable},
                     {"message", r.message},
                     {"evaluations", r.evaluations.size()},
                     {"csv", csv.string()}};
    if (r.usable) j["best"] = to_json(r.best);
    for (const BasinEvaluation& e : r.references) j["references"].push_back(to_json(e));
    if (!r.holdout.empty()) {
      j["holdout"] = {{"seed", r.holdout_seed}, {"comparisons", nlohmann::json::array()}};
      for (const HoldoutComparison& c : r.holdout)
        j["holdout"]["comparisons"].push_back({{"reference", c.reference},
                                                {"answer_stable_fraction", c.answer_stable_fraction},
                                                {"reference_stable_fraction", c.reference_stable_fraction},
                                                {"gained", c.gained},
                                                {"lost", c.lost},
                                                {"p_value", c.p_value}});
    }
    if (png) j["plot"] = png->string();
    std::cout << j.dump(2) << '\n';
    return r.usable ? 0 : 1;
  }
  std::cout << "wvs tune --objective basin: " << law_name(r.law) << " on " << r.scenario << ", " << args.samples
            << " variants (seed " << args.seed << ", the same for every candidate), " << r.evaluations.size()
            << " evaluations (" << r.method << ", " << r.status << ")\n";
  std::cout << std::setprecision(4);
  auto line = [](const std::string& name, const BasinEvaluation& e) {
    std::cout << std::left << std::setw(28) << name << std::right << " n = " << std::setw(6) << e.n
              << "  m = " << std::setw(6) << e.m << "  lambda = " << std::setw(6) << e.lambda
              << "  stable " << std::setw(8) << percent(e.stable_fraction) << "  dt:dt/10 " << std::setw(6)
              << e.continuity_ratio << (e.satisfies_eq2 ? (*e.satisfies_eq2 ? "  Eq. (2) ok" : "  Eq. (2) MISSED") : "")
              << (e.feasible ? "" : "  INFEASIBLE") << '\n';
  };
  if (r.usable) {
    line(r.best.label.empty() ? "tuned" : "tuned = " + r.best.label, r.best);
  } else {
    std::cout << "tuned: none (" << r.message << ")\n";
  }
  for (const BasinEvaluation& e : r.references) line(e.label, e);
  if (!r.holdout.empty()) {
    std::cout << "held out (seed " << r.holdout_seed << ", " << args.samples
              << " variants no choice saw): the answer against each reference, variant by variant\n";
    for (const HoldoutComparison& c : r.holdout)
      std::cout << "  vs " << std::left << std::setw(24) << c.reference << std::right << " stable "
                << std::setw(8) << percent(c.answer_stable_fraction) << " against " << std::setw(8)
                << percent(c.reference_stable_fraction) << "  gained " << std::setw(4) << c.gained << "  lost "
                << std::setw(4) << c.lost << "  sign test p = " << std::setprecision(3) << c.p_value
                << std::setprecision(4) << '\n';
  }
  std::cout << "csv: " << csv.string() << '\n';
  if (png) std::cout << "plot: " << png->string() << '\n';
  std::cout << folder.summary() << '\n';
  return r.usable ? 0 : 1;
}

}  // namespace wvs::detail
