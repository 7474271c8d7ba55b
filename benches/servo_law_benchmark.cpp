// One iteration of each law, from the measured pixels to the camera twist: the weights, the
// stacks, the interaction matrix and the solve of Eq. (9). Classic and weighted image-based laws
// (Section III), classic and weighted invariant laws (Section IV); L-hat current and desired;
// n = 4 .. 1024 points; the singular values of W L-hat computed (diag:full) or not (diag:lean,
// the real-time path). Built with -DWVS_WITH_VISP=ON, the same program also times ViSP's vpServo
// on the same inputs (benches/visp/vpservo_peer.cpp). `weighted-invariant-scalar` is the weighted
// invariant law on PointKernel::kReference (its scalar stages), beside the default (the vectorised
// passes of invariant_point_kernel.hpp). Counters: n, and per_point (seconds per point per
// iteration); items/s counts points.
#include <benchmark/benchmark.h>

#include <string>

#include "bench_scene.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"

namespace {

using wvs::InteractionEstimate;

const char* interaction_name(InteractionEstimate interaction) {
  return interaction == InteractionEstimate::kCurrent ? "current" : "desired";
}

template <class Law, class Options>
void time_law(benchmark::State& state, const Options& options, int n) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(n);
  const Law law(options, scene.reference);
  auto ws = law.make_workspace();
  if (!law.compute(scene.camera, scene.measurement, ws).v_c.allFinite()) {
    state.SkipWithError("the law gave a non-finite twist");
    return;
  }
  for (auto _ : state) {
    const wvs::LawOutput& out = law.compute(scene.camera, scene.measurement, ws);
    benchmark::DoNotOptimize(out.v_c.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["n"] = n;
  state.counters["per_point"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["rank"] = ws.output.diagnostics.rank;
}

template <class Law, class Options>
void register_law(const std::string& law_name, bool weighting, wvs::PointKernel kernel = wvs::PointKernel::kAuto) {
  for (const InteractionEstimate interaction : {InteractionEstimate::kCurrent, InteractionEstimate::kDesired})
    for (const bool full : {false, true})
      for (const int n : wvs::bench::kSizes) {
        Options options;
        options.point_kernel = kernel;
        options.weighting = weighting;
        options.interaction = interaction;
        options.full_diagnostics = full;
        const std::string name = law_name + "/L:" + interaction_name(interaction) + "/diag:" + (full ? "full" : "lean") +
                                 "/n:" + std::to_string(n);
        benchmark::RegisterBenchmark(name.c_str(), [options, n](benchmark::State& state) {
          time_law<Law>(state, options, n);
        });
      }
}

const bool registered = [] {
  register_law<wvs::ImageBasedLaw, wvs::ImageBasedLawOptions>("ibvs", false);
  register_law<wvs::ImageBasedLaw, wvs::ImageBasedLawOptions>("weighted-ibvs", true);
  register_law<wvs::InvariantLaw, wvs::InvariantLawOptions>("invariant", false);
  register_law<wvs::InvariantLaw, wvs::InvariantLawOptions>("weighted-invariant", true);
  register_law<wvs::InvariantLaw, wvs::InvariantLawOptions>("weighted-invariant-scalar", true,
                                                            wvs::PointKernel::kReference);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
