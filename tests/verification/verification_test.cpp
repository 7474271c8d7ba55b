// Tests of wvs/verification/verification.hpp: each verdict can fail (a scenario built to break
// positivity, a point crossing the border fast), the closed-loop check is exact when L-hat is the
// true L, the exact law of Eq. (8) differs from Eq. (9) only where the weights change, and sweeps
// are reproducible with a seed whatever the number of threads.
#include "wvs/verification/verification.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(verification_test)

namespace fs = std::filesystem;

namespace {

wvs::Scenario shipped(const std::string& name) {
  return wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / (name + ".yaml"));
}

// A short version of a shipped scenario, with only the given laws (keeps the tests fast).
wvs::Scenario short_scenario(const std::string& name, std::vector<wvs::LawKind> laws, double duration = 3.0) {
  wvs::Scenario s = shipped(name);
  s.duration = duration;
  s.dt = 0.02;
  s.laws = std::move(laws);
  return s;
}

wvs::VerifyOptions no_exact() {
  wvs::VerifyOptions o;
  o.compare_exact_law = false;
  return o;
}

// The camera turned by `angle` about its optical axis from the reference pose.
wvs::Pose turned_about_optical_axis(const wvs::Scenario& s, double angle) {
  return wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, angle)) * s.cdMo;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(positivity)

BOOST_AUTO_TEST_CASE(a_large_rotation_about_the_optical_axis_with_L_desired_is_reported_as_failing) {
  // L-hat = L(s*, Z*) with the camera turned by 160 degrees: C W L (C W L-hat)^-1 has eigenvalues
  // near cos(160 deg) < 0 (the classic failure of IBVS with the desired interaction matrix).
  wvs::Scenario s = short_scenario("paper-constant-L", {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased}, 1.0);
  s.perturbations.clear();
  s.cMo_initial = turned_about_optical_axis(s, 160.0 * M_PI / 180.0);
  const wvs::Verification v = wvs::verify_scenario(s, no_exact());
  BOOST_TEST(!v.passed);
  for (const auto& law : v.laws) {
    BOOST_TEST_CONTEXT(wvs::law_name(law.kind)) {
      BOOST_TEST(!law.positive);
      BOOST_TEST(!law.passed);
      BOOST_TEST(law.closed_loop_min_eigenvalue.value < 0.0);
      BOOST_TEST_REQUIRE(!law.steps.empty());
      BOOST_TEST(law.steps[0].closed_loop_min_eigenvalue < 0.0);  // already at the start
      BOOST_TEST(law.reason.find("closed-loop") != std::string::npos, law.reason);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_small_rotation_about_the_optical_axis_with_L_desired_passes) {
  wvs::Scenario s = short_scenario("paper-constant-L", {wvs::LawKind::kImageBased}, 1.0);
  s.perturbations.clear();
  s.cMo_initial = turned_about_optical_axis(s, 20.0 * M_PI / 180.0);
  const wvs::Verification v = wvs::verify_scenario(s, no_exact());
  BOOST_TEST_REQUIRE(v.laws.size() == 1u);
  BOOST_TEST(v.laws[0].positive, "lambda_min = " << v.laws[0].closed_loop_min_eigenvalue.value);
  BOOST_TEST(v.passed, v.laws[0].reason);
}

BOOST_AUTO_TEST_CASE(a_threshold_above_the_worst_eigenvalue_fails_the_verdict) {
  wvs::Scenario s = short_scenario("paper-constant-L", {wvs::LawKind::kImageBased}, 1.0);
  s.perturbations.clear();
  s.cMo_initial = turned_about_optical_axis(s, 20.0 * M_PI / 180.0);
  wvs::VerifyOptions o = no_exact();
  const double worst = wvs::verify_scenario(s, o).laws[0].closed_loop_min_eigenvalue.value;
  o.thresholds.min_eigenvalue = worst + 1e-3;
  BOOST_TEST(!wvs::verify_scenario(s, o).passed);
}

BOOST_AUTO_TEST_CASE(the_closed_loop_matrix_is_the_identity_when_L_hat_is_the_true_L) {
  // paper-updated-L: current L with the true depths, no noise, so C W L (C W L-hat)^-1 = I.
  const wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased});
  const wvs::Verification v = wvs::verify_scenario(s, no_exact());
  for (const auto& law : v.laws) {
    BOOST_TEST_CONTEXT(wvs::law_name(law.kind)) {
      BOOST_TEST_REQUIRE(!law.steps.empty());
      for (const auto& c : law.steps)
        // Tolerance: rounding in a pseudo-inverse and a 6 x 6 inverse of condition ~1e2.
        BOOST_TEST(std::abs(c.closed_loop_min_eigenvalue - 1.0) < 1e-9, "at t = " << c.t << ": " << c.closed_loop_min_eigenvalue);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(weight_rate)

BOOST_AUTO_TEST_CASE(the_wdot_ratio_is_small_when_the_points_stay_near_the_centre) {
  // The object shrunk to a third around the optical axis and a push five times gentler: every
  // point stays within ~100 pixels of the centre, where the bell is flat.
  wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kWeightedImageBased});
  s.object_points *= 0.3;
  s.perturbations[0].twist *= 0.2;
  const wvs::Verification v = wvs::verify_scenario(s, no_exact());
  BOOST_TEST_MESSAGE("near the centre: worst W-dot ratio " << v.laws[0].wdot_ratio.value << " at t = " << v.laws[0].wdot_ratio.t);
  BOOST_TEST(v.laws[0].wdot_small);
  BOOST_TEST(v.laws[0].wdot_ratio.value < 0.01);  // ten times below the default threshold
}

BOOST_AUTO_TEST_CASE(the_wdot_ratio_is_large_when_a_point_crosses_the_border_fast) {
  // A push three times that of paper-updated-L, over half a second: P8 crosses the border fast.
  wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kWeightedImageBased});
  s.perturbations[0].start = 0.2;
  s.perturbations[0].duration = 0.5;
  s.perturbations[0].twist *= 3.0;
  const wvs::Verification v = wvs::verify_scenario(s, no_exact());
  BOOST_TEST_MESSAGE("fast crossing: worst W-dot ratio " << v.laws[0].wdot_ratio.value << " at t = " << v.laws[0].wdot_ratio.t);
  BOOST_TEST(!v.laws[0].wdot_small);
  BOOST_TEST(!v.passed);
  BOOST_TEST(v.laws[0].reason.find("W-dot") != std::string::npos, v.laws[0].reason);
}

BOOST_AUTO_TEST_CASE(the_unweighted_law_has_no_wdot_term) {
  const wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kImageBased});
  const wvs::Verification v = wvs::verify_scenario(s, no_exact());
  BOOST_TEST(v.laws[0].wdot_ratio.value == 0.0);  // W is 1 on every measured point: W-dot = 0
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(exact_law)

BOOST_AUTO_TEST_CASE(eq_8_differs_from_eq_9_where_the_weights_change) {
  const wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kWeightedImageBased});
  const wvs::Verification v = wvs::verify_scenario(s);
  BOOST_TEST_REQUIRE(v.laws[0].exact.has_value());
  const auto& cmp = *v.laws[0].exact;
  BOOST_TEST_MESSAGE("max gap " << cmp.max_velocity_gap << ", RMS " << cmp.rms_velocity_gap);
  BOOST_TEST(cmp.compared_steps == static_cast<int>(v.laws[0].steps.size()));
  BOOST_TEST(cmp.max_velocity_gap > 1e-5);
  // Before the push (t < 1 s) the camera rests at the reference: s = s*, so D v = 0 exactly.
  for (std::size_t k = 0; k < cmp.t.size() && cmp.t[k] < 0.99; ++k) BOOST_TEST(cmp.gap[k] == 0.0);
}

BOOST_AUTO_TEST_CASE(eq_8_is_eq_9_when_the_weights_are_flat) {
  // Image bounds so wide that the bell is flat over the object: W-dot = 0 up to ~1e-20.
  wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kWeightedImageBased});
  s.camera.bounds = {250.0 - 1e5, 250.0 + 1e5, 250.0 - 1e5, 250.0 + 1e5};
  const wvs::Verification v = wvs::verify_scenario(s);
  const auto& cmp = *v.laws[0].exact;
  // Tolerance: rounding of two least-squares solves per step, accumulated over 150 steps.
  BOOST_TEST(cmp.max_velocity_gap < 1e-12 * std::max(1.0, cmp.peak_velocity), "max gap " << cmp.max_velocity_gap);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(sweep)

wvs::SweepOptions small_sweep(int threads) {
  wvs::SweepOptions o;
  o.samples = 6;
  o.seed = 42;
  o.threads = threads;
  return o;
}

BOOST_AUTO_TEST_CASE(is_reproducible_with_a_seed_and_independent_of_the_thread_count) {
  const wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased}, 2.0);
  const wvs::SweepResult one = wvs::run_sweep(s, small_sweep(1));
  const wvs::SweepResult three = wvs::run_sweep(s, small_sweep(3));
  BOOST_TEST_REQUIRE(one.samples.size() == three.samples.size());
  for (std::size_t i = 0; i < one.samples.size(); ++i) {
    BOOST_TEST_CONTEXT("sample " << i) {
      BOOST_TEST(one.samples[i].variant.amplitude == three.samples[i].variant.amplitude);
      BOOST_TEST(one.samples[i].variant.lambda == three.samples[i].variant.lambda);
      BOOST_TEST_REQUIRE(one.samples[i].outcomes.size() == 2u);
      for (std::size_t l = 0; l < 2; ++l) {
        const auto& a = one.samples[i].outcomes[l];
        const auto& b = three.samples[i].outcomes[l];
        BOOST_TEST(a.positive == b.positive);
        BOOST_TEST(a.converged == b.converged);
        // Same computation on another thread: bit for bit.
        BOOST_TEST((a.final_error == b.final_error || (std::isnan(a.final_error) && std::isnan(b.final_error))));
        BOOST_TEST((a.min_eigenvalue == b.min_eigenvalue || (std::isnan(a.min_eigenvalue) && std::isnan(b.min_eigenvalue))));
      }
    }
  }
  for (std::size_t l = 0; l < 2; ++l) BOOST_TEST(one.overall[l].stable == three.overall[l].stable);
}

BOOST_AUTO_TEST_CASE(another_seed_draws_other_variants) {
  const wvs::Scenario s = shipped("paper-zoom");
  wvs::SweepOptions a = small_sweep(1), b = small_sweep(1);
  b.seed = 43;
  BOOST_TEST(wvs::draw_variant(s, a, 0).amplitude != wvs::draw_variant(s, b, 0).amplitude);
  BOOST_TEST(wvs::draw_variant(s, a, 0).amplitude == wvs::draw_variant(s, a, 0).amplitude);
  BOOST_TEST(wvs::draw_variant(s, a, 0).amplitude != wvs::draw_variant(s, a, 1).amplitude);
}

BOOST_AUTO_TEST_CASE(a_large_amplitude_is_less_stable_than_none) {
  // Variants at amplitude 0 (no push) all converge; amplitude up to 6 loses some of them.
  wvs::Scenario s = short_scenario("paper-updated-L", {wvs::LawKind::kImageBased}, 6.0);
  wvs::SweepOptions calm = small_sweep(2), wild = small_sweep(2);
  calm.max_amplitude = 0.0;
  calm.amplitude_bins = 1;
  BOOST_TEST(wvs::run_sweep(s, calm).overall[0].stable == 1.0);
  wild.max_amplitude = 8.0;
  wild.samples = 8;
  BOOST_TEST(wvs::run_sweep(s, wild).overall[0].stable < 1.0);
}

BOOST_AUTO_TEST_CASE(bad_options_name_the_field) {
  const wvs::Scenario s = shipped("paper-zoom");
  wvs::SweepOptions o;
  o.samples = 0;
  BOOST_CHECK_EXCEPTION(wvs::run_sweep(s, o), wvs::InvalidInput,
                        [](const wvs::InvalidInput& e) { return e.field() == "samples"; });
  wvs::VerifyOptions v;
  v.thresholds.max_wdot_ratio = -1.0;
  BOOST_CHECK_EXCEPTION(wvs::verify_scenario(s, v), wvs::InvalidInput,
                        [](const wvs::InvalidInput& e) { return e.field() == "max_wdot_ratio"; });
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(a_quantity_not_drawn_keeps_the_scenario_value_and_the_others_do_not_change) {
  const wvs::Scenario s = shipped("paper-zoom");
  wvs::SweepOptions drawn, fixed;
  fixed.draw_shape = false;
  fixed.draw_gain = false;
  for (int i = 0; i < 5; ++i) {
    const wvs::SweepVariant a = wvs::draw_variant(s, drawn, i), b = wvs::draw_variant(s, fixed, i);
    BOOST_TEST(b.n == s.shape.n);
    BOOST_TEST(b.m == s.shape.m);
    BOOST_TEST(b.lambda == s.lambda);
    BOOST_TEST(a.n != s.shape.n);  // negative control: drawn, it differs
    BOOST_TEST(b.amplitude == a.amplitude);
    BOOST_TEST(b.focal_scale == a.focal_scale);
  }
}

BOOST_AUTO_TEST_CASE(a_sweep_classifies_every_outcome) {
  wvs::Scenario s = shipped("paper-zoom");
  s.duration = 4.0;
  s.laws = {wvs::LawKind::kWeightedImageBased, wvs::LawKind::kGracefulWeightedImageBased};
  wvs::SweepOptions options;
  options.samples = 6;
  options.threads = 2;
  options.draw_shape = false;
  const wvs::SweepResult r = wvs::run_sweep(s, options);
  for (std::size_t l = 0; l < r.laws.size(); ++l) {
    int total = 0;
    for (int count : r.failures[l]) total += count;
    BOOST_TEST(total == options.samples);
    const int stable = r.failures[l][static_cast<std::size_t>(wvs::SweepFailure::kNone)];
    BOOST_TEST(stable == static_cast<int>(std::lround(r.overall[l].stable * options.samples)));
  }
  for (const wvs::SweepSample& sample : r.samples)
    for (const wvs::SweepOutcome& o : sample.outcomes)
      BOOST_TEST((o.failure == wvs::SweepFailure::kNone) == (o.positive && o.converged));
}

BOOST_AUTO_TEST_CASE(a_sweep_counts_the_runs_in_which_a_point_left_the_image) {
  // paper-constant-L's push carries P8 over the border at amplitude 1 (docs/arena.md); with no push
  // (amplitude 0) every point stays in view: the count is 0, and it is not 0 with the push
  // (the negative control that the field is computed, not left at its default).
  wvs::Scenario s = short_scenario("paper-constant-L", {wvs::LawKind::kImageBased, wvs::LawKind::kGracefulWeightedImageBased}, 4.0);
  wvs::SweepOptions calm, pushed;
  calm.samples = pushed.samples = 4;
  calm.threads = pushed.threads = 2;
  calm.max_amplitude = 0.0;
  calm.amplitude_bins = 1;
  const wvs::SweepResult none = wvs::run_sweep(s, calm);
  for (std::size_t l = 0; l < none.laws.size(); ++l) BOOST_TEST(none.overall[l].point_left == 0.0);
  pushed.draw_amplitude = false;  // amplitude 1: the scenario's own push
  pushed.draw_direction = false;
  pushed.draw_gain = false;
  const wvs::SweepResult some = wvs::run_sweep(s, pushed);
  const auto points = static_cast<int>(s.object_points.cols());
  for (std::size_t l = 0; l < some.laws.size(); ++l) {
    BOOST_TEST(some.overall[l].point_left == 1.0);
    int left = 0;
    for (const wvs::SweepSample& sample : some.samples) {
      const wvs::SweepOutcome& o = sample.outcomes[l];
      BOOST_TEST(o.point_left == (o.fewest_measured < points));
      BOOST_TEST(o.fewest_measured >= 0);
      left += o.point_left ? 1 : 0;
    }
    BOOST_TEST(left == static_cast<int>(std::lround(some.overall[l].point_left * pushed.samples)));
  }
}

BOOST_AUTO_TEST_SUITE_END()  // verification_test
