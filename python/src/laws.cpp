// The two control laws of core/ (image_based_law.hpp, invariant_law.hpp), their options and their
// output. A Python law holds the const C++ law, its workspace and a measurement of the law's size,
// all built once: compute() copies the caller's arrays into that measurement (3n numbers and n
// flags, no allocation), runs the law, which allocates nothing, and returns the output as fresh
// numpy arrays (copies: a view into the workspace would change under the caller at the next call).
#include <cmath>
#include <limits>
#include <optional>

#include "bindings.hpp"
#include "wvs/control.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"
#include "wvs/io/names.hpp"

namespace wvs::python {
namespace {

/// The fields of LawOptions, shared by both laws' options: adding a member to LawOptions is one
/// line here.
template <typename Options>
void law_option_fields(OptionsBinder<Options>& b) {
  b.field("lambda_", &Options::lambda, "gain lambda of Eq. (7), 1/s (> 0); 'lambda' in C++ and in messages")
      .field("weighting", &Options::weighting, "weight the points (Section III); off: the classic law")
      .field("shape", &Options::shape, "wvs.BellShape n, m of the weight")
      .field("interaction", &Options::interaction,
             "L-hat: InteractionEstimate.current (L(s, Z)), .desired (L(s*, Z*)) or .mean; or its word",
             words_of(kInteractionNames))
      .field("gain_matrix", &Options::gain_matrix,
             "C of Eq. (4): GainMatrix.recomputed ((W L-hat)^+ each call) or .fixed_at_reference ((W* L*)^+)",
             words_of(kGainMatrixNames))
      .field("full_diagnostics", &Options::full_diagnostics,
             "singular values of W L-hat every call (~1.2 us); off (default): the real-time path, NaN singular values")
      .field("control", &Options::control,
             "wvs.ControlOptions: adaptive gain, smooth start, velocity saturation, controlled dof (control.hpp)")
      .field("user_interaction", &Options::user_interaction,
             "L-hat of interaction='user' (vpServo's USER_DEFINED), unweighted: (2n, 6) image-based, (3n, 6) invariant")
      .field("minimum_weighted_points", &Options::minimum_weighted_points,
             "below this many weighted points compute raises InsufficientFeatures (1: graceful; 3: the paper's laws)")
      .field("invariant_fallback", &Options::invariant_fallback,
             "invariant law as S degenerates: InvariantFallback.blend_to_image_based (default) or .none (raise)")
      .field("blend_rcond_low", &Options::blend_rcond_low, "reciprocal condition of S where the blend is all image-based")
      .field("blend_rcond_high", &Options::blend_rcond_high, "reciprocal condition of S where the blend is all invariant")
      .field("blend_weight_low", &Options::blend_weight_low,
             "weight of the min(6, n)-th strongest point below which the blend is all image-based")
      .field("blend_weight_high", &Options::blend_weight_high,
             "weight of the min(6, n)-th strongest point above which the invariant law keeps its full share")
      .field("inverse", &Options::inverse, "TaskInverse.pseudo ((W L-hat)^+ W, Eq. 9) or .continuous (Mansard et al.)",
             words_of(kTaskInverseNames))
      .field("max_transition_points", &Options::max_transition_points,
             "continuous inverse: points in transition that branch the sum (2^k terms), in [0, 16]")
      .field("inverse_damping", &Options::inverse_damping,
             "continuous inverse: a subset is damped where a singular value is below this times its largest, in [0, 1)");
}

/// Options without a gain: a gain moves a robot, so a Python caller chooses it (lambda_), as a
/// `wvs step` request must ("lambda"). NaN until set; a law refuses it (`require_gain`).
template <typename Options>
Options without_gain() {
  Options o;
  o.lambda = std::numeric_limits<double>::quiet_NaN();
  return o;
}

/// @throws wvs::InvalidInput("lambda_") if the options have no gain.
template <typename Options>
void require_gain(const Options& o) {
  if (std::isnan(o.lambda))
    throw InvalidInput("lambda_", "a gain > 0 (1/s), chosen by the caller: there is no default", "none");
}

/// The wvs.Camera a Python object holds, by reference.
const Camera& camera_of(py::handle camera) {
  try {
    return py::cast<const Camera&>(camera);
  } catch (const py::cast_error&) {
    throw InvalidInput("camera", "a wvs.Camera or None", py::repr(camera.get_type()).cast<std::string>());
  }
}

/// What compute() returns.
struct ComputeResult {
  py::array_t<double> v_c;            // (6,)
  py::array_t<double> weights;        // (n,)
  py::array_t<double> feature_error;  // (rows_per_point * n,)
  py::array_t<double> task_error;     // (6,)
  LawDiagnostics diagnostics;
};

/// A law plus its workspace and measurement: Pinocchio's Model/Data, as the C++ API.
template <typename Law>
class BoundLaw {
 public:
  template <typename Options>
  BoundLaw(const Options& options, ReferenceFeatures reference)
      : law_(options, std::move(reference)),
        ws_(law_.make_workspace()),
        measurement_(FeatureMeasurement::of_size(law_.size())) {}

  const Law& law() const { return law_; }

  ComputeResult compute(const DoubleArray& pixels, const std::optional<DoubleArray>& depths, py::handle camera,
                        const std::optional<BoolArray>& measured, const std::optional<DoubleArray>& s_star_dot,
                        std::optional<double> t) {
    const Eigen::Index n = law_.size();
    // The smooth start's time (control.hpp); the workspace keeps d(0) from the call at t = 0.
    if (t) ws_.control.t = *t;
    const auto p = points_view<2>(pixels, "pixels", n);
    measurement_.pixels = p;
    if (measured) {
      if (measured->ndim() != 1 || measured->shape(0) != n)
        throw InvalidInput("measured", "a boolean array of shape (" + std::to_string(n) + ",)",
                           "shape " + shape_text(*measured));
      const bool* flags = measured->data();
      for (Eigen::Index i = 0; i < n; ++i) measurement_.measured(i) = flags[i];
    } else {
      // A NaN row is a point not measured; half a NaN row is a mistake, not a missing point.
      for (Eigen::Index i = 0; i < n; ++i) {
        const bool u_nan = std::isnan(p(0, i)), v_nan = std::isnan(p(1, i));
        if (u_nan != v_nan)
          throw InvalidInput("pixels[" + std::to_string(i) + "]", "u and v both numbers or both NaN",
                             u_nan ? "u NaN" : "v NaN");
        measurement_.measured(i) = !u_nan;
      }
    }
    if (depths)
      measurement_.depths = vector_view(*depths, "depths", n);
    else
      measurement_.depths.setConstant(std::numeric_limits<double>::quiet_NaN());
    std::optional<Eigen::Map<const Eigen::VectorXd>> rates;
    if (s_star_dot) rates.emplace(vector_view(*s_star_dot, "s_star_dot"));
    // The camera by reference, not converted into a std::optional copy (that cost ~0.9 us a call).
    const Camera& current = camera.is_none() ? law_.reference().camera : camera_of(camera);
    const LawOutput& out =
        law_.compute(current, measurement_, ws_,
                     rates ? std::optional<Eigen::Ref<const Eigen::VectorXd>>(*rates) : std::nullopt);
    return {to_numpy(out.v_c), to_numpy(out.weights), to_numpy(out.feature_error), to_numpy(out.task_error),
            out.diagnostics};
  }

  /// The smooth start's state (ControlState): the time of the next call and d(0).
  ControlState& control_state() { return ws_.control; }

  /// The workspace's interaction matrix W L-hat of the last call (k x 6, a copy).
  Eigen::MatrixXd WL_hat() const { return ws_.WL_hat(); }
  typename Law::Workspace& workspace() { return ws_; }

 private:
  const Law law_;
  typename Law::Workspace ws_;
  FeatureMeasurement measurement_;
};

ReferenceFeatures make_reference(const Camera& camera, const DoubleArray& pixels, const DoubleArray& depths) {
  ReferenceFeatures r;
  r.camera = camera;
  r.pixels = points_view<2>(pixels, "pixels");
  r.depths = vector_view(depths, "depths", r.pixels.cols());
  r.validate();
  return r;
}

const char* kComputeDoc =
    "One iteration of the law (Eq. 9): weights, stacks, interaction matrix, twist.\n\n"
    "pixels: (n, 2) float array, row i = (u_i, v_i) in pixels (the C++ 2 x n transposed; a\n"
    "  C-contiguous float64 array is read in place). A NaN row is a point not measured.\n"
    "depths: (n,) estimated Z_i (m) for L-hat current or mean; read only where measured.\n"
    "measured: optional (n,) bool mask; rows not measured are then never read (NaN or not).\n"
    "camera: the current camera (zoom); default the reference camera. Positional in a hot loop:\n"
    "  a keyword argument costs about 1 us a call.\n"
    "s_star_dot: optional feed-forward rate of s* (rows_per_point * n).\n"
    "t: optional time since the run began (s), read by the smooth start only; the call at t = 0\n"
    "  (or the first call) keeps d(0) in the law (see smooth_start_initial).\n"
    "Returns a LawOutput (v_c, weights, feature_error, task_error: new arrays; diagnostics).\n"
    "Raises wvs.InvalidInput naming the field (points[i].u, points[i].Z, pixels, depths, ...),\n"
    "wvs.InsufficientFeatures if too few points carry weight, wvs.DegenerateConfiguration.";

template <typename Law, typename Options>
py::class_<BoundLaw<Law>> bind_law(py::module_& m, const char* name, const char* doc) {
  using Bound = BoundLaw<Law>;
  py::class_<Bound> cls(m, name, doc);
  cls.def(py::init([](const ReferenceFeatures& reference, const std::optional<Options>& options,
                      const py::kwargs& kwargs) {
            Options o = options.value_or(without_gain<Options>());
            if (!kwargs.empty()) o = py::cast(o).attr("replace")(**kwargs).template cast<Options>();
            require_gain(o);
            return std::make_unique<Bound>(o, reference);
          }),
          py::arg("reference"), py::arg("options") = py::none(),
          "The law of `reference` (wvs.Reference) with `options`, or with keyword options on top\n"
          "(lambda_=0.5, weighting=True, ...). The gain lambda_ has no default: give it. Raises\n"
          "wvs.InvalidInput for bad options or reference, lambda_ \"none\" without a gain.")
      // camera may be positional: any keyword costs about 1 us a call in pybind11 2.10 (each
      // parameter is then looked up by name), 3 times the C++ law at n = 4 (docs/python.md).
      .def("compute", &Bound::compute, py::arg("pixels"), py::arg("depths") = py::none(),
           py::arg("camera") = py::none(), py::kw_only(), py::arg("measured") = py::none(),
           py::arg("s_star_dot") = py::none(), py::arg("t") = py::none(), kComputeDoc)
      .def_property(
          "smooth_start_initial",
          [](Bound& b) -> std::optional<Vector6d> { return b.control_state().initial; },
          [](Bound& b, const std::optional<Vector6d>& initial) { b.control_state().initial = initial; },
          "d(0) of the smooth start (6,), or None before the first call: set it to resume a run\n"
          "(as `wvs step` passes smooth_start.initial back and forth)")
      .def_property_readonly("size", [](const Bound& b) { return b.law().size(); }, "number of points n")
      .def_property_readonly("options", [](const Bound& b) { return b.law().options(); }, "a copy of the options")
      .def_property_readonly("reference", [](const Bound& b) { return b.law().reference(); })
      .def_property_readonly("WL_star", [](const Bound& b) { return Eigen::MatrixXd(b.law().WL_star()); },
                             "W* L* at the reference (k x 6)")
      .def_property_readonly("C_star", [](const Bound& b) { return Eigen::MatrixXd(b.law().C_star()); },
                             "C* = (W* L*)^+ (6 x k)")
      .def_property_readonly("WL_hat", &Bound::WL_hat, "W L-hat of the last compute (k x 6, a copy)");
  return cls;
}

}  // namespace

void bind_laws(py::module_& m) {
  bind_enum(m, "InteractionEstimate", kInteractionNames,
            "Which interaction matrix L-hat the law uses (current L(s, Z), desired L(s*, Z*), mean).");
  bind_enum(m, "TaskInverse", kTaskInverseNames,
            "The inverse of Eq. (9): pseudo ((W L-hat)^+ W) or continuous (Mansard, Remazeilles, Chaumette 2009).");
  bind_enum(m, "LawMode", kLawModeNames,
            "Which mode the law ran in: nominal, degraded (rank < 6), blended or image_based (invariant law).");
  py::enum_<InvariantFallback>(m, "InvariantFallback", "What the invariant law does as S degenerates.")
      .value("none", InvariantFallback::kNone)
      .value("blend_to_image_based", InvariantFallback::kBlendToImageBased);
  bind_enum(m, "GainMatrix", kGainMatrixNames,
            "How C of Eq. (4) is chosen: recomputed (W L-hat)^+ or fixed_at_reference (W* L*)^+.");

  OptionsBinder<AdaptiveGain> adaptive(m, "AdaptiveGain",
                                       "lambda(x) = a exp(-b x) + c at x = ||e||_inf, vpAdaptiveGain's semantics:\n"
                                       "a = at_zero - at_infinity, b = slope_at_zero / a, c = at_infinity.");
  adaptive.field("at_zero", &AdaptiveGain::at_zero, "lambda(0), 1/s")
      .field("at_infinity", &AdaptiveGain::at_infinity, "lambda(inf), 1/s")
      .field("slope_at_zero", &AdaptiveGain::slope_at_zero, "lambda'(0) in ViSP's sign convention");
  adaptive.finish()
      .def("__call__", &AdaptiveGain::operator(), py::arg("x"), "lambda(x) for x = ||e||_inf >= 0")
      .def("validate", [](const AdaptiveGain& g) { g.validate(); }, "Raises wvs.InvalidInput naming the bad field.");
  OptionsBinder<SmoothStart> smooth(m, "SmoothStart",
                                    "vpServo::computeControlLaw(t): v = -lambda (d - d(0) exp(-mu t)) + v_ff.");
  smooth.field("mu", &SmoothStart::mu, "1/s, > 0 (vpServo's default 4)");
  smooth.finish().def("validate", [](const SmoothStart& g) { g.validate(); }, "Raises wvs.InvalidInput naming the bad field.");
  OptionsBinder<ControlOptions> control(m, "ControlOptions",
                                        "The options of ViSP's vpServo and Corke's toolbox, applied after Eq. (9).");
  control.field("adaptive_gain", &ControlOptions::adaptive_gain, "wvs.AdaptiveGain, or None: the constant lambda_")
      .field("smooth_start", &ControlOptions::smooth_start, "wvs.SmoothStart, or None: off")
      .field("max_velocity", &ControlOptions::max_velocity,
             "(6,) bounds on |v_i| (m/s, rad/s): the whole twist scaled (vpRobot::saturateVelocities), or None")
      .field("controlled_dof", &ControlOptions::controlled_dof,
             "(6,) bools: the dof (vx, vy, vz, wx, wy, wz) the law controls (vpServo::setCameraDoF)");
  control.finish().def("validate", [](const ControlOptions& c) { c.validate(); }, "Raises wvs.InvalidInput naming the bad field.");

  OptionsBinder<LawOptions> law_options(m, "LawOptions",
                                        "Options of every law (the invariant law's: InvariantLawOptions).");
  law_option_fields(law_options);
  law_options.finish(without_gain<LawOptions>()).def("validate", &LawOptions::validate, "Raises wvs.InvalidInput naming the bad field.");
  m.attr("InvariantLawOptions") = m.attr("LawOptions");

  OptionsBinder<ImageBasedLawOptions> image_options(m, "ImageBasedLawOptions",
                                                    "Options of the image-based law: LawOptions and exact_weight_rate.");
  law_option_fields(image_options);
  image_options.field("exact_weight_rate", &ImageBasedLawOptions::exact_weight_rate,
                      "Eq. (8) instead of Eq. (9): keep the term C W-dot (s - s*) (weighting only)");
  image_options.finish(without_gain<ImageBasedLawOptions>()).def("validate", [](const ImageBasedLawOptions& o) { o.validate(); },
                             "Raises wvs.InvalidInput naming the bad field.");

  py::class_<ReferenceFeatures>(m, "Reference",
                                "The reference (desired) image: the camera K* that took it, the pixels p_i*\n"
                                "((n, 2), row i = (u_i*, v_i*)) and the depths Z_i* > 0 (n,), metres.")
      .def(py::init(&make_reference), py::arg("camera"), py::arg("pixels"), py::arg("depths"),
           "Raises wvs.InvalidInput naming the field (points[i].Z_ref, a point outside the image, sizes).")
      .def_readonly("camera", &ReferenceFeatures::camera)
      .def_property_readonly("pixels", [](const ReferenceFeatures& r) { return to_numpy_points(r.pixels); },
                             "(n, 2), a copy")
      .def_property_readonly("depths", [](const ReferenceFeatures& r) { return to_numpy(r.depths); }, "(n,), a copy")
      .def("__len__", [](const ReferenceFeatures& r) { return r.pixels.cols(); });

  py::class_<LawDiagnostics>(m, "LawDiagnostics", "What a law reports along with the twist.")
      .def_readonly("measured_points", &LawDiagnostics::measured_points, "points inside the image")
      .def_readonly("weighted_points", &LawDiagnostics::weighted_points, "points whose weight is positive")
      .def_readonly("weight_log_scale", &LawDiagnostics::weight_log_scale,
                    "s > 0: every point near a border, the weights rescaled by exp(s) so as not to underflow "
                    "(rescale_faded_weights, weight.hpp); 0 otherwise")
      .def_readonly("rank", &LawDiagnostics::rank, "numerical rank of W L-hat")
      .def_readonly("smallest_singular_value", &LawDiagnostics::smallest_singular_value,
                    "of W L-hat; NaN on the real-time path (full_diagnostics off)")
      .def_readonly("largest_singular_value", &LawDiagnostics::largest_singular_value)
      .def_readonly("condition_number", &LawDiagnostics::condition_number)
      .def_readonly("weights_effective", &LawDiagnostics::weights_effective,
                    "False when W L-hat is square in effect (e.g. three points): the weights then do nothing")
      .def_readonly("gain_condition_number", &LawDiagnostics::gain_condition_number,
                    "of C W L-hat (C fixed), 1 otherwise")
      .def_readonly("S_condition_number", &LawDiagnostics::S_condition_number,
                    "invariant law: condition number of S (Eq. 11); NaN otherwise")
      .def_readonly("gain", &LawDiagnostics::gain, "the gain used (1/s): lambda_, or the adaptive gain at ||e||_inf")
      .def_readonly("saturation_scale", &LawDiagnostics::saturation_scale,
                    "the factor the saturation scaled the twist by (1: within bounds)")
      .def_readonly("mode", &LawDiagnostics::mode, "wvs.LawMode: nominal, degraded, blended, image_based")
      .def_readonly("controlled_dof", &LawDiagnostics::controlled_dof, "dof the twist servos (rank of the task solved)")
      .def_readonly("invariant_blend", &LawDiagnostics::invariant_blend,
                    "invariant law blending: the share of the invariant law in the twist; NaN otherwise")
      .def_readonly("inverse_terms", &LawDiagnostics::inverse_terms, "continuous inverse: subsets summed")
      .def_readonly("inverse_transition_points", &LawDiagnostics::inverse_transition_points,
                    "continuous inverse: points in transition (0 < weight < 1)")
      .def_readonly("inverse_rounded_points", &LawDiagnostics::inverse_rounded_points,
                    "continuous inverse: points rounded by the cap (> 0: an approximation)")
      .def(
          "as_dict",
          [](py::handle self) {
            py::dict d;
            for (const char* k :
                 {"measured_points", "weighted_points", "weight_log_scale", "rank", "smallest_singular_value",
                  "largest_singular_value", "condition_number", "weights_effective", "gain_condition_number",
                  "S_condition_number", "gain", "saturation_scale", "controlled_dof", "invariant_blend",
                  "inverse_terms", "inverse_transition_points", "inverse_rounded_points"})
              d[k] = self.attr(k);
            d["mode"] = std::string(name_of(kLawModeNames, self.cast<const LawDiagnostics&>().mode));
            return d;
          },
          "The fields as a dict (the keys of `wvs step`'s diagnostics).")
      .def("__repr__", [](py::handle self) {
        return "LawDiagnostics(" + py::repr(self.attr("as_dict")()).cast<std::string>() + ")";
      });

  py::class_<ComputeResult>(m, "LawOutput", "What compute() returns: new arrays, owned by the caller.")
      .def_readonly("v_c", &ComputeResult::v_c, "camera twist (vx, vy, vz, wx, wy, wz), m/s and rad/s")
      .def_readonly("weights", &ComputeResult::weights, "gamma_uv per point (0 where not measured)")
      .def_readonly("feature_error", &ComputeResult::feature_error,
                    "s - s*, stacked (2 rows per point, 3 for the invariant law; 0 where not measured)")
      .def_readonly("task_error", &ComputeResult::task_error, "e = C W (s - s*), Eq. (4)")
      .def_readonly("diagnostics", &ComputeResult::diagnostics);

  bind_law<ImageBasedLaw, ImageBasedLawOptions>(
      m, "ImageBasedLaw",
      "The weighted image-based law of Section III (Eq. 9 on s = stacked normalized points, W = diag(gamma_uv)).\n"
      "With weighting off: the classic law of ViSP's vpServo.");
  bind_law<InvariantLaw, LawOptions>(
      m, "InvariantLaw",
      "The weighted invariant (intrinsics-free) law of Section IV (Eq. 10-17): s = q_1..q_n, 3 rows per point.")
      .def(
          "reference_rate",
          [](BoundLaw<InvariantLaw>& b, const DoubleArray& weights, const DoubleArray& weights_rate) {
            const Eigen::Index n = b.law().size();
            Eigen::VectorXd s_star_dot(3 * n);
            b.law().reference_rate(vector_view(weights, "weights", n), vector_view(weights_rate, "weights_rate", n),
                                   b.workspace(), s_star_dot);
            return to_numpy(s_star_dot);
          },
          py::arg("weights"), py::arg("weights_rate"),
          "The rate of s* (Eq. 17) when the weights change (3n), to feed forward through s_star_dot.");
}

}  // namespace wvs::python
