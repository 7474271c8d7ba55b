#pragma once
/// @file verify.hpp
/// `wvs verify` on one scenario: every law run with a StepChecker (step_check.hpp) at each step,
/// the worst values along the trajectory and the verdict, and Eq. (8) against Eq. (9) for the
/// weighted image-based law.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/verification/step_check.hpp"

namespace wvs {

/// The worst value of a quantity along a run, and where.
struct WorstValue {
  double value = std::numeric_limits<double>::quiet_NaN();  ///< NaN if no step had one
  int step = -1;
  double t = std::numeric_limits<double>::quiet_NaN();  ///< s
};

/// Eq. (8) against Eq. (9): the same scenario run with ImageBasedLawOptions::exact_weight_rate.
struct ExactLawComparison {
  LawRun run;                  ///< the run with Eq. (8)
  int compared_steps = 0;      ///< steps both runs reached
  /// Of the whole twist: max_k |v_8(k) - v_9(k)|, m/s and rad/s mixed (a test of equality, where
  /// the units do not matter; read the translation and rotation parts below for sizes).
  double max_velocity_gap = 0.0;
  double max_velocity_gap_time = 0.0;  ///< s
  double rms_velocity_gap = 0.0;  ///< sqrt(mean_k |v_8(k) - v_9(k)|^2), units mixed as above
  double peak_velocity = 0.0;     ///< max_k |v_9(k)|, for scale
  double max_translation_gap = 0.0;  ///< m/s: max_k |(vx, vy, vz)_8 - (vx, vy, vz)_9|
  double max_rotation_gap = 0.0;     ///< rad/s: the same for (wx, wy, wz)
  /// Per step, for the plots: the whole twist's gap (units mixed), its translation (m/s) and its
  /// rotation (rad/s), each plotted on an axis of its own.
  std::vector<double> t, gap, translation_gap, rotation_gap;
};

/// The verification of one law.
struct LawVerification {
  LawKind kind = LawKind::kImageBased;
  LawRun run;                     ///< the run with Eq. (9) (the law as shipped)
  std::vector<StepCheck> steps;
  WorstValue paper_min_eigenvalue;       ///< smallest
  WorstValue closed_loop_min_eigenvalue; ///< smallest
  WorstValue wdot_ratio;                 ///< largest
  WorstValue delayed_spectral_radius;    ///< largest (robot section only)
  std::optional<ExactLawComparison> exact;  ///< weighted image-based laws only

  bool positive = false;    ///< closed-loop lambda_min > threshold at every step
  bool paper_condition = false;  ///< C* W L > threshold at every step (reported, not in the verdict)
  bool wdot_small = false;  ///< W-dot ratio <= threshold at every step
  /// With a robot: the frozen delayed loop has a spectral radius < 1 at every step; true without.
  bool delay_stable = true;
  bool passed = false;      ///< completed && positive && wdot_small && delay_stable
  std::string reason;       ///< why it failed (empty if passed)
};

struct Verification {
  std::string scenario;
  VerifyThresholds thresholds;
  std::vector<LawVerification> laws;
  bool passed = false;  ///< every law passed
};

struct VerifyOptions {
  VerifyThresholds thresholds;
  bool compare_exact_law = true;  ///< run the weighted image-based laws again with Eq. (8)
  /// Called now and then: the law, whether this is the Eq. (8) run, the simulated time (s).
  std::function<void(LawKind kind, bool exact, double t)> progress;
  /// Bound on the steps of each run (wvs::require_step_count), checked before the first starts.
  /// verify keeps one StepCheck per step in memory, so this also bounds its memory.
  long max_steps = kDefaultMaxSteps;
};

/// Runs and checks every law of the scenario. A law whose run stops early fails with the reason.
/// @throws wvs::InvalidInput if the scenario or the thresholds are invalid, or a run has more
///   than `max_steps` steps.
Verification verify_scenario(const Scenario& scenario, const VerifyOptions& options = {});

}  // namespace wvs
