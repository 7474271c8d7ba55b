// Tests of analysis/estimation/include/wvs/estimation/depth_fallback.hpp: any estimate becomes depths the law can use:
// this step's, then the last good ones, then the reference depths, point by point.
#include "wvs/estimation/depth_fallback.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "estimation_test_scene.hpp"
#include "wvs/errors.hpp"
#include "wvs/estimation/model_based_depth_estimator.hpp"
#include "wvs/estimation/model_free_depth_estimator.hpp"

BOOST_AUTO_TEST_SUITE(depth_fallback_test)

using namespace wvs::test;

BOOST_AUTO_TEST_SUITE(fallback)

BOOST_AUTO_TEST_CASE(the_law_gets_estimated_then_last_good_then_reference_depths) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  const Eigen::VectorXd Z_ref = Eigen::VectorXd::Constant(9, 0.5);
  wvs::DepthFallbackOptions options;
  options.max_age = 2;
  wvs::DepthFallback fallback(Z_ref, options);
  wvs::ModelBasedDepthEstimator estimator({}, o_P);

  FeatureMeasurement m = measure(camera, camera_pose(), o_P);
  auto report = fallback.apply(estimator.estimate(camera, m), m);
  BOOST_TEST((report.worst == wvs::DepthOrigin::kEstimated));
  BOOST_TEST(report.estimated == 9);
  const Eigen::VectorXd Z_good = m.depths;
  BOOST_TEST(max_relative_error(Z_good, true_depths(camera_pose(), o_P)) < 1e-6);  // as above

  // Three points only: the estimate is unusable, the law gets the last good depths.
  for (int i = 3; i < 9; ++i) {
    m.measured(i) = false;
    m.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  for (int step = 1; step <= 2; ++step) {
    report = fallback.apply(estimator.estimate(camera, m), m);
    BOOST_TEST(!report.estimate_usable);
    BOOST_TEST((report.estimate_status == DepthStatus::kTooFewPoints));
    BOOST_TEST((report.worst == wvs::DepthOrigin::kLastGood));
    BOOST_TEST(report.last_good == 3);  // counts the measured points only
    BOOST_TEST(m.depths == Z_good);
  }
  // Older than max_age: the reference depths.
  report = fallback.apply(estimator.estimate(camera, m), m);
  BOOST_TEST((report.worst == wvs::DepthOrigin::kReference));
  BOOST_TEST(report.reference == 3);
  BOOST_TEST(m.depths == Z_ref);
  BOOST_TEST(m.depths.allFinite());
}

BOOST_AUTO_TEST_CASE(partial_model_free_estimates_are_completed_point_by_point) {
  const Eigen::VectorXd Z_ref = Eigen::VectorXd::Constant(3, 0.5);
  wvs::DepthFallback fallback(Z_ref);
  wvs::DepthEstimate estimate;
  estimate.status = DepthStatus::kConverged;
  estimate.depths = Eigen::Vector3d(0.7, 0.0, 0.9);
  estimate.has_depth = wvs::MeasuredMask::Constant(3, true);
  estimate.has_depth(1) = false;
  FeatureMeasurement m = FeatureMeasurement::of_size(3);
  m.measured.setConstant(true);
  const auto& report = fallback.apply(estimate, m);
  BOOST_TEST(m.depths(0) == 0.7);
  BOOST_TEST(m.depths(1) == 0.5);  // no estimate ever: the reference
  BOOST_TEST(m.depths(2) == 0.9);
  BOOST_TEST((report.sources[1] == wvs::DepthOrigin::kReference));
  BOOST_TEST(report.estimated == 2);
}

BOOST_AUTO_TEST_CASE(bad_reference_depths_throw_naming_the_point) {
  try {
    wvs::DepthFallback fallback(Eigen::Vector3d(0.5, std::numeric_limits<double>::quiet_NaN(), 0.5));
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "reference_depths[1]");
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE_END()  // depth_fallback_test
