#pragma once
/// @file task_solver.hpp
/// Implementation detail of wvs::solve_weighted_task (task.cpp), not installed: the scratch it
/// keeps between calls. Users hold it only through wvs::TaskSolverWorkspace.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "wvs/task.hpp"

namespace wvs::detail {

/// Scratch space of the solver: all fixed-size, so nothing allocates.
struct TaskSolverScratch {
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;

  Matrix6d gram;  ///< G = A^T A
  Matrix6d M;     ///< the 6 x 6 matrix of Eq. (8) or (9) inverted with C fixed or with D
  Vector6d rhs;
  /// The real-time path (full_diagnostics off): P G P^T = L D L^T with diagonal pivoting, L unit
  /// lower (below the diagonal of `ldl`, columns 0 .. rank-1), D^-1 in `d_inverse`.
  Matrix6d ldl;
  Vector6d d_inverse;
  /// Row i of P G P^T is row pivots(i) of G.
  Eigen::Matrix<int, 6, 1> pivots = Eigen::Matrix<int, 6, 1>::LinSpaced(6, 0, 5);
  int rank = 0;  ///< number of pivots kept by the last factorization
  /// d_min / d_max of the last factorization: its smallest kept pivot over the largest diagonal
  /// entry of G (1 for G = 0). rho = sqrt of it bounds every kept singular value: sigma_k / sigma_1
  /// > rho / 64 (task.cpp's bound of Faddeev, Kublanovskaya and Faddeeva).
  double smallest_pivot_ratio = 1.0;
  /// rank < 6 only: K = L11^-T L21^T (rank x (6 - rank), top-left) and N = I + K K^T =
  /// L_N E L_N^T (L_N unit lower below the diagonal of `N_ldl`, E^-1 in `N_d_inverse`).
  Matrix6d K;
  Matrix6d N_ldl;
  Vector6d N_d_inverse;
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen;
  Eigen::PartialPivLU<Matrix6d> lu;

  // Eigen leaves the status of a decomposition that never ran uninitialized, and copying or
  // moving a workspace reads it (UBSan: invalid ComputationInfo): the constructor (task.cpp) runs
  // each once on the identity, so every member is defined; all are fixed-size, nothing allocates.
  // Out of line: inline, it made every file that includes a law instantiate both decompositions
  // (about 11 s of GCC's front end per file, of 15 s for image_based_law.hpp alone).
  TaskSolverScratch();
};

/// The real-time path's pivoted factorization of a symmetric positive semi-definite 6 x 6
/// G = A^T A (task.cpp), kept in `ws` for gram_solve: pivots whose ratio to the largest is
/// <= kRankThreshold / 4 dropped (certainly below the rank threshold), the rest kept. Returns the
/// rank kept (0 for G = 0) and sets ws.smallest_pivot_ratio; whether the kept pivots are certain
/// (every kept sigma_k > t sigma_1 if ws.smallest_pivot_ratio > (64 t)^2) is the caller's to
/// decide. Allocates nothing.
int gram_factorize(const TaskSolverScratch::Matrix6d& G, TaskSolverScratch& ws);

/// x = G^+ y, the minimum-norm solution over the pivots kept by the last gram_factorize
/// (G^-1 y at rank 6; 0 for G = 0).
void gram_solve(const TaskSolverScratch& ws, const TaskSolverScratch::Vector6d& y, TaskSolverScratch::Vector6d& x);

/// G^+ (6 x 6) from the same factorization (gram_factorize then the inverse: at rank 6 by fixed-size
/// triangular products, below by gram_solve on the unit vectors). Returns the rank kept (0 for
/// G = 0, G_plus then 0). Allocates nothing.
int gram_pseudo_inverse(const TaskSolverScratch::Matrix6d& G, TaskSolverScratch& ws, TaskSolverScratch::Matrix6d& G_plus);

/// The scratch inside a TaskSolverWorkspace, for the library's solvers (task.cpp, the laws, the
/// continuous inverse).
struct TaskSolverAccess {
  static TaskSolverScratch& scratch(TaskSolverWorkspace& ws) { return *ws.scratch_; }
  static const TaskSolverScratch& scratch(const TaskSolverWorkspace& ws) { return *ws.scratch_; }
};

/// solve_weighted_task_terms given G = A^T A (both triangles) and A^T b, formed by the caller (the
/// image-based law's kernel, image_point_kernel.hpp, from the structure of its rows); A and b are
/// still read, for the checks on non-finite entries and for C fixed, f and D.
void solve_weighted_task_terms_from_gram(const WeightedTaskInput& in, const Eigen::Matrix<double, 6, 6>& G,
                                         const Eigen::Matrix<double, 6, 1>& A_t_b, TaskSolverWorkspace& ws,
                                         TaskTerms& terms, LawDiagnostics& diag);

}  // namespace wvs::detail
