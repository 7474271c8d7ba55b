// Tests of the image-based law's point kernels (wvs/point_kernel.hpp, LawOptions::point_kernel;
// core/src/image_point_kernel.hpp): the vectorised per-point pass of the image-based law gives what the scalar loop and
// the Gram matrix of A (the reference path) give, on every kernel this CPU runs, over random scenes: n not a multiple
// of four, points not measured, rank-deficient point sets, every option the kernel covers, and bad input.
#include <Eigen/SVD>
#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "../support.hpp"
#include "point_kernel_support.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/point_kernel.hpp"

BOOST_AUTO_TEST_SUITE(image_point_kernel_test)

namespace {

using wvs::PointKernel;
using wvs::test::vectorised_kernels;
using wvs::test::with_kernel;

struct Scene {
  wvs::Camera camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);  // current: K below, another than the reference's (a zoom), with skew
  wvs::ReferenceFeatures reference;
  wvs::FeatureMeasurement measurement;
  Eigen::VectorXd s_star_dot;
};

// n points spread over the image at depths 0.5 to 2 m, the reference image of each a few pixels
// away. A point is not measured with probability `unmeasured` (its pixel and depth are then NaN:
// the law must not read them). With `positions` > 0 the current points take only that many
// distinct (pixel, depth) values, which makes L-hat current rank-deficient (rank 2 for one
// position, 4 for two).
Scene random_scene(std::mt19937& rng, int n, double unmeasured, int positions) {
  std::uniform_real_distribution<double> pixel(30.0, 470.0), depth(0.5, 2.0), offset(-12.0, 12.0), uniform(0.0, 1.0);
  Scene scene;
  scene.reference.camera = wvs::test::paper_camera();
  scene.camera = scene.reference.camera;
  scene.camera.intrinsics = wvs::test::random_intrinsics(rng);
  scene.reference.pixels.resize(2, n);
  scene.reference.depths.resize(n);
  scene.measurement = wvs::FeatureMeasurement::of_size(n);
  for (int i = 0; i < n; ++i) {
    scene.reference.pixels.col(i) = Eigen::Vector2d(pixel(rng), pixel(rng));
    scene.reference.depths(i) = depth(rng);
    const int source = positions > 0 ? i % positions : i;
    if (source == i) {
      scene.measurement.pixels.col(i) = scene.reference.pixels.col(i) + Eigen::Vector2d(offset(rng), offset(rng));
      scene.measurement.depths(i) = scene.reference.depths(i) * (0.9 + 0.2 * uniform(rng));
    } else {
      scene.measurement.pixels.col(i) = scene.measurement.pixels.col(source);
      scene.measurement.depths(i) = scene.measurement.depths(source);
    }
  }
  for (int i = 0; i < n; ++i) {
    scene.measurement.measured(i) = !(uniform(rng) < unmeasured);
    if (!scene.measurement.measured(i)) {
      scene.measurement.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      scene.measurement.depths(i) = std::numeric_limits<double>::quiet_NaN();
    }
  }
  scene.s_star_dot = Eigen::VectorXd::Random(2 * n) * 1e-2;
  return scene;
}

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// cond(G) = (sigma_max / sigma_min)^2 of W L-hat over the singular values the law keeps.
double condition_of_gram(const wvs::MatrixX6d& A) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(A)};
  const auto& sigma = svd.singularValues();
  double smallest = sigma(0);
  for (Eigen::Index i = 0; i < sigma.size(); ++i)
    if (sigma(i) > wvs::kRankThreshold * sigma(0)) smallest = sigma(i);
  return (sigma(0) / smallest) * (sigma(0) / smallest);
}

// What one call gives: the output, or the error it threw.
struct Outcome {
  std::optional<wvs::LawOutput> output;
  wvs::MatrixX6d A;
  Eigen::VectorXd b;
  std::string error;
};

Outcome run(PointKernel kernel, const wvs::ImageBasedLaw& any_kernel_law, const Scene& scene, bool feed_forward) {
  const wvs::ImageBasedLaw law = with_kernel(any_kernel_law, kernel);
  auto ws = law.make_workspace();
  Outcome outcome;
  try {
    if (feed_forward) {
      law.compute(scene.camera, scene.measurement, ws, scene.s_star_dot);
    } else {
      law.compute(scene.camera, scene.measurement, ws);
    }
    outcome.output = ws.output;
    outcome.A = ws.WL_hat();
    outcome.b = ws.weighted_error();
  } catch (const wvs::Error& e) {
    outcome.error = e.what();
  }
  return outcome;
}

// The reference and the kernel agree: the same error, or s - s* bit for bit (the kernel does the
// scalar loop's operations in its order), the weights to 2 eps relative (point_weights' vectorised
// exp, lanes.hpp, against std::exp) and A, b bit for bit where the weights are (to 3 eps elsewhere), the same counts,
// rank and mode, and e and v to rounding.
void check_agreement(const Outcome& reference, const Outcome& kernel, const std::string& context) {
  BOOST_TEST_CONTEXT(context) {
    BOOST_CHECK_EQUAL(kernel.error, reference.error);
    BOOST_REQUIRE_EQUAL(kernel.output.has_value(), reference.output.has_value());
    if (!reference.output) return;
    const wvs::LawOutput& r = *reference.output;
    const wvs::LawOutput& k = *kernel.output;
    BOOST_CHECK(k.feature_error == r.feature_error);
    // The weights: point_weights' vectorised exponential is within 2 ulp of std::exp
    // (point_weights, tests/core/weight_test.cpp), its powers the scalar ones; Eq. (10)'s common
    // scale multiplies both by the same factor (its sum moves by the same relative amount).
    BOOST_REQUIRE_EQUAL(k.weights.size(), r.weights.size());
    for (Eigen::Index i = 0; i < r.weights.size(); ++i)
      BOOST_CHECK_MESSAGE(std::abs(k.weights(i) - r.weights(i)) <= std::abs(r.weights(i)) * 2.0 * kEpsilon,
                          "weight " << i << ": " << k.weights(i) << " against " << r.weights(i));
    if (k.weights == r.weights) {
      // The same weights (always without weighting): A and b bit for bit.
      BOOST_CHECK(kernel.A == reference.A);
      BOOST_CHECK(kernel.b == reference.b);
    } else {
      // A = w L-hat and b = w (s - s*) entry by entry: within the weights' 2 eps, and one more for
      // the product's rounding.
      const double A_gap = ((kernel.A - reference.A).cwiseAbs() - 3.0 * kEpsilon * reference.A.cwiseAbs()).maxCoeff();
      const double b_gap = ((kernel.b - reference.b).cwiseAbs() - 3.0 * kEpsilon * reference.b.cwiseAbs()).maxCoeff();
      BOOST_CHECK_MESSAGE(A_gap <= 0.0, "A beyond 3 eps by " << A_gap);
      BOOST_CHECK_MESSAGE(b_gap <= 0.0, "b beyond 3 eps by " << b_gap);
    }
    BOOST_CHECK_EQUAL(k.diagnostics.measured_points, r.diagnostics.measured_points);
    BOOST_CHECK_EQUAL(k.diagnostics.weighted_points, r.diagnostics.weighted_points);
    BOOST_CHECK_EQUAL(k.diagnostics.rank, r.diagnostics.rank);
    BOOST_CHECK_EQUAL(k.diagnostics.controlled_dof, r.diagnostics.controlled_dof);
    BOOST_CHECK(k.diagnostics.mode == r.diagnostics.mode);
    BOOST_CHECK_EQUAL(k.diagnostics.weights_effective, r.diagnostics.weights_effective);
    // The two G differ only in their summation order (the kernel's lanes hold points, the
    // reference's the u and v rows), a few eps relative per entry, and the solve scales that by
    // cond(G) = cond(W L-hat)^2: at most 8 cond(G) eps on v relative to 1 + |v| over these scenes
    // (measured), so 32 cond(G) eps, and 1e-12 wherever cond(G) < 140. The two normal-equation
    // solves of the reference and of vpServo's SVD differ by as much.
    const double scale = 1.0 + r.v_c.lpNorm<Eigen::Infinity>();
    const double tolerance = std::max(1e-12, 32.0 * condition_of_gram(reference.A) * kEpsilon);
    WVS_CHECK_MATRIX_CLOSE(k.v_c, r.v_c, tolerance * scale);
    WVS_CHECK_MATRIX_CLOSE(k.task_error, r.task_error, tolerance * (1.0 + r.task_error.lpNorm<Eigen::Infinity>()));
    if (std::isfinite(r.diagnostics.largest_singular_value)) {
      // The square root of G's largest eigenvalue: relative rounding of G, well conditioned.
      BOOST_CHECK_CLOSE_FRACTION(k.diagnostics.largest_singular_value, r.diagnostics.largest_singular_value, 1e-13);
    }
  }
}

struct Case {
  bool weighting;
  wvs::InteractionEstimate interaction;
  bool full_diagnostics;
  wvs::GainMatrix gain;
  bool masked;
  bool feed_forward;
};

std::vector<Case> every_case() {
  std::vector<Case> cases;
  for (bool weighting : {false, true})
    for (auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired})
      for (bool full : {false, true})
        for (auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference})
          for (bool masked : {false, true})
            for (bool feed_forward : {false, true})
              cases.push_back({weighting, interaction, full, gain, masked, feed_forward});
  return cases;
}

std::string describe(const Case& c, int n, int positions, PointKernel kernel) {
  return "n = " + std::to_string(n) + ", positions " + std::to_string(positions) + ", kernel " +
         (kernel == PointKernel::kAvx2 ? "avx2" : "generic") + ", weighting " + std::to_string(c.weighting) +
         ", L-hat " + (c.interaction == wvs::InteractionEstimate::kCurrent ? "current" : "desired") + ", full " +
         std::to_string(c.full_diagnostics) + ", C fixed " +
         std::to_string(c.gain == wvs::GainMatrix::kFixedAtReference) + ", masked " + std::to_string(c.masked) +
         ", feed-forward " + std::to_string(c.feed_forward);
}

// None where C fixed at the reference cannot be built (a few weighted reference points, some
// with weights near zero: W* L* of rank < 6); those cases have nothing to compare.
std::optional<wvs::ImageBasedLaw> make_law(const Case& c, const Scene& scene) {
  wvs::ImageBasedLawOptions options;
  options.weighting = c.weighting;
  options.interaction = c.interaction;
  options.full_diagnostics = c.full_diagnostics;
  options.gain_matrix = c.gain;
  if (c.masked) options.control.controlled_dof(5) = false;  // wz left out
  try {
    return wvs::ImageBasedLaw(options, scene.reference);
  } catch (const wvs::DegenerateConfiguration&) {
    BOOST_REQUIRE(c.gain == wvs::GainMatrix::kFixedAtReference);
    return std::nullopt;
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_vectorised_kernels_give_the_reference_loops_results_to_rounding) {
  std::mt19937 rng(13);
  int compared = 0, failed_alike = 0, at_1e12 = 0;
  for (const int n : {3, 4, 5, 6, 7, 9, 16, 31, 64, 257})
    for (const int positions : {0, 2, 1}) {  // rank 6 (in general), 4 and 2 for L-hat current
      const Scene scene = random_scene(rng, n, n > 4 ? 0.2 : 0.0, positions);
      for (const Case& c : every_case()) {
        const std::optional<wvs::ImageBasedLaw> law = make_law(c, scene);
        if (!law) continue;
        const Outcome reference = run(PointKernel::kReference, *law, scene, c.feed_forward);
        for (const PointKernel kernel : vectorised_kernels()) {
          check_agreement(reference, run(kernel, *law, scene, c.feed_forward), describe(c, n, positions, kernel));
          ++compared;
          if (!reference.output) ++failed_alike;
          if (reference.output && 32.0 * condition_of_gram(reference.A) * kEpsilon <= 1e-12) ++at_1e12;
        }
      }
    }
  // Most comparisons are of twists, not of errors (C fixed on a rank-deficient set is singular),
  // and most at 1e-12 (cond(G) < 140).
  BOOST_TEST_MESSAGE(compared << " comparisons, " << failed_alike << " of them of the same error, " << at_1e12
                              << " at 1e-12");
  BOOST_CHECK_LT(failed_alike, compared / 4);
  BOOST_CHECK_GT(at_1e12, (compared - failed_alike) / 2);
}

BOOST_AUTO_TEST_CASE(rank_deficient_sets_get_the_reference_rank_and_minimum_norm_twist) {
  std::mt19937 rng(7);
  for (const int positions : {2, 1}) {
    const Scene scene = random_scene(rng, 11, 0.0, positions);
    wvs::ImageBasedLawOptions options;
    options.weighting = false;
    options.interaction = wvs::InteractionEstimate::kCurrent;
    const wvs::ImageBasedLaw law(options, scene.reference);
    const Outcome reference = run(PointKernel::kReference, law, scene, false);
    BOOST_REQUIRE(reference.output);
    BOOST_CHECK_EQUAL(reference.output->diagnostics.rank, 2 * positions);  // one point fixes 2 dof
    for (const PointKernel kernel : vectorised_kernels()) {
      const Outcome vectorised = run(kernel, law, scene, false);
      check_agreement(reference, vectorised, "positions " + std::to_string(positions));
      BOOST_REQUIRE(vectorised.output);
      // The minimum-norm twist lies in the row space of A: A^+ A v = v.
      const Eigen::MatrixXd A = vectorised.A;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd.setThreshold(wvs::kRankThreshold);
      const Eigen::VectorXd v = vectorised.output->v_c;
      WVS_CHECK_MATRIX_CLOSE(svd.solve(A * v), v, 1e-12);  // |v| ~ 0.1: cond of the kept part < 1e3
    }
  }
}

BOOST_AUTO_TEST_CASE(the_avx2_kernel_equals_the_generic_one_bit_for_bit) {
  if (!wvs::avx2_supported()) {
    BOOST_TEST_MESSAGE("no AVX2 on this CPU: the generic kernel is the only one, compared above");
    return;
  }
  std::mt19937 rng(3);
  for (const int n : {5, 64, 255}) {
    const Scene scene = random_scene(rng, n, 0.2, 0);
    for (const Case& c : every_case()) {
      const std::optional<wvs::ImageBasedLaw> law = make_law(c, scene);
      if (!law) continue;
      const Outcome generic = run(PointKernel::kGeneric, *law, scene, c.feed_forward);
      const Outcome avx2 = run(PointKernel::kAvx2, *law, scene, c.feed_forward);
      BOOST_CHECK_EQUAL(avx2.error, generic.error);
      if (!generic.output || !avx2.output) continue;
      // Lane by lane the same operations in the same order (point i in lane i mod 4 in both),
      // and no FMA in either: equal.
      BOOST_CHECK(avx2.output->weights == generic.output->weights);  // point_weights at either width
      // Read from the pixels in place (the pairs of the 2 x n measurement), the weights are those
      // of point_weights on contiguous copies of the rows, bit for bit: n = 5 and 255 end in a
      // partial block at both widths.
      if (c.weighting && avx2.output->diagnostics.weight_log_scale == 0.0) {
        const Eigen::VectorXd u = scene.measurement.pixels.row(0).transpose();
        const Eigen::VectorXd v = scene.measurement.pixels.row(1).transpose();
        for (const PointKernel kernel : {PointKernel::kGeneric, PointKernel::kAvx2}) {
          Eigen::VectorXd gamma(n);
          wvs::point_weights(u, v, scene.camera.bounds, law->options().shape, gamma, kernel);
          const wvs::LawOutput& out = kernel == PointKernel::kAvx2 ? *avx2.output : *generic.output;
          for (int i = 0; i < n; ++i)
            BOOST_CHECK_MESSAGE(out.weights(i) == (scene.measurement.measured(i) ? gamma(i) : 0.0),
                                "n = " << n << ", point " << i << ": " << out.weights(i) << " against " << gamma(i));
        }
      }
      BOOST_CHECK(avx2.output->v_c == generic.output->v_c);
      BOOST_CHECK(avx2.output->task_error == generic.output->task_error);
      BOOST_CHECK(avx2.A == generic.A);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_moved_point_is_seen_by_the_comparison) {
  // Negative control: the comparison above sees a change far below any tolerance one would set.
  // One pixel moved by 1e-6 px moves v by about 1e-9 (|dv/dp| ~ 1e-3 / px here), above 1e-12.
  std::mt19937 rng(5);
  Scene scene = random_scene(rng, 9, 0.0, 0);
  wvs::ImageBasedLawOptions options;
  options.weighting = false;
  const wvs::ImageBasedLaw law(options, scene.reference);
  const Outcome reference = run(PointKernel::kReference, law, scene, false);
  scene.measurement.pixels(0, 4) += 1e-6;
  const Outcome moved = run(PointKernel::kGeneric, law, scene, false);
  BOOST_REQUIRE(reference.output && moved.output);
  const double difference = (moved.output->v_c - reference.output->v_c).lpNorm<Eigen::Infinity>();
  BOOST_CHECK_GT(difference, 1e-12 * (1.0 + reference.output->v_c.lpNorm<Eigen::Infinity>()));
  BOOST_CHECK(moved.output->feature_error != reference.output->feature_error);
}

BOOST_AUTO_TEST_CASE(bad_input_gets_the_reference_loops_typed_error) {
  std::mt19937 rng(11);
  const Scene clean = random_scene(rng, 10, 0.0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Corruption {
    const char* name;
    void (*apply)(Scene&, double, double);
    // The field of the InvalidInput expected with L-hat current and desired; "" for none (L-hat
    // desired does not read Z, and its A stays finite when only s - s* is huge).
    const char* field_current;
    const char* field_desired;
  };
  const Corruption corruptions[] = {
      {"NaN u", [](Scene& s, double bad, double) { s.measurement.pixels(0, 6) = bad; }, "points[6].u", "points[6].u"},
      {"infinite v", [](Scene& s, double, double big) { s.measurement.pixels(1, 3) = big; }, "points[3].v",
       "points[3].v"},
      {"Z = 0", [](Scene& s, double, double) { s.measurement.depths(2) = 0.0; }, "points[2].Z", ""},
      {"NaN Z", [](Scene& s, double bad, double) { s.measurement.depths(8) = bad; }, "points[8].Z", ""},
      {"NaN s*-dot", [](Scene& s, double bad, double) { s.s_star_dot(9) = bad; }, "s_star_dot[9]", "s_star_dot[9]"},
      // Finite, but x^2 overflows: an infinite entry of W L-hat current, which the solve names.
      {"huge u", [](Scene& s, double, double) { s.measurement.pixels(0, 5) = 1e300; }, "A", ""},
  };
  for (const Corruption& corruption : corruptions) {
    Scene scene = clean;
    corruption.apply(scene, nan, inf);
    for (const auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired}) {
      wvs::ImageBasedLawOptions options;
      options.weighting = false;
      options.interaction = interaction;
      const wvs::ImageBasedLaw law(options, scene.reference);
      const std::string field =
          interaction == wvs::InteractionEstimate::kCurrent ? corruption.field_current : corruption.field_desired;
      wvs::test::check_typed_error_on_every_path(
          law, scene, field, std::string(corruption.name) + ", L-hat " + std::to_string(static_cast<int>(interaction)));
    }
  }
}

BOOST_AUTO_TEST_CASE(the_default_kernel_is_the_widest_the_cpu_runs) {
  BOOST_CHECK(wvs::resolve_point_kernel(PointKernel::kAuto) ==
              (wvs::avx2_supported() ? PointKernel::kAvx2 : PointKernel::kGeneric));
  BOOST_CHECK(wvs::resolve_point_kernel(PointKernel::kGeneric) == PointKernel::kGeneric);
  BOOST_CHECK(wvs::resolve_point_kernel(PointKernel::kReference) == PointKernel::kReference);
  if (!wvs::avx2_supported()) {
    BOOST_CHECK_THROW(wvs::resolve_point_kernel(PointKernel::kAvx2), wvs::InvalidInput);
    wvs::ImageBasedLawOptions options;
    options.point_kernel = PointKernel::kAvx2;
    BOOST_CHECK_THROW(options.validate(), wvs::InvalidInput);  // refused when the law is built
  }
}

BOOST_AUTO_TEST_CASE(two_laws_in_one_process_run_their_own_kernels) {
  // The kernel is each law's option, not a process-wide setting (issue 23: it was one, set by
  // detail::force_point_kernel): interleaved calls of a reference-loop law and a vectorised law
  // give each what it gives alone. The two differ (the weights' exponential is not std::exp), so
  // a shared setting would show.
  std::mt19937 rng(23);
  const Scene scene = random_scene(rng, 257, 0.0, 0);  // enough points for a weight to differ by an ulp
  const wvs::ImageBasedLaw law(wvs::ImageBasedLawOptions{}, scene.reference);
  const wvs::ImageBasedLaw scalar = with_kernel(law, PointKernel::kReference);
  const wvs::ImageBasedLaw vectorised = with_kernel(law, vectorised_kernels().back());
  const Outcome scalar_alone = run(PointKernel::kReference, law, scene, false);
  const Outcome vectorised_alone = run(vectorised_kernels().back(), law, scene, false);
  BOOST_REQUIRE(scalar_alone.output && vectorised_alone.output);
  BOOST_REQUIRE(scalar_alone.output->weights != vectorised_alone.output->weights);
  auto scalar_ws = scalar.make_workspace();
  auto vectorised_ws = vectorised.make_workspace();
  for (int k = 0; k < 3; ++k) {
    BOOST_CHECK(scalar.compute(scene.camera, scene.measurement, scalar_ws).weights == scalar_alone.output->weights);
    BOOST_CHECK(vectorised.compute(scene.camera, scene.measurement, vectorised_ws).weights ==
                vectorised_alone.output->weights);
  }
}

BOOST_AUTO_TEST_SUITE_END()  // image_point_kernel_test
