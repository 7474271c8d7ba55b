#pragma once
/// @file model_free_depth_estimator.hpp
/// Depth of each image point without a 3D model: a sliding window of the last k frames and the
/// camera motion between them (from the commanded, integrated twists) give each point's inverse
/// depth rho_i = 1/Z_i in the current frame, one Ceres parameter per point, the residual being the
/// reprojection in the other frames of the window.

#include <Eigen/Core>
#include <deque>

#include "wvs/camera.hpp"
#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/features.hpp"
#include "wvs/pose.hpp"

namespace wvs {

/// Options of the model-free (inverse depth over a sliding window) estimator.
struct ModelFreeDepthOptions {
  int window = 5;                    ///< k: frames kept, the current one included (>= 2)
  /// Keyframes: a frame stays in the window only if the camera moved at least this far (metres)
  /// from the frame before it; otherwise the next frame replaces it. 0 keeps every frame. At a
  /// high control rate (dt = 10 ms) the last k frames span too little motion to see parallax;
  /// keyframes make the window span motion instead of time.
  double keyframe_spacing = 0.0;
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale_px = 2.0;        ///< as in ModelBasedDepthOptions
  double inlier_threshold_px = 6.0;
  double max_rms_px = 5.0;
  /// Translation (metres) between the current frame and the farthest frame of the window below
  /// which the window has no baseline (standing still, pure rotation).
  double min_baseline = 1e-4;
  /// Rotation-compensated image displacement (pixels) a point needs in at least one frame of the
  /// window to be estimated; below it its inverse depth is not observable above the noise.
  double min_parallax_px = 2.0;
  /// Assumed image noise (pixels, per coordinate) for the uncertainty of each inverse depth.
  double pixel_noise_px = 1.0;
  /// A point is estimated only if sigma_Z / Z = sigma_rho / rho, from the Gauss-Newton information
  /// I = sum |dr/drho|^2 of its inlier observations, pixel_noise_px and the anchor's own noise
  /// (sigma_rho^2 = sigma^2 (1 / I + 1 / max_j I_j)), is at most this; otherwise it
  /// keeps its previous depth (or has none). It stops depths of 100 m from a noisy small baseline,
  /// which would flatten the translational columns of L-hat.
  double max_relative_uncertainty = 0.25;
  int min_points = 3;                ///< estimated points below which the result is not usable (the law needs 3)
  double min_depth = 1e-3;           ///< metres; an estimate nearer than this is "behind the camera"
  double max_depth = 1e3;            ///< metres; an estimate farther than this is not trusted (rho ~ 0)
  int max_iterations = 50;
  double function_tolerance = 1e-6;   ///< as in ModelBasedDepthOptions
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  bool warm_start = true;            ///< start from the previous depths moved by the motion
  /// Filter the inverse depths over time: each point's rho is a scalar Kalman filter whose
  /// measurement is this step's window estimate (variance (sigma_rho)^2 as above) and whose
  /// prediction is the previous filtered rho moved by the motion. Without it each step's window
  /// stands alone, and in a closed loop near the goal, where the motion (hence the parallax) is
  /// driven by the image noise, its biased estimates stall the law (docs/depth.md).
  bool filter = true;
  /// Relative standard deviation of rho added at each step's prediction (>= 0): the drift of the
  /// odometry that moves a point from frame to frame. 1e-3 forgets an estimate over ~1000 steps of
  /// uninformative measurements; 0 never forgets.
  double process_noise = 1e-3;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

struct ModelFreeDepthResult : DepthEstimate {
  int frames = 0;                  ///< frames in the window, the current one included
  double baseline = 0.0;           ///< largest translation between the current frame and a window frame (m)
  Eigen::VectorXd parallax_px;     ///< per point, largest rotation-compensated displacement (0 if unmeasured)
  Eigen::VectorXd relative_uncertainty;  ///< per point, sigma_Z / Z of this step's (filtered) estimate (0 if not estimated)
  bool kept_previous = false;      ///< some depths are the previous estimate moved by the motion
};

/// Inverse-depth estimator over a sliding window of frames and known camera motion. Keeps the
/// window and the last estimate; not thread-safe (one estimator per loop).
class ModelFreeDepthEstimator {
 public:
  /// @throws wvs::InvalidInput if the options are invalid or n < 1.
  ModelFreeDepthEstimator(const ModelFreeDepthOptions& options, int n);

  int size() const { return n_; }
  const ModelFreeDepthOptions& options() const { return options_; }

  /// Adds the current frame to the window (dropping the oldest beyond k) and estimates the depth
  /// of every point measured in it.
  /// @param cprevMc the pose of the current camera frame in the previous one (the camera's
  ///   displacement since the last call, from the integrated commanded twist: exp_se3(v_c * dt));
  ///   ignored on the first call. A non-finite cprevMc clears the window (the motion is unknown).
  /// Never throws on a measurement problem: the result says why it is not usable.
  ModelFreeDepthResult estimate(const Camera& camera, const FeatureMeasurement& measurement, const Pose& cprevMc);

  int frames() const { return static_cast<int>(window_.size()); }
  /// Forget the window and the last estimate.
  void reset();

 private:
  struct Frame {
    Intrinsics intrinsics;
    Eigen::Matrix2Xd pixels;  // finite where measured
    MeasuredMask measured;
    Pose wMc;                 // pose of this camera frame in the odometry frame w of the first call
  };
  ModelFreeDepthOptions options_;
  int n_;
  std::deque<Frame> window_;
  Pose wMc_;                  // the current camera frame in w, integrated from the given motions
  Eigen::Matrix3Xd last_w_P_; // the last estimated point, in w (valid where last_valid_)
  MeasuredMask last_valid_;
  Eigen::VectorXd last_uncertainty_;  // relative sigma of the filtered estimate of each point
};

}  // namespace wvs
