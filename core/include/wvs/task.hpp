#pragma once
/// @file task.hpp
/// The weighted task function and its control law, Eq. (4)-(9) of the paper, shared by the
/// image-based and the invariant laws.
///
/// With k stacked feature rows, W = diag(weights) (k x k), an estimated interaction matrix
/// L-hat (k x 6) and the feature error s - s* (k):
///
///   e = C W (s - s*)                                                  Eq. (4)
///   v = -lambda (C W L-hat)^-1 e + (C W L-hat)^-1 C W s*-dot          Eq. (9), W-dot ~ 0
///
/// C is either recomputed, C = (W L-hat)^+ (then C W L-hat = I when W L-hat has rank 6 and
/// v = (W L-hat)^+ W (-lambda (s - s*) + s*-dot), a weighted least-squares step), or fixed at
/// the reference, C = (W* L*)^+ (the paper's text after Eq. (9)). With all weights 1 and C
/// recomputed this is the classic law v = -lambda L-hat^+ (s - s*) of ViSP's vpServo
/// (EYEINHAND_CAMERA, PSEUDO_INVERSE). A feature that is not measured has weight 0: its rows
/// are zero and the law never reads its coordinates.

#include <Eigen/Core>
#include <limits>
#include <optional>

#include "wvs/control.hpp"
#include "wvs/indirect.hpp"
#include "wvs/pose.hpp"

namespace wvs {

/// Singular values of W L-hat below this fraction of the largest are treated as zero: the rank
/// criterion of every law and tool (ViSP's vpMatrix::pseudoInverse uses 1e-6 too). The Gram
/// matrix of the real-time solve resolves singular values down to about sqrt(eps) = 1.5e-8 of the
/// largest, well below it.
inline constexpr double kRankThreshold = 1e-6;

/// Below this reciprocal condition number a 6 x 6 gain system (C W L-hat of Eq. 9) is treated as
/// singular: its solution would carry a relative error of eps / rcond ~ 1e-4 or more, and a
/// velocity that large in error is not one to send to a robot.
inline constexpr double kSingularGainRcond = 1e-12;

using MatrixX6d = Eigen::Matrix<double, Eigen::Dynamic, 6>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Which law produced the twist (graceful degradation, see LawOptions::minimum_weighted_points and
/// LawOptions::invariant_fallback).
enum class LawMode {
  kNominal,     ///< the law as configured, its task of rank 6
  kDegraded,    ///< the law as configured, its task of rank < 6: the minimum-norm twist, which
                ///< servos the dof the features still fix and leaves the others at rest
  kBlended,     ///< invariant law blended with the weighted image-based law: S (Eq. 11) degenerating
  kImageBased,  ///< invariant law replaced by the weighted image-based law: S singular
};

/// What the law reports along with the velocity.
struct LawDiagnostics {
  int measured_points = 0;  ///< points inside the image
  int weighted_points = 0;  ///< points whose weight is positive
  /// s > 0 when every measured point was so close to a border that the law's weights are
  /// gamma_uv exp(s), rescaled so as not to underflow (rescale_faded_weights, weight.hpp): the
  /// law then servos the points still in view by the ratios of their weights; 0 otherwise.
  double weight_log_scale = 0.0;
  int rank = 0;             ///< numerical rank of W L-hat (singular values above kRankThreshold of the largest)
  /// Of W L-hat; NaN (as the two below) when the real-time path did not compute them.
  double smallest_singular_value = 0.0;
  double largest_singular_value = 0.0;                                ///< of W L-hat
  double condition_number = std::numeric_limits<double>::infinity();  ///< of W L-hat
  /// False when W L-hat is square in effect (as many weighted rows as the 6 dof need, e.g. three
  /// image points): the weights then cancel out of (W L-hat)^+ W and do nothing until one of them
  /// reaches exactly zero. Continuity when a point leaves needs more weighted points than that.
  bool weights_effective = false;
  /// Condition number of the 6 x 6 matrix C W L-hat that Eq. (9) inverts (C fixed only; 1 otherwise).
  double gain_condition_number = 1.0;
  /// Invariant law only: condition number of S_p (Eq. 11); NaN for the image-based law.
  double S_condition_number = std::numeric_limits<double>::quiet_NaN();
  /// The gain used (1/s): LawOptions::lambda, or the adaptive gain at ||e||_inf (control.hpp).
  double gain = std::numeric_limits<double>::quiet_NaN();
  /// The factor the saturation scaled the whole twist by (control.hpp): 1 when within bounds or
  /// without ControlOptions::max_velocity, < 1 when it saturated.
  double saturation_scale = 1.0;

  // Graceful degradation and the continuous inverse.
  LawMode mode = LawMode::kNominal;
  /// Dof the twist servos: the rank of the task solved (kBlended: the larger of the two laws').
  int controlled_dof = 0;
  /// Invariant law with InvariantFallback::kBlendToImageBased: the share beta of the invariant law
  /// in v = beta v_invariant + (1 - beta) v_image_based; NaN otherwise.
  double invariant_blend = std::numeric_limits<double>::quiet_NaN();
  /// TaskInverse::kContinuous: subsets summed, points in transition, and points rounded by the cap
  /// (> 0: J^(+H) was approximated); 0 with the pseudo-inverse.
  int inverse_terms = 0;
  int inverse_transition_points = 0;
  int inverse_rounded_points = 0;
};

/// The rank rule of every law and tool: singular values of A above kRankThreshold of the largest,
/// here on the eigenvalues of G = A^T A (ascending, as Eigen orders them): lambda_i > tau^2 lambda_max.
/// The floor below which an eigenvalue of G counts as zero.
inline double kept_eigenvalue_floor(double lambda_max) {
  return kRankThreshold * kRankThreshold * (lambda_max > 0.0 ? lambda_max : 0.0);
}

/// sigma_max / sigma_min; infinite at sigma_min = 0, NaN where either was not computed.
double condition_number(double largest_singular_value, double smallest_singular_value);

/// The task's rank and extreme singular values (NaN where the real-time path did not compute
/// them) into `diag`: rank, singular values, condition number, the dof servoed (the rank: the
/// minimum-norm twist servos what the task fixes) and the mode (kDegraded below rank 6). The one
/// rank-to-mode rule of both laws and both inverses.
void set_rank_diagnostics(int rank, double largest_singular_value, double smallest_singular_value,
                          LawDiagnostics& diag);

/// A^+ (6 x k) with the rank rule above, and that rank.
struct PseudoInverse {
  Matrix6Xd matrix;
  int rank = 0;
};
/// A^+ by an SVD, singular values below kRankThreshold of the largest dropped (V S^-1 U^T over
/// those kept): C* = (W* L*)^+ of both laws, and the tools' C. Allocates.
PseudoInverse pseudo_inverse(const Eigen::Ref<const MatrixX6d>& A);

/// Numerical rank of any matrix by the same rule (an SVD).
int numerical_rank(const Eigen::Ref<const Eigen::MatrixXd>& M);

struct WeightedTaskInput;
namespace detail {
struct TaskSolverScratch;
struct TaskSolverAccess;
}  // namespace detail

/// Scratch of `solve_weighted_task` (Pinocchio's Data to the solve's Model): build one per
/// law or per stream of solves and pass it to every call; nothing allocates once constructed.
/// Opaque: its contents are the solver's own (core/src/task_solver.hpp, not installed) and change
/// from call to call. Copies copy them; a move is a copy (indirect.hpp), so it is never empty.
class TaskSolverWorkspace {
 public:
  TaskSolverWorkspace();
  TaskSolverWorkspace(const TaskSolverWorkspace&);
  TaskSolverWorkspace& operator=(const TaskSolverWorkspace&);
  ~TaskSolverWorkspace();

 private:
  friend struct detail::TaskSolverAccess;
  detail::Indirect<detail::TaskSolverScratch> scratch_;
};

/// The right-hand side of one solve.
struct WeightedTaskInput {
  /// A = W L-hat (k x 6).
  Eigen::Ref<const MatrixX6d> A;
  /// b = W (s - s*) (k).
  Eigen::Ref<const Eigen::VectorXd> b;
  /// f = W s*-dot (k); none without feed-forward.
  std::optional<Eigen::Ref<const Eigen::VectorXd>> f = std::nullopt;
  /// The gain (1/s) of `solve_weighted_task` (not read by solve_weighted_task_terms). No default:
  /// a gain moves a robot; the laws pass LawOptions::lambda.
  double lambda = std::numeric_limits<double>::quiet_NaN();
  /// C = (W* L*)^+ (6 x k); none for C = (W L-hat)^+ recomputed.
  std::optional<Eigen::Ref<const Matrix6Xd>> C_fixed = std::nullopt;
  /// D (k x 6) with W-dot (s - s*) = D v; none for Eq. (9) (W-dot ~ 0). With it the solve is
  /// Eq. (8): v = (C (A + D))^-1 (-lambda e + C f).
  std::optional<Eigen::Ref<const MatrixX6d>> D = std::nullopt;
  /// If false, the singular values of A are not computed (the real-time path): a Cholesky
  /// factorization of A^T A with diagonal pivoting decides the rank and gives the minimum-norm
  /// solution; the eigendecomposition runs only when a pivot is too close to the rank threshold
  /// for the pivots to decide (see task.cpp). Same rank as the eigendecomposition either way.
  /// False by default, as LawOptions::full_diagnostics.
  bool full_diagnostics = false;
  /// vpServo::setCameraDoF: the solve uses A diag(dof) (and C = (W* L* diag(dof))^+ when fixed,
  /// the caller's), so the twist and e are zero on the dof left out. All six by default.
  DofMask controlled_dof = DofMask::Constant(true);
};

/// Eq. (4) and (9): e = C W (s - s*) and v = -lambda (C A)^-1 e + (C A)^-1 C f. With C
/// recomputed, C A = I and this is v = A^+ (-lambda b + f); a rank-deficient A gets the
/// minimum-norm least-squares answer (as a pseudo-inverse does) and says so in `diag.rank`.
/// With `in.D` (Eq. 8): v = (C (A + D))^-1 (-lambda e + C f), i.e. (I + A^+ D)^-1 (...) with C
/// recomputed; `diag.gain_condition_number` is then that of C (A + D).
/// Fills rank, singular values and condition numbers of `diag`; the counts are the caller's.
/// @throws wvs::InvalidInput (field "A", "b", "f" or "D") if an entry is NaN or infinite, or
///   ("lambda") if the gain is not finite and positive (it has no default).
/// @throws wvs::DegenerateConfiguration if C A (C (A + D) with D) is singular, or if A is zero.
void solve_weighted_task(const WeightedTaskInput& in, TaskSolverWorkspace& ws, Vector6d& v, Vector6d& e,
                         LawDiagnostics& diag);

/// The same solve, its terms kept apart for `apply_control` (control.hpp): e, the twist per unit
/// gain d = (C A)^-1 e and the feed-forward v_ff = (C A)^-1 C f, so that v = -lambda d + v_ff is
/// solve_weighted_task's v. `in.lambda` is not read. Same diagnostics and errors.
void solve_weighted_task_terms(const WeightedTaskInput& in, TaskSolverWorkspace& ws, TaskTerms& terms,
                               LawDiagnostics& diag);

}  // namespace wvs
