// Scenarios (scenario.hpp, the YAML reader), the closed loop (simulator.hpp: `wvs simulate`), the
// checks along it (verify.hpp: `wvs verify`), the sweeps (sweep.hpp: `wvs verify --sweep`) and one
// step from a request (step.hpp: `wvs step`). Every long run releases the GIL; nothing is written
// to disk unless `out` is given.
//
// A scenario is given as a wvs.Scenario, a path, or a dict. A dict goes through the YAML reader as
// JSON text (JSON is YAML), so that it is read and checked exactly as a file, key for key: a key
// added to the reader needs no work here.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "bindings.hpp"
#include "wvs/check.hpp"
#include "wvs/io/report.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/io/step.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/verification/verification.hpp"

namespace wvs::python {
namespace {

namespace fs = std::filesystem;

py::object json_to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// A wvs.Scenario, a path (str or os.PathLike) to a scenario file, or a dict of its keys.
Scenario to_scenario(py::handle source) {
  if (py::isinstance<Scenario>(source)) return source.cast<Scenario>();
  if (py::isinstance<py::dict>(source)) {
    // allow_nan=False: NaN is not JSON; it is refused here with the key path unknown, rather than
    // read by the YAML reader as the string "NaN".
    py::object text;
    try {
      text = py::module_::import("json").attr("dumps")(source, py::arg("allow_nan") = false);
    } catch (py::error_already_set& e) {
      throw InvalidInput("scenario", "a dict of JSON values (numbers finite)", py::str(e.value()).cast<std::string>());
    }
    return parse_scenario(text.cast<std::string>(), "scenario");
  }
  const py::object os_path = py::module_::import("os").attr("PathLike");
  if (py::isinstance<py::str>(source) || py::isinstance(source, os_path))
    return load_scenario(fs::path(py::module_::import("os").attr("fspath")(source).cast<std::string>()));
  throw InvalidInput("scenario", "a wvs.Scenario, a path or a dict",
                     py::repr(source.get_type()).cast<std::string>());
}

std::vector<LawKind> to_laws(const std::vector<std::string>& names) {
  std::vector<LawKind> laws;
  for (const auto& name : names) {
    const auto kind = parse_law_name(name);
    if (!kind) throw InvalidInput("laws", "names among " + law_names_list(), "'" + name + "'");
    laws.push_back(*kind);
  }
  if (laws.empty()) throw InvalidInput("laws", "at least one law", "none");
  return laws;
}

std::vector<std::string> law_names(const std::vector<LawKind>& laws) {
  std::vector<std::string> names;
  for (LawKind kind : laws) names.emplace_back(law_name(kind));
  return names;
}

/// The time series of one run at dt, the columns of `wvs simulate`'s CSV as arrays (N steps).
struct Trajectory {
  py::array_t<double> t;               // (N,), s
  py::array_t<double> v_c;             // (N, 6), m/s and rad/s
  py::array_t<double> v_perturbation;  // (N, 6)
  py::array_t<double> v_applied;       // (N, 6): the twist the robot applied (v_c in the ideal loop)
  py::array_t<double> position;        // (N, 3), t of cdMc, m
  py::array_t<double> theta_u;         // (N, 3), rotation vector of cdMc, rad
  py::array_t<double> focal;           // (N,), fx, pixels
  py::array_t<int> measured;           // (N,)
  py::array_t<int> weighted;           // (N,)
  py::array_t<double> weights;         // (N, n)
  py::array_t<double> pixels;          // (N, n, 2), NaN where not measured
};

Trajectory to_trajectory(const std::vector<TrajectorySample>& samples, Eigen::Index n) {
  const auto N = static_cast<py::ssize_t>(samples.size());
  Trajectory tr{py::array_t<double>(N), py::array_t<double>({N, py::ssize_t{6}}), py::array_t<double>({N, py::ssize_t{6}}),
                py::array_t<double>({N, py::ssize_t{6}}),
                py::array_t<double>({N, py::ssize_t{3}}), py::array_t<double>({N, py::ssize_t{3}}), py::array_t<double>(N),
                py::array_t<int>(N), py::array_t<int>(N), py::array_t<double>({N, py::ssize_t{n}}),
                py::array_t<double>({N, py::ssize_t{n}, py::ssize_t{2}})};
  auto t = tr.t.mutable_unchecked<1>();
  auto v = tr.v_c.mutable_unchecked<2>();
  auto vp = tr.v_perturbation.mutable_unchecked<2>();
  auto va = tr.v_applied.mutable_unchecked<2>();
  auto x = tr.position.mutable_unchecked<2>();
  auto r = tr.theta_u.mutable_unchecked<2>();
  auto f = tr.focal.mutable_unchecked<1>();
  auto me = tr.measured.mutable_unchecked<1>();
  auto we = tr.weighted.mutable_unchecked<1>();
  auto w = tr.weights.mutable_unchecked<2>();
  auto p = tr.pixels.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < N; ++k) {
    const TrajectorySample& s = samples[static_cast<std::size_t>(k)];
    t(k) = s.t;
    const Eigen::Vector3d theta_u = s.cdMc.rotation_vector();
    for (int j = 0; j < 6; ++j) v(k, j) = s.v_c(j), vp(k, j) = s.v_perturbation(j), va(k, j) = s.v_applied(j);
    for (int j = 0; j < 3; ++j) x(k, j) = s.cdMc.t(j), r(k, j) = theta_u(j);
    f(k) = s.focal;
    me(k) = s.measured;
    we(k) = s.weighted;
    for (Eigen::Index i = 0; i < n; ++i) {
      w(k, i) = s.weights(i);
      p(k, i, 0) = s.pixels(0, i);
      p(k, i, 1) = s.pixels(1, i);
    }
  }
  return tr;
}

struct SimulationResult {
  Scenario scenario;
  py::dict runs;          // law name -> LawRun at dt
  py::dict fine_runs;     // law name -> LawRun at dt / 10 (empty without continuity)
  py::dict trajectories;  // law name -> Trajectory at dt
  py::object metrics;     // metrics.json as a dict
  std::vector<std::string> files;  // written (with out)
};

SimulationResult simulate(py::handle source, const std::optional<std::vector<std::string>>& laws,
                          std::optional<double> dt, bool continuity, const std::optional<std::string>& out,
                          bool plots, long max_steps) {
  Scenario scenario = to_scenario(source);
  if (dt) {
    if (!(*dt > 0.0)) throw InvalidInput("dt", "a control period > 0 (s)", wvs::detail::to_text(*dt));
    scenario.dt = *dt;
  }
  if (laws) scenario.laws = to_laws(*laws);
  scenario.validate();
  ExperimentOptions options;
  options.continuity = continuity;
  options.max_steps = max_steps;
  options.record_trajectory = true;
  if (out) options.out_dir = *out;
  Experiment experiment;
  ReportFiles files;
  {
    py::gil_scoped_release release;
    experiment = run_experiment(scenario, options);
    if (out) files = write_report(experiment, *out, ReportOptions{plots});
  }
  SimulationResult result{scenario, {}, {}, {}, json_to_python(metrics_json(experiment)), {}};
  const Eigen::Index n = scenario.object_points.cols();
  for (std::size_t k = 0; k < experiment.runs.size(); ++k) {
    LawRun& run = experiment.runs[k];
    const py::str name(std::string(law_name(run.kind)));
    result.trajectories[name] = to_trajectory(run.trajectory, n);
    run.trajectory.clear();
    result.runs[name] = std::move(run);
    if (k < experiment.fine_runs.size()) result.fine_runs[name] = std::move(experiment.fine_runs[k]);
  }
  if (out) {
    for (const auto& f : experiment.csv_files) result.files.push_back(f.string());
    result.files.push_back(files.metrics.string());
    result.files.push_back(files.report.string());
    for (const auto& f : files.plots) result.files.push_back(f.string());
  }
  return result;
}

/// Per-step checks of one law as arrays.
py::dict step_checks(const std::vector<StepCheck>& steps) {
  const auto N = static_cast<py::ssize_t>(steps.size());
  py::array_t<int> step(N);
  py::array_t<double> t(N), paper(N), closed(N), wdot(N);
  for (py::ssize_t k = 0; k < N; ++k) {
    const StepCheck& s = steps[static_cast<std::size_t>(k)];
    step.mutable_at(k) = s.step;
    t.mutable_at(k) = s.t;
    paper.mutable_at(k) = s.paper_min_eigenvalue;
    closed.mutable_at(k) = s.closed_loop_min_eigenvalue;
    wdot.mutable_at(k) = s.wdot_ratio;
  }
  py::dict d;
  d["step"] = step;
  d["t"] = t;
  d["paper_min_eigenvalue"] = paper;
  d["closed_loop_min_eigenvalue"] = closed;
  d["wdot_ratio"] = wdot;
  return d;
}

Verification verify(py::handle source, const VerifyThresholds& thresholds, bool compare_exact_law, long max_steps,
                    const std::optional<std::string>& out, bool plots) {
  const Scenario scenario = to_scenario(source);
  thresholds.validate();
  VerifyOptions options;
  options.thresholds = thresholds;
  options.compare_exact_law = compare_exact_law;
  options.max_steps = max_steps;
  py::gil_scoped_release release;
  Verification v = verify_scenario(scenario, options);
  if (out && plots) write_verification_plots(v, *out);
  return v;
}

SweepResult sweep(py::handle source, const SweepOptions& options, const std::optional<std::string>& out, bool plots) {
  const Scenario scenario = to_scenario(source);
  options.validate();
  py::gil_scoped_release release;
  SweepResult result = run_sweep(scenario, options);
  if (out) {
    write_sweep_csv(result, *out);
    if (plots) write_sweep_plot(result, *out);
  }
  return result;
}

// A per-step series of a verification as a numpy array (a copy).
py::array_t<double> steps_of(const std::vector<double>& values) {
  return to_numpy(Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
}

}  // namespace

void bind_simulation(py::module_& m) {
  bind_enum(m, "DepthSource", kDepthSourceNames, "Where the depths of L-hat come from in a scenario.");

  py::class_<Scenario>(m, "Scenario",
                       "A simulated experiment (docs/simulate.md lists its keys). Build one with\n"
                       "wvs.load_scenario(path), wvs.parse_scenario(text) or wvs.scenario(dict).")
      .def_readwrite("name", &Scenario::name)
      .def_readwrite("description", &Scenario::description)
      .def_readwrite("dt", &Scenario::dt, "control period, s")
      .def_readwrite("duration", &Scenario::duration, "s")
      .def_readwrite("camera", &Scenario::camera, "the reference camera")
      .def_readwrite("lambda_", &Scenario::lambda, "control.lambda")
      .def_readwrite("shape", &Scenario::shape, "control.weighting n, m")
      .def_property_readonly("object_points",
                             [](const Scenario& s) { return to_numpy_points(s.object_points); },
                             "(n, 3) points of the object frame, metres (a copy)")
      .def_property(
          "laws", [](const Scenario& s) { return law_names(s.laws); },
          [](Scenario& s, const std::vector<std::string>& names) { s.laws = to_laws(names); },
          "law names, in the order of the report")
      .def("validate", &Scenario::validate, "Raises wvs.InvalidInput naming the first bad field.")
      .def("reference", &reference_features, "The reference features: the points seen from cdMo.")
      .def("__repr__", [](const Scenario& s) { return "Scenario(" + s.name + ")"; });
  m.def("load_scenario", [](const std::string& path) { return load_scenario(path); }, py::arg("path"),
        "Reads and validates a scenario file (YAML). Raises wvs.InvalidInput naming the field.");
  m.def("parse_scenario", &parse_scenario, py::arg("text"), py::arg("source") = "scenario",
        "Parses and validates scenario text (YAML, or JSON, which is YAML).");
  m.def("scenario", &to_scenario, py::arg("source"),
        "A wvs.Scenario from a path, a dict of the file's keys (read by the same reader) or a Scenario.");
  m.def("law_names", [] { return law_names({std::begin(kAllLaws), std::end(kAllLaws)}); },
        "The four laws: ibvs, weighted-ibvs, invariant, weighted-invariant.");
  m.def("law_variant_names", [] { return law_names({std::begin(kAllLawVariants), std::end(kAllLawVariants)}); },
        "Every law a scenario, wvs.law or `wvs simulate --laws` can name: the four, their -graceful variants, "
        "weighted-ibvs-continuous and weighted-invariant-continuous.");

  py::class_<VisibilityEvent>(m, "VisibilityEvent", "A point entering or leaving the image.")
      .def_readonly("t", &VisibilityEvent::t, "s")
      .def_readonly("point", &VisibilityEvent::point, "index from 0 (metrics.json counts from 1)")
      .def_readonly("entered", &VisibilityEvent::entered)
      .def_readonly("jump", &VisibilityEvent::jump, "|v_c(t) - v_c(t - dt)|");

  py::class_<LawRun>(m, "LawRun", "How one law did through a scenario (the C++ LawRun).")
      .def_property_readonly("law", [](const LawRun& r) { return std::string(law_name(r.kind)); })
      .def_readonly("dt", &LawRun::dt)
      .def_readonly("completed", &LawRun::completed)
      .def_readonly("stop_time", &LawRun::stop_time)
      .def_readonly("stop_reason", &LawRun::stop_reason)
      .def_readonly("steps", &LawRun::steps)
      .def_readonly("max_step_change", &LawRun::max_step_change)
      .def_readonly("max_step_change_time", &LawRun::max_step_change_time)
      .def_readonly("events", &LawRun::events)
      .def_readonly("peak_position_deviation", &LawRun::peak_position_deviation)
      .def_readonly("peak_orientation_deviation", &LawRun::peak_orientation_deviation)
      .def_readonly("final_position_error", &LawRun::final_position_error)
      .def_readonly("final_orientation_error", &LawRun::final_orientation_error)
      .def_readonly("final_error", &LawRun::final_error)
      .def_readonly("settling_time", &LawRun::settling_time)
      .def_readonly("fewest_measured", &LawRun::fewest_measured)
      .def_readonly("fewest_weighted", &LawRun::fewest_weighted)
      .def_readonly("smallest_singular_value", &LawRun::smallest_singular_value)
      .def("__repr__", [](const LawRun& r) {
        return "LawRun(" + std::string(law_name(r.kind)) + ", " + std::to_string(r.steps) + " steps" +
               (r.completed ? "" : ", stopped " + r.stop_reason) + ")";
      });

  py::class_<Trajectory>(m, "Trajectory",
                         "The time series of one run at dt: the columns of its CSV file, as arrays over N steps.")
      .def_readonly("t", &Trajectory::t, "(N,), s")
      .def_readonly("v_c", &Trajectory::v_c, "(N, 6) commanded twist, m/s and rad/s")
      .def_readonly("v_perturbation", &Trajectory::v_perturbation, "(N, 6)")
      .def_readonly("v_applied", &Trajectory::v_applied,
                    "(N, 6): the twist the robot applied (robot section; v_c in the ideal loop)")
      .def_readonly("position", &Trajectory::position, "(N, 3) translation of cdMc, m")
      .def_readonly("theta_u", &Trajectory::theta_u, "(N, 3) rotation vector of cdMc, rad")
      .def_readonly("focal", &Trajectory::focal, "(N,) fx, pixels")
      .def_readonly("measured", &Trajectory::measured, "(N,) points measured")
      .def_readonly("weighted", &Trajectory::weighted, "(N,) points carrying weight")
      .def_readonly("weights", &Trajectory::weights, "(N, n) gamma_uv per point")
      .def_readonly("pixels", &Trajectory::pixels, "(N, n, 2), NaN where not measured");

  py::class_<SimulationResult>(m, "SimulationResult", "What simulate() returns.")
      .def_readonly("scenario", &SimulationResult::scenario)
      .def_readonly("runs", &SimulationResult::runs, "law name -> LawRun at dt")
      .def_readonly("fine_runs", &SimulationResult::fine_runs, "law name -> LawRun at dt / 10")
      .def_readonly("trajectories", &SimulationResult::trajectories, "law name -> Trajectory at dt")
      .def_readonly("metrics", &SimulationResult::metrics, "metrics.json of `wvs simulate`, as a dict")
      .def_readonly("files", &SimulationResult::files, "files written (only with out)");
  m.def("simulate", &simulate, py::arg("scenario"), py::kw_only(), py::arg("laws") = py::none(),
        py::arg("dt") = py::none(), py::arg("continuity") = true, py::arg("out") = py::none(),
        py::arg("plots") = true, py::arg("max_steps") = kDefaultMaxSteps,
        "`wvs simulate` without its files: every law of the scenario at dt (and at dt / 10 with\n"
        "continuity, for the ratio). scenario: a wvs.Scenario, a path or a dict. laws: names, overriding the\n"
        "scenario's; dt: overrides its control period. out: a folder to write the CSV files, metrics.json,\n"
        "report.md and (plots) the PNG figures there, as the CLI does; nothing is written without it.\n"
        "Releases the GIL. Raises wvs.InvalidInput naming the field.");

  py::class_<WorstValue>(m, "WorstValue", "The worst value of a quantity along a run, and where.")
      .def_readonly("value", &WorstValue::value, "NaN if no step had one")
      .def_readonly("step", &WorstValue::step, "-1 if none")
      .def_readonly("t", &WorstValue::t, "s");
  py::class_<ExactLawComparison>(m, "ExactLawComparison", "Eq. (8) against Eq. (9) for one law.")
      .def_readonly("run", &ExactLawComparison::run, "the run with Eq. (8)")
      .def_readonly("compared_steps", &ExactLawComparison::compared_steps)
      .def_readonly("max_velocity_gap", &ExactLawComparison::max_velocity_gap, "whole twist, m/s and rad/s mixed")
      .def_readonly("max_velocity_gap_time", &ExactLawComparison::max_velocity_gap_time)
      .def_readonly("rms_velocity_gap", &ExactLawComparison::rms_velocity_gap, "whole twist, m/s and rad/s mixed")
      .def_readonly("peak_velocity", &ExactLawComparison::peak_velocity)
      .def_readonly("max_translation_gap", &ExactLawComparison::max_translation_gap, "m/s")
      .def_readonly("max_rotation_gap", &ExactLawComparison::max_rotation_gap, "rad/s")
      .def_property_readonly("t", [](const ExactLawComparison& e) { return steps_of(e.t); })
      .def_property_readonly("gap", [](const ExactLawComparison& e) { return steps_of(e.gap); }, "whole twist, units mixed")
      .def_property_readonly("translation_gap", [](const ExactLawComparison& e) { return steps_of(e.translation_gap); }, "m/s")
      .def_property_readonly("rotation_gap", [](const ExactLawComparison& e) { return steps_of(e.rotation_gap); }, "rad/s");
  py::class_<LawVerification>(m, "LawVerification", "The verification of one law.")
      .def_property_readonly("law", [](const LawVerification& v) { return std::string(law_name(v.kind)); })
      .def_readonly("run", &LawVerification::run)
      .def_property_readonly("steps", [](const LawVerification& v) { return step_checks(v.steps); },
                             "per step: dict of arrays step, t, paper_min_eigenvalue, closed_loop_min_eigenvalue, wdot_ratio")
      .def_readonly("paper_min_eigenvalue", &LawVerification::paper_min_eigenvalue)
      .def_readonly("closed_loop_min_eigenvalue", &LawVerification::closed_loop_min_eigenvalue)
      .def_readonly("delayed_spectral_radius", &LawVerification::delayed_spectral_radius,
                    "largest spectral radius of the frozen delayed loop (robot section only)")
      .def_readonly("wdot_ratio", &LawVerification::wdot_ratio)
      .def_readonly("exact", &LawVerification::exact, "Eq. (8) against Eq. (9) (weighted image-based laws), or None")
      .def_readonly("positive", &LawVerification::positive)
      .def_readonly("paper_condition", &LawVerification::paper_condition)
      .def_readonly("wdot_small", &LawVerification::wdot_small)
      .def_readonly("passed", &LawVerification::passed)
      .def_readonly("reason", &LawVerification::reason);
  py::class_<Verification>(m, "Verification", "What verify() returns.")
      .def_readonly("scenario", &Verification::scenario)
      .def_readonly("thresholds", &Verification::thresholds)
      .def_property_readonly("laws", [](const Verification& v) {
        py::dict d;
        for (const LawVerification& lv : v.laws) d[py::str(std::string(law_name(lv.kind)))] = lv;
        return d;
      }, "law name -> LawVerification")
      .def_readonly("passed", &Verification::passed);

  OptionsBinder<VerifyThresholds>(m, "VerifyThresholds", "Pass/fail thresholds of verify().")
      .field("min_eigenvalue", &VerifyThresholds::min_eigenvalue, "closed-loop lambda_min must exceed this")
      .field("max_wdot_ratio", &VerifyThresholds::max_wdot_ratio, "largest allowed dropped W-dot term / |v_c|")
      .finish()
      .def("validate", &VerifyThresholds::validate);
  m.def(
      "verify",
      [](py::handle source, double min_eigenvalue, double max_wdot_ratio, bool compare_exact_law, long max_steps,
         const std::optional<std::string>& out, bool plots) {
        return verify(source, VerifyThresholds{min_eigenvalue, max_wdot_ratio}, compare_exact_law, max_steps, out, plots);
      },
      py::arg("scenario"), py::kw_only(), py::arg("min_eigenvalue") = 0.0, py::arg("max_wdot_ratio") = 0.1,
      py::arg("compare_exact_law") = true, py::arg("max_steps") = kDefaultMaxSteps, py::arg("out") = py::none(),
      py::arg("plots") = true,
      "`wvs verify`: every law run with the positivity and W-dot checks at each step, and Eq. (8)\n"
      "against Eq. (9). out: write the figures there (plots). Releases the GIL.");

  py::class_<SweepVariant>(m, "SweepVariant", "The perturbation of one sample.")
      .def_readonly("index", &SweepVariant::index)
      .def_readonly("amplitude", &SweepVariant::amplitude)
      .def_readonly("direction_rotation", &SweepVariant::direction_rotation)
      .def_readonly("focal_scale", &SweepVariant::focal_scale)
      .def_readonly("lambda_", &SweepVariant::lambda)
      .def_readonly("n", &SweepVariant::n)
      .def_readonly("m", &SweepVariant::m);
  py::class_<SweepOutcome>(m, "SweepOutcome", "How one law did on one variant.")
      .def_readonly("completed", &SweepOutcome::completed)
      .def_readonly("positive", &SweepOutcome::positive)
      .def_readonly("converged", &SweepOutcome::converged)
      .def_readonly("min_eigenvalue", &SweepOutcome::min_eigenvalue)
      .def_readonly("final_error", &SweepOutcome::final_error)
      .def_readonly("fewest_measured", &SweepOutcome::fewest_measured, "fewest points measured at any step")
      .def_readonly("point_left", &SweepOutcome::point_left, "a point left the image at some step")
      .def_readonly("stop_reason", &SweepOutcome::stop_reason);
  py::class_<SweepSample>(m, "SweepSample")
      .def_readonly("variant", &SweepSample::variant)
      .def_readonly("outcomes", &SweepSample::outcomes, "one per law, in the order of SweepResult.laws");
  py::class_<SweepFractions>(m, "SweepFractions", "Fractions of one law, overall or in one amplitude bin.")
      .def_readonly("samples", &SweepFractions::samples)
      .def_readonly("positive", &SweepFractions::positive)
      .def_readonly("converged", &SweepFractions::converged)
      .def_readonly("stable", &SweepFractions::stable, "positive and converged")
      .def_readonly("point_left", &SweepFractions::point_left, "runs in which a point left the image");
  py::class_<SweepResult>(m, "SweepResult", "What sweep() returns.")
      .def_readonly("scenario", &SweepResult::scenario)
      .def_property_readonly("laws", [](const SweepResult& r) { return law_names(r.laws); })
      .def_readonly("samples", &SweepResult::samples)
      .def_property_readonly("overall", [](const SweepResult& r) {
        py::dict d;
        for (std::size_t l = 0; l < r.laws.size(); ++l) d[py::str(std::string(law_name(r.laws[l])))] = r.overall[l];
        return d;
      }, "law name -> SweepFractions")
      .def_readonly("bin_edges", &SweepResult::bin_edges)
      .def_property_readonly("failures", [](const SweepResult& r) {
        // {law: {failure class: variants}}, the classes of SweepFailure by their names.
        py::dict d;
        for (std::size_t l = 0; l < r.laws.size(); ++l) {
          py::dict classes;
          for (int c = 0; c < kSweepFailureCount; ++c)
            classes[py::str(std::string(failure_name(static_cast<SweepFailure>(c))))] = r.failures[l][static_cast<std::size_t>(c)];
          d[py::str(std::string(law_name(r.laws[l])))] = classes;
        }
        return d;
      }, "{law: {failure class: count}} (none, stopped_too_few_points, ...; sweep-failures.csv)")
      .def_property_readonly("by_amplitude", [](const SweepResult& r) {
        py::dict d;
        for (std::size_t l = 0; l < r.laws.size(); ++l) d[py::str(std::string(law_name(r.laws[l])))] = r.by_amplitude[l];
        return d;
      }, "law name -> list of SweepFractions, one per amplitude bin");

  OptionsBinder<SweepOptions>(m, "SweepOptions", "How the variants of a sweep are drawn (sweep.hpp).")
      .field("samples", &SweepOptions::samples, "variants")
      .field("seed", &SweepOptions::seed, "variant i is drawn from its own generator seeded with (seed, i)")
      .field("threads", &SweepOptions::threads, "0: all cores; the result does not depend on it")
      .field("thresholds", &SweepOptions::thresholds, "wvs.VerifyThresholds")
      .field("max_amplitude", &SweepOptions::max_amplitude, "perturbation scale drawn in [0, max_amplitude]")
      .field("max_direction_angle", &SweepOptions::max_direction_angle, "rad")
      .field("zoom_spread", &SweepOptions::zoom_spread, "focal change scaled by [1 - z, 1 + z]")
      .field("gain_spread", &SweepOptions::gain_spread, "lambda scaled log-uniformly in [1/g, g]")
      .field("shape_min", &SweepOptions::shape_min, "n, m drawn in [shape_min, shape_max]")
      .field("shape_max", &SweepOptions::shape_max, "")
      .field("amplitude_bins", &SweepOptions::amplitude_bins, "bins of the table over [0, max_amplitude]")
      .field("max_steps", &SweepOptions::max_steps, "bound on the steps of each run")
      .finish()
      .def("validate", &SweepOptions::validate);
  m.def(
      "sweep",
      [](py::handle source, const std::optional<SweepOptions>& options, const std::optional<std::string>& out,
         bool plots, const py::kwargs& kwargs) {
        SweepOptions o = options.value_or(SweepOptions{});
        if (!kwargs.empty()) o = py::cast(o).attr("replace")(**kwargs).cast<SweepOptions>();
        return sweep(source, o, out, plots);
      },
      py::arg("scenario"), py::arg("options") = py::none(), py::kw_only(), py::arg("out") = py::none(),
      py::arg("plots") = true,
      "`wvs verify --sweep`: seeded perturbed variants of the scenario, every law on each, on all cores.\n"
      "Options as a wvs.SweepOptions or as keywords (samples=8, seed=1, ...). out: write sweep.csv,\n"
      "sweep-by-amplitude.csv and (plots) sweep-stability.png there. Releases the GIL.");

  m.def(
      "_step_json",
      [](const std::string& request) {
        nlohmann::json response;
        {
          py::gil_scoped_release release;
          response = evaluate_step(parse_json(request));
        }
        return response.dump();
      },
      py::arg("request"), "`wvs step` on JSON text; returns the response as JSON text (wvs.step wraps it).");
}

}  // namespace wvs::python
