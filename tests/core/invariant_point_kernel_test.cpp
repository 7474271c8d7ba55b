// Tests of the invariant law's point kernels (LawOptions::point_kernel; core/src/invariant_point_kernel.hpp): the
// vectorised per-point passes of the weighted invariant law give what its scalar stages give (PointKernel::kReference),
// on every kernel this CPU runs, over random scenes: n not a multiple of four, points not measured, weights 0 and 1,
// L-hat current and desired, weighted and unweighted, the blend towards the image-based law (on the conditioning of S
// and on the weights), and bad input.
#include <Eigen/SVD>
#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "../support.hpp"
#include "point_kernel_support.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"
#include "wvs/invariant_law.hpp"
#include "wvs/point_kernel.hpp"

BOOST_AUTO_TEST_SUITE(invariant_point_kernel_test)

namespace {

using wvs::PointKernel;
using wvs::test::vectorised_kernels;
using wvs::test::with_kernel;

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

struct Scene {
  wvs::Camera camera;
  wvs::ReferenceFeatures reference;
  wvs::FeatureMeasurement measurement;
  Eigen::VectorXd s_star_dot;
};

// How the current image is drawn from the reference one.
enum class Layout {
  kNear,       // a few pixels away: every weight well above the blend's band (beta = 1)
  kSpread,     // pushed out from the image centre by `spread`: weights fall, some points leave (weight 0)
  kCollinear,  // squeezed onto a line to within `spread` pixels: S nearly singular
  kFaded,      // 24 px from the right or the bottom border: every weight below exp(-69), rescaled (weight.hpp)
};

// n points over the middle of the image (reference camera: f = 600, 500 x 500, the points 90 px
// or more from its borders, where the default bell keeps their weights above the blend's band), depths 0.5 to 2 m, the
// current camera another (a zoom, with skew). A point is not measured with probability `unmeasured` (its pixel and
// depth NaN: the law must not read them). Point 0 sits at the image centre, where its weight is 1 exactly (kNear).
Scene random_scene(std::mt19937& rng, int n, double unmeasured, Layout layout, double spread) {
  std::uniform_real_distribution<double> pixel(90.0, 410.0), depth(0.5, 2.0), offset(-12.0, 12.0), uniform(0.0, 1.0);
  Scene scene;
  scene.reference.camera = wvs::test::paper_camera();
  scene.camera = scene.reference.camera;
  scene.camera.intrinsics = wvs::test::random_intrinsics(rng);
  scene.reference.pixels.resize(2, n);
  scene.reference.depths.resize(n);
  scene.measurement = wvs::FeatureMeasurement::of_size(n);
  const Eigen::Vector2d centre(250.0, 250.0), direction = Eigen::Vector2d(0.8, 0.6), normal(-0.6, 0.8);
  for (int i = 0; i < n; ++i) {
    scene.reference.pixels.col(i) = Eigen::Vector2d(pixel(rng), pixel(rng));
    scene.reference.depths(i) = depth(rng);
    Eigen::Vector2d p = scene.reference.pixels.col(i) + Eigen::Vector2d(offset(rng), offset(rng));
    if (layout == Layout::kSpread) p = centre + spread * (p - centre);
    if (layout == Layout::kCollinear) {
      const Eigen::Vector2d d = p - centre;
      p = centre + direction.dot(d) * direction + spread * (2.0 * uniform(rng) - 1.0) * normal;
    }
    if (layout == Layout::kFaded) {
      // Alternately against the right and the bottom border, so that S stays well conditioned,
      // all within 0.02 px of 24 px from it, so that their bell exponents (~400, ~80 a pixel)
      // stay within a few units of each other and several points keep weight once rescaled.
      const double from_border = 476.0 + 0.02 * (2.0 * uniform(rng) - 1.0);
      if (i % 2 == 0) {
        p.x() = from_border;
      } else {
        p.y() = from_border;
      }
    }
    if (i == 0 && layout == Layout::kNear) p = centre;
    scene.measurement.pixels.col(i) = p;
    scene.measurement.depths(i) = scene.reference.depths(i) * (0.9 + 0.2 * uniform(rng));
    scene.measurement.measured(i) = !(i > 0 && uniform(rng) < unmeasured);
    if (!scene.measurement.measured(i)) {
      scene.measurement.pixels.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      scene.measurement.depths(i) = std::numeric_limits<double>::quiet_NaN();
    }
  }
  scene.s_star_dot = Eigen::VectorXd::Random(3 * n) * 1e-2;
  return scene;
}

// What one call gives: the output and the workspace's stacks, or the error it threw.
struct Outcome {
  double correction_scale = 0.0;  // see correction_scale
  std::optional<wvs::LawOutput> output;
  wvs::MatrixX6d A;
  Eigen::VectorXd b, gamma;
  Eigen::Matrix3Xd q, q_star;
  wvs::InvariantSpace space;
  std::string error;
};

// The size of the terms of L_q's correction C_i (invariant_rows.hpp): C_i = sum over the
// coordinates c of q_ic P_c, P_c = sum_j w_j q_jc G_j / sum_j w_j with G_j = T_m^-1 L_mj (the
// scalar path sums G_j, the kernel L_mj and multiplies by T_m^-1 after), so every term of either
// is at most 3 max|q|^2 max(|T_m^-1| |L_mj|), entrywise absolute values, over the points carrying
// weight, and A's rows are those times w_i: max w_i times that. Computed again here from the
// public pieces the law computes them from (Eq. 15-17).
double correction_scale(const wvs::InvariantLaw& law, const Scene& scene, const struct Outcome& outcome);

Outcome run(PointKernel kernel, const wvs::InvariantLaw& any_kernel_law, const Scene& scene, bool feed_forward) {
  const wvs::InvariantLaw law = with_kernel(any_kernel_law, kernel);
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
    outcome.gamma = ws.redistributed_weights();
    outcome.q = ws.q();
    outcome.q_star = ws.q_star();
    outcome.space = ws.space();
    outcome.correction_scale = correction_scale(law, scene, outcome);
  } catch (const wvs::Error& e) {
    outcome.error = e.what();
  }
  return outcome;
}

double correction_scale(const wvs::InvariantLaw& law, const Scene& scene, const Outcome& outcome) {
  const bool current = law.options().interaction == wvs::InteractionEstimate::kCurrent;
  const wvs::Camera& reference_camera = law.reference().camera;
  const Eigen::Matrix3d N_star = wvs::image_normalization(reference_camera.bounds);
  Eigen::Matrix3d T_m_inverse;
  if (current) {
    T_m_inverse = outcome.space.T_inverse * wvs::image_normalization(scene.camera.bounds) * scene.camera.intrinsics.K();
  } else {
    Eigen::Matrix2Xd p_star(2, law.size());
    for (int i = 0; i < law.size(); ++i)
      p_star.col(i) = (N_star * law.reference().pixels.col(i).homogeneous()).head<2>();
    T_m_inverse = wvs::make_invariant_space(p_star, outcome.gamma).T_inverse * N_star * reference_camera.intrinsics.K();
  }
  double G_max = 0.0, q_max = 0.0;
  for (int i = 0; i < law.size(); ++i) {
    if (!(outcome.gamma(i) > 0.0)) continue;
    const Eigen::Vector2d m = current ? scene.camera.intrinsics.normalized(scene.measurement.pixels.col(i))
                                      : reference_camera.intrinsics.normalized(law.reference().pixels.col(i));
    const double Z = current ? scene.measurement.depths(i) : law.reference().depths(i);
    const wvs::Matrix26d G =
        T_m_inverse.topLeftCorner<2, 2>().cwiseAbs() * wvs::point_interaction_matrix(m.x(), m.y(), Z).cwiseAbs();
    G_max = std::max(G_max, G.cwiseAbs().maxCoeff());
    q_max = std::max(q_max, (current ? outcome.q : outcome.q_star).col(i).cwiseAbs().maxCoeff());
  }
  // The rows of A carry the row weights w_i (gamma_uv): at most the largest times those terms.
  return outcome.output->weights.maxCoeff() * 3.0 * q_max * q_max * G_max;
}

// An error message with its numbers left out: the two paths may name the same failure with
// other rounding (the reciprocal condition number of a singular C W L-hat, ~1e-17).
std::string without_numbers(const std::string& message) {
  return std::regex_replace(message, std::regex("[-+]?[0-9][0-9.e+-]*"), "#");
}

// cond(G) = (sigma_max / sigma_min)^2 of W L-hat over the singular values the law keeps.
double condition_of_gram(const wvs::MatrixX6d& A) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(A)};
  const auto& sigma = svd.singularValues();
  if (!(sigma(0) > 0.0)) return 1.0;
  double smallest = sigma(0);
  for (Eigen::Index i = 0; i < sigma.size(); ++i)
    if (sigma(i) > wvs::kRankThreshold * sigma(0)) smallest = sigma(i);
  return (sigma(0) / smallest) * (sigma(0) / smallest);
}

// Equal, or both NaN (a diagnostic not computed).
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The largest gaps seen, in units of their tolerances' eps terms (printed: the measured bounds).
struct Worst {
  double A = 0.0;  // |A_k - A_r|_max / (eps n_w (|A_r|_max + correction_scale))
  double v = 0.0;  // |v_k - v_r|_max / (eps n_w cond(G) (1 + |v_r|_max))
  int noise = 0;   // outcomes whose A is rounding noise (twists not compared)
};

// The tolerance of A: the sums of L_q's correction C_i (L_qi = T_m^-1 (L_mi - C_i)) are added
// over the points in another order (point i in lane i mod 4), which moves each by at most
// 2 n eps of the sum of its terms' magnitudes (Higham, "Accuracy and Stability of Numerical
// Algorithms", 2002, Sec. 4.2), n_w terms each at most correction_scale: 2 n_w eps
// correction_scale, and the few roundings of G_i - C_i and of the weight on |A|; 4 n_w eps
// (|A|_max + correction_scale) in all (the measured worst is printed, below 1). Where few points
// carry weight C cancels most of G (rank 2 n_w - 5), and A is much smaller than C's terms.
constexpr double kAFactor = 4.0;
// The twist: G and A^T b carry A's rounding and their own order (as the image-based kernel's), and
// the solve scales it by cond(G): 4 n_w cond(G) eps relative to 1 + |v| (measured worst printed,
// below 1), and never below 1e-12 (the image-based kernel's floor, tests/core/image_point_kernel_test.cpp).
constexpr double kVFactor = 4.0;

// The reference and the kernel agree: the same error; the weights to 2 eps relative (point_weights'
// vectorised exp, lanes.hpp, against std::exp); where the weights are the same (always without
// weighting) Eq. (10)'s gamma, S, T^-1, q, q*, q - q*, W (q - q*) and beta bit for bit (the kernel
// sums S in the scalar order, and does per point the scalar operations), elsewhere within their
// rounding; A and the twist within the bounds above; the same counts, rank, mode and dof.
void check_agreement(const Outcome& reference, const Outcome& kernel, const std::string& context, Worst& worst) {
  BOOST_TEST_CONTEXT(context) {
    BOOST_CHECK_EQUAL(without_numbers(kernel.error), without_numbers(reference.error));
    BOOST_REQUIRE_EQUAL(kernel.output.has_value(), reference.output.has_value());
    if (!reference.output) return;
    const wvs::LawOutput& r = *reference.output;
    const wvs::LawOutput& k = *kernel.output;
    BOOST_REQUIRE_EQUAL(k.weights.size(), r.weights.size());
    for (Eigen::Index i = 0; i < r.weights.size(); ++i)
      BOOST_CHECK_MESSAGE(std::abs(k.weights(i) - r.weights(i)) <= std::abs(r.weights(i)) * 2.0 * kEpsilon,
                          "weight " << i << ": " << k.weights(i) << " against " << r.weights(i));
    BOOST_CHECK_EQUAL(k.diagnostics.measured_points, r.diagnostics.measured_points);
    BOOST_CHECK_EQUAL(k.diagnostics.weighted_points, r.diagnostics.weighted_points);
    BOOST_CHECK(k.diagnostics.mode == r.diagnostics.mode);
    BOOST_CHECK_EQUAL(k.diagnostics.weights_effective, r.diagnostics.weights_effective);
    BOOST_CHECK_EQUAL(k.diagnostics.weight_log_scale, r.diagnostics.weight_log_scale);
    const bool same_weights = k.weights == r.weights;
    if (same_weights) {
      BOOST_CHECK(kernel.gamma == reference.gamma);
      BOOST_CHECK(same(k.diagnostics.invariant_blend, r.diagnostics.invariant_blend));
      BOOST_CHECK(same(k.diagnostics.S_condition_number, r.diagnostics.S_condition_number));
    } else if (!std::isnan(r.diagnostics.invariant_blend)) {
      // beta is a smooth function of the weights and of S: a few eps (50 eps: its log and smoothstep).
      BOOST_CHECK_SMALL(k.diagnostics.invariant_blend - r.diagnostics.invariant_blend, 50.0 * kEpsilon);
    }
    if (r.diagnostics.mode == wvs::LawMode::kImageBased) {
      // beta = 0: the image-based law's twist (its own kernel, image_point_kernel_test.cpp), no q.
      BOOST_CHECK(k.feature_error == r.feature_error);
      return;
    }
    if (same_weights) {
      BOOST_CHECK(kernel.space.S == reference.space.S);
      BOOST_CHECK(kernel.space.T_inverse == reference.space.T_inverse);
      BOOST_CHECK(kernel.q == reference.q);
      BOOST_CHECK(kernel.q_star == reference.q_star);
      BOOST_CHECK(k.feature_error == r.feature_error);
      BOOST_CHECK(kernel.b == reference.b);
    } else {
      // Eq. (10)-(16) of weights 2 eps apart: S within a few eps, q = T^-1 p within a few eps
      // cond(S) of |q| (100 eps cond_bound(S): T^-1's sensitivity, well above what is measured).
      const double q_scale = 100.0 * kEpsilon * reference.space.condition_bound;
      WVS_CHECK_MATRIX_CLOSE(kernel.q, reference.q, q_scale * (1.0 + reference.q.cwiseAbs().maxCoeff()));
      WVS_CHECK_MATRIX_CLOSE(kernel.q_star, reference.q_star, q_scale * (1.0 + reference.q_star.cwiseAbs().maxCoeff()));
      WVS_CHECK_MATRIX_CLOSE(kernel.b, reference.b, q_scale * (1.0 + reference.b.cwiseAbs().maxCoeff()));
    }
    const double n_w = std::max(1, r.diagnostics.weighted_points);
    const double A_scale = reference.A.cwiseAbs().maxCoeff() + reference.correction_scale;
    const double A_gap = (kernel.A - reference.A).cwiseAbs().maxCoeff();
    const double A_units = A_gap / (kEpsilon * n_w * std::max(A_scale, std::numeric_limits<double>::min()));
    // With other weights, q's own rounding too (the bound of q above, on terms of that size).
    const double A_tolerance = kAFactor * kEpsilon * n_w * A_scale +
                               (same_weights ? 0.0 : 100.0 * kEpsilon * reference.space.condition_bound * A_scale);
    BOOST_CHECK_MESSAGE(A_gap <= A_tolerance, "A differs by " << A_gap << " > " << A_tolerance);
    if (same_weights) worst.A = std::max(worst.A, A_units);
    // Rows of points not carrying weight are zero in both.
    for (Eigen::Index i = 0; i < r.weights.size(); ++i)
      if (!(r.weights(i) > 0.0)) BOOST_CHECK(kernel.A.middleRows<3>(3 * i).isZero(0.0));
    // The third row of every point is zero.
    for (Eigen::Index i = 0; i < r.weights.size(); ++i) BOOST_CHECK(kernel.A.row(3 * i + 2).isZero(0.0));

    if (reference.A.cwiseAbs().maxCoeff() <= kAFactor * kEpsilon * n_w * reference.correction_scale) {
      // A is below the rounding of its own correction (C cancels G to the last digit: three
      // points carrying weight, their q ~ 1e7 in a space of two strong points): the task, its rank
      // and the twist are rounding noise on either path, not compared.
      ++worst.noise;
      return;
    }
    // The rank and what it controls: where A is rounding noise (above) they are the noise's.
    BOOST_CHECK_EQUAL(k.diagnostics.rank, r.diagnostics.rank);
    BOOST_CHECK_EQUAL(k.diagnostics.controlled_dof, r.diagnostics.controlled_dof);
    const double cond = condition_of_gram(reference.A);
    const double scale = 1.0 + r.v_c.lpNorm<Eigen::Infinity>();
    const double v_gap = (k.v_c - r.v_c).lpNorm<Eigen::Infinity>();
    const double relative = kEpsilon * n_w * cond * (same_weights ? 1.0 : reference.space.condition_bound);
    const double tolerance = std::max(1e-12, kVFactor * relative);
    WVS_CHECK_MATRIX_CLOSE(k.v_c, r.v_c, tolerance * scale);
    WVS_CHECK_MATRIX_CLOSE(k.task_error, r.task_error, tolerance * (1.0 + r.task_error.lpNorm<Eigen::Infinity>()));
    // The singular values of W L-hat: those of A differ by |A_k - A_r|_2 <= |A_k - A_r|_F (Weyl),
    // at most sqrt(18 n) times the largest entry's gap; the law takes them as the square roots of
    // the eigenvalues of G (summed in another order, |G_k - G_r| <= 4 n_w eps sigma_max^2), so a
    // singular value near 0 (a rank-deficient task) moves by up to sqrt(4 n_w eps) sigma_max.
    const double sigma_max = std::abs(r.diagnostics.largest_singular_value);
    const double sigma_tolerance = std::sqrt(static_cast<double>(kernel.A.size())) * A_tolerance +
                                   (std::isfinite(sigma_max) ? std::sqrt(kVFactor * n_w * kEpsilon) * sigma_max : 0.0);
    for (const auto& [kernel_sigma, reference_sigma] :
         {std::pair{k.diagnostics.largest_singular_value, r.diagnostics.largest_singular_value},
          std::pair{k.diagnostics.smallest_singular_value, r.diagnostics.smallest_singular_value}})
      BOOST_CHECK_MESSAGE(
          same(kernel_sigma, reference_sigma) || std::abs(kernel_sigma - reference_sigma) <= sigma_tolerance,
          "singular value " << kernel_sigma << " against " << reference_sigma);
    if (same_weights) worst.v = std::max(worst.v, v_gap / (kEpsilon * n_w * cond * scale));
  }
}

struct Case {
  bool weighting;
  wvs::InteractionEstimate interaction;
  bool full_diagnostics;
  wvs::GainMatrix gain;
  bool blend;
  bool feed_forward;
};

std::vector<Case> every_case() {
  std::vector<Case> cases;
  for (bool weighting : {false, true})
    for (auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired})
      for (bool full : {false, true})
        for (auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference})
          for (bool blend : {true, false})
            for (bool feed_forward : {false, true})
              cases.push_back({weighting, interaction, full, gain, blend, feed_forward});
  return cases;
}

std::string describe(const Case& c, int n, const std::string& layout, PointKernel kernel) {
  return "n = " + std::to_string(n) + ", " + layout + ", kernel " +
         (kernel == PointKernel::kAvx2 ? "avx2" : "generic") + ", weighting " + std::to_string(c.weighting) +
         ", L-hat " + (c.interaction == wvs::InteractionEstimate::kCurrent ? "current" : "desired") + ", full " +
         std::to_string(c.full_diagnostics) + ", C fixed " +
         std::to_string(c.gain == wvs::GainMatrix::kFixedAtReference) + ", blend " + std::to_string(c.blend) +
         ", feed-forward " + std::to_string(c.feed_forward);
}

wvs::InvariantLawOptions options_of(const Case& c) {
  wvs::InvariantLawOptions options;
  options.weighting = c.weighting;
  options.interaction = c.interaction;
  options.full_diagnostics = c.full_diagnostics;
  options.gain_matrix = c.gain;
  if (!c.blend) wvs::set_degradation_off(options);
  return options;
}

// None where the law cannot be built: C fixed at the reference with W* L_q* of rank < 6 (fewer
// than six points), or a reference space of three or four points two of which carry almost no
// weight (S* singular); those cases have nothing to compare.
std::optional<wvs::InvariantLaw> make_law(const Case& c, const Scene& scene) {
  try {
    return wvs::InvariantLaw(options_of(c), scene.reference);
  } catch (const wvs::DegenerateConfiguration&) {
    return std::nullopt;
  }
}

// The spread (kSpread) or the squeeze (kCollinear) at which the reference law's beta is in the
// blend (0.2 to 0.8), by bisection on the law of `c`; nullopt if none of the steps gets there.
std::optional<double> blending(std::mt19937 rng, int n, Layout layout, double low, double high) {
  Case c{
      layout == Layout::kSpread, wvs::InteractionEstimate::kDesired, false, wvs::GainMatrix::kRecomputed, true, false};
  for (int step = 0; step < 60; ++step) {
    const double middle = layout == Layout::kSpread ? 0.5 * (low + high) : std::sqrt(low * high);
    std::mt19937 copy = rng;
    const Scene scene = random_scene(copy, n, 0.0, layout, middle);
    const wvs::InvariantLaw law(options_of(c), scene.reference);
    const Outcome outcome = run(PointKernel::kReference, law, scene, false);
    if (!outcome.output) return std::nullopt;
    const double beta = outcome.output->diagnostics.invariant_blend;
    if (beta > 0.2 && beta < 0.8) return middle;
    // Spread: beta falls as the points spread out; squeeze: beta rises with the squeeze.
    const bool too_invariant = beta >= 0.8;
    if ((layout == Layout::kSpread) == too_invariant) {
      low = middle;
    } else {
      high = middle;
    }
  }
  return std::nullopt;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_vectorised_kernels_give_the_scalar_stages_results_to_rounding) {
  std::mt19937 rng(17);
  int compared = 0, failed_alike = 0, blended = 0, image_based = 0, bit_for_bit = 0, rescaled_invariant = 0;
  Worst worst;
  for (const int n : {3, 4, 5, 6, 7, 8, 9, 16, 31, 64, 257}) {
    std::vector<std::pair<std::string, Scene>> scenes;
    scenes.emplace_back("near", random_scene(rng, n, n > 4 ? 0.2 : 0.0, Layout::kNear, 1.0));
    scenes.emplace_back("spread out of the image", random_scene(rng, n, 0.1, Layout::kSpread, 1.6));
    if (n >= 6) {
      if (const auto spread = blending(rng, n, Layout::kSpread, 1.0, 2.5))
        scenes.emplace_back("spread into the blend", random_scene(rng, n, 0.0, Layout::kSpread, *spread));
      if (const auto squeeze = blending(rng, n, Layout::kCollinear, 1e-6, 10.0))
        scenes.emplace_back("nearly collinear", random_scene(rng, n, 0.0, Layout::kCollinear, *squeeze));
      scenes.emplace_back("faded against the border", random_scene(rng, n, 0.1, Layout::kFaded, 1.0));
    }
    for (const auto& [layout, scene] : scenes)
      for (const Case& c : every_case()) {
        const std::optional<wvs::InvariantLaw> law = make_law(c, scene);
        if (!law) continue;
        const Outcome reference = run(PointKernel::kReference, *law, scene, c.feed_forward);
        for (const PointKernel kernel : vectorised_kernels()) {
          const Outcome vectorised = run(kernel, *law, scene, c.feed_forward);
          check_agreement(reference, vectorised, describe(c, n, layout, kernel), worst);
          ++compared;
          if (!reference.output) {
            ++failed_alike;
            continue;
          }
          if (reference.output->diagnostics.mode == wvs::LawMode::kBlended) ++blended;
          if (reference.output->diagnostics.mode == wvs::LawMode::kImageBased) ++image_based;
          if (reference.output->diagnostics.mode != wvs::LawMode::kImageBased &&
              reference.output->diagnostics.weight_log_scale > 0.0)
            ++rescaled_invariant;
          if (vectorised.output->weights == reference.output->weights) ++bit_for_bit;
        }
      }
  }
  BOOST_TEST_MESSAGE(compared << " comparisons: " << failed_alike << " of the same error, " << blended << " blended, "
                              << image_based << " image-based alone, " << rescaled_invariant
                              << " invariant on rescaled weights, " << bit_for_bit << " with the same weights, "
                              << worst.noise << " with a task of rounding noise (twist not compared); worst A gap "
                              << worst.A << " eps n_w (|A| + correction_scale), worst v gap " << worst.v
                              << " eps n_w cond(G) (1 + |v|)");
  // Every kind of outcome is compared, most of them twists.
  BOOST_CHECK_LT(failed_alike, compared / 4);
  BOOST_CHECK_GT(blended, 0);
  BOOST_CHECK_GT(image_based, 0);
  BOOST_CHECK_GT(rescaled_invariant, 0);  // the invariant law itself on rescaled weights (blend off)
  BOOST_CHECK_GT(bit_for_bit, compared / 3);
  BOOST_CHECK_LT(worst.noise, compared / 50);
  // The measured worst stays below the tolerances' factors.
  BOOST_CHECK_LT(worst.A, kAFactor);
  BOOST_CHECK_LT(worst.v, kVFactor);
}

BOOST_AUTO_TEST_CASE(the_avx2_kernel_equals_the_generic_one_bit_for_bit) {
  if (!wvs::avx2_supported()) {
    BOOST_TEST_MESSAGE("no AVX2 on this CPU: the generic kernel is the only one, compared above");
    return;
  }
  std::mt19937 rng(3);
  for (const int n : {5, 8, 63, 255}) {
    const Scene scene = random_scene(rng, n, 0.2, Layout::kSpread, 1.3);
    for (const Case& c : every_case()) {
      const std::optional<wvs::InvariantLaw> law = make_law(c, scene);
      if (!law) continue;
      const Outcome generic = run(PointKernel::kGeneric, *law, scene, c.feed_forward);
      const Outcome avx2 = run(PointKernel::kAvx2, *law, scene, c.feed_forward);
      BOOST_TEST_CONTEXT(describe(c, n, "spread", PointKernel::kAvx2)) {
        BOOST_CHECK_EQUAL(avx2.error, generic.error);
        if (!generic.output || !avx2.output) continue;
        // Lane by lane the same operations in the same order (point i in lane i mod 4 in both),
        // and no FMA in either: equal.
        BOOST_CHECK(avx2.output->weights == generic.output->weights);
        BOOST_CHECK(avx2.q == generic.q);
        BOOST_CHECK(avx2.A == generic.A);
        BOOST_CHECK(avx2.b == generic.b);
        BOOST_CHECK(avx2.output->v_c == generic.output->v_c);
        BOOST_CHECK(avx2.output->task_error == generic.output->task_error);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(a_point_read_twice_or_moved_is_seen_by_the_comparison) {
  // Negative controls: what a wrong lane or padding would do is far outside the tolerances above.
  // (1) Point 0 read again in a padding lane (n = 5 -> the same five plus a copy of point 0): S,
  // q and the sums move, v by much more than 1e-12. (2) One pixel moved by 1e-6 px: v moves by
  // ~1e-9 (|dv/dp| ~ 1e-3 / px), and q - q* is no longer bit for bit.
  std::mt19937 rng(5);
  const Scene scene = random_scene(rng, 5, 0.0, Layout::kNear, 1.0);
  wvs::InvariantLawOptions options;
  options.weighting = false;
  const wvs::InvariantLaw law(options, scene.reference);
  const Outcome reference = run(PointKernel::kReference, law, scene, false);
  BOOST_REQUIRE(reference.output);
  const double scale = 1.0 + reference.output->v_c.lpNorm<Eigen::Infinity>();

  Scene doubled = scene;
  doubled.reference.pixels.conservativeResize(2, 6);
  doubled.reference.pixels.col(5) = scene.reference.pixels.col(0);
  doubled.reference.depths.conservativeResize(6);
  doubled.reference.depths(5) = scene.reference.depths(0);
  doubled.measurement = wvs::FeatureMeasurement::of_size(6);
  doubled.measurement.pixels.leftCols(5) = scene.measurement.pixels;
  doubled.measurement.pixels.col(5) = scene.measurement.pixels.col(0);
  doubled.measurement.depths.head(5) = scene.measurement.depths;
  doubled.measurement.depths(5) = scene.measurement.depths(0);
  doubled.measurement.measured.head(5) = scene.measurement.measured;
  doubled.measurement.measured(5) = true;
  const Outcome read_twice = run(PointKernel::kGeneric, wvs::InvariantLaw(options, doubled.reference), doubled, false);
  BOOST_REQUIRE(read_twice.output);
  BOOST_CHECK_GT((read_twice.output->v_c - reference.output->v_c).lpNorm<Eigen::Infinity>(), 1e-6 * scale);

  Scene moved = scene;
  moved.measurement.pixels(0, 3) += 1e-6;
  const Outcome moved_outcome = run(vectorised_kernels().back(), law, moved, false);
  BOOST_REQUIRE(moved_outcome.output);
  BOOST_CHECK_GT((moved_outcome.output->v_c - reference.output->v_c).lpNorm<Eigen::Infinity>(), 1e-12 * scale);
  BOOST_CHECK(moved_outcome.output->feature_error != reference.output->feature_error);
}

BOOST_AUTO_TEST_CASE(bad_input_gets_the_scalar_stages_typed_error) {
  std::mt19937 rng(11);
  const Scene clean = random_scene(rng, 10, 0.0, Layout::kNear, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Corruption {
    const char* name;
    void (*apply)(Scene&, double);
    // The field expected with L-hat current and desired; "" for none (L-hat desired reads no Z).
    const char* field_current;
    const char* field_desired;
  };
  const Corruption corruptions[] = {
      {"NaN u", [](Scene& s, double bad) { s.measurement.pixels(0, 6) = bad; }, "points[6].u", "points[6].u"},
      {"infinite v", [](Scene& s, double) { s.measurement.pixels(1, 3) = std::numeric_limits<double>::infinity(); },
       "points[3].v", "points[3].v"},
      {"Z = 0", [](Scene& s, double) { s.measurement.depths(2) = 0.0; }, "points[2].Z", ""},
      {"NaN Z", [](Scene& s, double bad) { s.measurement.depths(8) = bad; }, "points[8].Z", ""},
      {"NaN s*-dot", [](Scene& s, double bad) { s.s_star_dot(9) = bad; }, "s_star_dot[9]", "s_star_dot[9]"},
  };
  for (const Corruption& corruption : corruptions) {
    Scene scene = clean;
    corruption.apply(scene, nan);
    for (const auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired}) {
      wvs::InvariantLawOptions options;
      options.interaction = interaction;
      const wvs::InvariantLaw law(options, scene.reference);
      const std::string field =
          interaction == wvs::InteractionEstimate::kCurrent ? corruption.field_current : corruption.field_desired;
      wvs::test::check_typed_error_on_every_path(
          law, scene, field, std::string(corruption.name) + ", L-hat " + std::to_string(static_cast<int>(interaction)));
    }
  }
}

BOOST_AUTO_TEST_CASE(a_workspace_of_the_other_path_is_refused) {
  // The vectorised path's arrays are made only where the law uses them: a workspace of the scalar
  // path has none, and the vectorised law names it rather than read past its arrays.
  std::mt19937 rng(29);
  const Scene scene = random_scene(rng, 9, 0.0, Layout::kNear, 1.0);
  const wvs::InvariantLaw law(wvs::InvariantLawOptions{}, scene.reference);
  const wvs::InvariantLaw scalar = with_kernel(law, PointKernel::kReference);
  const wvs::InvariantLaw vectorised = with_kernel(law, vectorised_kernels().back());
  auto scalar_ws = scalar.make_workspace();
  BOOST_CHECK_THROW(vectorised.compute(scene.camera, scene.measurement, scalar_ws), wvs::InvalidInput);
  auto vectorised_ws = vectorised.make_workspace();
  BOOST_CHECK_NO_THROW(scalar.compute(scene.camera, scene.measurement, vectorised_ws));
}

BOOST_AUTO_TEST_SUITE_END()  // invariant_point_kernel_test
