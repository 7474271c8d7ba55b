// Tests of wvs/verification/sweep_replay.hpp: a replayed variant is the sweep's run (its outcome,
// final error and steps equal to what the sweep recorded for that sample), another index or another
// seed is not, the draw flags and SweepOptions::adjust_variant are those of the sweep, the plotted
// run of `wvs simulate`'s experiment is the same run, and a bad index is refused by name.
#include "wvs/verification/sweep_replay.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>

#include "wvs/errors.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/verification/sweep.hpp"

BOOST_AUTO_TEST_SUITE(sweep_replay_test)

namespace fs = std::filesystem;

namespace {

// paper-zoom, 4 s at dt = 0.02 s: the larger pushes of the sweep lose points within it, so the
// outcomes differ from sample to sample (some stop, some converge), and each run is short.
wvs::Scenario short_zoom(std::vector<wvs::LawKind> laws) {
  wvs::Scenario s = wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / "paper-zoom.yaml");
  s.duration = 4.0;
  s.dt = 0.02;
  s.laws = std::move(laws);
  return s;
}

// The sweep of docs/verify.md in small: the shape fixed, everything else drawn.
wvs::SweepOptions small_sweep() {
  wvs::SweepOptions o;
  o.samples = 8;
  o.seed = 1;
  o.threads = 2;
  o.draw_shape = false;
  return o;
}

bool same_number(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Every field sweep.csv records for one law and sample.
void require_same_outcome(const wvs::SweepOutcome& replayed, const wvs::SweepOutcome& recorded) {
  BOOST_TEST(wvs::failure_name(replayed.failure) == wvs::failure_name(recorded.failure));
  BOOST_TEST(replayed.completed == recorded.completed);
  BOOST_TEST(replayed.positive == recorded.positive);
  BOOST_TEST(replayed.converged == recorded.converged);
  BOOST_TEST(replayed.steps == recorded.steps);
  BOOST_TEST(replayed.stop_reason == recorded.stop_reason);
  BOOST_TEST(replayed.fewest_measured == recorded.fewest_measured);
  BOOST_TEST(replayed.point_left == recorded.point_left);
  // Bit for bit: the same run, not a close one.
  BOOST_TEST(same_number(replayed.final_error, recorded.final_error),
             "final error " << replayed.final_error << " against " << recorded.final_error);
  BOOST_TEST(same_number(replayed.min_eigenvalue, recorded.min_eigenvalue),
             "min eigenvalue " << replayed.min_eigenvalue << " against " << recorded.min_eigenvalue);
}

const std::vector<wvs::LawKind> kLaws = {wvs::LawKind::kImageBased, wvs::LawKind::kGracefulWeightedImageBased,
                                         wvs::LawKind::kGracefulWeightedInvariant};

}  // namespace

BOOST_AUTO_TEST_CASE(a_replay_reproduces_the_outcome_the_sweep_recorded_for_every_sample) {
  const wvs::Scenario s = short_zoom(kLaws);
  const wvs::SweepOptions options = small_sweep();
  const wvs::SweepResult sweep = wvs::run_sweep(s, options);
  int failures = 0;
  for (int i = 0; i < options.samples; ++i) {
    const wvs::SweepReplay replay = wvs::replay_sweep_variant(s, options, i);
    BOOST_TEST_CONTEXT("sample " << i) {
      BOOST_TEST(replay.variant.index == i);
      BOOST_TEST(replay.variant.amplitude == sweep.samples[i].variant.amplitude);
      BOOST_TEST(replay.variant.lambda == sweep.samples[i].variant.lambda);
      BOOST_TEST_REQUIRE(replay.laws.size() == kLaws.size());
      for (std::size_t l = 0; l < kLaws.size(); ++l) {
        BOOST_TEST_CONTEXT(wvs::law_name(kLaws[l])) {
          require_same_outcome(replay.laws[l].outcome, sweep.samples[i].outcomes[l]);
          // One recorded step per control step computed.
          BOOST_TEST(static_cast<int>(replay.laws[l].steps.size()) == replay.laws[l].outcome.steps);
          failures += replay.laws[l].outcome.failure != wvs::SweepFailure::kNone ? 1 : 0;
        }
      }
    }
  }
  // The samples must include failures, or the test would not show that a failure replays.
  BOOST_TEST(failures > 0);
}

BOOST_AUTO_TEST_CASE(another_index_or_another_seed_replays_another_run) {
  const wvs::Scenario s = short_zoom({wvs::LawKind::kGracefulWeightedImageBased});
  const wvs::SweepOptions options = small_sweep();
  const wvs::SweepReplay a = wvs::replay_sweep_variant(s, options, 3);
  const wvs::SweepReplay b = wvs::replay_sweep_variant(s, options, 4);
  wvs::SweepOptions other_seed = options;
  other_seed.seed = 2;
  const wvs::SweepReplay c = wvs::replay_sweep_variant(s, other_seed, 3);
  // Negative controls of the test above: its equalities would hold for any two runs otherwise.
  BOOST_TEST(a.laws[0].outcome.final_error != b.laws[0].outcome.final_error);
  BOOST_TEST(a.laws[0].outcome.final_error != c.laws[0].outcome.final_error);
  BOOST_TEST(a.variant.amplitude != c.variant.amplitude);
}

BOOST_AUTO_TEST_CASE(a_replay_draws_with_the_sweeps_flags_and_adjustment) {
  const wvs::Scenario s = short_zoom({wvs::LawKind::kGracefulWeightedImageBased});
  wvs::SweepOptions options = small_sweep();
  options.draw_gain = false;
  options.adjust_variant = [](wvs::SweepVariant& v) { v.n = v.m = 5.0; };
  const wvs::SweepReplay replay = wvs::replay_sweep_variant(s, options, 2);
  BOOST_TEST(replay.scenario.lambda == s.lambda);
  BOOST_TEST(replay.scenario.shape.n == 5.0);
  BOOST_TEST(replay.scenario.shape.m == 5.0);
  const wvs::SweepResult sweep = wvs::run_sweep(s, options);
  require_same_outcome(replay.laws[0].outcome, sweep.samples[2].outcomes[0]);
  // Negative control: without the adjustment the same index runs another shape, another run.
  options.adjust_variant = nullptr;
  BOOST_TEST(wvs::replay_sweep_variant(s, options, 2).laws[0].outcome.final_error != replay.laws[0].outcome.final_error);
}

BOOST_AUTO_TEST_CASE(the_experiment_on_the_real_time_path_is_the_sweeps_run) {
  // What `wvs verify --sweep --replay` plots: run_experiment on the replayed scenario.
  const wvs::Scenario s = short_zoom(kLaws);
  const wvs::SweepOptions options = small_sweep();
  for (int i : {1, 5}) {
    const wvs::SweepReplay replay = wvs::replay_sweep_variant(s, options, i);
    wvs::ExperimentOptions eo;
    eo.continuity = false;
    eo.full_diagnostics = false;
    const wvs::Experiment e = wvs::run_experiment(replay.scenario, eo);
    for (std::size_t l = 0; l < kLaws.size(); ++l) {
      BOOST_TEST_CONTEXT("sample " << i << ", " << wvs::law_name(kLaws[l])) {
        BOOST_TEST(e.runs[l].steps == replay.laws[l].outcome.steps);
        BOOST_TEST(e.runs[l].stop_reason == replay.laws[l].outcome.stop_reason);
        BOOST_TEST(same_number(e.runs[l].final_error, replay.laws[l].outcome.final_error));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(an_index_outside_the_sweep_is_refused_by_name) {
  const wvs::Scenario s = short_zoom({wvs::LawKind::kImageBased});
  const wvs::SweepOptions options = small_sweep();
  for (int bad : {-1, options.samples})
    BOOST_CHECK_EXCEPTION(wvs::replay_sweep_variant(s, options, bad), wvs::InvalidInput,
                          [](const wvs::InvalidInput& e) { return e.field() == "index"; });
  BOOST_CHECK_NO_THROW(wvs::replay_sweep_variant(s, options, options.samples - 1));
}

BOOST_AUTO_TEST_SUITE_END()  // sweep_replay_test
