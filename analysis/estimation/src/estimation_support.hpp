#pragma once
// Internal to wvs::estimation: what the estimators share (option checks, the robust loss, the
// residual statistics, the measurement check, the failing result). Not installed.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

#include "wvs/camera.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/features.hpp"
#include "wvs/pose.hpp"

namespace wvs {

using EstimationClock = std::chrono::steady_clock;

inline double seconds_since(EstimationClock::time_point start) {
  return std::chrono::duration<double>(EstimationClock::now() - start).count();
}

/// A number as it appears in a reason or an error message: detail::to_text, the one formatter of
/// messages (kept under this name so that the estimators' call sites stay as they are).
inline std::string estimation_text(double x) { return detail::to_text(x); }

inline void require_positive(const char* field, double x) {
  if (!std::isfinite(x) || !(x > 0.0)) throw InvalidInput(field, "a finite number > 0", estimation_text(x));
}

inline void require_at_least(const char* field, int x, int minimum) {
  if (x < minimum) throw InvalidInput(field, "at least " + std::to_string(minimum), std::to_string(x));
}

inline bool is_finite(const Pose& pose) { return pose.R.allFinite() && pose.t.allFinite(); }

/// The robust loss on |r|^2, owned by the problem. nullptr is the plain squared loss.
inline ceres::LossFunction* make_loss(RobustLoss loss, double scale_px) {
  switch (loss) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale_px);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale_px);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

inline void set_solver_options(ceres::Solver::Options& solver, int max_iterations, double function_tolerance,
                               double parameter_tolerance, double gradient_tolerance) {
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = max_iterations;
  solver.function_tolerance = function_tolerance;
  solver.parameter_tolerance = parameter_tolerance;
  solver.gradient_tolerance = gradient_tolerance;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  solver.num_threads = 1;
}

/// RMS per coordinate of 2D residuals, and the count and RMS of those with |r| <= threshold.
struct ResidualStats {
  double rms = 0.0;
  double inlier_rms = 0.0;
  int inliers = 0;
  int outliers = 0;
};

inline ResidualStats residual_stats(const Eigen::Ref<const Eigen::Matrix2Xd>& r, double inlier_threshold) {
  ResidualStats s;
  const auto m = r.cols();
  if (m == 0) return s;
  double all = 0.0;
  double in = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double e2 = r.col(i).squaredNorm();
    all += e2;
    if (std::sqrt(e2) <= inlier_threshold) {
      in += e2;
      ++s.inliers;
    } else {
      ++s.outliers;
    }
  }
  s.rms = std::sqrt(all / (2.0 * static_cast<double>(m)));
  s.inlier_rms = s.inliers > 0 ? std::sqrt(in / (2.0 * s.inliers)) : 0.0;
  return s;
}

inline Eigen::Vector2d pixel_of(const Intrinsics& K, const Eigen::Vector3d& c_P) {
  return K.pixel(Eigen::Vector2d(c_P.x() / c_P.z(), c_P.y() / c_P.z()));
}

template <typename Result>
Result sized_result(int n) {
  Result result;
  result.depths = Eigen::VectorXd::Zero(n);
  result.has_depth = MeasuredMask::Constant(n, false);
  return result;
}

template <typename Result>
Result& fail(Result& result, DepthStatus status, std::string reason) {
  result.status = status;
  result.reason = std::move(reason);
  result.depths.setZero();
  result.has_depth.setConstant(false);
  return result;
}

/// Checks sizes and finiteness of the measured pixels. Returns false with the result filled in.
template <typename Result>
bool check_measurement(const FeatureMeasurement& measurement, int n, Result& result) {
  if (measurement.pixels.cols() != n || measurement.measured.size() != n) {
    fail(result, DepthStatus::kSizeMismatch,
         "expected " + std::to_string(n) + " points, got " + std::to_string(measurement.pixels.cols()) +
             " pixel columns and " + std::to_string(measurement.measured.size()) + " flags");
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (measurement.measured(i) && !measurement.pixels.col(i).allFinite()) {
      fail(result, DepthStatus::kNonFiniteMeasurement,
           "point " + std::to_string(i) + " is measured but its pixel is (" +
               estimation_text(measurement.pixels(0, i)) + ", " + estimation_text(measurement.pixels(1, i)) + ")");
      return false;
    }
  }
  return true;
}

}  // namespace wvs
