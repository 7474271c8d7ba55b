// Tests of wvs/camera.hpp: K, normalized coordinates, visibility.
#include "wvs/camera.hpp"

#include <boost/test/unit_test.hpp>
#include <random>

#include "../scene.hpp"
#include "../support.hpp"
#include "wvs/errors.hpp"
#include "wvs/invariant_law.hpp"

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
  Eigen::Matrix3d K = wvs::test::paper_camera().intrinsics.K();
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

// The field named by a camera's validate, or "" if it passes.
std::string refused_field(const wvs::Camera& camera) {
  try {
    camera.validate();
  } catch (const wvs::InvalidInput& e) {
    return e.field();
  }
  return "";
}

BOOST_AUTO_TEST_CASE(a_camera_that_was_not_given_is_refused_naming_what_is_missing) {
  // Before issue 23 Intrinsics{} and ImageBounds{} meant fx = fy = 500 on a 500 x 500 image.
  BOOST_TEST(refused_field(wvs::Camera{}) == "K");
  wvs::Camera no_bounds;
  no_bounds.intrinsics = wvs::test::paper_camera().intrinsics;
  BOOST_TEST(refused_field(no_bounds) == "bounds");
  wvs::Camera half_given = wvs::test::paper_camera();
  half_given.intrinsics.skew = std::nan("");
  BOOST_TEST(refused_field(half_given) == "K.skew");  // a field left out is named
  BOOST_TEST(refused_field(wvs::test::paper_camera()) == "");
}

BOOST_AUTO_TEST_CASE(every_law_refuses_a_camera_that_was_not_given) {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::Pose cdMo = wvs::test::reference_pose();
  const wvs::FeatureMeasurement measurement = wvs::test::measure(camera, cdMo, o_P);
  wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, cdMo, o_P);
  wvs::ImageBasedLawOptions image_options;
  image_options.lambda = 0.5;
  wvs::InvariantLawOptions invariant_options;
  invariant_options.lambda = 0.5;

  const wvs::ImageBasedLaw image_law(image_options, reference);
  auto image_ws = image_law.make_workspace();
  BOOST_CHECK_NO_THROW(image_law.compute(camera, measurement, image_ws));
  BOOST_CHECK_EXCEPTION(image_law.compute(wvs::Camera{}, measurement, image_ws), wvs::InvalidInput,
                        [](const wvs::InvalidInput& e) { return e.field() == "K"; });
  const wvs::InvariantLaw invariant_law(invariant_options, reference);
  auto invariant_ws = invariant_law.make_workspace();
  BOOST_CHECK_NO_THROW(invariant_law.compute(camera, measurement, invariant_ws));
  BOOST_CHECK_EXCEPTION(invariant_law.compute(wvs::Camera{}, measurement, invariant_ws), wvs::InvalidInput,
                        [](const wvs::InvalidInput& e) { return e.field() == "K"; });

  reference.camera = wvs::Camera{};  // the reference image's camera forgotten
  BOOST_CHECK_THROW(wvs::ImageBasedLaw(image_options, reference), wvs::InvalidInput);
  BOOST_CHECK_THROW(wvs::InvariantLaw(invariant_options, reference), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(centred_puts_the_principal_point_at_the_image_centre) {
  const wvs::Camera camera = wvs::Camera::centred(600.0, 610.0, 640.0, 480.0);
  BOOST_TEST(camera.intrinsics.fx == 600.0);
  BOOST_TEST(camera.intrinsics.fy == 610.0);
  BOOST_TEST(camera.intrinsics.skew == 0.0);
  BOOST_TEST(camera.intrinsics.u0 == 320.0);
  BOOST_TEST(camera.intrinsics.v0 == 240.0);
  BOOST_TEST(camera.bounds.u_min == 0.0);
  BOOST_TEST(camera.bounds.u_max == 640.0);
  BOOST_TEST(camera.bounds.v_min == 0.0);
  BOOST_TEST(camera.bounds.v_max == 480.0);
  BOOST_CHECK_THROW(wvs::Camera::centred(0.0, 600.0, 640.0, 480.0), wvs::InvalidInput);
  BOOST_CHECK_THROW(wvs::Camera::centred(600.0, 600.0, -640.0, 480.0), wvs::InvalidInput);
}

BOOST_AUTO_TEST_SUITE_END()  // camera_test
