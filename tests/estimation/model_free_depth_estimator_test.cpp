// Tests of analysis/estimation/include/wvs/estimation/model_free_depth_estimator.hpp: the inverse depths over a window
// recover the true depths without noise, report their uncertainty with noise, keep the previous depths when the camera
// stands still, and turn every bad input into an unusable result with its reason.
#include "wvs/estimation/model_free_depth_estimator.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "estimation_test_scene.hpp"
#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(model_free_depth_estimator_test)

using namespace wvs::test;

BOOST_AUTO_TEST_SUITE(model_free)

BOOST_AUTO_TEST_CASE(noise_free_inverse_depths_match_the_true_depths) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  for (int k = 0; k < 8; ++k) {
    const auto result = estimator.estimate(camera, measure(camera, trajectory(k), o_P), motion(k));
    BOOST_TEST(no_nan(result));
    if (k == 0) {
      BOOST_TEST((result.status == DepthStatus::kNoParallax), result.brief());  // one frame
      continue;
    }
    BOOST_TEST_INFO("frame " << k << ": " << result.brief());
    BOOST_TEST_REQUIRE(result.usable());
    BOOST_TEST(result.has_depth.all());
    BOOST_TEST(result.frames == std::min(k + 1, 5));
    // 1e-6 relative: the spec's figure; exact motion and pixels leave only the solver's tolerance.
    BOOST_TEST(max_relative_error(result.depths, true_depths(trajectory(k), o_P)) < 1e-6,
               result.depths.transpose() << " vs " << true_depths(trajectory(k), o_P).transpose());
  }
}

BOOST_AUTO_TEST_CASE(one_pixel_noise_error_is_reported_and_shrinks_with_a_longer_window) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  auto error_for_window = [&](int window) {
    std::mt19937 rng(11);
    wvs::ModelFreeDepthOptions options;
    options.window = window;
    options.filter = false;  // the window alone: filtering over time would hide its length
    wvs::ModelFreeDepthEstimator estimator(options, 9);
    double sum_squares = 0.0;
    int count = 0;
    for (int k = 0; k < 60; ++k) {
      const auto result = estimator.estimate(camera, measure(camera, trajectory(k), o_P, 1.0, &rng), motion(k));
      BOOST_TEST(no_nan(result));
      if (k < window) continue;  // the window is filling
      BOOST_TEST_REQUIRE(result.usable(), result.brief());
      sum_squares += std::pow(rms_relative_error(result.depths, true_depths(trajectory(k), o_P)), 2);
      ++count;
    }
    return std::sqrt(sum_squares / count);
  };
  const double short_window = error_for_window(3);
  const double long_window = error_for_window(10);
  BOOST_TEST_MESSAGE("model-free depth rms error with 1 px noise: window 3 " << 100 * short_window << " %, window 10 "
                                                                             << 100 * long_window << " %");
  // Parallax grows with the window (8 px per frame): 16 px for k = 3, 72 px for k = 10, and the
  // inverse-depth error ~ sigma / parallax. Loose: a factor 2 between them, 10 % for the short one.
  BOOST_TEST(long_window < 0.5 * short_window, long_window << " vs " << short_window);
  BOOST_TEST(short_window < 0.10);
  BOOST_TEST(long_window > 1e-4);  // the noise must show
}

BOOST_AUTO_TEST_CASE(filtering_over_time_beats_the_window_alone_and_its_uncertainty_shrinks) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  auto run = [&](bool filter, double& last_uncertainty) {
    std::mt19937 rng(5);
    wvs::ModelFreeDepthOptions options;
    options.filter = filter;
    wvs::ModelFreeDepthEstimator estimator(options, 9);
    double sum_squares = 0.0;
    int count = 0;
    for (int k = 0; k < 60; ++k) {
      const auto result = estimator.estimate(camera, measure(camera, trajectory(k), o_P, 1.0, &rng), motion(k));
      if (k < 30) continue;  // compare the second half, once the filter has had 30 steps
      BOOST_TEST_REQUIRE(result.usable(), result.brief());
      sum_squares += std::pow(rms_relative_error(result.depths, true_depths(trajectory(k), o_P)), 2);
      ++count;
      last_uncertainty = result.relative_uncertainty.maxCoeff();
    }
    return std::sqrt(sum_squares / count);
  };
  double u_filtered = 0.0;
  double u_window = 0.0;
  const double filtered = run(true, u_filtered);
  const double window = run(false, u_window);
  BOOST_TEST_MESSAGE("model-free 1 px: filtered " << 100 * filtered << " %, window alone " << 100 * window << " %");
  // ~30 overlapping windows fused: even counting their correlation (consecutive windows share 4 of
  // 5 frames) the information grows several-fold, so the error at least halves.
  BOOST_TEST(filtered < 0.5 * window, filtered << " vs " << window);
  BOOST_TEST(u_filtered < 0.5 * u_window, u_filtered << " vs " << u_window);
  BOOST_TEST(filtered > 1e-4);  // the noise must show
}

BOOST_AUTO_TEST_CASE(standing_still_keeps_the_previous_depths_and_says_so) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  wvs::ModelFreeDepthResult result;
  for (int k = 0; k < 4; ++k) result = estimator.estimate(camera, measure(camera, trajectory(k), o_P), motion(k));
  BOOST_TEST_REQUIRE(result.usable(), result.brief());
  // Now the camera stops: the window keeps frames 0..3 behind it, so move to a fresh estimator
  // window by standing still for longer than the window.
  for (int s = 0; s < 6; ++s)
    result = estimator.estimate(camera, measure(camera, trajectory(3), o_P), Pose::identity());
  BOOST_TEST((result.status == DepthStatus::kKeptPrevious), result.brief());
  BOOST_TEST(result.usable());
  BOOST_TEST(result.kept_previous);
  BOOST_TEST(result.baseline < 1e-12);  // standing still: the window has no translation at all
  BOOST_TEST(result.reason.find("no translation") != std::string::npos, result.reason);
  // The kept depths are the last estimate (exact here): 1e-6 relative as above.
  BOOST_TEST(max_relative_error(result.depths, true_depths(trajectory(3), o_P)) < 1e-6);
}

BOOST_AUTO_TEST_CASE(a_window_with_no_motion_and_nothing_to_keep_is_unusable) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  wvs::ModelFreeDepthResult result;
  for (int s = 0; s < 4; ++s)
    result = estimator.estimate(camera, measure(camera, camera_pose(), o_P), Pose::identity());
  BOOST_TEST((result.status == DepthStatus::kNoParallax), result.brief());
  BOOST_TEST(!result.usable());
  BOOST_TEST(!result.has_depth.any());
  BOOST_TEST(no_nan(result));
}

BOOST_AUTO_TEST_CASE(pure_rotation_gives_no_parallax) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  const Pose turn = wvs::exp_se3((wvs::Vector6d() << 0, 0, 0, 0.01, -0.02, 0.01).finished());
  Pose cMo = camera_pose();
  wvs::ModelFreeDepthResult result;
  for (int s = 0; s < 4; ++s) {
    result = estimator.estimate(camera, measure(camera, cMo, o_P), turn);
    cMo = turn.inverse() * cMo;
  }
  BOOST_TEST((result.status == DepthStatus::kNoParallax), result.brief());
  BOOST_TEST(result.parallax_px.maxCoeff() < 1e-9);  // rotation only: no displacement once compensated
  BOOST_TEST(no_nan(result));
}

BOOST_AUTO_TEST_CASE(a_nan_measurement_gives_an_unusable_result_and_the_window_survives) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  for (int k = 0; k < 3; ++k) estimator.estimate(camera, measure(camera, trajectory(k), o_P), motion(k));
  FeatureMeasurement bad = measure(camera, trajectory(3), o_P);
  bad.pixels(0, 6) = std::numeric_limits<double>::infinity();
  const auto result = estimator.estimate(camera, bad, motion(3));
  BOOST_TEST((result.status == DepthStatus::kNonFiniteMeasurement), result.brief());
  BOOST_TEST(result.reason.find("point 6") != std::string::npos, result.reason);
  BOOST_TEST(no_nan(result));
  // The next good frame still knows where the camera is (the motion of the bad frame counted).
  const auto next = estimator.estimate(camera, measure(camera, trajectory(4), o_P), motion(4));
  BOOST_TEST_REQUIRE(next.usable(), next.brief());
  BOOST_TEST(max_relative_error(next.depths, true_depths(trajectory(4), o_P)) < 1e-6);  // as above
}

BOOST_AUTO_TEST_CASE(points_behind_the_camera_give_an_unusable_result) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  // Points behind the camera (Z < 0) still project to pixels; the motion says where they are.
  Eigen::Matrix3Xd c0_P(3, 4);
  c0_P << 0.05, -0.05, 0.05, -0.05, 0.05, 0.05, -0.05, -0.05, -0.6, -0.7, -0.65, -0.55;
  wvs::ModelFreeDepthEstimator estimator({}, 4);
  const Pose step = wvs::exp_se3((wvs::Vector6d() << 0.01, 0.0, 0.0, 0.0, 0.0, 0.0).finished());
  Pose cMc0 = Pose::identity();
  wvs::ModelFreeDepthResult result;
  for (int k = 0; k < 3; ++k) {
    FeatureMeasurement m = FeatureMeasurement::of_size(4);
    for (int i = 0; i < 4; ++i) {
      m.pixels.col(i) = camera.project(cMc0 * c0_P.col(i));
      m.measured(i) = true;
    }
    result = estimator.estimate(camera, m, step);
    cMc0 = step.inverse() * cMc0;
  }
  BOOST_TEST((result.status == DepthStatus::kPointBehindCamera), result.brief());
  BOOST_TEST(!result.usable());
  BOOST_TEST(no_nan(result));
}

BOOST_AUTO_TEST_CASE(bad_options_throw_naming_the_field) {
  wvs::ModelFreeDepthOptions options;
  options.window = 1;
  try {
    wvs::ModelFreeDepthEstimator estimator(options, 9);
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "window");
  }
  options = {};
  options.max_depth = 1e-4;
  try {
    wvs::ModelFreeDepthEstimator estimator(options, 9);
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "max_depth");
  }
  options = {};
  options.process_noise = -0.1;
  try {
    wvs::ModelFreeDepthEstimator estimator(options, 9);
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "process_noise");
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE_END()  // model_free_depth_estimator_test
