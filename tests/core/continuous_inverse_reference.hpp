#pragma once
// The continuous inverse as it was before issue 24 (commit 602848a, core/src/continuous_inverse.cpp):
// one 6 x 6 eigendecomposition per subset, the damping (J^T H_P J + mu^2 I)^-1 on every subset,
// mu = damping sigma_max(H J). Kept, unchanged but for its name, as the reference the tests compare
// the Gray-code sum with (to 1e-9, undamped) and as the baseline of
// benches/continuous_inverse_benchmark.cpp. Header-only: the tests and the benchmark include it.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>
#include <vector>

#include "wvs/check.hpp"
#include "wvs/continuous_inverse.hpp"
#include "wvs/errors.hpp"

namespace wvs::reference {

namespace eigen_detail {
inline void gram_pseudo_inverse(Eigen::SelfAdjointEigenSolver<Matrix6d>& eigen, const Matrix6d& G, double mu_squared,
                         Matrix6d& G_plus) {
  G_plus.setZero();
  eigen.compute(G);
  const auto& lambdas = eigen.eigenvalues();  // ascending
  if (!(lambdas(5) > 0.0)) return;            // the empty subset: (0)^+ = 0
  const double kept = kRankThreshold * kRankThreshold * lambdas(5);
  const auto& V = eigen.eigenvectors();
  for (int i = 0; i < 6; ++i) {
    const double lambda = std::max(lambdas(i), 0.0);
    if (mu_squared > 0.0) {
      G_plus.noalias() += V.col(i) * (V.col(i).transpose() / (lambda + mu_squared));
    } else if (lambda > kept) {
      G_plus.noalias() += V.col(i) * (V.col(i).transpose() / lambda);
    }
  }
}

}  // namespace eigen_detail

class EigenContinuousInverse {
 public:
  /// Hard bound on the cap: 2^16 eigendecompositions is already about 0.1 s.
  static constexpr int kMaxTransitionPoints = 16;

  EigenContinuousInverse() = default;
  /// `damping` d >= 0: each (H_P J)^+ becomes the damped least-squares inverse
  /// (J^T H_P J + mu^2 I)^-1 J^T H_P with mu = d sigma_max(H J). 0 is Mansard's inverse exactly; a
  /// subset passing close to a singular configuration then contributes its weight times
  /// 1 / sigma_min, a spike of the twist that d > 0 bounds by 1 / (2 mu), at the price of a relative
  /// error of about (mu / sigma)^2 on the directions of singular value sigma.
  /// @throws wvs::InvalidInput if points < 0, rows_per_point < 1, the cap is outside [0, 16], or
  ///   the damping outside [0, 1).
  EigenContinuousInverse(int points, int rows_per_point, int max_transition_points = 8, double damping = 0.0);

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

inline EigenContinuousInverse::EigenContinuousInverse(int points, int rows_per_point, int max_transition_points, double damping)
    : rows_per_point_(rows_per_point), max_transition_points_(max_transition_points), damping_(damping) {
  if (!(damping >= 0.0 && damping < 1.0)) throw InvalidInput("inverse_damping", "a number in [0, 1)", detail::to_text(damping));
  if (points < 0) throw InvalidInput("points", "a number of points >= 0", std::to_string(points));
  if (rows_per_point < 1) throw InvalidInput("rows_per_point", "at least one row per point", std::to_string(rows_per_point));
  if (max_transition_points < 0 || max_transition_points > kMaxTransitionPoints)
    throw InvalidInput("max_transition_points", "an integer in [0, 16] (2^k terms)", std::to_string(max_transition_points));
  state_.assign(points, PointState::kInactive);
  transition_.assign(points, 0);
  activation_.assign(points, 0.0);
  point_gram_.assign(points, Matrix6d::Zero());
  sigma_.assign(points, Matrix6d::Zero());
}

inline void EigenContinuousInverse::add_term(const Matrix6d& G, double weight, unsigned subset) {
  eigen_detail::gram_pseudo_inverse(eigen_, G, mu_squared_, pseudo_inverse_);
  sigma_base_.noalias() += weight * pseudo_inverse_;
  for (int t = 0; t < summary_.transition_points; ++t)
    if (subset & (1u << t)) sigma_[t].noalias() += weight * pseudo_inverse_;
}

inline const ContinuousInverseSummary& EigenContinuousInverse::compute(const Eigen::Ref<const MatrixX6d>& J,
                                                           const Eigen::Ref<const Eigen::VectorXd>& h) {
  const int n = points();
  const int r = rows_per_point_;
  if (h.size() != n) throw InvalidInput("h", std::to_string(n) + " activations", std::to_string(h.size()));
  if (J.rows() != n * r) throw InvalidInput("J", std::to_string(n * r) + " rows", std::to_string(J.rows()));
  summary_ = ContinuousInverseSummary{};

  // Classify the points; G_fixed = J^T J over the active ones, G_H = (H J)^T (H J) over all.
  Matrix6d G_fixed = Matrix6d::Zero();
  Matrix6d G_H = Matrix6d::Zero();
  int transition = 0;
  for (int i = 0; i < n; ++i) {
    const double hi = h(i);
    if (!(hi >= 0.0 && hi <= 1.0))
      throw InvalidInput(detail::indexed("points", i, "weight"), "an activation in [0, 1]", detail::to_text(hi));
    activation_[i] = hi;
    if (hi == 0.0) {
      state_[i] = PointState::kInactive;
      continue;
    }
    const auto Ji = J.middleRows(static_cast<Eigen::Index>(i) * r, r);
    if (!Ji.allFinite())
      throw InvalidInput("J", "finite rows for the points carrying weight", "a NaN or an infinity in the rows of point " +
                                                                              std::to_string(i));
    G_H.noalias() += (hi * hi) * (Ji.transpose() * Ji);
    if (hi == 1.0) {
      state_[i] = PointState::kActive;
    } else {
      state_[i] = PointState::kTransition;
      transition_[transition++] = i;
    }
  }

  // The cap: keep the points in transition closest to h = 1/2, round the others (ties by index,
  // so that the choice does not depend on the order of evaluation).
  if (transition > max_transition_points_) {
    const auto closer_to_half = [this](int a, int b) {
      const double da = std::abs(activation_[a] - 0.5);
      const double db = std::abs(activation_[b] - 0.5);
      return da < db || (da == db && a < b);
    };
    std::partial_sort(transition_.begin(), transition_.begin() + max_transition_points_,
                      transition_.begin() + transition, closer_to_half);
    for (int t = max_transition_points_; t < transition; ++t) {
      const int i = transition_[t];
      const bool up = activation_[i] >= 0.5;
      activation_[i] = up ? 1.0 : 0.0;
      state_[i] = up ? PointState::kActive : PointState::kInactive;
    }
    summary_.rounded_points = transition - max_transition_points_;
    transition = max_transition_points_;
  }
  summary_.transition_points = transition;

  for (int i = 0; i < n; ++i) {
    if (state_[i] != PointState::kActive) continue;
    const auto Ji = J.middleRows(static_cast<Eigen::Index>(i) * r, r);
    G_fixed.noalias() += Ji.transpose() * Ji;
  }
  for (int t = 0; t < transition; ++t) {
    const auto Ji = J.middleRows(static_cast<Eigen::Index>(transition_[t]) * r, r);
    point_gram_[t].noalias() = Ji.transpose() * Ji;
    sigma_[t].setZero();
  }
  sigma_base_.setZero();

  // Rank and singular values of H J (the diagnostics), and the scale of the damping: mu = damping
  // sigma_max(H J), continuous in h.
  eigen_.compute(G_H, Eigen::EigenvaluesOnly);
  const auto& lambdas = eigen_.eigenvalues();
  summary_.largest_singular_value = std::sqrt(std::max(lambdas(5), 0.0));
  summary_.smallest_singular_value = std::sqrt(std::max(lambdas(0), 0.0));
  const double kept = kRankThreshold * kRankThreshold * lambdas(5);
  summary_.rank = lambdas(5) > 0.0 ? static_cast<int>((lambdas.array() > kept).count()) : 0;
  mu_squared_ = damping_ * damping_ * std::max(lambdas(5), 0.0);

  // The sum over the 2^k subsets of the transition points: bit t of `subset` holds transition_[t].
  const unsigned subsets = 1u << transition;
  for (unsigned subset = 0; subset < subsets; ++subset) {
    double weight = 1.0;
    Matrix6d G = G_fixed;
    for (int t = 0; t < transition; ++t) {
      const double ht = activation_[transition_[t]];
      if (subset & (1u << t)) {
        weight *= ht;
        G += point_gram_[t];
      } else {
        weight *= 1.0 - ht;
      }
    }
    if (weight == 0.0) continue;  // underflow only (0 < h < 1)
    add_term(G, weight, subset);
    ++summary_.terms;
  }

  return summary_;
}

inline void EigenContinuousInverse::apply(const Eigen::Ref<const MatrixX6d>& J, const Eigen::Ref<const Eigen::VectorXd>& y,
                              Vector6d& x) const {
  const int r = rows_per_point_;
  assert(J.rows() == points() * r && y.size() == J.rows());
  // x = sigma_base J_active^T y_active + sum_t Sigma_t J_t^T y_t.
  Vector6d active = Vector6d::Zero();
  for (int i = 0; i < points(); ++i)
    if (state_[i] == PointState::kActive)
      active.noalias() += J.middleRows(static_cast<Eigen::Index>(i) * r, r).transpose() *
                          y.segment(static_cast<Eigen::Index>(i) * r, r);
  x.noalias() = sigma_base_ * active;
  for (int t = 0; t < summary_.transition_points; ++t) {
    const Eigen::Index row = static_cast<Eigen::Index>(transition_[t]) * r;
    const Vector6d Jt_y = J.middleRows(row, r).transpose() * y.segment(row, r);
    x.noalias() += sigma_[t] * Jt_y;
  }
}

inline void EigenContinuousInverse::matrix(const Eigen::Ref<const MatrixX6d>& J, Eigen::Ref<Matrix6Xd> M) const {
  const int r = rows_per_point_;
  assert(J.rows() == points() * r && M.cols() == J.rows());
  M.setZero();
  for (int i = 0; i < points(); ++i)
    if (state_[i] == PointState::kActive)
      M.middleCols(static_cast<Eigen::Index>(i) * r, r).noalias() =
          sigma_base_ * J.middleRows(static_cast<Eigen::Index>(i) * r, r).transpose();
  for (int t = 0; t < summary_.transition_points; ++t) {
    const Eigen::Index row = static_cast<Eigen::Index>(transition_[t]) * r;
    M.middleCols(row, r).noalias() = sigma_[t] * J.middleRows(row, r).transpose();
  }
}

}  // namespace wvs::reference
