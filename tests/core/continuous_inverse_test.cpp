// Tests of wvs/continuous_inverse.hpp: Mansard, Remazeilles and Chaumette's continuous inverse.
#include "wvs/continuous_inverse.hpp"

#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <random>

#include "../support.hpp"
#include "wvs/errors.hpp"

namespace {

// A k x 6 Jacobian of `points` random 2-row blocks (each of rank 2): three points fix the six dof.
wvs::MatrixX6d random_jacobian(std::mt19937& rng, int points) {
  std::normal_distribution<double> g(0.0, 1.0);
  wvs::MatrixX6d J(2 * points, 6);
  for (int i = 0; i < J.rows(); ++i)
    for (int j = 0; j < 6; ++j) J(i, j) = g(rng);
  return J;
}

// (A)^+ by an SVD with the laws' rank criterion.
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& A) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(wvs::kRankThreshold);
  return svd.solve(Eigen::MatrixXd::Identity(A.rows(), A.rows()));
}

Eigen::MatrixXd row_weights(const Eigen::VectorXd& h) {
  Eigen::VectorXd rows(2 * h.size());
  for (int i = 0; i < h.size(); ++i) rows.segment<2>(2 * i).setConstant(h(i));
  return rows.asDiagonal();
}

Eigen::MatrixXd continuous_inverse(const wvs::MatrixX6d& J, const Eigen::VectorXd& h, int cap = 8) {
  wvs::ContinuousInverse inverse(static_cast<int>(h.size()), 2, cap, 0.0);  // Mansard's inverse exactly
  inverse.compute(J, h);
  wvs::Matrix6Xd M(6, J.rows());
  inverse.matrix(J, M);
  return M;
}

// The weighted pseudo-inverse of Eq. (9), (H J)^+ H.
Eigen::MatrixXd weighted_pseudo_inverse(const wvs::MatrixX6d& J, const Eigen::VectorXd& h) {
  const Eigen::MatrixXd H = row_weights(h);
  return pseudo_inverse(H * J) * H;
}

}  // namespace

BOOST_AUTO_TEST_CASE(binary_activations_give_the_pseudo_inverse_of_the_selected_rows) {
  std::mt19937 rng(1);
  const wvs::MatrixX6d J = random_jacobian(rng, 5);
  for (const Eigen::VectorXd& h : {Eigen::VectorXd((Eigen::VectorXd(5) << 1, 0, 1, 1, 0).finished()),
                                  Eigen::VectorXd((Eigen::VectorXd(5) << 0, 1, 0, 0, 1).finished()),  // rank 4
                                  Eigen::VectorXd((Eigen::VectorXd(5) << 0, 0, 0, 1, 0).finished())}) {
    // Entries O(1), condition ~10: 1e-12 is a few hundred eps.
    WVS_CHECK_MATRIX_CLOSE(continuous_inverse(J, h), pseudo_inverse(row_weights(h) * J), 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(all_activations_one_give_the_pseudo_inverse_of_J) {
  std::mt19937 rng(2);
  const wvs::MatrixX6d J = random_jacobian(rng, 6);
  WVS_CHECK_MATRIX_CLOSE(continuous_inverse(J, Eigen::VectorXd::Ones(6)), pseudo_inverse(J), 1e-12);  // as above
}

BOOST_AUTO_TEST_CASE(apply_is_the_matrix_times_the_vector) {
  std::mt19937 rng(3);
  const wvs::MatrixX6d J = random_jacobian(rng, 5);
  Eigen::VectorXd h(5);
  h << 0.3, 1.0, 0.0, 0.8, 0.55;
  const Eigen::VectorXd y = Eigen::VectorXd::Random(10);
  wvs::ContinuousInverse inverse(5, 2, 8, 0.0);
  const auto& summary = inverse.compute(J, h);
  BOOST_TEST(summary.transition_points == 3);
  BOOST_TEST(summary.terms == 8);
  BOOST_TEST(!summary.approximated());
  wvs::Vector6d x;
  inverse.apply(J, y, x);
  WVS_CHECK_MATRIX_CLOSE(x, continuous_inverse(J, h) * y, 1e-13);  // two summation orders of O(1) terms
}

BOOST_AUTO_TEST_CASE(the_continuous_inverse_is_continuous_across_a_rank_drop_where_the_weighted_pseudo_inverse_jumps) {
  // Three points fix the six dof; the third one fades out: H J drops from rank 6 to rank 4.
  std::mt19937 rng(4);
  const wvs::MatrixX6d J = random_jacobian(rng, 3);
  Eigen::VectorXd h_zero(3), h_small(3);
  h_zero << 0.9, 0.7, 0.0;
  for (const double eps : {1e-3, 1e-5, 1e-7}) {
    h_small << 0.9, 0.7, eps;
    const double continuous_gap = (continuous_inverse(J, h_small) - continuous_inverse(J, h_zero)).norm();
    const double pseudo_gap = (weighted_pseudo_inverse(J, h_small) - weighted_pseudo_inverse(J, h_zero)).norm();
    // Affine in each h_i: the gap is eps times the difference of two pseudo-inverses of norm ~10.
    BOOST_TEST(continuous_gap <= 100.0 * eps);
    // Negative control: with three points (H J)^+ H = J^-1 for every eps > 0 whose singular value
    // stays above kRankThreshold (eps = 1e-7 is dropped, as the rank criterion says), far from the
    // rank-4 answer.
    if (eps >= 1e-5) BOOST_TEST(pseudo_gap > 0.1);
  }
}

BOOST_AUTO_TEST_CASE(the_continuous_inverse_is_affine_in_each_activation) {
  // prod h_i (1 - h_j) is affine in each h_i: central and one-sided differences agree, and the
  // derivative along h_i is the difference of the inverses at h_i = 1 and h_i = 0.
  std::mt19937 rng(5);
  const wvs::MatrixX6d J = random_jacobian(rng, 4);
  Eigen::VectorXd h(4);
  h << 0.2, 0.6, 0.45, 0.9;
  const double step = 1e-3;
  for (int i = 0; i < 4; ++i) {
    Eigen::VectorXd up = h, down = h, one = h, zero = h;
    up(i) += step;
    down(i) -= step;
    one(i) = 1.0;
    zero(i) = 0.0;
    const Eigen::MatrixXd central = (continuous_inverse(J, up) - continuous_inverse(J, down)) / (2 * step);
    const Eigen::MatrixXd chord = continuous_inverse(J, one) - continuous_inverse(J, zero);
    WVS_CHECK_MATRIX_CLOSE(central, chord, 1e-9);  // rounding of O(10) entries divided by 2e-3
  }
}

BOOST_AUTO_TEST_CASE(beyond_the_cap_the_points_closest_to_zero_or_one_are_rounded_and_the_summary_says_so) {
  std::mt19937 rng(6);
  const wvs::MatrixX6d J = random_jacobian(rng, 5);
  Eigen::VectorXd h(5), rounded(5);
  h << 0.98, 0.5, 0.03, 0.6, 0.4;
  rounded << 1.0, 0.5, 0.0, 0.6, 0.4;  // cap 3: the two farthest from 1/2 are rounded
  wvs::ContinuousInverse inverse(5, 2, 3, 0.0);
  const auto& summary = inverse.compute(J, h);
  BOOST_TEST(summary.approximated());
  BOOST_TEST(summary.rounded_points == 2);
  BOOST_TEST(summary.terms == 8);
  wvs::Matrix6Xd M(6, 10);
  inverse.matrix(J, M);
  WVS_CHECK_MATRIX_CLOSE(M, continuous_inverse(J, rounded), 1e-13);  // the same sums
  // Negative control: the approximation is not the exact inverse.
  BOOST_TEST((M - continuous_inverse(J, h, 8)).norm() > 1e-3);
}

BOOST_AUTO_TEST_CASE(activations_outside_zero_one_and_bad_sizes_are_refused) {
  std::mt19937 rng(7);
  const wvs::MatrixX6d J = random_jacobian(rng, 3);
  wvs::ContinuousInverse inverse(3, 2, 8, 0.0);
  Eigen::VectorXd h = Eigen::VectorXd::Constant(3, 0.5);
  h(1) = 1.5;
  BOOST_CHECK_THROW(inverse.compute(J, h), wvs::InvalidInput);
  h(1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(inverse.compute(J, h), wvs::InvalidInput);
  BOOST_CHECK_THROW(inverse.compute(J, Eigen::VectorXd::Ones(4)), wvs::InvalidInput);
  BOOST_CHECK_THROW(wvs::ContinuousInverse(3, 2, 17, 0.0), wvs::InvalidInput);
  // A NaN on the rows of an inactive point is never read.
  wvs::MatrixX6d J_nan = J;
  J_nan.row(5).setConstant(std::numeric_limits<double>::quiet_NaN());
  h << 1.0, 0.5, 0.0;
  BOOST_CHECK_NO_THROW(inverse.compute(J_nan, h));
  h(2) = 0.1;
  BOOST_CHECK_THROW(inverse.compute(J_nan, h), wvs::InvalidInput);
}
