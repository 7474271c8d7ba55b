// Each proposition can fail: fed a deliberately wrong variant, it reports that the claim does not
// hold (and it holds on the right one, so that a check that always fails is caught too).
#include <Eigen/Geometry>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>
#include <string>

#include "positivity_box.hpp"
#include "propositions.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/errors.hpp"

namespace wp = wvs::proofs;

namespace {
// A failure prints the whole proposition: worst, bound, notes.
std::string describe(const wp::Proposition& p) {
  std::string s = "#" + std::to_string(p.id) + " " + p.title + ": worst " + std::to_string(p.worst) + " vs bound " +
                  std::to_string(p.bound) + ", verdict " + wp::to_string(p.verdict());
  for (const std::string& note : p.notes) s += "\n  " + note;
  if (!p.error.empty()) s += "\n  error: " + p.error;
  return s;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_upper_factor_satisfies_eq15_and_the_lower_factor_does_not) {
  const wp::Proposition upper = wp::projective_factor_commutes_with_K(wp::Factor::kUpper);
  const wp::Proposition lower = wp::projective_factor_commutes_with_K(wp::Factor::kLower);
  BOOST_TEST(upper.verdict() == wp::Verdict::kHolds, describe(upper));
  BOOST_TEST(lower.verdict() == wp::Verdict::kFailsAsPrinted, describe(lower));
  // Not a rounding matter: the lower factor misses by O(1) relative.
  BOOST_TEST(lower.worst > 1e-3, describe(lower));
}

BOOST_AUTO_TEST_CASE(invariant_points_differ_at_the_reference_with_each_image_its_own_weights_or_the_lower_factor) {
  const wp::Proposition same = wp::invariant_points_agree_at_the_reference(wp::ReferenceSpace::kSameWeights);
  const wp::Proposition own = wp::invariant_points_agree_at_the_reference(wp::ReferenceSpace::kOwnWeights);
  const wp::Proposition lower = wp::invariant_points_agree_at_the_reference(wp::ReferenceSpace::kLowerFactor);
  BOOST_TEST(same.verdict() == wp::Verdict::kHolds, describe(same));
  BOOST_TEST(own.verdict() == wp::Verdict::kFailsAsPrinted, describe(own));
  BOOST_TEST(lower.verdict() == wp::Verdict::kFailsAsPrinted, describe(lower));
}

BOOST_AUTO_TEST_CASE(a_perturbed_or_the_printed_invariant_interaction_matrix_fails_the_finite_difference_check) {
  const wp::Proposition right = wp::invariant_interaction_matrix_matches_finite_differences(wp::InvariantInteraction::kWvs);
  const wp::Proposition perturbed =
      wp::invariant_interaction_matrix_matches_finite_differences(wp::InvariantInteraction::kPerturbed);
  const wp::Proposition printed =
      wp::invariant_interaction_matrix_matches_finite_differences(wp::InvariantInteraction::kAsPrinted);
  BOOST_TEST(right.verdict() == wp::Verdict::kHolds, describe(right));
  BOOST_TEST(perturbed.verdict() == wp::Verdict::kFailsAsPrinted, describe(perturbed));
  BOOST_TEST(printed.verdict() == wp::Verdict::kFailsAsPrinted, describe(printed));
}

BOOST_AUTO_TEST_CASE(the_continuity_claim_fails_with_the_weights_off) {
  const wp::Proposition off = wp::weighted_law_is_continuous(false);
  BOOST_TEST(off.verdict() == wp::Verdict::kFailsAsPrinted, describe(off));
}

BOOST_AUTO_TEST_CASE(the_exponential_decrease_fails_with_wrong_depths_in_the_interaction_matrix) {
  const wp::Proposition wrong = wp::exponential_decrease_with_exact_L(1.5);
  BOOST_TEST(wrong.verdict() == wp::Verdict::kFailsAsPrinted, describe(wrong));
}

BOOST_AUTO_TEST_CASE(with_four_weighted_points_the_weights_do_change_the_law) {
  const wp::Proposition four = wp::three_points_weighting_has_no_effect(4);
  BOOST_TEST(four.verdict() == wp::Verdict::kFailsAsPrinted, describe(four));
}

BOOST_AUTO_TEST_CASE(a_proposition_that_throws_reports_error_and_is_never_as_expected) {
  const wp::Proposition p = wp::run_checked(99, []() -> wp::Proposition { throw std::runtime_error("no input"); });
  BOOST_TEST(p.verdict() == wp::Verdict::kError);
  BOOST_TEST(!p.as_expected());
  BOOST_TEST(p.error == "no input");
}

BOOST_AUTO_TEST_CASE(a_claim_expected_to_fail_as_printed_is_as_expected_only_when_it_fails) {
  wp::Proposition p;
  p.expectation = wp::Expectation::kFailsAsPrinted;
  p.comparison = wp::Comparison::kAtLeast;
  p.bound = 0.0;
  p.worst = -0.06;
  BOOST_TEST(p.as_expected());
  p.worst = 0.01;
  BOOST_TEST(!p.as_expected());
}

// ---------------------------------------------------------------------------------------------
// Proposition 9's certificate (positivity_box.hpp): the enclosures enclose, and a box where the
// condition fails is never certified.
namespace pb = wvs::proofs::positivity;

namespace {
const wvs::Scenario& constant_L_scenario() {
  static const wvs::Scenario sc =
      wvs::load_scenario(std::string(WVS_SOURCE_DIR) + "/scenarios/paper-constant-L.yaml");
  return sc;
}
const pb::Model& constant_L_model() {
  static const pb::Model model = pb::make_model(constant_L_scenario(), constant_L_scenario().cdMo);
  return model;
}
double unit(int k, const pb::Units& units) { return k < 3 ? units.translation : units.rotation; }
}  // namespace

BOOST_AUTO_TEST_CASE(the_certified_lower_bound_is_below_lambda_min_at_every_sampled_point_of_random_sub_boxes) {
  const pb::Model& model = constant_L_model();
  const pb::Units units;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> centre(-6.0, 6.0), half(0.02, 0.5), where(0.0, 1.0);
  int finite_bounds = 0;
  const int boxes = 40;
  for (int b = 0; b < boxes; ++b) {
    pb::Box box;
    for (int k = 0; k < 6; ++k) {
      const double c = centre(rng) * unit(k, units), h = half(rng) * unit(k, units);
      box[static_cast<std::size_t>(k)] = pb::Interval(c - h, c + h);
    }
    const pb::SubBoxBound bound = pb::bound_on(model, box);
    if (!std::isfinite(bound.lower)) continue;
    ++finite_bounds;
    // Non-vacuous: on boxes this small the bound is within 0.5 of the centre's value (it is
    // 0.03-0.12 here); a looser one would certify nothing.
    BOOST_TEST(bound.centre - bound.lower < 0.5, "box " << b << ": lower " << bound.lower << ", centre " << bound.centre);
    // The 64 vertices and 64 random points.
    for (int sample = 0; sample < 128; ++sample) {
      pb::Perturbation p;
      for (int k = 0; k < 6; ++k) {
        const pb::Interval& I = box[static_cast<std::size_t>(k)];
        const double t = sample < 64 ? static_cast<double>((sample >> k) & 1) : where(rng);
        p(k) = I.lo + t * (I.hi - I.lo);
      }
      const double lambda = pb::lambda_min_at(model, p);
      // 1e-12: the rounding of lambda_min_at's own double evaluation (~1e-15) is all that may
      // separate a correct enclosure from the sampled value.
      BOOST_TEST(lambda >= bound.lower - 1e-12, "box " << b << ", sample " << sample << ": lambda_min " << lambda
                                                        << " below the certified lower bound " << bound.lower);
    }
  }
  // Most of these boxes keep every point in front of the camera: the check above is not empty.
  BOOST_TEST(finite_bounds >= boxes * 3 / 4, finite_bounds << " of " << boxes << " boxes with a finite bound");
}

BOOST_AUTO_TEST_CASE(on_a_point_box_the_certified_bound_is_the_value_up_to_rounding) {
  const pb::Model& model = constant_L_model();
  pb::Perturbation p;
  p << 0.02, -0.01, 0.03, 0.03, -0.05, 0.02;
  pb::Box box;
  for (int k = 0; k < 6; ++k) box[static_cast<std::size_t>(k)] = pb::Interval(p(k));
  const pb::SubBoxBound bound = pb::bound_on(model, box);
  const double lambda = pb::lambda_min_at(model, p);
  BOOST_TEST(bound.lower <= lambda, "lower " << bound.lower << " vs lambda_min " << lambda);
  // 1e-9: a point box's enclosure is only rounding wide (the eigenvalue slack is 1e-12 ||V||_F).
  BOOST_TEST(lambda - bound.lower < 1e-9, "lower " << bound.lower << " vs lambda_min " << lambda);
}

BOOST_AUTO_TEST_CASE(a_small_box_around_the_reference_is_certified_with_a_positive_bound_below_every_centre) {
  const pb::BoxCertificate c = pb::certify_box(constant_L_model(), 2.0, pb::Units{}, pb::Budget{});
  BOOST_TEST(c.outcome == pb::Outcome::kCertified, pb::to_string(c.outcome) << ": " << c.why);
  BOOST_TEST(c.worst_lower > 0.0);
  BOOST_TEST(c.worst_lower <= c.min_centre, "worst lower " << c.worst_lower << " vs smallest centre " << c.min_centre);
}

BOOST_AUTO_TEST_CASE(a_box_with_a_vertex_where_lambda_min_is_negative_is_not_certified) {
  const pb::Model& model = constant_L_model();
  const pb::Units units;
  const double s = 8.0;  // 8 cm and 8 deg: the vertex below has lambda_min ~ -4
  pb::Perturbation corner;
  corner << s * units.translation, s * units.translation, s * units.translation, -s * units.rotation,
      s * units.rotation, s * units.rotation;
  const double lambda = pb::lambda_min_at(model, corner);
  BOOST_TEST_REQUIRE(lambda < 0.0, "the premise: lambda_min " << lambda << " at the vertex");
  pb::Budget budget;
  budget.max_sub_boxes = 1500;
  const pb::BoxCertificate c = pb::certify_box(model, s, units, budget);
  BOOST_TEST(c.outcome != pb::Outcome::kCertified, "certified a box where lambda_min = " << lambda);
}

BOOST_AUTO_TEST_CASE(a_box_far_too_large_is_refuted_at_a_point_where_lambda_min_is_negative) {
  const pb::Model& model = constant_L_model();
  const pb::Units units;
  const double s = 20.0;  // 20 cm and 20 deg
  pb::Budget budget;
  budget.max_sub_boxes = 2000;
  const pb::BoxCertificate c = pb::certify_box(model, s, units, budget);
  BOOST_TEST_REQUIRE(c.outcome == pb::Outcome::kRefuted, pb::to_string(c.outcome) << ": " << c.why);
  // The counterexample is inside the box and, recomputed, has lambda_min < 0.
  for (int k = 0; k < 6; ++k) BOOST_TEST(std::abs(c.counterexample(k)) <= s * unit(k, units));
  const double lambda = pb::lambda_min_at(model, c.counterexample);
  BOOST_TEST(lambda < 0.0, "lambda_min " << lambda << " at the counterexample");
  BOOST_TEST(lambda == c.counterexample_lambda);
}

BOOST_AUTO_TEST_CASE(a_wrong_C_from_a_reference_turned_120_degrees_about_the_optical_axis_is_refuted_at_once) {
  const wvs::Scenario& sc = constant_L_scenario();
  wvs::Pose turn;
  turn.R = Eigen::AngleAxisd(120.0 * 3.141592653589793 / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const pb::Model wrong = pb::make_model(sc, turn * sc.cdMo);
  const pb::BoxCertificate c = pb::certify_box(wrong, 1.0, pb::Units{}, pb::Budget{});
  BOOST_TEST(c.outcome == pb::Outcome::kRefuted, pb::to_string(c.outcome) << ": " << c.why);
  // C W L ~ a rotation by 120 deg in (vx, vy) and (wx, wy): sym has eigenvalue ~ cos 120 deg.
  BOOST_TEST(c.counterexample_lambda < -0.4, "lambda_min " << c.counterexample_lambda);
}

BOOST_AUTO_TEST_CASE(the_certificate_rejects_a_negative_size_a_zero_unit_and_an_empty_budget) {
  const pb::Model& model = constant_L_model();
  BOOST_CHECK_THROW(pb::certify_box(model, -1.0, pb::Units{}, pb::Budget{}), wvs::InvalidInput);
  pb::Units units;
  units.rotation = 0.0;
  BOOST_CHECK_THROW(pb::certify_box(model, 1.0, units, pb::Budget{}), wvs::InvalidInput);
  pb::Budget budget;
  budget.max_sub_boxes = 0;
  BOOST_CHECK_THROW(pb::certify_box(model, 1.0, pb::Units{}, budget), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(the_certificate_rejects_a_bell_with_non_integer_exponents) {
  wvs::Scenario sc = constant_L_scenario();
  sc.shape.n = 3.5;
  BOOST_CHECK_THROW(pb::make_model(sc, sc.cdMo), wvs::InvalidInput);
}
