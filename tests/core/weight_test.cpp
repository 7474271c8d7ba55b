// Tests of wvs/weight.hpp: the bell of Section III-A and the redistribution of Eq. (10).
#include "wvs/weight.hpp"

#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "../support.hpp"
#include "wvs/errors.hpp"
#include "wvs/point_kernel.hpp"

BOOST_AUTO_TEST_SUITE(weight_test)

namespace {

constexpr double kMin = 0.0;
constexpr double kMax = 500.0;
const wvs::BellShape kShapes[] = {{3.0, 3.0}, {2.0, 1.5}, {4.5, 2.0}, {0.7, 0.9}};

}  // namespace

BOOST_AUTO_TEST_CASE(bell_is_one_at_the_centre_and_zero_at_and_outside_the_bounds) {
  for (const auto& shape : kShapes) {
    BOOST_CHECK_EQUAL(wvs::bell_value(250.0, kMin, kMax, shape), 1.0);
    for (double x : {kMin, kMax, -1.0, 501.0, -1e9, std::numeric_limits<double>::quiet_NaN()}) {
      const auto g = wvs::bell(x, kMin, kMax, shape);
      BOOST_CHECK_EQUAL(g.value, 0.0);
      BOOST_CHECK_EQUAL(g.derivative, 0.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(bell_is_symmetric_about_the_centre) {
  for (const auto& shape : kShapes) {
    for (double d = 0.5; d < 250.0; d += 7.3) {
      const auto left = wvs::bell(250.0 - d, kMin, kMax, shape);
      const auto right = wvs::bell(250.0 + d, kMin, kMax, shape);
      // 250 - d and 250 + d round differently, so d and P differ by a few ulps: 16 eps.
      BOOST_CHECK_SMALL(left.value - right.value, 4e-15);
      BOOST_CHECK_SMALL(left.derivative + right.derivative, 4e-15 * (1.0 + std::abs(left.derivative)));
    }
  }
}

BOOST_AUTO_TEST_CASE(bell_increases_to_the_centre_and_decreases_after_it) {
  for (const auto& shape : kShapes) {
    double previous = 0.0;
    for (double x = 0.25; x <= 250.0; x += 0.25) {
      const double g = wvs::bell_value(x, kMin, kMax, shape);
      BOOST_CHECK_GE(g, previous);
      BOOST_CHECK_LE(g, 1.0);
      previous = g;
    }
    for (double x = 250.25; x < 500.0; x += 0.25) {
      const double g = wvs::bell_value(x, kMin, kMax, shape);
      BOOST_CHECK_LE(g, previous);
      BOOST_CHECK_GE(g, 0.0);
      previous = g;
    }
  }
}

BOOST_AUTO_TEST_CASE(bell_derivative_matches_central_finite_differences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x_dist(5.0, 495.0);
  const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * 250.0;  // step ~ cbrt(eps) |x|
  for (const auto& shape : kShapes) {
    for (int k = 0; k < 200; ++k) {
      const double x = x_dist(rng);
      const double fd = (wvs::bell_value(x + h, kMin, kMax, shape) - wvs::bell_value(x - h, kMin, kMax, shape)) / (2 * h);
      const double analytic = wvs::bell(x, kMin, kMax, shape).derivative;
      // Central differences err by O(h^2 gamma''') ~ 1e-8 here; the bell's slope is at most ~0.05 / px.
      BOOST_CHECK_MESSAGE(std::abs(fd - analytic) <= 1e-6 + 1e-5 * std::abs(analytic),
                          "x = " << x << " n = " << shape.n << " m = " << shape.m << ": fd " << fd << " vs " << analytic);
    }
    // At the reference point of the bell (the centre), the derivative is zero.
    BOOST_CHECK_EQUAL(wvs::bell(250.0, kMin, kMax, shape).derivative, 0.0);
  }
}

BOOST_AUTO_TEST_CASE(bell_and_its_derivative_vanish_towards_the_border) {
  for (const auto& shape : kShapes) {
    double previous_value = 1.0;
    double previous_slope = std::numeric_limits<double>::infinity();
    // Approaching x_min from inside: value and |slope| decrease to 0 (smooth exit of a point).
    for (double x = 20.0; x > 1e-9; x *= 0.5) {
      const auto g = wvs::bell(x, kMin, kMax, shape);
      BOOST_CHECK(std::isfinite(g.value) && std::isfinite(g.derivative));
      BOOST_CHECK_LE(g.value, previous_value);
      if (x < 2.0) BOOST_CHECK_LE(std::abs(g.derivative), previous_slope);
      previous_value = g.value;
      if (x < 2.0) previous_slope = std::abs(g.derivative);
    }
    BOOST_CHECK_LT(wvs::bell_value(1e-3, kMin, kMax, shape), 1e-12);
    BOOST_CHECK_LT(std::abs(wvs::bell(1e-3, kMin, kMax, shape).derivative), 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(point_weight_is_the_product_of_the_two_coordinates_and_its_gradient_is_exact) {
  const wvs::ImageBounds bounds{0.0, 640.0, 0.0, 480.0};
  const wvs::BellShape shape{3.0, 3.0};
  const Eigen::Vector2d p(100.0, 400.0);
  Eigen::Vector2d J_gamma_p;
  const double w = wvs::point_weight(p, bounds, shape, J_gamma_p);
  BOOST_CHECK_CLOSE(w, wvs::bell_value(100.0, 0, 640, shape) * wvs::bell_value(400.0, 0, 480, shape), 1e-12);
  const double h = 1e-3;  // ~ cbrt(eps) * 100 px
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d dp = Eigen::Vector2d::Zero();
    dp(k) = h;
    const double fd = (wvs::point_weight(p + dp, bounds, shape) - wvs::point_weight(p - dp, bounds, shape)) / (2 * h);
    // O(h^2) truncation on a slope of order 1e-2 / px.
    BOOST_CHECK_SMALL(fd - J_gamma_p(k), 1e-8);
  }
  BOOST_CHECK_EQUAL(wvs::point_weight(Eigen::Vector2d(-1.0, 200.0), bounds, shape), 0.0);
}

BOOST_AUTO_TEST_CASE(redistributed_weights_have_sum_of_squares_equal_to_n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n : {1, 3, 4, 9, 50}) {
    Eigen::VectorXd gamma_uv(n), gamma(n);
    for (int i = 0; i < n; ++i) gamma_uv(i) = u(rng);
    gamma_uv(0) = 0.0;  // one point out of view
    if (n == 1) gamma_uv(0) = 0.3;
    wvs::redistribute_weights(gamma_uv, gamma);
    // Eq. (10): a sum of n squares, each rounded once: n eps relative.
    BOOST_CHECK_CLOSE(gamma.squaredNorm(), static_cast<double>(n), 1e-12 * n);
    // The ratios between points are unchanged.
    BOOST_CHECK_CLOSE(gamma(n - 1) / gamma_uv(n - 1), gamma(n / 2) / gamma_uv(n / 2), 1e-12);
  }
  Eigen::VectorXd zeros = Eigen::VectorXd::Zero(4), out(4);
  BOOST_CHECK_THROW(wvs::redistribute_weights(zeros, out), wvs::InsufficientFeatures);
}

BOOST_AUTO_TEST_CASE(bell_shape_rejects_non_positive_parameters) {
  BOOST_CHECK_THROW((wvs::BellShape{0.0, 3.0}.validate()), wvs::InvalidInput);
  BOOST_CHECK_THROW((wvs::BellShape{3.0, -1.0}.validate()), wvs::InvalidInput);
  BOOST_CHECK_THROW((wvs::BellShape{std::nan(""), 3.0}.validate()), wvs::InvalidInput);
  try {
    wvs::BellShape{3.0, 0.0}.validate();
    BOOST_FAIL("no throw");
  } catch (const wvs::InvalidInput& e) {
    BOOST_CHECK_EQUAL(e.field(), "weighting.m");
  }
}

namespace {

// Distance in units in the last place between two finite doubles of the same sign (0 if equal).
std::int64_t ulp_distance(double a, double b) {
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return ia > ib ? ia - ib : ib - ia;
}

// The largest distance, in ulps of the scalar weight, between point_weights and point_weight
// over `count` random pixels on and around a 500 x 500 image (some outside, some NaN), and the
// largest f = -log gamma among them.
struct WeightAgreement {
  std::int64_t worst_ulps = 0;
  double worst_per_f = 0.0;  // ulps / (1 + f)
  int zeros_disagreeing = 0;
};

WeightAgreement compare_vectorised_weights(const wvs::BellShape& shape, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pixel(-10.0, 510.0);
  const wvs::ImageBounds bounds{kMin, kMax, kMin, kMax};
  Eigen::VectorXd u(count), v(count), gamma(count);
  for (int i = 0; i < count; ++i) {
    u(i) = i % 97 == 0 ? std::numeric_limits<double>::quiet_NaN() : pixel(rng);
    v(i) = i % 89 == 0 ? 250.0 : pixel(rng);  // the centre too: gamma(v) = 1 exactly
  }
  wvs::point_weights(u, v, bounds, shape, gamma);
  WeightAgreement agreement;
  for (int i = 0; i < count; ++i) {
    const double scalar = wvs::point_weight(Eigen::Vector2d(u(i), v(i)), bounds, shape);
    if ((scalar == 0.0) != (gamma(i) == 0.0)) {
      ++agreement.zeros_disagreeing;
      continue;
    }
    if (scalar == 0.0) continue;
    const std::int64_t ulps = ulp_distance(gamma(i), scalar);
    agreement.worst_ulps = std::max(agreement.worst_ulps, ulps);
    agreement.worst_per_f = std::max(agreement.worst_per_f, static_cast<double>(ulps) / (1.0 - std::log(scalar)));
  }
  return agreement;
}

}  // namespace

BOOST_AUTO_TEST_CASE(vectorised_weights_are_within_two_ulps_of_the_scalar_ones_with_integer_exponents) {
  // 2n and m integers: the powers are the scalar multiplications, bit for bit; only the
  // vectorised exp (lanes.hpp; not correctly rounded, nor is glibc's) differs from std::exp: 2 ulp
  // is the largest seen (GCC 12, 20000 random pixels; BellShape{}, the laws' default (4, 4); 1 ulp
  // for the other shapes). (4, 4) and (3, 3) take the loops compiled for their exponents, (4.5, 2),
  // (1, 1) and (2.5, 5) the loop on exponents known only when it runs.
  for (const wvs::BellShape& shape : {wvs::BellShape{}, wvs::BellShape{3.0, 3.0}, wvs::BellShape{4.5, 2.0},
                                      wvs::BellShape{1.0, 1.0}, wvs::BellShape{2.5, 5.0}}) {
    const WeightAgreement agreement = compare_vectorised_weights(shape, 20000, 12);
    BOOST_TEST_MESSAGE("n = " << shape.n << ", m = " << shape.m << ": " << agreement.worst_ulps << " ulp");
    BOOST_TEST(agreement.zeros_disagreeing == 0);
    BOOST_TEST(agreement.worst_ulps <= 2);
  }
}

BOOST_AUTO_TEST_CASE(vectorised_weights_with_non_integer_exponents_are_within_a_few_ulps_per_unit_of_f) {
  // Eigen's pow is within about 1 ulp of std::pow for each power, so f is within ~3 ulp relative,
  // and exp(-f) turns a relative error r of f into r f of gamma: |gamma - gamma_scalar| <=
  // (1 + 3 f) ulp of gamma, stated as 4 (1 + f) ulp. (Measured with GCC 12, Eigen 3.4, SSE2
  // baseline: 1 ulp, at most 0.99 ulp per 1 + f.)
  for (const wvs::BellShape& shape : {wvs::BellShape{2.0, 1.5}, wvs::BellShape{0.7, 0.9}}) {
    const WeightAgreement agreement = compare_vectorised_weights(shape, 20000, 13);
    BOOST_TEST_MESSAGE("n = " << shape.n << ", m = " << shape.m << ": " << agreement.worst_ulps << " ulp, "
                              << agreement.worst_per_f << " ulp per 1 + f");
    BOOST_TEST(agreement.zeros_disagreeing == 0);
    BOOST_TEST(agreement.worst_per_f <= 4.0);
  }
}

BOOST_AUTO_TEST_CASE(the_vectorised_exponential_is_within_two_ulps_of_std_exp_wherever_a_weight_is_not_zero) {
  // The weights' exponential is used on -f for f in [0, 700] (a weight is 0 beyond). Pixels placed
  // so that f covers that range evenly: with n = m = 1 on (0, 500) and v at the centre,
  // f = d^2 / (250^2 - d^2) for d = u - 250, so u = 250 + 250 sqrt(f / (1 + f)). The scalar weight
  // is std::exp(-f) of the same f (the powers are the same multiplications).
  constexpr int kCount = 70001;
  const wvs::ImageBounds bounds{kMin, kMax, kMin, kMax};
  const wvs::BellShape shape{1.0, 1.0};
  Eigen::VectorXd u(kCount), v = Eigen::VectorXd::Constant(kCount, 250.0), gamma(kCount);
  for (int i = 0; i < kCount; ++i) {
    const double f = 700.0 * i / (kCount - 1);
    u(i) = 250.0 + 250.0 * std::sqrt(f / (1.0 + f));
  }
  wvs::point_weights(u, v, bounds, shape, gamma);
  std::int64_t worst = 0;
  double largest_f = 0.0;
  int compared = 0;
  for (int i = 0; i < kCount; ++i) {
    const double scalar = wvs::point_weight(Eigen::Vector2d(u(i), v(i)), bounds, shape);
    BOOST_REQUIRE_MESSAGE((scalar == 0.0) == (gamma(i) == 0.0),
                          "pixel " << u(i) << ": " << gamma(i) << " against " << scalar);
    if (scalar == 0.0) continue;
    worst = std::max(worst, ulp_distance(gamma(i), scalar));
    largest_f = std::max(largest_f, -std::log(scalar));
    ++compared;
  }
  BOOST_TEST_MESSAGE(compared << " weights, f up to " << largest_f << ": " << worst << " ulp");
  BOOST_TEST(compared > kCount - 10);  // the last pixels may round to f just above 700
  BOOST_TEST(largest_f > 699.0);
  BOOST_TEST(worst <= 2);
}

BOOST_AUTO_TEST_CASE(the_avx2_and_the_generic_weights_are_equal_bit_for_bit) {
  // Lane by lane the same operations in the same order, two lanes or four, and no FMA in either;
  // the sizes leave partial blocks of every length at the end.
  using wvs::PointKernel;
  if (!wvs::avx2_supported()) {
    BOOST_TEST_MESSAGE("no AVX2 on this CPU: the generic weights are the only ones");
    return;
  }
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> pixel(-10.0, 510.0);
  const wvs::ImageBounds bounds{kMin, kMax, kMin, kMax};
  int compared = 0;
  for (const wvs::BellShape& shape :
       {wvs::BellShape{}, wvs::BellShape{3.0, 3.0}, wvs::BellShape{2.5, 5.0}, wvs::BellShape{2.0, 1.5}})
    for (const int n : {1, 2, 3, 5, 8, 63, 64, 65, 130}) {
      Eigen::VectorXd u(n), v(n), generic(n), avx2(n);
      for (int i = 0; i < n; ++i) {
        u(i) = i % 7 == 3 ? std::numeric_limits<double>::quiet_NaN() : pixel(rng);
        v(i) = pixel(rng);
      }
      wvs::point_weights(u, v, bounds, shape, generic, PointKernel::kGeneric);
      wvs::point_weights(u, v, bounds, shape, avx2, PointKernel::kAvx2);
      BOOST_TEST_CONTEXT("n = " << shape.n << ", m = " << shape.m << ", " << n << " points") {
        for (int i = 0; i < n; ++i) BOOST_TEST(ulp_distance(avx2(i), generic(i)) == 0);
      }
      compared += n;
    }
  BOOST_TEST(compared > 1000);
}

BOOST_AUTO_TEST_CASE(the_ulp_comparison_of_the_vectorised_weights_can_fail) {
  // Negative control: the same comparison against point_weight of a shape 1e-9 away (n = 3 +
  // 1e-9) finds weights many ulps apart (f changes by ~1e-9 f log|d|).
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> pixel(10.0, 490.0);
  const wvs::ImageBounds bounds{kMin, kMax, kMin, kMax};
  Eigen::VectorXd u(256), v(256), gamma(256);
  for (int i = 0; i < 256; ++i) {
    u(i) = pixel(rng);
    v(i) = pixel(rng);
  }
  wvs::point_weights(u, v, bounds, wvs::BellShape{3.0, 3.0}, gamma);
  std::int64_t worst = 0;
  for (int i = 0; i < 256; ++i) {
    const double other = wvs::point_weight(Eigen::Vector2d(u(i), v(i)), bounds, wvs::BellShape{3.0 + 1e-9, 3.0});
    if (other > 0.0 && gamma(i) > 0.0) worst = std::max(worst, ulp_distance(gamma(i), other));
  }
  BOOST_TEST(worst > 1000);
}

namespace {

// The exponent f = f(u) + f(v) of gamma_uv = exp(-f) for the bell (4, 4) on [0, 500]^2, in long
// double and independently of weight.cpp: |x - 250|^8 / (x (500 - x))^4.
long double exponent_44(const Eigen::Vector2d& p) {
  const auto f = [](long double x) {
    const long double d = x - 250.0L, P = x * (500.0L - x);
    return (d * d * d * d * d * d * d * d) / (P * P * P * P);
  };
  return f(p.x()) + f(p.y());
}

}  // namespace

BOOST_AUTO_TEST_CASE(faded_weights_are_rescaled_to_the_same_ratios_and_left_alone_otherwise) {
  const wvs::ImageBounds bounds{0.0, 500.0, 0.0, 500.0};
  const wvs::BellShape shape{};  // (4, 4)
  // Six measured points 12 to 34 pixels from the right border (gamma_uv from about 1e-29 down to
  // exactly 0), and an unmeasured one at the centre, which must not count.
  Eigen::Matrix2Xd pixels(2, 7);
  pixels << 466, 470, 474, 478, 482, 488, 250,  //
      120, 200, 260, 330, 400, 250, 250;
  wvs::MeasuredMask measured(7);
  measured << true, true, true, true, true, true, false;
  Eigen::VectorXd gamma(7);
  for (int i = 0; i < 7; ++i) gamma(i) = measured(i) ? wvs::point_weight(pixels.col(i), bounds, shape) : 0.0;
  BOOST_TEST(gamma.maxCoeff() < std::exp(-wvs::kFadedWeightExponent));
  BOOST_TEST(gamma(5) == 0.0);  // 12 px from the border: f > 700, exactly 0 before rescaling
  const double s = wvs::rescale_faded_weights(pixels, measured, bounds, shape, gamma);
  long double f_min = exponent_44(pixels.col(0));
  for (int i = 1; i < 6; ++i) f_min = std::min(f_min, exponent_44(pixels.col(i)));
  BOOST_TEST(s == static_cast<double>(f_min) - wvs::kFadedWeightExponent, boost::test_tools::tolerance(1e-12));
  // Every measured point's weight is exp(-(f_i - s)): the largest exp(-69), the ratios those of the
  // bell, a point beyond 700 of it exactly 0; the unmeasured one untouched.
  for (int i = 0; i < 6; ++i) {
    const long double f = exponent_44(pixels.col(i)) - static_cast<long double>(s);
    if (f > 700.0L) {
      BOOST_TEST(gamma(i) == 0.0);
    } else {
      BOOST_TEST(gamma(i) == static_cast<double>(std::exp(-f)), boost::test_tools::tolerance(1e-11));
    }
  }
  BOOST_TEST(gamma.head(6).maxCoeff() == std::exp(-wvs::kFadedWeightExponent), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(gamma(6) == 0.0);
  BOOST_TEST(gamma(1) > 0.0);

  // A point with a weight of at least exp(-69): nothing changes, bit for bit.
  pixels.col(2) << 440.0, 260.0;  // 60 px from the border
  Eigen::VectorXd before(7);
  for (int i = 0; i < 7; ++i) before(i) = measured(i) ? wvs::point_weight(pixels.col(i), bounds, shape) : 0.0;
  BOOST_TEST(before(2) > std::exp(-wvs::kFadedWeightExponent));
  Eigen::VectorXd after = before;
  BOOST_TEST(wvs::rescale_faded_weights(pixels, measured, bounds, shape, after) == 0.0);
  BOOST_TEST((after.array() == before.array()).all());

  // No measured point inside the bounds: nothing to rescale.
  Eigen::Matrix2Xd outside(2, 2);
  outside << 500.0, -3.0, 250.0, 250.0;
  wvs::MeasuredMask both(2);
  both << true, true;
  Eigen::VectorXd zeros = Eigen::VectorXd::Zero(2);
  BOOST_TEST(wvs::rescale_faded_weights(outside, both, bounds, shape, zeros) == 0.0);
  BOOST_TEST((zeros.array() == 0.0).all());
}

BOOST_AUTO_TEST_CASE(rescaled_weights_meet_the_unscaled_ones_where_the_rescaling_starts) {
  // One point moving towards the right border across the switch (f_min = 69, about 35 px): the
  // weight a law computes with is continuous there, and decreasing on both sides.
  const wvs::ImageBounds bounds{0.0, 500.0, 0.0, 500.0};
  Eigen::Matrix2Xd p(2, 1);
  wvs::MeasuredMask measured(1);
  measured << true;
  double previous = wvs::point_weight(Eigen::Vector2d(460.0, 250.0), bounds, wvs::BellShape{}), largest_jump = 0.0;
  int rescaled = 0;
  for (double u = 460.0; u <= 470.0; u += 0.001) {
    p << u, 250.0;
    Eigen::VectorXd gamma(1);
    gamma(0) = wvs::point_weight(p.col(0), bounds, wvs::BellShape{});
    if (wvs::rescale_faded_weights(p, measured, bounds, wvs::BellShape{}, gamma) > 0.0) ++rescaled;
    BOOST_TEST(gamma(0) <= previous * (1.0 + 1e-12));
    largest_jump = std::max(largest_jump, std::abs(gamma(0) - previous) / gamma(0));
    previous = gamma(0);
  }
  BOOST_TEST(rescaled > 1000);  // the path crosses the switch (at about u = 465.4)
  BOOST_TEST(rescaled < 9000);
  // A step of 0.001 px changes a weight near exp(-69) by about f' 0.001 ~ 1 % before the switch
  // (f' ~ 10 / px there), and not at all after it (a single point keeps exp(-69)): no jump.
  BOOST_TEST(largest_jump < 0.02);
}

BOOST_AUTO_TEST_SUITE_END()  // weight_test
