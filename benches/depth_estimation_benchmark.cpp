// Times one depth estimate per control frame (wvs/estimation/depth_estimation.hpp): model-based with n = 9
// points warm-started from the previous frame (the loop's case) and cold (linear initialisation
// every frame), and model-free over a window of 5 frames. 1 px noise, a camera moving 1 cm per frame.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "wvs/estimation/depth_estimation.hpp"

namespace {

Eigen::Matrix3Xd object() {
  Eigen::Matrix3Xd o_P(3, 9);
  o_P << -0.10, 0.10, 0.10, -0.10, 0.00, 0.05, -0.06, 0.02, -0.08,  //
      -0.10, -0.10, 0.10, 0.10, 0.00, -0.03, 0.04, 0.08, -0.02,      //
      0.00, 0.05, 0.00, 0.05, 0.10, -0.05, -0.03, 0.08, 0.02;
  return o_P;
}

struct Frames {
  std::vector<wvs::FeatureMeasurement> measurements;
  std::vector<wvs::Pose> cprevMc;  // motion since the previous frame
};

/// 200 frames of a camera passing the object, 1 px Gaussian noise (seeded).
Frames make_frames() {
  const wvs::Camera camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Eigen::Matrix3Xd o_P = object();
  const wvs::Pose c0Mo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, 0.6),
                                                                    Eigen::Vector3d(0.1, -0.15, 0.2));
  wvs::Vector6d v;
  v << 0.01, 0.004, 0.002, 0.002, -0.01, 0.003;  // per frame
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  Frames frames;
  for (int k = 0; k < 200; ++k) {
    // Back and forth so that the points stay in view: frame k is at phase min(k mod 40, 40 - k mod 40).
    const int phase = std::min(k % 40, 40 - k % 40);
    const int previous = std::min((k + 39) % 40, 40 - (k + 39) % 40);
    const wvs::Pose cMo = wvs::exp_se3(v * phase).inverse() * c0Mo;
    const wvs::Pose cprevMo = wvs::exp_se3(v * previous).inverse() * c0Mo;
    wvs::FeatureMeasurement m = wvs::FeatureMeasurement::of_size(9);
    for (int i = 0; i < 9; ++i) {
      m.pixels.col(i) = camera.project(cMo * o_P.col(i)) + Eigen::Vector2d(noise(rng), noise(rng));
      m.measured(i) = true;
    }
    frames.measurements.push_back(m);
    frames.cprevMc.push_back(cprevMo * cMo.inverse());
  }
  return frames;
}

void model_based(benchmark::State& state, bool warm) {
  const wvs::Camera camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Frames frames = make_frames();
  wvs::ModelBasedDepthOptions options;
  options.warm_start = warm;
  wvs::ModelBasedDepthEstimator estimator(options, object());
  std::size_t k = 0;
  double iterations = 0.0;
  double usable = 0.0;
  for (auto _ : state) {
    const auto result = estimator.estimate(camera, frames.measurements[k], frames.cprevMc[k]);
    benchmark::DoNotOptimize(result.depths.data());
    iterations += result.iterations;
    usable += result.usable() ? 1.0 : 0.0;
    k = (k + 1) % frames.measurements.size();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["usable"] = benchmark::Counter(usable, benchmark::Counter::kAvgIterations);
}

void BM_ModelBasedWarmStartN9(benchmark::State& state) { model_based(state, true); }
void BM_ModelBasedColdStartN9(benchmark::State& state) { model_based(state, false); }

void BM_ModelFreeWindow5N9(benchmark::State& state) {
  const wvs::Camera camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Frames frames = make_frames();
  wvs::ModelFreeDepthEstimator estimator({}, 9);
  std::size_t k = 0;
  double iterations = 0.0;
  for (auto _ : state) {
    const auto result = estimator.estimate(camera, frames.measurements[k], frames.cprevMc[k]);
    benchmark::DoNotOptimize(result.depths.data());
    iterations += result.iterations;
    k = (k + 1) % frames.measurements.size();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

}  // namespace

BENCHMARK(BM_ModelBasedWarmStartN9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ModelBasedColdStartN9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ModelFreeWindow5N9)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
