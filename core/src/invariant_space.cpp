#include "wvs/invariant_space.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "invariant_rows.hpp"
#include "wvs/check.hpp"
#include "wvs/interaction.hpp"

namespace wvs {
namespace {

[[noreturn]] void throw_not_positive_definite(int pivot, double value) {
  throw DegenerateConfiguration("S is not positive definite: pivot " + std::to_string(pivot) + " of its upper-triangular factor is " +
                                detail::to_text(value) + " (the weighted points are collinear or too few)");
}

// Phi of the derivative of the upper-triangular factor, applied to q: X q with X upper
// triangular, X(r,c) = M(r,c) for r < c and X(r,r) = M(r,r) / 2, M symmetric.
inline Eigen::Vector3d phi_times(const Eigen::Matrix3d& M, const Eigen::Vector3d& q) {
  return {0.5 * M(0, 0) * q(0) + M(0, 1) * q(1) + M(0, 2) * q(2),  //
          0.5 * M(1, 1) * q(1) + M(1, 2) * q(2),                   //
          0.5 * M(2, 2) * q(2)};
}

}  // namespace

Eigen::Matrix3d upper_triangular_factor(const Eigen::Ref<const Eigen::Matrix3d>& S) {
  // Eq. (14) with T upper triangular: S = T T^T, T = [a b c; 0 d e; 0 0 f], so
  //   S22 = f^2, S12 = e f, S02 = c f, S11 = d^2 + e^2, S01 = b d + c e, S00 = a^2 + b^2 + c^2.
  const double f2 = S(2, 2);
  if (!(f2 > 0.0) || !std::isfinite(f2)) throw_not_positive_definite(3, f2);
  const double f = std::sqrt(f2);
  const double e = S(1, 2) / f;
  const double c = S(0, 2) / f;
  const double d2 = S(1, 1) - e * e;
  if (!(d2 > 0.0) || !std::isfinite(d2)) throw_not_positive_definite(2, d2);
  const double d = std::sqrt(d2);
  const double b = (S(0, 1) - c * e) / d;
  const double a2 = S(0, 0) - b * b - c * c;
  if (!(a2 > 0.0) || !std::isfinite(a2)) throw_not_positive_definite(1, a2);
  Eigen::Matrix3d T;
  T << std::sqrt(a2), b, c,  //
      0.0, d, e,             //
      0.0, 0.0, f;
  return T;
}

Eigen::Matrix3d upper_triangular_inverse(const Eigen::Ref<const Eigen::Matrix3d>& T) {
  const double ia = 1.0 / T(0, 0);
  const double id = 1.0 / T(1, 1);
  const double iff = 1.0 / T(2, 2);
  Eigen::Matrix3d T_inv;
  T_inv << ia, -T(0, 1) * ia * id, (T(0, 1) * T(1, 2) - T(0, 2) * T(1, 1)) * ia * id * iff,  //
      0.0, id, -T(1, 2) * id * iff,                                                        //
      0.0, 0.0, iff;
  return T_inv;
}

namespace {

// Eq. (11): S = sum gamma_i^2 p_i p_i^T / sum gamma_i^2 (= (1/n) sum ... after Eq. (10)).
// Accumulated on the upper triangle; p = (u, v, 1). Returns the number of points carrying weight;
// S is set only if there is one.
int weighted_second_moment(const Eigen::Ref<const Eigen::Matrix2Xd>& points, const Eigen::Ref<const Eigen::VectorXd>& gamma,
                           Eigen::Matrix3d& S) {
  const auto n = points.cols();
  if (gamma.size() != n)
    throw InvalidInput("gamma", std::to_string(n) + " weights (one per point)", std::to_string(gamma.size()));
  detail::SecondMomentSums sums;
  int weighted = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double g = gamma(i);
    if (!(g >= 0.0) || !std::isfinite(g))
      throw InvalidInput(detail::indexed("points", static_cast<int>(i), "weight"), "a finite weight >= 0", detail::to_text(g));
    if (g == 0.0) continue;
    const double w = g * g;
    const double u = points(0, i);
    const double v = points(1, i);
    if (!std::isfinite(u)) detail::throw_not_finite(detail::indexed("points", static_cast<int>(i), "u"), u);
    if (!std::isfinite(v)) detail::throw_not_finite(detail::indexed("points", static_cast<int>(i), "v"), v);
    ++weighted;
    sums.sum_w += w;
    sums.s00 += w * u * u;
    sums.s01 += w * u * v;
    sums.s02 += w * u;
    sums.s11 += w * v * v;
    sums.s12 += w * v;
  }
  if (weighted == 0) return 0;
  detail::second_moment_of_sums(sums, S);
  return weighted;
}

}  // namespace

namespace {

// lambda_min / lambda_max of a second moment S (closed-form 3x3 eigensolver), in [0, 1].
double rcond_of(const Eigen::Matrix3d& S) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(S, Eigen::EigenvaluesOnly);
  const double lambda_max = eigen.eigenvalues()(2);
  return lambda_max > 0.0 ? std::max(eigen.eigenvalues()(0), 0.0) / lambda_max : 0.0;
}

}  // namespace

double invariant_space_rcond(const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                             const Eigen::Ref<const Eigen::VectorXd>& gamma) {
  Eigen::Matrix3d S;
  if (weighted_second_moment(points, gamma, S) < 3) return 0.0;
  return rcond_of(S);
}

void set_second_moment(const Eigen::Ref<const Eigen::Matrix2Xd>& points, const Eigen::Ref<const Eigen::VectorXd>& gamma,
                       InvariantSpace& space) {
  space.weighted_points = weighted_second_moment(points, gamma, space.S);
}

double second_moment_rcond(const InvariantSpace& space) { return space.weighted_points < 3 ? 0.0 : rcond_of(space.S); }

void build_invariant_space(const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                           const Eigen::Ref<const Eigen::VectorXd>& gamma, InvariantSpace& space) {
  set_second_moment(points, gamma, space);
  factor_invariant_space(space);
}

void factor_invariant_space(InvariantSpace& space) {
  const int weighted = space.weighted_points;
  if (weighted < 3) throw InsufficientFeatures("points", 3, weighted);

  // Positive definite "enough": three non-collinear points carrying weight suffice (the paper's
  // n > 3 is more than S needs; the law needs six, see the header). The check uses the cheap
  // bound kappa <= |S|_F trace(S^-1) = |S|_F |T^-1|_F^2 <= 3 sqrt(3) kappa, no eigensolver.
  const auto singular = [&](const std::string& why) {
    return DegenerateConfiguration("S is singular (" + why + "): the " + std::to_string(weighted) +
                                   " points carrying weight are collinear");
  };
  try {
    space.T = upper_triangular_factor(space.S);
  } catch (const DegenerateConfiguration& e) {
    throw singular(e.what());
  }
  space.T_inverse = upper_triangular_inverse(space.T);
  space.condition_bound = space.S.norm() * space.T_inverse.squaredNorm();
  if (!(space.condition_bound <= kMaxSConditionNumber))
    throw singular("condition number >= " + detail::to_text(space.condition_bound / (3.0 * std::sqrt(3.0))));
}

double InvariantSpace::condition_number() const {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(S, Eigen::EigenvaluesOnly);
  const double lambda_min = eigen.eigenvalues()(0);
  return lambda_min > 0.0 ? eigen.eigenvalues()(2) / lambda_min : std::numeric_limits<double>::infinity();
}

InvariantSpace make_invariant_space(const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                                    const Eigen::Ref<const Eigen::VectorXd>& gamma) {
  InvariantSpace space;
  build_invariant_space(points, gamma, space);
  return space;
}

void invariant_points(const InvariantSpace& space, const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                      const Eigen::Ref<const Eigen::VectorXd>& gamma, Eigen::Ref<Eigen::Matrix3Xd> q) {
  assert(q.cols() == points.cols() && gamma.size() == points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    // Eq. (16): q_i = T^-1 p_i.
    if (gamma(i) > 0.0) {
      q.col(i) = space.q(points.col(i));
    } else {
      q.col(i).setZero();
    }
  }
}

namespace detail {

void second_moment_of_sums(const SecondMomentSums& sums, Eigen::Matrix3d& S) {
  const double inv = 1.0 / sums.sum_w;
  S << sums.s00 * inv, sums.s01 * inv, sums.s02 * inv,  //
      sums.s01 * inv, sums.s11 * inv, sums.s12 * inv,   //
      sums.s02 * inv, sums.s12 * inv, 1.0;
}

InvariantCorrection invariant_rows_uncorrected(const Eigen::Ref<const Eigen::Matrix3d>& T_m_inverse,
                                               const Eigen::Ref<const Eigen::Matrix2Xd>& m,
                                               const Eigen::Ref<const Eigen::Matrix3Xd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& depths,
                                               const Eigen::Ref<const Eigen::VectorXd>& gamma,
                                               Eigen::Ref<MatrixX6d> L_q) {
  using RowPair = InvariantCorrection::RowPair;
  const auto n = m.cols();
  assert(q.cols() == n && depths.size() == n && gamma.size() == n && L_q.rows() == 3 * n);
  // G_i = T^-1 L_mi has rows (g0, g1, 0): the third row of L_mi is zero and T^-1 is upper
  // triangular. With q = (a, b, c) and B_k = sum_j w_j (G_j e_k) q_j^T (rows 0 and 1 only),
  // M_k = (B_k + B_k^T) / sum_w and Phi(M_k) q_i = (B00 a_i + (B01 + B10) b_i + B02 c_i,
  // B11 b_i + B12 c_i, 0) / sum_w, so five 6-vectors over the points carry all of C:
  //   c00 = sum w a g0, c01 = sum w (b g0 + a g1), c02 = sum w c g0, c11 = sum w b g1, c12 = sum w c g1,
  // summed as the three 2 x 6 sums sum w a G_j = [c00; A], sum w b G_j = [B; c11] and
  // sum w c G_j = [c02; c12], with c01 = A + B.
  const double t00 = T_m_inverse(0, 0), t01 = T_m_inverse(0, 1), t11 = T_m_inverse(1, 1);
  RowPair sum_a = RowPair::Zero(), sum_b = RowPair::Zero(), sum_c = RowPair::Zero();
  double sum_w = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(gamma(i) > 0.0)) {
      L_q.middleRows<3>(3 * i).setZero();
      continue;
    }
    const double w = gamma(i) * gamma(i);
    sum_w += w;
    const Matrix26d L_mi = point_interaction_matrix(m(0, i), m(1, i), depths(i));
    RowPair G_i;
    G_i.row(0) = t00 * L_mi.row(0) + t01 * L_mi.row(1);
    G_i.row(1) = t11 * L_mi.row(1);
    sum_a += (w * q(0, i)) * G_i;
    sum_b += (w * q(1, i)) * G_i;
    sum_c += (w * q(2, i)) * G_i;
    L_q.middleRows<2>(3 * i) = G_i;
    L_q.row(3 * i + 2).setZero();
  }
  InvariantCorrection C;
  if (!(sum_w > 0.0)) return C;
  const double inv = 1.0 / sum_w;
  C.P_a.row(0) = inv * sum_a.row(0);
  C.P_b.row(0) = inv * (sum_a.row(1) + sum_b.row(0));
  C.P_b.row(1) = inv * sum_b.row(1);
  C.P_c = inv * sum_c;
  C.valid = true;
  return C;
}

}  // namespace detail

void invariant_interaction_matrix(const Eigen::Ref<const Eigen::Matrix3d>& T_m_inverse,
                                  const Eigen::Ref<const Eigen::Matrix2Xd>& m,
                                  const Eigen::Ref<const Eigen::Matrix3Xd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& depths,
                                  const Eigen::Ref<const Eigen::VectorXd>& gamma, Eigen::Ref<MatrixX6d> L_q) {
  const detail::InvariantCorrection C = detail::invariant_rows_uncorrected(T_m_inverse, m, q, depths, gamma, L_q);
  if (!C.valid) return;
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    if (!(gamma(i) > 0.0)) continue;
    L_q.middleRows<2>(3 * i) = C.corrected(q.col(i), L_q.middleRows<2>(3 * i));
  }
}

void invariant_points_weight_rate(const InvariantSpace& space, const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                                  const Eigen::Ref<const Eigen::Matrix3Xd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& gamma,
                                  const Eigen::Ref<const Eigen::VectorXd>& gamma_dot,
                                  Eigen::Ref<Eigen::VectorXd> q_dot) {
  const auto n = points.cols();
  assert(q.cols() == n && gamma.size() == n && gamma_dot.size() == n && q_dot.size() == 3 * n);
  // S = sum w_j P_j / sum w, w_j = gamma_j^2, P_j = p_j p_j^T:
  //   S-dot = (sum w_j-dot P_j - S sum w_j-dot) / sum w,  w_j-dot = 2 gamma_j gamma_j-dot.
  Eigen::Matrix3d S_dot = Eigen::Matrix3d::Zero();
  double sum_w = 0.0, sum_w_dot = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!(gamma(j) > 0.0)) continue;
    const double w_dot = 2.0 * gamma(j) * gamma_dot(j);
    sum_w += gamma(j) * gamma(j);
    sum_w_dot += w_dot;
    const Eigen::Vector3d p(points(0, j), points(1, j), 1.0);
    S_dot.noalias() += (w_dot * p) * p.transpose();
  }
  q_dot.setZero();
  if (!(sum_w > 0.0)) return;
  S_dot = (S_dot - sum_w_dot * space.S) / sum_w;
  // X = T^-1 T-dot = Phi(T^-1 S-dot T^-T); q_i-dot = -X q_i (the points p_i are fixed).
  const Eigen::Matrix3d M = space.T_inverse * S_dot * space.T_inverse.transpose();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (gamma(i) > 0.0) q_dot.segment<3>(3 * i) = -phi_times(M, q.col(i));
  }
}

Eigen::Matrix3d image_normalization(const ImageBounds& bounds) {
  const double su = 0.5 * (bounds.u_max - bounds.u_min);
  const double sv = 0.5 * (bounds.v_max - bounds.v_min);
  Eigen::Matrix3d N;
  N << 1.0 / su, 0.0, -0.5 * (bounds.u_min + bounds.u_max) / su,  //
      0.0, 1.0 / sv, -0.5 * (bounds.v_min + bounds.v_max) / sv,    //
      0.0, 0.0, 1.0;
  return N;
}

}  // namespace wvs
