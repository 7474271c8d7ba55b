// Tests of the robot draws of wvs/verification/sweep.hpp (SweepOptions::max_latency_frames,
// lag_spread): a robot scenario's variants draw a latency and a lag scale within their ranges,
// the other draws are those of the same scenario without a robot, and a sweep of a robot scenario
// runs (kept apart from verification_test.cpp, which tests the rest of the sweep).
#include "wvs/verification/sweep.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <set>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(sweep_robot_test)

namespace {

wvs::Scenario robot_scenario() {
  return wvs::load_scenario(std::filesystem::path(WVS_SOURCE_DIR) / "scenarios" / "paper-robot-constant-L.yaml");
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_robot_scenario_draws_latency_and_lag_within_their_ranges) {
  const wvs::Scenario s = robot_scenario();
  BOOST_TEST_REQUIRE(s.robot.has_value());
  wvs::Scenario ideal = s;
  ideal.robot.reset();
  wvs::SweepOptions options;
  std::set<int> latencies;
  std::set<double> scales;
  for (int i = 0; i < 200; ++i) {
    const wvs::SweepVariant v = wvs::draw_variant(s, options, i);
    const wvs::SweepVariant w = wvs::draw_variant(ideal, options, i);
    // Default range 0 .. 2 d + 2 = 6 frames for the scenario's d = 2; lag in [1/2, 2].
    BOOST_TEST((v.latency_frames >= 0 && v.latency_frames <= 2 * s.robot->latency_frames + 2));
    BOOST_TEST((v.lag_scale >= 0.5 && v.lag_scale <= 2.0));
    latencies.insert(v.latency_frames);
    scales.insert(v.lag_scale);
    // The other draws do not move: the robot has a generator of its own.
    BOOST_TEST(v.amplitude == w.amplitude);
    BOOST_TEST(v.lambda == w.lambda);
    BOOST_TEST(v.n == w.n);
    // Without a robot nothing is drawn for it.
    BOOST_TEST(w.lag_scale == 1.0);
    const wvs::Scenario applied = wvs::apply_variant(s, v);
    BOOST_TEST(applied.robot->latency_frames == v.latency_frames);
    BOOST_TEST(applied.robot->time_constant(0) == s.robot->time_constant(0) * v.lag_scale);
    BOOST_TEST(!wvs::apply_variant(ideal, w).robot.has_value());
  }
  BOOST_TEST(latencies.size() == 7u);  // 200 draws over 7 values: every one appears
  BOOST_TEST(scales.size() == 200u);
}

BOOST_AUTO_TEST_CASE(a_sweep_of_a_robot_scenario_runs_and_bad_robot_options_are_named) {
  wvs::Scenario s = robot_scenario();
  s.laws = {wvs::LawKind::kImageBased};
  s.duration = 2.0;
  wvs::SweepOptions options;
  options.samples = 3;
  options.threads = 2;
  options.max_latency_frames = 3;
  const wvs::SweepResult r = wvs::run_sweep(s, options);
  BOOST_TEST(r.samples.size() == 3u);
  for (const auto& sample : r.samples) BOOST_TEST(sample.variant.latency_frames <= 3);
  options.lag_spread = 0.5;
  BOOST_CHECK_THROW(options.validate(), wvs::InvalidInput);
  options = {};
  options.max_latency_frames = -2;
  BOOST_CHECK_THROW(options.validate(), wvs::InvalidInput);
}

BOOST_AUTO_TEST_SUITE_END()  // sweep_robot_test
