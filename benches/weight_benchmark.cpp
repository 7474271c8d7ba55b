// The weight of Section III-A: the bell gamma(x) with its derivative, the point weight
// gamma_uv = gamma(u) gamma(v) (with and without its gradient), and the redistribution of Eq. (10),
// over the pixels of the bench scene (one point in four near a border). items/s counts points.
#include <benchmark/benchmark.h>

#include "bench_scene.hpp"
#include "wvs/weight.hpp"

namespace {

const wvs::BellShape kShape;  // the paper's n = m = 3

void weight_bell(benchmark::State& state) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(256);
  const Eigen::RowVectorXd u = scene.measurement.pixels.row(0);
  for (auto _ : state) {
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      const wvs::BellValue b = wvs::bell(u(i), 0.0, 500.0, kShape);
      benchmark::DoNotOptimize(b);
    }
  }
  state.SetItemsProcessed(state.iterations() * u.size());
}
BENCHMARK(weight_bell)->Name("weight/bell_with_derivative/n:256");

void weight_point(benchmark::State& state, bool gradient) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(256);
  const Eigen::Matrix2Xd& p = scene.measurement.pixels;
  Eigen::Vector2d J_gamma_p;
  for (auto _ : state) {
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      double w = gradient ? wvs::point_weight(p.col(i), scene.camera.bounds, kShape, J_gamma_p)
                          : wvs::point_weight(p.col(i), scene.camera.bounds, kShape);
      benchmark::DoNotOptimize(w);
      benchmark::DoNotOptimize(J_gamma_p.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * p.cols());
}
BENCHMARK_CAPTURE(weight_point, value, false)->Name("weight/point_weight/n:256");
BENCHMARK_CAPTURE(weight_point, gradient, true)->Name("weight/point_weight_with_gradient/n:256");

// The vectorised pass of the image-based law's fast path (point_weights) on the same pixels.
void weight_points_vectorised(benchmark::State& state) {
  const wvs::bench::Scene scene = wvs::bench::make_scene(256);
  const Eigen::VectorXd u = scene.measurement.pixels.row(0).transpose();
  const Eigen::VectorXd v = scene.measurement.pixels.row(1).transpose();
  Eigen::VectorXd gamma(u.size());
  for (auto _ : state) {
    wvs::point_weights(u, v, scene.camera.bounds, kShape, gamma);
    benchmark::DoNotOptimize(gamma.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * u.size());
}
BENCHMARK(weight_points_vectorised)->Name("weight/point_weights_vectorised/n:256");

void weight_redistribute(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const wvs::bench::Scene scene = wvs::bench::make_scene(n);
  Eigen::VectorXd gamma_uv(n), gamma(n);
  for (int i = 0; i < n; ++i) gamma_uv(i) = wvs::point_weight(scene.measurement.pixels.col(i), scene.camera.bounds, kShape);
  for (auto _ : state) {
    wvs::redistribute_weights(gamma_uv, gamma);
    benchmark::DoNotOptimize(gamma.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["n"] = n;
}
BENCHMARK(weight_redistribute)->Name("weight/redistribute_eq10")->ArgName("n")->Arg(4)->Arg(16)->Arg(64)->Arg(256)->Arg(1024);

}  // namespace

BENCHMARK_MAIN();
