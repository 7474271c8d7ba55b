#pragma once
/// @file control.hpp
/// The control options a user of ViSP's vpServo or of Corke's toolbox expects, applied after
/// Eq. (9) by both laws through the one function `apply_control`, so that the image-based and the
/// invariant laws cannot drift apart:
///  - an adaptive gain, the semantics of ViSP's vpAdaptiveGain (Kermorgant and Chaumette, "Dealing
///    with constraints in sensor-based robot control", 2014): lambda(x) = a exp(-b x) + c with
///    a = lambda(0) - lambda(inf), b = lambda'(0) / a, c = lambda(inf), where x is the infinity
///    norm of the task error e = C W (s - s*) (Eq. 4), as vpServo passes e1 = L-hat^+ (s - s*);
///  - a smooth start, the semantics of vpServo::computeControlLaw(double t) (Mansard and
///    Chaumette, "Task sequencing for high-level sensor-based control", 2007, Eq. 17):
///    v = -lambda (d - d(0) exp(-mu t)) + v_ff, d the twist of Eq. (9) per unit gain, so that the
///    twist starts from zero (or from the feed-forward) instead of jumping to -lambda d(0);
///  - a saturation of the twist, the semantics of vpRobot::saturateVelocities: the whole twist is
///    scaled by the one factor that brings every component within its bound (the direction is kept);
///  - a choice of controlled dof, vpServo::setCameraDoF: L-hat times diag(dof), so the twist is
///    zero on the other dof and the least-squares solution of the task on the controlled ones.
/// Every one is continuous in the state (the infinity norm, exp(-mu t), the saturation factor), so
/// the weighted laws stay continuous with any of them (tests/simulation/simulator_test.cpp).

#include <Eigen/Core>
#include <optional>
#include <string>

#include "wvs/pose.hpp"

namespace wvs {

struct LawDiagnostics;

/// Which of the six dof (vx, vy, vz, wx, wy, wz) the law controls; true for all by default.
using DofMask = Eigen::Array<bool, 6, 1>;

/// lambda(x) = a exp(-b x) + c (vpAdaptiveGain::initStandard): a = at_zero - at_infinity,
/// b = slope_at_zero / a (b = 0 if a is 0 to within an epsilon, as ViSP), c = at_infinity.
struct AdaptiveGain {
  double at_zero = 4.0;        ///< lambda(0), 1/s
  double at_infinity = 0.4;    ///< lambda(inf), 1/s
  double slope_at_zero = 30.0; ///< lambda'(0) in ViSP's sign convention (b = slope / a), 1/s per unit of x

  /// lambda(x) for x = ||e||_inf >= 0.
  double operator()(double x) const;
  /// @throws wvs::InvalidInput ("lambda.at_zero", "lambda.at_infinity", "lambda.slope_at_zero",
  ///   after `path`) if a value is not finite, a gain is not positive or the slope is negative.
  void validate(const std::string& path = "") const;
};

/// vpServo::computeControlLaw(double t): the initial twist decays as exp(-mu t).
struct SmoothStart {
  double mu = 4.0;  ///< 1/s, > 0 (vpServo's default)
  /// @throws wvs::InvalidInput("smooth_start.mu", after `path`) if mu is not finite and positive.
  void validate(const std::string& path = "") const;
};

/// The options of this file; part of LawOptions (`LawOptions::control`).
struct ControlOptions {
  /// When set, replaces LawOptions::lambda by lambda(||e||_inf).
  std::optional<AdaptiveGain> adaptive_gain;
  /// None: off (the twist jumps to -lambda d(0) at the first step, as vpServo's computeControlLaw()).
  std::optional<SmoothStart> smooth_start;
  /// Bounds on |v_i| (m/s, rad/s), each finite and > 0; none: no saturation.
  std::optional<Vector6d> max_velocity;
  DofMask controlled_dof = DofMask::Constant(true);

  /// @throws wvs::InvalidInput naming the bad field (lambda.*, smooth_start.mu, max_velocity[i],
  ///   controlled_dof when no dof is left), after `path` ("control." in a scenario).
  void validate(const std::string& path = "") const;
};

/// The state the smooth start carries from step to step, kept in the law's workspace
/// (`Workspace::control`) so that `compute` stays a function of its arguments: set `t` before each
/// call; `initial` is set by the call at t = 0 (or by the first call if it is empty) and read by
/// the others. A stateless caller (`wvs step`) passes both in and reads `initial` back.
struct ControlState {
  double t = 0.0;                   ///< time since the run began, s (read by the smooth start only)
  std::optional<Vector6d> initial;  ///< d(0): the twist of Eq. (9) per unit gain at t = 0
};

/// The terms of one solve of Eq. (9), from `solve_weighted_task_terms` (task.hpp).
struct TaskTerms {
  Vector6d e = Vector6d::Zero();     ///< e = C W (s - s*), Eq. (4)
  Vector6d d = Vector6d::Zero();     ///< (C W L-hat)^-1 e: the twist per unit gain (= e with C recomputed)
  Vector6d v_ff = Vector6d::Zero();  ///< (C W L-hat)^-1 C W s*-dot; zero without feed-forward
};

/// v = -lambda (d - d(0) exp(-mu t)) + v_ff, then saturated: the one place where the gain, the
/// smooth start and the saturation meet the law. Sets diag.gain and diag.saturation_scale.
/// Allocates nothing.
void apply_control(const ControlOptions& options, double lambda, const TaskTerms& terms, ControlState& state,
                   Vector6d& v, LawDiagnostics& diag);

/// The factor s in (0, 1] such that every |s v_i| <= max_velocity_i (1 if v is within bounds):
/// vpRobot::saturateVelocities' scale.
double saturation_scale(const Vector6d& v, const Vector6d& max_velocity);

}  // namespace wvs
