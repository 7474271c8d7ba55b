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
/// Each (H_P J)^+ = G_P^+ J^T H_P with G_P = J^T H_P J (6 x 6), pseudo-inverted by an
/// eigendecomposition with the rank criterion of the laws (singular values of H_P J below
/// kRankThreshold of the largest dropped). Collected per point, J^(+H) = sum_i Sigma_i J_i^T with
/// Sigma_i the sum over the subsets that hold point i of their weight times G_P^+.
///
/// Sized once for a number of points (`ContinuousInverse(points, rows_per_point)`); `compute`,
/// `apply` and `matrix` allocate nothing.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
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
  /// Of H J, the rows that carry weight: rank with the criterion kRankThreshold, and the extreme
  /// singular values (those of W L-hat in the laws).
  int rank = 0;
  double smallest_singular_value = 0.0;
  double largest_singular_value = 0.0;

  bool approximated() const { return rounded_points > 0; }
};

class ContinuousInverse {
 public:
  /// Hard bound on the cap: 2^16 eigendecompositions is already about 0.1 s.
  static constexpr int kMaxTransitionPoints = 16;

  /// No points (a law's workspace before its first call). Out of line (continuous_inverse.cpp), as
  /// every constructor: eigen_'s initialiser runs an eigendecomposition, which an inline
  /// constructor made every file that includes a law instantiate.
  ContinuousInverse();
  /// `damping` d >= 0: each (H_P J)^+ becomes the damped least-squares inverse
  /// (J^T H_P J + mu^2 I)^-1 J^T H_P with mu = d sigma_max(H J). 0 is Mansard's inverse exactly; a
  /// subset passing close to a singular configuration then contributes its weight times
  /// 1 / sigma_min, a spike of the twist that d > 0 bounds by 1 / (2 mu), at the price of a relative
  /// error of about (mu / sigma)^2 on the directions of singular value sigma.
  /// @throws wvs::InvalidInput if points < 0, rows_per_point < 1, the cap is outside [0, 16], or
  ///   the damping outside [0, 1).
  /// No defaults here: the laws pass LawOptions::max_transition_points and inverse_damping, whose
  /// defaults (8, 1e-2) are the one statement of them (law_options.hpp).
  ContinuousInverse(int points, int rows_per_point, int max_transition_points, double damping);

  int points() const { return static_cast<int>(state_.size()); }
  int rows_per_point() const { return rows_per_point_; }

  /// Prepares J^(+H) for this J (points() * rows_per_point() rows) and these activations.
  /// Rows of points with h_i = 0 are never read.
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
  // Adds weight * G^+ to sigma_base_ and to the Sigma of every transition point in `subset`.
  void add_term(const Matrix6d& G, double weight, unsigned subset);

  int rows_per_point_ = 2;
  int max_transition_points_ = 8;
  double damping_ = 0.0;
  double mu_squared_ = 0.0;
  std::vector<PointState> state_;
  std::vector<int> transition_;       // indices of the points in transition (first the kept ones)
  std::vector<double> activation_;    // h_i after rounding (transition points: as given)
  std::vector<Matrix6d> point_gram_;  // J_i^T J_i of the transition points, by position in transition_
  std::vector<Matrix6d> sigma_;       // Sigma of the transition points, by position in transition_
  Matrix6d sigma_base_ = Matrix6d::Zero();  // Sigma of every active point (all subsets hold them)
  Matrix6d pseudo_inverse_ = Matrix6d::Zero();
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen_{Matrix6d::Identity()};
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
