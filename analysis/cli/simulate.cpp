// wvs simulate [FILE] [--out DIR] [--dt DT] [--laws a,b]: runs a scenario of the paper, each law
// at dt and at dt / 10, and writes CSV time series, metrics.json, PNG plots and report.md.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "default_scenario.hpp"
#include "law_list.hpp"
#include "output_folder.hpp"
#include "progress_line.hpp"
#include "wvs/io/report.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace {

namespace fs = std::filesystem;

struct SimulateArguments {
  std::string file;
  std::string out;
  double dt = 0.0;
  std::string laws;
  bool no_plots = false;
  bool quiet = false;
  bool force = false;
  long max_steps = wvs::kDefaultMaxSteps;
};

int run_simulate(const SimulateArguments& args) {
  using namespace wvs;
  const fs::path file = args.file.empty() ? wvs::detail::default_scenario("FILE") : fs::path(args.file);
  Scenario scenario = load_scenario(file);
  if (args.dt != 0.0) {
    scenario.dt = args.dt;
    if (!(args.dt > 0.0)) throw wvs::InvalidInput("--dt", "a control period > 0 (s)", wvs::detail::to_text(args.dt));
  }
  if (!args.laws.empty()) scenario.laws = wvs::cli::parse_law_list(args.laws);
  scenario.validate();
  const wvs::detail::OutputFolder folder(args.out.empty() ? fs::path("wvs-output") / scenario.name : fs::path(args.out),
                                         args.force, true);
  const fs::path& out = folder.path();

  ExperimentOptions options;
  options.out_dir = out;
  options.max_steps = args.max_steps;
  wvs::detail::ProgressLine progress(scenario.duration, "simulate");
  if (!args.quiet) {
    options.progress = [&](LawKind kind, bool fine, double t) {
      progress.update(std::string(law_name(kind)), fine ? "dt/10" : "dt", t);
    };
  }
  const Experiment experiment = run_experiment(scenario, options);
  progress.finish();

  ReportOptions report;
  report.plots = !args.no_plots;
  write_report(experiment, out, report);

  for (std::size_t k = 0; k < experiment.runs.size(); ++k) {
    const LawRun& run = experiment.runs[k];
    std::cout << law_name(run.kind) << ": ";
    if (!experiment.fine_runs.empty()) {
      const ContinuityMeasure c = continuity(run, experiment.fine_runs[k]);
      std::cout << "max step change " << c.max_step_change << " at dt, " << c.max_step_change_at_dt_over_10
                << " at dt/10 (ratio " << c.ratio << "); ";
    }
    std::cout << "peak deviation " << run.peak_position_deviation << " m, " << run.peak_orientation_deviation
              << " rad";
    if (!run.completed) std::cout << "; stopped " << run.stop_reason;
    std::cout << '\n';
  }
  std::cout << folder.summary() << '\n';
  return 0;
}

const wvs::detail::Registration kSimulateRegistration{
    "simulate", "Simulate a scenario of the paper (default scenarios/paper-zoom.yaml): CSV, metrics, plots, report",
    [](CLI::App& app) -> wvs::detail::Runner {
      auto args = std::make_shared<SimulateArguments>();
      app.add_option("FILE", args->file, "scenario file (YAML); default scenarios/paper-zoom.yaml");
      app.add_option("--out", args->out,
                     "output folder: <law>.csv, metrics.json, report.md and the PNG plots (default "
                     "wvs-output/<scenario name>, relative to the current folder)");
      wvs::detail::add_force_flag(app, args->force);
      app.add_option("--dt", args->dt, "control period in seconds, overrides the scenario's");
      app.add_option("--laws", args->laws, "comma-separated laws instead of the scenario's, among: " + wvs::law_names_list());
      app.add_flag("--no-plots", args->no_plots, "skip the PNG plots (CSV, metrics.json and report.md only)");
      app.add_flag("--quiet", args->quiet, "no progress (on a terminal: a line rewritten in place; otherwise one summary line at the end)");
      app.add_option("--max-steps", args->max_steps,
                     "refuse a run of more control steps (duration / dt, the dt/10 run included) than this "
                     "(default 10000000)");
      return [args] { return run_simulate(*args); };
    }};

}  // namespace
