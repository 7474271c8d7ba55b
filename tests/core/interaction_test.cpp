// Tests of wvs/interaction.hpp against finite differences of the projection under the exp map.
#include "wvs/interaction.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "../support.hpp"

BOOST_AUTO_TEST_SUITE(interaction_test)

namespace {

// m(t) of the point o_P when the camera moves with twist v_c for t seconds from cMo.
Eigen::Vector2d normalized_after(const wvs::Pose& cMo, const Eigen::Vector3d& o_P, const wvs::Vector6d& v_c, double t) {
  const Eigen::Vector3d c_P = wvs::integrate_camera_twist(cMo, v_c, t) * o_P;
  return c_P.head<2>() / c_P.z();
}

void check_against_finite_differences(const wvs::Pose& cMo, const Eigen::Vector3d& o_P) {
  const Eigen::Vector3d c_P = cMo * o_P;
  const double x = c_P.x() / c_P.z(), y = c_P.y() / c_P.z();
  const wvs::Matrix26d L_m = wvs::point_interaction_matrix(x, y, c_P.z());
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());
  wvs::Matrix26d J_fd;
  for (int k = 0; k < 6; ++k) {
    const wvs::Vector6d e_k = wvs::Vector6d::Unit(k);
    J_fd.col(k) = (normalized_after(cMo, o_P, e_k, h) - normalized_after(cMo, o_P, e_k, -h)) / (2 * h);
  }
  // Central differences: O(h^2) = 4e-11 times third derivatives of order |L|/Z^2 ~ 10.
  WVS_CHECK_MATRIX_CLOSE(J_fd, L_m, 1e-8);
}

}  // namespace

BOOST_AUTO_TEST_CASE(point_interaction_matrix_matches_finite_differences_at_random_poses) {
  std::mt19937 rng(17);
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  for (int k = 0; k < 20; ++k) {
    const wvs::Pose cMo = wvs::integrate_camera_twist(wvs::test::reference_pose(), wvs::test::random_twist(rng, 0.2), 1.0);
    for (int i = 0; i < o_P.cols(); ++i) check_against_finite_differences(cMo, o_P.col(i));
  }
}

BOOST_AUTO_TEST_CASE(point_interaction_matrix_matches_finite_differences_at_the_reference_and_off_axis) {
  check_against_finite_differences(wvs::test::reference_pose(), Eigen::Vector3d(0.0, 0.0, 0.0));
  // A point far off-axis (x = 1.5, near the border of a wide image) and close (Z = 0.2).
  check_against_finite_differences(wvs::Pose{}, Eigen::Vector3d(0.3, -0.2, 0.2));
}

BOOST_AUTO_TEST_CASE(point_interaction_matrix_is_the_chaumette_hutchinson_matrix) {
  // Eq. (11) of Chaumette & Hutchinson 2006, written out at x = 0.2, y = -0.1, Z = 2.
  const wvs::Matrix26d L = wvs::point_interaction_matrix(0.2, -0.1, 2.0);
  wvs::Matrix26d expected;
  expected << -0.5, 0, 0.1, -0.02, -1.04, -0.1,  //
      0, -0.5, -0.05, 1.01, 0.02, -0.2;
  WVS_CHECK_MATRIX_CLOSE(L, expected, 1e-15);
}

BOOST_AUTO_TEST_SUITE_END()  // interaction_test
