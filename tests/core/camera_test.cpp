// Tests of wvs/camera.hpp: K, normalized coordinates, visibility.
#include "wvs/camera.hpp"

#include <boost/test/unit_test.hpp>
#include <random>

#include "../support.hpp"
#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(camera_test)

BOOST_AUTO_TEST_CASE(normalized_coordinates_invert_K_for_random_upper_triangular_K) {
  std::mt19937 rng(11);
  for (int k = 0; k < 50; ++k) {
    const wvs::Intrinsics intrinsics = wvs::test::random_intrinsics(rng);
    const Eigen::Vector2d p(123.4, 377.7);
    const Eigen::Vector2d m = intrinsics.normalized(p);
    const Eigen::Vector3d m_h = intrinsics.K_inverse() * Eigen::Vector3d(p.x(), p.y(), 1.0);
    // Closed forms against a 3x3 product: a few eps of |p| ~ 400.
    WVS_CHECK_MATRIX_CLOSE(m, m_h.head<2>(), 1e-14);
    WVS_CHECK_MATRIX_CLOSE(intrinsics.pixel(m), p, 1e-12);
    // The third column sums terms of size |u0| ~ 300: a few eps of 300.
    WVS_CHECK_MATRIX_CLOSE(intrinsics.K() * intrinsics.K_inverse(), Eigen::Matrix3d::Identity(), 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(from_matrix_rejects_a_K_that_is_not_upper_triangular_or_not_invertible) {
  Eigen::Matrix3d K = wvs::Intrinsics{}.K();
  BOOST_CHECK_NO_THROW(wvs::Intrinsics::from_matrix(K));
  Eigen::Matrix3d lower = K;
  lower(1, 0) = 1.0;
  BOOST_CHECK_THROW(wvs::Intrinsics::from_matrix(lower), wvs::InvalidInput);
  Eigen::Matrix3d singular = K;
  singular(0, 0) = 0.0;
  BOOST_CHECK_THROW(wvs::Intrinsics::from_matrix(singular), wvs::InvalidInput);
  Eigen::Matrix3d nan = K;
  nan(0, 2) = std::nan("");
  BOOST_CHECK_THROW(wvs::Intrinsics::from_matrix(nan), wvs::InvalidInput);
  Eigen::Matrix3d scaled = K;
  scaled(2, 2) = 2.0;
  BOOST_CHECK_THROW(wvs::Intrinsics::from_matrix(scaled), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(a_point_is_seen_only_in_front_of_the_camera_and_strictly_inside_the_image) {
  const wvs::Camera camera = wvs::test::paper_camera();
  BOOST_CHECK(camera.sees(Eigen::Vector3d(0.0, 0.0, 1.0)));
  BOOST_CHECK(!camera.sees(Eigen::Vector3d(0.0, 0.0, -1.0)));
  BOOST_CHECK(!camera.sees(Eigen::Vector3d(0.0, 0.0, 0.0)));
  // u = 600 x + 250 reaches 500 at x = 5/12.
  BOOST_CHECK(camera.sees(Eigen::Vector3d(0.41, 0.0, 1.0)));
  BOOST_CHECK(!camera.sees(Eigen::Vector3d(5.0 / 12.0, 0.0, 1.0)));
  BOOST_CHECK(!camera.sees(Eigen::Vector3d(0.0, -0.5, 1.0)));
}

BOOST_AUTO_TEST_CASE(bounds_and_intrinsics_name_the_bad_field) {
  wvs::Camera camera = wvs::test::paper_camera();
  camera.bounds.u_max = -1.0;
  try {
    camera.validate();
    BOOST_FAIL("no throw");
  } catch (const wvs::InvalidInput& e) {
    BOOST_CHECK_EQUAL(e.field(), "bounds.u_max");
  }
  camera = wvs::test::paper_camera();
  camera.intrinsics.fy = 0.0;
  try {
    camera.validate();
    BOOST_FAIL("no throw");
  } catch (const wvs::InvalidInput& e) {
    BOOST_CHECK_EQUAL(e.field(), "K.fy");
  }
}

BOOST_AUTO_TEST_SUITE_END()  // camera_test
