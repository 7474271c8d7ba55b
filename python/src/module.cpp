// wvs._wvs: the extension module behind `import wvs` (python/wvs/__init__.py re-exports it).
#include "bindings.hpp"

PYBIND11_MODULE(_wvs, m) {
  m.doc() =
      "wvs: weighted visual servoing (Garcia-Aracil, Perez, Sabater, Malis et al., IROS 2004).\n"
      "The compiled part of the wvs package; use `import wvs` (see help(wvs)).";
  using namespace wvs::python;
  bind_errors(m);
  bind_geometry(m);
  bind_laws(m);
  bind_tuning(m);
  bind_simulation(m);
  bind_estimation(m);
  bind_bench(m);
  bind_arena(m);
}
