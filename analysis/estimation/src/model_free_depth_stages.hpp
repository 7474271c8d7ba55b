#pragma once
// Internal to wvs::estimation (not installed): the stages of ModelFreeDepthEstimator::estimate that
// have a contract of their own, here so that tests/estimation/model_free_depth_stages_test.cpp can
// hold each to it. The estimator calls them in this order: the window, the filter's prediction, the
// triangulation, the refinement (fit_point), the per-point verdict and the filter's update, the
// verdict. Defined in model_free_depth_estimator.cpp (push_to_window here: it is a template).

#include <Eigen/Core>
#include <deque>
#include <optional>
#include <span>

#include "wvs/camera.hpp"
#include "wvs/estimation/model_free_depth_estimator.hpp"
#include "wvs/features.hpp"
#include "wvs/pose.hpp"

namespace wvs::detail {

/// The window: `frame` becomes the newest frame; the one it follows stays as a keyframe only if it is
/// at least keyframe_spacing (metres) from the frame before it (0 keeps every frame); then the oldest
/// frames go until at most k are left. Frame: any type with a Pose wMc.
template <typename Frame>
void push_to_window(std::deque<Frame>& window, Frame frame, int k, double keyframe_spacing) {
  if (window.size() >= 2 && keyframe_spacing > 0.0 &&
      (window[window.size() - 2].wMc.inverse() * window.back().wMc).t.norm() < keyframe_spacing)
    window.pop_back();
  window.push_back(std::move(frame));
  while (static_cast<int>(window.size()) > k) window.pop_front();
}

/// The last estimate in the current frame: Z(i) where has(i), 0 elsewhere.
struct PreviousDepths {
  Eigen::VectorXd Z;
  MeasuredMask has;
};

/// The filter's prediction: each remembered point (valid) does not move in w and its relative
/// uncertainty grows by process_noise (u^2 <- u^2 + q^2, in place); its depth Z = (cMw w_P).z is kept
/// if min_depth < Z < max_depth.
PreviousDepths predict_previous_depths(const Pose& cMw, const Eigen::Ref<const Eigen::Matrix3Xd>& w_P,
                                       const Eigen::Ref<const MeasuredMask>& valid,
                                       Eigen::Ref<Eigen::VectorXd> uncertainty, const ModelFreeDepthOptions& options);

/// One observation of a point anchored at m_c = (x, y, 1) in the current frame, seen in window frame
/// j: rho j_P = a + rho b with a = jR_c m_c and b = jt_c, measured at pixel p by intrinsics K.
struct RayObservation {
  Eigen::Vector3d a;
  Eigen::Vector3d b;
  Eigen::Vector2d p;
  const Intrinsics* K;
};

/// The triangulation: the least-squares inverse depth of (m_j x a) + rho (m_j x b) = 0 over the
/// observations, m_j = K^-1 p; none when no observation has a baseline off its ray
/// (sum |m_j x b|^2 is not > 0: no observation, b = 0, or b along m_j). Not checked for sign or range.
std::optional<double> linear_inverse_depth(std::span<const RayObservation> observations);

/// A point's fit at its refined inverse depth.
struct PointFit {
  double rms_px;                ///< RMS per coordinate of its residuals (infinite if a frame sees it behind)
  double relative_uncertainty;  ///< sigma_Z / Z = sigma_rho / rho; infinite without an inlier observation
};

/// The point's residuals K (P.x, P.y) / P.z - p, P = a + rho b, into r (one column per observation,
/// infinite where P.z <= 0) and its fit: sigma_rho^2 = pixel_noise_px^2 (1 / I + 1 / max_j I_j), with
/// I = sum_j I_j = sum |dr_j/drho|^2 over the observations within inlier_threshold_px (the second term:
/// the anchor pixel's own noise, about one observation's worth).
PointFit fit_point(std::span<const RayObservation> observations, double rho, const ModelFreeDepthOptions& options,
                   Eigen::Ref<Eigen::Matrix2Xd> r);

/// What becomes of a measured point's refined inverse depth, the first failed check naming it.
enum class PointVerdict {
  kNotEstimable,  ///< rho = 0: it was not triangulated (no parallax, no other observation)
  kOutOfRange,    ///< rho outside (1 / max_depth, 1 / min_depth): behind the camera or too far
  kOutlier,       ///< its own residual RMS is not within inlier_threshold_px
  kUncertain,     ///< its relative uncertainty is not within max_relative_uncertainty
  kEstimated,     ///< usable
};

/// The per-point verdict, checked in the order of PointVerdict.
PointVerdict judge_point(double rho, const PointFit& fit, const ModelFreeDepthOptions& options);

/// An inverse depth and its relative standard deviation sigma_rho / rho.
struct InverseDepth {
  double rho;
  double relative_uncertainty;
};

/// The filter's update: the scalar Kalman update of the predicted rho_p = 1 / previous_Z (relative
/// uncertainty previous_u) by this window's rho (relative uncertainty u), variances P = (u rho)^2:
/// rho <- rho_p + K (rho - rho_p), K = P_p / (P_p + P_i), P <- P_p P_i / (P_p + P_i).
InverseDepth fuse_inverse_depth(double previous_Z, double previous_u, double rho, double u);

/// What happened to the measured points of one window, for the verdict.
struct PointCounts {
  int measured = 0;   ///< measured in the current frame
  int behind = 0;     ///< triangulated or refined out of (min_depth, max_depth)
  int outliers = 0;   ///< dropped: their current pixel is an outlier
  int uncertain = 0;  ///< not estimated: too uncertain
  int kept = 0;       ///< kept their previous depth
};

/// The verdict of a window with a baseline: not usable when fewer than min(min_points, max(measured, 1))
/// points have a depth (estimated, result.points_used, or kept), named kPointBehindCamera if some were
/// dropped for their range, else kNoParallax if none was estimated, else kTooFewPoints; or when the
/// inlier RMS exceeds max_rms_px (kResidualTooLarge). Otherwise kConverged (kKeptPrevious if every depth
/// is kept), the dropped points noted in the reason. Returns whether the result is usable.
bool window_verdict(const PointCounts& counts, const ModelFreeDepthOptions& options, ModelFreeDepthResult& result);

/// The verdict of a window without a baseline (one frame, or baseline < min_baseline): each measured
/// point keeps its previous depth if it has one; usable (kKeptPrevious) when at least one does and at
/// least min(min_points, measured points) do, else kNoParallax. `frames` and result.baseline say why.
void verdict_without_baseline(int frames, const Eigen::Ref<const MeasuredMask>& measured,
                              const PreviousDepths& previous, const ModelFreeDepthOptions& options,
                              ModelFreeDepthResult& result);

}  // namespace wvs::detail
