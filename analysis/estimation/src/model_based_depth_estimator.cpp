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
#include "pinhole_projection.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

/// sqrt(rho(s) / s) for s = |r|^2 (pixels^2): scaling a point's 2D residual by it makes its squared
/// norm rho(s), so that plain least squares on the scaled residuals minimises sum_k rho(|r_k|^2),
/// the same robust cost as Ceres' LossFunction (ceres::HuberLoss, ceres::CauchyLoss, scale a).
/// Below s = 1e-12 a^2 the factor is 1 to first order (rho(s) = s - s^2 / (2 a^2) + ... for Cauchy).
template <typename T>
T robust_scale(RobustLoss loss, double a, const T& s) {
  using std::log1p;
  using std::sqrt;
  const double a2 = a * a;
  switch (loss) {
    case RobustLoss::kCauchy:
      if (s < T(1e-12 * a2)) return T(1.0) - s / (4.0 * a2);
      return sqrt(a2 * log1p(s / a2) / s);
    case RobustLoss::kHuber:
      if (s <= T(a2)) return T(1.0);
      return sqrt((2.0 * a * sqrt(s) - a2) / s);
    case RobustLoss::kNone:
      break;
  }
  return T(1.0);
}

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
      const T scale = robust_scale(loss, loss_scale_px, r_k[0] * r_k[0] + r_k[1] * r_k[1]);
      r_k[0] *= scale;
      r_k[1] *= scale;
    }
    return true;
  }
};

using PoseCostFunction = ceres::TinySolverAutoDiffFunction<RobustPoseReprojection, Eigen::Dynamic, 6>;
using PoseSolver = ceres::TinySolver<PoseCostFunction>;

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

  // Initial pose: the caller's as it is (estimate_from); the warm start if it is in front and
  // close; else the linear method.
  std::optional<Pose> cMo0;
  int behind = -1;
  if (init == PoseInitialisation::kGiven) {
    result.initialisation = PoseInitialisation::kGiven;
    if (!is_finite(*cMo_initial)) {
      fail(result, DepthStatus::kNonFiniteInitialPose, "the given initial pose has a NaN or infinite entry");
      return finish(result);
    }
    if (!all_in_front(*cMo_initial, behind)) {
      fail(result, DepthStatus::kPointBehindCamera,
           "the given initial pose puts measured point " + std::to_string(behind) + " behind the camera");
      return finish(result);
    }
    cMo0 = *cMo_initial;
  } else if (cMo_initial && is_finite(*cMo_initial) && all_in_front(*cMo_initial, behind)) {
    const double rms0 = residual_stats(reprojection(*cMo_initial), options_.inlier_threshold_px).rms;
    if (rms0 <= options_.warm_start_max_rms_px) {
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

  // min_x sum_k rho(|r_k(x)|^2) by Levenberg-Marquardt (ceres::TinySolver: 6 parameters and
  // 2m <= a few dozen residuals, dense normal equations, no Problem to build: the warm start of
  // n = 9 takes a few microseconds where ceres::Solve spends most of its time on setup).
  const Eigen::Matrix3Xd R0_o_P = cMo0->R * model;
  const RobustPoseReprojection functor{R0_o_P, pixels, camera.intrinsics, options_.loss, options_.loss_scale_px};
  const PoseCostFunction cost(functor);
  PoseSolver solver;
  solver.options.parameter_tolerance = options_.parameter_tolerance;
  solver.options.gradient_tolerance = options_.gradient_tolerance;
  Eigen::Matrix<double, 6, 1> x;
  x << 0.0, 0.0, 0.0, cMo0->t;
  // TinySolver's function tolerance is absolute (|cost change| < tol), Ceres' is relative to the
  // current cost. Each pass uses function_tolerance times the cost it starts from; a pass that more
  // than halved the cost stopped on a tolerance up to twice too loose for where it ended, and runs
  // again from there. So it stops where Ceres would, within a factor 2 of the tolerance.
  bool converged = false;
  bool finite_cost = true;  // TinySolver does not stop on a NaN or infinite cost: it rejects every step
  Eigen::VectorXd r_start(functor.NumResiduals());
  for (int pass = 0; pass < 4 && result.iterations < options_.max_iterations; ++pass) {
    functor(x.data(), r_start.data());
    const double start_cost = 0.5 * r_start.squaredNorm();
    solver.options.function_tolerance = options_.function_tolerance * start_cost;
    solver.options.max_num_iterations =
        options_.max_iterations - result.iterations + 1;  // it counts its first evaluation
    const auto& summary = solver.Solve(cost, &x);
    result.iterations += std::max(summary.iterations, 0);
    converged = summary.status != PoseSolver::HIT_MAX_ITERATIONS;
    finite_cost = std::isfinite(summary.final_cost);
    if (!finite_cost) break;
    if (summary.status != PoseSolver::COST_CHANGE_TOO_SMALL || !(summary.final_cost < 0.5 * start_cost)) break;
  }

  Pose cMo;
  Eigen::Matrix3d R_omega;
  ceres::AngleAxisToRotationMatrix(x.data(), R_omega.data());  // column major, as Eigen's default
  cMo.R = R_omega * cMo0->R;
  cMo.t = x.tail<3>();
  result.cMo = cMo;
  if (!finite_cost || !is_finite(cMo)) {
    fail(result, DepthStatus::kNonFiniteResult,
         std::string("Levenberg-Marquardt ") +
             (finite_cost ? "ended at a NaN or infinite pose" : "met a NaN or infinite cost (reprojection errors beyond a double)") +
             " after " + std::to_string(result.iterations) + " iterations");
    return finish(result);
  }
  if (!converged) {
    fail(result, DepthStatus::kNoConvergence,
         "Levenberg-Marquardt hit max_iterations = " + std::to_string(options_.max_iterations));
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
    fail(result, DepthStatus::kTooManyOutliers,
         "only " + std::to_string(stats.inliers) + " of " + std::to_string(m) + " points fit within " +
             estimation_text(options_.inlier_threshold_px) + " px (max_outlier_fraction = " +
             estimation_text(options_.max_outlier_fraction) + ", and a pose needs 4 inliers)");
    return finish(result);
  }
  if (stats.inlier_rms > options_.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + estimation_text(stats.inlier_rms) +
             " px > max_rms_px = " + estimation_text(options_.max_rms_px));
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
