// wvs tune: n, m of the bell weight of Section III-A from alpha, beta and the image interval, so
// that Eq. (2) holds (see wvs/tuning/tuning.hpp), with a check of a given pair, JSON and plots.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "command.hpp"
#include "output_folder.hpp"
#include "tune_basin.hpp"
#include "wvs/check.hpp"
#include "wvs/parallel/runs.hpp"
#include "wvs/io/plot.hpp"
#include "wvs/tuning/tuning.hpp"
#include "wvs/weight.hpp"

namespace {

using wvs::Eq2Check;
using wvs::OptimizedPair;
using wvs::TuningResult;

using wvs::detail::parse_pair;

nlohmann::json to_json(const Eq2Check& c) {
  return {{"n", c.n},
          {"m", c.m},
          {"satisfies", c.satisfies},
          {"satisfies_eq2", c.satisfies_eq2},
          {"satisfies_eq3", c.satisfies_eq3},
          {"x_beta", c.x_beta},
          {"x_half_beta", c.x_half_beta},
          {"required_at_beta", c.required_at_beta},
          {"required_at_half_beta", c.required_at_half_beta},
          {"gamma_at_beta", c.gamma_at_beta},
          {"gamma_at_half_beta", c.gamma_at_half_beta},
          {"margin_beta", c.margin_beta},
          {"margin_half_beta", c.margin_half_beta},
          {"eq3",
           {{"x_beta_mirror", c.x_beta_mirror},
            {"x_half_beta_mirror", c.x_half_beta_mirror},
            {"gamma_at_beta_mirror", c.gamma_at_beta_mirror},
            {"gamma_at_half_beta_mirror", c.gamma_at_half_beta_mirror},
            {"margin_beta_mirror", c.margin_beta_mirror},
            {"margin_half_beta_mirror", c.margin_half_beta_mirror}}}};
}

nlohmann::json to_json(const OptimizedPair& o, const char* objective) {
  return {{"n", o.n},
          {"m", o.m},
          {"objective", o.objective},
          {"objective_name", objective},
          {"method", o.method},
          {"status", o.status},
          {"nlopt_result", o.nlopt_result},
          {"evaluations", o.evaluations},
          {"feasible_points", o.feasible_points},
          {"usable", o.usable},
          {"message", o.message}};
}

std::string verdict(double margin) { return margin >= 0.0 ? "yes" : "NO"; }

void print_check(std::ostream& os, const char* name, const Eq2Check& c) {
  os << std::setprecision(6);
  os << name << " n = " << c.n << ", m = " << c.m << ": " << (c.satisfies ? "satisfies" : "does NOT satisfy")
     << " Eq. (2)/(3)\n";
  os << "  Eq. (2)  gamma(" << c.x_beta << ") = " << c.gamma_at_beta << " >= " << c.required_at_beta << " ? "
     << verdict(c.margin_beta) << "  (margin " << c.margin_beta << ")\n";
  os << "           gamma(" << c.x_half_beta << ") = " << c.gamma_at_half_beta << " <= " << c.required_at_half_beta
     << " ? " << verdict(c.margin_half_beta) << "  (margin " << c.margin_half_beta << ")\n";
  os << "  Eq. (3)  gamma(" << c.x_beta_mirror << ") = " << c.gamma_at_beta_mirror << " >= " << c.required_at_beta
     << " ? " << verdict(c.margin_beta_mirror) << "  (margin " << c.margin_beta_mirror << ")\n";
  os << "           gamma(" << c.x_half_beta_mirror << ") = " << c.gamma_at_half_beta_mirror
     << " <= " << c.required_at_half_beta << " ? " << verdict(c.margin_half_beta_mirror) << "  (margin "
     << c.margin_half_beta_mirror << ")\n";
}

// What --objective accepts: the objectives of Eq. (2) (wvs::TuningObjective, by their names) and
// basin (closed-loop sweeps, tune_basin.hpp); std::nullopt stands for basin.
constexpr std::pair<const char*, std::optional<wvs::TuningObjective>> kObjectives[] = {
    {"gentlest_transition", wvs::TuningObjective::gentlest_transition},
    {"widest_flat_top", wvs::TuningObjective::widest_flat_top},
    {"basin", std::nullopt}};

/// The objective named `name`: the outer optional is empty for an unknown name.
std::optional<std::optional<wvs::TuningObjective>> parse_objective(const std::string& name) {
  for (const auto& [text, objective] : kObjectives)
    if (name == text) return objective;
  return std::nullopt;
}

std::string objective_names() {
  std::string list;
  for (const auto& entry : kObjectives) list += (list.empty() ? "" : ", ") + std::string(entry.first);
  return list;
}

/// Short number for titles: 0.1, 500, 2.646.
std::string num(double x) { return wvs::detail::format_number(x, 4); }

std::string pair_label(const char* name, double n, double m) {
  std::ostringstream os;
  os << std::setprecision(4) << name << " n = " << n << ", m = " << m;
  return os.str();
}

wvs::Series bell_series(const TuningResult& r, const std::string& label, double n, double m,
                                  const char* style) {
  const auto& p = r.problem;
  wvs::Series s{label, {}, {}, style};
  constexpr int kSamples = 1001;
  for (int k = 0; k < kSamples; ++k) {
    const double x = p.x_min + p.length() * k / (kSamples - 1.0);
    s.x.push_back(x);
    s.y.push_back(wvs::bell_value(x, p.x_min, p.x_max, wvs::BellShape{n, m}));
  }
  return s;
}

std::vector<std::filesystem::path> write_plots(const TuningResult& r, const Eq2Check& checked,
                                               const std::filesystem::path& dir) {
  const auto& p = r.problem;
  std::vector<std::filesystem::path> written;

  // gamma(x) with the marks of Eq. (2) and Eq. (3).
  wvs::Figure gamma;
  gamma.title = "Bell weight gamma(x) of Sec. III-A against Eq. (2)/(3): alpha = " + num(p.alpha) +
                ", beta = " + num(p.beta) + ", range [" + num(p.x_min) + ", " + num(p.x_max) + "] px";
  gamma.x_label = "x [px]";
  gamma.y_label = "gamma";
  gamma.x_range = {{p.x_min, p.x_max}};
  gamma.y_range = {{-0.02, 1.05}};
  if (r.exact.usable) {
    gamma.series.push_back(bell_series(r, pair_label("exact", r.exact.n, r.exact.m), r.exact.n, r.exact.m,
                                       "lines lw 2 lc rgb '#1f77b4'"));
  }
  gamma.series.push_back(bell_series(r, pair_label("optimized", r.optimized.n, r.optimized.m), r.optimized.n,
                                     r.optimized.m, "lines lw 2 dt 2 lc rgb '#d62728'"));
  if (r.options.integer) {
    gamma.series.push_back(bell_series(r, pair_label("continuous optimum", r.continuous.n, r.continuous.m),
                                       r.continuous.n, r.continuous.m, "lines lw 1 lc rgb '#ff7f0e'"));
  }
  gamma.series.push_back(bell_series(r, pair_label(checked.satisfies ? "check (passes)" : "check (fails)",
                                                   checked.n, checked.m),
                                     checked.n, checked.m, "lines lw 2 dt 4 lc rgb '#2ca02c'"));
  gamma.vertical_lines = {{p.x_half_beta(), "beta/2"}, {p.x_beta(), "beta"}, {p.x_beta_mirror(), "beta"},
                          {p.x_half_beta_mirror(), "beta/2"}};
  gamma.horizontal_lines = {{1.0 - p.alpha, "1 - alpha"}, {p.alpha, "alpha"}};
  gamma.commands.push_back("set key center center");
  written.push_back(wvs::write_png(dir / "gamma.png", gamma));

  // The feasible (n, m) region of Eq. (2) within the box, with the pairs on it.
  wvs::Figure region;
  region.title = "Pairs (n, m) that satisfy Eq. (2): alpha = " + num(p.alpha) + ", beta = " + num(p.beta) +
                 ", range [" + num(p.x_min) + ", " + num(p.x_max) + "] px";
  region.x_label = "n (numerator degree 2n)";
  region.y_label = "m (denominator degree 2m)";
  // Zoom on the pairs of interest (the wedge is thin and long), within the box of the options.
  double extent = 2.0 * std::max({r.optimized.n, r.optimized.m, checked.n, checked.m});
  if (r.exact.usable) extent = std::max(extent, 2.0 * std::max(r.exact.n, r.exact.m));
  extent = std::min(std::max(extent, 8.0), r.options.max_order);
  region.x_range = {{0.0, extent}};
  region.y_range = {{0.0, extent}};
  wvs::Series area{"feasible", {}, {}, "filledcurves closed fs transparent solid 0.3 lc rgb '#2ca02c'"};
  for (const auto& [n, m] : wvs::feasible_polygon(p, std::min(r.options.min_order, extent), extent)) {
    area.x.push_back(n);
    area.y.push_back(m);
  }
  if (!area.x.empty()) {
    area.x.push_back(area.x.front());
    area.y.push_back(area.y.front());
    region.series.push_back(area);
  }
  region.series.push_back({"n = m (scale invariant)", {0.0, extent}, {0.0, extent},
                           "lines lw 1 dt 3 lc rgb 'gray50'"});
  wvs::Series lattice{"integer pairs that pass", {}, {}, "points pt 7 ps 0.6 lc rgb '#2ca02c'"};
  for (int n = 1; n <= static_cast<int>(extent); ++n) {
    for (int m = 1; m <= static_cast<int>(extent); ++m) {
      if (wvs::check(p, n, m).satisfies) {
        lattice.x.push_back(n);
        lattice.y.push_back(m);
      }
    }
  }
  if (!lattice.x.empty()) region.series.push_back(lattice);
  if (r.exact.usable) {
    region.series.push_back({pair_label("exact", r.exact.n, r.exact.m), {r.exact.n}, {r.exact.m},
                             "points pt 8 ps 3 lw 2 lc rgb '#1f77b4'"});
  }
  region.series.push_back({pair_label("optimized", r.optimized.n, r.optimized.m), {r.optimized.n},
                           {r.optimized.m}, "points pt 5 ps 1.6 lc rgb '#d62728'"});
  region.series.push_back({pair_label("check", checked.n, checked.m), {checked.n}, {checked.m},
                           "points pt 3 ps 2 lw 2 lc rgb '#000000'"});
  region.commands.push_back("set key top left opaque");
  written.push_back(wvs::write_png(dir / "region.png", region));
  return written;
}

void print_summary(std::ostream& os, const TuningResult& r, const Eq2Check& checked) {
  const auto& p = r.problem;
  const char* objective = wvs::to_string(r.options.objective);
  os << std::setprecision(6);
  os << "wvs tune: alpha = " << p.alpha << ", beta = " << p.beta << ", range [" << p.x_min << ", " << p.x_max
     << "] px\n";
  os << "Eq. (2): gamma(" << p.x_beta() << ") >= " << 1.0 - p.alpha << " and gamma(" << p.x_half_beta()
     << ") <= " << p.alpha << "; Eq. (3) mirrors them at " << p.x_beta_mirror() << " and "
     << p.x_half_beta_mirror() << "\n";
  if (r.exact.usable) {
    os << "exact pair (both with equality):  n = " << r.exact.n << ", m = " << r.exact.m << "   (" << objective
       << " = " << r.exact_objective << ")\n";
  } else {
    os << "exact pair: none (" << r.exact.message << ")\n";
  }
  const auto print_opt = [&](const char* name, const OptimizedPair& o) {
    os << name << " n = " << o.n << ", m = " << o.m << "   (" << objective << " = " << o.objective << "; "
       << o.method << ", " << o.status << ", " << o.evaluations << " evaluations; "
       << (o.usable ? "usable" : "NOT usable") << ": " << o.message << ")\n";
  };
  print_opt(r.options.integer ? "optimized (integer):            " : "optimized:                      ",
            r.optimized);
  if (r.options.integer) print_opt("continuous optimum:             ", r.continuous);
  os << "  objective " << objective
     << (r.options.objective == wvs::TuningObjective::gentlest_transition
             ? ": max |d gamma/dx| [1/px], smaller is better\n"
             : ": width [px] of the band where gamma >= 1 - alpha, larger is better\n");
  if (r.equal_orders.exists) {
    os << "n = m = k satisfies Eq. (2) for k in [" << r.equal_orders.lo << ", " << r.equal_orders.hi
       << "] (any pixel range: n = m is scale invariant)\n";
  } else {
    os << "no n = m pair satisfies Eq. (2)\n";
  }
  print_check(os, "check", checked);
}

}  // namespace

namespace {

const wvs::detail::Registration kTuneRegistration{
    "tune",
    "choose n, m of the bell weight (Sec. III-A) so that Eq. (2) holds; --objective basin: the n, m (and lambda) "
    "that keep a scenario's sweep stable",
    [](CLI::App& app) {
      struct Args {
        double alpha = 0.1;
        double beta = 0.2;
        std::string range = "0,500";
        bool integer = false;
        std::string check = "3,3";
        std::string objective = "gentlest_transition";
        double min_order = wvs::TuningOptions{}.min_order;
        double max_order = wvs::TuningOptions{}.max_order;
        bool json = false;
        bool no_plots = false;
        bool force = false;
        std::string out;
      };
      auto args = std::make_shared<Args>();
      auto basin = std::make_shared<wvs::detail::BasinArguments>();
      app.add_option("--alpha", args->alpha, "weight lost at x_beta, left at x_half_beta, in (0, 0.5)")
          ->capture_default_str();
      app.add_option("--beta", args->beta, "distance of x_beta from the border, fraction of the range, (0, 0.5)")
          ->capture_default_str();
      app.add_option("--range", args->range, "image interval X_MIN,X_MAX in pixels")->capture_default_str();
      app.add_flag("--integer", args->integer, "integer n, m (enumerates the integer lattice of the box)");
      app.add_option("--check", args->check, "evaluate Eq. (2)/(3) at N,M (default: the paper's 3,3)")
          ->capture_default_str();
      app.add_option("--objective", args->objective,
                     "one of " + objective_names() +
                         " (default gentlest_transition; basin runs closed-loop sweeps of --scenario)")
          ->capture_default_str();
      app.add_option("--scenario", basin->scenario, "basin: scenario file (default scenarios/paper-zoom.yaml)");
      app.add_option("--law", basin->law, "basin: the weighted law to tune (weighted-ibvs or weighted-invariant)")
          ->capture_default_str();
      app.add_option("--samples", basin->samples, "basin: variants of the sweep, the same for every candidate")
          ->capture_default_str();
      app.add_option("--seed", basin->seed, "basin: seed of the variants")->capture_default_str();
      app.add_option("--holdout-seed", basin->holdout_seed,
                     "basin: compare the answer with the references again on variants of this seed (paired sign test)");
      app.add_option("--threads", basin->threads, "basin: threads per process (0: all cores)")->capture_default_str();
      app.add_option("--evaluations", basin->evaluations, "basin: NLopt evaluations (each one sweep)")
          ->capture_default_str();
      app.add_option("--max-amplitude", basin->max_amplitude, "basin: largest factor on the perturbation twists")
          ->capture_default_str();
      app.add_flag("--tune-lambda", basin->tune_lambda, "basin: tune lambda too, in [0.25, 4] x the scenario's");
      app.add_flag("--quiet", basin->quiet, "basin: no progress line");
      app.add_option("--min-order", args->min_order, "lower bound of n and m")->capture_default_str();
      app.add_option("--max-order", args->max_order, "upper bound of n and m")->capture_default_str();
      app.add_flag("--json", args->json, "print the result as JSON on stdout");
      app.add_flag("--no-plots", args->no_plots, "do not write the PNG plots");
      app.add_option("--out", args->out,
                     "output folder, relative to the current folder: gamma.png and region.png (default "
                     "wvs-output/tune); with --objective basin, basin-evaluations.csv and basin.png (default "
                     "wvs-output/tune-basin-<scenario>)");
      wvs::detail::add_force_flag(app, args->force);
      return [args, basin, &app]() {
        // One table for what --objective accepts and what its error lists.
        if (!parse_objective(args->objective))
          throw wvs::InvalidInput("--objective", "one of " + objective_names(), "'" + args->objective + "'");
        if (args->objective == "basin") {
          // Eq. (2) constrains the basin only when alpha and beta are given.
          if (app.count("--alpha") > 0) basin->alpha = args->alpha;
          if (app.count("--beta") > 0) basin->beta = args->beta;
          basin->range = args->range;
          if (app.count("--min-order") > 0) basin->min_order = args->min_order;
          if (app.count("--max-order") > 0) basin->max_order = args->max_order;
          if (app.count("--out") > 0) basin->out = args->out;
          basin->json = args->json;
          basin->no_plots = args->no_plots;
          basin->force = args->force;
          return wvs::detail::run_tune_basin(*basin);
        }
        // Eq. (2) alone is not spread over processes: rank 0 answers.
        if (!wvs::Processes::is_root()) return 0;
        wvs::TuningProblem problem;
        problem.alpha = args->alpha;
        problem.beta = args->beta;
        std::tie(problem.x_min, problem.x_max) = parse_pair("--range", args->range, "X_MIN,X_MAX");
        problem.validate();
        const auto [check_n, check_m] = parse_pair("--check", args->check, "N,M");
        wvs::TuningOptions options;
        options.integer = args->integer;
        options.objective = parse_objective(args->objective)->value();  // not basin: checked above
        options.min_order = args->min_order;
        options.max_order = args->max_order;
        const TuningResult result = wvs::tune(problem, options);
        const Eq2Check checked = wvs::check(problem, check_n, check_m);

        std::vector<std::filesystem::path> plots;
        std::optional<wvs::detail::OutputFolder> folder;
        if (!args->no_plots) {
          folder.emplace(args->out.empty() ? std::filesystem::path("wvs-output") / "tune" : std::filesystem::path(args->out),
                         args->force, true);
          plots = write_plots(result, checked, folder->path());
        }

        if (args->json) {
          const char* objective = wvs::to_string(options.objective);
          nlohmann::json j;
          j["problem"] = {{"alpha", problem.alpha},
                          {"beta", problem.beta},
                          {"x_min", problem.x_min},
                          {"x_max", problem.x_max}};
          j["exact"] = {{"n", result.exact.n},
                        {"m", result.exact.m},
                        {"usable", result.exact.usable},
                        {"objective", result.exact_objective},
                        {"message", result.exact.message}};
          if (result.exact.usable) j["exact"]["check"] = to_json(result.exact_check);
          j["optimized"] = to_json(result.optimized, objective);
          j["optimized"]["integer"] = options.integer;
          j["continuous"] = to_json(result.continuous, objective);
          j["equal_orders"] = {{"exists", result.equal_orders.exists},
                               {"lo", result.equal_orders.lo},
                               {"hi", std::isfinite(result.equal_orders.hi) ? nlohmann::json(result.equal_orders.hi)
                                                                            : nlohmann::json("inf")}};
          j["check"] = to_json(checked);
          j["plots"] = nlohmann::json::array();
          for (const auto& path : plots) j["plots"].push_back(path.string());
          std::cout << j.dump(2) << '\n';
        } else {
          print_summary(std::cout, result, checked);
          for (const auto& path : plots) std::cout << "plot: " << path.string() << '\n';
          if (folder) std::cout << folder->summary() << '\n';
        }
        return 0;
      };
    },
    // --objective basin spreads its sweeps over the processes of mpirun.
    wvs::detail::RunsOn::kAllProcesses};

}  // namespace
