// Times wvs/simulation/simulator.hpp: one law through a whole shipped scenario (no CSV, no plots).
#include "wvs/simulation/simulator.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>


namespace {

// The source tree, from this file's path (benches/ sits at its root).
wvs::Scenario shipped(const char* name) {
  const auto root = std::filesystem::path(__FILE__).parent_path().parent_path();
  return wvs::load_scenario(root / "scenarios" / (std::string(name) + ".yaml"));
}

void run_law(benchmark::State& state, const char* scenario_name, wvs::LawKind kind) {
  const wvs::Scenario scenario = shipped(scenario_name);
  for (auto _ : state) {
    const wvs::LawRun run = wvs::simulate_law(scenario, kind);
    benchmark::DoNotOptimize(run.max_step_change);
  }
  state.counters["steps"] = static_cast<double>(scenario.duration / scenario.dt + 1.0);
}

void BM_paper_zoom_ibvs(benchmark::State& s) { run_law(s, "paper-zoom", wvs::LawKind::kImageBased); }
void BM_paper_zoom_weighted_ibvs(benchmark::State& s) { run_law(s, "paper-zoom", wvs::LawKind::kWeightedImageBased); }
void BM_paper_zoom_invariant(benchmark::State& s) { run_law(s, "paper-zoom", wvs::LawKind::kInvariant); }
void BM_paper_zoom_weighted_invariant(benchmark::State& s) { run_law(s, "paper-zoom", wvs::LawKind::kWeightedInvariant); }

// The whole experiment behind `wvs simulate` (every law at dt and at dt / 10), without files.
void BM_paper_zoom_experiment(benchmark::State& state) {
  const wvs::Scenario scenario = shipped("paper-zoom");
  for (auto _ : state) {
    const wvs::Experiment e = wvs::run_experiment(scenario);
    benchmark::DoNotOptimize(e.runs.data());
  }
}

}  // namespace

BENCHMARK(BM_paper_zoom_ibvs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_paper_zoom_weighted_ibvs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_paper_zoom_invariant)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_paper_zoom_weighted_invariant)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_paper_zoom_experiment)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
