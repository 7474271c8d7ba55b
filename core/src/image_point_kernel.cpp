#include "image_point_kernel.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "lanes.hpp"
#include "wvs/errors.hpp"

namespace wvs::detail {

ImagePointColumns::ImagePointColumns(int n)
    : u(Eigen::VectorXd::Zero(padded_points(n))),
      v(Eigen::VectorXd::Zero(padded_points(n))),
      Z(Eigen::VectorXd::Ones(padded_points(n))),
      w(Eigen::VectorXd::Zero(padded_points(n))),
      measured(Eigen::VectorXd::Zero(padded_points(n))),
      x(Eigen::VectorXd::Zero(padded_points(n))),
      y(Eigen::VectorXd::Zero(padded_points(n))),
      inv_Z(Eigen::VectorXd::Zero(padded_points(n))) {}

ReferencePointColumns::ReferencePointColumns(const Eigen::Ref<const Eigen::VectorXd>& s_star,
                                             const Eigen::Ref<const Eigen::VectorXd>& Z_star) {
  const auto n = static_cast<int>(Z_star.size());
  x = y = inv_Z = Eigen::VectorXd::Zero(padded_points(n));
  for (int i = 0; i < n; ++i) {
    x(i) = s_star(2 * i);
    y(i) = s_star(2 * i + 1);
    inv_Z(i) = 1.0 / Z_star(i);  // as point_interaction_matrix computes it
  }
}

namespace {

// The lane arithmetic of lanes.hpp: the generic kernel takes the baseline's width (SSE2: two), the
// AVX2 one four, and both keep point i's sums in lane i mod 4 (the generic kernel in two halves).
// Each lane computes, operation for operation, what the scalar loop computes for its point: A, b
// and s - s* come out bit for bit the same on every instruction set, and the two kernels agree
// bit for bit too (tests/core/image_point_kernel_test.cpp).
using lanes::kWidth;
using lanes::Lanes2;
using lanes::Lanes4;
using lanes::load;

// The sums of G = A^T A and A^T b, each kept in four lanes (one per point modulo 4). Of G's 21 entries three are not summed:
// with the rows a (u) and c (v) of a point's W L-hat, a_1 = c_0 = 0 and c_1 = a_0 (both -w / Z),
// c_4 = -a_3 (both w x y): G_01 = 0, G_11 = G_00 and G_14 = -G_03 exactly.
enum Sum {
  kG00,
  kG02,
  kG03,
  kG04,
  kG05,
  kG12,
  kG13,
  kG15,
  kG22,
  kG23,
  kG24,
  kG25,
  kG33,
  kG34,
  kG35,
  kG44,
  kG45,
  kG55,
  kR0,
  kR1,
  kR2,
  kR3,
  kR4,
  kR5,
  kSums
};

// p[0..2 count) = (r_0, s_0, r_1, s_1, ...): a point's two rows are adjacent in a column of A,
// in b and in s - s*. With four lanes: in-lane unpacks, then the halves put together (vinsertf128
// and vperm2f128 with AVX; a general four-lane shuffle becomes vpermpd, several times slower on
// recent cores).
template <class V>
[[gnu::always_inline]] inline void store_interleaved(double* p, const V& r, const V& s, int count) {
  if (count == kWidth<V>) {
    if constexpr (kWidth<V> == 4) {
      const V even = __builtin_shufflevector(r, s, 0, 4, 2, 6);  // r_0 s_0 | r_2 s_2
      const V odd = __builtin_shufflevector(r, s, 1, 5, 3, 7);   // r_1 s_1 | r_3 s_3
      const V low = __builtin_shufflevector(even, odd, 0, 1, 4, 5);
      const V high = __builtin_shufflevector(even, odd, 2, 3, 6, 7);
      std::memcpy(p, &low, sizeof low);
      std::memcpy(p + 4, &high, sizeof high);
    } else {
      const V first = __builtin_shufflevector(r, s, 0, 2);
      const V second = __builtin_shufflevector(r, s, 1, 3);
      std::memcpy(p, &first, sizeof first);
      std::memcpy(p + 2, &second, sizeof second);
    }
    return;
  }
  for (int l = 0; l < count; ++l) {
    p[2 * l] = r[l];
    p[2 * l + 1] = s[l];
  }
}

template <class V, bool kLCurrent>
[[gnu::always_inline]] inline void stacks(int n, ImagePointColumns& current, const ReferencePointColumns& reference,
                                          const Intrinsics& K, ImagePointStacks& out) {
  const int padded = padded_points(n);
  const Eigen::Index stride = out.A.outerStride();
  // Every array through a local pointer: the stores below (memcpy) may alias anything in memory,
  // the vectors' own data pointers included, which would otherwise be reloaded at each block.
  double* const A = out.A.data();
  double* const b = out.b.data();
  double* const feature_error = out.feature_error.data();
  const double* const u = current.u.data();
  const double* const v = current.v.data();
  const double* const Z = current.Z.data();
  const double* const w_i = current.w.data();
  const double* const measured_i = current.measured.data();
  double* const x_i = current.x.data();
  double* const y_i = current.y.data();
  double* const inv_Z_i = current.inv_Z.data();
  const double* const x_star_i = reference.x.data();
  const double* const y_star_i = reference.y.data();
  const double* const inv_Z_star_i = reference.inv_Z.data();

  // The divisions first, in a loop of their own: m = K^-1 p (Intrinsics::normalized) and 1 / Z.
  // Two of them chained per point would otherwise stall the longer loop below, whose body is
  // too long for the processor to overlap one block's divisions with the next block's work.
  for (int i = 0; i < padded; i += kWidth<V>) {
    V p_u, p_v;
    load(p_u, u + i);
    load(p_v, v + i);
    const V y = (p_v - K.v0) / K.fy;
    const V x = (p_u - K.u0 - K.skew * y) / K.fx;
    std::memcpy(x_i + i, &x, sizeof x);
    std::memcpy(y_i + i, &y, sizeof y);
    if constexpr (kLCurrent) {
      V depth;
      load(depth, Z + i);
      const V inv_depth = 1.0 / depth;
      std::memcpy(inv_Z_i + i, &inv_depth, sizeof inv_depth);
    }
  }

  // kSlots sets of sums, so that point i adds into lane i mod 4 whatever the width.
  constexpr int kSlots = kPointLanes / kWidth<V>;
  const V zero = {};
  V sums[kSlots][kSums];
  for (auto& slot : sums)
    for (V& sum : slot) sum = zero;
  for (int i = 0; i < padded; i += kWidth<V>) {
    V x, y, w, measured, x_star, y_star;
    load(x, x_i + i);
    load(y, y_i + i);
    load(w, w_i + i);
    load(measured, measured_i + i);
    load(x_star, x_star_i + i);
    load(y_star, y_star_i + i);
    // The point L-hat is taken at: the current one (depth measured) or the reference.
    V lx = x, ly = y, inv_Z;
    if constexpr (kLCurrent) {
      load(inv_Z, inv_Z_i + i);
    } else {
      lx = x_star;
      ly = y_star;
      load(inv_Z, inv_Z_star_i + i);
    }

    // Eq. (4)'s s - s*, zero on a point not measured.
    const V ex = (x - x_star) * measured;
    const V ey = (y - y_star) * measured;
    // The two rows of W L-hat (interaction.hpp, times the weight):
    //   a = w [-1/Z, 0, x/Z, x y, -(1 + x^2), y],  c = w [0, -1/Z, y/Z, 1 + y^2, -x y, -x].
    const V a0 = w * -inv_Z;
    const V a2 = w * (lx * inv_Z);
    const V a3 = w * (lx * ly);
    const V a4 = w * -(1.0 + lx * lx);
    const V a5 = w * ly;
    const V c2 = w * (ly * inv_Z);
    const V c3 = w * (1.0 + ly * ly);
    const V c4 = w * (-lx * ly);
    const V c5 = w * -lx;
    // W (s - s*).
    const V b0 = w * ex;
    const V b1 = w * ey;

    const int count = std::min(kWidth<V>, n - i);
    store_interleaved(A + 2 * i, a0, zero, count);
    store_interleaved(A + stride + 2 * i, zero, a0, count);
    store_interleaved(A + 2 * stride + 2 * i, a2, c2, count);
    store_interleaved(A + 3 * stride + 2 * i, a3, c3, count);
    store_interleaved(A + 4 * stride + 2 * i, a4, c4, count);
    store_interleaved(A + 5 * stride + 2 * i, a5, c5, count);
    store_interleaved(b + 2 * i, b0, b1, count);
    store_interleaved(feature_error + 2 * i, ex, ey, count);

    // G += a^T a + c^T c and A^T b += a b_0 + c b_1, the zero products left out.
    V* const sum = sums[(i / kWidth<V>) % kSlots];
    sum[kG00] += a0 * a0;
    sum[kG02] += a0 * a2;
    sum[kG03] += a0 * a3;
    sum[kG04] += a0 * a4;
    sum[kG05] += a0 * a5;
    sum[kG12] += a0 * c2;
    sum[kG13] += a0 * c3;
    sum[kG15] += a0 * c5;
    sum[kG22] += a2 * a2 + c2 * c2;
    sum[kG23] += a2 * a3 + c2 * c3;
    sum[kG24] += a2 * a4 + c2 * c4;
    sum[kG25] += a2 * a5 + c2 * c5;
    sum[kG33] += a3 * a3 + c3 * c3;
    sum[kG34] += a3 * a4 + c3 * c4;
    sum[kG35] += a3 * a5 + c3 * c5;
    sum[kG44] += a4 * a4 + c4 * c4;
    sum[kG45] += a4 * a5 + c4 * c5;
    sum[kG55] += a5 * a5 + c5 * c5;
    sum[kR0] += a0 * b0;
    sum[kR1] += a0 * b1;
    sum[kR2] += a2 * b0 + c2 * b1;
    sum[kR3] += a3 * b0 + c3 * b1;
    sum[kR4] += a4 * b0 + c4 * b1;
    sum[kR5] += a5 * b0 + c5 * b1;
  }

  // The four lanes of one sum, added as (l_0 + l_1) + (l_2 + l_3).
  const auto lane_sum = [&sums](int k) {
    if constexpr (kSlots == 1) {
      return (sums[0][k][0] + sums[0][k][1]) + (sums[0][k][2] + sums[0][k][3]);
    } else {
      return (sums[0][k][0] + sums[0][k][1]) + (sums[1][k][0] + sums[1][k][1]);
    }
  };
  Eigen::Matrix<double, 6, 6>& G = out.G;
  const auto set = [&G](int r, int c, double value) { G(r, c) = G(c, r) = value; };
  set(0, 0, lane_sum(kG00));
  set(0, 1, 0.0);
  set(0, 2, lane_sum(kG02));
  set(0, 3, lane_sum(kG03));
  set(0, 4, lane_sum(kG04));
  set(0, 5, lane_sum(kG05));
  set(1, 1, G(0, 0));
  set(1, 2, lane_sum(kG12));
  set(1, 3, lane_sum(kG13));
  set(1, 4, -G(0, 3));
  set(1, 5, lane_sum(kG15));
  set(2, 2, lane_sum(kG22));
  set(2, 3, lane_sum(kG23));
  set(2, 4, lane_sum(kG24));
  set(2, 5, lane_sum(kG25));
  set(3, 3, lane_sum(kG33));
  set(3, 4, lane_sum(kG34));
  set(3, 5, lane_sum(kG35));
  set(4, 4, lane_sum(kG44));
  set(4, 5, lane_sum(kG45));
  set(5, 5, lane_sum(kG55));
  for (int j = 0; j < 6; ++j) out.A_t_b(j) = lane_sum(kR0 + j);
}

void stacks_generic(int n, ImagePointColumns& current, const ReferencePointColumns& reference,
                    const Intrinsics& K, bool L_current, ImagePointStacks& out) {
  if (L_current) {
    stacks<Lanes2, true>(n, current, reference, K, out);
  } else {
    stacks<Lanes2, false>(n, current, reference, K, out);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
constexpr bool kAvx2Built = true;
// The same kernel compiled for AVX2 (four lanes in one register), called only where the CPU has
// it: the binary stays generic (no -march), the wide path is chosen at run time.
__attribute__((target("avx2"))) void stacks_avx2(int n, ImagePointColumns& current,
                                                 const ReferencePointColumns& reference, const Intrinsics& K,
                                                 bool L_current, ImagePointStacks& out) {
  if (L_current) {
    stacks<Lanes4, true>(n, current, reference, K, out);
  } else {
    stacks<Lanes4, false>(n, current, reference, K, out);
  }
}
bool cpu_has_avx2() { return __builtin_cpu_supports("avx2"); }
#else
constexpr bool kAvx2Built = false;
void stacks_avx2(int n, ImagePointColumns& current, const ReferencePointColumns& reference, const Intrinsics& K,
                 bool L_current, ImagePointStacks& out) {
  stacks_generic(n, current, reference, K, L_current, out);
}
bool cpu_has_avx2() { return false; }
#endif

}  // namespace

void image_point_stacks(PointKernel kernel, int n, ImagePointColumns& current, const ReferencePointColumns& reference,
                        const Intrinsics& intrinsics, bool L_current, ImagePointStacks& out) {
  assert(kernel == PointKernel::kGeneric || kernel == PointKernel::kAvx2);
  if (kernel == PointKernel::kAvx2) {
    stacks_avx2(n, current, reference, intrinsics, L_current, out);
  } else {
    stacks_generic(n, current, reference, intrinsics, L_current, out);
  }
}

}  // namespace wvs::detail

namespace wvs {

bool avx2_supported() {
  static const bool supported = detail::kAvx2Built && detail::cpu_has_avx2();
  return supported;
}

PointKernel resolve_point_kernel(PointKernel kernel) {
  if (kernel == PointKernel::kAvx2 && !avx2_supported())
    throw InvalidInput("point_kernel", "one this CPU runs", "AVX2 on a CPU without it");
  if (kernel != PointKernel::kAuto) return kernel;
  return avx2_supported() ? PointKernel::kAvx2 : PointKernel::kGeneric;
}

}  // namespace wvs
