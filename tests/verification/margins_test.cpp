// Tests of wvs/verification/margins.hpp: the bisections stop at their resolution on the right side
// of a known threshold, and the margins of the delayed discrete loop e_{k+1} = e_k - lambda dt
// e_{k-d} (an exact interaction matrix, small errors, an image per control period) match the
// analytic limit lambda dt < 2 sin(pi / (2 (2 d + 1))).
#include "wvs/verification/margins.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(margins_test)

namespace {

// The analytic gain limit of the delayed loop, lambda dt < 2 sin(pi / (2 (2 d + 1))).
double analytic_max_lambda(int d, double dt) { return 2.0 * std::sin(std::numbers::pi / (2.0 * (2.0 * d + 1.0))) / dt; }

// The delayed loop of the file comment: classic IBVS with the current L and the true depths, no
// perturbation, a camera started 5 mm and 0.01 rad away from the reference (small errors), an
// image every control period.
wvs::Scenario delayed_loop() {
  wvs::Scenario s = wvs::load_scenario(std::filesystem::path(WVS_SOURCE_DIR) / "scenarios" / "paper-updated-L.yaml");
  s.perturbations.clear();
  s.duration = 10.0;
  s.dt = 0.01;
  s.lambda = 5.0;
  s.laws = {wvs::LawKind::kImageBased};
  s.cMo_initial = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.004, -0.003, 1.0),
                                                               Eigen::Vector3d(0.006, 0.005, -0.005));
  s.settling = {1e-6, 1e-6};  // the criterion is then 5 % of the initial deviation
  s.robot = wvs::RobotModel{};
  return s;
}

// The delayed loop at a gain of 30 1/s for 5 s, and options for a small map on `threads` threads.
wvs::Scenario short_delayed_loop(int latency_frames) {
  wvs::Scenario s = wvs::with_gain_and_latency(delayed_loop(), 30.0, latency_frames);
  s.duration = 5.0;
  return s;
}

wvs::MarginOptions small_map(int lambdas, int threads) {
  wvs::MarginOptions options;
  options.map_lambdas = lambdas;
  options.map_latencies = 3;
  options.max_latency_frames = 8;
  options.threads = threads;
  return options;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_gain_bisection_stops_at_its_resolution_around_the_threshold) {
  const double threshold = 3.7;
  for (const double start : {0.01, 1.0, 3.7, 50.0}) {
    for (const double resolution : {0.1, 0.01, 0.001}) {
      BOOST_TEST_CONTEXT("start " << start << ", resolution " << resolution) {
        const wvs::Bracket b = wvs::largest_stable_value([&](double x) { return x <= threshold; }, start, resolution, 4096.0);
        BOOST_TEST_REQUIRE(b.bounded());
        BOOST_TEST(b.stable <= threshold);
        BOOST_TEST(b.unstable > threshold);
        BOOST_TEST(b.unstable / b.stable <= 1.0 + resolution);
        // Doubling to bracket (at most log2(4096) = 12), then halving a factor of 2 in log.
        BOOST_TEST(b.evaluations <= 12 + 1 + static_cast<int>(std::ceil(std::log2(std::log(2.0) / std::log1p(resolution)))) + 1);
      }
    }
  }
  // Stable everywhere the search looks: no unstable bound, the last stable value is the end.
  const wvs::Bracket all = wvs::largest_stable_value([](double) { return true; }, 1.0, 0.01, 64.0);
  BOOST_TEST(!all.bounded());
  BOOST_TEST(all.stable == 64.0);
  const wvs::Bracket none = wvs::largest_stable_value([](double) { return false; }, 1.0, 0.01, 64.0);
  BOOST_TEST(std::isnan(none.stable));
  BOOST_CHECK_THROW(wvs::largest_stable_value([](double) { return true; }, 0.0, 0.01, 64.0), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(the_latency_bisection_finds_the_last_stable_whole_number) {
  for (const int start : {0, 5, 13, 14, 40}) {
    BOOST_TEST_CONTEXT("start " << start) {
      const wvs::IntegerBracket b = wvs::largest_stable_integer([](int d) { return d <= 13; }, start, 100);
      BOOST_TEST(b.stable == 13);
      BOOST_TEST(b.unstable == 14);
    }
  }
  BOOST_TEST(wvs::largest_stable_integer([](int) { return false; }, 3, 10).stable == -1);
  const wvs::IntegerBracket all = wvs::largest_stable_integer([](int) { return true; }, 0, 10);
  BOOST_TEST(!all.bounded());
  BOOST_TEST(all.stable == 10);
}

// The known answer: the gain margin at latencies 0, 1 and 2 frames and the latency margin at a
// fixed gain, from closed-loop runs, against z^{d+1} - z^d + lambda dt = 0 on the unit circle.
BOOST_AUTO_TEST_CASE(the_margins_of_the_delayed_loop_match_the_analytic_limit) {
  const wvs::Scenario base = delayed_loop();
  wvs::MarginOptions options;
  options.lambda_resolution = 0.01;
  options.map_lambdas = 2;
  options.map_latencies = 2;
  options.threads = 2;
  for (const int d : {0, 1, 2}) {
    BOOST_TEST_CONTEXT("latency " << d << " frames") {
      const wvs::Scenario s = wvs::with_gain_and_latency(base, base.lambda, d);
      options.max_latency_frames = d + 1;  // the latency search is not what this checks
      const wvs::MarginsResult r = wvs::compute_margins(s, options);
      const wvs::Bracket& gain = r.laws.at(0).gain;
      const double analytic = analytic_max_lambda(d, s.dt);
      BOOST_TEST_MESSAGE("d = " << d << ": max lambda " << gain.stable << " (unstable " << gain.unstable << "), analytic "
                                << analytic);
      BOOST_TEST_REQUIRE(gain.bounded());
      // Below the limit the slowest mode decays as |z|^k; within 1000 steps to 5 % needs |z| <
      // 0.997, which costs at most 2 % of the gain near the limit (d = 0: a < 1.997; d = 1:
      // |z| = sqrt(a), a < 0.994; d = 2 alike), plus the 1 % resolution; the loop is linear only
      // to first order in the 5 mm error, which moves the limit by far less.
      BOOST_TEST(gain.stable <= analytic * 1.005);
      BOOST_TEST(gain.unstable >= analytic * 0.97);
    }
  }
  // At lambda dt = 0.3 the analytic latency limit is 4 frames (2 sin(pi / 18) = 0.347 > 0.3 >
  // 2 sin(pi / 22) = 0.285).
  const wvs::Scenario s = wvs::with_gain_and_latency(base, 30.0, 0);
  options.max_latency_frames = 20;
  const wvs::MarginsResult r = wvs::compute_margins(s, options);
  BOOST_TEST(r.laws.at(0).latency.stable == 4);
  BOOST_TEST(r.laws.at(0).latency.unstable == 5);
}

BOOST_AUTO_TEST_CASE(the_map_covers_the_margins_and_says_which_runs_converge) {
  const wvs::Scenario s = short_delayed_loop(0);
  const wvs::MarginsResult r = wvs::compute_margins(s, small_map(4, 2));
  const wvs::LawMargins& m = r.laws.at(0);
  BOOST_TEST(m.map.size() == r.map_lambdas.size() * r.map_latencies.size());
  BOOST_TEST(r.map_lambdas.front() < m.gain.stable);
  BOOST_TEST(r.map_lambdas.back() > m.gain.unstable);
  bool some_stable = false, some_unstable = false;
  for (const wvs::MarginCell& c : m.map) {
    some_stable = some_stable || c.stable;
    some_unstable = some_unstable || !c.stable;
    // A cell beyond the analytic limit with a 5 % margin cannot converge.
    if (c.lambda * s.dt > 1.05 * analytic_max_lambda(c.latency_frames, 1.0)) BOOST_TEST(!c.stable);
  }
  BOOST_TEST(some_stable);
  BOOST_TEST(some_unstable);
}

// The runs are indices of wvs::run_indexed: one thread or two give the same margins and map, and
// the runs counted are the bisections' evaluations plus one per map cell.
BOOST_AUTO_TEST_CASE(the_margins_do_not_depend_on_the_threads_and_count_every_run) {
  const wvs::Scenario s = short_delayed_loop(1);
  const wvs::MarginsResult one = wvs::compute_margins(s, small_map(3, 1));
  const wvs::MarginsResult two = wvs::compute_margins(s, small_map(3, 2));
  const wvs::LawMargins& a = one.laws.at(0);
  const wvs::LawMargins& b = two.laws.at(0);
  BOOST_TEST(a.gain.stable == b.gain.stable);
  BOOST_TEST(a.gain.unstable == b.gain.unstable);
  BOOST_TEST(a.latency.stable == b.latency.stable);
  BOOST_TEST(a.latency.unstable == b.latency.unstable);
  BOOST_TEST(a.map.size() == b.map.size());
  for (std::size_t i = 0; i < a.map.size() && i < b.map.size(); ++i) {
    BOOST_TEST(a.map[i].lambda == b.map[i].lambda);
    BOOST_TEST(a.map[i].latency_frames == b.map[i].latency_frames);
    BOOST_TEST(a.map[i].stable == b.map[i].stable);
  }
  BOOST_TEST(one.runs == two.runs);
  BOOST_TEST(one.runs == a.gain.evaluations + a.latency.evaluations + static_cast<int>(a.map.size()));
  BOOST_TEST(a.gain.evaluations > 2);
}

BOOST_AUTO_TEST_CASE(bad_margin_options_name_the_field) {
  wvs::MarginOptions options;
  options.lambda_resolution = 0.0;
  BOOST_CHECK_THROW(options.validate(), wvs::InvalidInput);
  options = {};
  options.map_lambdas = 0;
  BOOST_CHECK_THROW(options.validate(), wvs::InvalidInput);
  options = {};
  options.converged_fraction = std::nan("");
  BOOST_CHECK_THROW(options.validate(), wvs::InvalidInput);
}

BOOST_AUTO_TEST_SUITE_END()  // margins_test
