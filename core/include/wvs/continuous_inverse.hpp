#pragma once
/// @file continuous_inverse.hpp
/// The continuous inverse of Mansard, Remazeilles and Chaumette, "Continuity of varying-feature-set
/// control laws" (IEEE Transactions on Automatic Control, 2009). With a k x 6 task Jacobian J whose
/// rows come in groups (one group per image point, 2 or 3 rows) and an activation h_i in [0, 1] per
/// point, repeated on its rows (H = diag(h)):
///
///   J^(+H) = sum over the subsets P of the points of
///            prod_{i in P} h_i prod_{i not in P} (1 - h_i) (H_P J)^+,
///
/// H_P the 0/1 selection of the points of P. It is (H J)^+ for a binary H, J^+ for H = I, and,
/// unlike (H J)^+ H (the weighted pseudo-inverse of Eq. 9), continuous in h where H J loses rank:
/// the subsets, not the weights, enter the pseudo-inverses. Points with h_i = 0 or 1 do not branch
/// the sum; the k points in transition (0 < h_i < 1) give 2^k terms.
///
/// Each (H_P J)^+ = G_P^+ J^T H_P with G_P = J^T H_P J (6 x 6). Collected per point,
/// J^(+H) = sum_i Sigma_i J_i^T with Sigma_i the sum over the subsets that hold point i of their
/// weight times G_P^+. How it is computed (continuous_inverse.cpp):
///  - the subsets as the leaves of a binary tree over the points in transition, each node's G_P
///    its parent's plus one point's J_i^T J_i (the one-point update of a Gray-code walk, without
///    its subtractions: every G_P and every weight is the same sum, in the same order, as summed
///    per subset), and the Sigma_i summed up the same tree: about three 6 x 6 additions a subset;
///  - each G_P^+ by the rank-revealing factorization of the pseudo-inverse law's real-time solve
///    (task.cpp, minimum norm when rank-deficient), trusted where its pivots (task.cpp's bound),
///    else 1 / ||G_P^+||_F (a lower bound of its smallest kept eigenvalue), else for a full-rank
///    subset a Cholesky of G_P - c^2 ||G_P||_F I prove the subset far from singular; an
///    eigendecomposition otherwise, which applies the damping below;
///  - no point in transition (k = 0): the one term solved as the pseudo-inverse law solves it, the
///    factorization of G kept and applied to J^T y (no 6 x 6 inverse), where the pivots or the
///    shifted Cholesky prove no singular value below the damping threshold;
///  - selective damping (`damping` c > 0): a subset whose kept singular values are all above
///    c sigma_max(H_P J) is inverted exactly; below, each singular value sigma gets
///    sigma / (c sigma_max)^2 instead of 1 / sigma (Chiaverini's damping, see the constructor).
///
/// Sized once for a number of points (`ContinuousInverse(points, rows_per_point)`); `compute`,
/// `apply` and `matrix` allocate nothing.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "wvs/task.hpp"

namespace wvs {

/// What the last `ContinuousInverse::compute` did.
struct ContinuousInverseSummary {
  int transition_points = 0;  ///< points with 0 < h < 1 that branch the sum
  /// Points in transition beyond the cap, rounded to 0 or 1 (those closest to 0 or 1): the
  /// result is then an approximation of J^(+H), continuous except where the set rounded changes.
  int rounded_points = 0;
  int terms = 0;  ///< subsets summed (2^transition_points)
  /// Subsets near singular (a kept singular value below damping sigma_max of the subset), whose
  /// pseudo-inverse was damped; 0 with damping off.
  int damped_terms = 0;
  /// Of H J, the rows that carry weight: rank with the criterion kRankThreshold, and the extreme
  /// singular values (those of W L-hat in the laws; NaN with lean diagnostics where the pivots
  /// certified the rank, as the pseudo-inverse law's real-time path reports them).
  int rank = 0;
  double smallest_singular_value = 0.0;
  double largest_singular_value = 0.0;

  bool approximated() const { return rounded_points > 0; }
};

class ContinuousInverse {
 public:
  /// Hard bound on the cap: 2^16 subsets.
  static constexpr int kMaxTransitionPoints = 16;
  /// Activations within this of 0 count as 0 (the point's rows are not read), within this of 1 as
  /// 1: J^(+H) is affine in each h_i, so rounding h_i by delta changes it by delta times the
  /// difference of the sums at h_i = 1 and h_i = 0, at most 2e-10 max_P ||(H_P J)^+||. On one
  /// axis, at x half-widths from the centre, the bell's exponent is x^2n / (1 - x^2)^m: with the
  /// default BellShape{} (4, 4) gamma > 1 - 1e-10 within 5.6 % of the half-width of the centre and
  /// gamma < 1e-10 in the outer 17 % (the paper's n = m = 3: 2 % and 14 %); those points do not
  /// branch the sum. The cost: a point rounded is off by at most 1e-10 in its weight, and the
  /// sum by 2e-10 max_P ||(H_P J)^+|| (the test bounds it); in return each halves the terms.
  static constexpr double kActivationEpsilon = 1e-10;

  /// No points (a law's workspace before its first call). Out of line (continuous_inverse.cpp), as
  /// every constructor: solver_'s constructor runs its decompositions once on the identity, which
  /// inline made every file that includes a law instantiate them.
  ContinuousInverse();
  /// `damping` c in [0, 1): the threshold of the selective damping. A subset whose kept singular
  /// values (above kRankThreshold sigma_max, the laws' rank criterion) are all above c sigma_max,
  /// sigma_max that of H_P J, gets its pseudo-inverse exactly; each singular value sigma below gets
  /// the damped least-squares gain sigma / (sigma^2 + mu^2) with Chiaverini's variable damping
  /// mu^2 = (1 - (sigma / (c sigma_max))^2) mu_max^2, mu_max = c sigma_max (Chiaverini,
  /// "Singularity-robust task-priority redundancy resolution for real-time kinematic control of
  /// robot manipulators", IEEE TRA 1997, after Nakamura and Hanafusa 1986, applied here to each
  /// singular value below the threshold, not only the smallest), i.e. sigma / (c sigma_max)^2:
  /// continuous in sigma, equal to 1 / sigma at the threshold, at most 1 / (c sigma_max). A
  /// subset passing near a singular configuration then adds at most its weight / (c sigma_max)
  /// to the twist's gain (undamped: its weight / sigma, the spike). 0 is Mansard's inverse
  /// exactly. The damping of a subset depends on that subset alone, so J^(+H) stays affine in
  /// each h_i.
  /// @throws wvs::InvalidInput if points < 0, rows_per_point < 1, the cap is outside [0, 16], or
  ///   the damping outside [0, 1).
  /// `full_diagnostics` as LawOptions::full_diagnostics: the summary's singular values of H J by an
  /// eigendecomposition; off, the rank from the pivoted factorization where its pivots certify
  /// it (the pseudo-inverse law's real-time rule, task.cpp) and the singular values NaN.
  /// No defaults here: the laws pass LawOptions::max_transition_points, inverse_damping and
  /// full_diagnostics, whose defaults are the one statement of them (law_options.hpp).
  ContinuousInverse(int points, int rows_per_point, int max_transition_points, double damping, bool full_diagnostics);

  int points() const { return static_cast<int>(state_.size()); }
  int rows_per_point() const { return rows_per_point_; }

  /// Prepares J^(+H) for this J (points() * rows_per_point() rows) and these activations.
  /// Rows of points with h_i <= kActivationEpsilon are never read.
  /// @throws wvs::InvalidInput ("h", "J") on a size mismatch, an h_i outside [0, 1] or NaN, or an
  ///   entry of an active point's rows that is not finite.
  const ContinuousInverseSummary& compute(const Eigen::Ref<const MatrixX6d>& J,
                                          const Eigen::Ref<const Eigen::VectorXd>& h);

  /// x = J^(+H) y, with the J of the last `compute` (passed again, not copied). Entries of y on the
  /// rows of inactive points are not read.
  void apply(const Eigen::Ref<const MatrixX6d>& J, const Eigen::Ref<const Eigen::VectorXd>& y, Vector6d& x) const;
  /// M = J^(+H) (6 x k).
  void matrix(const Eigen::Ref<const MatrixX6d>& J, Eigen::Ref<Matrix6Xd> M) const;

  const ContinuousInverseSummary& summary() const { return summary_; }

 private:
  enum class PointState : unsigned char { kInactive, kActive, kTransition };
  // The subtree of the subsets that agree on the transition points before t: G their common
  // G_P, `weight` the product of their factors so far. Leaves in sums_[t] the sum of weight * G_P^+
  // over its leaves, and adds to sigma_[u] (u >= t) the part of that sum whose subsets hold u.
  void sum_subtree(int t, const Matrix6d& G, double weight);
  // G^+, damped as the constructor says; true if damped.
  bool subset_pseudo_inverse(const Matrix6d& G, Matrix6d& G_plus);

  int rows_per_point_ = 2;
  int max_transition_points_ = 12;
  double damping_ = 0.0;
  bool full_diagnostics_ = true;
  // No point in transition and the pivots certify G_fixed: apply solves with solver_'s
  // factorization of G_fixed (sigma_base_ is not formed).
  bool direct_ = false;
  std::vector<PointState> state_;
  std::vector<int> transition_;       // indices of the points in transition (first the kept ones)
  std::vector<double> activation_;    // h_i after rounding (transition points: as given)
  std::vector<Matrix6d> point_gram_;  // J_i^T J_i of the points read, by point
  std::vector<Matrix6d> sigma_;       // Sigma of the transition points, by position in transition_
  Matrix6d sigma_base_ = Matrix6d::Zero();  // Sigma of every active point (all subsets hold them)
  std::array<Matrix6d, kMaxTransitionPoints + 1> grams_{};  // G_P of the "with point t" branch, by depth
  std::array<Matrix6d, kMaxTransitionPoints + 1> sums_{};   // the subtrees' sums, by depth
  // The pivoted factorization of the shortcuts, and the eigendecomposition of the damped subsets
  // and of the diagnostics (its eigensolver, which the gram_* functions do not touch).
  TaskSolverWorkspace solver_;
  ContinuousInverseSummary summary_;
};

/// Mansard's law on a task of Jacobian J (L-hat, unweighted rows) with the activations h (the
/// weights gamma_uv): e = J^(+H) (s - s*), v = -lambda e + J^(+H) s*-dot. The continuous
/// counterpart of solve_weighted_task with C recomputed; fills the rank, singular values (of H J),
/// controlled dof, mode and inverse counts of `diag`.
/// @throws wvs::InvalidInput as ContinuousInverse::compute, or ("error", "s_star_dot") on a size
///   mismatch or an entry of an active point that is not finite.
/// @throws wvs::DegenerateConfiguration if H J is zero (no feature carries weight).
void solve_continuous_task(const Eigen::Ref<const MatrixX6d>& J, const Eigen::Ref<const Eigen::VectorXd>& h,
                           const Eigen::Ref<const Eigen::VectorXd>& error,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot, double lambda,
                           ContinuousInverse& inverse, Vector6d& v, Vector6d& e, LawDiagnostics& diag);

}  // namespace wvs
