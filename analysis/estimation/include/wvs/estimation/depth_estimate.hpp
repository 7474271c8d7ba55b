#pragma once
/// @file depth_estimate.hpp
/// What every depth estimate of wvs::estimation reports (Ceres' Solver::Summary in spirit): a
/// status naming the cause, the depths, and the numbers of the fit. Measurement problems never
/// throw; the status says why a result is not usable.

#include <Eigen/Core>
#include <string>

#include "wvs/features.hpp"

namespace wvs {

/// What happened in one estimate. `usable` tells whether its depths may be used.
enum class DepthStatus {
  kConverged,               ///< the solver converged and the inlier residual is small: usable
  kKeptPrevious,            ///< model-free: no parallax, the previous depths moved by the motion: usable
  kTooFewPoints,            ///< fewer measured (or, model-free, estimable) points than needed
  kTooManyOutliers,         ///< the fit leaves more outliers than max_outlier_fraction (or < 4 inliers)
  kNonFiniteMeasurement,    ///< a measured pixel is NaN or infinite
  kPointBehindCamera,       ///< the fitted geometry puts a measured point at Z <= min_depth
  kNoParallax,              ///< model-free: the window has no translation or no parallax, nothing to keep
  kDegenerateConfiguration, ///< the linear initialisation has no unique solution
  kNoConvergence,           ///< the solver (or POSIT's iteration) stopped without converging
  kResidualTooLarge,        ///< converged, but the inlier RMS exceeds max_rms_px
  kSizeMismatch,            ///< the measurement does not have one column per point
  kNonFiniteInitialPose,    ///< model-based: the initial pose given to estimate_from is NaN or infinite
  kNonFiniteResult,         ///< the solver ended at a NaN or infinite pose (or depths)
};

/// "converged", "too few points", ...
const char* to_string(DepthStatus status);

/// The robust loss applied to each point's squared reprojection error s = |r|^2 (pixels^2).
enum class RobustLoss {
  kNone,    ///< rho(s) = s
  kHuber,   ///< ceres::HuberLoss(a): quadratic up to |r| = a, then linear
  kCauchy,  ///< ceres::CauchyLoss(a): rho(s) = a^2 log(1 + s / a^2)
};

/// The part common to both estimators' results.
struct DepthEstimate {
  DepthStatus status = DepthStatus::kTooFewPoints;
  std::string reason;          ///< one line; empty when converged
  Eigen::VectorXd depths;      ///< Z_i in metres, in the current camera frame; 0 where !has_depth(i), never NaN
  MeasuredMask has_depth;      ///< which depths are estimated (or kept); all points for model-based when usable
  int points_used = 0;         ///< measured points that entered the cost
  int outliers = 0;            ///< points whose final reprojection error exceeds inlier_threshold_px
  int iterations = 0;          ///< solver iterations (0 when the solver did not run)
  double initial_rms_px = 0.0; ///< RMS reprojection error per coordinate before the solver (pixels)
  double rms_px = 0.0;         ///< RMS after the solver over all points used (pixels)
  double inlier_rms_px = 0.0;  ///< RMS after the solver over the inliers (pixels); compared with max_rms_px
  bool warm_started = false;   ///< started from the previous estimate
  double solve_time_s = 0.0;   ///< wall time of the whole estimate

  bool usable() const { return status == DepthStatus::kConverged || status == DepthStatus::kKeptPrevious; }
  /// "converged: 9 points, 4 iterations, rms 0.93 px (0 outliers)" or "point behind camera: ...".
  std::string brief() const;
};

}  // namespace wvs
