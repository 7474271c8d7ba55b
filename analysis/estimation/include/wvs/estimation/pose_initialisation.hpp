#pragma once
/// @file pose_initialisation.hpp
/// Linear (closed-form or fixed-point) poses of an object of known geometry from >= 4 image
/// points, used to start the model-based estimator's refinement when there is no warm start:
/// DLT (Hartley & Zisserman, "Multiple View Geometry", 2nd ed., 2004, Alg. 7.1), the
/// plane-to-image homography (Z. Zhang, "A flexible new technique for camera calibration", IEEE
/// PAMI 2000) and POSIT (D. DeMenthon & L. Davis, "Model-based object pose in 25 lines of code",
/// IJCV 1995). Never throws; a status says why there is no pose.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "wvs/camera.hpp"
#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/pose.hpp"

namespace wvs {

/// How the pose that the model-based estimator refined was initialised.
enum class PoseInitialisation {
  kNone,
  kWarmStart,   ///< previous cMo, moved by the camera motion given by the caller
  kGiven,       ///< the caller's pose (ModelBasedDepthEstimator::estimate_from), used as it is
  kDlt,         ///< DLT on >= 6 non-coplanar points, projected on SO(3)
                ///< (POSIT is tried too and kept if its truncated reprojection cost is lower)
  kHomography,  ///< >= 4 coplanar points: plane-to-image homography decomposed as in Zhang (2000)
  kPosit,       ///< 4-5 non-coplanar points: POSIT, scaled orthography iterated
};
const char* to_string(PoseInitialisation init);

/// What a linear initialisation returns.
struct LinearPose {
  std::optional<Pose> cMo;  ///< empty when status is not kConverged
  PoseInitialisation method = PoseInitialisation::kNone;
  /// kConverged, kTooFewPoints, kDegenerateConfiguration (collinear points, rank-deficient
  /// system), kPointBehindCamera (the only fitting pose puts measured points behind the camera)
  /// or kNoConvergence (POSIT's iteration did not settle).
  DepthStatus status = DepthStatus::kTooFewPoints;
  std::string reason;
  int iterations = 0;  ///< POSIT's iterations (0 for the closed-form methods)
};

/// Reprojection error (pixels, one point's 2D error) at which the DLT/POSIT choice of
/// linear_pose truncates each point's cost: an outlier counts as 10 px whatever its size, so one
/// bad point cannot decide between the two. 10 px is about 4 sigma of 1 px noise in 2D
/// (|r| Rayleigh with sigma 1: P(|r| > 10) ~ 1e-22), so inliers are never truncated.
constexpr double kPoseSelectionTruncationPx = 10.0;

/// Iterations after which POSIT gives up, and the change of eps_i below which it has settled.
constexpr int kPositMaxIterations = 200;
constexpr double kPositTolerance = 1e-12;

/// Linear pose from >= 4 points: DLT (>= 6 non-coplanar, with POSIT tried too), homography
/// (coplanar) or POSIT (4-5 non-coplanar; it assumes the object's depth extent is small against
/// its distance and may not converge for an object close to the camera: kNoConvergence).
/// @param m normalized coordinates (x, y) of the points; @param o_P their model points (metres).
/// @param intrinsics the camera's: the DLT/POSIT choice compares reprojection errors in pixels,
///   truncated at kPoseSelectionTruncationPx.
/// Never throws; exposed for tests and tools.
LinearPose linear_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P,
                       const Intrinsics& intrinsics, double planarity_tolerance = 1e-3);

/// The DLT alone (>= 6 non-coplanar points); cheirality not checked.
LinearPose dlt_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P);

/// POSIT alone (>= 4 non-coplanar points); kNoConvergence when eps_i has not settled after
/// kPositMaxIterations iterations.
LinearPose posit_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P);

}  // namespace wvs
