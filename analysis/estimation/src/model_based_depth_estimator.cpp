#include "wvs/estimation/model_based_depth_estimator.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "estimation_support.hpp"
#include "pinhole_projection.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

/// Reprojection error (pixels) of one model point under cMo = (q, t), q = (w, x, y, z) unit.
struct PoseReprojection {
  PoseReprojection(const Eigen::Vector3d& o_P, const Eigen::Vector2d& p, const Intrinsics& K)
      : o_P_(o_P), p_(p), K_(K) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    const T o_P[3] = {T(o_P_.x()), T(o_P_.y()), T(o_P_.z())};
    T c_P[3];
    ceres::UnitQuaternionRotatePoint(q, o_P, c_P);
    c_P[0] += t[0];
    c_P[1] += t[1];
    c_P[2] += t[2];
    return pinhole_residual(K_, c_P[0], c_P[1], c_P[2], p_.data(), r);  // behind the camera: the step is rejected
  }

  Eigen::Vector3d o_P_;
  Eigen::Vector2d p_;
  Intrinsics K_;
};

}  // namespace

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
  if (!(planarity_tolerance < 1.0)) throw InvalidInput("planarity_tolerance", "a number < 1", estimation_text(planarity_tolerance));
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
                                                         const Pose* cprevMc) {
  if (options_.warm_start && last_cMo_) {
    // The camera moved by cprevMc since the last estimate: c_P = cprevMc^-1 * cprev_P.
    Pose cMo_predicted = *last_cMo_;
    if (cprevMc != nullptr && is_finite(*cprevMc)) cMo_predicted = cprevMc->inverse() * *last_cMo_;
    ModelBasedDepthResult warm = run(camera, measurement, &cMo_predicted, PoseInitialisation::kWarmStart);
    // A warm start that fails for a reason other than the measurement itself gets a cold retry.
    const bool measurement_problem = warm.status == DepthStatus::kSizeMismatch ||
                                     warm.status == DepthStatus::kNonFiniteMeasurement ||
                                     warm.status == DepthStatus::kTooFewPoints;
    if (warm.usable() || measurement_problem) return warm;
    const double warm_time = warm.solve_time_s;
    ModelBasedDepthResult cold = run(camera, measurement, nullptr, PoseInitialisation::kNone);
    cold.solve_time_s += warm_time;
    if (!cold.usable()) cold.reason += " (after a failed warm start: " + warm.reason + ")";
    return cold;
  }
  return run(camera, measurement, nullptr, PoseInitialisation::kNone);
}

ModelBasedDepthResult ModelBasedDepthEstimator::estimate_from(const Camera& camera,
                                                              const FeatureMeasurement& measurement,
                                                              const Pose& cMo_initial) {
  return run(camera, measurement, &cMo_initial, PoseInitialisation::kWarmStart);
}

ModelBasedDepthResult ModelBasedDepthEstimator::run(const Camera& camera, const FeatureMeasurement& measurement,
                                                    const Pose* cMo_initial, PoseInitialisation init) {
  const auto start = EstimationClock::now();
  const int n = size();
  auto result = sized_result<ModelBasedDepthResult>(n);
  auto finish = [&](ModelBasedDepthResult& r) -> ModelBasedDepthResult& {
    r.solve_time_s = seconds_since(start);
    return r;
  };
  camera.validate();
  if (!check_measurement(measurement, n, result)) return finish(result);

  // Only the measured points enter the cost; the others' pixels are never read.
  std::vector<int> used;
  for (int i = 0; i < n; ++i)
    if (measurement.measured(i)) used.push_back(i);
  const int m = static_cast<int>(used.size());
  result.points_used = m;
  if (m < 4) {
    fail(result, DepthStatus::kTooFewPoints, "a pose needs at least 4 measured points, got " + std::to_string(m));
    return finish(result);
  }
  Eigen::Matrix2Xd pixels(2, m);
  Eigen::Matrix2Xd normalized(2, m);
  Eigen::Matrix3Xd model(3, m);
  for (int k = 0; k < m; ++k) {
    pixels.col(k) = measurement.pixels.col(used[k]);
    normalized.col(k) = camera.intrinsics.normalized(pixels.col(k));
    model.col(k) = o_P_.col(used[k]);
  }
  auto reprojection = [&](const Pose& cMo) {
    Eigen::Matrix2Xd r(2, m);
    for (int k = 0; k < m; ++k) r.col(k) = pixel_of(camera.intrinsics, cMo * model.col(k)) - pixels.col(k);
    return r;
  };
  auto all_in_front = [&](const Pose& cMo, int& first_behind) {
    for (int k = 0; k < m; ++k) {
      if (!((cMo * model.col(k)).z() > options_.min_depth)) {
        first_behind = used[k];
        return false;
      }
    }
    return true;
  };

  // Initial pose: the warm start if it is in front and close, else the linear method.
  std::optional<Pose> cMo0;
  int behind = -1;
  if (cMo_initial != nullptr && is_finite(*cMo_initial) && all_in_front(*cMo_initial, behind)) {
    const double rms0 = residual_stats(reprojection(*cMo_initial), options_.inlier_threshold_px).rms;
    if (rms0 <= options_.warm_start_max_rms_px || init != PoseInitialisation::kWarmStart) {
      cMo0 = *cMo_initial;
      result.initialisation = PoseInitialisation::kWarmStart;
      result.warm_started = true;
    }
  }
  if (!cMo0) {
    const LinearPose linear = linear_pose(normalized, model, camera.intrinsics, options_.planarity_tolerance);
    result.initialisation = linear.method;
    if (!linear.cMo) {
      fail(result, linear.status, linear.reason);
      return finish(result);
    }
    cMo0 = linear.cMo;
  }
  result.initial_rms_px = residual_stats(reprojection(*cMo0), options_.inlier_threshold_px).rms;

  // Ceres: q = (w, x, y, z) on the unit sphere (QuaternionManifold), t free; Eq. "min sum rho(|r_i|^2)".
  const Eigen::Quaterniond q0(cMo0->R);
  double q[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
  double t[3] = {cMo0->t.x(), cMo0->t.y(), cMo0->t.z()};
  ceres::Problem problem;
  ceres::LossFunction* loss = make_loss(options_.loss, options_.loss_scale_px);
  for (int k = 0; k < m; ++k) {
    auto* cost = new ceres::AutoDiffCostFunction<PoseReprojection, 2, 4, 3>(
        new PoseReprojection(model.col(k), pixels.col(k), camera.intrinsics));
    problem.AddResidualBlock(cost, loss, q, t);
  }
  problem.SetManifold(q, new ceres::QuaternionManifold);
  ceres::Solver::Options solver;
  set_solver_options(solver, options_.max_iterations, options_.function_tolerance, options_.parameter_tolerance,
                     options_.gradient_tolerance);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;

  Pose cMo;
  cMo.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  cMo.t = Eigen::Vector3d(t[0], t[1], t[2]);
  result.cMo = cMo;
  if (summary.termination_type != ceres::CONVERGENCE || !is_finite(cMo)) {
    fail(result, DepthStatus::kNoConvergence, "Ceres: " + summary.message);
    return finish(result);
  }
  if (!all_in_front(cMo, behind)) {
    fail(result, DepthStatus::kPointBehindCamera,
         "the fitted pose puts measured point " + std::to_string(behind) + " behind the camera");
    return finish(result);
  }
  const ResidualStats stats = residual_stats(reprojection(cMo), options_.inlier_threshold_px);
  result.rms_px = stats.rms;
  result.inlier_rms_px = stats.inlier_rms;
  result.outliers = stats.outliers;
  if (stats.inliers < 4 || stats.outliers > options_.max_outlier_fraction * m) {
    fail(result, DepthStatus::kTooFewPoints,
         "only " + std::to_string(stats.inliers) + " of " + std::to_string(m) + " points fit within " +
             estimation_text(options_.inlier_threshold_px) + " px");
    return finish(result);
  }
  if (stats.inlier_rms > options_.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + estimation_text(stats.inlier_rms) + " px > max_rms_px = " + estimation_text(options_.max_rms_px));
    return finish(result);
  }
  // Every point's depth, visible or not, follows from the pose: Z_i = (cMo o_P_i).z. A point that
  // is not measured and lies behind the camera gets no depth (0), never a negative one.
  for (int i = 0; i < n; ++i) {
    const double Z = (cMo * o_P_.col(i)).z();
    result.has_depth(i) = Z > options_.min_depth;
    result.depths(i) = result.has_depth(i) ? Z : 0.0;
  }
  result.status = DepthStatus::kConverged;
  last_cMo_ = cMo;
  return finish(result);
}

}  // namespace wvs
