// Tests of wvs/simulation/depth_source.hpp: the simulator's estimated depth sources
// (control.depth: model_based | model_free) keep the weighted law converging and continuous in
// paper-updated-L, and hand it finite depths at every step.
#include "wvs/simulation/depth_source.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/simulator.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(depth_source_test)

namespace fs = std::filesystem;

namespace {

wvs::Scenario paper_updated_L() {
  return wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / "paper-updated-L.yaml");
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_scenario_option_names_both_estimators) {
  std::string text = "dt: 0.01\nduration: 1\ncamera: {fx: 500, width: 500, height: 500}\nobject:\n  points: [[-0.1,-0.1,0],[0.1,-0.1,0],[0.1,0.1,0],[-0.1,0.1,0.1]]\n"
                     "reference_pose: {translation: [0, 0, 1.0], rotation_vector: [0, 0, 0]}\n"
                     "control: {depth: model_free}\n";
  BOOST_TEST((wvs::parse_scenario(text).depth == wvs::DepthSource::kModelFree));
  text.replace(text.find("model_free"), 10, "model_based");
  BOOST_TEST((wvs::parse_scenario(text).depth == wvs::DepthSource::kModelBased));
}

BOOST_AUTO_TEST_CASE(the_weighted_law_with_estimated_depths_converges_in_paper_updated_L) {
  const wvs::Scenario base = paper_updated_L();
  wvs::Scenario with_true = base;
  with_true.noise.sigma = 0.5;  // pixels: the estimators must cope with noise, not only exact pixels
  const wvs::LawRun truth = wvs::simulate_law(with_true, wvs::LawKind::kWeightedImageBased);
  for (auto source : {wvs::DepthSource::kModelBased, wvs::DepthSource::kModelFree}) {
    wvs::Scenario s = base;
    s.depth = source;
    s.noise.sigma = 0.5;  // the same noise (same seed) as the true-depth run
    auto counters = std::make_shared<wvs::DepthSourceCounters>();
    wvs::SimulationOptions options;
    bool finite = true;
    options.observer = [&](const wvs::StepView& view) {
      for (int i = 0; i < view.measurement.depths.size(); ++i)
        if (view.measurement.measured(i) && !(std::isfinite(view.measurement.depths(i)) && view.measurement.depths(i) > 0.0))
          finite = false;
    };
    // The factory the simulator would build itself, with counters to look at.
    s.depth = wvs::DepthSource::kEstimator;
    options.depth_estimator = [&](const wvs::Scenario& scenario, wvs::LawKind) {
      return wvs::make_depth_estimator(scenario, source, {}, wvs::simulator_model_free_options(), counters);
    };
    const wvs::LawRun run = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased, options);
    BOOST_TEST_INFO((source == wvs::DepthSource::kModelBased ? "model_based" : "model_free")
                    << ": final error " << run.final_error << " (true depths: " << truth.final_error << "), "
                    << counters->usable << " usable of " << counters->steps << ", last reason: " << counters->last_reason);
    BOOST_TEST_REQUIRE(run.completed, run.stop_reason);
    BOOST_TEST(finite);
    BOOST_TEST(counters->steps == run.steps);
    if (source == wvs::DepthSource::kModelBased) BOOST_TEST(counters->usable == counters->steps);
    // paper-updated-L's perturbation is a rotation: the model-free source sees (almost) no
    // parallax, says so, and the law runs on the fallback's reference depths, exact at the goal.
    if (source == wvs::DepthSource::kModelFree) BOOST_TEST(counters->reference_steps > 0);
    // Converges as with the true depths: the final feature error within 1.5x the true-depth run's
    // with the same noise (its floor: the noise, ~1e-3 in normalized coordinates).
    BOOST_TEST(run.final_error < 1.5 * truth.final_error, run.final_error << " vs " << truth.final_error);
    // As continuous: the largest step change of v_c (set by the noise) within 1.5x the true-depth run's.
    BOOST_TEST(run.max_step_change < 1.5 * truth.max_step_change,
               run.max_step_change << " vs " << truth.max_step_change);
    BOOST_TEST_MESSAGE("final error " << run.final_error << " vs " << truth.final_error << ", max step change "
                                      << run.max_step_change << " vs " << truth.max_step_change << ", usable "
                                      << counters->usable << "/" << counters->steps << ", last reason: "
                                      << counters->last_reason);
  }
}

BOOST_AUTO_TEST_CASE(the_simulator_builds_the_estimator_itself_from_the_scenario_option) {
  wvs::Scenario s = paper_updated_L();
  s.duration = 1.0;
  s.depth = wvs::DepthSource::kModelBased;
  const wvs::LawRun run = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased);
  BOOST_TEST(run.completed, run.stop_reason);
}

BOOST_AUTO_TEST_CASE(other_sources_are_refused) {
  BOOST_CHECK_THROW(wvs::make_depth_estimator(paper_updated_L(), wvs::DepthSource::kTrue), wvs::InvalidInput);
}

BOOST_AUTO_TEST_SUITE_END()  // depth_source_test
