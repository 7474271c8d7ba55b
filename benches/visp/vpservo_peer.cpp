// The peer: ViSP's vpServo (EYEINHAND_CAMERA, PSEUDO_INVERSE, L-hat CURRENT or DESIRED) timed on
// the very inputs of servo_law_benchmark.cpp, in the same program. The task is built once, with
// one vpFeaturePoint pair per point; each iteration converts the measured pixels to metres and
// updates the current features with vpFeaturePoint::buildFrom, as ViSP's tutorials do, then calls
// computeControlLaw. Before timing, its velocity is checked against wvs's classic law (weighting
// off), and after timing both are timed again in alternation: the counters wvs_lean_speedup,
// wvs_full_speedup and wvs_default_speedup are t(vpServo) / t(wvs classic IBVS) measured side by
// side (the best of five alternating rounds each, so that the noise of the shared machine hits
// both alike); "default" is the law built with default options but for weighting off and the
// L-hat (the "fast defaults": ImageBasedLawOptions{} as a user would leave it).
// wvs_generic_speedup and wvs_scalar_speedup time that default law again with its per-point pass
// set to the generic (SSE2) kernel, as on a CPU without AVX2, and to the scalar loop
// (LawOptions::point_kernel, point_kernel.hpp); the default picks AVX2 where the CPU has it.
//
// Compiled as C++17 (ViSP 3.5's headers are not C++20); linked into servo_law_benchmark only when
// -DWVS_WITH_VISP=ON.
#include <benchmark/benchmark.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "../bench_scene.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/point_kernel.hpp"

namespace {

using wvs::InteractionEstimate;

/// vpServo with its features, built once; its members must not move (the task keeps pointers).
struct VispPeer {
  vpCameraParameters cam;
  std::vector<vpFeaturePoint> s, s_star;
  vpServo task;
  vpColVector v;

  VispPeer(const wvs::bench::Scene& scene, vpServo::vpServoIteractionMatrixType type) {
    const wvs::Intrinsics& K = scene.camera.intrinsics;
    cam.initPersProjWithoutDistortion(K.fx, K.fy, K.u0, K.v0);
    const auto n = static_cast<size_t>(scene.reference.pixels.cols());
    s.resize(n);
    s_star.resize(n);
    task.setServo(vpServo::EYEINHAND_CAMERA);
    task.setInteractionMatrixType(type, vpServo::PSEUDO_INVERSE);
    task.setLambda(0.5);
    for (size_t i = 0; i < n; ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      double x = 0.0, y = 0.0;
      vpPixelMeterConversion::convertPoint(cam, scene.reference.pixels(0, j), scene.reference.pixels(1, j), x, y);
      s_star[i].buildFrom(x, y, scene.reference.depths(j));
      // The current features start at the measurement; iterate() updates them anyway.
      vpPixelMeterConversion::convertPoint(cam, scene.measurement.pixels(0, j), scene.measurement.pixels(1, j), x, y);
      s[i].buildFrom(x, y, scene.measurement.depths(j));
      task.addFeature(s[i], s_star[i]);
    }
  }
  VispPeer(const VispPeer&) = delete;
  VispPeer& operator=(const VispPeer&) = delete;

  /// One iteration from the measured pixels (all measured here) to the twist.
  const vpColVector& iterate(const wvs::FeatureMeasurement& m) {
    for (size_t i = 0; i < s.size(); ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      double x = 0.0, y = 0.0;
      vpPixelMeterConversion::convertPoint(cam, m.pixels(0, j), m.pixels(1, j), x, y);
      s[i].buildFrom(x, y, m.depths(j));
    }
    v = task.computeControlLaw();
    return v;
  }
};

/// CPU seconds of this thread per call of f over `calls` calls (CPU time, not wall time: the
/// machine is shared, and a descheduled thread must not count against either side).
template <class F>
double seconds_per_call(F&& f, benchmark::IterationCount calls) {
  const auto now = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double t0 = now();
  for (benchmark::IterationCount k = 0; k < calls; ++k) f();
  return (now() - t0) / static_cast<double>(calls);
}

void time_vpservo(benchmark::State& state, InteractionEstimate interaction, int n) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(n);
  auto peer = std::make_unique<VispPeer>(scene, interaction == InteractionEstimate::kCurrent ? vpServo::CURRENT
                                                                                           : vpServo::DESIRED);
  // wvs's classic law (weighting off) on the same inputs, with and without the singular values.
  wvs::ImageBasedLawOptions options;
  options.weighting = false;
  options.lambda = 0.5;
  options.interaction = interaction;
  options.full_diagnostics = false;
  const wvs::ImageBasedLaw lean(options, scene.reference);
  options.full_diagnostics = true;
  const wvs::ImageBasedLaw full(options, scene.reference);
  wvs::ImageBasedLawOptions defaults;
  defaults.weighting = false;
  defaults.interaction = interaction;
  const wvs::ImageBasedLaw by_default(defaults, scene.reference);
  auto ws_lean = lean.make_workspace();
  auto ws_full = full.make_workspace();
  auto ws_default = by_default.make_workspace();

  // Same velocity, or the timing compares different things. Tolerance: the normal equations
  // (wvs) against ViSP's SVD differ by about cond(L)^2 eps relative; cond(L) < 1e3 here.
  const vpColVector& v_visp = peer->iterate(scene.measurement);
  const auto max_difference = [&](const wvs::Vector6d& v_wvs, double& norm) {
    double diff = 0.0;
    norm = 0.0;
    for (unsigned k = 0; k < 6; ++k) {
      diff = std::max(diff, std::abs(v_wvs(k) - v_visp[k]));
      norm = std::max(norm, std::abs(v_visp[k]));
    }
    return diff;
  };
  double norm = 0.0;
  const double diff =
      std::max({max_difference(lean.compute(scene.camera, scene.measurement, ws_lean).v_c, norm),
                max_difference(full.compute(scene.camera, scene.measurement, ws_full).v_c, norm),
                max_difference(by_default.compute(scene.camera, scene.measurement, ws_default).v_c, norm)});
  if (!(diff <= 1e-9 * (1.0 + norm))) {
    static std::string message;  // outlives the call: SkipWithError may keep the pointer
    message = "vpServo and wvs disagree: max |v_wvs - v_visp| = " + std::to_string(diff) +
              " > 1e-9 (1 + |v_visp|) with |v_visp| = " + std::to_string(norm);
    state.SkipWithError(message.c_str());
    return;
  }

  for (auto _ : state) {
    const vpColVector& v = peer->iterate(scene.measurement);
    benchmark::DoNotOptimize(v.data);
    benchmark::ClobberMemory();
  }

  // Side by side: alternate the three, keep the best round of each.
  const benchmark::IterationCount calls = std::max<benchmark::IterationCount>(1, state.iterations() / 20);
  double t_visp = std::numeric_limits<double>::infinity(), t_lean = t_visp, t_full = t_visp, t_default = t_visp,
         t_generic = t_visp, t_reference = t_visp;
  // The default law on the other per-point kernels (LawOptions::point_kernel), each its own law.
  const auto law_with = [&](wvs::PointKernel kernel) {
    wvs::ImageBasedLawOptions with_kernel = by_default.options();
    with_kernel.point_kernel = kernel;
    return wvs::ImageBasedLaw(with_kernel, scene.reference);
  };
  const wvs::ImageBasedLaw generic = law_with(wvs::PointKernel::kGeneric);
  const wvs::ImageBasedLaw reference_loop = law_with(wvs::PointKernel::kReference);
  auto ws_generic = generic.make_workspace();
  auto ws_reference_loop = reference_loop.make_workspace();
  const auto time_law = [&](const wvs::ImageBasedLaw& law, wvs::ImageBasedLaw::Workspace& ws) {
    return seconds_per_call(
        [&] { benchmark::DoNotOptimize(law.compute(scene.camera, scene.measurement, ws).v_c.data()); }, calls);
  };
  for (int round = 0; round < 5; ++round) {
    t_visp = std::min(t_visp, seconds_per_call([&] { benchmark::DoNotOptimize(peer->iterate(scene.measurement).data); }, calls));
    t_lean = std::min(t_lean, seconds_per_call([&] {
      benchmark::DoNotOptimize(lean.compute(scene.camera, scene.measurement, ws_lean).v_c.data());
    }, calls));
    t_full = std::min(t_full, seconds_per_call([&] {
      benchmark::DoNotOptimize(full.compute(scene.camera, scene.measurement, ws_full).v_c.data());
    }, calls));
    t_default = std::min(t_default, seconds_per_call([&] {
      benchmark::DoNotOptimize(by_default.compute(scene.camera, scene.measurement, ws_default).v_c.data());
    }, calls));
    t_generic = std::min(t_generic, time_law(generic, ws_generic));
    t_reference = std::min(t_reference, time_law(reference_loop, ws_reference_loop));
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["n"] = n;
  state.counters["per_point"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["wvs_lean_speedup"] = t_visp / t_lean;
  state.counters["wvs_full_speedup"] = t_visp / t_full;
  state.counters["wvs_default_speedup"] = t_visp / t_default;
  // The default law on the per-point kernel of a CPU without AVX2, and on the scalar loop.
  state.counters["wvs_generic_speedup"] = t_visp / t_generic;
  state.counters["wvs_scalar_speedup"] = t_visp / t_reference;
}

const bool registered = [] {
  for (const InteractionEstimate interaction : {InteractionEstimate::kCurrent, InteractionEstimate::kDesired})
    for (const int n : wvs::bench::kSizes) {
      const std::string name = std::string("visp-vpServo/L:") +
                               (interaction == InteractionEstimate::kCurrent ? "current" : "desired") +
                               "/n:" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(), [interaction, n](benchmark::State& state) {
        time_vpservo(state, interaction, n);
      });
    }
  return true;
}();

}  // namespace
