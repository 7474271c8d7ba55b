// Mansard's continuous inverse (continuous_inverse.hpp) against the number k of points in
// transition: 2^k subsets. Sixteen points of two rows, k of them with 0 < h < 1 (the others at
// h = 1), compute + apply, side by side:
//  - BM_continuous_inverse: the tree sum with the rank-revealing factorization, with the laws'
//    defaults (damping threshold LawOptions::inverse_damping, lean diagnostics), undamped, at the
//    threshold's old default 1e-3 (what the default 1e-2 costs), and with full diagnostics (the
//    eigendecomposition of H J);
//  - BM_continuous_inverse_baseline: the implementation before issue 24, one eigendecomposition per
//    subset and every subset damped (tests/core/continuous_inverse_reference.hpp, damping 1e-2 as
//    its default was);
//  - BM_weighted_pseudo_inverse_solve: the pseudo-inverse law's solve (solve_weighted_task,
//    real-time path) on the same rows weighted by the same h (k = 0: all 1, the goal of k = 0).
#include <benchmark/benchmark.h>

#include <random>
#include <type_traits>

#include "../tests/core/continuous_inverse_reference.hpp"
#include "wvs/continuous_inverse.hpp"
#include "wvs/law_options.hpp"
#include "wvs/task.hpp"

namespace {

constexpr int kPoints = 16;

struct Inputs {
  wvs::MatrixX6d J{2 * kPoints, 6};
  Eigen::VectorXd h{kPoints};
  Eigen::VectorXd y{2 * kPoints};

  explicit Inputs(int transition) {
    std::mt19937 rng(1);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < J.rows(); ++i) {
      y(i) = g(rng);
      for (int j = 0; j < 6; ++j) J(i, j) = g(rng);
    }
    for (int i = 0; i < kPoints; ++i) h(i) = i < transition ? 0.1 + 0.8 * (i + 0.5) / transition : 1.0;
  }
};

template <class Inverse, class... Options>
void run(benchmark::State& state, Options... options) {
  const int k = static_cast<int>(state.range(0));
  const Inputs in(k);
  Inverse inverse(kPoints, 2, k, options...);
  wvs::Vector6d x;
  for (auto _ : state) {
    inverse.compute(in.J, in.h);
    inverse.apply(in.J, in.y, x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["k"] = k;
  state.counters["terms"] = inverse.summary().terms;
  if constexpr (std::is_same_v<Inverse, wvs::ContinuousInverse>)
    state.counters["damped"] = inverse.summary().damped_terms;
}

// The laws' defaults: damping threshold LawOptions::inverse_damping, lean diagnostics.
const wvs::LawOptions kDefaults;

void BM_continuous_inverse(benchmark::State& state) {
  run<wvs::ContinuousInverse>(state, kDefaults.inverse_damping, kDefaults.full_diagnostics);
}
BENCHMARK(BM_continuous_inverse)->DenseRange(0, 12, 1);

void BM_continuous_inverse_undamped(benchmark::State& state) { run<wvs::ContinuousInverse>(state, 0.0, false); }
BENCHMARK(BM_continuous_inverse_undamped)->Arg(0)->Arg(8)->Arg(12);

// The threshold's default from the fast2 merge to 18 Dec, which let paper-zoom's continuous
// invariant law jump (law_options.hpp): what the default 1e-2 costs, side by side.
void BM_continuous_inverse_damping_1e3(benchmark::State& state) { run<wvs::ContinuousInverse>(state, 1e-3, false); }
BENCHMARK(BM_continuous_inverse_damping_1e3)->Arg(0)->Arg(8)->Arg(12);

void BM_continuous_inverse_full_diagnostics(benchmark::State& state) {
  run<wvs::ContinuousInverse>(state, kDefaults.inverse_damping, true);
}
BENCHMARK(BM_continuous_inverse_full_diagnostics)->Arg(0)->Arg(8);

void BM_continuous_inverse_baseline(benchmark::State& state) {
  run<wvs::reference::EigenContinuousInverse>(state, 1e-2);
}
BENCHMARK(BM_continuous_inverse_baseline)->DenseRange(0, 10, 1);

void BM_weighted_pseudo_inverse_solve(benchmark::State& state) {
  const Inputs in(static_cast<int>(state.range(0)));
  wvs::MatrixX6d A = in.J;
  Eigen::VectorXd b = in.y;
  for (int i = 0; i < kPoints; ++i) {
    A.middleRows<2>(2 * i) *= in.h(i);
    b.segment<2>(2 * i) *= in.h(i);
  }
  wvs::TaskSolverWorkspace ws;
  wvs::Vector6d v, e;
  wvs::LawDiagnostics diag;
  wvs::WeightedTaskInput task{A, b};
  task.lambda = 0.5;
  task.full_diagnostics = false;
  for (auto _ : state) {
    wvs::solve_weighted_task(task, ws, v, e, diag);
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(BM_weighted_pseudo_inverse_solve)->Arg(0)->Arg(8);

}  // namespace

BENCHMARK_MAIN();
