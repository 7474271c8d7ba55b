#pragma once
/// @file sweep.hpp
/// `wvs verify --sweep`: seeded random variants of a scenario (perturbation amplitude and
/// direction, zoom, gain, weight shape), every law run on each with the closed-loop positivity
/// check of step_check.hpp, and the fractions that stay positive and converge.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/verification/step_check.hpp"

namespace wvs {

struct SweepVariant;

/// How the variants of a scenario are drawn. Every sample i is drawn from its own generator
/// seeded with (seed, i), so the sweep does not depend on the number of threads.
struct SweepOptions {
  int samples = 100;
  unsigned seed = 1;
  int threads = 0;  ///< 0: std::thread::hardware_concurrency()
  VerifyThresholds thresholds;
  /// The perturbation twists are scaled by an amplitude drawn uniformly in [0, max_amplitude].
  double max_amplitude = 3.0;
  /// ... and turned (linear and angular parts alike) by a rotation of random axis and an angle
  /// drawn uniformly in [0, max_direction_angle] (rad).
  double max_direction_angle = 0.6;
  /// The zoom's focal change (final_focal_scale - 1) is scaled by a factor in [1 - z, 1 + z].
  double zoom_spread = 0.5;
  /// lambda is scaled by a factor drawn log-uniformly in [1 / gain_spread, gain_spread].
  double gain_spread = 2.0;
  /// n and m are drawn uniformly in [shape_min, shape_max].
  double shape_min = 2.5;
  double shape_max = 6.0;
  /// With a robot section (robot.hpp) only, from a generator of their own (the draws above do not
  /// change): the latency drawn uniformly in whole frames from 0 to this (-1: 2 d + 2, d the
  /// scenario's), and the lag time constants scaled log-uniformly in [1 / lag_spread, lag_spread].
  int max_latency_frames = -1;
  double lag_spread = 2.0;
  int amplitude_bins = 6;  ///< bins of the table and plot over [0, max_amplitude]
  /// What is drawn. A quantity not drawn keeps the scenario's value (amplitude 1, no turn of the
  /// direction, the scenario's zoom, lambda, n and m); the generator still advances over it, so
  /// the other quantities of sample i are the same whichever are fixed.
  bool draw_amplitude = true;
  bool draw_direction = true;
  bool draw_zoom = true;
  bool draw_gain = true;
  bool draw_shape = true;
  /// Called from the calling thread about ten times a second: samples done, total.
  std::function<void(int done, int total)> progress;
  /// Bound on the steps of each run (wvs::require_step_count), checked before the first starts.
  long max_steps = kDefaultMaxSteps;
  /// Applied to every variant once drawn, before it runs: a tuning sets n, m (and lambda) to its
  /// candidate there, keeping every other draw, so that its candidates meet the same
  /// perturbations (common random numbers). Must depend on the variant alone (it runs once per
  /// sample, on every process).
  std::function<void(SweepVariant&)> adjust_variant;

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

/// The perturbation of one sample.
struct SweepVariant {
  int index = 0;
  double amplitude = 1.0;
  Eigen::Vector3d direction_rotation = Eigen::Vector3d::Zero();  ///< rotation vector, rad
  double focal_scale = 1.0;  ///< final_focal_scale of the variant
  double lambda = 0.5;
  double n = 3.0;
  double m = 3.0;
  int latency_frames = 0;  ///< robot only (the scenario's otherwise)
  double lag_scale = 1.0;  ///< robot only: factor on every time constant
};

/// Why a law did not end stable on a variant (the first that applies, in this order).
enum class SweepFailure {
  kNone,            ///< stable: positive and converged
  kAllPointsLost,   ///< stopped: no point carried weight any more
  kTooFewPoints,    ///< stopped: fewer weighted points than the law needs (its minimum)
  kSingularS,       ///< stopped: the invariant space's S singular (Eq. 11)
  kStoppedOther,    ///< stopped: another degenerate configuration or bad input at a step
  kDiverged,        ///< completed, ending at its largest deviation from the reference (moving away)
  kNotConverged,    ///< completed, coming back but not within 5 % of the peak by the end
  kNotPositive,     ///< converged, but the closed loop lost positivity at some step
};
inline constexpr int kSweepFailureCount = 8;
/// "stable", "all-points-lost", "too-few-points", "S-singular", "stopped-other", "diverged",
/// "not-converged", "not-positive".
std::string_view failure_name(SweepFailure failure);

/// How one law did on one variant.
struct SweepOutcome {
  bool completed = false;
  bool positive = false;   ///< closed-loop lambda_min > threshold at every step
  /// Completed, and back within 5 % of the peak deviation from the reference pose (or within the
  /// scenario's settling thresholds, whichever is larger) at the end, in position and orientation.
  bool converged = false;
  double min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  double final_error = std::numeric_limits<double>::quiet_NaN();
  int steps = 0;  ///< control steps computed (LawRun::steps): all of them if completed
  /// Fewest points measured at any step (LawRun::fewest_measured); -1 if the run could not start.
  int fewest_measured = -1;
  /// A point left the image (was not measured) at some step: fewest_measured below the object's
  /// point count. With a vision section, "measured" is "tracked", so a lost track counts too.
  bool point_left = false;
  std::string stop_reason;
  SweepFailure failure = SweepFailure::kNone;
};

struct SweepSample {
  SweepVariant variant;
  std::vector<SweepOutcome> outcomes;  ///< one per law, in the order of SweepResult::laws
};

/// Fractions of one law, overall or over one amplitude bin.
struct SweepFractions {
  int samples = 0;
  double positive = 0.0;
  double converged = 0.0;
  double stable = 0.0;  ///< positive and converged
  double point_left = 0.0;  ///< runs in which a point left the image (SweepOutcome::point_left)
};

struct SweepResult {
  std::string scenario;
  std::vector<LawKind> laws;
  std::vector<SweepSample> samples;
  std::vector<SweepFractions> overall;  ///< per law
  std::vector<double> bin_edges;        ///< amplitude_bins + 1 edges
  std::vector<std::vector<SweepFractions>> by_amplitude;  ///< [law][bin]
  std::vector<std::vector<int>> failures;                 ///< [law][SweepFailure]: variants of each class
};

/// Draws the variant of sample `index` (options.adjust_variant not applied).
SweepVariant draw_variant(const Scenario& scenario, const SweepOptions& options, int index);
/// The variant sample `index` runs: draw_variant, then options.adjust_variant if set.
SweepVariant sweep_variant(const Scenario& scenario, const SweepOptions& options, int index);
/// The scenario with that variant applied.
Scenario apply_variant(const Scenario& scenario, const SweepVariant& variant);

/// Called at every step of a sweep's run with the closed-loop lambda_min the sweep checked there
/// (NaN on a step it does not check: see sweep_outcome).
using SweepStepObserver = std::function<void(const StepView& view, double closed_loop_min_eigenvalue)>;

/// How one law does on one variant (`variant` = apply_variant of the scenario), judged as the sweep
/// judges it: the real-time path of the law (no full diagnostics), positivity lambda_min of
/// sym(C W L (C W L-hat)^-1) above options.thresholds.min_eigenvalue at every checked step
/// (every step of the paper's laws; the nominal steps of the graceful laws; none of the
/// continuous laws, whose C is not (W L-hat)^+), convergence within 5 % of the peak deviation.
/// A law that throws at a step stops the run, and any other wvs::Error during it ends it as
/// kStoppedOther: the outcome says why, nothing is thrown.
SweepOutcome sweep_outcome(const Scenario& variant, LawKind kind, const SweepOptions& options,
                           const SweepStepObserver& observer = {});

/// Runs options.samples variants of the scenario, every law on each, on options.threads threads.
/// @throws wvs::InvalidInput if the scenario or the options are invalid.
SweepResult run_sweep(const Scenario& scenario, const SweepOptions& options);

}  // namespace wvs
