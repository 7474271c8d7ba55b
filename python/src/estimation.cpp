// The depth estimators of wvs::estimation (analysis/estimation/include/wvs/estimation/): from an
// object model (pose by Ceres' TinySolver) or from the camera's motion (inverse depths over a
// window), and the caller-side fallback. Measurement problems never raise: the result's status
// says why it is not usable, as in C++; bad options raise wvs.InvalidInput. The estimators keep the
// GIL: they are not thread-safe (one per loop), and holding it is what stops two Python threads
// from running the same one at once; an estimate takes tens of microseconds.
#include <cmath>

#include "bindings.hpp"
#include "wvs/estimation/depth_estimation.hpp"

namespace wvs::python {
namespace {

/// A measurement from (n, 2) pixels (NaN rows not measured, or an explicit mask) and optional depths.
FeatureMeasurement make_measurement(const DoubleArray& pixels, const std::optional<BoolArray>& measured,
                                    Eigen::Index n) {
  const auto p = points_view<2>(pixels, "pixels", n);
  FeatureMeasurement measurement = FeatureMeasurement::of_size(static_cast<int>(p.cols()));
  measurement.pixels = p;
  if (measured) {
    if (measured->ndim() != 1 || measured->shape(0) != p.cols())
      throw InvalidInput("measured", "a boolean array of shape (" + std::to_string(p.cols()) + ",)",
                         "shape " + shape_text(*measured));
    for (Eigen::Index i = 0; i < p.cols(); ++i) measurement.measured(i) = measured->data()[i];
  } else {
    for (Eigen::Index i = 0; i < p.cols(); ++i) measurement.measured(i) = !std::isnan(p(0, i)) && !std::isnan(p(1, i));
  }
  return measurement;
}

py::array_t<bool> mask_to_numpy(const MeasuredMask& mask) {
  py::array_t<bool> a(mask.size());
  for (Eigen::Index i = 0; i < mask.size(); ++i) a.mutable_at(i) = mask(i);
  return a;
}


}  // namespace

void bind_estimation(py::module_& m) {
  py::enum_<DepthStatus>(m, "DepthStatus", "What happened in one depth estimate (see DepthEstimate.usable).")
      .value("converged", DepthStatus::kConverged)
      .value("kept_previous", DepthStatus::kKeptPrevious)
      .value("too_few_points", DepthStatus::kTooFewPoints)
      .value("too_many_outliers", DepthStatus::kTooManyOutliers)
      .value("non_finite_measurement", DepthStatus::kNonFiniteMeasurement)
      .value("point_behind_camera", DepthStatus::kPointBehindCamera)
      .value("no_parallax", DepthStatus::kNoParallax)
      .value("degenerate_configuration", DepthStatus::kDegenerateConfiguration)
      .value("no_convergence", DepthStatus::kNoConvergence)
      .value("residual_too_large", DepthStatus::kResidualTooLarge)
      .value("size_mismatch", DepthStatus::kSizeMismatch)
      .value("non_finite_initial_pose", DepthStatus::kNonFiniteInitialPose)
      .value("non_finite_result", DepthStatus::kNonFiniteResult);
  const std::vector<std::pair<std::string, RobustLoss>> losses{
      {"none", RobustLoss::kNone}, {"huber", RobustLoss::kHuber}, {"cauchy", RobustLoss::kCauchy}};
  py::enum_<RobustLoss>(m, "RobustLoss", "The robust loss on each point's squared reprojection error.")
      .value("none", RobustLoss::kNone)
      .value("huber", RobustLoss::kHuber)
      .value("cauchy", RobustLoss::kCauchy);
  py::enum_<PoseInitialisation>(m, "PoseInitialisation", "How the model-based pose was initialised.")
      .value("none", PoseInitialisation::kNone)
      .value("warm_start", PoseInitialisation::kWarmStart)
      .value("given", PoseInitialisation::kGiven)
      .value("dlt", PoseInitialisation::kDlt)
      .value("homography", PoseInitialisation::kHomography)
      .value("posit", PoseInitialisation::kPosit);
  py::enum_<DepthOrigin>(m, "DepthOrigin", "Where the depth handed to the law came from.")
      .value("estimated", DepthOrigin::kEstimated)
      .value("last_good", DepthOrigin::kLastGood)
      .value("reference", DepthOrigin::kReference);

  OptionsBinder<ModelBasedDepthOptions>(m, "ModelBasedDepthOptions", "Options of the model-based estimator.")
      .field("loss", &ModelBasedDepthOptions::loss, "RobustLoss or its word", losses)
      .field("loss_scale_px", &ModelBasedDepthOptions::loss_scale_px, "pixels")
      .field("inlier_threshold_px", &ModelBasedDepthOptions::inlier_threshold_px, "pixels")
      .field("max_outlier_fraction", &ModelBasedDepthOptions::max_outlier_fraction, "")
      .field("max_rms_px", &ModelBasedDepthOptions::max_rms_px, "pixels")
      .field("min_depth", &ModelBasedDepthOptions::min_depth, "metres")
      .field("max_iterations", &ModelBasedDepthOptions::max_iterations, "")
      .field("function_tolerance", &ModelBasedDepthOptions::function_tolerance, "")
      .field("parameter_tolerance", &ModelBasedDepthOptions::parameter_tolerance, "")
      .field("gradient_tolerance", &ModelBasedDepthOptions::gradient_tolerance, "")
      .field("warm_start", &ModelBasedDepthOptions::warm_start, "")
      .field("warm_start_max_rms_px", &ModelBasedDepthOptions::warm_start_max_rms_px, "pixels")
      .field("planarity_tolerance", &ModelBasedDepthOptions::planarity_tolerance, "")
      .finish()
      .def("validate", &ModelBasedDepthOptions::validate);

  OptionsBinder<ModelFreeDepthOptions>(m, "ModelFreeDepthOptions", "Options of the model-free estimator.")
      .field("window", &ModelFreeDepthOptions::window, "frames kept, the current one included (>= 2)")
      .field("keyframe_spacing", &ModelFreeDepthOptions::keyframe_spacing, "metres; 0 keeps every frame")
      .field("loss", &ModelFreeDepthOptions::loss, "RobustLoss or its word", losses)
      .field("loss_scale_px", &ModelFreeDepthOptions::loss_scale_px, "pixels")
      .field("inlier_threshold_px", &ModelFreeDepthOptions::inlier_threshold_px, "pixels")
      .field("max_rms_px", &ModelFreeDepthOptions::max_rms_px, "pixels")
      .field("min_baseline", &ModelFreeDepthOptions::min_baseline, "metres")
      .field("min_parallax_px", &ModelFreeDepthOptions::min_parallax_px, "pixels")
      .field("pixel_noise_px", &ModelFreeDepthOptions::pixel_noise_px, "pixels")
      .field("max_relative_uncertainty", &ModelFreeDepthOptions::max_relative_uncertainty, "sigma_Z / Z")
      .field("min_points", &ModelFreeDepthOptions::min_points, "")
      .field("min_depth", &ModelFreeDepthOptions::min_depth, "metres")
      .field("max_depth", &ModelFreeDepthOptions::max_depth, "metres")
      .field("max_iterations", &ModelFreeDepthOptions::max_iterations, "")
      .field("function_tolerance", &ModelFreeDepthOptions::function_tolerance, "")
      .field("parameter_tolerance", &ModelFreeDepthOptions::parameter_tolerance, "")
      .field("gradient_tolerance", &ModelFreeDepthOptions::gradient_tolerance, "")
      .field("warm_start", &ModelFreeDepthOptions::warm_start, "")
      .field("filter", &ModelFreeDepthOptions::filter, "Kalman filter of each inverse depth over time")
      .field("process_noise", &ModelFreeDepthOptions::process_noise, "relative, per step")
      .finish()
      .def("validate", &ModelFreeDepthOptions::validate);

  OptionsBinder<DepthFallbackOptions>(m, "DepthFallbackOptions", "Options of DepthFallback.")
      .field("max_age", &DepthFallbackOptions::max_age, "steps after which a last good depth is too old")
      .finish()
      .def("validate", &DepthFallbackOptions::validate);

  py::class_<DepthEstimate>(m, "DepthEstimate", "What every depth estimate reports (Ceres' Summary in spirit).")
      .def_readonly("status", &DepthEstimate::status)
      .def_readonly("reason", &DepthEstimate::reason, "one line; empty when converged")
      .def_property_readonly("depths", [](const DepthEstimate& e) { return to_numpy(e.depths); },
                             "(n,) Z_i in metres, current camera frame; 0 where not has_depth, never NaN")
      .def_property_readonly("has_depth", [](const DepthEstimate& e) { return mask_to_numpy(e.has_depth); })
      .def_readonly("points_used", &DepthEstimate::points_used)
      .def_readonly("outliers", &DepthEstimate::outliers)
      .def_readonly("iterations", &DepthEstimate::iterations)
      .def_readonly("initial_rms_px", &DepthEstimate::initial_rms_px)
      .def_readonly("rms_px", &DepthEstimate::rms_px)
      .def_readonly("inlier_rms_px", &DepthEstimate::inlier_rms_px)
      .def_readonly("warm_started", &DepthEstimate::warm_started)
      .def_readonly("solve_time_s", &DepthEstimate::solve_time_s)
      .def_property_readonly("usable", &DepthEstimate::usable)
      .def("brief", &DepthEstimate::brief)
      .def("__repr__", [](const DepthEstimate& e) { return "DepthEstimate(" + e.brief() + ")"; });
  py::class_<ModelBasedDepthResult, DepthEstimate>(m, "ModelBasedDepthResult")
      .def_readonly("cMo", &ModelBasedDepthResult::cMo, "estimated pose of the object (valid when usable)")
      .def_readonly("initialisation", &ModelBasedDepthResult::initialisation);
  py::class_<ModelFreeDepthResult, DepthEstimate>(m, "ModelFreeDepthResult")
      .def_readonly("frames", &ModelFreeDepthResult::frames)
      .def_readonly("baseline", &ModelFreeDepthResult::baseline, "metres")
      .def_property_readonly("parallax_px", [](const ModelFreeDepthResult& r) { return to_numpy(r.parallax_px); })
      .def_property_readonly("relative_uncertainty",
                             [](const ModelFreeDepthResult& r) { return to_numpy(r.relative_uncertainty); })
      .def_readonly("kept_previous", &ModelFreeDepthResult::kept_previous);

  py::class_<ModelBasedDepthEstimator>(m, "ModelBasedDepthEstimator",
                                       "Depths from the pose of an object of known geometry; keeps the last pose\n"
                                       "for the warm start (one estimator per loop).")
      .def(py::init([](const DoubleArray& model, const std::optional<ModelBasedDepthOptions>& options) {
             return ModelBasedDepthEstimator(options.value_or(ModelBasedDepthOptions{}),
                                             Eigen::Matrix3Xd(points_view<3>(model, "model")));
           }),
           py::arg("model"), py::arg("options") = py::none(),
           "model: (n, 3) object points o_P_i (metres), row i for image point i.")
      .def_property_readonly("size", &ModelBasedDepthEstimator::size)
      .def(
          "estimate",
          [](ModelBasedDepthEstimator& e, const Camera& camera, const DoubleArray& pixels,
             const std::optional<BoolArray>& measured, const std::optional<Pose>& cprevMc) {
            const FeatureMeasurement measurement = make_measurement(pixels, measured, e.size());
            return e.estimate(camera, measurement, cprevMc);
          },
          py::arg("camera"), py::arg("pixels"), py::kw_only(), py::arg("measured") = py::none(),
          py::arg("cprevMc") = py::none(),
          "One estimate. pixels (n, 2), NaN rows (or measured False) not measured; cprevMc: the camera's\n"
          "displacement since the last call (e.g. wvs.exp_se3(v_c * dt)). Never raises on a measurement problem.")
      .def(
          "estimate_from",
          [](ModelBasedDepthEstimator& e, const Camera& camera, const DoubleArray& pixels, const Pose& cMo_initial,
             const std::optional<BoolArray>& measured) {
            const FeatureMeasurement measurement = make_measurement(pixels, measured, e.size());
            return e.estimate_from(camera, measurement, cMo_initial);
          },
          py::arg("camera"), py::arg("pixels"), py::arg("cMo_initial"), py::kw_only(), py::arg("measured") = py::none(),
          "Estimate from an explicit initial pose.")
      .def_property_readonly("last_pose", &ModelBasedDepthEstimator::last_pose)
      .def("reset", &ModelBasedDepthEstimator::reset);

  py::class_<ModelFreeDepthEstimator>(m, "ModelFreeDepthEstimator",
                                      "Inverse depths over a sliding window of frames and the known camera motion.")
      .def(py::init([](int n, const std::optional<ModelFreeDepthOptions>& options) {
             return ModelFreeDepthEstimator(options.value_or(ModelFreeDepthOptions{}), n);
           }),
           py::arg("n"), py::arg("options") = py::none())
      .def_property_readonly("size", &ModelFreeDepthEstimator::size)
      .def_property_readonly("frames", &ModelFreeDepthEstimator::frames)
      .def(
          "estimate",
          [](ModelFreeDepthEstimator& e, const Camera& camera, const DoubleArray& pixels, const Pose& cprevMc,
             const std::optional<BoolArray>& measured) {
            const FeatureMeasurement measurement = make_measurement(pixels, measured, e.size());
            return e.estimate(camera, measurement, cprevMc);
          },
          py::arg("camera"), py::arg("pixels"), py::arg("cprevMc"), py::kw_only(), py::arg("measured") = py::none(),
          "Adds the frame and estimates the depth of every point measured in it. cprevMc: the pose of the\n"
          "current camera frame in the previous one (ignored on the first call).")
      .def("reset", &ModelFreeDepthEstimator::reset);

  py::class_<DepthFallbackReport>(m, "DepthFallbackReport")
      .def_readonly("sources", &DepthFallbackReport::sources, "DepthOrigin per point")
      .def_readonly("estimated", &DepthFallbackReport::estimated)
      .def_readonly("last_good", &DepthFallbackReport::last_good)
      .def_readonly("reference", &DepthFallbackReport::reference)
      .def_readonly("estimate_status", &DepthFallbackReport::estimate_status)
      .def_readonly("estimate_usable", &DepthFallbackReport::estimate_usable)
      .def_readonly("worst", &DepthFallbackReport::worst);
  py::class_<DepthFallback>(m, "DepthFallback",
                            "Turns any estimate into depths the law can use (finite, > 0), falling back to the\n"
                            "last good depth of a point, then to its reference depth.")
      .def(py::init([](const DoubleArray& reference_depths, const std::optional<DepthFallbackOptions>& options) {
             return DepthFallback(Eigen::VectorXd(vector_view(reference_depths, "reference_depths")),
                                  options.value_or(DepthFallbackOptions{}));
           }),
           py::arg("reference_depths"), py::arg("options") = py::none())
      .def(
          "apply",
          [](DepthFallback& f, const DepthEstimate& estimate, const DoubleArray& pixels,
             const std::optional<BoolArray>& measured) {
            FeatureMeasurement measurement = make_measurement(pixels, measured, f.size());
            const DepthFallbackReport report = f.apply(estimate, measurement);
            return py::make_tuple(to_numpy(measurement.depths), report);
          },
          py::arg("estimate"), py::arg("pixels"), py::kw_only(), py::arg("measured") = py::none(),
          "(depths (n,), DepthFallbackReport): the depths to hand to the law for this measurement.")
      .def("reset", &DepthFallback::reset);
}

}  // namespace wvs::python
