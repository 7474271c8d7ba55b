#pragma once
/// @file scenario.hpp
/// A simulated experiment of the paper (Sections II-A, V and VI), read from a YAML file: the object,
/// the reference pose, the camera and its zoom, the perturbations that push the camera away, the
/// control settings and the laws to compare. `Scenario::validate` names the first bad field
/// ("perturbations[1].duration", "object.points"...); the YAML reader is wvs/io/scenario_yaml.hpp.
///
/// Frames: `o` is the object (world) frame, `c` the camera, `cd` the camera at the reference pose.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "wvs/camera.hpp"
#include "wvs/control.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/law_options.hpp"
#include "wvs/pose.hpp"
#include "wvs/simulation/robot.hpp"
#include "wvs/task.hpp"
#include "wvs/vision/vision_model.hpp"
#include "wvs/weight.hpp"
#include "wvs/arena/options.hpp"

namespace wvs {

/// The four laws the paper compares, then the variants of graceful degradation and of the
/// continuous inverse (LawOptions). Names as used in the report, the CSV files and metrics.json:
/// "ibvs", "weighted-ibvs", "invariant", "weighted-invariant" (degradation off: the paper's laws,
/// which stop below three weighted points or with a singular S); "-graceful": degradation on
/// (LawOptions defaults: minimum_weighted_points 1, the invariant law blending towards the
/// weighted image-based law); "-continuous": degradation on and Mansard's continuous inverse.
/// The arena's comparators (wvs/arena/, docs/arena.md; built with ViSP): "qp-visibility" (the
/// image-based law as a QP with visibility barriers), "weighted-qp-visibility" (the same with the
/// paper's weights in the cost), "mpc-visibility" (visual predictive control) and
/// "weighted-mpc-visibility" (the same with the paper's weights in its cost), all with degradation
/// on.
enum class LawKind {
  kImageBased,
  kWeightedImageBased,
  kInvariant,
  kWeightedInvariant,
  kGracefulImageBased,
  kGracefulWeightedImageBased,
  kContinuousWeightedImageBased,
  kGracefulInvariant,
  kGracefulWeightedInvariant,
  kContinuousWeightedInvariant,
  kQpVisibility,
  kWeightedQpVisibility,
  kPredictiveVisibility,
  kWeightedPredictiveVisibility,
};

/// The paper's four, in the order of the report (a scenario without `laws` runs these).
inline constexpr LawKind kAllLaws[] = {LawKind::kImageBased, LawKind::kWeightedImageBased, LawKind::kInvariant,
                                       LawKind::kWeightedInvariant};
/// Every law a scenario, `wvs simulate --laws` or `wvs verify --laws` can name.
inline constexpr LawKind kAllLawVariants[] = {
    LawKind::kImageBased,         LawKind::kWeightedImageBased,         LawKind::kInvariant,
    LawKind::kWeightedInvariant,  LawKind::kGracefulImageBased,         LawKind::kGracefulWeightedImageBased,
    LawKind::kContinuousWeightedImageBased, LawKind::kGracefulInvariant, LawKind::kGracefulWeightedInvariant,
    LawKind::kContinuousWeightedInvariant, LawKind::kQpVisibility, LawKind::kWeightedQpVisibility,
    LawKind::kPredictiveVisibility, LawKind::kWeightedPredictiveVisibility};
/// "ibvs, weighted-ibvs, ...": every name, for messages.
std::string law_names_list();
/// True for the invariant laws (Section IV), false for the image-based ones (Section III).
bool is_invariant(LawKind kind);
/// True for the arena's laws (wvs/arena/): qp-visibility, weighted-qp-visibility, mpc-visibility,
/// weighted-mpc-visibility.
bool is_arena(LawKind kind);
/// True when this build has the arena's laws (wvs::arena, with ViSP).
bool arena_available();
/// True for the laws with graceful degradation on (the "-graceful" and "-continuous" variants).
bool degrades_gracefully(LawKind kind);
/// The inverse of the law's task: kContinuous for the "-continuous" variants.
TaskInverse task_inverse(LawKind kind);

std::string_view law_name(LawKind kind);
/// The law of that name, or nullopt.
std::optional<LawKind> parse_law_name(std::string_view name);
/// True for the laws that weight features (Section III).
bool is_weighted(LawKind kind);
/// The other law of the same family: ibvs <-> weighted-ibvs, invariant <-> weighted-invariant,
/// ibvs-graceful <-> weighted-ibvs-graceful; the "-continuous" laws pair with "-graceful" unweighted;
/// qp-visibility <-> weighted-qp-visibility; mpc-visibility has none (itself).
LawKind counterpart(LawKind kind);

/// Where the depths Z_i of L-hat come from.
enum class DepthSource {
  kTrue,       ///< the true depth of each point (a 3D model of the object, Section VI-A-2)
  kReference,  ///< the constant approximation Z_i = Z_i* at the reference pose
  kEstimator,  ///< a depth estimator plugged into the simulator (SimulationOptions::depth_estimator)
  kModelBased, ///< estimated each step from the object's model (depth_estimation.hpp, pose by Ceres)
  kModelFree,  ///< estimated each step from a window of frames and the commanded motion (inverse depths)
};

/// The frame a perturbation twist is expressed in.
enum class TwistFrame {
  kCamera,  ///< camera frame: (v, w) of the camera in its own axes
  kWorld,   ///< object (world) axes: the camera's linear and angular velocity in the axes of o
};

/// Time profile of a perturbation over its window [start, start + duration].
enum class PerturbationProfile {
  kBump,      ///< sin^2(pi s), s = (t - start) / duration: smooth, zero at both ends (a push)
  kConstant,  ///< constant over the window
};

/// A twist added to the commanded one during a time window: the robot is pushed (Fig. 5).
struct Perturbation {
  double start = 0.0;     ///< s
  double duration = 1.0;  ///< s, > 0
  Vector6d twist = Vector6d::Zero();  ///< peak (v, w), m/s and rad/s
  TwistFrame frame = TwistFrame::kCamera;
  PerturbationProfile profile = PerturbationProfile::kBump;

  /// Profile factor in [0, 1] at time t (0 outside the window).
  double factor(double t) const;
  /// Mean of `factor` over [t0, t1], in closed form (the integrator holds it over one period).
  double mean_factor(double t0, double t1) const;
};

/// Focal length and principal point over time: f(t) = f* (1 + (scale - 1) r(t)), u0(t) = u0* +
/// drift_u r(t), with r a smoothstep from 0 at `start` to 1 at `start + duration`.
struct ZoomProfile {
  double start = 0.0;
  double duration = 1.0;          ///< s, > 0
  double final_focal_scale = 1.0;  ///< f(end) / f*, > 0; 1 means no zoom
  Eigen::Vector2d principal_point_drift = Eigen::Vector2d::Zero();  ///< pixels at the end

  /// The camera at time t, from the reference camera.
  Camera at(const Camera& reference, double t) const;
};

/// Seeded Gaussian noise on the measured pixels.
struct ImageNoise {
  double sigma = 0.0;  ///< pixels, >= 0; 0 means none
  unsigned seed = 1;
};

/// Thresholds of the settling time: the camera is settled once its deviation from the reference
/// stays below both until the end.
struct SettlingThresholds {
  double position = 1e-3;     ///< m
  double orientation = 1e-3;  ///< rad
};

/// One experiment.
struct Scenario {
  std::string name = "scenario";
  std::string description;
  double dt = 0.01;        ///< control period, s
  double duration = 10.0;  ///< s
  Camera camera;           ///< the reference camera (K* and the image bounds)
  Eigen::Matrix3Xd object_points;  ///< o_P_i, metres, at least four
  Pose cdMo;                        ///< the reference pose
  Pose cMo_initial;                 ///< where the camera starts (defaults to cdMo)
  std::vector<Perturbation> perturbations;
  ZoomProfile zoom;
  ImageNoise noise;
  double lambda = 0.5;  ///< gain, 1/s
  BellShape shape;      ///< n, m of the weight function
  InteractionEstimate interaction = InteractionEstimate::kCurrent;
  GainMatrix gain_matrix = GainMatrix::kRecomputed;
  DepthSource depth = DepthSource::kTrue;
  /// control.lambda as a map (adaptive gain), control.smooth_start, control.max_velocity,
  /// control.controlled_dof (wvs/control.hpp); the smooth start's time is t = k dt since the run began.
  ControlOptions control;
  /// control.inverse_damping and control.max_transition_points: the continuous inverse of the
  /// -continuous laws (LawOptions, whose defaults these are; the other laws do not read them).
  double inverse_damping = LawOptions{}.inverse_damping;
  int max_transition_points = LawOptions{}.max_transition_points;
  std::vector<LawKind> laws;  ///< the laws to run (the paper's four if the file has none)
  /// The arena laws' own options (the scenario's `arena:` section, docs/arena.md); their `law`
  /// member is not read: the control section above is the law's.
  VisibilityQpLawOptions qp;
  PredictiveLawOptions predictive;
  SettlingThresholds settling;
  /// The robot between the law and the pose (robot.hpp); none: the ideal loop.
  std::optional<RobotModel> robot;
  /// Rendered images and ViSP's trackers instead of the analytic projection (vision_model.hpp,
  /// docs/vision.md); none: the analytic measurement, bit for bit.
  std::optional<VisionModel> vision;

  /// @throws wvs::InvalidInput naming the bad field: dt or duration not positive, fewer than
  ///   four object points, a point behind the reference camera or outside its image, a bad
  ///   perturbation window or zoom, negative noise, no law, a bad robot section (RobotModel::validate),
  ///   `noise` given with a robot (its noise is robot.pixel_noise, per image), or a depth estimator
  ///   with a robot (the estimators are not run at the camera rate); a bad vision section, or one
  ///   in a build without ViSP ("vision": one line saying ViSP is needed).
  void validate() const;
};

/// The reference features of a scenario: the points seen from cdMo by the reference camera.
ReferenceFeatures reference_features(const Scenario& scenario);

}  // namespace wvs
