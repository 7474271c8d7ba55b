#pragma once
// What the agreement tests of the two laws' per-point kernels share (image_point_kernel_test.cpp,
// invariant_point_kernel_test.cpp): the kernels to compare, a law on one of them, and the check
// that bad input gets the same typed error on every path.

#include <boost/test/unit_test.hpp>
#include <string>
#include <vector>

#include "wvs/errors.hpp"
#include "wvs/point_kernel.hpp"

namespace wvs::test {

/// The vectorised kernels this CPU runs.
inline std::vector<PointKernel> vectorised_kernels() {
  std::vector<PointKernel> kernels = {PointKernel::kGeneric};
  if (avx2_supported()) kernels.push_back(PointKernel::kAvx2);
  return kernels;
}

/// The same law (ImageBasedLaw or InvariantLaw) with the per-point pass `kernel` (its own option,
/// LawOptions::point_kernel).
template <class Law>
Law with_kernel(const Law& law, PointKernel kernel) {
  auto options = law.options();
  options.point_kernel = kernel;
  return Law(options, law.reference());
}

/// `law` on the reference loops and on the widest vectorised kernel, on `scene` (camera,
/// measurement, s_star_dot): an InvalidInput naming `field` on both, or no error where `field` is "".
template <class Law, class Scene>
void check_typed_error_on_every_path(const Law& law, const Scene& scene, const std::string& field,
                                     const std::string& context) {
  for (const PointKernel kernel : {PointKernel::kReference, vectorised_kernels().back()}) {
    BOOST_TEST_CONTEXT(context << ", kernel " << static_cast<int>(kernel)) {
      const Law kernel_law = with_kernel(law, kernel);
      auto ws = kernel_law.make_workspace();
      if (field.empty()) {
        BOOST_CHECK_NO_THROW(kernel_law.compute(scene.camera, scene.measurement, ws, scene.s_star_dot));
        continue;
      }
      try {
        kernel_law.compute(scene.camera, scene.measurement, ws, scene.s_star_dot);
        BOOST_ERROR("no error");
      } catch (const InvalidInput& e) {
        BOOST_CHECK_EQUAL(e.field(), field);
      }
    }
  }
}

}  // namespace wvs::test
