#include "wvs/task.hpp"

#include <Eigen/SVD>
#include <cassert>
#include <cmath>
#include <string>
#include <utility>

#include "gram_sweep.hpp"
#include "task_solver.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {

detail::TaskSolverScratch::TaskSolverScratch()
    : gram(Matrix6d::Zero()),
      M(Matrix6d::Zero()),
      rhs(Vector6d::Zero()),
      ldl(Matrix6d::Zero()),
      d_inverse(Vector6d::Zero()),
      K(Matrix6d::Zero()),
      N_ldl(Matrix6d::Zero()),
      N_d_inverse(Vector6d::Zero()) {
  eigen.compute(Matrix6d::Identity());
  lu.compute(Matrix6d::Identity());
}

TaskSolverWorkspace::TaskSolverWorkspace() = default;
TaskSolverWorkspace::TaskSolverWorkspace(const TaskSolverWorkspace&) = default;
TaskSolverWorkspace& TaskSolverWorkspace::operator=(const TaskSolverWorkspace&) = default;
TaskSolverWorkspace::~TaskSolverWorkspace() = default;

namespace {

using Scratch = detail::TaskSolverScratch;

// The real-time path (full_diagnostics off) decides that rank without the eigendecomposition,
// from P G P^T = L D L^T, the factorization of G = A^T A with diagonal pivoting (at each step
// the largest diagonal entry of the Schur complement is the pivot), and only where the decision
// is certain to be the eigendecomposition's: sigma_k > tau sigma_1 kept, tau = kRankThreshold.
// With the pivots d_1 >= d_2 >= ... (d_1 = max diag G, the largest squared column norm of A)
// and rho_k = sqrt(d_k / d_1), R = D^1/2 L^T being the R of QR with column pivoting of A:
//  - sigma_1 <= ||A||_F <= sqrt(6 d_1), and sigma_k >= sigma_min(R11 of order k)
//    >= 3 sqrt(d_k) / sqrt(4^k + 6k - 1) >= sqrt(d_k) / 21.5 (the bound of Faddeev, Kublanovskaya
//    and Faddeeva for such a pivoted triangular factor), so rho_k > 64 tau (> 21.5 sqrt(6) tau)
//    gives sigma_k > tau sigma_1: kept by both;
//  - sigma_k^2 <= ||Schur complement after k - 1 steps||_2 <= its trace <= (7 - k) d_k (Weyl: the
//    steps taken remove a rank k - 1 part) and sigma_1 >= sqrt(d_1), so rho_k <= tau / 4
//    (< tau / sqrt(6)) gives sigma_k < tau sigma_1: dropped by both.
// The factorization stops at the first rho_k <= tau / 4; the rank is certain when every kept
// rho_k is above 64 tau. Otherwise (a singular value within a factor ~50 of the threshold) the
// eigendecomposition decides, as before: the criterion is the eigenvalue one throughout, only
// which computation applies it changes. The rounding of G and of the pivots (about 1e-14 of d_1
// here) is far inside both margins.
constexpr double kKeepPivotRatio = 64.0 * kRankThreshold;
constexpr double kDropPivotRatio = kRankThreshold / 4.0;

// G = A^T A and r = A^T y in one pass over A, two rows at a time (gram_sweep.hpp).
void gram_and_projection(const Eigen::Ref<const MatrixX6d>& A, const Eigen::Ref<const Eigen::VectorXd>& y, Matrix6d& G,
                         Vector6d& r) {
  detail::GramSweep sweep;
  sweep.add_rows(A, y);
  sweep.finish(G, r);
}

// r = A^T y, two rows at a time as above.
using RowPair = detail::GramSweep::RowPair;
void projection(const Eigen::Ref<const MatrixX6d>& A, const Eigen::Ref<const Eigen::VectorXd>& y, Vector6d& r) {
  RowPair r_lanes = RowPair::Zero();
  const Eigen::Index k = A.rows();
  Eigen::Index row = 0;
  for (; row + 2 <= k; row += 2) r_lanes += A.middleRows<2>(row).cwiseProduct(y.segment<2>(row).replicate<1, 6>());
  r = r_lanes.colwise().sum().transpose();
  if (row < k) r += A.row(row).transpose() * y(row);
}

// Step K of P G P^T = L D L^T with diagonal pivoting (LAPACK's dpstf2 in its LDL^T form, on
// the lower triangle of S = ws.ldl; K is a template parameter so that every loop has a fixed
// length). Returns false, leaving the step undone, if the largest remaining pivot is <= drop.
template <int K>
inline bool pivoted_ldl_step(Scratch& ws, double drop, double& smallest_pivot) {
  Matrix6d& S = ws.ldl;
  int p = K;
  double d = S(K, K);
  for (int j = K + 1; j < 6; ++j)
    if (S(j, j) > d) {
      d = S(j, j);
      p = j;
    }
  if (!(d > drop)) return false;
  if (p != K) {
    // Swap rows and columns K and p of the symmetric matrix stored in the lower triangle.
    for (int l = 0; l < K; ++l) std::swap(S(K, l), S(p, l));
    std::swap(S(K, K), S(p, p));
    for (int i = K + 1; i < p; ++i) std::swap(S(i, K), S(p, i));
    for (int i = p + 1; i < 6; ++i) std::swap(S(i, K), S(i, p));
    std::swap(ws.pivots(K), ws.pivots(p));
  }
  smallest_pivot = std::min(smallest_pivot, d);
  const double d_inverse = 1.0 / d;
  ws.d_inverse(K) = d_inverse;
  if constexpr (K < 5) {
    constexpr int kTrailing = 5 - K;
    const Eigen::Matrix<double, kTrailing, 1> c = S.col(K).template tail<kTrailing>();
    const Eigen::Matrix<double, kTrailing, 1> l = c * d_inverse;  // column K of L
    // Schur complement: S22 -= l c^T (lower triangle).
    for (int j = 0; j < kTrailing; ++j)
      for (int i = j; i < kTrailing; ++i) S(K + 1 + i, K + 1 + j) -= l(j) * c(i);
    S.col(K).template tail<kTrailing>() = l;
  }
  return true;
}

template <int... K>
inline int pivoted_ldl_steps(Scratch& ws, double drop, double& smallest_pivot,
                             std::integer_sequence<int, K...>) {
  int steps = 0;
  ((pivoted_ldl_step<K>(ws, drop, smallest_pivot) && (++steps, true)) && ...);  // stops at the first false
  return steps;
}

// Factorizes ws.gram (not zero) and sets ws.rank; returns false if that rank is not certain.
bool pivoted_ldl(Scratch& ws) {
  ws.ldl = ws.gram;
  for (int i = 0; i < 6; ++i) ws.pivots(i) = i;
  const double d_max = ws.gram.diagonal().maxCoeff();
  double smallest_pivot = d_max;
  ws.rank = pivoted_ldl_steps(ws, kDropPivotRatio * kDropPivotRatio * d_max, smallest_pivot,
                              std::make_integer_sequence<int, 6>{});
  ws.smallest_pivot_ratio = smallest_pivot / d_max;
  return smallest_pivot > kKeepPivotRatio * kKeepPivotRatio * d_max;
}

// For rank r < 6, P G P^T ~ L D L^T with L = [L11; L21] (6 x r), i.e. R^T R with
// R = D^1/2 L^T = R11 [I K], K = R11^-1 R12 = L11^-T L21^T (r x (6 - r)). Its pseudo-inverse is
//   (R^T R)^+ = E^+ (L11 D L11^T)^-1 E^+T,  E = [I K],  E^+ = E^T N^-1,  N = E E^T = I + K K^T,
// the minimum-norm solution through r x r triangular solves, with N >= I, whose condition number
// 1 + ||K||^2 stays small with diagonal pivoting (Higham, "Analysis of the Cholesky decomposition
// of a semi-definite matrix", 1990, bounds ||K||). Sets ws.K and the factorization of N.
void prepare_minimum_norm(Scratch& ws) {
  const int r = ws.rank;
  const Matrix6d& L = ws.ldl;
  // L11^T K = L21^T, back substitution (L11 unit lower).
  for (int c = 0; c < 6 - r; ++c)
    for (int i = r - 1; i >= 0; --i) {
      double s = L(r + c, i);
      for (int l = i + 1; l < r; ++l) s -= L(l, i) * ws.K(l, c);
      ws.K(i, c) = s;
    }
  // N = I + K K^T = L_N E L_N^T (lower triangle; N >= I needs no pivoting).
  Matrix6d& N = ws.N_ldl;
  for (int j = 0; j < r; ++j)
    for (int i = j; i < r; ++i) N(i, j) = (i == j ? 1.0 : 0.0) + ws.K.row(i).head(6 - r).dot(ws.K.row(j).head(6 - r));
  for (int k = 0; k < r; ++k) {
    ws.N_d_inverse(k) = 1.0 / N(k, k);
    for (int j = k + 1; j < r; ++j) {
      const double l = N(j, k) * ws.N_d_inverse(k);
      for (int i = j; i < r; ++i) N(i, j) -= l * N(i, k);
    }
    for (int i = k + 1; i < r; ++i) N(i, k) *= ws.N_d_inverse(k);
  }
}

// u <- (L D L^T)^-1 u on the first r entries, L unit lower below the diagonal of F.
inline void ldl_solve(const Matrix6d& F, const Vector6d& d_inverse, int r, Vector6d& u) {
  for (int i = 1; i < r; ++i)
    for (int l = 0; l < i; ++l) u(i) -= F(i, l) * u(l);
  for (int i = 0; i < r; ++i) u(i) *= d_inverse(i);
  for (int i = r - 2; i >= 0; --i)
    for (int l = i + 1; l < r; ++l) u(i) -= F(l, i) * u(l);
}

// x = G^+ y from the pivoted factorization (G^-1 y at rank 6).
void pivoted_solve(const Scratch& ws, const Vector6d& y, Vector6d& x) {
  const int r = ws.rank;
  Vector6d u;
  for (int i = 0; i < 6; ++i) u(i) = y(ws.pivots(i));  // P y
  if (r == 6) {
    ldl_solve(ws.ldl, ws.d_inverse, 6, u);
  } else {
    // u <- E^+ (L11 D L11^T)^-1 E^+T u, E^+T = N^-1 E, E = [I K].
    for (int i = 0; i < r; ++i)
      for (int c = 0; c < 6 - r; ++c) u(i) += ws.K(i, c) * u(r + c);
    ldl_solve(ws.N_ldl, ws.N_d_inverse, r, u);
    ldl_solve(ws.ldl, ws.d_inverse, r, u);
    ldl_solve(ws.N_ldl, ws.N_d_inverse, r, u);
    for (int c = 0; c < 6 - r; ++c) {
      double s = 0.0;
      for (int i = 0; i < r; ++i) s += ws.K(i, c) * u(i);
      u(r + c) = s;
    }
  }
  for (int i = 0; i < 6; ++i) x(ws.pivots(i)) = u(i);  // P^T
}

// Minimum-norm least-squares x = A^+ (A^T)^+ ... written through the Gram matrix G = A^T A:
// for r = A^T y, x = V diag(1 / lambda_i) V^T r over the eigenvalues lambda_i = sigma_i^2 kept.
void eigen_solve(const Scratch& ws, double lambda_min_kept, const Vector6d& r, Vector6d& x) {
  const auto& V = ws.eigen.eigenvectors();
  const auto& lambdas = ws.eigen.eigenvalues();
  x.setZero();
  for (int i = 0; i < 6; ++i) {
    if (lambdas(i) > lambda_min_kept) x += V.col(i) * (V.col(i).dot(r) / lambdas(i));
  }
}

// v = M^-1 rhs for the 6 x 6 matrix M = C W L-hat (or C (W L-hat + D)) in ws.M.
void solve_gain_system(Scratch& ws, LawDiagnostics& diag, const char* what, Vector6d& v) {
  ws.lu.compute(ws.M);
  // An exactly singular M (a zero pivot) makes Eigen's estimate of |M^-1| infinite or 0/0 and its
  // rcond NaN: its reciprocal condition number is 0.
  const double estimate = ws.lu.rcond();
  const double rcond = std::isnan(estimate) ? 0.0 : estimate;
  diag.gain_condition_number = rcond > 0.0 ? 1.0 / rcond : std::numeric_limits<double>::infinity();
  if (!(rcond > kSingularGainRcond))
    throw DegenerateConfiguration(std::string(what) + " (reciprocal condition number " + detail::to_text(rcond) + ")");
  v = ws.lu.solve(ws.rhs);
}

// Names the first entry of M that is not finite: the failure path only (builds a string).
template <typename Derived>
[[noreturn]] void throw_not_finite(const char* field, const char* what, const Eigen::DenseBase<Derived>& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        throw InvalidInput(field, std::string("finite entries in ") + what,
                           std::to_string(M(i, j)) + " at row " + std::to_string(i) + ", column " + std::to_string(j));
  // Every entry finite, yet a product overflowed: the entries are too large.
  throw InvalidInput(field, std::string("entries of ") + what + " whose products stay finite", "an overflow");
}

// vpServo::setCameraDoF's J1 = L cJc: rows and columns of G, and entries of A^T y, of the dof
// left out set to zero, which is (A S)^T (A S) and (A S)^T y exactly (S = diag(dof)).
void mask_gram(const DofMask& dof, Matrix6d& G) {
  for (int j = 0; j < 6; ++j)
    if (!dof(j)) {
      G.row(j).setZero();
      G.col(j).setZero();
    }
}
void mask_projection(const DofMask& dof, Vector6d& r) {
  for (int j = 0; j < 6; ++j)
    if (!dof(j)) r(j) = 0.0;
}

// The stages of solve_from_gram, in order.

// Stage 1: A, b finite (a NaN or an infinity anywhere in A reaches the trace of G, a sum of
// squares, and one in b reaches A^T b: 0 * NaN and 0 * inf are NaN), checked before the rank, for
// a NaN G otherwise fails the test below and reads as "no feature carries weight"; the dof mask
// applied to G and A^T b; G not zero.
void check_and_mask_gram(const WeightedTaskInput& in, bool masked, Scratch& ws, Vector6d& At_b) {
  if (!std::isfinite(ws.gram.trace())) throw_not_finite("A", "W L-hat", in.A);
  if (!At_b.allFinite()) throw_not_finite("b", "W (s - s*)", in.b);
  if (masked) {
    mask_gram(in.controlled_dof, ws.gram);
    mask_projection(in.controlled_dof, At_b);
  }
  const double trace = ws.gram.trace();
  if (!(trace > 0.0)) throw DegenerateConfiguration("W L-hat is zero: no feature carries weight");
}

// How the rank was decided: by the eigendecomposition (full diagnostics, or pivots too close to
// the threshold to decide), with the floor of the eigenvalues kept, or by the pivots in ws.
struct RankDecision {
  bool use_eigen = false;
  double lambda_min_kept = 0.0;
};

// Stage 2: the rank of A and its diagnostics (set_rank_diagnostics), the pivots first.
RankDecision decide_rank(const WeightedTaskInput& in, Scratch& ws, LawDiagnostics& diag) {
  RankDecision rank;
  rank.use_eigen = in.full_diagnostics || !pivoted_ldl(ws);
  if (rank.use_eigen) {
    ws.eigen.compute(ws.gram);
    const auto& lambdas = ws.eigen.eigenvalues();  // ascending
    const double sigma_max = std::sqrt(std::max(lambdas(5), 0.0));
    const double sigma_min = std::sqrt(std::max(lambdas(0), 0.0));
    assert(sigma_max > 0.0);  // the eigenvalues sum to the trace of G, finite and positive above
    rank.lambda_min_kept = kept_eigenvalue_floor(lambdas(5));
    set_rank_diagnostics(static_cast<int>((lambdas.array() > rank.lambda_min_kept).count()), sigma_max, sigma_min, diag);
  } else {
    constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();
    set_rank_diagnostics(ws.rank, kNotComputed, kNotComputed, diag);
  }
  // Graceful degradation needs nothing more here: a rank-deficient A gets the minimum-norm twist.
  return rank;
}

// Stage 3, C fixed: e = C b, d = (C A)^-1 e and v_ff = (C A)^-1 C f (Eq. 8: C (A + D) v =
// -lambda e + C f); G served the diagnostics only.
void solve_with_C_fixed(const WeightedTaskInput& in, bool masked, Scratch& ws, TaskTerms& terms, LawDiagnostics& diag) {
  const auto& C = *in.C_fixed;
  assert(C.cols() == in.A.rows());
  Vector6d& e = terms.e;
  e.noalias() = C * in.b;
  ws.M.noalias() = C * in.A;
  if (in.D) ws.M.noalias() += C * (*in.D);
  if (!ws.M.allFinite()) {
    if (in.D && !in.D->allFinite()) throw_not_finite("D", "D of Eq. (8)", *in.D);
    throw_not_finite("C_fixed", "C = (W* L*)^+", C);
  }
  if (!e.allFinite()) throw_not_finite("C_fixed", "C = (W* L*)^+", C);
  if (masked) {
    // C (A S) on the controlled dof, the identity on the others (where C, built from W* L* S,
    // has zero rows): v is zero there, the task's solution on the rest.
    for (int j = 0; j < 6; ++j)
      if (!in.controlled_dof(j)) {
        ws.M.row(j).setZero();
        ws.M.col(j).setZero();
        ws.M(j, j) = 1.0;
        e(j) = 0.0;
      }
  }
  const char* singular = "C W L-hat is singular: the fixed C = (W* L*)^+ no longer sees the measured features";
  ws.rhs = e;
  solve_gain_system(ws, diag, singular, terms.d);
  terms.v_ff.setZero();
  if (in.f) {
    ws.rhs.noalias() = C * (*in.f);
    if (!ws.rhs.allFinite()) throw_not_finite("f", "W s*-dot", *in.f);
    if (masked) mask_projection(in.controlled_dof, ws.rhs);
    terms.v_ff = ws.lu.solve(ws.rhs);
  }
}

// x = A^+ y = G^+ (A^T y), by the decomposition that decided the rank.
void solve_least_squares(const RankDecision& rank, Scratch& ws, const Vector6d& At_y, Vector6d& x) {
  if (rank.use_eigen) {
    eigen_solve(ws, rank.lambda_min_kept, At_y, x);
  } else {
    pivoted_solve(ws, At_y, x);
  }
}

// Stage 4, C = (W L-hat)^+: e = A^+ b = G^+ A^T b, C A = I (the projector on the row space if
// rank-deficient), v_ff = A^+ f.
void solve_with_C_recomputed(const WeightedTaskInput& in, bool masked, const RankDecision& rank, const Vector6d& At_b,
                             Scratch& ws, TaskTerms& terms, LawDiagnostics& diag) {
  if (!rank.use_eigen && ws.rank < 6) prepare_minimum_norm(ws);
  Vector6d& e = terms.e;
  solve_least_squares(rank, ws, At_b, e);
  // The eigenvectors of a masked G are zero on the dof left out only to rounding: made exact.
  if (masked) mask_projection(in.controlled_dof, e);
  terms.d = e;
  terms.v_ff.setZero();
  diag.gain_condition_number = 1.0;
  if (in.f) {
    Vector6d At_f;
    projection(in.A, *in.f, At_f);
    if (!At_f.allFinite()) throw_not_finite("f", "W s*-dot", *in.f);
    if (masked) mask_projection(in.controlled_dof, At_f);
    solve_least_squares(rank, ws, At_f, terms.v_ff);
    if (masked) mask_projection(in.controlled_dof, terms.v_ff);
  }
}

// Stage 5, Eq. (8) with C recomputed: C (A + D) v = -lambda e + C f with C A = I, so
// (I + A^+ D) v = v of Eq. (9), solved for d and v_ff apart (the same matrix). With a dof mask,
// D S: the columns of the dof left out are those of the identity.
void apply_weight_rate(const WeightedTaskInput& in, bool masked, const RankDecision& rank, Scratch& ws,
                       TaskTerms& terms, LawDiagnostics& diag) {
  assert(in.D->rows() == in.A.rows());
  for (int j = 0; j < 6; ++j) {
    Vector6d At_d, column;
    if (!in.controlled_dof(j)) {
      ws.M.col(j).setZero();
      continue;
    }
    projection(in.A, in.D->col(j), At_d);
    if (!At_d.allFinite()) throw_not_finite("D", "D of Eq. (8)", *in.D);
    if (masked) mask_projection(in.controlled_dof, At_d);
    solve_least_squares(rank, ws, At_d, column);
    ws.M.col(j) = column;
  }
  ws.M.diagonal().array() += 1.0;
  ws.rhs = terms.d;
  solve_gain_system(ws, diag, "I + (W L-hat)^+ D of Eq. (8) is singular: the weights change too fast", terms.d);
  if (in.f) {
    ws.rhs = terms.v_ff;
    terms.v_ff = ws.lu.solve(ws.rhs);
  }
  if (masked) {
    mask_projection(in.controlled_dof, terms.d);
    mask_projection(in.controlled_dof, terms.v_ff);
  }
}

// Everything after G = A^T A (in ws.gram) and A^T b: shared by the solve that forms them from A
// and by the image-based law's kernel, which forms them from the structure of its points' rows.
void solve_from_gram(const WeightedTaskInput& in, Vector6d At_b, Scratch& ws, TaskTerms& terms, LawDiagnostics& diag) {
  assert(in.A.rows() == in.b.rows());
  assert(!in.f || in.f->rows() == in.A.rows());
  const bool masked = !in.controlled_dof.all();
  check_and_mask_gram(in, masked, ws, At_b);
  const RankDecision rank = decide_rank(in, ws, diag);
  if (in.C_fixed) return solve_with_C_fixed(in, masked, ws, terms, diag);
  solve_with_C_recomputed(in, masked, rank, At_b, ws, terms, diag);
  if (in.D) apply_weight_rate(in, masked, rank, ws, terms, diag);
}

}  // namespace

double condition_number(double largest_singular_value, double smallest_singular_value) {
  if (std::isnan(largest_singular_value) || std::isnan(smallest_singular_value))
    return std::numeric_limits<double>::quiet_NaN();
  return smallest_singular_value > 0.0 ? largest_singular_value / smallest_singular_value
                                       : std::numeric_limits<double>::infinity();
}

void set_rank_diagnostics(int rank, double largest_singular_value, double smallest_singular_value,
                          LawDiagnostics& diag) {
  diag.rank = rank;
  diag.largest_singular_value = largest_singular_value;
  diag.smallest_singular_value = smallest_singular_value;
  diag.condition_number = condition_number(largest_singular_value, smallest_singular_value);
  diag.controlled_dof = rank;
  diag.mode = rank < 6 ? LawMode::kDegraded : LawMode::kNominal;
}

PseudoInverse pseudo_inverse(const Eigen::Ref<const MatrixX6d>& A) {
  // Eigen's JacobiSVD gives no usable result on a matrix with an infinite or NaN entry (its rank
  // then read uninitialised singular values: a fuzzed reference depth of 1e-320 crashed there).
  if (!A.allFinite()) throw_not_finite("A", "the matrix to pseudo-invert", A);
  // Thin U and V need a dynamic number of columns (JacobiSVD asserts otherwise): a MatrixXd.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(A), Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(kRankThreshold);
  PseudoInverse result;
  result.rank = static_cast<int>(svd.rank());
  // V_r (Sigma_r^-1 U_r^T) over the singular values kept: svd.solve(I) with the same products in the
  // same order, without the k x k identity (quadratic in k: 10^6 points asked for 32 TB, issue 22).
  const auto r = static_cast<Eigen::Index>(result.rank);
  result.matrix = svd.matrixV().leftCols(r) *
                  (svd.singularValues().head(r).cwiseInverse().asDiagonal() * svd.matrixU().leftCols(r).transpose());
  return result;
}

int numerical_rank(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  svd.setThreshold(kRankThreshold);
  return static_cast<int>(svd.rank());
}

void solve_weighted_task_terms(const WeightedTaskInput& in, TaskSolverWorkspace& workspace, TaskTerms& terms,
                               LawDiagnostics& diag) {
  // The rank and singular values of A = W L-hat, from G = A^T A (A^T b serves C recomputed).
  Vector6d At_b;
  Scratch& scratch = detail::TaskSolverAccess::scratch(workspace);
  gram_and_projection(in.A, in.b, scratch.gram, At_b);
  solve_from_gram(in, At_b, scratch, terms, diag);
}

namespace detail {

void solve_weighted_task_terms_from_gram(const WeightedTaskInput& in, const Matrix6d& G, const Vector6d& A_t_b,
                                         TaskSolverWorkspace& workspace, TaskTerms& terms, LawDiagnostics& diag) {
  Scratch& scratch = TaskSolverAccess::scratch(workspace);
  scratch.gram = G;
  solve_from_gram(in, A_t_b, scratch, terms, diag);
}

int gram_factorize(const Matrix6d& G, TaskSolverScratch& ws) {
  // The real-time path's factorization, stopped at the same certain drop (pivot ratio <= tau / 4).
  ws.gram = G;
  if (!(G.diagonal().maxCoeff() > 0.0)) {
    ws.rank = 0;
    ws.smallest_pivot_ratio = 1.0;
    return 0;
  }
  pivoted_ldl(ws);
  if (ws.rank < 6) prepare_minimum_norm(ws);
  return ws.rank;
}

void gram_solve(const TaskSolverScratch& ws, const Vector6d& y, Vector6d& x) {
  if (ws.rank == 0) {
    x.setZero();
    return;
  }
  pivoted_solve(ws, y, x);
}

int gram_pseudo_inverse(const Matrix6d& G, TaskSolverScratch& ws, Matrix6d& G_plus) {
  if (gram_factorize(G, ws) == 0) {
    G_plus.setZero();
    return 0;
  }
  if (ws.rank == 6) {
    // P G P^T = L D L^T: G^-1 = P^T L^-T D^-1 L^-1 P, with M = L^-1 (unit lower) by forward
    // substitution, column by column, and the lower triangle of M^T D^-1 M: loops of fixed
    // length, about 170 multiplications against 6 x 72 for pivoted_solve on the unit vectors
    // (Eigen's triangular solve on a 6 x 6 takes its blocked, dynamic-size path).
    const Matrix6d& L = ws.ldl;
    Matrix6d M = Matrix6d::Identity();
    for (int j = 0; j < 6; ++j)
      for (int i = j + 1; i < 6; ++i) {
        double s = -L(i, j);
        for (int l = j + 1; l < i; ++l) s -= L(i, l) * M(l, j);
        M(i, j) = s;
      }
    for (int j = 0; j < 6; ++j)
      for (int i = j; i < 6; ++i) {
        double s = 0.0;
        for (int k = i; k < 6; ++k) s += M(k, i) * ws.d_inverse(k) * M(k, j);
        G_plus(ws.pivots(i), ws.pivots(j)) = G_plus(ws.pivots(j), ws.pivots(i)) = s;
      }
    return 6;
  }
  Vector6d unit = Vector6d::Zero(), column;
  for (int j = 0; j < 6; ++j) {
    unit(j) = 1.0;
    pivoted_solve(ws, unit, column);
    G_plus.col(j) = column;
    unit(j) = 0.0;
  }
  return ws.rank;
}

}  // namespace detail

void solve_weighted_task(const WeightedTaskInput& in, TaskSolverWorkspace& ws, Vector6d& v, Vector6d& e,
                         LawDiagnostics& diag) {
  if (!(in.lambda > 0.0) || !std::isfinite(in.lambda))
    throw InvalidInput("lambda", "a gain > 0 (1/s): WeightedTaskInput::lambda has no default", detail::to_text(in.lambda));
  TaskTerms terms;
  solve_weighted_task_terms(in, ws, terms, diag);
  e = terms.e;
  v = -in.lambda * terms.d + terms.v_ff;
}

}  // namespace wvs
