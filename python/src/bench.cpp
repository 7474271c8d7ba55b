// The per-call overhead measurement of docs/python.md (benches/python_overhead.py): the scene of
// benches/bench_scene.hpp, shared with the C++ benchmark of the laws (benches/servo_law_benchmark),
// and a C++ loop timing the same compute call without Python, in the same process, so that both
// times are taken under the same load of a shared machine. Private (leading underscore).
#include <chrono>

#include "bench_scene.hpp"
#include "bindings.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"

namespace wvs::python {
namespace {

template <typename Law, typename Options>
double seconds_per_call(const Options& options, int n, int iterations) {
  const bench::Scene scene = bench::make_scene(n);
  const Law law(options, scene.reference);
  auto ws = law.make_workspace();
  double sink = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < iterations; ++k) sink += law.compute(scene.camera, scene.measurement, ws).v_c(0);
  const auto stop = std::chrono::steady_clock::now();
  if (!std::isfinite(sink)) throw Error("bench: the law gave a non-finite twist");
  return std::chrono::duration<double>(stop - start).count() / iterations;
}

}  // namespace

void bind_bench(py::module_& m) {
  m.def(
      "_bench_scene",
      [](int n) {
        const bench::Scene scene = bench::make_scene(n);
        py::dict d;
        d["camera"] = scene.camera;
        d["reference"] = scene.reference;
        d["pixels"] = to_numpy_points(scene.measurement.pixels);
        d["depths"] = to_numpy(scene.measurement.depths);
        return d;
      },
      py::arg("n"), "The scene of benches/bench_scene.hpp with n points (camera, reference, pixels, depths).");
  m.def(
      "_cpp_seconds_per_call",
      [](const std::string& law, int n, int iterations, bool full_diagnostics) {
        if (iterations < 1) throw InvalidInput("iterations", "at least 1", std::to_string(iterations));
        py::gil_scoped_release release;
        if (law == "ibvs" || law == "weighted-ibvs") {
          ImageBasedLawOptions o;
          o.weighting = law == "weighted-ibvs";
          o.full_diagnostics = full_diagnostics;
          return seconds_per_call<ImageBasedLaw>(o, n, iterations);
        }
        if (law == "invariant" || law == "weighted-invariant") {
          InvariantLawOptions o;
          o.weighting = law == "weighted-invariant";
          o.full_diagnostics = full_diagnostics;
          return seconds_per_call<InvariantLaw>(o, n, iterations);
        }
        throw InvalidInput("law", "ibvs, weighted-ibvs, invariant or weighted-invariant", "'" + law + "'");
      },
      py::arg("law"), py::arg("n"), py::arg("iterations"), py::arg("full_diagnostics") = false,
      "Seconds per compute call of the C++ law on _bench_scene(n), timed in C++ over `iterations` calls.");
}

}  // namespace wvs::python
