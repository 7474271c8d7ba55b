// solve_weighted_task allocates nothing on any of its paths, in particular the real-time one
// (pivoted Cholesky) at every rank, with feed-forward and Eq. (8)'s D: the core sources are
// compiled into this test with EIGEN_RUNTIME_NO_MALLOC, so any Eigen heap allocation throws.
#include <Eigen/QR>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "wvs/task.hpp"

BOOST_AUTO_TEST_SUITE(task_no_malloc_test)

namespace {

// Forbids Eigen heap allocations while alive; re-allows them even if the guarded code throws.
struct NoMallocGuard {
  NoMallocGuard() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocGuard() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocGuard(const NoMallocGuard&) = delete;
  NoMallocGuard& operator=(const NoMallocGuard&) = delete;
};

// k x 6 with singular values 1 (rank of them) and 0: U diag V^T with random orthonormal U, V.
wvs::MatrixX6d matrix_of_rank(std::mt19937& rng, int k, int rank) {
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd X = Eigen::MatrixXd::NullaryExpr(k, 6, [&] { return normal(rng); });
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(X).householderQ() * Eigen::MatrixXd::Identity(k, 6);
  wvs::Vector6d sigma = wvs::Vector6d::Zero();
  sigma.head(rank).setOnes();
  return Q * sigma.asDiagonal() *
         Eigen::HouseholderQR<wvs::Matrix6d>(wvs::Matrix6d::NullaryExpr([&] { return normal(rng); })).householderQ();
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_solver_allocates_nothing_at_any_rank_on_either_path) {
  std::mt19937 rng(5);
  int solves = 0;
  for (const int rank : {1, 3, 5, 6})
    for (const int k : {8, 13})
      for (const bool full : {false, true})
        for (const bool extras : {false, true}) {
          const wvs::MatrixX6d A = matrix_of_rank(rng, k, rank);
          const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(k, -1.0, 1.0);
          const Eigen::VectorXd f = Eigen::VectorXd::Constant(k, 0.1);
          const wvs::MatrixX6d D = 0.01 * matrix_of_rank(rng, k, 6);
          wvs::WeightedTaskInput in{A, b};
          in.lambda = 0.5;
          if (extras) {
            in.f.emplace(f);
            in.D.emplace(D);
          }
          in.full_diagnostics = full;
          wvs::TaskSolverWorkspace ws;
          wvs::Vector6d v, e;
          wvs::LawDiagnostics diag;
          {
            const NoMallocGuard guard;
            wvs::solve_weighted_task(in, ws, v, e, diag);
          }
          BOOST_TEST_CONTEXT("rank " << rank << " k " << k << " full " << full << " extras " << extras) {
            BOOST_TEST(diag.rank == rank);
            // The path asked for is the one taken: the real-time one computes no singular values.
            BOOST_TEST(std::isnan(diag.smallest_singular_value) == !full);
            BOOST_TEST(v.allFinite());
          }
          ++solves;
        }
  BOOST_TEST(solves == 32);
}

BOOST_AUTO_TEST_SUITE_END()  // task_no_malloc_test
