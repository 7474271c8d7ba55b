#pragma once
/// @file depth_estimation.hpp
/// Depth of each image point for the interaction matrix updated every iteration (Section VI-A-2:
/// "an estimation of the depth of each considered point", obtained "from the knowledge of a 3D
/// model of the object"). A real loop has no true depths; these estimators give it estimated ones.
///
/// Two estimators, both meant to be called once per control step:
///  - `ModelBasedDepthEstimator`: the object's 3D points o_P are known. The pose cMo is estimated
///    from the measured points by minimising the reprojection error in pixels with Ceres
///    (automatic derivatives, unit quaternion on ceres::QuaternionManifold, a robust loss), warm
///    started from the previous estimate moved by the known camera motion, and initialised by a
///    linear method when there is none. Every point's depth, visible or not, follows from the pose:
///    Z_i = (cMo * o_P_i).z().
///  - `ModelFreeDepthEstimator`: no 3D model. A sliding window of the last k frames and the
///    camera motion between them (from the commanded, integrated twists) give each point's inverse
///    depth rho_i = 1/Z_i in the current frame, one Ceres parameter per point, the residual being
///    the reprojection in the other frames of the window.
///
/// Measurement problems (too few points, NaN pixels, points behind the camera, no parallax) never
/// throw: the result says it is not usable and why (Ceres' Summary). Options and models are checked
/// when an estimator is built and throw wvs::InvalidInput naming the bad field. `DepthFallback`
/// turns any result into depths the law can use (finite and > 0 for every point), falling back to
/// the last good depth of a point or to its reference depth, and reports which was used.
///
/// Typical control step (the simulator does the same):
/// @code
///   const wvs::Pose cprevMc = wvs::exp_se3(v_c * dt);           // commanded motion since last step
///   auto estimate = estimator.estimate(camera, measurement, &cprevMc);
///   const auto& report = fallback.apply(estimate, measurement);  // writes measurement.depths
///   const auto& out = law.compute(camera, measurement, ws);
/// @endcode

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wvs/camera.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/pose.hpp"
#include "wvs/task.hpp"

namespace wvs {

/// What happened in one estimate. `usable` tells whether its depths may be used.
enum class DepthStatus {
  kConverged,               ///< Ceres converged and the inlier residual is small: usable
  kKeptPrevious,            ///< model-free: no parallax, the previous depths moved by the motion: usable
  kTooFewPoints,            ///< fewer measured (or, model-free, estimable) points than needed
  kNonFiniteMeasurement,    ///< a measured pixel is NaN or infinite
  kPointBehindCamera,       ///< the fitted geometry puts a measured point at Z <= min_depth
  kNoParallax,              ///< model-free: the window has no translation or no parallax, nothing to keep
  kDegenerateConfiguration, ///< the linear initialisation has no unique solution
  kNoConvergence,           ///< Ceres stopped without converging
  kResidualTooLarge,        ///< converged, but the inlier RMS exceeds max_rms_px
  kSizeMismatch,            ///< the measurement does not have one column per point
};

/// "converged", "too few points", ...
const char* to_string(DepthStatus status);

/// The robust loss applied to each point's squared reprojection error s = |r|^2 (pixels^2).
enum class RobustLoss {
  kNone,    ///< rho(s) = s
  kHuber,   ///< ceres::HuberLoss(a): quadratic up to |r| = a, then linear
  kCauchy,  ///< ceres::CauchyLoss(a): rho(s) = a^2 log(1 + s / a^2)
};

/// The part common to both estimators' results (Ceres' Solver::Summary in spirit).
struct DepthEstimate {
  DepthStatus status = DepthStatus::kTooFewPoints;
  std::string reason;          ///< one line; empty when converged
  Eigen::VectorXd depths;      ///< Z_i in metres, in the current camera frame; 0 where !has_depth(i), never NaN
  MeasuredMask has_depth;      ///< which depths are estimated (or kept); all points for model-based when usable
  int points_used = 0;         ///< measured points that entered the cost
  int outliers = 0;            ///< points whose final reprojection error exceeds inlier_threshold_px
  int iterations = 0;          ///< Ceres iterations (0 when Ceres did not run)
  double initial_rms_px = 0.0; ///< RMS reprojection error per coordinate before Ceres (pixels)
  double rms_px = 0.0;         ///< RMS after Ceres over all points used (pixels)
  double inlier_rms_px = 0.0;  ///< RMS after Ceres over the inliers (pixels); compared with max_rms_px
  bool warm_started = false;   ///< started from the previous estimate
  double solve_time_s = 0.0;   ///< wall time of the whole estimate

  bool usable() const { return status == DepthStatus::kConverged || status == DepthStatus::kKeptPrevious; }
  /// "converged: 9 points, 4 iterations, rms 0.93 px (0 outliers)" or "point behind camera: ...".
  std::string brief() const;
};

// ------------------------------------------------------------------------------------------------
// Model-based
// ------------------------------------------------------------------------------------------------

/// Options of the model-based estimator.
struct ModelBasedDepthOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  /// Scale a of the robust loss, pixels of one point's 2D reprojection error. 2 px: with 1 px
  /// Gaussian noise per coordinate |r| is Rayleigh-distributed (median 1.2 px), so inliers stay in
  /// the quadratic zone and an outlier of 20 px weighs (a/|r|)^2 = 1 % of an inlier under Cauchy.
  double loss_scale_px = 2.0;
  double inlier_threshold_px = 6.0;  ///< a point with |r| above this after the fit is an outlier
  /// More outliers than this fraction of the measured points: the fit explains too little of the
  /// image to be trusted (a wrong pose that fits a few points), the result is not usable.
  double max_outlier_fraction = 0.34;
  double max_rms_px = 5.0;           ///< the inlier RMS above which the result is not usable
  double min_depth = 1e-3;           ///< a measured point nearer than this (metres) is "behind the camera"
  int max_iterations = 50;           ///< Ceres' max_num_iterations
  /// Ceres' function / parameter / gradient tolerances. Noise-free data reach depths to 1e-6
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

/// How the pose that Ceres refined was initialised.
enum class PoseInitialisation {
  kNone,
  kWarmStart,   ///< previous cMo, moved by the camera motion given by the caller
  kDlt,         ///< DLT on >= 6 non-coplanar points (Hartley & Zisserman, Alg. 7.1), projected on SO(3)
                ///< (POSIT is tried too and kept if its truncated reprojection cost is lower)
  kHomography,  ///< >= 4 coplanar points: plane-to-image homography decomposed as in Zhang (2000)
  kPosit,       ///< 4-5 non-coplanar points: POSIT (DeMenthon & Davis 1995), scaled orthography iterated
};
const char* to_string(PoseInitialisation init);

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
  ///   camera frame in the previous one, e.g. exp_se3(v_c * dt)); nullptr if unknown (the
  ///   previous pose is then used as it is). Ignored when there is no previous estimate.
  /// Never throws on a measurement problem: the result says why it is not usable.
  ModelBasedDepthResult estimate(const Camera& camera, const FeatureMeasurement& measurement,
                                 const Pose* cprevMc = nullptr);

  /// Estimate from an explicit initial pose (no linear initialisation, no stored pose used).
  ModelBasedDepthResult estimate_from(const Camera& camera, const FeatureMeasurement& measurement,
                                      const Pose& cMo_initial);

  /// The last usable pose (the warm start), if any.
  const std::optional<Pose>& last_pose() const { return last_cMo_; }
  /// Forget the warm start: the next estimate is initialised by the linear method.
  void reset() { last_cMo_.reset(); }

 private:
  ModelBasedDepthResult run(const Camera& camera, const FeatureMeasurement& measurement,
                            const Pose* cMo_initial, PoseInitialisation init);

  ModelBasedDepthOptions options_;
  Eigen::Matrix3Xd o_P_;
  std::optional<Pose> last_cMo_;
};

/// What the linear initialisation returns.
struct LinearPose {
  std::optional<Pose> cMo;  ///< empty when status is not kConverged
  PoseInitialisation method = PoseInitialisation::kNone;
  /// kConverged, kTooFewPoints, kDegenerateConfiguration (collinear points, rank-deficient
  /// system) or kPointBehindCamera (the only fitting pose puts measured points behind the camera).
  DepthStatus status = DepthStatus::kTooFewPoints;
  std::string reason;
};

/// Linear pose from >= 4 points: DLT (>= 6 non-coplanar), homography (coplanar) or POSIT (4-5
/// non-coplanar; it assumes the object's depth extent is small against its distance and may
/// not converge for an object close to the camera, which then shows as a large residual).
/// @param m normalized coordinates (x, y) of the points; @param o_P their model points (metres).
/// Never throws; exposed for tests and tools.
LinearPose linear_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P,
                       double planarity_tolerance = 1e-3);

// ------------------------------------------------------------------------------------------------
// Model-free
// ------------------------------------------------------------------------------------------------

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

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

struct ModelFreeDepthResult : DepthEstimate {
  int frames = 0;                  ///< frames in the window, the current one included
  double baseline = 0.0;           ///< largest translation between the current frame and a window frame (m)
  Eigen::VectorXd parallax_px;     ///< per point, largest rotation-compensated displacement (0 if unmeasured)
  Eigen::VectorXd relative_uncertainty;  ///< per point, sigma_Z / Z of this step's estimate (0 if not estimated)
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
};

// ------------------------------------------------------------------------------------------------
// Caller-side fallback
// ------------------------------------------------------------------------------------------------

/// Where the depth handed to the law came from, per point.
enum class DepthOrigin {
  kEstimated,  ///< this step's usable estimate
  kLastGood,   ///< the point's last usable estimate (at most max_age steps old)
  kReference,  ///< the reference depth Z_i* (what the law would use with L-hat at the desired pose)
};
const char* to_string(DepthOrigin source);

struct DepthFallbackOptions {
  int max_age = 25;  ///< steps after which a last good depth is too old and Z* is used instead (>= 0)
  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

struct DepthFallbackReport {
  std::vector<DepthOrigin> sources;  ///< per point
  int estimated = 0;                 ///< counts over the measured points
  int last_good = 0;
  int reference = 0;
  DepthStatus estimate_status = DepthStatus::kConverged;
  bool estimate_usable = false;
  /// The least trusted source used on a measured point (kEstimated if all are estimated).
  DepthOrigin worst = DepthOrigin::kEstimated;
};

/// Keeps the last good depths and turns any estimate into depths that the law can use: finite and
/// > 0 for every point, measured or not.
class DepthFallback {
 public:
  /// @throws wvs::InvalidInput if a reference depth is not finite and > 0 or the options are bad.
  explicit DepthFallback(Eigen::VectorXd reference_depths, const DepthFallbackOptions& options = {});

  int size() const { return static_cast<int>(reference_.size()); }

  /// Writes measurement.depths (resized to n) and reports the source of each.
  /// @throws wvs::InvalidInput if the estimate or the measurement does not have n points (a
  ///   programming error, not a measurement problem).
  const DepthFallbackReport& apply(const DepthEstimate& estimate, FeatureMeasurement& measurement);

  const DepthFallbackReport& report() const { return report_; }
  void reset();

 private:
  DepthFallbackOptions options_;
  Eigen::VectorXd reference_;
  Eigen::VectorXd last_good_;
  Eigen::VectorXi age_;  // steps since the last good depth; < 0 when none
  DepthFallbackReport report_;
};

}  // namespace wvs
