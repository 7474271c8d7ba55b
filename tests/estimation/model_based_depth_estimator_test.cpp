// Tests of analysis/include/wvs/analysis/depth_estimation.hpp: both estimators recover the true
// depths without noise, report their error with noise, resist outliers with the robust loss, warm
// start faster than cold, and turn every bad input into an unusable result with its reason.
#include "wvs/analysis/depth_estimation.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "wvs/errors.hpp"

namespace {

using wvs::Camera;
using wvs::DepthStatus;
using wvs::FeatureMeasurement;
using wvs::Pose;

/// A non-planar object of 9 points, about 0.2 m across and 0.15 m deep (metres, object frame).
Eigen::Matrix3Xd object(int n = 9) {
  Eigen::Matrix3Xd o_P(3, 9);
  o_P << -0.10, 0.10, 0.10, -0.10, 0.00, 0.05, -0.06, 0.02, -0.08,  //
      -0.10, -0.10, 0.10, 0.10, 0.00, -0.03, 0.04, 0.08, -0.02,      //
      0.00, 0.05, 0.00, 0.05, 0.10, -0.05, -0.03, 0.08, 0.02;
  return o_P.leftCols(n);
}

Pose camera_pose() {
  return Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, 0.6), Eigen::Vector3d(0.1, -0.15, 0.2));
}

Eigen::VectorXd true_depths(const Pose& cMo, const Eigen::Matrix3Xd& o_P) {
  Eigen::VectorXd Z(o_P.cols());
  for (int i = 0; i < o_P.cols(); ++i) Z(i) = (cMo * o_P.col(i)).z();
  return Z;
}

/// Pixels of the points seen from cMo, with Gaussian noise of sigma pixels; unmeasured points NaN.
FeatureMeasurement measure(const Camera& camera, const Pose& cMo, const Eigen::Matrix3Xd& o_P, double sigma = 0.0,
                           std::mt19937* rng = nullptr) {
  const int n = static_cast<int>(o_P.cols());
  FeatureMeasurement m = FeatureMeasurement::of_size(n);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c_P = cMo * o_P.col(i);
    m.pixels.col(i) = camera.project(c_P);
    if (sigma > 0.0) m.pixels.col(i) += sigma * Eigen::Vector2d(noise(*rng), noise(*rng));
    m.measured(i) = true;
  }
  return m;
}

double max_relative_error(const Eigen::VectorXd& Z, const Eigen::VectorXd& Z_true) {
  return ((Z - Z_true).array() / Z_true.array()).abs().maxCoeff();
}

double rms_relative_error(const Eigen::VectorXd& Z, const Eigen::VectorXd& Z_true) {
  return std::sqrt(((Z - Z_true).array() / Z_true.array()).square().mean());
}

/// The camera translates sideways (1 cm per frame, 8 px of parallax at 0.6 m) and turns a little.
Pose trajectory(int k) {
  const Pose c0Mck = wvs::exp_se3((wvs::Vector6d() << 0.01, 0.004, 0.002, 0.002, -0.01, 0.003).finished() * k);
  return c0Mck.inverse() * camera_pose();
}

/// cprevMc between frames k-1 and k: the motion the commanded twist integrates to.
Pose motion(int k) { return trajectory(k - 1) * trajectory(k).inverse(); }

bool no_nan(const wvs::DepthEstimate& r) { return r.depths.allFinite(); }

}  // namespace

BOOST_AUTO_TEST_SUITE(model_based)

BOOST_AUTO_TEST_CASE(noise_free_depths_match_the_true_ones_for_6_to_9_points) {
  const Camera camera;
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
  const Camera camera;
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
  const Camera camera;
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
  const Camera camera;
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
  const Camera camera;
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
  const Camera camera;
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

BOOST_AUTO_TEST_CASE(warm_start_converges_in_fewer_iterations_than_cold) {
  const Camera camera;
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
    const auto w = warm.estimate(camera, m, &cprevMc);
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
  const Camera camera;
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
  const Camera camera;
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
  const Camera camera;
  const Eigen::Matrix3Xd o_P = object();
  // The object 0.6 m behind the camera: its points project through the centre onto the image.
  const Pose cMo_behind = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, -0.6),
                                                                 Eigen::Vector3d(0.1, -0.15, 0.2));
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
  const Camera camera;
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

BOOST_AUTO_TEST_SUITE(model_free)

BOOST_AUTO_TEST_CASE(noise_free_inverse_depths_match_the_true_depths) {
  const Camera camera;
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
  const Camera camera;
  const Eigen::Matrix3Xd o_P = object();
  auto error_for_window = [&](int window) {
    std::mt19937 rng(11);
    wvs::ModelFreeDepthOptions options;
    options.window = window;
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

BOOST_AUTO_TEST_CASE(standing_still_keeps_the_previous_depths_and_says_so) {
  const Camera camera;
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  wvs::ModelFreeDepthResult result;
  for (int k = 0; k < 4; ++k) result = estimator.estimate(camera, measure(camera, trajectory(k), o_P), motion(k));
  BOOST_TEST_REQUIRE(result.usable(), result.brief());
  // Now the camera stops: the window keeps frames 0..3 behind it, so move to a fresh estimator
  // window by standing still for longer than the window.
  for (int s = 0; s < 6; ++s) result = estimator.estimate(camera, measure(camera, trajectory(3), o_P), Pose::identity());
  BOOST_TEST((result.status == DepthStatus::kKeptPrevious), result.brief());
  BOOST_TEST(result.usable());
  BOOST_TEST(result.kept_previous);
  BOOST_TEST(result.baseline < 1e-12);  // standing still: the window has no translation at all
  BOOST_TEST(result.reason.find("no translation") != std::string::npos, result.reason);
  // The kept depths are the last estimate (exact here): 1e-6 relative as above.
  BOOST_TEST(max_relative_error(result.depths, true_depths(trajectory(3), o_P)) < 1e-6);
}

BOOST_AUTO_TEST_CASE(a_window_with_no_motion_and_nothing_to_keep_is_unusable) {
  const Camera camera;
  const Eigen::Matrix3Xd o_P = object();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  wvs::ModelFreeDepthResult result;
  for (int s = 0; s < 4; ++s) result = estimator.estimate(camera, measure(camera, camera_pose(), o_P), Pose::identity());
  BOOST_TEST((result.status == DepthStatus::kNoParallax), result.brief());
  BOOST_TEST(!result.usable());
  BOOST_TEST(!result.has_depth.any());
  BOOST_TEST(no_nan(result));
}

BOOST_AUTO_TEST_CASE(pure_rotation_gives_no_parallax) {
  const Camera camera;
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
  const Camera camera;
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
  const Camera camera;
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
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(fallback)

BOOST_AUTO_TEST_CASE(the_law_gets_estimated_then_last_good_then_reference_depths) {
  const Camera camera;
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
