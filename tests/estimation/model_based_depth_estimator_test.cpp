// Tests of analysis/estimation/include/wvs/estimation/model_based_depth_estimator.hpp: the pose-based estimator
// recovers the true depths without noise, reports its error with noise, resists outliers with the robust loss, warm
// starts faster than cold, and turns every bad input into an unusable result with its reason.
#include "wvs/estimation/model_based_depth_estimator.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "estimation_test_scene.hpp"
#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(model_based_depth_estimator_test)

using namespace wvs::test;

BOOST_AUTO_TEST_SUITE(model_based)

BOOST_AUTO_TEST_CASE(noise_free_depths_match_the_true_ones_for_6_to_9_points) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  for (int n = 6; n <= 9; ++n) {
    const Eigen::Matrix3Xd o_P = object(n);
    wvs::ModelBasedDepthEstimator estimator({}, o_P);
    const auto result = estimator.estimate(camera, measure(camera, camera_pose(), o_P));
    BOOST_TEST_INFO("n = " << n << ": " << result.brief());
    BOOST_TEST_REQUIRE(result.usable());
    BOOST_TEST((result.initialisation == wvs::PoseInitialisation::kDlt ||
                result.initialisation == wvs::PoseInitialisation::kPosit));
    // 1e-6 relative: the spec's figure; the solver tolerances (1e-12) leave far less.
    BOOST_TEST(max_relative_error(result.depths, true_depths(camera_pose(), o_P)) < 1e-6,
               "depths " << result.depths.transpose() << " vs true " << true_depths(camera_pose(), o_P).transpose());
  }
}

BOOST_AUTO_TEST_CASE(four_and_five_points_are_initialised_by_posit_and_converge) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  for (int n = 4; n <= 5; ++n) {
    const Eigen::Matrix3Xd o_P = object(n);
    wvs::ModelBasedDepthEstimator estimator({}, o_P);
    const auto result = estimator.estimate(camera, measure(camera, camera_pose(), o_P));
    BOOST_TEST_INFO("n = " << n << ": " << result.brief());
    BOOST_TEST_REQUIRE(result.usable());
    BOOST_TEST((result.initialisation == wvs::PoseInitialisation::kPosit));
    // 1e-6 relative as above: four points of a non-planar object fix the pose (P4P has a unique
    // solution near a good initial guess).
    BOOST_TEST(max_relative_error(result.depths, true_depths(camera_pose(), o_P)) < 1e-6);
  }
}

BOOST_AUTO_TEST_CASE(coplanar_points_are_initialised_by_a_homography) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  Eigen::Matrix3Xd o_P = object();
  o_P.row(2).setZero();
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate(camera, measure(camera, camera_pose(), o_P));
  BOOST_TEST_INFO(result.brief());
  BOOST_TEST_REQUIRE(result.usable());
  BOOST_TEST((result.initialisation == wvs::PoseInitialisation::kHomography));
  BOOST_TEST(max_relative_error(result.depths, true_depths(camera_pose(), o_P)) < 1e-6);  // as above
}

BOOST_AUTO_TEST_CASE(points_not_measured_get_their_depth_from_the_pose_and_are_never_read) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  FeatureMeasurement m = measure(camera, camera_pose(), o_P);
  // Points 2 and 7 left the image: unmeasured, their pixels NaN (never read).
  for (int i : {2, 7}) {
    m.measured(i) = false;
    m.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate(camera, m);
  BOOST_TEST_REQUIRE(result.usable(), result.brief());
  BOOST_TEST(result.points_used == 7);
  BOOST_TEST(result.has_depth.all());
  BOOST_TEST(max_relative_error(result.depths, true_depths(camera_pose(), o_P)) < 1e-6);  // as above
}

BOOST_AUTO_TEST_CASE(one_pixel_noise_gives_a_depth_error_below_two_percent) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  std::mt19937 rng(42);
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  double sum_squares = 0.0;
  const int frames = 100;
  for (int k = 0; k < frames; ++k) {
    estimator.reset();  // independent trials
    const auto result = estimator.estimate(camera, measure(camera, camera_pose(), o_P, 1.0, &rng));
    BOOST_TEST_REQUIRE(result.usable(), result.brief());
    BOOST_TEST(result.inlier_rms_px < 1.5);  // 1 px noise, 18 residuals, 6 dof fitted: rms ~ 0.8 px
    sum_squares += std::pow(rms_relative_error(result.depths, true_depths(camera_pose(), o_P)), 2);
  }
  const double error = std::sqrt(sum_squares / frames);
  BOOST_TEST_MESSAGE("model-based depth rms error with 1 px noise: " << 100.0 * error << " %");
  // First order: a 1 px error over a 0.2 m object at 0.6 m moves Z by ~ Z^2 / (f size) ~ 0.4 %;
  // 2 % leaves a factor 5 for the geometry, and would catch a biased or unrefined pose.
  BOOST_TEST(error < 0.02);
  BOOST_TEST(error > 1e-4);  // the noise must show: the test would pass vacuously otherwise
}

BOOST_AUTO_TEST_CASE(the_robust_loss_keeps_the_error_small_with_outliers) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  std::mt19937 rng(7);
  FeatureMeasurement m = measure(camera, camera_pose(), o_P, 0.5, &rng);
  m.pixels.col(1) += Eigen::Vector2d(30.0, -20.0);  // two gross outliers (36 px, 25 px)
  m.pixels.col(5) += Eigen::Vector2d(-25.0, 0.0);
  const Eigen::VectorXd Z_true = true_depths(camera_pose(), o_P);

  wvs::ModelBasedDepthOptions plain;
  plain.loss = wvs::RobustLoss::kNone;
  plain.max_rms_px = 100.0;  // accept the fit, however poor, to see its error
  plain.inlier_threshold_px = 100.0;
  wvs::ModelBasedDepthEstimator least_squares(plain, o_P);
  const auto plain_result = least_squares.estimate(camera, m);
  BOOST_TEST_REQUIRE(plain_result.usable(), plain_result.brief());

  for (auto loss : {wvs::RobustLoss::kCauchy, wvs::RobustLoss::kHuber}) {
    wvs::ModelBasedDepthOptions options;
    options.loss = loss;
    wvs::ModelBasedDepthEstimator robust(options, o_P);
    const auto result = robust.estimate(camera, m);
    BOOST_TEST_REQUIRE(result.usable(), result.brief());
    const double robust_error = rms_relative_error(result.depths, Z_true);
    const double plain_error = rms_relative_error(plain_result.depths, Z_true);
    BOOST_TEST_MESSAGE("outliers: robust " << 100 * robust_error << " %, least squares " << 100 * plain_error << " %");
    BOOST_TEST(result.outliers == 2);
    // Cauchy downweights a 30 px residual to ~1 %, Huber to ~7 % of an inlier: both at least
    // halve the least-squares error, and Cauchy stays within the 0.5 px-noise error (< 1 %).
    BOOST_TEST(robust_error < 0.5 * plain_error, robust_error << " vs " << plain_error);
    if (loss == wvs::RobustLoss::kCauchy) BOOST_TEST(robust_error < 0.01);
  }
}

BOOST_AUTO_TEST_CASE(too_many_outliers_are_reported_as_such_not_as_too_few_points) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  std::mt19937 rng(3);
  FeatureMeasurement m = measure(camera, camera_pose(), o_P, 0.5, &rng);
  // 4 of 9 points 40-60 px off: 44 % > max_outlier_fraction = 34 %, all 9 measured.
  m.pixels.col(0) += Eigen::Vector2d(40.0, 30.0);
  m.pixels.col(2) += Eigen::Vector2d(-45.0, 20.0);
  m.pixels.col(4) += Eigen::Vector2d(0.0, -50.0);
  m.pixels.col(7) += Eigen::Vector2d(35.0, -35.0);
  // From the true pose, so that the fit (not a linear initialisation thrown by the outliers)
  // decides: it fits the 5 inliers and leaves the 4 outliers.
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate_from(camera, m, camera_pose());
  BOOST_TEST(!result.usable(), result.brief());
  BOOST_TEST((result.status == DepthStatus::kTooManyOutliers), result.brief());
  BOOST_TEST(result.outliers == 4);
  BOOST_TEST(result.points_used == 9);
  // Negative control: one outlier (11 %) is within the fraction and the fit is usable.
  FeatureMeasurement one = measure(camera, camera_pose(), o_P, 0.5, &rng);
  one.pixels.col(4) += Eigen::Vector2d(0.0, -50.0);
  estimator.reset();
  const auto fine = estimator.estimate(camera, one);
  BOOST_TEST(fine.usable(), fine.brief());
  BOOST_TEST(fine.outliers == 1);
}

BOOST_AUTO_TEST_CASE(estimate_from_starts_from_the_given_pose_however_far_it_is) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  const FeatureMeasurement m = measure(camera, camera_pose(), o_P);
  // 0.15 rad and 4 cm off: an initial reprojection error of tens of pixels, above
  // warm_start_max_rms_px = 30 px, but well inside the basin of Levenberg-Marquardt.
  const Pose off =
      Pose::from_translation_rotation_vector(Eigen::Vector3d(0.04, 0.0, 0.0), Eigen::Vector3d(0.0, 0.15, 0.0)) *
      camera_pose();
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate_from(camera, m, off);
  BOOST_TEST((result.initialisation == wvs::PoseInitialisation::kGiven), wvs::to_string(result.initialisation));
  BOOST_TEST(result.initial_rms_px > estimator.options().warm_start_max_rms_px);  // the gate would have applied
  BOOST_TEST_REQUIRE(result.usable(), result.brief());
  // 1e-6 relative: noise-free data, as in noise_free_depths_match_the_true_ones_for_6_to_9_points.
  BOOST_TEST(max_relative_error(result.depths, true_depths(camera_pose(), o_P)) < 1e-6);
  // A given pose behind the camera is reported, not replaced by a linear one.
  const Pose behind =
      Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, -1.2), Eigen::Vector3d::Zero()) * camera_pose();
  const auto refused = estimator.estimate_from(camera, m, behind);
  BOOST_TEST((refused.status == DepthStatus::kPointBehindCamera), refused.brief());
  BOOST_TEST((refused.initialisation == wvs::PoseInitialisation::kGiven));
}

BOOST_AUTO_TEST_CASE(warm_start_converges_in_fewer_iterations_than_cold) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  std::mt19937 rng(3);
  wvs::ModelBasedDepthEstimator warm({}, o_P);
  wvs::ModelBasedDepthOptions cold_options;
  cold_options.warm_start = false;
  wvs::ModelBasedDepthEstimator cold(cold_options, o_P);
  int warm_iterations = 0;
  int cold_iterations = 0;
  std::uniform_int_distribution<int> which(0, 8);
  for (int k = 0; k < 40; ++k) {
    // 1 px noise and, every frame, one point off by 30 px: a tracker's typical day. The linear
    // initialisation is thrown off by the outlier; the warm start is not.
    FeatureMeasurement m = measure(camera, trajectory(k), o_P, 1.0, &rng);
    m.pixels.col(which(rng)) += Eigen::Vector2d(24.0, -18.0);
    const Pose cprevMc = k > 0 ? motion(k) : Pose::identity();
    const auto w = warm.estimate(camera, m, cprevMc);
    const auto c = cold.estimate(camera, m);
    BOOST_TEST_REQUIRE(w.usable(), w.brief());
    BOOST_TEST_REQUIRE(c.usable(), c.brief());
    BOOST_TEST(w.warm_started == (k > 0));
    BOOST_TEST(!c.warm_started);
    // Same data, same minimum: function_tolerance = 1e-6 stops each ~1e-4 relative short of it.
    BOOST_TEST(max_relative_error(w.depths, c.depths) < 1e-3);
    if (k > 0) {
      warm_iterations += w.iterations;
      cold_iterations += c.iterations;
    }
  }
  BOOST_TEST_MESSAGE("iterations over 39 frames: warm " << warm_iterations << ", cold " << cold_iterations);
  BOOST_TEST(warm_iterations < cold_iterations);
}

BOOST_AUTO_TEST_CASE(fewer_than_four_measured_points_give_an_unusable_result) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  FeatureMeasurement m = measure(camera, camera_pose(), o_P);
  for (int i = 3; i < 9; ++i) {
    m.measured(i) = false;
    m.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate(camera, m);
  BOOST_TEST(!result.usable());
  BOOST_TEST((result.status == DepthStatus::kTooFewPoints), result.brief());
  BOOST_TEST(result.reason.find("4") != std::string::npos, result.reason);
  BOOST_TEST(no_nan(result));
  BOOST_TEST(!result.has_depth.any());
}

BOOST_AUTO_TEST_CASE(a_nan_measurement_gives_an_unusable_result_naming_the_point) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  FeatureMeasurement m = measure(camera, camera_pose(), o_P);
  m.pixels(1, 4) = std::numeric_limits<double>::quiet_NaN();
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate(camera, m);
  BOOST_TEST((result.status == DepthStatus::kNonFiniteMeasurement), result.brief());
  BOOST_TEST(result.reason.find("point 4") != std::string::npos, result.reason);
  BOOST_TEST(no_nan(result));
}

BOOST_AUTO_TEST_CASE(an_object_behind_the_camera_gives_an_unusable_result) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  // The object 0.6 m behind the camera: its points project through the centre onto the image.
  const Pose cMo_behind =
      Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, -0.6), Eigen::Vector3d(0.1, -0.15, 0.2));
  FeatureMeasurement m = FeatureMeasurement::of_size(9);
  for (int i = 0; i < 9; ++i) {
    m.pixels.col(i) = camera.project(cMo_behind * o_P.col(i));
    m.measured(i) = true;
  }
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  const auto result = estimator.estimate(camera, m);
  BOOST_TEST((result.status == DepthStatus::kPointBehindCamera), result.brief());
  BOOST_TEST(no_nan(result));
  // A warm start from the true (behind) pose is rejected too: it never hands a depth <= 0.
  const auto from_behind = estimator.estimate_from(camera, m, cMo_behind);
  BOOST_TEST(!from_behind.usable(), from_behind.brief());
  BOOST_TEST(no_nan(from_behind));
}

BOOST_AUTO_TEST_CASE(a_measurement_of_the_wrong_size_gives_an_unusable_result) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  wvs::ModelBasedDepthEstimator estimator({}, object());
  const auto result = estimator.estimate(camera, FeatureMeasurement::of_size(5));
  BOOST_TEST((result.status == DepthStatus::kSizeMismatch), result.brief());
  BOOST_TEST(result.depths.size() == 9);
  BOOST_TEST(no_nan(result));
}

BOOST_AUTO_TEST_CASE(bad_options_throw_naming_the_field) {
  wvs::ModelBasedDepthOptions options;
  options.loss_scale_px = -1.0;
  try {
    wvs::ModelBasedDepthEstimator estimator(options, object());
    BOOST_FAIL("no exception");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "loss_scale_px");
  }
  BOOST_CHECK_THROW(wvs::ModelBasedDepthEstimator({}, object(3)), wvs::InsufficientFeatures);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(a_non_finite_initial_pose_and_a_non_finite_cost_are_named_for_what_happened) {
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  const FeatureMeasurement m = measure(camera, camera_pose(), o_P);
  wvs::ModelBasedDepthEstimator estimator({}, o_P);
  // Negative control: the true pose, given, converges.
  const auto given = estimator.estimate_from(camera, m, camera_pose());
  BOOST_TEST_REQUIRE(given.usable(), given.brief());
  // A NaN in the given pose: once reported as kPointBehindCamera.
  Pose nan_pose = camera_pose();
  nan_pose.t.x() = std::numeric_limits<double>::quiet_NaN();
  const auto from_nan = estimator.estimate_from(camera, m, nan_pose);
  BOOST_TEST((from_nan.status == DepthStatus::kNonFiniteInitialPose), from_nan.brief());
  BOOST_TEST(from_nan.reason.find("NaN or infinite") != std::string::npos, from_nan.reason);
  BOOST_TEST(no_nan(from_nan));
  // A finite pixel of 1e200 px: its squared reprojection error overflows, TinySolver rejects every
  // step and stops at max_iterations, once reported as "hit max_iterations".
  FeatureMeasurement huge = m;
  huge.pixels.col(0) << 1e200, -1e200;
  const auto overflow = estimator.estimate_from(camera, huge, camera_pose());
  BOOST_TEST((overflow.status == DepthStatus::kNonFiniteResult), overflow.brief());
  BOOST_TEST(overflow.reason.find("NaN or infinite cost") != std::string::npos, overflow.reason);
  BOOST_TEST(no_nan(overflow));
}

BOOST_AUTO_TEST_SUITE_END()  // model_based_depth_estimator_test
