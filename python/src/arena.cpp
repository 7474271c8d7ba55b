// The arena's laws (wvs/arena/, docs/arena.md) in Python: wvs.ArenaLaw, built by name through the
// simulator's law factory (ServoLaw) so that Python runs the very law of `wvs simulate`.
#include <limits>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "wvs/camera.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/servo_law.hpp"

namespace wvs::python {
namespace {

struct ArenaOutput {
  py::array_t<double> v_c, weights, feature_error;
  LawDiagnostics diagnostics;
  py::dict solver;  // the QP's or the predictive law's own diagnostics
};

class ArenaLaw {
 public:
  ArenaLaw(const std::string& name, const ReferenceFeatures& reference, const LawSettings& settings)
      : kind_(kind_of(name)), law_(kind_, settings, reference), ws_(law_.make_workspace()),
        measurement_(FeatureMeasurement::of_size(law_.size())), camera_(reference.camera) {}

  ArenaOutput compute(const DoubleArray& pixels, const std::optional<DoubleArray>& depths,
                      const std::optional<Camera>& camera) {
    const int n = law_.size();
    measurement_.pixels = points_view<2>(pixels, "pixels", n);
    for (int i = 0; i < n; ++i) {
      const bool u_nan = std::isnan(measurement_.pixels(0, i)), v_nan = std::isnan(measurement_.pixels(1, i));
      if (u_nan != v_nan)
        throw InvalidInput("pixels[" + std::to_string(i) + "]", "u and v both numbers or both NaN",
                           u_nan ? "u NaN" : "v NaN");
      measurement_.measured(i) = !u_nan;
    }
    if (depths) measurement_.depths = vector_view(*depths, "depths", n);
    else measurement_.depths.setConstant(std::numeric_limits<double>::quiet_NaN());
    const LawOutput& out = law_.compute(camera ? *camera : camera_, measurement_, ws_);
    ArenaOutput result{to_numpy(out.v_c), to_numpy(out.weights), to_numpy(out.feature_error), out.diagnostics, {}};
#ifdef WVS_WITH_ARENA
    if (const auto* qp = std::get_if<VisibilityQpLaw::Workspace>(&ws_)) {
      result.solver["constraints"] = qp->qp.constraints;
      result.solver["active_constraints"] = qp->qp.active_constraints;
      result.solver["solved_qp"] = qp->qp.solved_qp;
      result.solver["slack_used"] = qp->qp.slack_used;
      result.solver["max_slack"] = qp->qp.max_slack;
    }
    if (const auto* mpc = std::get_if<PredictiveLaw::Workspace>(&ws_)) {
      result.solver["status"] = mpc->predictive.status;
      result.solver["message"] = mpc->predictive.message;
      result.solver["evaluations"] = mpc->predictive.evaluations;
      result.solver["max_violation"] = mpc->predictive.max_violation;
      result.solver["active_constraints"] = mpc->predictive.active_constraints;
      result.solver["feasible"] = mpc->predictive.feasible;
    }
#endif
    return result;
  }

  std::string name() const { return std::string(law_name(kind_)); }
  int size() const { return law_.size(); }

 private:
  static LawKind kind_of(const std::string& name) {
    const auto kind = parse_law_name(name);
    if (!kind || !is_arena(*kind))
      throw InvalidInput("law", "one of qp-visibility, weighted-qp-visibility, mpc-visibility, weighted-mpc-visibility",
                         "'" + name + "'");
    return *kind;
  }
  LawKind kind_;
  ServoLaw law_;
  ServoLaw::Workspace ws_;
  FeatureMeasurement measurement_;
  Camera camera_;
};

}  // namespace

void bind_arena(py::module_& m) {
  m.attr("arena_available") = arena_available();
  py::class_<ArenaOutput>(m, "ArenaOutput", "What ArenaLaw.compute returns: new arrays, and the solver's diagnostics.")
      .def_readonly("v_c", &ArenaOutput::v_c)
      .def_readonly("weights", &ArenaOutput::weights)
      .def_readonly("feature_error", &ArenaOutput::feature_error)
      .def_readonly("diagnostics", &ArenaOutput::diagnostics)
      .def_readonly("solver", &ArenaOutput::solver);
  py::class_<ArenaLaw>(m, "ArenaLaw",
                       "An arena law (docs/arena.md) by name: qp-visibility, weighted-qp-visibility,\n"
                       "mpc-visibility or weighted-mpc-visibility, as `wvs simulate --laws` runs it\n"
                       "(graceful degradation on).")
      .def(py::init([](const std::string& name, const ReferenceFeatures& reference, double lambda_, double n, double m_,
                       double margin, double band, double gain, double regularization, int prediction_horizon,
                       int control_horizon, double period, double velocity_weight, double mpc_margin,
                       bool reference_trajectory) {
             LawSettings settings;
             settings.lambda = lambda_;
             settings.shape = {n, m_};
             settings.full_diagnostics = false;
             settings.qp.visibility = {margin, band, gain};
             settings.qp.regularization = regularization;
             settings.predictive.prediction_horizon = prediction_horizon;
             settings.predictive.control_horizon = control_horizon;
             settings.predictive.period = period;
             settings.predictive.velocity_weight = velocity_weight;
             settings.predictive.margin = mpc_margin;
             settings.predictive.reference_trajectory = reference_trajectory;
             return std::make_unique<ArenaLaw>(name, reference, settings);
           }),
           py::arg("name"), py::arg("reference"), py::kw_only(), py::arg("lambda_"), py::arg("n") = BellShape{}.n,
           py::arg("m") = BellShape{}.m, py::arg("margin") = VisibilityConstraint{}.margin,
           py::arg("band") = VisibilityConstraint{}.band, py::arg("gain") = VisibilityConstraint{}.gain,
           py::arg("regularization") = VisibilityQpLawOptions{}.regularization,
           py::arg("prediction_horizon") = PredictiveLawOptions{}.prediction_horizon,
           py::arg("control_horizon") = PredictiveLawOptions{}.control_horizon,
           py::arg("period") = PredictiveLawOptions{}.period,
           py::arg("velocity_weight") = PredictiveLawOptions{}.velocity_weight,
           py::arg("mpc_margin") = PredictiveLawOptions{}.margin,
           py::arg("reference_trajectory") = PredictiveLawOptions{}.reference_trajectory,
           "lambda_ is required (no default gain; the mpc laws read it only with reference_trajectory,\n"
           "which makes it track s* + exp(-lambda t) (s - s*); otherwise its gain is its horizon).\n"
           "Raises wvs.InvalidInput naming the bad option, or 'law' in a build without the arena (no ViSP).")
      .def("compute", &ArenaLaw::compute, py::arg("pixels"), py::arg("depths") = py::none(),
           py::arg("camera") = py::none(),
           "pixels (n, 2), NaN rows not measured; depths (n,); camera: default the reference camera.")
      .def_property_readonly("name", &ArenaLaw::name)
      .def_property_readonly("size", &ArenaLaw::size);
}

}  // namespace wvs::python
