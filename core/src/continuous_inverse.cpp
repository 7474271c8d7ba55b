#include "wvs/continuous_inverse.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "gram_sweep.hpp"
#include "task_solver.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

// The pivoted factorization and eigensolver the inverse keeps in its solver workspace.
detail::TaskSolverScratch& scratch(TaskSolverWorkspace& ws) { return detail::TaskSolverAccess::scratch(ws); }
const detail::TaskSolverScratch& scratch(const TaskSolverWorkspace& ws) {
  return detail::TaskSolverAccess::scratch(ws);
}

// G = J_i^T J_i for point i's r rows: fixed-size products for the laws' 2 (image-based) and 3
// (invariant) rows per point; a dynamic-size product costs about ten times more at k = 0.
template <int kRows>
inline void point_gram_fixed(const Eigen::Ref<const MatrixX6d>& J, int i, Matrix6d& G) {
  const Eigen::Matrix<double, kRows, 6> Ji = J.middleRows<kRows>(static_cast<Eigen::Index>(i) * kRows);
  G.noalias() = Ji.transpose() * Ji;
}
inline void point_gram(const Eigen::Ref<const MatrixX6d>& J, int i, int r, Matrix6d& G) {
  if (r == 2) return point_gram_fixed<2>(J, i, G);
  if (r == 3) return point_gram_fixed<3>(J, i, G);
  const auto Ji = J.middleRows(static_cast<Eigen::Index>(i) * r, r);
  G.noalias() = Ji.transpose() * Ji;
}

// x += J_i^T y_i for point i's r rows, fixed-size for 2 and 3 rows as point_gram.
[[gnu::always_inline]] inline void add_point_projection(const Eigen::Ref<const MatrixX6d>& J,
                                                        const Eigen::Ref<const Eigen::VectorXd>& y, int i, int r,
                                                        Vector6d& x) {
  const Eigen::Index first = static_cast<Eigen::Index>(i) * r;
  if (r == 2) {
    x.noalias() += J.middleRows<2>(first).transpose() * y.segment<2>(first);
  } else if (r == 3) {
    x.noalias() += J.middleRows<3>(first).transpose() * y.segment<3>(first);
  } else {
    x.noalias() += J.middleRows(first, r).transpose() * y.segment(first, r);
  }
}

// The check of a point's rows: a NaN or an infinity in them reaches the trace of J_i^T J_i
// (their sum of squares), and so does an entry whose square overflows; the rows are read on
// failure.
void check_point_gram(const Eigen::Ref<const MatrixX6d>& J, int i, int r, const Matrix6d& Gi) {
  if (std::isfinite(Gi.trace())) return;
  const auto Ji = J.middleRows(static_cast<Eigen::Index>(i) * r, r);
  const std::string point = " in the rows of point " + std::to_string(i);
  if (!Ji.allFinite())
    throw InvalidInput("J", "finite rows for the points carrying weight", "a NaN or an infinity" + point);
  throw InvalidInput("J", "rows whose squares stay finite for the points carrying weight", "an overflow" + point);
}

// The pivots' certificate (task.cpp): a factorization whose smallest kept pivot ratio rho^2 =
// d_min / d_max exceeds (64 t)^2 has every kept singular value above t sigma_max.
inline bool pivots_certify(double smallest_pivot_ratio, double t) { return smallest_pivot_ratio > (64.0 * t) * (64.0 * t); }

// A full-rank G with G - s I positive definite, s = c^2 ||G||_F, has lambda_min > c^2 ||G||_F >=
// c^2 lambda_max: every singular value of its rows above c sigma_max. One 6 x 6 Cholesky, loose by
// ||G||_F / lambda_max <= sqrt(6) in the eigenvalues (6^(1/4) = 1.57 in the singular values)
// where the pivots' bound is loose by 64 and the Frobenius product by 6. The shift carries 1e-12
// ||G||_F more, above the Cholesky's backward error (about 6 eps ||G||), so that a success
// rounding made is never taken for a certificate.
inline bool shifted_cholesky_certifies(const Matrix6d& G, double c) {
  Matrix6d shifted = G;
  shifted.diagonal().array() -= (c * c + 1e-12) * G.norm();
  return Eigen::LLT<Matrix6d>(shifted).info() == Eigen::Success;
}

}  // namespace

ContinuousInverse::ContinuousInverse() = default;

ContinuousInverse::ContinuousInverse(int points, int rows_per_point, int max_transition_points, double damping,
                                     bool full_diagnostics)
    : rows_per_point_(rows_per_point),
      max_transition_points_(max_transition_points),
      damping_(damping),
      full_diagnostics_(full_diagnostics) {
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

bool ContinuousInverse::subset_pseudo_inverse(const Matrix6d& G, Matrix6d& G_plus) {
  // The shortcut, in the manner of the rank decision of task.cpp. The factorization drops only
  // pivots certainly below the rank threshold (ratio <= kRankThreshold / 4, task.cpp's bound) and
  // gives the minimum-norm pseudo-inverse of the rest, whose nonzero eigenvalues are 1 / lambda_i
  // over the r eigenvalues lambda_i of G it keeps. Since lambda_max(G) <= ||G||_F and
  // lambda_min kept >= 1 / ||G^+||_F (the Frobenius norm bounds the largest eigenvalue),
  //   ||G||_F ||G^+||_F < 1 / c^2,  c = max(damping, kRankThreshold),
  // proves every kept singular value above c sigma_max: kept by the eigendecomposition's rank
  // criterion too, and not damped. The bound is loose by at most a factor sqrt(6 r) <= 6 in the
  // singular values (||G||_F <= sqrt(6) lambda_max, ||G^+||_F <= sqrt(r) / lambda_min kept): a
  // subset certainly passes if sigma_max / sigma_min kept < 1 / (6 c). Otherwise, the
  // eigendecomposition decides, with the criterion it applies everywhere else, and damps.
  // The pivots' certificate first (free), then the Frobenius one (sharper, 72 products).
  const int rank = detail::gram_pseudo_inverse(G, scratch(solver_), G_plus);
  if (rank == 0) return false;  // G = 0: the empty subset, (0)^+ = 0
  const double c = std::max(damping_, kRankThreshold);
  if (pivots_certify(scratch(solver_).smallest_pivot_ratio, c)) return false;
  if (G.norm() * G_plus.norm() * (c * c) < 1.0) return false;
  if (rank == 6 && shifted_cholesky_certifies(G, c)) return false;

  scratch(solver_).eigen.compute(G);
  const auto& lambdas = scratch(solver_).eigen.eigenvalues();  // ascending
  const auto& V = scratch(solver_).eigen.eigenvectors();
  const double kept = kept_eigenvalue_floor(lambdas(5));
  // sigma / (c sigma_max)^2 = sigma / max(sigma, c sigma_max)^2 as a gain on the singular vector;
  // on G: 1 / max(lambda, c^2 lambda_max).
  const double floor = damping_ * damping_ * lambdas(5);
  bool damped = false;
  G_plus.setZero();
  for (int i = 0; i < 6; ++i) {
    const double lambda = lambdas(i);
    if (!(lambda > kept)) continue;
    damped = damped || lambda < floor;
    G_plus.noalias() += V.col(i) * (V.col(i).transpose() / std::max(lambda, floor));
  }
  return damped;
}

void ContinuousInverse::sum_subtree(int t, const Matrix6d& G, double weight) {
  Matrix6d& sum = sums_[t];
  if (t == summary_.transition_points) {
    // A leaf: one subset. Its weight is zero on underflow only (0 < h < 1).
    if (weight == 0.0) {
      sum.setZero();
      return;
    }
    if (subset_pseudo_inverse(G, sum)) ++summary_.damped_terms;
    sum *= weight;
    ++summary_.terms;
    return;
  }
  const double h = activation_[transition_[t]];
  // Without point t: the same G.
  sum_subtree(t + 1, G, weight * (1.0 - h));
  sum = sums_[t + 1];
  // With point t: G plus its J_t^T J_t. These subsets all hold point t.
  grams_[t + 1] = G + point_gram_[transition_[t]];
  sum_subtree(t + 1, grams_[t + 1], weight * h);
  sigma_[t] += sums_[t + 1];
  sum += sums_[t + 1];
}

const ContinuousInverseSummary& ContinuousInverse::compute(const Eigen::Ref<const MatrixX6d>& J,
                                                           const Eigen::Ref<const Eigen::VectorXd>& h) {
  const int n = points();
  const int r = rows_per_point_;
  if (h.size() != n) throw InvalidInput("h", std::to_string(n) + " activations", std::to_string(h.size()));
  if (J.rows() != n * r) throw InvalidInput("J", std::to_string(n * r) + " rows", std::to_string(J.rows()));
  summary_ = ContinuousInverseSummary{};

  // Classify the points (within kActivationEpsilon of 0 or 1: 0 or 1), in one pass over their
  // rows: G_H = (H J)^T (H J) and G_fixed, the G_P of the subset without any transition point
  // (J^T J over the active points). The points at h = 1 exactly (every point, in nominal
  // conditions) go into one Gram sweep over their rows (gram_sweep.hpp, as the pseudo-inverse law
  // forms its G), shared by G_fixed and G_H; the others' J_i^T J_i are formed one by one
  // (point_gram_, which the sum over the subsets reads for the points in transition).
  detail::GramSweep sweep_one;
  Matrix6d G_H_rest = Matrix6d::Zero();      // sum of h_i^2 J_i^T J_i over the points with h_i < 1
  Matrix6d G_fixed_rest = Matrix6d::Zero();  // sum of J_i^T J_i over those within the epsilon of 1
  int transition = 0;
  bool any_one = false;
  for (int i = 0; i < n; ++i) {
    const double hi = h(i);
    if (!(hi >= 0.0 && hi <= 1.0))
      throw InvalidInput(detail::indexed("points", i, "weight"), "an activation in [0, 1]", detail::to_text(hi));
    if (hi <= kActivationEpsilon) {
      activation_[i] = 0.0;
      state_[i] = PointState::kInactive;
      continue;
    }
    if (hi == 1.0) {
      sweep_one.add_rows(J.middleRows(static_cast<Eigen::Index>(i) * r, r));
      any_one = true;
      activation_[i] = 1.0;
      state_[i] = PointState::kActive;
      continue;
    }
    Matrix6d& Gi = point_gram_[i];
    point_gram(J, i, r, Gi);
    check_point_gram(J, i, r, Gi);
    G_H_rest.noalias() += (hi * hi) * Gi;
    if (hi >= 1.0 - kActivationEpsilon) {
      activation_[i] = 1.0;
      state_[i] = PointState::kActive;
      G_fixed_rest += Gi;
    } else {
      activation_[i] = hi;
      state_[i] = PointState::kTransition;
      transition_[transition++] = i;
    }
  }
  Matrix6d G_one = Matrix6d::Zero();
  if (any_one) {
    sweep_one.finish(G_one);
    // The check of the rows summed by the sweep, point by point only where their sum fails it.
    if (!std::isfinite(G_one.trace())) {
      for (int i = 0; i < n; ++i) {
        if (h(i) != 1.0) continue;
        Matrix6d Gi;
        point_gram(J, i, r, Gi);
        check_point_gram(J, i, r, Gi);
      }
    }
  }
  Matrix6d& G_fixed = grams_[0];
  G_fixed = G_one + G_fixed_rest;
  const Matrix6d G_H = G_one + G_H_rest;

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
      if (up) G_fixed += point_gram_[i];
    }
    summary_.rounded_points = transition - max_transition_points_;
    transition = max_transition_points_;
  }
  summary_.transition_points = transition;
  for (int t = 0; t < transition; ++t) sigma_[t].setZero();

  // Rank and singular values of H J (the diagnostics), decided as the pseudo-inverse law decides
  // them: with full diagnostics, or where the pivots do not certify the rank, by the
  // eigendecomposition; otherwise by the pivoted factorization, singular values not computed (NaN).
  const bool binary = transition == 0 && G_H == G_fixed;  // every h exactly 0 or 1: one subset, G_H
  const int lean_rank = full_diagnostics_ ? -1 : detail::gram_factorize(G_H, scratch(solver_));
  if (lean_rank >= 0 && pivots_certify(scratch(solver_).smallest_pivot_ratio, kRankThreshold)) {
    constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();
    summary_.rank = lean_rank;
    summary_.largest_singular_value = lean_rank > 0 ? kNotComputed : 0.0;
    summary_.smallest_singular_value = lean_rank > 0 ? kNotComputed : 0.0;
  } else {
    scratch(solver_).eigen.compute(G_H, Eigen::EigenvaluesOnly);
    const auto& lambdas = scratch(solver_).eigen.eigenvalues();
    summary_.largest_singular_value = std::sqrt(std::max(lambdas(5), 0.0));
    summary_.smallest_singular_value = std::sqrt(std::max(lambdas(0), 0.0));
    const double kept = kept_eigenvalue_floor(lambdas(5));
    summary_.rank = lambdas(5) > 0.0 ? static_cast<int>((lambdas.array() > kept).count()) : 0;
  }

  // No point in transition: one term, (H J)^+ = G_fixed^+ J_active^T, solved as the
  // pseudo-inverse law solves it (its factorization kept for apply, no 6 x 6 inverse formed)
  // where the pivots certify that no singular value is below the damping threshold.
  direct_ = false;
  if (transition == 0) {
    if (!(binary && lean_rank >= 0)) detail::gram_factorize(G_fixed, scratch(solver_));
    const double c = std::max(damping_, kRankThreshold);
    if (scratch(solver_).rank == 0 || pivots_certify(scratch(solver_).smallest_pivot_ratio, c) ||
        (scratch(solver_).rank == 6 && shifted_cholesky_certifies(G_fixed, c))) {
      direct_ = true;
      summary_.terms = 1;
      return summary_;
    }
  }

  // The sum over the 2^k subsets of the transition points.
  sum_subtree(0, G_fixed, 1.0);
  sigma_base_ = sums_[0];
  return summary_;
}

void ContinuousInverse::apply(const Eigen::Ref<const MatrixX6d>& J, const Eigen::Ref<const Eigen::VectorXd>& y,
                              Vector6d& x) const {
  const int r = rows_per_point_;
  assert(J.rows() == points() * r && y.size() == J.rows());
  // x = sigma_base J_active^T y_active + sum_t Sigma_t J_t^T y_t.
  Vector6d active = Vector6d::Zero();
  for (int i = 0; i < points(); ++i)
    if (state_[i] == PointState::kActive) add_point_projection(J, y, i, r, active);
  if (direct_) {
    detail::gram_solve(scratch(solver_), active, x);
    return;
  }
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
  Matrix6d base = sigma_base_;
  if (direct_) {
    // G_fixed^+ from the factorization compute kept (the same solves as apply).
    Vector6d unit = Vector6d::Zero(), column;
    for (int j = 0; j < 6; ++j) {
      unit(j) = 1.0;
      detail::gram_solve(scratch(solver_), unit, column);
      base.col(j) = column;
      unit(j) = 0.0;
    }
  }
  for (int i = 0; i < points(); ++i)
    if (state_[i] == PointState::kActive)
      M.middleCols(static_cast<Eigen::Index>(i) * r, r).noalias() =
          base * J.middleRows(static_cast<Eigen::Index>(i) * r, r).transpose();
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
  // Every weight within kActivationEpsilon of 0 but not all 0: the sum is that of the empty
  // subset, 0, which J^(+H) reaches continuously (it is h times a bounded matrix there).
  if (summary.rank == 0 && !(h.array() > 0.0).any()) throw DegenerateConfiguration("H J is zero: no feature carries weight");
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
