#include "wvs/estimation/model_based_depth_estimator.hpp"

#include <ceres/jet.h>
#include <ceres/rotation.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "estimation_support.hpp"
#include "model_based_depth_stages.hpp"
#include "pinhole_projection.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

/// A residual that no step keeps (pixels): a point the step puts behind the camera. TinySolver
/// ignores a false return at a trial point, so the cost itself must reject it.
constexpr double kBehindCameraResidualPx = 1e6;

/// The robust reprojection errors (pixels) of the measured model points under
/// cMo(x) = (exp([omega]x) R0, t), x = (omega, t): a rotation vector applied in the camera frame to
/// the initial rotation R0 (no manifold needed, omega stays small) and the translation itself.
struct RobustPoseReprojection {
  const Eigen::Matrix3Xd& R0_o_P;  // R0 o_P_k, the model points turned by the initial rotation
  const Eigen::Matrix2Xd& pixels;
  Intrinsics K;
  RobustLoss loss;
  double loss_scale_px;

  int NumResiduals() const { return static_cast<int>(2 * pixels.cols()); }

  template <typename T>
  bool operator()(const T* x, T* r) const {
    // exp([omega]x) once per evaluation (Rodrigues, column major), not once per point: with Jets the
    // trigonometry is most of the cost of a point.
    T R[9];
    ceres::AngleAxisToRotationMatrix(x, R);
    for (Eigen::Index k = 0; k < pixels.cols(); ++k) {
      const double p0 = R0_o_P(0, k);
      const double p1 = R0_o_P(1, k);
      const double p2 = R0_o_P(2, k);
      const T X = R[0] * p0 + R[3] * p1 + R[6] * p2 + x[3];
      const T Y = R[1] * p0 + R[4] * p1 + R[7] * p2 + x[4];
      const T Z = R[2] * p0 + R[5] * p1 + R[8] * p2 + x[5];
      T* r_k = r + 2 * k;
      if (!pinhole_residual(K, X, Y, Z, pixels.col(k).data(), r_k)) {
        r_k[0] = r_k[1] = T(kBehindCameraResidualPx);
        continue;
      }
      const T scale = detail::robust_scale(loss, loss_scale_px, r_k[0] * r_k[0] + r_k[1] * r_k[1]);
      r_k[0] *= scale;
      r_k[1] *= scale;
    }
    return true;
  }
};

using PoseCostFunction = ceres::TinySolverAutoDiffFunction<RobustPoseReprojection, Eigen::Dynamic, 6>;
using PoseSolver = ceres::TinySolver<PoseCostFunction>;

/// The measured points (index into the model), their pixels, normalized coordinates and model points.
struct MeasuredPoints {
  const std::vector<int>& index;
  Eigen::Matrix2Xd pixels;
  Eigen::Matrix2Xd normalized;
  Eigen::Matrix3Xd model;
};

/// The indices of the measured points, increasing: only they enter the cost.
std::vector<int> measured_indices(const Eigen::Ref<const MeasuredMask>& measured) {
  std::vector<int> used;
  for (int i = 0; i < static_cast<int>(measured.size()); ++i)
    if (measured(i)) used.push_back(i);
  return used;
}

/// The pixels (and normalized coordinates) and model points of the points `used`; the others' pixels
/// are never read.
MeasuredPoints gather_measured(const FeatureMeasurement& measurement, const Intrinsics& K,
                               const Eigen::Ref<const Eigen::Matrix3Xd>& o_P, const std::vector<int>& used) {
  const int m = static_cast<int>(used.size());
  MeasuredPoints points{used, Eigen::Matrix2Xd(2, m), Eigen::Matrix2Xd(2, m), Eigen::Matrix3Xd(3, m)};
  for (int k = 0; k < m; ++k) {
    points.pixels.col(k) = measurement.pixels.col(used[k]);
    points.normalized.col(k) = K.normalized(points.pixels.col(k));
    points.model.col(k) = o_P.col(used[k]);
  }
  return points;
}

/// The reprojection errors (pixels) of the measured points under cMo.
Eigen::Matrix2Xd reprojection(const MeasuredPoints& points, const Intrinsics& K, const Pose& cMo) {
  const auto m = points.model.cols();
  Eigen::Matrix2Xd r(2, m);
  for (Eigen::Index k = 0; k < m; ++k) r.col(k) = pixel_of(K, cMo * points.model.col(k)) - points.pixels.col(k);
  return r;
}

/// The first measured point (its index in the model) that cMo puts at Z <= min_depth, if any.
std::optional<int> first_behind(const MeasuredPoints& points, const Pose& cMo, double min_depth) {
  for (Eigen::Index k = 0; k < points.model.cols(); ++k)
    if (!((cMo * points.model.col(k)).z() > min_depth)) return points.index[static_cast<std::size_t>(k)];
  return std::nullopt;
}

/// The initial pose: the caller's as it is (kGiven, refused if not finite or a measured point is
/// behind it); else the warm start if it is finite, in front and within warm_start_max_rms_px; else
/// the linear method. None, the result failed, when there is nothing to start from.
std::optional<Pose> initial_pose(const MeasuredPoints& points, const Intrinsics& K,
                                 const std::optional<Pose>& cMo_initial, PoseInitialisation init,
                                 const ModelBasedDepthOptions& options, ModelBasedDepthResult& result) {
  if (init == PoseInitialisation::kGiven) {
    result.initialisation = PoseInitialisation::kGiven;
    if (!is_finite(*cMo_initial)) {
      fail(result, DepthStatus::kNonFiniteInitialPose, "the given initial pose has a NaN or infinite entry");
      return std::nullopt;
    }
    if (const std::optional<int> behind = first_behind(points, *cMo_initial, options.min_depth)) {
      fail(result, DepthStatus::kPointBehindCamera,
           "the given initial pose puts measured point " + std::to_string(*behind) + " behind the camera");
      return std::nullopt;
    }
    return *cMo_initial;
  }
  if (cMo_initial && is_finite(*cMo_initial) && !first_behind(points, *cMo_initial, options.min_depth)) {
    const double rms0 = residual_stats(reprojection(points, K, *cMo_initial), options.inlier_threshold_px).rms;
    if (rms0 <= options.warm_start_max_rms_px) {
      result.initialisation = PoseInitialisation::kWarmStart;
      result.warm_started = true;
      return *cMo_initial;
    }
  }
  const LinearPose linear = linear_pose(points.normalized, points.model, K, options.planarity_tolerance);
  result.initialisation = linear.method;
  if (!linear.cMo) {
    fail(result, linear.status, linear.reason);
    return std::nullopt;
  }
  return linear.cMo;
}

/// Where Levenberg-Marquardt ended.
struct PoseFit {
  Pose cMo;
  int iterations = 0;
  bool converged = false;   ///< stopped on a tolerance, not on max_iterations
  bool finite_cost = true;  ///< TinySolver does not stop on a NaN or infinite cost: it rejects every step
};

/// min_x sum_k rho(|r_k(x)|^2) from cMo0 by Levenberg-Marquardt (ceres::TinySolver: 6 parameters and
/// 2m <= a few dozen residuals, dense normal equations, no Problem to build: the warm start of
/// n = 9 takes a few microseconds where ceres::Solve spends most of its time on setup).
PoseFit fit_pose(const MeasuredPoints& points, const Intrinsics& K, const Pose& cMo0,
                 const ModelBasedDepthOptions& options) {
  const Eigen::Matrix3Xd R0_o_P = cMo0.R * points.model;
  const RobustPoseReprojection functor{R0_o_P, points.pixels, K, options.loss, options.loss_scale_px};
  const PoseCostFunction cost(functor);
  PoseSolver solver;
  solver.options.parameter_tolerance = options.parameter_tolerance;
  solver.options.gradient_tolerance = options.gradient_tolerance;
  Eigen::Matrix<double, 6, 1> x;
  x << 0.0, 0.0, 0.0, cMo0.t;
  // TinySolver's function tolerance is absolute (|cost change| < tol), Ceres' is relative to the
  // current cost. Each pass uses function_tolerance times the cost it starts from; a pass that more
  // than halved the cost stopped on a tolerance up to twice too loose for where it ended, and runs
  // again from there. So it stops where Ceres would, within a factor 2 of the tolerance.
  PoseFit fit;
  Eigen::VectorXd r_start(functor.NumResiduals());
  for (int pass = 0; pass < 4 && fit.iterations < options.max_iterations; ++pass) {
    functor(x.data(), r_start.data());
    const double start_cost = 0.5 * r_start.squaredNorm();
    solver.options.function_tolerance = options.function_tolerance * start_cost;
    solver.options.max_num_iterations = options.max_iterations - fit.iterations + 1;  // it counts its first evaluation
    const auto& summary = solver.Solve(cost, &x);
    fit.iterations += std::max(summary.iterations, 0);
    fit.converged = summary.status != PoseSolver::HIT_MAX_ITERATIONS;
    fit.finite_cost = std::isfinite(summary.final_cost);
    if (!fit.finite_cost) break;
    if (summary.status != PoseSolver::COST_CHANGE_TOO_SMALL || !(summary.final_cost < 0.5 * start_cost)) break;
  }
  Eigen::Matrix3d R_omega;
  ceres::AngleAxisToRotationMatrix(x.data(), R_omega.data());  // column major, as Eigen's default
  fit.cMo.R = R_omega * cMo0.R;
  fit.cMo.t = x.tail<3>();
  return fit;
}

/// The verdict on the fit: usable only at a finite cost and pose, converged, with every measured
/// point in front, and residuals that pass detail::residual_verdict. False, the result failed, otherwise.
bool accept_fit(const PoseFit& fit, const MeasuredPoints& points, const Intrinsics& K,
                const ModelBasedDepthOptions& options, ModelBasedDepthResult& result) {
  if (!fit.finite_cost || !is_finite(fit.cMo)) {
    fail(result, DepthStatus::kNonFiniteResult,
         std::string("Levenberg-Marquardt ") +
             (fit.finite_cost ? "ended at a NaN or infinite pose"
                              : "met a NaN or infinite cost (reprojection errors beyond a double)") +
             " after " + std::to_string(result.iterations) + " iterations");
    return false;
  }
  if (!fit.converged) {
    fail(result, DepthStatus::kNoConvergence,
         "Levenberg-Marquardt hit max_iterations = " + std::to_string(options.max_iterations));
    return false;
  }
  if (const std::optional<int> behind = first_behind(points, fit.cMo, options.min_depth)) {
    fail(result, DepthStatus::kPointBehindCamera,
         "the fitted pose puts measured point " + std::to_string(*behind) + " behind the camera");
    return false;
  }
  const ResidualStats stats = residual_stats(reprojection(points, K, fit.cMo), options.inlier_threshold_px);
  return detail::residual_verdict(stats, static_cast<int>(points.model.cols()), options, result);
}

}  // namespace

namespace detail {

bool residual_verdict(const ResidualStats& stats, int m, const ModelBasedDepthOptions& options,
                      ModelBasedDepthResult& result) {
  result.rms_px = stats.rms;
  result.inlier_rms_px = stats.inlier_rms;
  result.outliers = stats.outliers;
  if (stats.inliers < 4 || stats.outliers > options.max_outlier_fraction * m) {
    fail(result, DepthStatus::kTooManyOutliers,
         "only " + std::to_string(stats.inliers) + " of " + std::to_string(m) + " points fit within " +
             estimation_text(options.inlier_threshold_px) + " px (max_outlier_fraction = " +
             estimation_text(options.max_outlier_fraction) + ", and a pose needs 4 inliers)");
    return false;
  }
  if (stats.inlier_rms > options.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + estimation_text(stats.inlier_rms) +
             " px > max_rms_px = " + estimation_text(options.max_rms_px));
    return false;
  }
  return true;
}

void depths_from_pose(const Pose& cMo, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P, double min_depth,
                      ModelBasedDepthResult& result) {
  for (Eigen::Index i = 0; i < o_P.cols(); ++i) {
    const double Z = (cMo * o_P.col(i)).z();
    result.has_depth(i) = Z > min_depth;
    result.depths(i) = result.has_depth(i) ? Z : 0.0;
  }
}

}  // namespace detail

void ModelBasedDepthOptions::validate() const {
  require_positive("loss_scale_px", loss_scale_px);
  require_positive("inlier_threshold_px", inlier_threshold_px);
  if (!(max_outlier_fraction >= 0.0) || !(max_outlier_fraction < 1.0))
    throw InvalidInput("max_outlier_fraction", "a number in [0, 1)", estimation_text(max_outlier_fraction));
  require_positive("max_rms_px", max_rms_px);
  require_positive("min_depth", min_depth);
  require_at_least("max_iterations", max_iterations, 1);
  require_positive("function_tolerance", function_tolerance);
  require_positive("parameter_tolerance", parameter_tolerance);
  require_positive("gradient_tolerance", gradient_tolerance);
  require_positive("warm_start_max_rms_px", warm_start_max_rms_px);
  require_positive("planarity_tolerance", planarity_tolerance);
  if (!(planarity_tolerance < 1.0))
    throw InvalidInput("planarity_tolerance", "a number < 1", estimation_text(planarity_tolerance));
}

ModelBasedDepthEstimator::ModelBasedDepthEstimator(const ModelBasedDepthOptions& options, Eigen::Matrix3Xd o_P)
    : options_(options), o_P_(std::move(o_P)) {
  options_.validate();
  if (o_P_.cols() < 4) throw InsufficientFeatures("model", 4, static_cast<int>(o_P_.cols()));
  for (int i = 0; i < o_P_.cols(); ++i)
    if (!o_P_.col(i).allFinite())
      throw InvalidInput("model[" + std::to_string(i) + "]", "finite coordinates", "a NaN or infinite one");
}

ModelBasedDepthResult ModelBasedDepthEstimator::estimate(const Camera& camera, const FeatureMeasurement& measurement,
                                                         const std::optional<Pose>& cprevMc) {
  if (options_.warm_start && last_cMo_) {
    // The camera moved by cprevMc since the last estimate: c_P = cprevMc^-1 * cprev_P.
    Pose cMo_predicted = *last_cMo_;
    if (cprevMc && is_finite(*cprevMc)) cMo_predicted = cprevMc->inverse() * *last_cMo_;
    ModelBasedDepthResult warm = run(camera, measurement, cMo_predicted, PoseInitialisation::kWarmStart);
    // A warm start that fails for a reason other than the measurement itself gets a cold retry.
    const bool measurement_problem = warm.status == DepthStatus::kSizeMismatch ||
                                     warm.status == DepthStatus::kNonFiniteMeasurement ||
                                     warm.status == DepthStatus::kTooFewPoints;
    if (warm.usable() || measurement_problem) return warm;
    const double warm_time = warm.solve_time_s;
    ModelBasedDepthResult cold = run(camera, measurement, std::nullopt, PoseInitialisation::kNone);
    cold.solve_time_s += warm_time;
    if (!cold.usable()) cold.reason += " (after a failed warm start: " + warm.reason + ")";
    return cold;
  }
  return run(camera, measurement, std::nullopt, PoseInitialisation::kNone);
}

ModelBasedDepthResult ModelBasedDepthEstimator::estimate_from(const Camera& camera,
                                                              const FeatureMeasurement& measurement,
                                                              const Pose& cMo_initial) {
  return run(camera, measurement, cMo_initial, PoseInitialisation::kGiven);
}

ModelBasedDepthResult ModelBasedDepthEstimator::run(const Camera& camera, const FeatureMeasurement& measurement,
                                                    const std::optional<Pose>& cMo_initial, PoseInitialisation init) {
  const auto start = EstimationClock::now();
  auto result = sized_result<ModelBasedDepthResult>(size());
  auto finish = [&](ModelBasedDepthResult& r) -> ModelBasedDepthResult& {
    r.solve_time_s = seconds_since(start);
    return r;
  };
  camera.validate();
  if (!check_measurement(measurement, size(), result)) return finish(result);

  const std::vector<int> used = measured_indices(measurement.measured);
  result.points_used = static_cast<int>(used.size());
  if (result.points_used < 4) {
    fail(result, DepthStatus::kTooFewPoints,
         "a pose needs at least 4 measured points, got " + std::to_string(result.points_used));
    return finish(result);
  }
  const MeasuredPoints points = gather_measured(measurement, camera.intrinsics, o_P_, used);
  const std::optional<Pose> cMo0 = initial_pose(points, camera.intrinsics, cMo_initial, init, options_, result);
  if (!cMo0) return finish(result);
  result.initial_rms_px =
      residual_stats(reprojection(points, camera.intrinsics, *cMo0), options_.inlier_threshold_px).rms;

  const PoseFit fit = fit_pose(points, camera.intrinsics, *cMo0, options_);
  result.iterations = fit.iterations;
  result.cMo = fit.cMo;
  if (!accept_fit(fit, points, camera.intrinsics, options_, result)) return finish(result);
  detail::depths_from_pose(fit.cMo, o_P_, options_.min_depth, result);
  result.status = DepthStatus::kConverged;
  last_cMo_ = fit.cMo;
  return finish(result);
}

}  // namespace wvs
