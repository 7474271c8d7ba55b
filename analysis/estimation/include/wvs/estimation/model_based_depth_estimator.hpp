#pragma once
/// @file model_based_depth_estimator.hpp
/// Depth of each image point from the pose of an object of known geometry (Section VI-A-2:
/// "an estimation of the depth of each considered point", obtained "from the knowledge of a 3D
/// model of the object"). The pose cMo is estimated from the measured points by minimising the
/// reprojection error in pixels under a robust loss, warm started from the previous estimate moved
/// by the known camera motion, and initialised by a linear method (pose_initialisation.hpp) when
/// there is none. Every point's depth, visible or not, follows from the pose: Z_i = (cMo * o_P_i).z().

#include <Eigen/Core>
#include <optional>

#include "wvs/camera.hpp"
#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/estimation/pose_initialisation.hpp"
#include "wvs/features.hpp"
#include "wvs/pose.hpp"

namespace wvs {

/// Options of the model-based estimator.
struct ModelBasedDepthOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  /// Scale a of the robust loss, pixels of one point's 2D reprojection error. 2 px: with 1 px
  /// Gaussian noise per coordinate |r| is Rayleigh-distributed (median 1.2 px), so inliers stay in
  /// the quadratic zone and an outlier of 20 px weighs (a/|r|)^2 = 1 % of an inlier under Cauchy.
  double loss_scale_px = 2.0;
  double inlier_threshold_px = 6.0;  ///< a point with |r| above this after the fit is an outlier
  /// More outliers than this fraction of the measured points (or fewer than 4 inliers): the fit
  /// explains too little of the image to be trusted (a wrong pose that fits a few points), the
  /// result is not usable (kTooManyOutliers).
  double max_outlier_fraction = 0.34;
  double max_rms_px = 5.0;           ///< the inlier RMS above which the result is not usable
  double min_depth = 1e-3;           ///< a measured point nearer than this (metres) is "behind the camera"
  int max_iterations = 50;           ///< Levenberg-Marquardt iterations (ceres::TinySolver), all passes together
  /// Function (relative to the cost, as Ceres' Solver::Options), parameter and gradient
  /// tolerances of ceres::TinySolver. Noise-free data reach depths to 1e-6
  /// relative (Levenberg-Marquardt converges quadratically at zero residual and the parameter
  /// tolerance stops it at ~1e-10 m); on noisy data the robust loss makes convergence linear and
  /// function_tolerance = 1e-6 (Ceres' default) stops it ~1e-4 relative short of the minimum, far
  /// below the noise's own error, instead of spending iterations on it.
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  bool warm_start = true;            ///< start from the previous pose when there is one
  /// A warm start whose initial RMS exceeds this (pixels), or whose fit is not usable, is
  /// replaced by the linear initialisation (the object moved more than the motion said).
  double warm_start_max_rms_px = 30.0;
  /// Relative spread below which the measured model points count as coplanar (smallest over
  /// largest singular value of the centred points): homography initialisation instead of DLT/POSIT.
  double planarity_tolerance = 1e-3;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

struct ModelBasedDepthResult : DepthEstimate {
  Pose cMo;  ///< estimated pose of the object in the camera frame (valid when usable)
  PoseInitialisation initialisation = PoseInitialisation::kNone;
};

/// Pose-based depth estimator for an object of known geometry. Keeps the last good pose for the
/// warm start; not thread-safe (one estimator per loop).
class ModelBasedDepthEstimator {
 public:
  /// @param o_P the object's points in its own frame (metres), column i for image point i.
  /// @throws wvs::InvalidInput if the options are invalid, o_P has fewer than four columns or a
  ///   non-finite coordinate.
  ModelBasedDepthEstimator(const ModelBasedDepthOptions& options, Eigen::Matrix3Xd o_P);

  int size() const { return static_cast<int>(o_P_.cols()); }
  const ModelBasedDepthOptions& options() const { return options_; }
  const Eigen::Matrix3Xd& model() const { return o_P_; }

  /// One estimate from the current measurement. Only measured points enter the cost; their
  /// pixels are read, the others never are. The depths of all n points follow from the pose.
  /// @param cprevMc displacement of the camera since the previous call (the pose of the current
  ///   camera frame in the previous one, e.g. exp_se3(v_c * dt)); none if unknown (the
  ///   previous pose is then used as it is). Ignored when there is no previous estimate.
  /// Never throws on a measurement problem: the result says why it is not usable.
  ModelBasedDepthResult estimate(const Camera& camera, const FeatureMeasurement& measurement,
                                 const std::optional<Pose>& cprevMc = std::nullopt);

  /// Estimate from an explicit initial pose: the solver starts from cMo_initial as it is, whatever its
  /// reprojection error (no linear initialisation, no warm start gate, the stored pose not used);
  /// the result's initialisation is kGiven. A usable result becomes the next warm start.
  /// Not usable if cMo_initial is not finite (kNonFiniteInitialPose) or puts a measured point at
  /// Z <= min_depth (kPointBehindCamera): there is nothing to start from, and no other start is
  /// substituted.
  ModelBasedDepthResult estimate_from(const Camera& camera, const FeatureMeasurement& measurement,
                                      const Pose& cMo_initial);

  /// The last usable pose (the warm start), if any.
  const std::optional<Pose>& last_pose() const { return last_cMo_; }
  /// Forget the warm start: the next estimate is initialised by the linear method.
  void reset() { last_cMo_.reset(); }

 private:
  ModelBasedDepthResult run(const Camera& camera, const FeatureMeasurement& measurement,
                            const std::optional<Pose>& cMo_initial, PoseInitialisation init);

  ModelBasedDepthOptions options_;
  Eigen::Matrix3Xd o_P_;
  std::optional<Pose> last_cMo_;
};

}  // namespace wvs
