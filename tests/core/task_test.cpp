// Tests of wvs/task.hpp: the solve of Eq. (4)-(9) on stacked rows, and above all its real-time
// path (full_diagnostics off: a Cholesky factorization with diagonal pivoting and the
// minimum-norm solution), against an independent pseudo-inverse (Eigen's JacobiSVD of A).
#include "wvs/task.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(task_test)

namespace {

using wvs::MatrixX6d;
using wvs::Vector6d;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// A random k x 6 matrix U diag(sigma) V^T with orthonormal U (k x 6) and orthogonal V.
MatrixX6d matrix_with_singular_values(std::mt19937& rng, int k, const Vector6d& sigma) {
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd X = Eigen::MatrixXd::NullaryExpr(k, 6, [&] { return normal(rng); });
  const wvs::Matrix6d Y = wvs::Matrix6d::NullaryExpr([&] { return normal(rng); });
  const Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(X).householderQ() * Eigen::MatrixXd::Identity(k, 6);
  const wvs::Matrix6d V = Eigen::HouseholderQR<wvs::Matrix6d>(Y).householderQ();
  return U * sigma.asDiagonal() * V.transpose();
}

Eigen::VectorXd random_vector(std::mt19937& rng, int k) {
  std::normal_distribution<double> normal;
  return Eigen::VectorXd::NullaryExpr(k, [&] { return normal(rng); });
}

// The pseudo-inverse of A with the solver's threshold: singular values at or below 1e-6 of the
// largest are zero.
Eigen::JacobiSVD<Eigen::MatrixXd> pseudo_inverse(const MatrixX6d& A) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(A), Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-6);
  return svd;
}

double relative_difference(const Vector6d& a, const Vector6d& b) { return (a - b).norm() / b.norm(); }

struct Solution {
  Vector6d v, e;
  wvs::LawDiagnostics diag;
};

Solution solve(const MatrixX6d& A, const Eigen::VectorXd& b, const Eigen::VectorXd* f, const MatrixX6d* D,
               double lambda, bool full_diagnostics) {
  wvs::WeightedTaskInput in{A, b};
  if (f != nullptr) in.f.emplace(*f);
  if (D != nullptr) in.D.emplace(*D);
  in.lambda = lambda;
  in.full_diagnostics = full_diagnostics;
  wvs::TaskSolverWorkspace ws;
  Solution s;
  wvs::solve_weighted_task(in, ws, s.v, s.e, s.diag);
  return s;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_real_time_solve_is_the_pseudo_inverse_solution_at_ranks_1_3_5_and_6) {
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> kept(0.1, 1.0);
  const double lambda = 0.7;
  for (const int rank : {1, 3, 5, 6})
    for (const int k : {6, 13, 24})  // 13: an odd number of rows
      for (const double scale : {1e-3, 1.0, 1e3})
        for (const bool with_D : {false, true}) {
          Vector6d sigma = Vector6d::Zero();
          for (int i = 0; i < rank; ++i) sigma(i) = scale * kept(rng);
          const MatrixX6d A = matrix_with_singular_values(rng, k, sigma);
          const Eigen::VectorXd b = scale * random_vector(rng, k), f = scale * random_vector(rng, k);
          const MatrixX6d D = 0.1 * matrix_with_singular_values(rng, k, Vector6d::Constant(scale));
          const Solution lean = solve(A, b, &f, with_D ? &D : nullptr, lambda, false);
          const Solution full = solve(A, b, &f, with_D ? &D : nullptr, lambda, true);

          // Eq. (9) with C = A^+: e = A^+ b, v = A^+ (-lambda b + f); Eq. (8): (I + A^+ D) v = that v.
          const auto svd = pseudo_inverse(A);
          const Vector6d e_expected = svd.solve(b);
          Vector6d v_expected = svd.solve(-lambda * b + f);
          if (with_D) v_expected = (wvs::Matrix6d::Identity() + svd.solve(Eigen::MatrixXd(D))).lu().solve(v_expected);

          BOOST_TEST_CONTEXT("rank " << rank << ", k " << k << ", scale " << scale << ", D " << with_D
                                     << "\nv lean     = " << lean.v.transpose()
                                     << "\nv expected = " << v_expected.transpose()) {
            BOOST_TEST(svd.rank() == rank);
            BOOST_TEST(lean.diag.rank == rank);
            BOOST_TEST(full.diag.rank == rank);
            // Both wvs paths solve the normal equations: error about eps cond(A_kept)^2, with
            // cond <= 10 here (kept singular values in [0.1, 1] scale), i.e. 2e-14 per solve;
            // the rounding-level singular values that are dropped perturb it by as much.
            BOOST_TEST(relative_difference(lean.e, e_expected) <= 1e-11);
            BOOST_TEST(relative_difference(lean.v, v_expected) <= 1e-11);
            BOOST_TEST(relative_difference(full.v, v_expected) <= 1e-11);
            // The real-time path computed no singular values and says so.
            BOOST_TEST(std::isnan(lean.diag.smallest_singular_value));
            BOOST_TEST(std::isfinite(full.diag.smallest_singular_value));
            // The Eq. (8) branch ran exactly when D was given: it solves (I + A^+ D) v = ... and
            // reports that system's condition number (> 1: here I + A^+ D is not orthogonal);
            // without D, C A = I and the condition number is 1.
            BOOST_TEST((lean.diag.gain_condition_number > 1.0) == with_D);
            BOOST_TEST((full.diag.gain_condition_number > 1.0) == with_D);
          }
        }
}

BOOST_AUTO_TEST_CASE(near_the_threshold_the_real_time_path_decides_the_rank_as_the_singular_values_do) {
  // sigma_6 / sigma_1 swept across the threshold tau = 1e-6. The pivots decide only outside
  // (tau / 4, 64 tau) in pivot ratio, which bounds sigma_6 / sigma_1 to within a factor 52.5:
  // at 0.3 and 0.7 tau the eigendecomposition must decide (finite singular values reported); at
  // 1e-4 (> 64 tau) and 1e-9 (< tau / 210) the pivots must; in between, either.
  std::mt19937 rng(72);
  const double tau = 1e-6;
  for (const double ratio : {1e-4, 1e-5, 3 * tau, 1.5 * tau, 0.7 * tau, 0.3 * tau, 1e-7, 1e-9})
    for (int trial = 0; trial < 5; ++trial) {
      Vector6d sigma;
      sigma << 1.0, 0.8, 0.6, 0.4, 0.2, ratio;
      const MatrixX6d A = matrix_with_singular_values(rng, 12, 3.0 * sigma);
      const Eigen::VectorXd b = random_vector(rng, 12);
      const Solution lean = solve(A, b, nullptr, nullptr, 0.5, false);
      const Solution full = solve(A, b, nullptr, nullptr, 0.5, true);
      const auto svd = pseudo_inverse(A);
      const int rank = static_cast<int>(svd.rank());
      const Vector6d v_expected = -0.5 * svd.solve(b);
      // Normal equations: eps cond(A_kept)^2 (cond = 5 / ratio when sigma_6 is kept); a dropped
      // sigma_6 perturbs the kept solution by up to 459 (sigma_6 / sigma_5)^2 (459: the
      // Faddeev-Kublanovskaya-Faddeeva factor at order 6, squared).
      const double cond = rank == 6 ? 1.0 / ratio : 5.0;
      const double tolerance = 1e3 * kEps * cond * cond + (rank == 6 ? 0.0 : 459.0 * (ratio / 0.2) * (ratio / 0.2));
      BOOST_TEST_CONTEXT("sigma_6 / sigma_1 = " << ratio << ", trial " << trial << "\nv lean     = "
                                                << lean.v.transpose() << "\nv expected = " << v_expected.transpose()) {
        BOOST_TEST(rank == (ratio > tau ? 6 : 5));
        BOOST_TEST(lean.diag.rank == rank);
        BOOST_TEST(full.diag.rank == rank);
        BOOST_TEST(relative_difference(lean.v, v_expected) <= tolerance);
        if (ratio == 0.3 * tau || ratio == 0.7 * tau) BOOST_TEST(std::isfinite(lean.diag.smallest_singular_value));
        if (ratio == 1e-4 || ratio == 1e-9) BOOST_TEST(std::isnan(lean.diag.smallest_singular_value));
      }
    }
}

BOOST_AUTO_TEST_CASE(a_zero_interaction_matrix_is_degenerate_on_both_paths) {
  const MatrixX6d A = MatrixX6d::Zero(8, 6);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(8);
  BOOST_CHECK_THROW(solve(A, b, nullptr, nullptr, 0.5, false), wvs::DegenerateConfiguration);
  BOOST_CHECK_THROW(solve(A, b, nullptr, nullptr, 0.5, true), wvs::DegenerateConfiguration);
}

BOOST_AUTO_TEST_CASE(an_exactly_singular_C_W_L_hat_is_degenerate_with_reciprocal_condition_number_0_not_nan) {
  // C fixed at the reference and W L-hat now blind to one dof (a zero column): C W L-hat has an
  // exact zero pivot, on which Eigen's estimate of the reciprocal condition number is NaN. The
  // error names 0, and the diagnostic is infinite (it once read "reciprocal condition number nan").
  std::mt19937 rng(75);
  Vector6d sigma;
  sigma << 3.0, 2.0, 1.5, 1.0, 0.7, 0.5;
  const MatrixX6d A_star = matrix_with_singular_values(rng, 10, sigma);
  const wvs::Matrix6Xd C = pseudo_inverse(A_star).solve(Eigen::MatrixXd::Identity(10, 10));
  MatrixX6d A = A_star;
  A.col(4).setZero();
  const Eigen::VectorXd b = random_vector(rng, 10);
  for (const bool full : {false, true}) {
    wvs::WeightedTaskInput in{A, b};
    in.lambda = 0.5;
    in.C_fixed.emplace(C);
    in.full_diagnostics = full;
    wvs::TaskSolverWorkspace ws;
    Vector6d v, e;
    wvs::LawDiagnostics diag;
    BOOST_TEST_CONTEXT("full " << full) {
      BOOST_CHECK_EXCEPTION(wvs::solve_weighted_task(in, ws, v, e, diag), wvs::DegenerateConfiguration,
                            [](const wvs::DegenerateConfiguration& error) {
                              BOOST_TEST_MESSAGE(error.what());
                              return std::string(error.what()).find("(reciprocal condition number 0)") !=
                                     std::string::npos;
                            });
      BOOST_TEST(std::isinf(diag.gain_condition_number));
    }
  }
  // The negative control: A itself (C A = I) solves.
  wvs::WeightedTaskInput in{A_star, b};
  in.lambda = 0.5;
  in.C_fixed.emplace(C);
  wvs::TaskSolverWorkspace ws;
  Vector6d v, e;
  wvs::LawDiagnostics diag;
  BOOST_CHECK_NO_THROW(wvs::solve_weighted_task(in, ws, v, e, diag));
  BOOST_TEST(diag.gain_condition_number < 10.0);
}

BOOST_AUTO_TEST_CASE(a_non_finite_entry_is_reported_by_its_field_and_place_not_as_a_zero_matrix) {
  // A NaN in A makes G = A^T A NaN, which once read as "W L-hat is zero: no feature carries
  // weight" (a DegenerateConfiguration naming the wrong cause). Each input is checked on both
  // paths and with C fixed: InvalidInput naming the field, the row and the column.
  std::mt19937 rng(74);
  Vector6d sigma;
  sigma << 3.0, 2.0, 1.5, 1.0, 0.7, 0.5;
  const MatrixX6d A = matrix_with_singular_values(rng, 10, sigma);
  const Eigen::VectorXd b = random_vector(rng, 10), f = random_vector(rng, 10);
  const MatrixX6d D = 0.1 * matrix_with_singular_values(rng, 10, sigma);
  const wvs::Matrix6Xd C = pseudo_inverse(A).solve(Eigen::MatrixXd::Identity(10, 10));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {nan, inf})
    for (const char* field : {"A", "b", "f", "D"})
      for (const bool full : {false, true})
        for (const bool fixed : {false, true}) {
          MatrixX6d A_bad = A, D_bad = D;
          Eigen::VectorXd b_bad = b, f_bad = f;
          const std::string name = field;
          if (name == "A") A_bad(3, 2) = bad;
          if (name == "D") D_bad(3, 2) = bad;
          if (name == "b") b_bad(3) = bad;
          if (name == "f") f_bad(3) = bad;
          wvs::WeightedTaskInput in{A_bad, b_bad};
          in.lambda = 0.5;
          in.f.emplace(f_bad);
          in.D.emplace(D_bad);
          if (fixed) in.C_fixed.emplace(C);
          in.full_diagnostics = full;
          wvs::TaskSolverWorkspace ws;
          Vector6d v, e;
          wvs::LawDiagnostics diag;
          const std::string where = name == "A" || name == "D" ? "at row 3, column 2" : "at row 3, column 0";
          BOOST_TEST_CONTEXT(field << " = " << bad << ", full " << full << ", C fixed " << fixed) {
            BOOST_CHECK_EXCEPTION(wvs::solve_weighted_task(in, ws, v, e, diag), wvs::InvalidInput,
                                  [&](const wvs::InvalidInput& error) {
                                    BOOST_TEST_MESSAGE(error.what());
                                    return error.field() == name &&
                                           std::string(error.what()).find(where) != std::string::npos;
                                  });
          }
        }
  // The negative control: the same inputs, all finite, solve.
  wvs::WeightedTaskInput in{A, b};
  in.lambda = 0.5;
  in.f.emplace(f);
  in.D.emplace(D);
  wvs::TaskSolverWorkspace ws;
  Vector6d v, e;
  wvs::LawDiagnostics diag;
  BOOST_CHECK_NO_THROW(wvs::solve_weighted_task(in, ws, v, e, diag));
  BOOST_TEST(v.allFinite());
}

BOOST_AUTO_TEST_CASE(the_real_time_solve_is_invariant_to_the_order_of_the_columns) {
  // Pivoting reorders the columns internally; permuting A's columns must permute v alike.
  std::mt19937 rng(73);
  Vector6d sigma;
  sigma << 2.0, 1.0, 0.5, 0.0, 0.0, 0.0;  // rank 3: the minimum-norm branch
  const MatrixX6d A = matrix_with_singular_values(rng, 10, sigma);
  const Eigen::VectorXd b = random_vector(rng, 10);
  Eigen::PermutationMatrix<6> P;
  P.indices() << 4, 2, 5, 0, 3, 1;
  const MatrixX6d A_permuted = A * P;
  const Solution s = solve(A, b, nullptr, nullptr, 0.5, false);
  const Solution s_permuted = solve(A_permuted, b, nullptr, nullptr, 0.5, false);
  const Vector6d v_back = P * s_permuted.v;  // A P (P^T v) = A v
  BOOST_TEST_CONTEXT("v = " << s.v.transpose() << "\nP v' = " << v_back.transpose()) {
    BOOST_TEST(s.diag.rank == 3);
    BOOST_TEST(relative_difference(v_back, s.v) <= 1e-12);  // cond 4 of the kept part: eps cond^2 ~ 4e-15
  }
}

BOOST_AUTO_TEST_SUITE_END()  // task_test
