#include "invariant_point_kernel.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>

#include "invariant_rows.hpp"
#include "lanes.hpp"

namespace wvs::detail {

InvariantPointColumns::InvariantPointColumns(int n)
    : u(Eigen::VectorXd::Zero(padded_points(n))),
      v(Eigen::VectorXd::Zero(padded_points(n))),
      Z(Eigen::VectorXd::Ones(padded_points(n))),
      w(Eigen::VectorXd::Zero(padded_points(n))),
      measured(Eigen::VectorXd::Zero(padded_points(n))),
      gamma(Eigen::VectorXd::Zero(padded_points(n))),
      p_u(Eigen::VectorXd::Zero(padded_points(n))),
      p_v(Eigen::VectorXd::Zero(padded_points(n))),
      x(Eigen::VectorXd::Zero(padded_points(n))),
      y(Eigen::VectorXd::Zero(padded_points(n))),
      inv_Z(Eigen::VectorXd::Zero(padded_points(n))),
      q_L0(Eigen::VectorXd::Zero(padded_points(n))),
      q_L1(Eigen::VectorXd::Zero(padded_points(n))),
      e0(Eigen::VectorXd::Zero(padded_points(n))),
      e1(Eigen::VectorXd::Zero(padded_points(n))) {}

InvariantReferenceColumns::InvariantReferenceColumns(const Eigen::Matrix2Xd& p, const Eigen::Matrix2Xd& m,
                                                     const Eigen::VectorXd& Z) {
  const auto n = static_cast<int>(Z.size());
  p_u = p_v = x = y = inv_Z = Eigen::VectorXd::Zero(padded_points(n));
  pairs = Eigen::VectorXd::Zero(2 * padded_points(n));
  for (int i = 0; i < n; ++i) {
    p_u(i) = pairs(2 * i) = p(0, i);
    p_v(i) = pairs(2 * i + 1) = p(1, i);
    x(i) = m(0, i);
    y(i) = m(1, i);
    inv_Z(i) = 1.0 / Z(i);  // as point_interaction_matrix computes it
  }
}

namespace {

// The lane arithmetic of lanes.hpp: the generic kernel takes the baseline's width (SSE2: two), the
// AVX2 one four, and both keep point i's sums in lane i mod 4 (the generic kernel in two sets of
// sums, kSlots). No lambdas below: a lambda's body is a function of its own, not compiled for AVX2
// in the AVX2 copy.
using lanes::kWidth;
using lanes::Lanes2;
using lanes::Lanes4;
using lanes::load;
using lanes::store;

// p[0 .. 3 count) = (a_0, b_0, c_0, a_1, b_1, c_1, ...): a point's three rows are adjacent in a
// column of A, in b, in q - q* and in q (3 x n, column-major).
template <class V>
[[gnu::always_inline]] inline void store_triplets(double* p, const V& a, const V& b, const V& c, int count) {
  if (count == kWidth<V>) {
    if constexpr (kWidth<V> == 4) {
      const V ab_low = __builtin_shufflevector(a, b, 0, 4, 1, 5);      // a0 b0 a1 b1
      const V ab_high = __builtin_shufflevector(a, b, 2, 6, 3, 7);     // a2 b2 a3 b3
      const V first = __builtin_shufflevector(ab_low, c, 0, 1, 4, 2);  // a0 b0 c0 a1
      const V b1_a2_b2 = __builtin_shufflevector(ab_low, ab_high, 3, 3, 4, 5);
      const V second = __builtin_shufflevector(b1_a2_b2, c, 0, 5, 2, 3);  // b1 c1 a2 b2
      const V third = __builtin_shufflevector(ab_high, c, 6, 2, 3, 7);    // c2 a3 b3 c3
      store(p, first);
      store(p + 4, second);
      store(p + 8, third);
    } else {
      const V first = __builtin_shufflevector(a, b, 0, 2);   // a0 b0
      const V second = __builtin_shufflevector(c, a, 0, 3);  // c0 a1
      const V third = __builtin_shufflevector(b, c, 1, 3);   // b1 c1
      store(p, first);
      store(p + 2, second);
      store(p + 4, third);
    }
    return;
  }
  for (int l = 0; l < count; ++l) {
    p[3 * l] = a[l];
    p[3 * l + 1] = b[l];
    p[3 * l + 2] = c[l];
  }
}

// The same with c = 0 (the third row of every point of A, b and q - q*): in-lane unpacks, and
// halves put together, no general four-lane shuffle.
template <class V>
[[gnu::always_inline]] inline void store_pairs(double* p, const V& a, const V& b, int count) {
  const V zero = {};
  if (count == kWidth<V>) {
    if constexpr (kWidth<V> == 4) {
      const V ab_even = __builtin_shufflevector(a, b, 0, 4, 2, 6);            // a0 b0 | a2 b2
      const V ab_odd = __builtin_shufflevector(a, b, 1, 5, 3, 7);             // a1 b1 | a3 b3
      const V zero_a = __builtin_shufflevector(zero, ab_odd, 0, 4, 2, 6);     // 0 a1 | 0 a3
      const V b_zero = __builtin_shufflevector(ab_odd, zero, 1, 5, 3, 7);     // b1 0 | b3 0
      const V first = __builtin_shufflevector(ab_even, zero_a, 0, 1, 4, 5);   // a0 b0 0 a1
      const V second = __builtin_shufflevector(b_zero, ab_even, 0, 1, 6, 7);  // b1 0 a2 b2
      const V third = __builtin_shufflevector(zero_a, b_zero, 2, 3, 6, 7);    // 0 a3 b3 0
      store(p, first);
      store(p + 4, second);
      store(p + 8, third);
    } else {
      const V first = __builtin_shufflevector(a, b, 0, 2);      // a0 b0
      const V second = __builtin_shufflevector(zero, a, 0, 3);  // 0 a1
      const V third = __builtin_shufflevector(b, zero, 1, 2);   // b1 0
      store(p, first);
      store(p + 2, second);
      store(p + 4, third);
    }
    return;
  }
  store_triplets(p, a, b, zero, count);
}

// The four lanes of one sum, added as (l_0 + l_1) + (l_2 + l_3) on either width.
template <class V, int kSlots>
[[gnu::always_inline]] inline double lane_sum(const V (&slots)[kSlots]) {
  if constexpr (kSlots == 1) {
    return (slots[0][0] + slots[0][1]) + (slots[0][2] + slots[0][3]);
  } else {
    return (slots[0][0] + slots[0][1]) + (slots[1][0] + slots[1][1]);
  }
}

// The measured flags of points i .. i + width - 1 as 1.0 or 0.0.
template <class V>
[[gnu::always_inline]] inline void measured_lanes(V& measured, const bool* is_measured) {
  for (int l = 0; l < kWidth<V>; ++l) measured[l] = is_measured[l] ? 1.0 : 0.0;
}

template <class V>
[[gnu::always_inline]] inline int gather(const FeatureMeasurement& measurement, bool needs_depth,
                                         InvariantPointColumns& current) {
  using I = lanes::Mask<V>;
  const auto n = static_cast<int>(measurement.measured.size());
  const bool* const is_measured = measurement.measured.data();
  const double* const pixels = measurement.pixels.data();
  const double* const depths = measurement.depths.data();
  double* const u_i = current.u.data();
  double* const v_i = current.v.data();
  double* const Z_i = current.Z.data();
  double* const measured_i = current.measured.data();
  const V zero = {}, one = zero + 1.0, largest = zero + std::numeric_limits<double>::max();
  // FeatureMeasurement::validate_point: a finite pixel (|x| <= max is false for NaN and +-inf)
  // and, if read, a finite depth > 0; `bad` collects the measured points that fail.
  I bad = {};
  V measured_count = zero;
  int i = 0;
  for (; i + kWidth<V> <= n; i += kWidth<V>) {
    // Column i of the 2 x n pixels: (u_i, v_i) adjacent.
    V first, second;
    load(first, pixels + 2 * i);
    load(second, pixels + 2 * i + kWidth<V>);
    V u, v;
    if constexpr (kWidth<V> == 4) {
      u = __builtin_shufflevector(first, second, 0, 2, 4, 6);
      v = __builtin_shufflevector(first, second, 1, 3, 5, 7);
    } else {
      u = __builtin_shufflevector(first, second, 0, 2);
      v = __builtin_shufflevector(first, second, 1, 3);
    }
    V measured;
    measured_lanes(measured, is_measured + i);
    const I is_in = measured > zero;
    V abs_u, abs_v;
    lanes::abs(abs_u, u);
    lanes::abs(abs_v, v);
    I valid = (abs_u <= largest) & (abs_v <= largest);
    V Z = one;
    if (needs_depth) {
      V depth;
      load(depth, depths + i);
      valid &= (depth > zero) & (depth <= largest);
      lanes::select(Z, is_in, depth, one);
    }
    bad |= is_in & ~valid;
    V u_in, v_in;
    lanes::select(u_in, is_in, u, zero);
    lanes::select(v_in, is_in, v, zero);
    store(u_i + i, u_in);
    store(v_i + i, v_in);
    store(Z_i + i, Z);
    store(measured_i + i, measured);
    measured_count += measured;
  }
  int count = 0;
  for (int l = 0; l < kWidth<V>; ++l) {
    if (bad[l] != 0) return -1;
    count += static_cast<int>(measured_count[l]);
  }
  // The last points, fewer than a block, one by one.
  for (; i < n; ++i) {
    if (!is_measured[i]) {
      u_i[i] = v_i[i] = measured_i[i] = 0.0;
      Z_i[i] = 1.0;
      continue;
    }
    const double u = pixels[2 * i], v = pixels[2 * i + 1], Z = needs_depth ? depths[i] : 1.0;
    if (!(std::abs(u) <= std::numeric_limits<double>::max() && std::abs(v) <= std::numeric_limits<double>::max() &&
          Z > 0.0 && Z <= std::numeric_limits<double>::max()))
      return -1;
    u_i[i] = u;
    v_i[i] = v;
    Z_i[i] = Z;
    measured_i[i] = 1.0;
    ++count;
  }
  return count;
}

template <class V, bool kLCurrent>
[[gnu::always_inline]] inline int coordinates(int n, const Eigen::Matrix3d& N, const Intrinsics& K, bool weighting,
                                              InvariantPointColumns& current) {
  const int padded = padded_points(n);
  const double* const u = current.u.data();
  const double* const v = current.v.data();
  const double* const Z = current.Z.data();
  const double* const measured_i = current.measured.data();
  double* const w_i = current.w.data();
  double* const p_u = current.p_u.data();
  double* const p_v = current.p_v.data();
  double* const x_i = current.x.data();
  double* const y_i = current.y.data();
  double* const inv_Z_i = current.inv_Z.data();
  const double n00 = N(0, 0), n02 = N(0, 2), n11 = N(1, 1), n12 = N(1, 2);
  const V zero = {};
  V weighted = zero;
  for (int i = 0; i < padded; i += kWidth<V>) {
    // The row weight: gamma_uv (point_weights) or 1 on a measured point, 0 elsewhere.
    V measured, w = zero;
    load(measured, measured_i + i);
    if (weighting) {
      V gamma_uv;
      load(gamma_uv, w_i + i);
      lanes::select(w, measured > zero, gamma_uv, zero);
    } else {
      w = measured;
    }
    store(w_i + i, w);
    lanes::select(w, w > zero, zero + 1.0, zero);
    weighted += w;
    V pixel_u, pixel_v;
    load(pixel_u, u + i);
    load(pixel_v, v + i);
    // p~ = N p, N the image normalization (diagonal scale plus offset).
    const V normalized_u = n00 * pixel_u + n02;
    const V normalized_v = n11 * pixel_v + n12;
    store(p_u + i, normalized_u);
    store(p_v + i, normalized_v);
    if constexpr (kLCurrent) {
      // m = K^-1 p (Intrinsics::normalized) and 1 / Z, for L_m of the current point.
      const V y = (pixel_v - K.v0) / K.fy;
      const V x = (pixel_u - K.u0 - K.skew * y) / K.fx;
      store(x_i + i, x);
      store(y_i + i, y);
      V depth;
      load(depth, Z + i);
      const V inv_depth = 1.0 / depth;
      store(inv_Z_i + i, inv_depth);
    }
  }
  int count = 0;
  for (int l = 0; l < kWidth<V>; ++l) count += static_cast<int>(weighted[l]);
  return count;
}

// Coordinate `coordinate` (0: u, 1: v) of space `space_index`'s (0: current, 1: reference) sums
// in second_moments: lanes 0, 1 and 2, 3 of one four-lane set, or the two two-lane sets.
template <class V, int kSets>
[[gnu::always_inline]] inline double set_lane(const V (&sums)[kSets], int space_index, int coordinate) {
  if constexpr (kSets == 1) {
    return sums[0][2 * space_index + coordinate];
  } else {
    return sums[space_index][coordinate];
  }
}

// Eq. (11)'s six sums of both spaces, each entry added in the points' order as set_second_moment
// adds it, one addition a point on each sum (so that the result is set_second_moment's bit for
// bit): with p = (u, v) in two lanes, s_pp += (w p) p = ((w u) u, (w v) v), s_p += w p = (w u,
// w v), s_uv += (w u) v (in both lanes), sum_w += w. Four lanes hold the current point and the
// reference one, two lanes one of them (kSets = 2).
template <class V>
[[gnu::always_inline]] inline void second_moments(int n, InvariantPointColumns& current,
                                                  const InvariantReferenceColumns& reference, InvariantSpace& space,
                                                  InvariantSpace& reference_space) {
  constexpr int kSets = 4 / kWidth<V>;
  const double* const gamma = current.gamma.data();
  const double* const u = current.p_u.data();
  const double* const v = current.p_v.data();
  const double* const pairs_star = reference.pairs.data();
  V pp[kSets] = {}, p1[kSets] = {}, uv[kSets] = {};
  double sum_w = 0.0;
  int weighted = 0;
  for (int i = 0; i < n; ++i) {
    const double g = gamma[i];
    weighted += g > 0.0 ? 1 : 0;
    const double w = g * g;
    sum_w += w;
    V p[kSets];
    if constexpr (kSets == 1) {
      p[0] = V{u[i], v[i], pairs_star[2 * i], pairs_star[2 * i + 1]};
    } else {
      p[0] = V{u[i], v[i]};
      p[1] = V{pairs_star[2 * i], pairs_star[2 * i + 1]};
    }
    for (int k = 0; k < kSets; ++k) {
      const V wp = w * p[k];
      pp[k] += wp * p[k];
      p1[k] += wp;
      if constexpr (kSets == 1) {
        uv[k] += __builtin_shufflevector(wp, wp, 0, 0, 2, 2) * __builtin_shufflevector(p[k], p[k], 1, 1, 3, 3);
      } else {
        uv[k] += __builtin_shufflevector(wp, wp, 0, 0) * __builtin_shufflevector(p[k], p[k], 1, 1);
      }
    }
  }
  space.weighted_points = reference_space.weighted_points = weighted;
  current.sum_w = sum_w;
  if (weighted == 0) return;  // S left as it was (set_second_moment)
  second_moment_of_sums(
      {set_lane(pp, 0, 0), set_lane(uv, 0, 0), set_lane(p1, 0, 0), set_lane(pp, 0, 1), set_lane(p1, 0, 1), sum_w},
      space.S);
  second_moment_of_sums(
      {set_lane(pp, 1, 0), set_lane(uv, 1, 0), set_lane(p1, 1, 0), set_lane(pp, 1, 1), set_lane(p1, 1, 1), sum_w},
      reference_space.S);
}

// T^-1 p~ for an upper-triangular T^-1 (all nine entries read, in Eigen's order of
// InvariantSpace::q: column 2 plus the product of the first two columns with p~), on measured
// points; 0 elsewhere.
template <class V>
[[gnu::always_inline]] inline void invariant_point(V (&q)[3], const Eigen::Matrix3d& T_inverse, const V& p_u,
                                                   const V& p_v, const V& measured) {
  for (int r = 0; r < 3; ++r) q[r] = (T_inverse(r, 2) + (T_inverse(r, 0) * p_u + T_inverse(r, 1) * p_v)) * measured;
}

// The entries of L_mi (interaction.hpp) that differ: L_m = [-1/Z, 0, x/Z, x y, -(1 + x^2), y;
// 0, -1/Z, y/Z, 1 + y^2, -x y, -x] is, up to signs, made of 1/Z, x/Z, x y, 1 + x^2, y, y/Z,
// 1 + y^2 and x.
enum Distinct { kInvZ, kXOverZ, kXY, kOnePlusXX, kY, kYOverZ, kOnePlusYY, kX, kDistinct };

template <class V>
[[gnu::always_inline]] inline void distinct_entries(V (&l)[kDistinct], const V& x, const V& y, const V& inv_Z) {
  l[kInvZ] = inv_Z;
  l[kXOverZ] = x * inv_Z;
  l[kXY] = x * y;
  l[kOnePlusXX] = 1.0 + x * x;
  l[kY] = y;
  l[kYOverZ] = y * inv_Z;
  l[kOnePlusYY] = 1.0 + y * y;
  l[kX] = x;
}

// G_i = T_m^-1 L_mi (rows 0 and 1; row 1 starts with a zero, g1[0] not set), its entries as
// invariant_rows_uncorrected forms them: row 0 = t00 l0 + t01 l1, row 1 = t11 l1. A product with
// an exact zero of L_m adds nothing to a non-zero entry (and is left out), so that each entry is
// the scalar loop's.
template <class V>
[[gnu::always_inline]] inline void point_rows(V (&g0)[6], V (&g1)[6], double t00, double t01, double t11, const V& x,
                                              const V& y, const V& inv_Z) {
  V l[kDistinct];
  distinct_entries(l, x, y, inv_Z);
  const V l0[6] = {-l[kInvZ], V{}, l[kXOverZ], l[kXY], -l[kOnePlusXX], l[kY]};
  const V l1[6] = {V{}, -l[kInvZ], l[kYOverZ], l[kOnePlusYY], -l[kXY], -l[kX]};  // -(x y) = (-x) y exactly
  g0[0] = t00 * l0[0];
  g0[1] = t01 * l1[1];
#pragma GCC unroll 4
  for (int k = 2; k < 6; ++k) g0[k] = t00 * l0[k] + t01 * l1[k];
#pragma GCC unroll 5
  for (int k = 1; k < 6; ++k) g1[k] = t11 * l1[k];
}

template <class V, bool kLCurrent>
[[gnu::always_inline]] inline void stacks(int n, InvariantPointColumns& current,
                                          const InvariantReferenceColumns& reference, const InvariantSpaces& spaces,
                                          InvariantPointStacks& out) {
  const int padded = padded_points(n);
  constexpr int kSlots = kPointLanes / kWidth<V>;
  const Eigen::Index stride = out.A.outerStride();
  // Every array through a local pointer: the stores below (memcpy) may alias anything in memory,
  // the vectors' own data pointers included, which would otherwise be reloaded at each block.
  double* const A = out.A.data();
  double* const b_out = out.b.data();
  double* const feature_error = out.feature_error.data();
  double* const q_out = out.q.data();
  double* const q_star_out = out.q_star.data();
  const double* const p_u_i = current.p_u.data();
  const double* const p_v_i = current.p_v.data();
  const double* const measured_i = current.measured.data();
  const double* const gamma_i = current.gamma.data();
  const double* const w_i = current.w.data();
  const double* const p_u_star_i = reference.p_u.data();
  const double* const p_v_star_i = reference.p_v.data();
  double* const q_L0_i = current.q_L0.data();
  double* const q_L1_i = current.q_L1.data();
  double* const e0_i = current.e0.data();
  double* const e1_i = current.e1.data();
  // The point L_q is taken at: the current one (m, 1/Z, q) or the reference (m*, 1/Z*, q*).
  const double* const x_i = kLCurrent ? current.x.data() : reference.x.data();
  const double* const y_i = kLCurrent ? current.y.data() : reference.y.data();
  const double* const inv_Z_i = kLCurrent ? current.inv_Z.data() : reference.inv_Z.data();
  const Eigen::Matrix3d& T_inverse = spaces.T_inverse;
  const Eigen::Matrix3d& T_star_inverse = spaces.T_star_inverse;
  // Only the upper-left 2 x 2 block of T_m^-1 acts on L_m, whose third row is zero.
  const double t00 = spaces.T_m_inverse(0, 0), t01 = spaces.T_m_inverse(0, 1), t11 = spaces.T_m_inverse(1, 1);
  const V zero = {};

  // L_q's first pass (invariant_rows_uncorrected): sum_j w_j q_jk L_mj for k = a, b, c, the
  // coordinates of q_j, w_j = gamma_j^2, as the sums of L_mj's distinct entries;
  // [k][entry][slot]. Then q, q* (Eq. 16, 17) stored, and what the second pass reads of them.
  V first[3][kDistinct][kSlots];
  for (auto& k : first)
    for (auto& entry : k)
      for (V& slot : entry) slot = zero;
  for (int i = 0; i < padded; i += kWidth<V>) {
    V p_u, p_v, p_u_star, p_v_star, measured, gamma, x, y, inv_Z;
    load(p_u, p_u_i + i);
    load(p_v, p_v_i + i);
    load(p_u_star, p_u_star_i + i);
    load(p_v_star, p_v_star_i + i);
    load(measured, measured_i + i);
    load(gamma, gamma_i + i);
    load(x, x_i + i);
    load(y, y_i + i);
    load(inv_Z, inv_Z_i + i);
    V q[3], q_star[3];
    invariant_point(q, T_inverse, p_u, p_v, measured);
    invariant_point(q_star, T_star_inverse, p_u_star, p_v_star, measured);
    const int count = std::min(kWidth<V>, n - i);
    store_triplets(q_out + 3 * i, q[0], q[1], q[2], count);
    store_triplets(q_star_out + 3 * i, q_star[0], q_star[1], q_star[2], count);
    const V(&q_L)[3] = kLCurrent ? q : q_star;
    store(q_L0_i + i, q_L[0]);
    store(q_L1_i + i, q_L[1]);
    const V e0 = q[0] - q_star[0], e1 = q[1] - q_star[1];
    store(e0_i + i, e0);
    store(e1_i + i, e1);

    V l[kDistinct];
    distinct_entries(l, x, y, inv_Z);
    const V w = gamma * gamma;
    const int slot = (i / kWidth<V>) % kSlots;
#pragma GCC unroll 3
    for (int k = 0; k < 3; ++k) {
      const V wq = w * q_L[k];
#pragma GCC unroll 8
      for (int d = 0; d < kDistinct; ++d) first[k][d][slot] += wq * l[d];
    }
  }

  // C_i (invariant_rows.hpp): P_a = [c00; 0], P_b = [c01; c11], P_c = [c02; c12], from the sums
  // B_k = sum_j w_j q_jk G_j = T_m^-1 (sum_j w_j q_jk L_mj) over sum_w, c01 = A + B as
  // invariant_rows_uncorrected adds it.
  assert(current.sum_w > 0.0);
  const double inv = 1.0 / current.sum_w;
  double B0[3][6], B1[3][6];  // rows 0 and 1 of B_k
  for (int k = 0; k < 3; ++k) {
    double s[kDistinct];
    for (int d = 0; d < kDistinct; ++d) s[d] = lane_sum(first[k][d]);
    const double l0[6] = {-s[kInvZ], 0.0, s[kXOverZ], s[kXY], -s[kOnePlusXX], s[kY]};
    const double l1[6] = {0.0, -s[kInvZ], s[kYOverZ], s[kOnePlusYY], -s[kXY], -s[kX]};
    for (int c = 0; c < 6; ++c) {
      B0[k][c] = t00 * l0[c] + t01 * l1[c];
      B1[k][c] = t11 * l1[c];
    }
  }
  double P_a0[6], P_b0[6], P_b1[6], P_c0[6], P_c1[6];
  for (int c = 0; c < 6; ++c) {
    P_a0[c] = inv * B0[0][c];
    P_b0[c] = inv * (B1[0][c] + B0[1][c]);
    P_b1[c] = inv * B1[1][c];
    P_c0[c] = inv * B0[2][c];
    P_c1[c] = inv * B1[2][c];
  }

  // The second pass and the normal equations: G = sum a^T a + c^T c and A^T b = sum a b_0 + c b_1
  // over the points' rows a (0) and c (1) of W L_q (the third is zero); [entry][slot], the 21
  // entries of G's upper triangle row by row, then the 6 of A^T b.
  constexpr int kGram = 21;
  V sums[kGram + 6][kSlots];
  for (auto& sum : sums)
    for (V& slot : sum) slot = zero;
  for (int i = 0; i < padded; i += kWidth<V>) {
    V w, x, y, inv_Z, q_L0, q_L1, e0, e1;
    load(w, w_i + i);
    load(x, x_i + i);
    load(y, y_i + i);
    load(inv_Z, inv_Z_i + i);
    load(q_L0, q_L0_i + i);
    load(q_L1, q_L1_i + i);
    load(e0, e0_i + i);
    load(e1, e1_i + i);
    V g0[6], g1[6];
    point_rows(g0, g1, t00, t01, t11, x, y, inv_Z);
    // L_qi = G_i - C_i, C_i = q_a P_a + q_b P_b + q_c P_c with q_c = 1 (T(2, 2) = 1: the third
    // coordinate of a measured q is 1; a point not measured has w = 0), weighted: the rows
    // a = w (G_i - C_i)(0, :), c = w (G_i - C_i)(1, :), c_0 = 0 (G_i(1, 0) = P_b(1, 0) = P_c(1, 0) = 0).
    V a[6], c[6];
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k) a[k] = w * (g0[k] - ((q_L0 * P_a0[k] + q_L1 * P_b0[k]) + P_c0[k]));
    c[0] = zero;
#pragma GCC unroll 5
    for (int k = 1; k < 6; ++k) c[k] = w * (g1[k] - (q_L1 * P_b1[k] + P_c1[k]));
    // Eq. (4)'s rows: W (q - q*); the third coordinate of q - q* is 0 (1 - 1, or 0 - 0).
    const V b0 = w * e0, b1 = w * e1;

    const int count = std::min(kWidth<V>, n - i);
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k) store_pairs(A + k * stride + 3 * i, a[k], c[k], count);
    store_pairs(b_out + 3 * i, b0, b1, count);
    store_pairs(feature_error + 3 * i, e0, e1, count);

    const int slot = (i / kWidth<V>) % kSlots;
    // Row 0 of G: c_0 = 0 leaves a_0 a_j.
#pragma GCC unroll 6
    for (int j = 0; j < 6; ++j) sums[j][slot] += a[0] * a[j];
    int entry = 6;
#pragma GCC unroll 5
    for (int r = 1; r < 6; ++r)
#pragma GCC unroll 5
      for (int j = r; j < 6; ++j) sums[entry++][slot] += a[r] * a[j] + c[r] * c[j];
    sums[kGram][slot] += a[0] * b0;
#pragma GCC unroll 5
    for (int k = 1; k < 6; ++k) sums[kGram + k][slot] += a[k] * b0 + c[k] * b1;
  }
  int entry = 0;
  for (int r = 0; r < 6; ++r)
    for (int j = r; j < 6; ++j) out.G(r, j) = out.G(j, r) = lane_sum(sums[entry++]);
  for (int k = 0; k < 6; ++k) out.A_t_b(k) = lane_sum(sums[kGram + k]);
}

void second_moments_generic(int n, InvariantPointColumns& current, const InvariantReferenceColumns& reference,
                            InvariantSpace& space, InvariantSpace& reference_space) {
  second_moments<Lanes2>(n, current, reference, space, reference_space);
}

int gather_generic(const FeatureMeasurement& measurement, bool needs_depth, InvariantPointColumns& current) {
  return gather<Lanes2>(measurement, needs_depth, current);
}

int coordinates_generic(int n, const Eigen::Matrix3d& N, const Intrinsics& K, bool L_current, bool weighting,
                        InvariantPointColumns& current) {
  return L_current ? coordinates<Lanes2, true>(n, N, K, weighting, current)
                   : coordinates<Lanes2, false>(n, N, K, weighting, current);
}

void stacks_generic(int n, InvariantPointColumns& current, const InvariantReferenceColumns& reference,
                    const InvariantSpaces& spaces, bool L_current, InvariantPointStacks& out) {
  if (L_current) {
    stacks<Lanes2, true>(n, current, reference, spaces, out);
  } else {
    stacks<Lanes2, false>(n, current, reference, spaces, out);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// The same passes compiled for AVX2 (four lanes in one register), called only where the CPU has
// it (resolve_point_kernel): the binary stays generic (no -march).
__attribute__((target("avx2"))) void second_moments_avx2(int n, InvariantPointColumns& current,
                                                         const InvariantReferenceColumns& reference,
                                                         InvariantSpace& space, InvariantSpace& reference_space) {
  second_moments<Lanes4>(n, current, reference, space, reference_space);
}
__attribute__((target("avx2"))) int gather_avx2(const FeatureMeasurement& measurement, bool needs_depth,
                                                InvariantPointColumns& current) {
  return gather<Lanes4>(measurement, needs_depth, current);
}
__attribute__((target("avx2"))) int coordinates_avx2(int n, const Eigen::Matrix3d& N, const Intrinsics& K,
                                                     bool L_current, bool weighting, InvariantPointColumns& current) {
  return L_current ? coordinates<Lanes4, true>(n, N, K, weighting, current)
                   : coordinates<Lanes4, false>(n, N, K, weighting, current);
}
__attribute__((target("avx2"))) void stacks_avx2(int n, InvariantPointColumns& current,
                                                 const InvariantReferenceColumns& reference,
                                                 const InvariantSpaces& spaces, bool L_current,
                                                 InvariantPointStacks& out) {
  if (L_current) {
    stacks<Lanes4, true>(n, current, reference, spaces, out);
  } else {
    stacks<Lanes4, false>(n, current, reference, spaces, out);
  }
}
#else
void second_moments_avx2(int n, InvariantPointColumns& current, const InvariantReferenceColumns& reference,
                         InvariantSpace& space, InvariantSpace& reference_space) {
  second_moments_generic(n, current, reference, space, reference_space);
}
int gather_avx2(const FeatureMeasurement& measurement, bool needs_depth, InvariantPointColumns& current) {
  return gather_generic(measurement, needs_depth, current);
}
int coordinates_avx2(int n, const Eigen::Matrix3d& N, const Intrinsics& K, bool L_current, bool weighting,
                     InvariantPointColumns& current) {
  return coordinates_generic(n, N, K, L_current, weighting, current);
}
void stacks_avx2(int n, InvariantPointColumns& current, const InvariantReferenceColumns& reference,
                 const InvariantSpaces& spaces, bool L_current, InvariantPointStacks& out) {
  stacks_generic(n, current, reference, spaces, L_current, out);
}
#endif

}  // namespace

int invariant_point_gather(PointKernel kernel, const FeatureMeasurement& measurement, bool needs_depth,
                           InvariantPointColumns& current) {
  assert(kernel == PointKernel::kGeneric || kernel == PointKernel::kAvx2);
  return kernel == PointKernel::kAvx2 ? gather_avx2(measurement, needs_depth, current)
                                      : gather_generic(measurement, needs_depth, current);
}

void invariant_second_moments(PointKernel kernel, int n, InvariantPointColumns& current,
                              const InvariantReferenceColumns& reference, InvariantSpace& space,
                              InvariantSpace& reference_space) {
  assert(kernel == PointKernel::kGeneric || kernel == PointKernel::kAvx2);
  if (kernel == PointKernel::kAvx2) {
    second_moments_avx2(n, current, reference, space, reference_space);
  } else {
    second_moments_generic(n, current, reference, space, reference_space);
  }
}

int invariant_point_coordinates(PointKernel kernel, int n, const Eigen::Matrix3d& N, const Intrinsics& K,
                                bool L_current, bool weighting, InvariantPointColumns& current) {
  assert(kernel == PointKernel::kGeneric || kernel == PointKernel::kAvx2);
  return kernel == PointKernel::kAvx2 ? coordinates_avx2(n, N, K, L_current, weighting, current)
                                      : coordinates_generic(n, N, K, L_current, weighting, current);
}

void invariant_point_stacks(PointKernel kernel, int n, InvariantPointColumns& current,
                            const InvariantReferenceColumns& reference, const InvariantSpaces& spaces, bool L_current,
                            InvariantPointStacks& out) {
  assert(kernel == PointKernel::kGeneric || kernel == PointKernel::kAvx2);
  if (kernel == PointKernel::kAvx2) {
    stacks_avx2(n, current, reference, spaces, L_current, out);
  } else {
    stacks_generic(n, current, reference, spaces, L_current, out);
  }
}

}  // namespace wvs::detail
