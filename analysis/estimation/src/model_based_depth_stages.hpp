#pragma once
// Internal to wvs::estimation (not installed): the stages of ModelBasedDepthEstimator::run that have
// a contract of their own, here so that tests/estimation/model_based_depth_stages_test.cpp can hold
// each to it. Defined in model_based_depth_estimator.cpp (robust_scale here: it is a template that
// Ceres' Jets instantiate).

#include <Eigen/Core>
#include <cmath>

#include "estimation_support.hpp"
#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/estimation/model_based_depth_estimator.hpp"
#include "wvs/pose.hpp"

namespace wvs::detail {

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

/// The verdict on the residuals of a converged fit of m measured points (their statistics into the
/// result): not usable (kTooManyOutliers) with fewer than 4 inliers or more than
/// max_outlier_fraction m outliers, nor (kResidualTooLarge) with an inlier RMS above max_rms_px.
/// Returns whether it is usable; the status is left to the caller then.
bool residual_verdict(const ResidualStats& stats, int m, const ModelBasedDepthOptions& options,
                      ModelBasedDepthResult& result);

/// Every point's depth from the pose, measured or not: Z_i = (cMo o_P_i).z where it exceeds
/// min_depth; elsewhere (behind the camera) no depth, 0, never a negative one.
void depths_from_pose(const Pose& cMo, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P, double min_depth,
                      ModelBasedDepthResult& result);

}  // namespace wvs::detail
