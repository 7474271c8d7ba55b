// The arena's laws per iteration against n (4 to 64 points) and the prediction horizon Np, side by
// side with the classic law (ibvs, the QP laws' unconstrained law) on the same scene: bench_scene.hpp,
// one point in four 8-18 px from a border, so that with the defaults (margin 10 px, band 60 px)
// barriers are built and some bind (the QP solver runs). CPU time; docs/arena.md tables one run.
// BM_law: every law a scenario can name, through the simulator's ServoLaw (the law the sweeps run,
// each with its LawKind's options over the defaults), at n = 8 (the shipped scenarios' points; the
// invariant laws need six) and 64, so that the arena table's cost column comes from one run.
#include <benchmark/benchmark.h>

#include <iterator>
#include <string>
#include <utility>

#include "bench_scene.hpp"
#include "wvs/arena/predictive_law.hpp"
#include "wvs/arena/visibility_qp_law.hpp"
#include "wvs/simulation/servo_law.hpp"

namespace {

void BM_ibvs(benchmark::State& state) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(static_cast<int>(state.range(0)));
  wvs::ImageBasedLawOptions options;
  options.weighting = false;
  const wvs::ImageBasedLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
}

// The scene run backwards: the current image is bench_scene's reference (the camera 6 cm further
// back) and the goal its current image, so the law drives every point outwards, the near-border
// points to 8-18 px from a border. With the barrier gain lowered to 0.05 1/s some barriers of the
// points in the band bind (the counters say how many), so vpQuadProg runs on every iteration.
wvs::bench::Scene heading_out(int n) {
  wvs::bench::Scene scene = wvs::bench::make_scene(n);
  std::swap(scene.reference.pixels, scene.measurement.pixels);
  std::swap(scene.reference.depths, scene.measurement.depths);
  return scene;
}

void qp(benchmark::State& state, bool weighting, bool binding = false) {
  const int n = static_cast<int>(state.range(0));
  const wvs::bench::Scene scene = binding ? heading_out(n) : wvs::bench::make_scene(n);
  wvs::VisibilityQpLawOptions options;
  options.law.weighting = weighting;
  if (binding) options.visibility.gain = 0.05;
  const wvs::VisibilityQpLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
  state.counters["barriers"] = ws.qp.constraints;
  state.counters["active"] = ws.qp.active_constraints;
  state.counters["solved_qp"] = ws.qp.solved_qp ? 1 : 0;
}
void BM_qp_visibility(benchmark::State& state) { qp(state, false); }
void BM_weighted_qp_visibility(benchmark::State& state) { qp(state, true); }
void BM_qp_visibility_binding(benchmark::State& state) { qp(state, false, true); }
void BM_weighted_qp_visibility_binding(benchmark::State& state) { qp(state, true, true); }

void BM_mpc_visibility(benchmark::State& state) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(static_cast<int>(state.range(0)));
  wvs::PredictiveLawOptions options;
  options.prediction_horizon = static_cast<int>(state.range(1));
  options.control_horizon = std::min(2, options.prediction_horizon);
  options.law.weighting = false;  // mpc-visibility (weighted-mpc-visibility: BM_law)
  const wvs::PredictiveLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
  state.counters["evaluations"] = ws.predictive.evaluations;
}

void BM_law(benchmark::State& state) {
  const wvs::LawKind kind = wvs::kAllLawVariants[state.range(0)];
  const wvs::bench::Scene scene = wvs::bench::make_scene(static_cast<int>(state.range(1)));
  const wvs::ServoLaw law(kind, wvs::LawSettings{}, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data());
  state.SetLabel(std::string(wvs::law_name(kind)));
}

}  // namespace

BENCHMARK(BM_ibvs)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_qp_visibility)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_weighted_qp_visibility)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_qp_visibility_binding)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_weighted_qp_visibility_binding)->Arg(4)->Arg(16)->Arg(64);
BENCHMARK(BM_mpc_visibility)->ArgsProduct({{4, 16, 64}, {1, 5, 10}});
BENCHMARK(BM_law)->ArgsProduct({benchmark::CreateDenseRange(0, static_cast<int>(std::size(wvs::kAllLawVariants)) - 1, 1), {8, 64}});
BENCHMARK_MAIN();
