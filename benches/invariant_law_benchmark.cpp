// Times one iteration of the weighted invariant law (Section IV) against the number of points, on
// the default point kernel (the vectorised passes, invariant_point_kernel.hpp) and, side by side
// in the same program, on PointKernel::kReference (the scalar stages): the *Scalar rows.
#include <benchmark/benchmark.h>

#include <cmath>

#include "wvs/invariant_law.hpp"

namespace {

// n points on a slightly non-planar spiral, 1 m in front of the camera, and a nearby current pose.
struct Scene {
  wvs::ReferenceFeatures reference;
  wvs::FeatureMeasurement measurement;
  wvs::Camera camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
};

Scene make_scene(int n) {
  Scene scene;
  const wvs::Pose cdMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero());
  const wvs::Pose cMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, 1.05), Eigen::Vector3d(0.02, 0.03, 0.05));
  scene.camera.intrinsics.fx = scene.camera.intrinsics.fy = 550.0;
  scene.reference.camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
  scene.reference.pixels.resize(2, n);
  scene.reference.depths.resize(n);
  scene.measurement = wvs::FeatureMeasurement::of_size(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.4 * i, r = 0.05 + 0.15 * (i + 1) / n;
    const Eigen::Vector3d o_P(r * std::cos(a), r * std::sin(a), 0.1 * std::sin(1.7 * i));
    const Eigen::Vector3d cd_P = cdMo * o_P, c_P = cMo * o_P;
    scene.reference.pixels.col(i) = scene.reference.camera.project(cd_P);
    scene.reference.depths(i) = cd_P.z();
    scene.measurement.measured(i) = true;
    scene.measurement.pixels.col(i) = scene.camera.project(c_P);
    scene.measurement.depths(i) = c_P.z();
  }
  return scene;
}

void run(benchmark::State& state, bool weighting, wvs::InteractionEstimate interaction,
         wvs::PointKernel kernel = wvs::PointKernel::kAuto) {
  const Scene scene = make_scene(static_cast<int>(state.range(0)));
  wvs::InvariantLawOptions options;
  options.point_kernel = kernel;
  options.weighting = weighting;
  options.interaction = interaction;
  options.full_diagnostics = false;
  const wvs::InvariantLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  for (auto _ : state) {
    const auto& out = law.compute(scene.camera, scene.measurement, ws);
    benchmark::DoNotOptimize(out.v_c.data());
  }
  state.SetComplexityN(state.range(0));
}

void BM_InvariantLawWeightedCurrent(benchmark::State& state) { run(state, true, wvs::InteractionEstimate::kCurrent); }
void BM_InvariantLawWeightedDesired(benchmark::State& state) { run(state, true, wvs::InteractionEstimate::kDesired); }
void BM_InvariantLawUnweightedCurrent(benchmark::State& state) { run(state, false, wvs::InteractionEstimate::kCurrent); }
void BM_InvariantLawWeightedCurrentScalar(benchmark::State& state) {
  run(state, true, wvs::InteractionEstimate::kCurrent, wvs::PointKernel::kReference);
}
void BM_InvariantLawWeightedDesiredScalar(benchmark::State& state) {
  run(state, true, wvs::InteractionEstimate::kDesired, wvs::PointKernel::kReference);
}
void BM_InvariantLawUnweightedCurrentScalar(benchmark::State& state) {
  run(state, false, wvs::InteractionEstimate::kCurrent, wvs::PointKernel::kReference);
}

BENCHMARK(BM_InvariantLawWeightedCurrent)->RangeMultiplier(2)->Range(4, 64)->Complexity(benchmark::oN);
BENCHMARK(BM_InvariantLawWeightedDesired)->RangeMultiplier(2)->Range(4, 64)->Complexity(benchmark::oN);
BENCHMARK(BM_InvariantLawUnweightedCurrent)->RangeMultiplier(2)->Range(4, 64)->Complexity(benchmark::oN);
BENCHMARK(BM_InvariantLawWeightedCurrentScalar)->RangeMultiplier(2)->Range(4, 64)->Complexity(benchmark::oN);
BENCHMARK(BM_InvariantLawWeightedDesiredScalar)->RangeMultiplier(2)->Range(4, 64)->Complexity(benchmark::oN);
BENCHMARK(BM_InvariantLawUnweightedCurrentScalar)->RangeMultiplier(2)->Range(4, 64)->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
