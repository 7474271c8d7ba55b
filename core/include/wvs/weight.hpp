#pragma once
/// @file weight.hpp
/// The weight of an image feature, Section III-A of García-Aracil, Pérez, Sabater, Malis et al.,
/// "Preserving the continuity of visual servoing despite changing image features" (IROS 2004):
///
///   gamma(x) = exp(-(x - x_med)^{2n} / ((x - x_min)^m (x_max - x)^m))   for x_min < x < x_max,
///   gamma(x) = 0                                                        otherwise,
///
/// with x_med = (x_min + x_max) / 2. A bell that is 1 at the centre and vanishes, with all its
/// derivatives, at the border. For non-integer n, (x - x_med)^{2n} is read as |x - x_med|^{2n}.

#include <Eigen/Core>

#include "wvs/camera.hpp"
#include "wvs/features.hpp"
#include "wvs/point_kernel.hpp"

namespace wvs {

/// Shape parameters n, m of the bell; Eq. (2) ties them to alpha, beta (see wvs::analysis tuning).
/// The default n = m = 4 is the integer pair that meets Eq. (2) for the paper's alpha = 0.1,
/// beta = 0.2 (gamma = 0.905 at a tenth of the image from the border, 4.6e-5 at a twentieth);
/// the paper's n = m = 3 does not (0.837 < 0.9: `wvs tune --check 3,3`).
struct BellShape {
  double n = 4.0;
  double m = 4.0;

  /// @throws wvs::InvalidInput if n or m is not finite and positive.
  void validate() const;
};

/// A value of gamma and its derivative d gamma / dx.
struct BellValue {
  double value = 0.0;
  double derivative = 0.0;
};

/// gamma(x) on (x_min, x_max), and its analytic derivative:
///   f = d^{2n} / P^m with d = x - x_med, P = (x - x_min)(x_max - x),
///   f' = 2n |d|^{2n-1} sign(d) / P^m + 2m d |d|^{2n} / P^{m+1}   (since P' = -2d),
///   gamma' = -f' gamma.
/// Where f > 700 the weight is below 1e-304 and both are returned as exactly 0, so the border
/// is approached without overflow (inf * 0).
BellValue bell(double x, double x_min, double x_max, const BellShape& shape);

inline double bell_value(double x, double x_min, double x_max, const BellShape& shape) {
  return bell(x, x_min, x_max, shape).value;
}

/// The weight of one point, gamma_uv = gamma(u) gamma(v) over the image bounds (Section III-A):
/// one exponential, the laws' hot path.
double point_weight(const Eigen::Ref<const Eigen::Vector2d>& p, const ImageBounds& bounds, const BellShape& shape);

/// The same, and its gradient with respect to the pixel coordinates (u, v) in `J_gamma_p`.
double point_weight(const Eigen::Ref<const Eigen::Vector2d>& p, const ImageBounds& bounds, const BellShape& shape,
                    Eigen::Vector2d& J_gamma_p);

/// The weights of many points at once, gamma_uv_i = point_weight((u_i, v_i)), vectorised (the
/// image-based and invariant laws' fast paths call it): u, v and gamma of the
/// same size, gamma may not alias them. Two points at a time on the SSE2 baseline, four where the
/// CPU has AVX2, with the same result bit for bit. With integer exponents 2n and m (<= 64) every
/// operation is the scalar one's up to the exponential: exp(-f) by a vectorised exponential (Cody
/// and Waite's reduction, Cephes' rational approximation: core/src/lanes.hpp), within 2 ulp of
/// std::exp (tests/core/weight_test.cpp checks it over random pixels and over f from 0 to 700:
/// measured 2 ulp for BellShape{}, 1 for the other shapes, GCC 12), so gamma is within 2 ulp of
/// point_weight. With non-integer exponents the powers are Eigen's vectorised pow (double-word log2
/// and exp2), within 1 ulp of std::pow each, which exp(-f) turns into a relative error of at most
/// about (1 + 4 f) ulp of gamma (the test states the measured bound). A pixel outside the bounds,
/// or NaN, gets 0, and so does a weight below 1e-304 (f_u + f_v > 700), as in point_weight.
/// Allocates nothing. `kernel` chooses the instruction set (point_kernel.hpp; kReference runs the
/// baseline's, as kGeneric).
/// @throws wvs::InvalidInput ("point_kernel") for kAvx2 on a CPU without it.
void point_weights(const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& v,
                   const ImageBounds& bounds, const BellShape& shape, Eigen::Ref<Eigen::VectorXd> gamma,
                   PointKernel kernel = PointKernel::kAuto);

/// The bell exponent below which rescale_faded_weights leaves the weights alone: a largest weight
/// of at least exp(-69), about 1e-30.
inline constexpr double kFadedWeightExponent = 69.0;

/// For a law whose twist does not change when every weight is multiplied by one factor c > 0: the
/// pseudo-inverse laws with C recomputed, (c W L-hat)^+ c W = (W L-hat)^+ W (Eq. 9), and the
/// invariant law, whose weights Eq. (10) redistributes. `gamma` holds gamma_uv of the points (as
/// point_weights computes them; 0 where `measured` is false). If some measured point has
/// gamma_uv >= exp(-kFadedWeightExponent), nothing changes and 0 is returned, bit for bit. Below,
/// every measured point is so close to a border (at n = m = 4 on a 500-pixel image, within about 35
/// pixels of one) that the bell heads for underflow: it is exactly 0 once its exponent f passes 700
/// (within about 21 pixels), while the point is still in the image, and a law fed those zeros
/// stops ("no feature carries weight") although its twist, a function of the ratios of the weights,
/// is defined there and continuous. Then every measured point's weight becomes
/// exp(-(f_i - s)) = gamma_uv_i exp(s), with s = f_min - kFadedWeightExponent and f_min the smallest
/// exponent (the point deepest inside): the same ratios, the largest weight exp(-69); a point whose
/// f_i - s exceeds 700 gets 0, as point_weight's rule. s is continuous in the pixels and 0 at the
/// switch, so the rescaled weights meet the unscaled ones there. Returns s (> 0 when rescaled).
/// A law reports it as LawDiagnostics::weight_log_scale. Scalar, allocates nothing; recomputes the
/// exponents only when it rescales. Not for the continuous inverse (whose weights are activations
/// in [0, 1]), C fixed at the reference (e = C* W (s - s*) scales with W) or Eq. (8)'s exact weight
/// rate (the rescaling's own rate is not in D).
double rescale_faded_weights(const Eigen::Ref<const Eigen::Matrix2Xd>& pixels,
                             const Eigen::Ref<const MeasuredMask>& measured, const ImageBounds& bounds,
                             const BellShape& shape, Eigen::Ref<Eigen::VectorXd> gamma);

/// Eq. (10): gamma_i = sqrt(n / sum_j gamma_uv_j^2) gamma_uv_i, so that sum_i gamma_i^2 = n,
/// n being the number of points (the size of gamma_uv). `gamma` must have the same size.
/// @throws wvs::InsufficientFeatures if no point carries weight (every gamma_uv is zero).
void redistribute_weights(const Eigen::Ref<const Eigen::VectorXd>& gamma_uv, Eigen::Ref<Eigen::VectorXd> gamma);

}  // namespace wvs
