#include "wvs/tuning/basin_tuning.hpp"

#include <boost/test/unit_test.hpp>
#include <filesystem>

#include "wvs/io/scenario_yaml.hpp"

BOOST_AUTO_TEST_SUITE(basin_tuning_test)

namespace {

namespace fs = std::filesystem;

wvs::Scenario paper_zoom() {
  return wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / "paper-zoom.yaml");
}

// Few variants and evaluations: the properties below hold for any count.
wvs::BasinTuningOptions small_options() {
  wvs::BasinTuningOptions o;
  o.sweep.samples = 6;
  o.sweep.threads = 2;
  o.max_evaluations = 5;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_candidate_meets_the_same_variants) {
  // Common random numbers: the sweep's draws do not depend on the candidate's n, m.
  const wvs::Scenario s = paper_zoom();
  wvs::SweepOptions sweep;
  sweep.samples = 5;
  std::vector<wvs::SweepVariant> seen[2];
  for (int c = 0; c < 2; ++c) {
    const double n = c == 0 ? 2.0 : 7.0;
    for (int i = 0; i < sweep.samples; ++i) {
      wvs::SweepVariant v = wvs::draw_variant(s, sweep, i);
      v.n = v.m = n;  // what evaluate_basin's adjust_variant does
      seen[c].push_back(v);
    }
  }
  for (int i = 0; i < sweep.samples; ++i) {
    BOOST_TEST(seen[0][i].amplitude == seen[1][i].amplitude);
    BOOST_TEST(seen[0][i].focal_scale == seen[1][i].focal_scale);
    BOOST_TEST(seen[0][i].lambda == seen[1][i].lambda);
    BOOST_TEST(seen[0][i].direction_rotation == seen[1][i].direction_rotation);
  }
}

BOOST_AUTO_TEST_CASE(the_objective_is_a_deterministic_function_of_the_candidate) {
  const wvs::Scenario s = paper_zoom();
  const wvs::BasinTuningOptions o = small_options();
  const wvs::BasinEvaluation a = wvs::evaluate_basin(s, o, 4.0, 4.0, s.lambda);
  wvs::BasinTuningOptions one_thread = o;
  one_thread.sweep.threads = 1;
  const wvs::BasinEvaluation b = wvs::evaluate_basin(s, one_thread, 4.0, 4.0, s.lambda);
  BOOST_TEST(a.stable_fraction == b.stable_fraction);
  BOOST_TEST(a.continuity_ratio == b.continuity_ratio);
  BOOST_TEST(a.objective == b.objective);
  // The shipped shape is continuous on the scenario (docs/simulate.md: ratio about 10).
  BOOST_TEST(a.continuous, "ratio " << a.continuity_ratio);
  BOOST_TEST(a.feasible);
  BOOST_TEST(a.objective == a.stable_fraction);
}

BOOST_AUTO_TEST_CASE(the_answer_is_the_best_feasible_evaluation_and_meets_eq2) {
  const wvs::Scenario s = paper_zoom();
  wvs::BasinTuningOptions o = small_options();
  o.eq2 = wvs::TuningProblem{};  // the paper's alpha = 0.1, beta = 0.2 on 500 px
  const wvs::BasinTuningResult r = wvs::tune_basin(s, o);
  BOOST_REQUIRE(r.usable);
  BOOST_TEST(r.evaluations.size() <= static_cast<std::size_t>(o.max_evaluations));
  BOOST_TEST(wvs::check(*o.eq2, r.best.n, r.best.m).satisfies, "n " << r.best.n << ", m " << r.best.m);
  for (const wvs::BasinEvaluation& e : r.evaluations) {
    if (e.feasible) BOOST_TEST(e.objective <= r.best.objective);
    if (!e.feasible) BOOST_TEST(e.objective < 0.0);  // below every feasible candidate
    BOOST_TEST(e.n >= o.min_order);
    BOOST_TEST(e.n <= o.max_order);
  }
  // n = m = 4, the scenario's shape and the exact pair: candidates too, so the answer is at least
  // each feasible one; the exact pair is on Eq. (2)'s boundary and reads as meeting it.
  BOOST_REQUIRE(r.references.size() == 3u);
  for (const wvs::BasinEvaluation& e : r.references)
    if (e.feasible) BOOST_TEST(e.objective <= r.best.objective, e.label);
  BOOST_TEST(r.references.at(2).label == "exact Eq. (2) pair");
  BOOST_TEST(r.references.at(2).satisfies_eq2.value_or(false));
}

BOOST_AUTO_TEST_CASE(a_continuity_bar_no_law_meets_leaves_no_answer) {
  // Negative control of the constraint: the dt : dt/10 ratio of a continuous law is about 10.
  const wvs::Scenario s = paper_zoom();
  wvs::BasinTuningOptions o = small_options();
  o.min_continuity_ratio = 1e6;
  o.max_evaluations = 3;
  const wvs::BasinTuningResult r = wvs::tune_basin(s, o);
  BOOST_TEST(!r.usable);
  for (const wvs::BasinEvaluation& e : r.evaluations) BOOST_TEST(!e.feasible);
  BOOST_TEST(r.message.find("continuity") != std::string::npos, r.message);
}

BOOST_AUTO_TEST_CASE(bad_options_are_refused_by_name) {
  const wvs::Scenario s = paper_zoom();
  auto field_of = [&](const wvs::BasinTuningOptions& o) -> std::string {
    try {
      wvs::tune_basin(s, o);
    } catch (const wvs::InvalidInput& e) {
      return e.field();
    }
    return "accepted";
  };
  wvs::BasinTuningOptions o = small_options();
  o.law = wvs::LawKind::kImageBased;  // no weights to tune
  BOOST_TEST(field_of(o) == "law");
  o = small_options();
  o.max_order = 0.5;
  BOOST_TEST(field_of(o) == "min_order");
  o = small_options();
  o.max_evaluations = 0;
  BOOST_TEST(field_of(o) == "max_evaluations");
  o = small_options();
  o.sweep.samples = 0;
  BOOST_TEST(field_of(o) == "samples");
  o = small_options();
  o.holdout_seed = o.sweep.seed;  // "held out" variants the choice saw
  BOOST_TEST(field_of(o) == "holdout_seed");
}

// The exact sign test against binomial tails computed by hand.
BOOST_AUTO_TEST_CASE(the_sign_test_is_the_exact_binomial_tail) {
  BOOST_TEST(wvs::sign_test_p_value(0, 0) == 1.0);
  BOOST_TEST(wvs::sign_test_p_value(3, 3) == 1.0);
  BOOST_TEST(std::abs(wvs::sign_test_p_value(5, 0) - 2.0 / 32.0) < 1e-15);
  BOOST_TEST(std::abs(wvs::sign_test_p_value(0, 13) - 2.0 / 8192.0) < 1e-15);
  // n = 10, k = 2: 2 (1 + 10 + 45) / 1024.
  BOOST_TEST(std::abs(wvs::sign_test_p_value(8, 2) - 112.0 / 1024.0) < 1e-14);
  BOOST_TEST(wvs::sign_test_p_value(8, 2) == wvs::sign_test_p_value(2, 8));
  BOOST_CHECK_THROW(wvs::sign_test_p_value(-1, 2), wvs::InvalidInput);
}

// With a held-out seed the answer and each reference are run again on other variants: the counts
// are those of sweeps run directly with that seed, and the answer's are the same in every comparison.
BOOST_AUTO_TEST_CASE(the_held_out_comparison_counts_the_variants_of_the_other_seed) {
  const wvs::Scenario s = paper_zoom();
  wvs::BasinTuningOptions o = small_options();
  o.sweep.samples = 8;
  o.holdout_seed = 7;
  const wvs::BasinTuningResult r = wvs::tune_basin(s, o);
  BOOST_REQUIRE(r.usable);
  BOOST_REQUIRE(r.holdout.size() == r.references.size());
  BOOST_TEST(r.holdout_seed == 7u);
  for (std::size_t k = 0; k < r.holdout.size(); ++k) {
    const wvs::HoldoutComparison& c = r.holdout[k];
    const wvs::BasinEvaluation& ref = r.references[k];
    BOOST_TEST(c.reference == ref.label);
    BOOST_TEST(c.answer_stable_fraction == r.holdout.front().answer_stable_fraction);
    // gained - lost is the difference of the stable counts, each at most the number of variants.
    BOOST_TEST(c.gained - c.lost ==
               static_cast<int>(std::lround(8.0 * (c.answer_stable_fraction - c.reference_stable_fraction))));
    BOOST_TEST(c.gained + c.lost <= 8);
    BOOST_TEST(c.p_value == wvs::sign_test_p_value(c.gained, c.lost));
    // The reference's held-out fraction is that of its own sweep with the held-out seed.
    wvs::BasinTuningOptions held = o;
    held.sweep.seed = 7;
    held.holdout_seed.reset();
    BOOST_TEST(c.reference_stable_fraction == wvs::evaluate_basin(s, held, ref.n, ref.m, ref.lambda).stable_fraction);
  }
}

BOOST_AUTO_TEST_SUITE_END()  // basin_tuning_test
