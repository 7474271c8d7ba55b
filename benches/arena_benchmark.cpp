// The arena's laws per iteration against n (4 to 64 points) and the prediction horizon Np, side by
// side with the classic law (ibvs, the QP laws' unconstrained law) on the same scene: bench_scene.hpp,
// one point in four 8-18 px from a border, so that with the defaults (margin 10 px, band 60 px)
// barriers are built and some bind (the QP solver runs). CPU time; docs/arena.md tables one run.
#include <benchmark/benchmark.h>

#include "bench_scene.hpp"
#include "wvs/arena/predictive_law.hpp"
#include "wvs/arena/visibility_qp_law.hpp"

namespace {

void BM_ibvs(benchmark::State& state) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(static_cast<int>(state.range(0)));
  wvs::ImageBasedLawOptions options;
  options.weighting = false;
  const wvs::ImageBasedLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
}

void qp(benchmark::State& state, bool weighting) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(static_cast<int>(state.range(0)));
  wvs::VisibilityQpLawOptions options;
  options.law.weighting = weighting;
  const wvs::VisibilityQpLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
  state.counters["barriers"] = ws.qp.constraints;
  state.counters["active"] = ws.qp.active_constraints;
  state.counters["solved_qp"] = ws.qp.solved_qp ? 1 : 0;
}
void BM_qp_visibility(benchmark::State& state) { qp(state, false); }
void BM_weighted_qp_visibility(benchmark::State& state) { qp(state, true); }

void BM_mpc_visibility(benchmark::State& state) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(static_cast<int>(state.range(0)));
  wvs::PredictiveLawOptions options;
  options.prediction_horizon = static_cast<int>(state.range(1));
  options.control_horizon = std::min(2, options.prediction_horizon);
  const wvs::PredictiveLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
  state.counters["evaluations"] = ws.predictive.evaluations;
}

}  // namespace

BENCHMARK(BM_ibvs)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_qp_visibility)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_weighted_qp_visibility)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_mpc_visibility)->ArgsProduct({{4, 16, 64}, {1, 5, 10}});
BENCHMARK_MAIN();
