// Tests of core/include/wvs/invariant_space.hpp: the weighted projective space of Section IV.
#include "wvs/invariant_space.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "invariant_test_scene.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"
#include "wvs/weight.hpp"

namespace wvs {
BOOST_AUTO_TEST_SUITE(invariant_space_test)
namespace {

using test::normalized_points;
using test::random_intrinsics;
using test::random_object;
using test::random_pose;

Eigen::Matrix2Xd to_pixels(const Intrinsics& K, const Eigen::Matrix2Xd& m) {
  Eigen::Matrix2Xd p(2, m.cols());
  for (Eigen::Index i = 0; i < m.cols(); ++i) p.col(i) = K.pixel(m.col(i));
  return p;
}

Eigen::VectorXd random_weights(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> weight(0.05, 1.0);
  Eigen::VectorXd gamma_uv(n);
  for (int i = 0; i < n; ++i) gamma_uv(i) = weight(rng);
  Eigen::VectorXd gamma(n);
  redistribute_weights(gamma_uv, gamma);  // Eq. (10)
  return gamma;
}

// All q_i of the points (3n), through the upper-triangular factor.
Eigen::VectorXd stacked_q(const Eigen::Matrix2Xd& points, const Eigen::VectorXd& gamma) {
  const InvariantSpace space = make_invariant_space(points, gamma);
  Eigen::Matrix3Xd q(3, points.cols());
  invariant_points(space, points, gamma, q);
  return q.reshaped();
}

// The same with Eigen's (lower-triangular) Cholesky factor: what Eq. (14) read literally gives.
Eigen::VectorXd stacked_q_lower_factor(const Eigen::Matrix2Xd& points, const Eigen::VectorXd& gamma) {
  const InvariantSpace space = make_invariant_space(points, gamma);
  const Eigen::Matrix3d L = space.S.llt().matrixL();
  Eigen::Matrix3Xd q(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    q.col(i) = L.triangularView<Eigen::Lower>().solve(Eigen::Vector3d(points(0, i), points(1, i), 1.0));
  return q.reshaped();
}

Eigen::VectorXd q_of_pose(const Pose& cMo, const Eigen::Matrix3Xd& o_P, const Eigen::VectorXd& gamma) {
  return stacked_q(normalized_points(cMo, o_P), gamma);
}

// L_q at cMo with the given fixed weights, through invariant_interaction_matrix.
MatrixX6d analytic_L_q(const Pose& cMo, const Eigen::Matrix3Xd& o_P, const Eigen::VectorXd& gamma) {
  const Eigen::Matrix2Xd m = normalized_points(cMo, o_P);
  const InvariantSpace space = make_invariant_space(m, gamma);
  Eigen::Matrix3Xd q(3, m.cols());
  invariant_points(space, m, gamma, q);
  MatrixX6d L_q(3 * m.cols(), 6);
  invariant_interaction_matrix(space.T_inverse, m, q, test::depths(cMo, o_P), gamma, L_q);
  return L_q;
}

// Central differences of q(cMo) along each component of the camera twist, step cbrt(eps).
MatrixX6d numeric_L_q(const Pose& cMo, const Eigen::Matrix3Xd& o_P, const Eigen::VectorXd& gamma) {
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());
  MatrixX6d L(3 * o_P.cols(), 6);
  for (int k = 0; k < 6; ++k) {
    const Vector6d v = Vector6d::Unit(k);
    L.col(k) = (q_of_pose(integrate_camera_twist(cMo, v, h), o_P, gamma) -
                q_of_pose(integrate_camera_twist(cMo, v, -h), o_P, gamma)) /
               (2.0 * h);
  }
  return L;
}

double max_abs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

BOOST_AUTO_TEST_CASE(upper_triangular_factor_is_upper_with_a_positive_diagonal_and_reproduces_S) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i) A(i) = normal(rng);
    const Eigen::Matrix3d S = A * A.transpose() + 0.1 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d T = upper_triangular_factor(S);
    BOOST_TEST_CONTEXT("S =\n" << S << "\nT =\n" << T) {
      BOOST_TEST(T(1, 0) == 0.0);
      BOOST_TEST(T(2, 0) == 0.0);
      BOOST_TEST(T(2, 1) == 0.0);
      BOOST_TEST((T.diagonal().array() > 0.0).all());
      // 1e-12: a few roundings on entries of size |S| ~ 10, relative.
      BOOST_TEST(max_abs(T * T.transpose() - S) <= 1e-12 * max_abs(S));
      // The reversal-permutation construction J (J S J = L L^T, T = J L J) gives the same factor.
      const Eigen::Matrix3d J = Eigen::Matrix3d::Identity().rowwise().reverse();
      const Eigen::Matrix3d L = (J * S * J).llt().matrixL();
      BOOST_TEST(max_abs(J * L * J - T) <= 1e-12 * max_abs(T));
      BOOST_TEST(max_abs(upper_triangular_inverse(T) * T - Eigen::Matrix3d::Identity()) <= 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(upper_triangular_factor_rejects_matrices_that_are_not_positive_definite) {
  Eigen::Matrix3d singular = Eigen::Vector3d(1.0, 2.0, 1.0) * Eigen::Vector3d(1.0, 2.0, 1.0).transpose();
  BOOST_CHECK_THROW(upper_triangular_factor(singular), DegenerateConfiguration);
  const Eigen::Matrix3d indefinite = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  BOOST_CHECK_THROW(upper_triangular_factor(indefinite), DegenerateConfiguration);
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(upper_triangular_factor(nan), DegenerateConfiguration);
}

BOOST_AUTO_TEST_CASE(q_from_pixels_through_T_p_equals_q_from_normalized_points_for_any_upper_triangular_K) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 4 + trial % 6;
    const Eigen::Matrix2Xd m = normalized_points(random_pose(rng), random_object(rng, n));
    const Intrinsics K = random_intrinsics(rng);
    const Eigen::Matrix2Xd p = to_pixels(K, m);
    for (const bool weighted : {false, true}) {
      const Eigen::VectorXd gamma = weighted ? random_weights(rng, n) : Eigen::VectorXd::Ones(n);
      const Eigen::VectorXd q_m = stacked_q(m, gamma);
      const Eigen::VectorXd q_p = stacked_q(p, gamma);
      // Eq. (15): T_p = K T_m.
      const InvariantSpace space_m = make_invariant_space(m, gamma);
      const InvariantSpace space_p = make_invariant_space(p, gamma);
      BOOST_TEST_CONTEXT("trial " << trial << " weighted " << weighted << "\nq(m) = " << q_m.transpose()
                                  << "\nq(p) = " << q_p.transpose()) {
        // 1e-9: S_p in raw pixels has a condition number ~1e6-1e8, q loses ~eps sqrt(cond) to it.
        BOOST_TEST(max_abs(q_m - q_p) <= 1e-9);
        BOOST_TEST(max_abs(K.K() * space_m.T - space_p.T) <= 1e-9 * max_abs(space_p.T));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(a_lower_triangular_factor_makes_q_depend_on_K) {
  std::mt19937 rng(3);
  const Eigen::Matrix2Xd m = normalized_points(random_pose(rng), random_object(rng, 6));
  const Intrinsics K = random_intrinsics(rng);
  const Eigen::Matrix2Xd p = to_pixels(K, m);
  const Eigen::VectorXd gamma = random_weights(rng, 6);
  const Eigen::VectorXd q_m = stacked_q_lower_factor(m, gamma);
  const Eigen::VectorXd q_p = stacked_q_lower_factor(p, gamma);
  BOOST_TEST_CONTEXT("lower factor: q(m) = " << q_m.transpose() << "\nq(p) = " << q_p.transpose()) {
    // The lower factor gives q = Q^T L_m^-1 m with a rotation Q that depends on K: O(1) apart.
    BOOST_TEST(max_abs(q_m - q_p) > 1e-2);
  }
  // ... while the upper factor on the same data agrees (1e-9 as above).
  BOOST_TEST(max_abs(stacked_q(m, gamma) - stacked_q(p, gamma)) <= 1e-9);
}

BOOST_AUTO_TEST_CASE(weighted_invariant_points_are_whitened_and_their_third_coordinate_is_one) {
  std::mt19937 rng(4);
  const Eigen::Matrix2Xd m = normalized_points(random_pose(rng), random_object(rng, 7));
  const Eigen::VectorXd gamma = random_weights(rng, 7);
  const InvariantSpace space = make_invariant_space(m, gamma);
  Eigen::Matrix3Xd q(3, 7);
  invariant_points(space, m, gamma, q);
  // sum gamma_i^2 q_i q_i^T / n = T^-1 S T^-T = I; 1e-12: a few roundings on O(1) entries.
  const Eigen::Matrix3d whitened = q * gamma.cwiseAbs2().asDiagonal() * q.transpose() / 7.0;
  BOOST_TEST_CONTEXT("sum gamma^2 q q^T / n =\n" << whitened) {
    BOOST_TEST(max_abs(whitened - Eigen::Matrix3d::Identity()) <= 1e-12);
    BOOST_TEST(max_abs(q.row(2).array() - 1.0) <= 1e-14);  // T(2,2) = sqrt(S22) = 1 exactly up to rounding
  }
}

BOOST_AUTO_TEST_CASE(image_normalization_leaves_q_unchanged) {
  std::mt19937 rng(5);
  const Eigen::Matrix2Xd m = normalized_points(random_pose(rng), random_object(rng, 6));
  const Eigen::Matrix2Xd p = to_pixels(random_intrinsics(rng), m);
  const Eigen::VectorXd gamma = random_weights(rng, 6);
  const Eigen::Matrix3d N = image_normalization(ImageBounds{0.0, 640.0, 0.0, 480.0});
  Eigen::Matrix2Xd p_tilde = (N.topLeftCorner<2, 2>() * p).colwise() + N.topRightCorner<2, 1>();
  // 1e-9 as for raw pixels (the normalized S is far better conditioned).
  BOOST_TEST(max_abs(stacked_q(p, gamma) - stacked_q(p_tilde, gamma)) <= 1e-9);
  BOOST_TEST(make_invariant_space(p_tilde, gamma).condition_number() < make_invariant_space(p, gamma).condition_number());
}

BOOST_AUTO_TEST_CASE(the_cheap_condition_bound_lies_between_kappa_and_three_root_three_kappa) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix2Xd m = normalized_points(random_pose(rng), random_object(rng, 5));
    const Eigen::Matrix2Xd p = to_pixels(random_intrinsics(rng), m);
    for (const Eigen::Matrix2Xd* points : {&m, &p}) {
      const InvariantSpace space = make_invariant_space(*points, random_weights(rng, 5));
      const double kappa = space.condition_number();
      BOOST_TEST_CONTEXT("kappa = " << kappa << ", bound = " << space.condition_bound) {
        // 1e-6 relative slack: the eigensolver's rounding on a kappa up to ~1e8.
        BOOST_TEST(space.condition_bound >= kappa * (1.0 - 1e-6));
        BOOST_TEST(space.condition_bound <= 3.0 * std::sqrt(3.0) * kappa * (1.0 + 1e-6));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(points_without_weight_are_never_read) {
  std::mt19937 rng(6);
  Eigen::Matrix2Xd m = normalized_points(random_pose(rng), random_object(rng, 6));
  Eigen::VectorXd gamma = random_weights(rng, 6);
  gamma(2) = 0.0;
  const InvariantSpace before = make_invariant_space(m, gamma);
  m.col(2).setConstant(std::numeric_limits<double>::quiet_NaN());
  const InvariantSpace after = make_invariant_space(m, gamma);
  BOOST_TEST(max_abs(before.T - after.T) == 0.0);
  Eigen::Matrix3Xd q(3, 6);
  invariant_points(after, m, gamma, q);
  BOOST_TEST(q.allFinite());
  MatrixX6d L_q(18, 6);
  invariant_interaction_matrix(after.T_inverse, m, q, Eigen::VectorXd::Ones(6), gamma, L_q);
  BOOST_TEST(L_q.allFinite());
  BOOST_TEST(max_abs(L_q.middleRows<3>(6)) == 0.0);
}

BOOST_AUTO_TEST_CASE(each_degenerate_point_set_gets_its_typed_error) {
  // Two points carrying weight (the third has none): too few.
  Eigen::Matrix2Xd p(2, 4);
  p << 100.0, 200.0, 300.0, 150.0,  //
      100.0, 250.0, 120.0, 400.0;
  BOOST_CHECK_THROW(make_invariant_space(p, Eigen::Vector4d(1.0, 1.0, 0.0, 0.0)), InsufficientFeatures);
  try {
    make_invariant_space(p, Eigen::Vector4d(1.0, 0.0, 0.0, 1.0));
    BOOST_FAIL("expected InsufficientFeatures");
  } catch (const InsufficientFeatures& e) {
    BOOST_TEST(e.needed() == 3);
    BOOST_TEST(e.got() == 2);
  }
  // Four collinear points: S singular.
  Eigen::Matrix2Xd collinear(2, 4);
  collinear << 100.0, 200.0, 300.0, 400.0,  //
      110.0, 210.0, 310.0, 410.0;
  BOOST_CHECK_THROW(make_invariant_space(collinear, Eigen::Vector4d::Ones()), DegenerateConfiguration);
  // Collinear among the weighted ones, the off-line point has no weight.
  collinear(1, 3) = 50.0;
  BOOST_CHECK_THROW(make_invariant_space(collinear, Eigen::Vector4d(1.0, 1.0, 1.0, 0.0)), DegenerateConfiguration);
  BOOST_CHECK_NO_THROW(make_invariant_space(collinear, Eigen::Vector4d::Ones()));
  // Bad weights and NaN in a weighted point are bad input.
  BOOST_CHECK_THROW(make_invariant_space(p, Eigen::Vector4d(1.0, -1.0, 1.0, 1.0)), InvalidInput);
  BOOST_CHECK_THROW(make_invariant_space(p, Eigen::Vector3d(1.0, 1.0, 1.0)), InvalidInput);
  p(0, 1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(make_invariant_space(p, Eigen::Vector4d::Ones()), InvalidInput);
}

BOOST_AUTO_TEST_CASE(L_q_matches_central_differences_of_q_at_fixed_weights_at_random_poses) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 4 + trial % 6;
    const Eigen::Matrix3Xd o_P = random_object(rng, n);
    const Pose cMo = random_pose(rng, 0.3);
    const Eigen::VectorXd gamma = random_weights(rng, n);
    const MatrixX6d analytic = analytic_L_q(cMo, o_P, gamma);
    const MatrixX6d numeric = numeric_L_q(cMo, o_P, gamma);
    BOOST_TEST_CONTEXT("trial " << trial << "\nanalytic =\n" << analytic << "\nnumeric =\n" << numeric) {
      // 1e-7 relative: central differences with h = cbrt(eps) are accurate to ~eps^(2/3) = 4e-11
      // times the third derivative, which the 1/Z^3 and whitening terms make ~100x larger.
      BOOST_TEST(max_abs(analytic - numeric) <= 1e-7 * max_abs(numeric));
    }
  }
}

BOOST_AUTO_TEST_CASE(L_q_matches_central_differences_near_the_image_border_with_bell_weights) {
  std::mt19937 rng(8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const BellShape shape;
  const Eigen::Matrix3Xd o_P = random_object(rng, 7);
  // Shift the camera so that the object reaches the image border: x up to ~0.5 (u ~ 250 + 250).
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.25, -0.2, 0.9), Eigen::Vector3d(0.05, -0.1, 0.2));
  const Eigen::Matrix2Xd m = normalized_points(cMo, o_P);
  Eigen::VectorXd gamma_uv(7);
  for (int i = 0; i < 7; ++i) gamma_uv(i) = point_weight(camera.intrinsics.pixel(m.col(i)), camera.bounds, shape);
  BOOST_TEST_MESSAGE("weights near the border: " << gamma_uv.transpose());
  BOOST_REQUIRE((gamma_uv.array() > 0.0).count() >= 4);
  BOOST_TEST(gamma_uv.minCoeff() < 0.3);  // some point does sit near the border
  const MatrixX6d analytic = analytic_L_q(cMo, o_P, gamma_uv);
  const MatrixX6d numeric = numeric_L_q(cMo, o_P, gamma_uv);
  BOOST_TEST_CONTEXT("analytic =\n" << analytic << "\nnumeric =\n" << numeric) {
    BOOST_TEST(max_abs(analytic - numeric) <= 1e-7 * max_abs(numeric));  // as at random poses
  }
}

BOOST_AUTO_TEST_CASE(L_q_without_the_C_i_term_does_not_match_the_differences) {
  // The term C_i (the motion of the space itself) is not negligible: T^-1 L_mi alone is wrong.
  std::mt19937 rng(9);
  const Eigen::Matrix3Xd o_P = random_object(rng, 6);
  const Pose cMo = random_pose(rng, 0.2);
  const Eigen::VectorXd gamma = random_weights(rng, 6);
  const Eigen::Matrix2Xd m = normalized_points(cMo, o_P);
  const InvariantSpace space = make_invariant_space(m, gamma);
  const Eigen::VectorXd Z = test::depths(cMo, o_P);
  MatrixX6d naive(18, 6);
  for (int i = 0; i < 6; ++i) {
    naive.middleRows<3>(3 * i) = space.T_inverse.leftCols<2>() * point_interaction_matrix(m(0, i), m(1, i), Z(i));
  }
  const MatrixX6d numeric = numeric_L_q(cMo, o_P, gamma);
  BOOST_TEST(max_abs(naive - numeric) > 0.1 * max_abs(numeric));
}

BOOST_AUTO_TEST_CASE(weight_rate_of_q_matches_central_differences_over_the_weights) {
  std::mt19937 rng(10);
  const Eigen::Matrix2Xd p = to_pixels(random_intrinsics(rng), normalized_points(random_pose(rng), random_object(rng, 6)));
  const Eigen::VectorXd gamma = random_weights(rng, 6);
  Eigen::VectorXd gamma_dot(6);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 6; ++i) gamma_dot(i) = normal(rng);
  const InvariantSpace space = make_invariant_space(p, gamma);
  Eigen::Matrix3Xd q(3, 6);
  invariant_points(space, p, gamma, q);
  Eigen::VectorXd analytic(18);
  invariant_points_weight_rate(space, p, q, gamma, gamma_dot, analytic);
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());
  const Eigen::VectorXd numeric = (stacked_q(p, gamma + h * gamma_dot) - stacked_q(p, gamma - h * gamma_dot)) / (2.0 * h);
  BOOST_TEST_CONTEXT("analytic = " << analytic.transpose() << "\nnumeric = " << numeric.transpose()) {
    // 1e-6 relative: truncation ~h^2 = 4e-11 and rounding ~eps sqrt(cond S_p) / h ~ 1e-8 for
    // raw pixels (cond ~1e7), both far below it.
    BOOST_TEST(max_abs(analytic - numeric) <= 1e-6 * max_abs(numeric));
    BOOST_TEST(max_abs(numeric) > 1e-3);  // the weights do move the space
  }
}

int numerical_rank(const MatrixX6d& L) {
  Eigen::JacobiSVD<MatrixX6d> svd(L);
  svd.setThreshold(1e-8);
  return static_cast<int>(svd.rank());
}

BOOST_AUTO_TEST_CASE(rank_of_L_q_is_at_most_2n_minus_5_and_six_non_planar_points_give_full_rank) {
  std::mt19937 rng(11);
  for (int n = 3; n <= 8; ++n) {
    const Eigen::Matrix3Xd o_P = random_object(rng, n);
    const MatrixX6d L_q = analytic_L_q(random_pose(rng), o_P, random_weights(rng, n));
    BOOST_TEST_CONTEXT("n = " << n) { BOOST_TEST(numerical_rank(L_q) == std::min(6, 2 * n - 5)); }
  }
}

BOOST_AUTO_TEST_CASE(a_fronto_parallel_plane_leaves_the_three_translations_invisible) {
  // Points on the plane Z = 1 in front of the camera: a translation maps their images by the
  // upper-triangular [1 0 -vx; 0 1 -vy; 0 0 1 - vz] (principal-point shift and zoom), which the
  // invariant space cancels (Eq. 15). Rank 3, the null space is the translations.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> coordinate(-0.3, 0.3);
  Eigen::Matrix3Xd o_P(3, 8);
  for (int i = 0; i < 8; ++i) o_P.col(i) = Eigen::Vector3d(coordinate(rng), coordinate(rng), 0.0);
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.05, -0.02, 1.0), Eigen::Vector3d::Zero());
  const MatrixX6d L_q = analytic_L_q(cMo, o_P, random_weights(rng, 8));
  BOOST_TEST_CONTEXT("L_q =\n" << L_q) {
    BOOST_TEST(numerical_rank(L_q) == 3);
    // 1e-12: the translation columns vanish up to rounding of O(1) entries.
    BOOST_TEST(max_abs(L_q.leftCols<3>()) <= 1e-12);
  }
  // A tilted plane: still rank 3 (8 homography parameters minus the 5 of T), translations visible.
  const Pose tilted = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.05, -0.02, 1.0), Eigen::Vector3d(0.4, 0.2, 0.0));
  const MatrixX6d L_tilted = analytic_L_q(tilted, o_P, random_weights(rng, 8));
  BOOST_TEST(numerical_rank(L_tilted) == 3);
  BOOST_TEST(max_abs(L_tilted.leftCols<3>()) > 1e-3);
}

}  // namespace

BOOST_AUTO_TEST_SUITE_END()  // invariant_space_test
}  // namespace wvs
