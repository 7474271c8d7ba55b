#pragma once
/// @file point_kernel.hpp
/// Which implementation runs the laws' per-point pass (the weights of weight.hpp's point_weights,
/// the stacks of Eq. 4): a law option (LawOptions::point_kernel), so that two laws in one process
/// may run different ones. The default picks the widest this CPU runs; the others are for tests
/// and benchmarks that compare the implementations side by side. Every choice gives the same twist
/// within the bounds tests/core/image_point_kernel_test.cpp and invariant_point_kernel_test.cpp
/// state (the vectorised ones bit for bit the same as each other).

namespace wvs {

enum class PointKernel {
  kAuto,       ///< the widest this CPU supports (the default)
  kReference,  ///< the scalar loops: the image-based law's with the Gram matrix of A (task.cpp), the invariant law's
               ///< stages
  kGeneric,    ///< vectorised for the baseline instruction set (SSE2 on x86-64)
  kAvx2,       ///< vectorised for AVX2, chosen at run time (the binary stays generic)
};

/// True if this CPU runs the AVX2 kernel (and the library was built with it).
bool avx2_supported();

/// The kernel `kernel` runs on this CPU: kAuto resolved to kAvx2 or kGeneric, the others as given.
/// @throws wvs::InvalidInput ("point_kernel") for kAvx2 on a CPU without it.
PointKernel resolve_point_kernel(PointKernel kernel);

}  // namespace wvs
