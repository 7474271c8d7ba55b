#pragma once
// Implementation detail of core/src (not installed): arithmetic on two or four doubles at once,
// shared by the image-based law's per-point kernel (image_point_kernel.cpp) and the vectorised
// weights of Section III-A (weight.cpp, point_weights).
//
// The vector extension GCC and Clang share: the generic code takes the baseline's width (SSE2:
// two doubles), the AVX2 clones four. Arithmetic on a vector is lane by lane and in the order
// written, so each lane computes, operation for operation, what the scalar code computes for its
// point, and the two widths agree bit for bit. No FMA: the AVX2 clones are not given it, so
// neither width contracts a * b + c.
//
// Helpers take and give their lanes by reference: a vector argument by value would change the
// calling convention between the generic and the AVX2 code (GCC's -Wpsabi). They are always
// inlined, so that the AVX2 clones get them compiled for AVX2; for the same reason the bits of a
// vector are reinterpreted with __builtin_bit_cast, not std::bit_cast (a function returning one).

#include <cstdint>
#include <cstring>
#include <limits>

#include "wvs/camera.hpp"

namespace wvs::detail::lanes {

typedef double Lanes2 __attribute__((vector_size(2 * sizeof(double))));
typedef double Lanes4 __attribute__((vector_size(4 * sizeof(double))));

template <class V>
constexpr int kWidth = static_cast<int>(sizeof(V) / sizeof(double));

/// The signed 64-bit integer vector of V's width: what a comparison of two V gives (-1 or 0 per lane).
template <class V>
using Mask = decltype(V{} < V{});

template <class V>
[[gnu::always_inline]] inline void load(V& lanes, const double* p) {
  std::memcpy(&lanes, p, sizeof lanes);
}

template <class V>
[[gnu::always_inline]] inline void store(double* p, const V& lanes) {
  std::memcpy(p, &lanes, sizeof lanes);
}

/// u and v of kWidth<V> consecutive points stored as pairs (u_0, v_0, u_1, v_1, ...), as a
/// measurement's 2 x n pixels are: two loads and two shuffles, the values unchanged.
template <class V>
[[gnu::always_inline]] inline void load_pairs(V& u, V& v, const double* pairs) {
  V a, b;
  load(a, pairs);
  load(b, pairs + kWidth<V>);
  if constexpr (kWidth<V> == 2) {
    u = __builtin_shufflevector(a, b, 0, 2);
    v = __builtin_shufflevector(a, b, 1, 3);
  } else {
    static_assert(kWidth<V> == 4);
    u = __builtin_shufflevector(a, b, 0, 2, 4, 6);
    v = __builtin_shufflevector(a, b, 1, 3, 5, 7);
  }
}

/// out = mask ? a : b, lane by lane (mask from a comparison): the bits of a or of b.
template <class V>
[[gnu::always_inline]] inline void select(V& out, const Mask<V>& mask, const V& a, const V& b) {
  using I = Mask<V>;
  out = __builtin_bit_cast(V, (__builtin_bit_cast(I, a) & mask) | (__builtin_bit_cast(I, b) & ~mask));
}

/// out = |x|, lane by lane: the sign bit cleared.
template <class V>
[[gnu::always_inline]] inline void abs(V& out, const V& x) {
  using I = Mask<V>;
  out = __builtin_bit_cast(V, __builtin_bit_cast(I, x) & std::numeric_limits<std::int64_t>::max());
}

/// out = x^k for x >= 0 and an integer k: the multiplications of weight.cpp's scalar `power`,
/// in its order (bit for bit the scalar result).
template <class V>
[[gnu::always_inline]] inline void power(V& out, const V& x, unsigned k) {
  V base = x;
  out = V{} + 1.0;
  for (; k != 0; k >>= 1, base *= base)
    if ((k & 1u) != 0) out *= base;
}

/// The range exp_lanes is defined on: a wider argument is clamped to it (NaN to its lower end).
inline constexpr double kExpLowest = -708.0;
inline constexpr double kExpHighest = 708.0;

/// out = exp(x), lane by lane, for x in [kExpLowest, kExpHighest] (clamped to it): Cody and
/// Waite's reduction x = k ln 2 + r, |r| <= ln 2 / 2 (ln 2 in two parts, so that k ln2_hi is exact
/// for |k| <= 1022), exp(r) by Cephes' rational approximation 1 + 2 r P(r^2) / (Q(r^2) - r P(r^2))
/// (S. L. Moshier, Methods and Programs for Mathematical Functions, 1989; relative error of the
/// approximation below 2.1e-16 on that interval), and 2^k put in the exponent's bits (k in
/// [-1021, 1021], 2^k normal). The rounding of k ln 2 to an integer is the add-and-subtract of
/// 1.5 * 2^52 (round to nearest, |x log2 e| < 2^51), and the same bits give k as an integer.
/// Error against std::exp: tests/core/weight_test.cpp measures it (the weights are its only use,
/// on x in [-700, 0]).
template <class V>
[[gnu::always_inline]] inline void exp_lanes(V& out, const V& x) {
  using I = Mask<V>;
  const V lowest = V{} + kExpLowest, highest = V{} + kExpHighest;
  V clamped;
  select(clamped, x > lowest, x, lowest);  // NaN: not greater, the lower end
  select(clamped, clamped < highest, clamped, highest);
  constexpr double kLog2e = 1.4426950408889634074;
  constexpr double kLn2Hi = 0.693145751953125;          // 22 significant bits
  constexpr double kLn2Lo = 1.42860682030941723212e-6;  // ln 2 - kLn2Hi
  constexpr double kRound = 6755399441055744.0;         // 1.5 * 2^52
  const V shifted = clamped * kLog2e + kRound;
  const V k = shifted - kRound;
  const V r = (clamped - k * kLn2Hi) - k * kLn2Lo;
  const V rr = r * r;
  const V p = r * ((1.26177193074810590878e-4 * rr + 3.02994407707441961300e-2) * rr + 9.99999999999999999910e-1);
  const V q = ((3.00198505138664455042e-6 * rr + 2.52448340349684104192e-3) * rr + 2.27265548208155028766e-1) * rr +
              2.00000000000000000009e0;
  const V exp_r = 1.0 + 2.0 * (p / (q - p));
  // 2^k: k + 1023 in the exponent's field. The low bits of `shifted` hold 2^51 + k.
  const I exponent = (__builtin_bit_cast(I, shifted) - __builtin_bit_cast(std::int64_t, kRound) + 1023) << 52;
  out = exp_r * __builtin_bit_cast(V, exponent);
}

/// The bell's exponent f = |x - x_med|^{2n} / ((x - x_min)(x_max - x))^m (weight.hpp), for
/// integer exponents two_n = 2n and m, as weight.cpp's scalar bell_exponent computes it (bit for
/// bit), +inf outside (x_min, x_max) and for NaN.
template <class V>
[[gnu::always_inline]] inline void bell_exponent(V& f, const V& x, double x_min, double x_max, unsigned two_n,
                                                 unsigned m) {
  using I = Mask<V>;
  const double x_med = 0.5 * (x_min + x_max);
  const V d = x - x_med;
  V abs_d;
  abs(abs_d, d);
  V d_2n, P_m;
  power(d_2n, abs_d, two_n);
  power(P_m, (x - x_min) * (x_max - x), m);
  const I inside = (x > V{} + x_min) & (x < V{} + x_max);
  select(f, inside, d_2n / P_m, V{} + std::numeric_limits<double>::infinity());
}

/// The integer exponents 2n and m of a bell, known when the loop runs.
struct Exponents {
  unsigned two_n;
  unsigned m;
};

/// The same known at compile time: power's loop unrolled, its tests gone (the shapes the laws
/// use most: the default (4, 4), 2n = 8 and m = 4, and the paper's (3, 3)).
template <unsigned kTwoN, unsigned kM>
struct FixedExponents {
  static constexpr unsigned two_n = kTwoN;
  static constexpr unsigned m = kM;
};

/// f(exponents) with the exponents as FixedExponents where they are one of those shapes.
template <class F>
[[gnu::always_inline]] inline void with_exponents(unsigned two_n, unsigned m, F&& f) {
  if (two_n == 8 && m == 4) {
    f(FixedExponents<8, 4>{});
  } else if (two_n == 6 && m == 3) {
    f(FixedExponents<6, 3>{});
  } else {
    f(Exponents{two_n, m});
  }
}

/// gamma_uv = exp(-(f_u + f_v)) for integer exponents two_n = 2n and m (Exponents or
/// FixedExponents), and 0 where f_u + f_v > 700 (weight.cpp's point_weight rule).
template <class V, class E>
[[gnu::always_inline]] inline void point_weight(V& gamma, const V& u, const V& v, const ImageBounds& bounds,
                                                const E& exponents) {
  V f_u, f_v;
  bell_exponent(f_u, u, bounds.u_min, bounds.u_max, exponents.two_n, exponents.m);
  bell_exponent(f_v, v, bounds.v_min, bounds.v_max, exponents.two_n, exponents.m);
  const V f = f_u + f_v;
  V value;
  exp_lanes(value, -f);
  select(gamma, f <= V{} + 700.0, value, V{});
}

}  // namespace wvs::detail::lanes
