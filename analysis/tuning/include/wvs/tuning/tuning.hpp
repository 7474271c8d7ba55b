#pragma once
/// @file tuning.hpp
/// Choosing the shape n, m of the bell weight gamma of Section III-A (wvs::bell) from the two
/// numbers of Eq. (2) of García-Aracil, Pérez, Sabater, Malis et al., "Preserving the continuity of
/// visual servoing despite changing image features" (IROS 2004):
///
///   gamma(x_min + beta L)     >= 1 - alpha      (x_beta: still nearly full weight)
///   gamma(x_min + beta/2 L)   <= alpha          (x_half_beta: nearly no weight)     (2)
///
/// with L = x_max - x_min, 0 < alpha, beta < 0.5, and by symmetry about x_med the same at
/// x_max - beta L and x_max - beta/2 L (Eq. 3).
///
/// Taking logarithms twice makes both conditions linear in (n, m): with d = x - x_med and
/// P = (x - x_min)(x_max - x), -ln gamma = |d|^{2n} / P^m, so
///
///   2n ln|d_beta|      - m ln P_beta      <= ln(-ln(1 - alpha))
///   2n ln|d_half_beta| - m ln P_half_beta >= ln(-ln(alpha))
///
/// The feasible (n, m) set is the intersection of two half-planes (a wedge) whose vertex is the
/// exact pair that meets both with equality.
///
/// Scale: for n != m the bell is not scale invariant (|d|^{2n} has degree 2n, P^m degree 2m), so
/// the answer depends on the pixel range, not just on alpha and beta. For n = m the bell is
/// exp(-(d^2 / P)^n), which depends on x only through (x - x_min) / L.

#include <optional>
#include <string>
#include <vector>

#include "wvs/errors.hpp"

namespace wvs {

/// Alpha, beta and the image interval of Eq. (2). Defaults: the paper's case (alpha = 0.1,
/// beta = 0.2, a 500-pixel image).
struct TuningProblem {
  double alpha = 0.1;   ///< weight lost at x_beta, and left at x_half_beta; in (0, 0.5)
  double beta = 0.2;    ///< distance from the border, as a fraction of L, of x_beta; in (0, 0.5)
  double x_min = 0.0;   ///< image interval [px]
  double x_max = 500.0; ///< [px], > x_min

  /// @throws wvs::InvalidInput naming "alpha", "beta", "x_min" or "x_max" (NaN, out of range,
  ///   x_min >= x_max).
  void validate() const;

  double length() const { return x_max - x_min; }
  double x_beta() const { return x_min + beta * length(); }             ///< Eq. (2), first line
  double x_half_beta() const { return x_min + 0.5 * beta * length(); }  ///< Eq. (2), second line
  double x_beta_mirror() const { return x_max - beta * length(); }      ///< Eq. (3), first line
  double x_half_beta_mirror() const { return x_max - 0.5 * beta * length(); }  ///< Eq. (3), second
};

/// What the optimiser looks for among the pairs that satisfy Eq. (2).
enum class TuningObjective {
  /// Minimise max_x |d gamma / dx| [1/px]: the gentlest bell that meets Eq. (2). This bounds the
  /// W-dot term that Eq. (9) drops from Eq. (8) (|gamma-dot| <= max|gamma'| |x-dot|), so it is
  /// the choice that serves the law's own approximation best. The default.
  gentlest_transition,
  /// Maximise the width [px] of the band where gamma >= 1 - alpha (the widest flat top). The
  /// steeper the bell the wider the band, so the optimum lies on the box n, m <= max_order.
  widest_flat_top,
};

const char* to_string(TuningObjective objective);

/// @throws wvs::InvalidInput naming "objective" for an unknown name.
TuningObjective tuning_objective_from_string(const std::string& name);

struct TuningOptions {
  TuningObjective objective = TuningObjective::gentlest_transition;
  /// Integer n, m: the integer lattice of the box [min_order, max_order]^2 is enumerated, every
  /// point is checked against Eq. (2) on gamma itself, and the best feasible point by the
  /// objective is kept (exhaustive, so it is the integer optimum within the box).
  bool integer = false;
  double min_order = 0.5;   ///< lower bound of n and m (n >= 1/2 keeps gamma' finite at x_med)
  double max_order = 20.0;  ///< upper bound of n and m (box of the optimiser and of the lattice)
  double xtol_rel = 1e-10;  ///< NLopt's relative tolerance on (n, m)
  int max_evaluations = 3000;
  /// Safety margin of the constraints in the log-log form, so that COBYLA's small violations
  /// cannot make the optimised pair miss Eq. (2): a relative margin of 1e-9 on -ln gamma.
  double constraint_margin = 1e-9;

  /// @throws wvs::InvalidInput naming the field (min_order <= 0, max_order <= min_order, NaN,
  ///   xtol_rel <= 0, max_evaluations < 1, constraint_margin < 0).
  void validate() const;
};

/// A condition of Eq. (2) or (3) holds if its margin is >= -kEq2RoundingTolerance. The exact pair
/// (a 2x2 solve in ln n, ln m) meets both with equality up to rounding: its margins are about 1e-13
/// on either side of zero (tuning_test), and without this allowance the pair that defines the
/// boundary would read as missing it half the time. 1e-10 in gamma is a thousand times that
/// rounding and far below anything a weight can show (a pixel moves gamma by about 1e-3 near x_beta).
inline constexpr double kEq2RoundingTolerance = 1e-10;

/// Both sides of Eq. (2) and Eq. (3) for one pair (n, m).
struct Eq2Check {
  double n = 0.0;
  double m = 0.0;
  double x_beta = 0.0, x_half_beta = 0.0;                ///< Eq. (2) points [px]
  double x_beta_mirror = 0.0, x_half_beta_mirror = 0.0;  ///< Eq. (3) points [px]
  double required_at_beta = 0.0;       ///< 1 - alpha: gamma must be >= this at x_beta
  double required_at_half_beta = 0.0;  ///< alpha: gamma must be <= this at x_half_beta
  double gamma_at_beta = 0.0, gamma_at_half_beta = 0.0;                ///< Eq. (2) left sides
  double gamma_at_beta_mirror = 0.0, gamma_at_half_beta_mirror = 0.0;  ///< Eq. (3) left sides
  /// Margins, >= 0 where the condition holds (>= -kEq2RoundingTolerance: see there):
  /// gamma(x_beta) - (1 - alpha) and alpha - gamma(x_half_beta); the _mirror ones likewise for Eq. (3).
  double margin_beta = 0.0, margin_half_beta = 0.0;
  double margin_beta_mirror = 0.0, margin_half_beta_mirror = 0.0;
  bool satisfies_eq2 = false;
  bool satisfies_eq3 = false;
  bool satisfies = false;  ///< both
};

/// Evaluates Eq. (2) and Eq. (3) at (n, m) with wvs::bell.
/// @throws wvs::InvalidInput if the problem does not validate or n, m is not finite and positive.
Eq2Check check(const TuningProblem& problem, double n, double m);

/// The pair that meets both conditions of Eq. (2) with equality (the vertex of the feasible wedge).
struct ExactPair {
  double n = 0.0;
  double m = 0.0;
  bool usable = false;  ///< false if the 2x2 system is singular or its solution is not positive
  std::string message;
};

/// The answer of the optimiser (or of the lattice enumeration), Ceres-Summary style.
struct OptimizedPair {
  double n = 0.0;
  double m = 0.0;
  double objective = 0.0;     ///< value of TuningOptions::objective at (n, m)
  std::string method;         ///< "NLopt LN_COBYLA" or "integer lattice enumeration"
  std::string status;         ///< NLopt's result name (e.g. "XTOL_REACHED"), or "ENUMERATED"
  int nlopt_result = 0;       ///< NLopt's result code (0 for the enumeration)
  int evaluations = 0;        ///< objective evaluations, or lattice points visited
  int feasible_points = 0;    ///< lattice points that satisfy Eq. (2) (enumeration only)
  bool usable = false;        ///< the pair satisfies Eq. (2) and the solver ended normally
  std::string message;
};

/// The n = m pairs that satisfy Eq. (2): k in [lo, hi] (hi may be +inf). Scale invariant.
struct EqualOrders {
  double lo = 0.0;
  double hi = 0.0;
  bool exists = false;
};

struct TuningResult {
  TuningProblem problem;
  TuningOptions options;
  ExactPair exact;
  Eq2Check exact_check;
  double exact_objective = 0.0;  ///< the objective at the exact pair (NaN if not usable)
  /// The continuous optimum found by NLopt (always computed).
  OptimizedPair continuous;
  /// The answer to the request: the integer optimum if options.integer, else `continuous`.
  OptimizedPair optimized;
  Eq2Check optimized_check;
  EqualOrders equal_orders;
  /// The feasible region clipped to the box [min_order, max_order]^2, as a polygon (n, m)
  /// listed counter-clockwise; empty if no pair of the box satisfies Eq. (2).
  std::vector<std::pair<double, double>> feasible_polygon;
};

/// No (n, m) of the requested kind (real or integer) in [min_order, max_order]^2 satisfies Eq. (2).
class InfeasibleTuning : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// The exact pair (both conditions of Eq. (2) with equality), from the log-log linear system.
/// @throws wvs::InvalidInput if the problem does not validate.
ExactPair exact_pair(const TuningProblem& problem);

/// The value of `objective` at (n, m): max |gamma'| [1/px] or the flat-top width [px].
double objective_value(const TuningProblem& problem, TuningObjective objective, double n, double m);

/// true if `a` is at least as good as `b` for `objective` (smaller slope, or wider top).
bool at_least_as_good(TuningObjective objective, double a, double b);

/// The pairs n = m = k that satisfy Eq. (2).
EqualOrders equal_orders(const TuningProblem& problem);

/// The pairs of the box [lo, hi]^2 that satisfy Eq. (2): a convex polygon (n, m), counter-clockwise,
/// empty if the box misses the feasible wedge.
/// @throws wvs::InvalidInput if the problem does not validate.
std::vector<std::pair<double, double>> feasible_polygon(const TuningProblem& problem, double lo, double hi);

/// Solves the problem: exact pair, NLopt optimum, integer optimum if asked, feasible polygon.
/// @throws wvs::InvalidInput if problem or options do not validate.
/// @throws wvs::InfeasibleTuning if no pair (integer if asked) of the box satisfies Eq. (2).
TuningResult tune(const TuningProblem& problem, const TuningOptions& options = {});

}  // namespace wvs
