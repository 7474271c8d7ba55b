#include "wvs/weight.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>

#include "lanes.hpp"
#include "pixel_weights.hpp"
#include "wvs/check.hpp"

namespace wvs {
namespace {

// The exponents computed by repeated squaring: integers up to 64.
inline bool is_small_integer(double e) {
  return e >= 0.0 && e <= 64.0 && static_cast<double>(static_cast<int>(e)) == e;
}

// x^e for x >= 0. A small integer exponent (the paper's n = m = 3) is computed by repeated
// squaring, ~4 multiplications against ~100 instructions for std::pow, which dominated the
// weighted laws (a few ulps of difference, far below any tolerance of the weight).
inline double power(double x, double e) {
  if (is_small_integer(e)) {
    auto k = static_cast<unsigned>(e);
    double result = 1.0;
    for (double base = x; k != 0; k >>= 1, base *= base)
      if ((k & 1u) != 0) result *= base;
    return result;
  }
  return std::pow(x, e);
}

}  // namespace

void BellShape::validate() const {
  detail::require_positive("weighting.n", n);
  detail::require_positive("weighting.m", m);
}

BellValue bell(double x, double x_min, double x_max, const BellShape& shape) {
  if (!(x > x_min && x < x_max)) return {};  // also NaN x: not in the image, no weight
  const double x_med = 0.5 * (x_min + x_max);
  const double d = x - x_med;
  const double abs_d = std::abs(d);
  const double P = (x - x_min) * (x_max - x);
  const double d_2n = power(abs_d, 2.0 * shape.n);
  const double P_m = power(P, shape.m);
  const double f = d_2n / P_m;
  if (!(f <= 700.0)) return {};  // gamma < 1e-304: numerically zero, and so is its derivative
  const double value = std::exp(-f);
  // f' = 2n |d|^{2n-1} sign(d) / P^m + 2m d |d|^{2n} / P^{m+1}; the first term written as
  // 2n f / d, which is 0 at d = 0 for n > 1/2 and avoids |d|^{2n-1} blowing up for n < 1/2.
  const double first = (d == 0.0) ? 0.0 : 2.0 * shape.n * f / d;
  const double f_prime = first + 2.0 * shape.m * d * f / P;
  return {value, -f_prime * value};
}

namespace {

// The exponent f = |x - x_med|^{2n} / ((x - x_min)(x_max - x))^m of gamma = exp(-f), or +inf
// outside (x_min, x_max) (also for a NaN x).
inline double bell_exponent(double x, double x_min, double x_max, const BellShape& shape) {
  if (!(x > x_min && x < x_max)) return std::numeric_limits<double>::infinity();
  const double d = x - 0.5 * (x_min + x_max);
  return power(std::abs(d), 2.0 * shape.n) / power((x - x_min) * (x_max - x), shape.m);
}

}  // namespace

double point_weight(const Eigen::Ref<const Eigen::Vector2d>& p, const ImageBounds& bounds, const BellShape& shape) {
  // gamma(u) gamma(v) = exp(-(f_u + f_v)): one exponential and no derivative (the law's hot
  // path). Zero as in `bell` where it is below 1e-304 (f_u + f_v > 700, so also when either
  // factor is zero): the rule point_weights can follow, whose exponential clamps its argument
  // near -709 instead of going subnormal.
  const double f_u = bell_exponent(p.x(), bounds.u_min, bounds.u_max, shape);
  const double f_v = bell_exponent(p.y(), bounds.v_min, bounds.v_max, shape);
  if (!(f_u + f_v <= 700.0)) return 0.0;
  return std::exp(-(f_u + f_v));
}

double point_weight(const Eigen::Ref<const Eigen::Vector2d>& p, const ImageBounds& bounds, const BellShape& shape,
                    Eigen::Vector2d& J_gamma_p) {
  const BellValue gu = bell(p.x(), bounds.u_min, bounds.u_max, shape);
  const BellValue gv = bell(p.y(), bounds.v_min, bounds.v_max, shape);
  J_gamma_p = {gu.derivative * gv.value, gu.value * gv.derivative};
  return gu.value * gv.value;
}

namespace {

// Points per chunk of the vectorised weights: fixed-size arrays on the stack (no allocation),
// long enough that Eigen's packet loops dominate.
constexpr int kChunk = 64;
using Chunk = Eigen::Array<double, Eigen::Dynamic, 1, 0, kChunk, 1>;

// x^e element-wise for x >= 0, as `power` computes it: the same multiplications in the same order
// for an integer exponent (bit for bit), Eigen's pow otherwise.
void powers(const Chunk& x, double e, Chunk& result, Chunk& base) {
  if (is_small_integer(e)) {
    auto k = static_cast<unsigned>(e);
    result.setOnes(x.size());
    base = x;
    for (; k != 0; k >>= 1, base *= base)
      if ((k & 1u) != 0) result *= base;
    return;
  }
  result = x.pow(e);
}

// f = |x - x_med|^{2n} / ((x - x_min)(x_max - x))^m, as bell_exponent computes it, +inf outside
// (x_min, x_max) and for NaN.
template <class Segment>
void bell_exponents(const Segment& x, double x_min, double x_max, const BellShape& shape,
                    Chunk& f, Chunk& scratch_a, Chunk& scratch_b, Chunk& scratch_c) {
  Chunk& d_2n = scratch_a;
  Chunk& P_m = scratch_b;
  const double x_med = 0.5 * (x_min + x_max);
  f = (x - x_med).abs();
  powers(f, 2.0 * shape.n, d_2n, scratch_c);
  f = (x - x_min) * (x_max - x);
  powers(f, shape.m, P_m, scratch_c);
  // Eigen's select is evaluated one coefficient at a time: the quotient first, as packets, then
  // +inf where x is outside (a comparison the compiler vectorises).
  f = d_2n / P_m;
  for (Eigen::Index i = 0; i < f.size(); ++i)
    if (!(x(i) > x_min && x(i) < x_max)) f(i) = std::numeric_limits<double>::infinity();
}

using detail::lanes::kWidth;

// op(in_0 .. in_{K-1}, out) on each block of V over `count` entries; the last partial block
// through copies of the inputs padded with `pad`.
template <class V, std::size_t K, class Op>
[[gnu::always_inline]] inline void by_blocks(Eigen::Index count, const std::array<const double*, K>& in, double pad,
                                             double* out, const Op& op) {
  constexpr int kW = kWidth<V>;
  Eigen::Index i = 0;
  std::array<const double*, K> at;
  for (; i + kW <= count; i += kW) {
    for (std::size_t k = 0; k < K; ++k) at[k] = in[k] + i;
    op(at, out + i);
  }
  if (i == count) return;
  double tail[K][kW], out_tail[kW];
  for (std::size_t k = 0; k < K; ++k) {
    std::fill(tail[k], tail[k] + kW, pad);
    std::copy(in[k] + i, in[k] + count, tail[k]);
    at[k] = tail[k];
  }
  op(at, out_tail);
  std::copy(out_tail, out_tail + (count - i), out + i);
}

// gamma = exp(-f) where f <= 700, else 0 (point_weight's rule), by the lanes' exponential.
template <class V>
[[gnu::always_inline]] inline void weights_of_exponents(const double* f, Eigen::Index count, double* gamma) {
  by_blocks<V, 1>(count, {f}, std::numeric_limits<double>::infinity(), gamma, [](const auto& at, double* out) {
    V sum, value, result;
    detail::lanes::load(sum, at[0]);
    detail::lanes::exp_lanes(value, -sum);
    detail::lanes::select(result, sum <= V{} + 700.0, value, V{});
    detail::lanes::store(out, result);
  });
}

// The integer exponents 2n and m of a bell (both in [0, 64]: `power`'s repeated squaring).
struct IntegerBell {
  unsigned two_n = 0;
  unsigned m = 0;
};

std::optional<IntegerBell> integer_bell(const BellShape& shape) {
  if (!is_small_integer(2.0 * shape.n) || !is_small_integer(shape.m)) return std::nullopt;
  return IntegerBell{static_cast<unsigned>(2.0 * shape.n), static_cast<unsigned>(shape.m)};
}

// gamma_uv for integer exponents, every operation the scalar point_weight's but the exponential.
template <class V>
[[gnu::always_inline]] inline void integer_weights(const double* u, const double* v, Eigen::Index count,
                                                   const ImageBounds& bounds, const IntegerBell& bell,
                                                   double* gamma) {
  const ImageBounds local = bounds;  // a copy: the stores to gamma may alias `bounds`
  detail::lanes::with_exponents(bell.two_n, bell.m, [&](const auto& exponents) {
    by_blocks<V, 2>(count, {u, v}, 0.0, gamma, [&](const auto& at, double* out) {
      V p_u, p_v, result;
      detail::lanes::load(p_u, at[0]);
      detail::lanes::load(p_v, at[1]);
      detail::lanes::point_weight(result, p_u, p_v, local, exponents);
      detail::lanes::store(out, result);
    });
  });
}

void integer_weights_generic(const double* u, const double* v, Eigen::Index count, const ImageBounds& bounds,
                             const IntegerBell& bell, double* gamma) {
  integer_weights<detail::lanes::Lanes2>(u, v, count, bounds, bell, gamma);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// The same for AVX2, chosen at run time as the image-based kernel is (resolve_point_kernel).
__attribute__((target("avx2"))) void integer_weights_avx2(const double* u, const double* v, Eigen::Index count,
                                                          const ImageBounds& bounds, const IntegerBell& bell,
                                                          double* gamma) {
  integer_weights<detail::lanes::Lanes4>(u, v, count, bounds, bell, gamma);
}
#else
void integer_weights_avx2(const double* u, const double* v, Eigen::Index count, const ImageBounds& bounds,
                          const IntegerBell& bell, double* gamma) {
  integer_weights_generic(u, v, count, bounds, bell, gamma);
}
#endif

// integer_weights on the pixels as pairs (a measurement's 2 x n pixels, column by column), read
// by load_pairs instead of from two arrays: the same lanes, the same operations, the same bits.
// No lambda: GCC compiles a lambda's body for the baseline even inside the AVX2 clone, and did
// not inline this loop (4.5 times slower at n = 1024).
template <class V, class E>
[[gnu::always_inline]] inline void weights_of_pairs(const double* pairs, Eigen::Index count, const ImageBounds& bounds,
                                                    const E& exponents, double* gamma) {
  constexpr int kW = kWidth<V>;
  V p_u, p_v, result;
  Eigen::Index i = 0;
  for (; i + kW <= count; i += kW) {
    detail::lanes::load_pairs(p_u, p_v, pairs + 2 * i);
    detail::lanes::point_weight(result, p_u, p_v, bounds, exponents);
    detail::lanes::store(gamma + i, result);
  }
  if (i == count) return;
  // The last partial block as by_blocks pads it (0 in the lanes past the end).
  double tail[2 * kW] = {}, out_tail[kW];
  std::copy(pairs + 2 * i, pairs + 2 * count, tail);
  detail::lanes::load_pairs(p_u, p_v, tail);
  detail::lanes::point_weight(result, p_u, p_v, bounds, exponents);
  detail::lanes::store(out_tail, result);
  std::copy(out_tail, out_tail + (count - i), gamma + i);
}

// The shapes of lanes::with_exponents, dispatched by hand (above: no lambda).
template <class V>
[[gnu::always_inline]] inline void integer_weights_of_pairs(const double* pairs, Eigen::Index count,
                                                            const ImageBounds& bounds, const IntegerBell& bell,
                                                            double* gamma) {
  const ImageBounds local = bounds;  // a copy: the stores to gamma may alias `bounds`
  if (bell.two_n == 8 && bell.m == 4) {
    weights_of_pairs<V>(pairs, count, local, detail::lanes::FixedExponents<8, 4>{}, gamma);
  } else if (bell.two_n == 6 && bell.m == 3) {
    weights_of_pairs<V>(pairs, count, local, detail::lanes::FixedExponents<6, 3>{}, gamma);
  } else {
    weights_of_pairs<V>(pairs, count, local, detail::lanes::Exponents{bell.two_n, bell.m}, gamma);
  }
}

void integer_weights_of_pairs_generic(const double* pairs, Eigen::Index count, const ImageBounds& bounds,
                                      const IntegerBell& bell, double* gamma) {
  integer_weights_of_pairs<detail::lanes::Lanes2>(pairs, count, bounds, bell, gamma);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
__attribute__((target("avx2"))) void integer_weights_of_pairs_avx2(const double* pairs, Eigen::Index count,
                                                                   const ImageBounds& bounds, const IntegerBell& bell,
                                                                   double* gamma) {
  integer_weights_of_pairs<detail::lanes::Lanes4>(pairs, count, bounds, bell, gamma);
}
#else
void integer_weights_of_pairs_avx2(const double* pairs, Eigen::Index count, const ImageBounds& bounds,
                                   const IntegerBell& bell, double* gamma) {
  integer_weights_of_pairs_generic(pairs, count, bounds, bell, gamma);
}
#endif

}  // namespace

void point_weights(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& v,
                   const ImageBounds& bounds, const BellShape& shape, Eigen::Ref<Eigen::VectorXd> gamma,
                   PointKernel kernel) {
  assert(u.size() == v.size() && gamma.size() == u.size());
  if (const std::optional<IntegerBell> bell = integer_bell(shape)) {
    if (resolve_point_kernel(kernel) == PointKernel::kAvx2) {
      integer_weights_avx2(u.data(), v.data(), u.size(), bounds, *bell, gamma.data());
    } else {
      integer_weights_generic(u.data(), v.data(), u.size(), bounds, *bell, gamma.data());
    }
    return;
  }
  // Non-integer exponents: the powers by Eigen's pow, chunk by chunk, then the same exponential.
  Chunk f_u, f_v, a, b, c;
  for (Eigen::Index start = 0; start < u.size(); start += kChunk) {
    const Eigen::Index count = std::min<Eigen::Index>(kChunk, u.size() - start);
    bell_exponents(u.segment(start, count).array(), bounds.u_min, bounds.u_max, shape, f_u, a, b, c);
    bell_exponents(v.segment(start, count).array(), bounds.v_min, bounds.v_max, shape, f_v, a, b, c);
    a = f_u + f_v;
    weights_of_exponents<detail::lanes::Lanes2>(a.data(), count, gamma.data() + start);
  }
}

namespace detail {

void point_weights_of_pixels(const Eigen::Matrix2Xd& pixels, const ImageBounds& bounds, const BellShape& shape,
                             Eigen::Ref<Eigen::VectorXd> gamma, PointKernel kernel, Eigen::Ref<Eigen::VectorXd> u,
                             Eigen::Ref<Eigen::VectorXd> v) {
  assert(pixels.cols() == gamma.size() && u.size() == gamma.size() && v.size() == gamma.size());
  if (const std::optional<IntegerBell> bell = integer_bell(shape)) {
    if (resolve_point_kernel(kernel) == PointKernel::kAvx2) {
      integer_weights_of_pairs_avx2(pixels.data(), gamma.size(), bounds, *bell, gamma.data());
    } else {
      integer_weights_of_pairs_generic(pixels.data(), gamma.size(), bounds, *bell, gamma.data());
    }
    return;
  }
  u = pixels.row(0).transpose();
  v = pixels.row(1).transpose();
  point_weights(u, v, bounds, shape, gamma, kernel);
}

}  // namespace detail

double rescale_faded_weights(const Eigen::Ref<const Eigen::Matrix2Xd>& pixels,
                             const Eigen::Ref<const MeasuredMask>& measured, const ImageBounds& bounds,
                             const BellShape& shape, Eigen::Ref<Eigen::VectorXd> gamma) {
  assert(pixels.cols() == gamma.size() && measured.size() == gamma.size());
  double largest = 0.0;
  for (Eigen::Index i = 0; i < gamma.size(); ++i)
    if (measured(i)) largest = std::max(largest, gamma(i));
  if (largest >= std::exp(-kFadedWeightExponent)) return 0.0;
  const auto exponent = [&](Eigen::Index i) {
    return bell_exponent(pixels(0, i), bounds.u_min, bounds.u_max, shape) +
           bell_exponent(pixels(1, i), bounds.v_min, bounds.v_max, shape);
  };
  double f_min = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < gamma.size(); ++i)
    if (measured(i)) f_min = std::min(f_min, exponent(i));
  // No measured point strictly inside the bounds (or none measured): nothing to rescale.
  if (!(f_min < std::numeric_limits<double>::infinity())) return 0.0;
  const double s = std::max(0.0, f_min - kFadedWeightExponent);
  for (Eigen::Index i = 0; i < gamma.size(); ++i) {
    if (!measured(i)) continue;
    const double f = exponent(i) - s;
    gamma(i) = f <= 700.0 ? std::exp(-f) : 0.0;
  }
  return s;
}

namespace {
// Below this sum of squared weights (1e-280, far above the smallest normal double 2.2e-308)
// Eq. (10) is computed on weights scaled by the largest, so that the sum neither underflows nor
// loses digits to subnormals.
constexpr double kSmallestSquaredNorm = 1e-280;
}  // namespace

void redistribute_weights(const Eigen::Ref<const Eigen::VectorXd>& gamma_uv, Eigen::Ref<Eigen::VectorXd> gamma) {
  assert(gamma.size() == gamma_uv.size());
  const double sum_sq = gamma_uv.squaredNorm();
  const double n = static_cast<double>(gamma_uv.size());
  // Eq. (10): redistribute so that sum(gamma_i^2) = n.
  if (sum_sq >= kSmallestSquaredNorm) {
    gamma = std::sqrt(n / sum_sq) * gamma_uv;
    return;
  }
  // Weights whose squares underflow (every point near the border, which a law that degrades
  // gracefully still servos on): the same, scaled by the largest weight first.
  const double largest = gamma_uv.maxCoeff();
  if (!(largest > 0.0)) throw InsufficientFeatures("weights", 1, 0);
  gamma = gamma_uv / largest;
  gamma *= std::sqrt(n / gamma.squaredNorm());
}

}  // namespace wvs
