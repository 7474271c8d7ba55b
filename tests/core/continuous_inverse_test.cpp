// Tests of wvs/continuous_inverse.hpp: Mansard, Remazeilles and Chaumette's continuous inverse.
#include "wvs/continuous_inverse.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <boost/test/unit_test.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../support.hpp"
#include "continuous_inverse_reference.hpp"
#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(continuous_inverse_test)

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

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

Eigen::MatrixXd continuous_inverse(const wvs::MatrixX6d& J, const Eigen::VectorXd& h, int cap = 8, double damping = 0.0) {
  wvs::ContinuousInverse inverse(static_cast<int>(h.size()), 2, cap, damping, true);
  inverse.compute(J, h);
  wvs::Matrix6Xd M(6, J.rows());
  inverse.matrix(J, M);
  return M;
}

// The implementation before issue 24 (one eigendecomposition per subset), undamped.
Eigen::MatrixXd reference_inverse(const wvs::MatrixX6d& J, const Eigen::VectorXd& h, int cap = 8) {
  wvs::reference::EigenContinuousInverse inverse(static_cast<int>(h.size()), 2, cap, 0.0);
  inverse.compute(J, h);
  wvs::Matrix6Xd M(6, J.rows());
  inverse.matrix(J, M);
  return M;
}

// Random activations: about a quarter 0, a quarter 1, the rest in (0, 1).
Eigen::VectorXd random_activations(std::mt19937& rng, int points) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd h(points);
  for (int i = 0; i < points; ++i) {
    const double draw = u(rng);
    h(i) = draw < 0.25 ? 0.0 : draw < 0.5 ? 1.0 : u(rng);
  }
  return h;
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
  wvs::ContinuousInverse inverse(5, 2, 12, 0.0, true);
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
  wvs::ContinuousInverse inverse(5, 2, 3, 0.0, true);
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
  wvs::ContinuousInverse inverse(3, 2, 12, 0.0, true);
  Eigen::VectorXd h = Eigen::VectorXd::Constant(3, 0.5);
  h(1) = 1.5;
  BOOST_CHECK_THROW(inverse.compute(J, h), wvs::InvalidInput);
  h(1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(inverse.compute(J, h), wvs::InvalidInput);
  BOOST_CHECK_THROW(inverse.compute(J, Eigen::VectorXd::Ones(4)), wvs::InvalidInput);
  BOOST_CHECK_THROW(wvs::ContinuousInverse(3, 2, 17, 0.0, true), wvs::InvalidInput);
  // A NaN on the rows of an inactive point is never read.
  wvs::MatrixX6d J_nan = J;
  J_nan.row(5).setConstant(std::numeric_limits<double>::quiet_NaN());
  h << 1.0, 0.5, 0.0;
  BOOST_CHECK_NO_THROW(inverse.compute(J_nan, h));
  h(2) = 0.1;
  BOOST_CHECK_THROW(inverse.compute(J_nan, h), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(bad_rows_of_a_point_carrying_weight_name_the_point_whatever_its_activation) {
  // The points at h = 1 exactly are summed by one sweep over their rows and checked only where the
  // sum fails; the others point by point: the same error either way, naming the point.
  std::mt19937 rng(8);
  for (const int r : {2, 3}) {
    wvs::MatrixX6d J(4 * r, 6);
    for (int i = 0; i < J.rows(); ++i)
      for (int j = 0; j < 6; ++j) J(i, j) = std::normal_distribution<double>(0.0, 1.0)(rng);
    wvs::ContinuousInverse inverse(4, r, 12, 0.0, false);
    for (const double h_bad : {1.0, 1.0 - 1e-12, 0.5})
      for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 1e200}) {
        wvs::MatrixX6d J_bad = J;
        J_bad(2 * r + r - 1, 4) = bad;  // the last row of point 2
        Eigen::VectorXd h = Eigen::VectorXd::Ones(4);
        h(2) = h_bad;
        BOOST_TEST_CONTEXT(r << " rows a point, h = " << h_bad << ", entry " << bad) {
          try {
            inverse.compute(J_bad, h);
            BOOST_ERROR("no throw");
          } catch (const wvs::InvalidInput& e) {
            const std::string what = e.what();
            BOOST_TEST(what.find("in the rows of point 2") != std::string::npos, what);
            BOOST_TEST(what.find(bad == 1e200 ? "an overflow" : "a NaN or an infinity") != std::string::npos, what);
          }
          J_bad(2 * r + r - 1, 4) = J(2 * r + r - 1, 4);
          BOOST_CHECK_NO_THROW(inverse.compute(J_bad, h));
        }
      }
  }
}

namespace {

// Over the subsets P the sum holds (every active point, any of the points in transition), the
// smallest ratio sigma_min / sigma_max of the singular values the laws keep, by SVD.
double worst_subset_ratio(const wvs::MatrixX6d& J, const Eigen::VectorXd& h) {
  std::vector<int> active, transition;
  for (int i = 0; i < h.size(); ++i) {
    if (h(i) >= 1.0) active.push_back(i);
    else if (h(i) > 0.0) transition.push_back(i);
  }
  double worst = 1.0;
  for (unsigned subset = 0; subset < (1u << transition.size()); ++subset) {
    std::vector<int> points = active;
    for (std::size_t t = 0; t < transition.size(); ++t)
      if (subset & (1u << t)) points.push_back(transition[t]);
    if (points.empty()) continue;
    Eigen::MatrixXd J_P(2 * points.size(), 6);
    for (std::size_t k = 0; k < points.size(); ++k) J_P.middleRows<2>(2 * k) = J.middleRows<2>(2 * points[k]);
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(J_P).singularValues();
    for (Eigen::Index i = 0; i < sigma.size(); ++i)
      if (sigma(i) > wvs::kRankThreshold * sigma(0)) worst = std::min(worst, sigma(i) / sigma(0));
  }
  return worst;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_tree_sum_equals_the_sum_of_one_eigendecomposition_per_subset) {
  // Undamped, against the implementation it replaced, on random scenes: 3 to 8 points, a quarter
  // of them at 0, a quarter at 1; the subsets of one or two points have rank 2 or 4, and one scene
  // in three has two points with proportional rows, so that the sum holds rank drops of the
  // larger subsets too (a repeated point adds nothing to the rank of a subset holding both).
  std::mt19937 rng(8);
  int transitions = 0, compared_to_1e9 = 0;
  for (int scene = 0; scene < 60; ++scene) {
    const int n = 3 + scene % 6;
    wvs::MatrixX6d J = random_jacobian(rng, n);
    if (scene % 3 == 0) J.middleRows<2>(0) = 2.0 * J.middleRows<2>(2);
    const Eigen::VectorXd h = random_activations(rng, n);
    if (!(h.array() > 0.0).any()) continue;
    wvs::ContinuousInverse inverse(n, 2, 12, 0.0, true);
    transitions += inverse.compute(J, h).transition_points;
    BOOST_TEST(inverse.summary().damped_terms == 0);
    wvs::Matrix6Xd M(6, 2 * n);
    inverse.matrix(J, M);
    const Eigen::MatrixXd expected = reference_inverse(J, h, 12);
    // Both factor each G_P, of condition number 1 / ratio^2, to about eps / ratio^2 relative: to
    // 1e-9 wherever every subset has ratio > 1e-3 (G_P to 1e-10), and 64 eps / ratio^2 of the
    // largest entry elsewhere (Gaussian blocks: a few subsets of condition ~1e4 to 1e5).
    const double ratio = worst_subset_ratio(J, h);
    const double scale = 1.0 + expected.cwiseAbs().maxCoeff();
    if (ratio > 1e-3) {
      ++compared_to_1e9;
      WVS_CHECK_MATRIX_CLOSE(M, expected, 1e-9 * scale);
    } else {
      WVS_CHECK_MATRIX_CLOSE(M, expected, 64.0 * kEps / (ratio * ratio) * scale);
    }
  }
  BOOST_TEST(transitions > 50);        // the sums did branch
  BOOST_TEST(compared_to_1e9 > 30);    // most scenes are compared to 1e-9
}

BOOST_AUTO_TEST_CASE(with_every_subset_well_conditioned_the_damping_changes_nothing) {
  // Selective damping at c = 1e-3 and at the default 1e-2: a scene whose subsets all keep singular
  // values above 1.5 c sigma_max is inverted exactly, Mansard's inverse to 1e-9, whichever of the
  // certificates (pivots, Frobenius, shifted Cholesky: continuous_inverse.cpp) or the
  // eigendecomposition decides; one with a subset below c is damped (the damping is not idle, and no
  // certificate passes a subset it should damp).
  for (const double c : {1e-3, 1e-2}) {
    BOOST_TEST_CONTEXT("c = " << c) {
      std::mt19937 rng(9);
      int exact = 0, damped = 0;
      for (int scene = 0; scene < 40; ++scene) {
        const int n = 4 + scene % 5;
        const wvs::MatrixX6d J = random_jacobian(rng, n);
        const Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(n, 0.1, 0.9);
        const double ratio = worst_subset_ratio(J, h);
        wvs::ContinuousInverse inverse(n, 2, 12, c, true);
        const int damped_terms = inverse.compute(J, h).damped_terms;
        wvs::Matrix6Xd M(6, 2 * n);
        inverse.matrix(J, M);
        if (ratio > 1.5 * c) {
          ++exact;
          BOOST_TEST(damped_terms == 0);
          const Eigen::MatrixXd expected = reference_inverse(J, h, 12);
          WVS_CHECK_MATRIX_CLOSE(M, expected, 1e-9 * (1.0 + expected.cwiseAbs().maxCoeff()));  // as above
        } else if (ratio < c) {
          ++damped;
          BOOST_TEST(damped_terms > 0);
        }
      }
      BOOST_TEST_MESSAGE("c = " << c << ": " << exact << " scenes exact, " << damped << " damped of 40");
      BOOST_TEST(exact > 5);  // Gaussian blocks: subsets of three points are often worse than 1.5e-2
      BOOST_TEST(damped > 0);
    }
  }
}

namespace {

// Three points fix the six dof. Point 2's first row moves along r(s) = r_0 + s d, r_0 in the span
// of the other five rows and d not: the subset of all three is singular at s = 0, and near it
// sigma_min of J ~ |s| |d_perp|.
struct PassingNearSingular {
  wvs::MatrixX6d J_base;
  Eigen::Matrix<double, 1, 6> r0, d;
  explicit PassingNearSingular(std::mt19937& rng) : J_base(random_jacobian(rng, 3)) {
    std::normal_distribution<double> g(0.0, 1.0);
    r0.setZero();
    for (int row = 0; row < 6; ++row)
      if (row != 4) r0 += g(rng) * J_base.row(row);
    d = J_base.row(4);  // independent of the five others (J_base is of rank 6)
  }
  wvs::MatrixX6d J(double s) const {
    wvs::MatrixX6d J_s = J_base;
    J_s.row(4) = r0 + s * d;
    return J_s;
  }
};

}  // namespace

BOOST_AUTO_TEST_CASE(a_subset_passing_near_a_singular_configuration_stays_bounded_with_damping) {
  std::mt19937 rng(10);
  const PassingNearSingular scene(rng);
  Eigen::VectorXd h(3);
  h << 0.9, 0.8, 0.7;
  const double c = 1e-2;
  double damped_peak = 0.0, undamped_peak = 0.0, smallest_point_sigma_max = 1e300;
  int damped_subsets = 0;
  for (int k = -200; k <= 200; ++k) {
    // Closest to singular at 1e-5: sigma_min ~ 1e-5 |d|, above the rank threshold (1e-6 sigma_max),
    // so the undamped inverse keeps it.
    const double s = 1e-4 * k + 1e-5;
    const wvs::MatrixX6d J = scene.J(s);
    wvs::ContinuousInverse damped(3, 2, 12, c, true);
    damped_subsets += damped.compute(J, h).damped_terms;
    wvs::Matrix6Xd M(6, 6);
    damped.matrix(J, M);
    damped_peak = std::max(damped_peak, M.norm());
    undamped_peak = std::max(undamped_peak, continuous_inverse(J, h, 12).norm());
    for (int i = 0; i < 3; ++i)
      smallest_point_sigma_max = std::min(
          smallest_point_sigma_max, Eigen::JacobiSVD<Eigen::MatrixXd>(J.middleRows<2>(2 * i)).singularValues()(0));
  }
  BOOST_TEST_MESSAGE("damped peak " << damped_peak << ", undamped peak " << undamped_peak);
  BOOST_TEST(damped_subsets > 0);
  // Damped or not, every gain of a subset's pseudo-inverse is at most 1 / (c sigma_max(H_P J)),
  // and sigma_max(H_P J) is at least that of any one of its points: ||(H_P J)^+||_F <= sqrt(6) /
  // (c min_i sigma_max(J_i)), and the weights of the subsets sum to 1.
  BOOST_TEST(damped_peak <= std::sqrt(6.0) / (c * smallest_point_sigma_max));
  // Negative control: undamped, the full subset (weight 0.504) gives 0.504 / sigma_min.
  BOOST_TEST(undamped_peak > 10.0 * damped_peak);
}

BOOST_AUTO_TEST_CASE(the_damped_inverse_is_continuous_in_the_configuration_across_the_damping_threshold) {
  // The damping switches on when sigma_min of the full subset crosses c sigma_max: J^(+H) is
  // continuous there (sigma / (c sigma_max)^2 = 1 / sigma at the threshold). Steps of 1e-6 in s
  // along the path above: successive inverses differ by O(1e-6 / (c sigma_max)^2 |d|), nowhere
  // by a jump.
  std::mt19937 rng(10);
  const PassingNearSingular scene(rng);
  Eigen::VectorXd h(3);
  h << 0.9, 0.8, 0.7;
  const double c = 1e-2;
  wvs::ContinuousInverse damped(3, 2, 12, c, true);
  wvs::Matrix6Xd previous(6, 6), M(6, 6);
  double largest_step = 0.0;
  bool was_damped = false, switched = false;
  for (int k = 0; k <= 4000; ++k) {
    const double s = 4e-2 - 1e-5 * k;
    const bool is_damped = damped.compute(scene.J(s), h).damped_terms > 0;
    damped.matrix(scene.J(s), M);
    if (k > 0) {
      largest_step = std::max(largest_step, (M - previous).norm());
      switched = switched || is_damped != was_damped;
    }
    previous = M;
    was_damped = is_damped;
  }
  BOOST_TEST(switched);
  // 1e-5 times the largest derivative of the gain, 1 / (c sigma_max)^2 ~ 1e4 times |d| ~ 3, for
  // a few subsets: ~1; a jump at the threshold would be of the size of the inverse, ~1e2.
  BOOST_TEST(largest_step < 3.0);
}

BOOST_AUTO_TEST_CASE(the_damped_inverse_stays_affine_in_each_activation) {
  // Each subset's damping depends on that subset alone: still affine in each h_i, on a path that
  // damps (the scene above near its singular configuration).
  std::mt19937 rng(10);
  const PassingNearSingular scene(rng);
  const wvs::MatrixX6d J = scene.J(1e-3);
  Eigen::VectorXd h(3);
  h << 0.9, 0.8, 0.7;
  const double step = 1e-3;
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd up = h, down = h, one = h, zero = h;
    up(i) += step;
    down(i) -= step;
    one(i) = 1.0;
    zero(i) = 0.0;
    const Eigen::MatrixXd central =
        (continuous_inverse(J, up, 12, 1e-2) - continuous_inverse(J, down, 12, 1e-2)) / (2 * step);
    const Eigen::MatrixXd chord = continuous_inverse(J, one, 12, 1e-2) - continuous_inverse(J, zero, 12, 1e-2);
    WVS_CHECK_MATRIX_CLOSE(central, chord, 1e-7);  // rounding of O(1e2) entries divided by 2e-3
  }
}

BOOST_AUTO_TEST_CASE(activations_within_epsilon_of_zero_or_one_count_as_zero_or_one) {
  std::mt19937 rng(11);
  const wvs::MatrixX6d J = random_jacobian(rng, 5);
  Eigen::VectorXd h(5), rounded(5);
  const double eps = wvs::ContinuousInverse::kActivationEpsilon;
  h << 1.0 - 0.5 * eps, 0.5, 0.5 * eps, 0.3, 1.0 - 4.0 * eps;
  rounded << 1.0, 0.5, 0.0, 0.3, 1.0 - 4.0 * eps;
  wvs::ContinuousInverse inverse(5, 2, 12, 0.0, true);
  BOOST_TEST(inverse.compute(J, h).transition_points == 3);
  BOOST_TEST(!inverse.summary().approximated());
  wvs::Matrix6Xd M(6, 10);
  inverse.matrix(J, M);
  // The same subsets; two factorizations of subsets of condition up to ~1e4 (Gaussian blocks).
  WVS_CHECK_MATRIX_CLOSE(M, reference_inverse(J, rounded), 1e-9);
  // What the rounding costs: 0.5 eps times the difference of two sums of norm ~10.
  BOOST_TEST((M - reference_inverse(J, h)).norm() < 1e-8);
}

BOOST_AUTO_TEST_CASE(lean_diagnostics_change_the_summary_not_the_inverse) {
  // Off (the laws' default), the rank is the certified pivots' and the singular values are not
  // computed; the inverse is the same, bit for bit (the diagnostics do not enter the sum). The
  // scenes hold binary ones (k = 0, solved directly), rank-deficient ones and proportional rows.
  std::mt19937 rng(12);
  int binary = 0, lean_certified = 0;
  for (int scene = 0; scene < 40; ++scene) {
    const int n = 2 + scene % 6;
    wvs::MatrixX6d J = random_jacobian(rng, n);
    if (scene % 4 == 0 && n >= 2) J.middleRows<2>(0) = 3.0 * J.middleRows<2>(2 % n);
    Eigen::VectorXd h = random_activations(rng, n);
    if (scene % 3 == 0) h = (h.array() > 0.5).cast<double>();
    if (!(h.array() > 0.0).any()) h(0) = 1.0;
    wvs::ContinuousInverse full(n, 2, 12, 1e-3, true), lean(n, 2, 12, 1e-3, false);
    const wvs::ContinuousInverseSummary& f = full.compute(J, h);
    const wvs::ContinuousInverseSummary& l = lean.compute(J, h);
    BOOST_TEST(l.rank == f.rank);
    BOOST_TEST(l.terms == f.terms);
    BOOST_TEST(l.damped_terms == f.damped_terms);
    BOOST_TEST(std::isfinite(f.smallest_singular_value));
    if (std::isnan(l.smallest_singular_value)) ++lean_certified;
    if (l.transition_points == 0) ++binary;
    wvs::Matrix6Xd M_full(6, 2 * n), M_lean(6, 2 * n);
    full.matrix(J, M_full);
    lean.matrix(J, M_lean);
    BOOST_TEST((M_full.array() == M_lean.array()).all());
    const Eigen::VectorXd y = Eigen::VectorXd::Random(2 * n);
    wvs::Vector6d x_full, x_lean;
    full.apply(J, y, x_full);
    lean.apply(J, y, x_lean);
    BOOST_TEST((x_full.array() == x_lean.array()).all());
  }
  BOOST_TEST(binary > 5);
  BOOST_TEST(lean_certified > 20);  // most scenes: the pivots certify, the eigendecomposition is skipped
}

BOOST_AUTO_TEST_CASE(without_a_point_in_transition_a_near_singular_set_is_damped_not_solved_directly) {
  // k = 0 is solved as the pseudo-inverse law only where the pivots certify every kept singular
  // value above the damping threshold; here two points hold nearly proportional rows and a third
  // is absent: the fifth singular value ~1e-5 sigma_max < c, so the one term is damped, and bounded.
  std::mt19937 rng(13);
  wvs::MatrixX6d J = random_jacobian(rng, 3);
  J.middleRows<2>(2) = J.middleRows<2>(0);
  J.row(2) += 1e-4 * random_jacobian(rng, 1).row(0);  // rank 5, sigma_5 / sigma_1 ~ 1e-5
  Eigen::VectorXd h(3);
  h << 1.0, 1.0, 1.0;
  wvs::ContinuousInverse damped(3, 2, 12, 1e-3, false), undamped(3, 2, 12, 0.0, false);
  BOOST_TEST(damped.compute(J, h).terms == 1);
  BOOST_TEST(damped.summary().damped_terms == 1);
  BOOST_TEST(undamped.compute(J, h).damped_terms == 0);
  wvs::Matrix6Xd M_damped(6, 6), M_undamped(6, 6);
  damped.matrix(J, M_damped);
  undamped.matrix(J, M_undamped);
  // Damped: gains at most 1 / (c sigma_max); undamped: 1 / sigma_min, about 100 times more.
  const double sigma_max = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues()(0);
  BOOST_TEST(M_damped.norm() <= 6.0 / (1e-3 * sigma_max));  // 6 singular directions at most
  BOOST_TEST(M_undamped.norm() > 10.0 * M_damped.norm());
  WVS_CHECK_MATRIX_CLOSE(M_undamped, pseudo_inverse(J), 1e-6 * M_undamped.norm());  // cond ~1e5: eps cond^2 relative
}

BOOST_AUTO_TEST_SUITE_END()  // continuous_inverse_test
