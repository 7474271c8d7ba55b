#pragma once
/// @file simulator.hpp
/// The closed loop of the paper's simulations (Sections II-A and V) and experiments (Section VI):
/// at each control period dt the camera (possibly zooming) images the object, the law computes a
/// twist v_c from what it sees, and the camera pose is integrated exactly over dt under v_c plus
/// the perturbation twist that pushes the robot away from its reference pose.
///
/// A point is measured when the camera sees it (in front and strictly inside the image, as
/// `Camera::sees`; with image noise, the noisy pixel must be inside); otherwise its pixels are NaN
/// and `measured` is false, and the laws never read them. The per-step observer exposes everything a stability check along the trajectory needs
/// (`wvs verify`): the camera, the measurement, the true points (hence the true L), the law and its
/// workspace (W, W L-hat, C). A depth estimator (depth_estimator.hpp) can be plugged in for
/// `DepthSource::kEstimator`. `reference_features` is in scenario.hpp.
///
/// With a robot section (Scenario::robot, robot.hpp) the loop is a robot's: images at the camera
/// period with noise, rounding and tracking faults, the law reading the image of `latency_frames`
/// frames ago (with the camera that took it) and holding it between images, and the pose
/// integrated under the actuator's applied twist (lag, limits) rather than the commanded one.
/// Without it the loop above runs unchanged, bit for bit.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "wvs/simulation/depth_estimator.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/servo_law.hpp"

namespace wvs {

/// The default bound on the control steps of one run (duration / dt): a run that could never
/// finish in reasonable time (dt = 1e-9 s by a typo) is refused before it starts, not killed
/// after hours. `wvs simulate --max-steps N` and `wvs verify --max-steps N` raise it.
inline constexpr long kDefaultMaxSteps = 10'000'000;

/// The control steps of a run, floor(duration / dt) + 1 (t = 0 included), as a double so that
/// a huge ratio does not overflow.
double step_count(double duration, double dt);

/// @throws wvs::InvalidInput("dt", ...) if a run of `duration` at `dt` has more than `max_steps`
///   steps (or `max_steps` < 1); `what` names the run in the message ("the dt / 10 run").
void require_step_count(double duration, double dt, long max_steps, const std::string& what = "the run");

/// Everything about one control step, handed to the observer right after the law's compute.
struct StepView {
  int step = 0;
  double t = 0.0;  ///< s
  const Camera& camera;                   ///< current camera (zoomed)
  const Pose& cMo;                        ///< true pose at t
  const Pose& cdMo;                       ///< reference pose
  const Eigen::Matrix3Xd& c_points;       ///< true points in the camera frame (true depths: row 2)
  const FeatureMeasurement& measurement;  ///< what the law was given (noisy pixels, its depths)
  const ServoLaw& law;
  const ServoLaw::Workspace& workspace;  ///< the law's scratch after compute: W L-hat, W, ...
  const LawOutput& output;               ///< v_c, weights, errors, diagnostics
  const Vector6d& v_perturbation;        ///< camera-frame perturbation twist applied over [t, t + dt]
  /// The twist the robot applies over [t, t + dt] (robot.hpp): output.v_c itself in the ideal loop.
  const Vector6d& v_applied;
};

using StepObserver = std::function<void(const StepView&)>;

/// One row of the recorded trajectory.
struct TrajectorySample {
  double t = 0.0;
  Vector6d v_c = Vector6d::Zero();           ///< commanded twist (m/s, rad/s)
  Vector6d v_perturbation = Vector6d::Zero();
  Pose cdMc;                                 ///< camera pose in the reference camera frame
  double focal = 0.0;                        ///< fx, pixels
  int measured = 0;
  int weighted = 0;
  Eigen::VectorXd weights;  ///< gamma_uv (or the law's W) per point
  Eigen::Matrix2Xd pixels;  ///< NaN where not measured (with a robot: the image the law read)
  Vector6d v_applied = Vector6d::Zero();  ///< the twist applied (v_c in the ideal loop)
};

/// A point entering or leaving the image, and the jump of the velocity at that step.
struct VisibilityEvent {
  double t = 0.0;  ///< s, first step at which the new visibility is seen
  int point = 0;
  bool entered = false;  ///< false: it left
  double jump = 0.0;     ///< ||v_c(t) - v_c(t - dt)||, mixed m/s and rad/s
};

/// Why a law stopped before the end of the scenario, from the type of what it threw.
enum class StopCause {
  kNone,            ///< completed
  kTooFewPoints,    ///< InsufficientFeatures with points still carrying weight (below the law's minimum)
  kAllPointsLost,   ///< InsufficientFeatures with no point carrying weight
  kSingularS,       ///< DegenerateConfiguration of the invariant space (S singular, Eq. 11)
  kOtherDegenerate, ///< another DegenerateConfiguration (a singular C W L-hat, ...)
  kInvalidInput,    ///< bad input to the law at that step (e.g. a point behind the camera: Z <= 0)
};

/// How one law did.
struct LawRun {
  LawKind kind = LawKind::kImageBased;
  double dt = 0.0;
  bool completed = false;    ///< ran to the end of the scenario
  double stop_time = 0.0;    ///< s, the last time simulated (the time of failure if not completed)
  std::string stop_reason;   ///< why the law could not continue; empty if completed
  StopCause stop_cause = StopCause::kNone;
  int steps = 0;             ///< control steps computed

  /// max_k ||v_c(k) - v_c(k-1)|| over the six components (m/s and rad/s mixed, as in Fig. 2a-b).
  double max_step_change = 0.0;
  double max_step_change_time = 0.0;  ///< s
  std::vector<VisibilityEvent> events;
  double peak_position_deviation = 0.0;     ///< max ||t(cdMc)||, m
  double peak_orientation_deviation = 0.0;  ///< max angle of R(cdMc), rad
  double final_position_error = 0.0;        ///< m
  double final_orientation_error = 0.0;     ///< rad
  /// RMS over all points of ||m_i - m_i*|| (normalized coordinates, true projections) at the end:
  /// zero exactly at the reference pose, whatever the zoom.
  double final_error = 0.0;
  /// Time after which the deviation stays within the settling thresholds; nullopt if it does not
  /// settle by the end.
  std::optional<double> settling_time;
  int fewest_measured = 0;
  int fewest_weighted = 0;
  double smallest_singular_value = 0.0;  ///< min over the run of sigma_min(W L-hat)
  /// Filled if SimulationOptions::record_trajectory (one sample per step, O(steps x points) memory;
  /// the CLI never asks for it: `wvs simulate` streams the CSV and plots from the file).
  std::vector<TrajectorySample> trajectory;
  /// Memory held per step otherwise: none. `events` grows with the visibility changes only.
  /// With a vision section: frames rendered, tracking errors, lost and re-acquired events (and, for
  /// a run that writes a CSV, every tracked point's error and distance to the border).
  std::optional<VisionSummary> vision;
};

struct SimulationOptions {
  bool record_trajectory = false;
  std::filesystem::path csv_file;  ///< if set, the time series is written there step by step
  StepObserver observer;
  DepthEstimatorFactory depth_estimator;  ///< required for DepthSource::kEstimator
  /// Called now and then with the simulated time (s), for a progress line.
  std::function<void(double t)> progress;
  bool full_diagnostics = true;  ///< singular values of W L-hat at each step
  /// Eq. (8) in the image-based laws (LawSettings::exact_weight_rate); an invariant law refuses it.
  bool exact_weight_rate = false;
  /// Refuse a run of more steps than this (require_step_count) before it starts.
  long max_steps = kDefaultMaxSteps;
};

/// The fraction of its peak deviation a run must end within to have converged (`converged`).
inline constexpr double kConvergedFraction = 0.05;

/// The one convergence test of the sweeps, the margins and the replays: the run completed and
/// ended back near the reference, within `fraction` of its peak deviation (or the settling
/// thresholds, whichever is larger), in position and in orientation.
bool converged(const LawRun& run, const SettlingThresholds& settling, double fraction = kConvergedFraction);

/// Runs one law through the scenario. A law that throws (too few weighted points, a degenerate
/// configuration) stops the run at that time: `completed` is false, `stop_reason` says when and
/// why, and the CSV keeps the rows written so far.
/// The CSV is written row by row as the run goes (nothing of it is held in memory); a row that
/// cannot be written (disk full) stops the run with an InvalidInput naming the file.
/// @throws wvs::InvalidInput if the scenario is invalid, the law is not available, the CSV cannot
///   be written, the run has more than `max_steps` steps, or DepthSource::kEstimator is asked for
///   without an estimator.
LawRun simulate_law(const Scenario& scenario, LawKind kind, const SimulationOptions& options = {});

/// The continuity measure: the same scenario at dt and dt / 10.
struct ContinuityMeasure {
  double max_step_change = 0.0;               ///< at dt
  double max_step_change_at_dt_over_10 = 0.0;  ///< at dt / 10
  /// max_step_change / max_step_change_at_dt_over_10: about 10 for a continuous law (its change
  /// per step is proportional to dt), about 1 for one that jumps.
  double ratio = 0.0;
};

ContinuityMeasure continuity(const LawRun& at_dt, const LawRun& at_dt_over_10);

/// A whole experiment: every law of the scenario at dt, and again at dt / 10 for the continuity
/// measure.
struct Experiment {
  Scenario scenario;
  std::vector<LawRun> runs;          ///< at dt, in the scenario's order of laws
  std::vector<LawRun> fine_runs;     ///< at dt / 10, same order (empty if not asked for)
  std::vector<std::filesystem::path> csv_files;  ///< one per law (empty paths if no folder)
};

struct ExperimentOptions {
  std::filesystem::path out_dir;  ///< CSV files `<law>.csv` go there; none if empty
  bool continuity = true;         ///< also run at dt / 10
  /// Progress: which law, whether this is the dt / 10 run, the simulated time (s).
  std::function<void(LawKind kind, bool fine, double t)> progress;
  DepthEstimatorFactory depth_estimator;
  /// Bound on the steps of each run, the dt / 10 runs included (require_step_count).
  long max_steps = kDefaultMaxSteps;
  /// Keep each run's trajectory at dt (SimulationOptions::record_trajectory; not the dt / 10 runs):
  /// O(steps x points) memory, for callers that want the time series in memory (Python's simulate).
  bool record_trajectory = false;
  /// SimulationOptions::full_diagnostics of every run. Off: the real-time path of the sweeps,
  /// whose solves round differently from the eigendecomposition's (task.cpp), so that a replay of
  /// a sweep's variant (wvs/verification/sweep_replay.hpp) is the sweep's run bit for bit; the
  /// singular values of W L-hat are then not computed (NaN in the report).
  bool full_diagnostics = true;
};

/// Runs every law of the scenario; a law that stops early does not stop the others.
/// @throws wvs::InvalidInput as simulate_law, or if the output folder cannot be created; a run
///   over `max_steps` (at dt or at dt / 10) is refused before the first law starts.
Experiment run_experiment(const Scenario& scenario, const ExperimentOptions& options = {});

}  // namespace wvs
