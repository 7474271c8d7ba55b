// Tests of wvs/simulation/robot.hpp: the actuator follows the command exactly without lag or
// limits, lags as a first-order system, and never exceeds its limits; the camera takes an image
// every camera period, hands the law the image of d frames ago, rounds, adds seeded noise and
// loses points at the given rate; bad settings name their field.
#include "wvs/simulation/robot.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(robot_test)

namespace {

wvs::Camera camera_500() {
  wvs::Camera camera;
  camera.intrinsics = {500.0, 500.0, 0.0, 250.0, 250.0};
  camera.bounds = {0.0, 500.0, 0.0, 500.0};
  return camera;
}

// n points 1 m in front of the camera, spread over the middle of the image.
Eigen::Matrix3Xd points_in_front(int n) {
  Eigen::Matrix3Xd c_P(3, n);
  for (int i = 0; i < n; ++i) c_P.col(i) = Eigen::Vector3d(-0.2 + 0.4 * i / std::max(1, n - 1), 0.1 * std::sin(i), 1.0);
  return c_P;
}

void check_refused(const wvs::RobotModel& model, const std::string& field, double dt = 0.01) {
  try {
    model.validate(dt);
    BOOST_ERROR("expected wvs::InvalidInput naming '" << field << "'");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST_MESSAGE("message: " << e.what());
    BOOST_CHECK_MESSAGE(e.field().rfind(field, 0) == 0, "expected field '" << field << "', got '" << e.field() << "'");
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(without_lag_or_limits_the_actuator_applies_the_command_exactly) {
  wvs::RobotActuator actuator(wvs::RobotModel{}, 0.01);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 10.0);
  for (int k = 0; k < 100; ++k) {
    wvs::Vector6d u;
    for (int j = 0; j < 6; ++j) u(j) = g(rng);
    // Bit for bit: the ideal loop is reproduced exactly.
    BOOST_TEST((actuator.step(u).array() == u.array()).all());
  }
}

BOOST_AUTO_TEST_CASE(a_first_order_lag_reaches_one_minus_one_over_e_after_one_time_constant) {
  wvs::RobotModel model;
  model.time_constant = wvs::Vector6d::Constant(0.1);
  model.time_constant(5) = 0.0;  // this axis follows at once
  wvs::RobotActuator actuator(model, 0.01);
  const wvs::Vector6d u = wvs::Vector6d::Ones();
  for (int k = 0; k < 10; ++k) actuator.step(u);
  // The exact discretisation: a_10 = 1 - exp(-10 dt / tau) = 1 - 1/e; 1e-12 is far above the
  // rounding of ten products (1e-15) and far below any other discretisation (Euler is off by 2e-2).
  for (int j = 0; j < 5; ++j) BOOST_TEST(std::abs(actuator.applied()(j) - (1.0 - std::exp(-1.0))) < 1e-12);
  BOOST_TEST(actuator.applied()(5) == 1.0);
}

BOOST_AUTO_TEST_CASE(the_applied_twist_respects_the_velocity_and_acceleration_limits) {
  const double dt = 0.01;
  wvs::RobotModel model;
  model.time_constant = wvs::Vector6d::Constant(0.02);
  model.max_velocity << 0.1, 0.1, 0.2, 0.3, 0.3, 0.5;
  model.max_acceleration << 1.0, 1.0, 2.0, 3.0, 3.0, 5.0;
  wvs::RobotActuator limited(model, dt);
  wvs::RobotModel free_model = model;
  free_model.max_velocity.setConstant(std::numeric_limits<double>::infinity());
  free_model.max_acceleration.setConstant(std::numeric_limits<double>::infinity());
  wvs::RobotActuator free(free_model, dt);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  wvs::Vector6d previous = wvs::Vector6d::Zero(), free_previous = wvs::Vector6d::Zero();
  bool free_exceeds = false;
  for (int k = 0; k < 500; ++k) {
    wvs::Vector6d u;
    for (int j = 0; j < 6; ++j) u(j) = g(rng);
    const wvs::Vector6d a = limited.step(u);
    const wvs::Vector6d a_free = free.step(u);
    for (int j = 0; j < 6; ++j) {
      BOOST_TEST(std::abs(a(j)) <= model.max_velocity(j));
      // 1e-15 relative: the clamp bound previous +- a_max dt is itself rounded once.
      BOOST_TEST(std::abs(a(j) - previous(j)) <= model.max_acceleration(j) * dt * (1.0 + 1e-15) + 1e-17);
      free_exceeds = free_exceeds || std::abs(a_free(j)) > model.max_velocity(j) ||
                     std::abs(a_free(j) - free_previous(j)) > model.max_acceleration(j) * dt;
    }
    previous = a;
    free_previous = a_free;
  }
  // Negative control: the same commands without limits do exceed them, so the checks above bite.
  BOOST_TEST(free_exceeds);
}

BOOST_AUTO_TEST_CASE(the_camera_takes_an_image_every_period_and_the_law_reads_it_d_frames_late) {
  wvs::RobotModel model;
  model.camera_period = 0.04;  // 4 control steps of 0.01 s
  model.latency_frames = 2;
  wvs::RobotCamera camera(model, 0.01, 3);
  const Eigen::Matrix3Xd c_P = points_in_front(3);
  for (long k = 0; k < 40; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    BOOST_TEST(camera.captures_at(k) == (k % 4 == 0));
    if (camera.captures_at(k)) camera.capture(k, t, camera_500(), c_P);
    const long latest = k / 4;
    // Image j - d, and image 0 until there is one that old.
    BOOST_TEST(camera.delayed().index == std::max<long>(latest - 2, 0));
    BOOST_TEST(std::abs(camera.delayed().t - 0.04 * static_cast<double>(camera.delayed().index)) < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(a_camera_period_that_is_not_a_multiple_of_the_control_period_is_refused) {
  wvs::RobotModel model;
  model.camera_period = 0.035;
  check_refused(model, "robot.camera_period");
  model.camera_period = 0.005;  // faster than the control: refused too
  check_refused(model, "robot.camera_period");
  model.camera_period = 1e300;  // a whole multiple, but beyond any long: refused before the conversion
  check_refused(model, "robot.camera_period");
  model.camera_period = 0.03;  // 3 dt, up to the rounding of 0.03 / 0.01
  BOOST_TEST(model.frame_steps(0.01) == 3);
}

BOOST_AUTO_TEST_CASE(rounded_pixels_are_whole_numbers_and_noise_has_the_given_sigma) {
  wvs::RobotModel model;
  model.pixel_noise = 0.7;
  model.seed = 11;
  wvs::RobotCamera noisy(model, 0.01, 8);
  model.round_pixels = true;
  wvs::RobotCamera rounded(model, 0.01, 8);
  const Eigen::Matrix3Xd c_P = points_in_front(8);
  const wvs::Camera cam = camera_500();
  double sum = 0.0, sum_sq = 0.0;
  int count = 0;
  for (long k = 0; k < 500; ++k) {
    const wvs::FeatureMeasurement& m = noisy.capture(k, 0.01 * static_cast<double>(k), cam, c_P).measurement;
    const wvs::FeatureMeasurement& r = rounded.capture(k, 0.01 * static_cast<double>(k), cam, c_P).measurement;
    for (int i = 0; i < 8; ++i) {
      BOOST_REQUIRE(m.measured(i));
      const Eigen::Vector2d e = m.pixels.col(i) - cam.project(c_P.col(i));
      sum += e.sum();
      sum_sq += e.squaredNorm();
      count += 2;
      BOOST_TEST((r.pixels.col(i).array() == r.pixels.col(i).array().round()).all());
      // Same seed, same draws: the rounded pixel is the noisy one rounded.
      BOOST_TEST((r.pixels.col(i).array() == m.pixels.col(i).array().round()).all());
    }
  }
  const double mean = sum / count, sigma = std::sqrt(sum_sq / count - mean * mean);
  // 8000 draws: the standard error of sigma is 0.7 / sqrt(2 * 8000) = 0.0055, of the mean 0.0078;
  // 0.03 is four of them and more.
  BOOST_TEST(std::abs(sigma - 0.7) < 0.03);
  BOOST_TEST(std::abs(mean) < 0.03);
}

BOOST_AUTO_TEST_CASE(the_tracker_loses_points_at_the_given_rate_and_a_lost_point_is_not_measured) {
  wvs::RobotModel model;
  model.dropout_probability = 0.1;
  model.seed = 4;
  wvs::RobotCamera camera(model, 0.01, 8);
  wvs::RobotCamera same(model, 0.01, 8);
  model.seed = 5;
  wvs::RobotCamera other(model, 0.01, 8);
  const Eigen::Matrix3Xd c_P = points_in_front(8);
  int lost = 0, differs = 0;
  for (long k = 0; k < 1000; ++k) {
    const wvs::FeatureMeasurement& m = camera.capture(k, 0.01 * static_cast<double>(k), camera_500(), c_P).measurement;
    const wvs::FeatureMeasurement& m_same = same.capture(k, 0.01 * static_cast<double>(k), camera_500(), c_P).measurement;
    const wvs::FeatureMeasurement& m_other = other.capture(k, 0.01 * static_cast<double>(k), camera_500(), c_P).measurement;
    for (int i = 0; i < 8; ++i) {
      BOOST_TEST(m.measured(i) == !camera.dropped(i));
      if (camera.dropped(i)) {
        ++lost;
        BOOST_TEST(std::isnan(m.pixels(0, i)));
      }
      BOOST_TEST(m_same.measured(i) == m.measured(i));  // seeded: reproducible
      differs += m_other.measured(i) != m.measured(i) ? 1 : 0;
    }
  }
  // 8000 draws at p = 0.1: 800 +- 27 (one sigma); 120 is more than four sigma.
  BOOST_TEST(std::abs(lost - 800) < 120);
  BOOST_TEST(differs > 0);  // another seed loses other points
}

BOOST_AUTO_TEST_CASE(bad_robot_settings_name_their_field) {
  wvs::RobotModel model;
  model.latency_frames = -1;
  check_refused(model, "robot.latency_frames");
  model = {};
  model.time_constant(2) = std::nan("");
  check_refused(model, "robot.time_constant[2]");
  model = {};
  model.max_velocity(4) = 0.0;
  check_refused(model, "robot.max_velocity[4]");
  model = {};
  model.max_acceleration(0) = -1.0;
  check_refused(model, "robot.max_acceleration[0]");
  model = {};
  model.pixel_noise = -0.1;
  check_refused(model, "robot.pixel_noise");
  model = {};
  model.dropout_probability = 1.0;  // every point lost in every image: the loop could never run
  check_refused(model, "robot.dropout_probability");
  model = {};
  model.camera_period = -0.04;
  check_refused(model, "robot.camera_period");
  BOOST_CHECK_NO_THROW(wvs::RobotModel{}.validate(0.01));
}

BOOST_AUTO_TEST_SUITE_END()  // robot_test
