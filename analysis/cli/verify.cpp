// wvs verify [SCENARIO] [--min-eigenvalue X] [--max-wdot-ratio R] [--json] [--out DIR]: checks the
// positivity condition of Section III-B and the W-dot ~ 0 assumption of Eq. (9) along the
// simulated trajectory of every law of a scenario, and compares Eq. (9) with the exact Eq. (8).
// Exit code 0 if every law passes, 1 if one fails, 2 on bad input.
//
// wvs verify --sweep [SCENARIO] [--samples N] [--seed S] [--threads K]: perturbed variants of the
// scenario over all cores; the fraction of them that stays positive and converges, per law and
// against the perturbation amplitude (table on stdout, CSV and PNG in the output folder).
//
// wvs verify --sweep ... --replay K [--laws X]: variant K of that sweep run again alone, as the
// sweep ran it, with the files of `wvs simulate` (CSV, metrics.json, plots, report.md) and the
// sweep's per-step checks (replay-<law>.csv, replay-<law>-checks.png).
//
// wvs verify --margins [SCENARIO] [--json]: per law, the largest lambda (at the scenario's
// latency) and the largest latency in frames (at its lambda) for which the loop still converges,
// by bisection on closed-loop runs over all cores, and a lambda x latency map (PNG per law).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "command.hpp"
#include "law_list.hpp"
#include "output_folder.hpp"
#include "default_scenario.hpp"
#include "progress_line.hpp"
#include "wvs/check.hpp"
#include "wvs/io/report.hpp"
#include "wvs/parallel/runs.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/verification/verification.hpp"
#include "wvs/errors.hpp"

namespace {

namespace fs = std::filesystem;
using namespace wvs;

struct VerifyArguments {
  std::string file;
  std::string out;
  double min_eigenvalue = 0.0;
  double max_wdot_ratio = 0.1;
  bool json = false;
  bool no_plots = false;
  bool no_exact = false;
  bool quiet = false;
  bool force = false;
  bool sweep = false;
  int samples = 100;
  unsigned seed = 1;
  int threads = 0;
  double max_amplitude = 3.0;
  int bins = 6;
  long max_steps = wvs::kDefaultMaxSteps;
  bool margins = false;
  double lambda_resolution = 0.02;
  std::string laws;   ///< --laws a,b: instead of the scenario's
  std::string fixed;  ///< --fixed shape,gain,...: sweep quantities not drawn
  bool replay_given = false;  ///< --replay K was on the command line
  int replay = -1;            ///< --replay K: the sample of the sweep to run again
};

// --fixed: a comma-separated subset of the quantities a sweep draws, by the names of this table
// (which the error lists too).
constexpr std::pair<const char*, bool SweepOptions::*> kFixable[] = {{"amplitude", &SweepOptions::draw_amplitude},
                                                                     {"direction", &SweepOptions::draw_direction},
                                                                     {"zoom", &SweepOptions::draw_zoom},
                                                                     {"gain", &SweepOptions::draw_gain},
                                                                     {"shape", &SweepOptions::draw_shape}};

void apply_fixed(const std::string& list, SweepOptions& options) {
  std::stringstream in(list);
  std::string word;
  while (std::getline(in, word, ',')) {
    const auto* entry = std::find_if(std::begin(kFixable), std::end(kFixable), [&](const auto& e) { return word == e.first; });
    if (entry == std::end(kFixable)) {
      std::string names;
      for (const auto& e : kFixable) names += (names.empty() ? "" : ", ") + std::string(e.first);
      throw InvalidInput("--fixed", "names among " + names, "'" + word + "'");
    }
    options.*(entry->second) = false;
  }
}

// "amplitude, direction, zoom, gain, n/m": what the sweep draws.
std::string drawn_list(const SweepOptions& o) {
  std::string list;
  const auto add = [&list](bool drawn, const char* name) {
    if (drawn) list += (list.empty() ? "" : ", ") + std::string(name);
  };
  add(o.draw_amplitude, "amplitude");
  add(o.draw_direction, "direction");
  add(o.draw_zoom, "zoom");
  add(o.draw_gain, "gain");
  add(o.draw_shape, "n/m");
  return list.empty() ? "nothing" : list;
}

nlohmann::json worst_json(const WorstValue& w) {
  if (w.step < 0) return nullptr;
  return {{"value", std::isfinite(w.value) ? nlohmann::json(w.value) : nlohmann::json(wvs::detail::to_text(w.value))},
          {"step", w.step},
          {"t", w.t}};
}

std::string worst_text(const WorstValue& w) {
  if (w.step < 0) return "n/a";
  std::ostringstream os;
  os << std::setprecision(4) << w.value << " at step " << w.step << " (t = " << w.t << " s)";
  return os.str();
}

std::string fraction(double f) {
  if (std::isnan(f)) return "   -  ";
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << std::setw(5) << 100.0 * f << "%";
  return os.str();
}

// The width of a console table's first column: its widest cell and two spaces.
std::size_t law_column(const std::vector<LawKind>& laws, std::string_view heading) {
  std::size_t width = heading.size();
  for (LawKind kind : laws) width = std::max(width, law_name(kind).size());
  return width + 2;
}

// Where each mode writes when --out is not given (relative to the current folder). The sweep's
// replays go under the sweep's folder.
fs::path default_out(const VerifyArguments& args, const Scenario& scenario) {
  if (!args.out.empty()) return fs::path(args.out);
  const char* mode = args.sweep ? "sweep-" : args.margins ? "margins-" : "verify-";
  return fs::path("wvs-output") / (mode + scenario.name);
}

// The options of --sweep, and of --replay, which must draw its variant exactly as the sweep did.
SweepOptions sweep_options(const VerifyArguments& args) {
  SweepOptions options;
  options.samples = args.samples;
  options.seed = args.seed;
  options.threads = args.threads;
  options.thresholds = {args.min_eigenvalue, args.max_wdot_ratio};
  options.max_amplitude = args.max_amplitude;
  options.amplitude_bins = args.bins;
  options.max_steps = args.max_steps;
  apply_fixed(args.fixed, options);
  options.validate();
  return options;
}

// A word of a shell command as typed: quoted if it holds anything but [A-Za-z0-9_./,=:+-].
std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789_./,=:+-") == std::string::npos;
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The sweep's command line, with what decides its variants and their outcomes (scenario, samples,
// seed, draws, amplitude, positivity threshold, step bound) and nothing else: `--replay K --laws X`
// appended replays one variant (sweep-failed-runs.csv).
std::string sweep_command(const VerifyArguments& args, const fs::path& scenario_file) {
  const VerifyArguments defaults;
  std::string command = shell_word(wvs::detail::command_line().program) + " verify --sweep " +
                        shell_word(scenario_file.string()) + " --samples " + std::to_string(args.samples) + " --seed " +
                        std::to_string(args.seed);
  if (!args.fixed.empty()) command += " --fixed " + shell_word(args.fixed);
  if (args.max_amplitude != defaults.max_amplitude)
    command += " --max-amplitude " + wvs::detail::to_text(args.max_amplitude);
  if (args.min_eigenvalue != defaults.min_eigenvalue)
    command += " --min-eigenvalue " + wvs::detail::to_text(args.min_eigenvalue);
  if (args.max_steps != defaults.max_steps) command += " --max-steps " + std::to_string(args.max_steps);
  // The replay lands under the sweep's folder: the same --out.
  if (!args.out.empty()) command += " --out " + shell_word(args.out);
  return command;
}

int run_sweep_command(const VerifyArguments& args, const Scenario& scenario, const fs::path& scenario_file) {
  SweepOptions options = sweep_options(args);
  const wvs::detail::OutputFolder folder(default_out(args, scenario), args.force, wvs::Processes::is_root());
  const fs::path& out = folder.path();
  wvs::detail::ProgressCount progress("wvs verify --sweep", "variants");
  if (!args.quiet) options.progress = [&progress](int done, int total) { progress.update(done, total); };
  const SweepResult result = run_sweep(scenario, options);
  if (!args.quiet) progress.finish();
  // Under mpirun every process holds the whole result (wvs::run_indexed): rank 0 writes it.
  if (!wvs::Processes::is_root()) return 0;
  const auto csv = write_sweep_csv(result, out, sweep_command(args, scenario_file));
  std::optional<fs::path> png;
  if (!args.no_plots) png = write_sweep_plot(result, out);

  if (args.json) {
    nlohmann::json j;
    j["scenario"] = result.scenario;
    j["samples"] = args.samples;
    j["seed"] = args.seed;
    for (std::size_t l = 0; l < result.laws.size(); ++l) {
      const SweepFractions& f = result.overall[l];
      nlohmann::json law{{"positive", f.positive}, {"converged", f.converged}, {"stable", f.stable}, {"point_left", f.point_left}};
      for (int c = 0; c < kSweepFailureCount; ++c)
        law["failures"][std::string(failure_name(static_cast<SweepFailure>(c)))] = result.failures[l][static_cast<std::size_t>(c)];
      for (std::size_t b = 0; b < result.by_amplitude[l].size(); ++b) {
        const SweepFractions& fb = result.by_amplitude[l][b];
        law["by_amplitude"].push_back(nlohmann::json{{"amplitude_min", result.bin_edges[b]},
                                       {"amplitude_max", result.bin_edges[b + 1]},
                                       {"samples", fb.samples},
                                       {"stable", std::isnan(fb.stable) ? nlohmann::json(nullptr) : nlohmann::json(fb.stable)},
                                       {"point_left", std::isnan(fb.point_left) ? nlohmann::json(nullptr) : nlohmann::json(fb.point_left)}});
      }
      j["laws"][std::string(law_name(result.laws[l]))] = law;
    }
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  const int law_width = static_cast<int>(law_column(result.laws, "law"));
  std::cout << "sweep of " << result.scenario << ": " << args.samples << " variants (seed " << args.seed
            << "; amplitude in [0, " << args.max_amplitude << "]; drawn: " << drawn_list(options) << ")\n";
  std::cout << std::left << std::setw(law_width) << "law" << std::right << "  positive  converged     stable  point left\n";
  for (std::size_t l = 0; l < result.laws.size(); ++l) {
    const SweepFractions& f = result.overall[l];
    std::cout << std::left << std::setw(law_width) << law_name(result.laws[l]) << std::right << "    " << fraction(f.positive)
              << "     " << fraction(f.converged) << "     " << fraction(f.stable) << "      " << fraction(f.point_left) << '\n';
  }
  // Each law's column as wide as its name or its cell ("100.0% (n=200)"), two spaces apart.
  std::vector<int> widths;
  for (LawKind kind : result.laws) widths.push_back(static_cast<int>(std::max<std::size_t>(law_name(kind).size(), 14) + 2));
  // One table per fraction: the stable runs, and the runs in which a point left the image.
  const auto by_amplitude = [&](const char* title, double SweepFractions::*field) {
    std::cout << "\n" << title << " by perturbation amplitude:\n" << std::left << std::setw(14) << "amplitude";
    for (std::size_t l = 0; l < result.laws.size(); ++l) std::cout << std::right << std::setw(widths[l]) << law_name(result.laws[l]);
    std::cout << '\n';
    for (std::size_t b = 0; b + 1 < result.bin_edges.size(); ++b) {
      std::ostringstream range;
      range << std::fixed << std::setprecision(2) << result.bin_edges[b] << "-" << result.bin_edges[b + 1];
      std::cout << std::left << std::setw(14) << range.str();
      for (std::size_t l = 0; l < result.laws.size(); ++l) {
        const SweepFractions& f = result.by_amplitude[l][b];
        std::ostringstream cell;
        cell << fraction(f.*field) << " (n=" << std::setw(3) << f.samples << ")";
        std::cout << std::right << std::setw(widths[l]) << cell.str();
      }
      std::cout << '\n';
    }
  };
  by_amplitude("stable fraction", &SweepFractions::stable);
  by_amplitude("runs in which a point left the image", &SweepFractions::point_left);
  std::cout << "\noutcomes (variants of each class):\n" << std::left << std::setw(law_width) << "law";
  std::vector<int> class_widths;
  for (int c = 0; c < kSweepFailureCount; ++c) {
    class_widths.push_back(static_cast<int>(std::string_view(failure_name(static_cast<SweepFailure>(c))).size()) + 2);
    std::cout << std::right << std::setw(class_widths.back()) << failure_name(static_cast<SweepFailure>(c));
  }
  std::cout << '\n';
  for (std::size_t l = 0; l < result.laws.size(); ++l) {
    std::cout << std::left << std::setw(law_width) << law_name(result.laws[l]);
    for (int c = 0; c < kSweepFailureCount; ++c)
      std::cout << std::right << std::setw(class_widths[static_cast<std::size_t>(c)]) << result.failures[l][static_cast<std::size_t>(c)];
    std::cout << '\n';
  }
  for (const auto& file : csv) std::cout << "csv: " << file.string() << '\n';
  if (png) std::cout << "plot: " << png->string() << '\n';
  std::cout << "replay a variant K as a full run, into " << (out / "replay-K").string()
            << " (its command per failed run in sweep-failed-runs.csv): " << sweep_command(args, scenario_file)
            << " --replay K --laws LAW\n";
  std::cout << folder.summary() << '\n';
  return 0;
}

// A finite number, or null (JSON has no NaN or infinity).
nlohmann::json number_json(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

// --replay K: sample K of the sweep these arguments describe, run again as the sweep ran it; the
// files of `wvs simulate` for it, and the sweep's checks step by step.
int run_replay_command(const VerifyArguments& args, const Scenario& scenario) {
  if (!args.sweep) throw InvalidInput("--replay", "with --sweep and the sweep's options (the sweep whose variant it runs)", "no --sweep");
  const SweepOptions options = sweep_options(args);
  if (args.replay < 0 || args.replay >= options.samples)
    throw InvalidInput("--replay", "a sample of the sweep, in [0, " + std::to_string(options.samples) + ") (--samples " +
                                       std::to_string(options.samples) + ")",
                       std::to_string(args.replay));
  // Under the sweep's folder (--out, or the sweep's default), beside the sweep's files.
  const wvs::detail::OutputFolder folder(default_out(args, scenario) / ("replay-" + std::to_string(args.replay)), args.force,
                                         true);
  const fs::path& out = folder.path();
  const SweepReplay replay = replay_sweep_variant(scenario, options, args.replay);

  // The plotted runs: `wvs simulate`'s experiment on the variant, on the sweep's real-time path.
  ExperimentOptions experiment_options;
  experiment_options.out_dir = out;
  experiment_options.max_steps = args.max_steps;
  experiment_options.full_diagnostics = false;
  wvs::detail::ProgressLine progress(scenario.duration, "verify --replay");
  if (!args.quiet)
    experiment_options.progress = [&](LawKind kind, bool fine, double t) {
      progress.update(std::string(law_name(kind)), fine ? "dt/10" : "dt", t);
    };
  const Experiment experiment = run_experiment(replay.scenario, experiment_options);
  progress.finish();
  // The run drawn is the sweep's, bit for bit, or the replay is wrong: say so rather than plot another.
  for (std::size_t k = 0; k < replay.laws.size(); ++k) {
    const SweepOutcome& o = replay.laws[k].outcome;
    const LawRun& run = experiment.runs[k];
    if (run.steps != o.steps || run.stop_reason != o.stop_reason ||
        !(run.final_error == o.final_error || (std::isnan(run.final_error) && std::isnan(o.final_error))))
      throw Error("replay of " + std::string(law_name(run.kind)) + ": the plotted run is not the sweep's (final error " +
                  wvs::detail::to_text(run.final_error) + " against " + wvs::detail::to_text(o.final_error) + ", " +
                  std::to_string(run.steps) + " steps against " + std::to_string(o.steps) + ")");
  }
  ReportOptions report;
  report.plots = !args.no_plots;
  write_report(experiment, out, report);
  std::vector<fs::path> files = write_replay_csv(replay, out);
  if (!args.no_plots)
    for (const fs::path& png : write_replay_plots(replay, out)) files.push_back(png);

  const SweepVariant& v = replay.variant;
  if (args.json) {
    nlohmann::json j;
    j["scenario"] = scenario.name;
    j["seed"] = args.seed;
    j["sample"] = v.index;
    j["variant"] = {{"amplitude", v.amplitude},     {"direction_angle", v.direction_rotation.norm()},
                    {"focal_scale", v.focal_scale}, {"lambda", v.lambda},
                    {"n", v.n},                     {"m", v.m}};
    if (scenario.robot) {
      j["variant"]["latency_frames"] = v.latency_frames;
      j["variant"]["lag_scale"] = v.lag_scale;
    }
    for (std::size_t k = 0; k < replay.laws.size(); ++k) {
      const SweepOutcome& o = replay.laws[k].outcome;
      j["laws"][std::string(law_name(replay.laws[k].kind))] = {
          {"failure", failure_name(o.failure)}, {"completed", o.completed},
          {"positive", o.positive},             {"converged", o.converged},
          {"min_eigenvalue", number_json(o.min_eigenvalue)},
          {"final_error", number_json(o.final_error)},
          {"steps", o.steps},                   {"stop_reason", o.stop_reason},
          {"continuity_ratio", number_json(continuity(experiment.runs[k], experiment.fine_runs[k]).ratio)}};
    }
    j["output"] = out.string();
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  std::cout << "replay of sample " << v.index << " of the sweep of " << scenario.name << " (seed " << args.seed
            << ", drawn: " << drawn_list(options) << "): amplitude " << v.amplitude << ", direction turned by "
            << v.direction_rotation.norm() << " rad, focal scale " << v.focal_scale << ", lambda " << v.lambda << " 1/s, n "
            << v.n << ", m " << v.m;
  if (scenario.robot) std::cout << ", latency " << v.latency_frames << " frames, lag x " << v.lag_scale;
  std::cout << '\n';
  for (std::size_t k = 0; k < replay.laws.size(); ++k) {
    const SweepOutcome& o = replay.laws[k].outcome;
    std::cout << law_name(replay.laws[k].kind) << ": " << failure_name(o.failure) << " (completed " << o.completed
              << ", positive " << o.positive << ", converged " << o.converged << ", final error "
              << std::setprecision(10) << o.final_error << ", " << o.steps << " steps"
              << (o.stop_reason.empty() ? "" : ", stopped " + o.stop_reason) << "); continuity ratio "
              << std::setprecision(4) << continuity(experiment.runs[k], experiment.fine_runs[k]).ratio << '\n';
  }
  for (const fs::path& file : files) std::cout << (file.extension() == ".png" ? "plot: " : "csv: ") << file.string() << '\n';
  std::cout << folder.summary() << " (report.md, metrics.json, <law>.csv and plots as wvs simulate)\n";
  return 0;
}

// --margins: the table (or JSON) of margins.hpp and the maps.
int run_margins_command(const VerifyArguments& args, const Scenario& scenario) {
  const wvs::detail::OutputFolder folder(default_out(args, scenario), args.force, wvs::Processes::is_root());
  const fs::path& out = folder.path();
  MarginOptions options;
  options.threads = args.threads;
  options.max_steps = args.max_steps;
  options.lambda_resolution = args.lambda_resolution;
  options.validate();
  const bool root = wvs::Processes::is_root();
  wvs::detail::ProgressCount progress("wvs verify --margins", "closed-loop runs");
  if (!args.quiet && root) options.progress = [&progress](int done, int total) { progress.update(done, total); };
  // Every process computes (its share of the runs, then all the results); rank 0 writes and prints.
  const MarginsResult result = compute_margins(scenario, options);
  if (!root) return 0;
  if (!args.quiet) progress.finish();
  std::vector<fs::path> plots;
  if (!args.no_plots) plots = write_margin_maps(result, out);
  auto latency_json = [](int d) { return d >= 0 ? nlohmann::json(d) : nlohmann::json(nullptr); };
  if (args.json) {
    nlohmann::json j;
    j["scenario"] = result.scenario;
    j["lambda"] = result.lambda;
    j["latency_frames"] = result.latency_frames;
    j["camera_period"] = result.camera_period;
    j["runs"] = result.runs;
    for (const LawMargins& m : result.laws) {
      nlohmann::json law{{"max_lambda", number_json(m.gain.stable)},
                         {"first_unstable_lambda", number_json(m.gain.unstable)},
                         {"max_latency_frames", latency_json(m.latency.stable)},
                         {"first_unstable_latency_frames", latency_json(m.latency.unstable)},
                         {"map", nlohmann::json::array()}};
      for (const MarginCell& c : m.map) law["map"].push_back(nlohmann::json::array({c.lambda, c.latency_frames, c.stable}));
      j["laws"][std::string(law_name(m.kind))] = law;
    }
    for (const auto& p : plots) j["plots"].push_back(p.string());
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  auto lambda_text = [](const Bracket& b) {
    std::ostringstream os;
    if (std::isnan(b.stable))
      os << "none (unstable at " << std::setprecision(4) << b.unstable << ")";
    else if (!b.bounded())
      os << ">= " << std::setprecision(4) << b.stable;
    else
      os << std::setprecision(4) << b.stable << " (unstable at " << b.unstable << ")";
    return os.str();
  };
  auto latency_text = [](const IntegerBracket& b) {
    if (b.stable < 0) return std::string("none (unstable at 0)");
    if (!b.bounded()) return ">= " + std::to_string(b.stable);
    return std::to_string(b.stable) + " (unstable at " + std::to_string(b.unstable) + ")";
  };
  std::cout << "margins of " << result.scenario << " (lambda " << result.lambda << " 1/s, latency " << result.latency_frames
            << " frames, camera period " << result.camera_period << " s; " << result.runs << " closed-loop runs)\n";
  std::vector<LawKind> kinds;
  std::size_t lambda_width = std::string_view("max lambda [1/s]").size();
  for (const LawMargins& m : result.laws) {
    kinds.push_back(m.kind);
    lambda_width = std::max(lambda_width, lambda_text(m.gain).size());
  }
  const int law_width = static_cast<int>(law_column(kinds, "law"));
  std::cout << std::left << std::setw(law_width) << "law" << std::setw(static_cast<int>(lambda_width + 2)) << "max lambda [1/s]"
            << "max latency [frames]\n";
  for (const LawMargins& m : result.laws)
    std::cout << std::left << std::setw(law_width) << law_name(m.kind) << std::setw(static_cast<int>(lambda_width + 2))
              << lambda_text(m.gain) << latency_text(m.latency) << '\n';
  for (const auto& p : plots) std::cout << "plot: " << p.string() << '\n';
  std::cout << folder.summary() << '\n';
  return 0;
}

int run_verify(const VerifyArguments& args) {
  const VerifyThresholds thresholds{args.min_eigenvalue, args.max_wdot_ratio};
  thresholds.validate();
  const fs::path file = args.file.empty() ? wvs::detail::default_scenario("SCENARIO") : fs::path(args.file);
  Scenario scenario = load_scenario(file);
  if (!args.laws.empty()) scenario.laws = wvs::cli::parse_law_list(args.laws);
  scenario.validate();
  if (args.sweep && args.margins) throw InvalidInput("--margins", "either --sweep or --margins", "both");
  // A replay is one variant's runs: rank 0 alone.
  if (args.replay_given) return wvs::Processes::is_root() ? run_replay_command(args, scenario) : 0;
  if (args.margins) return run_margins_command(args, scenario);
  if (args.sweep) return run_sweep_command(args, scenario, file);
  // The trajectory checks are not spread over processes: rank 0 runs them.
  if (!wvs::Processes::is_root()) return 0;
  const wvs::detail::OutputFolder folder(default_out(args, scenario), args.force, true);
  const fs::path& out = folder.path();

  VerifyOptions options;
  options.thresholds = thresholds;
  options.compare_exact_law = !args.no_exact;
  options.max_steps = args.max_steps;
  wvs::detail::ProgressLine progress(scenario.duration, "verify");
  if (!args.quiet) {
    options.progress = [&](LawKind kind, bool exact, double t) {
      progress.update(std::string(law_name(kind)), exact ? "Eq. (8)" : "Eq. (9)", t);
    };
  }
  const Verification v = verify_scenario(scenario, options);
  progress.finish();
  std::vector<fs::path> plots;
  if (!args.no_plots) plots = write_verification_plots(v, out);

  if (args.json) {
    nlohmann::json j;
    j["scenario"] = v.scenario;
    j["thresholds"] = {{"min_eigenvalue", v.thresholds.min_eigenvalue}, {"max_wdot_ratio", v.thresholds.max_wdot_ratio}};
    j["passed"] = v.passed;
    for (const LawVerification& lv : v.laws) {
      nlohmann::json law{{"passed", lv.passed},
                         {"completed", lv.run.completed},
                         {"positive", lv.positive},
                         {"paper_condition", lv.paper_condition},
                         {"wdot_small", lv.wdot_small},
                         {"reason", lv.reason},
                         {"closed_loop_min_eigenvalue", worst_json(lv.closed_loop_min_eigenvalue)},
                         {"paper_min_eigenvalue", worst_json(lv.paper_min_eigenvalue)},
                         {"wdot_ratio", worst_json(lv.wdot_ratio)},
                         {"delayed_spectral_radius", worst_json(lv.delayed_spectral_radius)},
                         {"steps", lv.steps.size()}};
      if (lv.exact)
        law["exact_law"] = {{"max_velocity_gap", lv.exact->max_velocity_gap},
                            {"max_velocity_gap_time", lv.exact->max_velocity_gap_time},
                            {"rms_velocity_gap", lv.exact->rms_velocity_gap},
                            {"peak_velocity", lv.exact->peak_velocity},
                            {"max_translation_gap", lv.exact->max_translation_gap},
                            {"max_rotation_gap", lv.exact->max_rotation_gap},
                            {"compared_steps", lv.exact->compared_steps},
                            {"completed", lv.exact->run.completed}};
      j["laws"][std::string(law_name(lv.kind))] = law;
    }
    for (const auto& p : plots) j["plots"].push_back(p.string());
    std::cout << j.dump(2) << '\n';
    return v.passed ? 0 : 1;
  }

  std::cout << "verify " << v.scenario << " (closed-loop lambda_min > " << v.thresholds.min_eigenvalue
            << ", W-dot ratio <= " << v.thresholds.max_wdot_ratio << ")\n";
  for (const LawVerification& lv : v.laws) {
    std::cout << law_name(lv.kind) << ": " << (lv.passed ? "PASS" : "FAIL");
    if (!lv.passed) std::cout << " (" << lv.reason << ")";
    std::cout << "\n  closed-loop lambda_min  " << worst_text(lv.closed_loop_min_eigenvalue)
              << "\n  paper C* W L lambda_min " << worst_text(lv.paper_min_eigenvalue)
              << (lv.paper_condition ? "" : "  (C* W L not positive)") << "\n  W-dot ratio (max)       "
              << worst_text(lv.wdot_ratio) << '\n';
    if (scenario.robot)
      std::cout << "  delayed-loop radius     " << worst_text(lv.delayed_spectral_radius)
                << (lv.delayed_spectral_radius.step < 0 ? "  (not checked: latency over 32 frames)" : "")
                << "  (frozen loop with the latency, no lag or limits)\n";
    if (lv.exact)
      std::cout << "  Eq. (8) vs Eq. (9)      max gap " << std::setprecision(4) << lv.exact->max_translation_gap
                << " m/s in translation, " << lv.exact->max_rotation_gap << " rad/s in rotation (whole twist: max at t = "
                << lv.exact->max_velocity_gap_time << " s)\n";
  }
  std::cout << "overall: " << (v.passed ? "PASS" : "FAIL") << '\n';
  for (const auto& p : plots) std::cout << "plot: " << p.string() << '\n';
  std::cout << folder.summary() << '\n';
  return v.passed ? 0 : 1;
}

const wvs::detail::Registration kVerifyRegistration{
    "verify",
    "Check C W L positivity and the W-dot ~ 0 assumption along a scenario (default scenarios/paper-zoom.yaml); "
    "--sweep for perturbed variants",
    [](CLI::App& app) -> wvs::detail::Runner {
      auto args = std::make_shared<VerifyArguments>();
      app.add_option("SCENARIO", args->file, "scenario file (YAML); default scenarios/paper-zoom.yaml");
      app.add_option("--out", args->out,
                     "output folder, relative to the current folder (default wvs-output/verify-<scenario> for the "
                     "checks' plots, wvs-output/sweep-<scenario> for --sweep's CSV and plot, "
                     "wvs-output/margins-<scenario> for --margins' maps); a --replay K writes into its sweep's "
                     "folder, <out>/replay-K");
      wvs::detail::add_force_flag(app, args->force);
      app.add_option("--min-eigenvalue", args->min_eigenvalue,
                     "closed-loop positivity: lambda_min of sym(C W L (C W L-hat)^-1) must exceed this (default 0)");
      app.add_option("--max-wdot-ratio", args->max_wdot_ratio,
                     "largest allowed |(C W L)^-1 C W-dot (s - s*)| / |v| (default 0.1)");
      app.add_flag("--json", args->json, "print the result as JSON");
      app.add_flag("--no-plots", args->no_plots, "skip the PNG plots");
      app.add_flag("--no-exact", args->no_exact, "skip the Eq. (8) run of the weighted image-based law");
      app.add_flag("--quiet", args->quiet, "no progress (on a terminal: a line rewritten in place; otherwise one line at the end)");
      app.add_option("--max-steps", args->max_steps,
                     "refuse a run of more control steps (duration / dt) than this (default 10000000)");
      app.add_flag("--sweep", args->sweep, "run perturbed variants of the scenario instead");
      app.add_option("--samples", args->samples, "sweep: number of variants (default 100)");
      app.add_option("--seed", args->seed, "sweep: seed (default 1); results do not depend on --threads or on mpirun -np");
      app.add_option("--threads", args->threads, "sweep, margins: worker threads per process (default 0: all cores)");
      app.add_option("--max-amplitude", args->max_amplitude, "sweep: largest factor on the perturbation twists (default 3)");
      app.add_option("--bins", args->bins, "sweep: amplitude bins of the table and plot (default 6)");
      app.add_flag("--margins", args->margins,
                   "largest lambda and latency (frames) that still converge, per law, and a lambda x latency map");
      app.add_option("--lambda-resolution", args->lambda_resolution,
                     "margins: relative resolution of the lambda bisection (default 0.02)");
      app.add_option("--laws", args->laws, "comma-separated laws instead of the scenario's, among: " + law_names_list());
      app.add_option("--fixed", args->fixed,
                     "sweep: quantities not drawn, kept at the scenario's: amplitude,direction,zoom,gain,shape");
      CLI::Option* replay = app.add_option(
          "--replay", args->replay,
          "sweep: run sample K again alone, as the sweep ran it (same options, --out included), with the files of "
          "wvs simulate, into the sweep's folder: <out>/replay-K (default wvs-output/sweep-<scenario>/replay-K)");
      return [args, replay] {
        args->replay_given = replay->count() > 0;
        return run_verify(*args);
      };
    },
    // --sweep and --margins spread their runs over the processes of mpirun (wvs::run_indexed).
    wvs::detail::RunsOn::kAllProcesses};

}  // namespace
