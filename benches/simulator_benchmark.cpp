// Times wvs/simulation/simulator.hpp: one law through a whole shipped scenario (no CSV, no plots).
#include "wvs/simulation/simulator.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <optional>
#include <string>


namespace {

// A shipped scenario, from the checkout the program was built from (WVS_SOURCE_DIR: not this
// file's __FILE__, which ccache's CCACHE_BASEDIR makes relative to the build folder). None, and
// the benchmark skipped with the reason, if it cannot be read.
std::optional<wvs::Scenario> shipped(benchmark::State& state, const char* name) {
  try {
    return wvs::load_scenario(std::filesystem::path(WVS_SOURCE_DIR) / "scenarios" / (std::string(name) + ".yaml"));
  } catch (const wvs::Error& e) {
    state.SkipWithError(e.what());
    return std::nullopt;
  }
}

void run_law(benchmark::State& state, const char* scenario_name, wvs::LawKind kind) {
  const std::optional<wvs::Scenario> loaded = shipped(state, scenario_name);
  if (!loaded) return;
  const wvs::Scenario& scenario = *loaded;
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
  const std::optional<wvs::Scenario> loaded = shipped(state, "paper-zoom");
  if (!loaded) return;
  const wvs::Scenario& scenario = *loaded;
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
