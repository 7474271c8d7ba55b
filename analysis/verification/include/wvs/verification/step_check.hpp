#pragma once
/// @file step_check.hpp
/// `wvs verify`, one control step: checks, along the simulated trajectory of a scenario, the two assumptions the
/// paper's stability argument rests on (Section III-B), and compares Eq. (9) with the exact law
/// of Eq. (8).
///
/// At every control step of each law, with W the law's weights (gamma_uv on the rows of each
/// point; 1 on the measured points of an unweighted law), L-hat the interaction matrix the law
/// uses and L the true one (the same formula with the true depths and the true current K):
///
///  - the paper's condition: lambda_min of the symmetric part of C* W L, C* = (W* L*)^+ (the text
///    after Eq. 9: then e converges if C* W L > 0);
///  - the closed loop: with the law's own C (recomputed or fixed), e-dot = -lambda M e with
///    M = C W L (C W L-hat)^-1, so the law converges locally if M + M^T > 0: lambda_min of the
///    symmetric part of M (this is the verdict's positivity; with L-hat = L it is exactly 1);
///  - the term Eq. (9) drops from Eq. (8): |(C W L-hat)^-1 C W-dot (s - s*)| / |v_c|, with
///    w_i-dot = grad gamma_uv(p_i) . p_i-dot from the analytic gradient (`point_weight`) and the
///    true image motion p_i-dot = K-dot m_i + K_2x2 L_i (v_c + v_perturbation) (zoom included).
///
/// For the invariant laws s = q and L = L_q (Section IV); W-dot (s - s*) is taken as the paper
/// writes it (rows w_i-dot (q_i - q_i*)), not counting that q and q* themselves move with the weights.

#include <limits>
#include <memory>

#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {

/// Pass/fail thresholds of `wvs verify`.
struct VerifyThresholds {
  /// The closed-loop matrix must have lambda_min(sym) > this at every step (dimensionless).
  double min_eigenvalue = 0.0;
  /// The dropped W-dot term may reach this fraction of |v_c| (dimensionless).
  double max_wdot_ratio = 0.1;

  /// @throws wvs::InvalidInput naming the field ("min_eigenvalue", "max_wdot_ratio") if not
  ///   finite, or max_wdot_ratio < 0.
  void validate() const;
};

/// The three quantities at one control step.
struct StepCheck {
  int step = 0;
  double t = 0.0;  ///< s
  /// lambda_min((C* W L + (C* W L)^T) / 2), C* = (W* L*)^+; NaN if W* L* has rank < 6 (the
  /// reference weights leave a dof uncontrolled) and the law recomputes C.
  double paper_min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  /// lambda_min of the symmetric part of C W L (C W L-hat)^-1 with the law's C; -inf when
  /// C W L-hat is singular (a dof the law does not control).
  double closed_loop_min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  /// |(C W L-hat)^-1 C W-dot (s - s*)| / |v_c|; 0 when both are below 1e-12.
  double wdot_ratio = std::numeric_limits<double>::quiet_NaN();
  /// With a robot section (robot.hpp): the spectral radius of the frozen loop with its latency,
  /// e_{j+1} = e_j - lambda T M e_{j-d} over camera periods T (delayed_spectral_radius); stable if
  /// < 1. The actuator's lag and limits are not in it. NaN without a robot, when M is undefined,
  /// or beyond kMaxDelayedFrames frames of latency.
  double delayed_spectral_radius = std::numeric_limits<double>::quiet_NaN();
};

/// Computes a StepCheck from the simulator's per-step view (use it inside a StepObserver).
/// Holds C* of the law, computed at the first step from the law's reference and options.
class StepChecker {
 public:
  explicit StepChecker(const Scenario& scenario);
  ~StepChecker();
  StepChecker(StepChecker&&) noexcept;
  StepChecker& operator=(StepChecker&&) noexcept;

  /// @throws wvs::DegenerateConfiguration if the law uses C fixed at the reference and W* L* has
  ///   rank below 6 (C* undefined).
  StepCheck operator()(const StepView& view);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace wvs
