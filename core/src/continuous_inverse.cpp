#include "wvs/continuous_inverse.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

// G^+ of a symmetric positive semi-definite G = A^T A over the eigenvalues kept by the laws'
// rank criterion: sigma_i > kRankThreshold sigma_max, i.e. lambda_i > (kRankThreshold)^2 lambda_max.
// With a damping mu > 0, (G + mu^2 I)^-1 instead: (A^T A + mu^2 I)^-1 A^T is the damped
// least-squares inverse of A (Wampler, "Manipulator inverse kinematic solutions based on vector
// formulations and damped least-squares methods", 1986), bounded by 1 / (2 mu) and continuous in A.
void gram_pseudo_inverse(Eigen::SelfAdjointEigenSolver<Matrix6d>& eigen, const Matrix6d& G, double mu_squared,
                         Matrix6d& G_plus) {
  G_plus.setZero();
  eigen.compute(G);
  const auto& lambdas = eigen.eigenvalues();  // ascending
  if (!(lambdas(5) > 0.0)) return;            // the empty subset: (0)^+ = 0
  const double kept = kept_eigenvalue_floor(lambdas(5));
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

}  // namespace

ContinuousInverse::ContinuousInverse() = default;

ContinuousInverse::ContinuousInverse(int points, int rows_per_point, int max_transition_points, double damping)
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

void ContinuousInverse::add_term(const Matrix6d& G, double weight, unsigned subset) {
  gram_pseudo_inverse(eigen_, G, mu_squared_, pseudo_inverse_);
  sigma_base_.noalias() += weight * pseudo_inverse_;
  for (int t = 0; t < summary_.transition_points; ++t)
    if (subset & (1u << t)) sigma_[t].noalias() += weight * pseudo_inverse_;
}

const ContinuousInverseSummary& ContinuousInverse::compute(const Eigen::Ref<const MatrixX6d>& J,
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
  summary_.rank = lambdas(5) > 0.0 ? static_cast<int>((lambdas.array() > kept_eigenvalue_floor(lambdas(5))).count()) : 0;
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

void ContinuousInverse::apply(const Eigen::Ref<const MatrixX6d>& J, const Eigen::Ref<const Eigen::VectorXd>& y,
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

void ContinuousInverse::matrix(const Eigen::Ref<const MatrixX6d>& J, Eigen::Ref<Matrix6Xd> M) const {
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

void solve_continuous_task(const Eigen::Ref<const MatrixX6d>& J, const Eigen::Ref<const Eigen::VectorXd>& h,
                           const Eigen::Ref<const Eigen::VectorXd>& error,
                           const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot, double lambda,
                           ContinuousInverse& inverse, Vector6d& v, Vector6d& e, LawDiagnostics& diag) {
  if (error.size() != J.rows()) throw InvalidInput("error", std::to_string(J.rows()) + " rows", std::to_string(error.size()));
  if (s_star_dot && s_star_dot->size() != J.rows())
    throw InvalidInput("s_star_dot", std::to_string(J.rows()) + " rows", std::to_string(s_star_dot->size()));
  const ContinuousInverseSummary& summary = inverse.compute(J, h);
  if (summary.rank == 0) throw DegenerateConfiguration("H J is zero: no feature carries weight");
  inverse.apply(J, error, e);
  v = -lambda * e;
  if (s_star_dot) {
    Vector6d feed_forward;
    inverse.apply(J, *s_star_dot, feed_forward);
    v += feed_forward;
  }
  // Rows of inactive points are not read: a NaN there does not reach v, one elsewhere does.
  if (!e.allFinite()) throw InvalidInput("error", "finite entries on the rows of points carrying weight", "a NaN or an infinity");
  if (!v.allFinite()) throw InvalidInput("s_star_dot", "finite entries on the rows of points carrying weight", "a NaN or an infinity");
  set_rank_diagnostics(summary.rank, summary.largest_singular_value, summary.smallest_singular_value, diag);
  diag.gain_condition_number = 1.0;
  diag.inverse_terms = summary.terms;
  diag.inverse_transition_points = summary.transition_points;
  diag.inverse_rounded_points = summary.rounded_points;
}

}  // namespace wvs
