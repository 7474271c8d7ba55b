// One rendered 640 x 480 frame with 8 dots, rendered (vpImageSimulator) and tracked (vpDot2), side by
// side with the analytic measurement of the same frame (projection and visibility, as the simulator
// does without a vision section). Target of issue 25: <= 2 ms per frame (docs/vision.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "wvs/vision/dot_tracker.hpp"

namespace {

struct Scene {
  wvs::Camera camera;
  Eigen::Matrix3Xd o_points{3, 8};
  wvs::Pose cdMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0, 0, 0.75), Eigen::Vector3d::Zero());
  Scene() {
    camera.intrinsics = {840.0, 840.0, 0.0, 320.0, 240.0};
    camera.bounds = {0.0, 640.0, 0.0, 480.0};
    // Eight dots: the tutorial's 20 cm square and a smaller square, turned 45 degrees, 5 cm nearer.
    for (int i = 0; i < 4; ++i) {
      const double a = std::numbers::pi / 4.0 + i * std::numbers::pi / 2.0, b = i * std::numbers::pi / 2.0;
      o_points.col(i) << 0.1414 * std::cos(a), 0.1414 * std::sin(a), 0.0;
      o_points.col(i + 4) << 0.07 * std::cos(b), 0.07 * std::sin(b), -0.05;
    }
  }
  // Two poses 1 mm and 1 mrad apart, alternated: the trackers follow a moving target.
  wvs::Pose pose(long k) const {
    const double s = (k % 2 == 0) ? 0.0 : 1.0;
    return wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.001 * s, 0.0, 0.75),
                                                       Eigen::Vector3d(0.0, 0.0, 0.001 * s));
  }
};

void BM_RenderAndTrack(benchmark::State& state) {
  const Scene scene;
  wvs::VisionModel model;
  model.image_noise = static_cast<double>(state.range(0));
  wvs::RenderedDotTracker tracker(model, scene.o_points, scene.cdMo, scene.camera);
  long k = 0;
  for (auto _ : state) {
    const wvs::VisionFrame& frame = tracker.measure(scene.camera, scene.pose(k++));
    benchmark::DoNotOptimize(frame.measured_pixels.data());
  }
  if (tracker.summary().lost_events != 0) state.SkipWithError("a dot was lost");
}
BENCHMARK(BM_RenderAndTrack)->Arg(0)->Arg(4)->ArgName("noise")->Unit(benchmark::kMicrosecond);

void BM_RenderOnly(benchmark::State& state) {
  const Scene scene;
  wvs::RenderedDotTracker tracker(wvs::VisionModel{}, scene.o_points, scene.cdMo, scene.camera);
  long k = 0;
  for (auto _ : state) {
    tracker.render(scene.camera, scene.pose(k++));
    benchmark::DoNotOptimize(tracker.pixel(0, 0));
  }
}
BENCHMARK(BM_RenderOnly)->Unit(benchmark::kMicrosecond);

void BM_AnalyticMeasurement(benchmark::State& state) {
  const Scene scene;
  Eigen::Matrix2Xd pixels(2, 8);
  Eigen::Array<bool, Eigen::Dynamic, 1> measured(8);
  long k = 0;
  for (auto _ : state) {
    const wvs::Pose cMo = scene.pose(k++);
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d c_P = cMo * Eigen::Vector3d(scene.o_points.col(i));
      measured(i) = c_P.z() > 0.0;
      pixels.col(i) = scene.camera.project(c_P);
      measured(i) = measured(i) && scene.camera.bounds.contains(pixels.col(i));
    }
    benchmark::DoNotOptimize(pixels.data());
    benchmark::DoNotOptimize(measured.data());
  }
}
BENCHMARK(BM_AnalyticMeasurement)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
