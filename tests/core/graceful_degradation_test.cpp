// Tests of graceful degradation (LawOptions::minimum_weighted_points, invariant_fallback) and of the
// laws with the continuous inverse (TaskInverse::kContinuous): the laws keep servoing what the
// remaining points fix, continuously, and say so in their diagnostics.
#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "../scene.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/interaction.hpp"
#include "wvs/invariant_law.hpp"

BOOST_AUTO_TEST_SUITE(graceful_degradation_test)

namespace {

struct Scene {
  wvs::Camera camera = wvs::test::paper_camera();
  Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  wvs::Pose cdMo = wvs::test::reference_pose();
  wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, cdMo, o_P);
};

// The reference pixels shifted by a few pixels (an error to servo), depths those of the reference.
wvs::FeatureMeasurement near_reference(const Scene& scene) {
  auto m = wvs::FeatureMeasurement::of_size(8);
  m.measured.setConstant(true);
  for (int i = 0; i < 8; ++i) m.pixels.col(i) = scene.reference.pixels.col(i) + Eigen::Vector2d(6.0 + i, -4.0 + 0.5 * i);
  m.depths = scene.reference.depths;
  return m;
}

// The largest step of v along a path of `steps` steps over s in [0, 1], divided into the one of
// 10 times as many steps: about 10 if v(s) is continuous, about 1 if it jumps.
double continuity_ratio(const std::function<wvs::Vector6d(double)>& v_of_s, int steps) {
  const auto largest_step = [&](int n) {
    double largest = 0.0;
    wvs::Vector6d previous = v_of_s(0.0);
    for (int k = 1; k <= n; ++k) {
      const wvs::Vector6d v = v_of_s(static_cast<double>(k) / n);
      largest = std::max(largest, (v - previous).norm());
      previous = v;
    }
    return largest;
  };
  return largest_step(steps) / largest_step(10 * steps);
}

// Four measured points; 2 and 3 slide to the right border (u = 500) as s goes from 0 to 1 and
// their weight reaches 0 before the end: two weighted points remain, H J drops to rank 4.
wvs::FeatureMeasurement fading(const Scene& scene, double s) {
  wvs::FeatureMeasurement m = near_reference(scene);
  m.measured.tail(4).setConstant(false);
  for (int i : {2, 3}) m.pixels(0, i) = (1.0 - s) * m.pixels(0, i) + s * 499.9;
  return m;
}

// Eight measured points; 4, 5 and 6 slide to the right border as s goes from 0 to 1, their weights
// reaching 0 before the end: five weighted points remain, L_q of rank <= 5, S well conditioned.
wvs::FeatureMeasurement three_fading(const Scene& scene, double s) {
  wvs::FeatureMeasurement m = near_reference(scene);
  for (int i : {4, 5, 6}) m.pixels(0, i) = (1.0 - s) * m.pixels(0, i) + s * 499.9;
  return m;
}

// The blend without its rank factor (LawOptions::blend_weight_* both 0): on S alone.
void blend_on_S_alone(wvs::InvariantLawOptions& options) {
  options.blend_weight_low = 0.0;
  options.blend_weight_high = 0.0;
}

}  // namespace

BOOST_AUTO_TEST_CASE(with_two_weighted_points_the_image_based_law_servos_the_four_dof_they_fix) {
  Scene scene;
  wvs::ImageBasedLawOptions options;
  options.full_diagnostics = false;  // the real-time minimum-norm solve
  const wvs::ImageBasedLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  wvs::FeatureMeasurement m = near_reference(scene);
  m.measured.tail(6).setConstant(false);
  const auto& out = law.compute(scene.camera, m, ws);
  BOOST_TEST(out.diagnostics.controlled_dof == 4);
  BOOST_TEST(static_cast<int>(out.diagnostics.mode) == static_cast<int>(wvs::LawMode::kDegraded));
  // The minimum-norm solution, by an SVD: v = -lambda (W L)^+ W (s - s*).
  Eigen::MatrixXd WL(4, 6);
  Eigen::VectorXd We(4);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d mi = scene.camera.intrinsics.normalized(m.pixels.col(i));
    const Eigen::Vector2d ms = scene.camera.intrinsics.normalized(scene.reference.pixels.col(i));
    WL.middleRows<2>(2 * i) = out.weights(i) * wvs::point_interaction_matrix(mi.x(), mi.y(), m.depths(i));
    We.segment<2>(2 * i) = out.weights(i) * (mi - ms);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(WL, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(wvs::kRankThreshold);
  // Gram-matrix solve against an SVD, condition ~1e2 on |v| ~ 0.01.
  WVS_CHECK_MATRIX_CLOSE(out.v_c, -options.lambda * svd.solve(We), 1e-12);

  // Degradation off: the paper's law stops there.
  wvs::set_degradation_off(options);
  const wvs::ImageBasedLaw paper(options, scene.reference);
  auto paper_ws = paper.make_workspace();
  BOOST_CHECK_THROW(paper.compute(scene.camera, m, paper_ws), wvs::InsufficientFeatures);
}

BOOST_AUTO_TEST_CASE(the_law_stops_below_minimum_weighted_points_and_refuses_a_minimum_below_one) {
  Scene scene;
  wvs::ImageBasedLawOptions options;
  options.minimum_weighted_points = 5;
  const wvs::ImageBasedLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  wvs::FeatureMeasurement m = near_reference(scene);
  m.measured.tail(4).setConstant(false);
  try {
    law.compute(scene.camera, m, ws);
    BOOST_ERROR("four weighted points accepted with minimum_weighted_points = 5");
  } catch (const wvs::InsufficientFeatures& e) {
    BOOST_TEST(e.needed() == 5);
    BOOST_TEST(e.got() == 4);
  }
  options.minimum_weighted_points = 0;
  try {
    wvs::ImageBasedLaw bad(options, scene.reference);
    BOOST_ERROR("minimum_weighted_points = 0 accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "minimum_weighted_points");
  }
  // No point at all carries weight: stopped whatever the minimum.
  options.minimum_weighted_points = 1;
  const wvs::ImageBasedLaw graceful(options, scene.reference);
  auto graceful_ws = graceful.make_workspace();
  m.measured.setConstant(false);
  BOOST_CHECK_THROW(graceful.compute(scene.camera, m, graceful_ws), wvs::InsufficientFeatures);
}

BOOST_AUTO_TEST_CASE(the_invariant_law_with_two_points_is_the_weighted_image_based_law) {
  Scene scene;
  wvs::FeatureMeasurement m = near_reference(scene);
  m.measured.tail(6).setConstant(false);
  for (const auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired}) {
    wvs::InvariantLawOptions options;
    options.interaction = interaction;
    const wvs::InvariantLaw invariant(options, scene.reference);
    auto ws = invariant.make_workspace();
    const auto& out = invariant.compute(scene.camera, m, ws);
    BOOST_TEST(static_cast<int>(out.diagnostics.mode) == static_cast<int>(wvs::LawMode::kImageBased));
    BOOST_TEST(out.diagnostics.invariant_blend == 0.0);
    BOOST_TEST(out.diagnostics.controlled_dof == 4);
    wvs::ImageBasedLawOptions image_options;
    image_options.interaction = interaction;
    const wvs::ImageBasedLaw image(image_options, scene.reference);
    auto image_ws = image.make_workspace();
    // The same task through the same solver.
    WVS_CHECK_MATRIX_CLOSE(out.v_c, image.compute(scene.camera, m, image_ws).v_c, 1e-15);
    BOOST_TEST(out.v_c.norm() > 1e-4);

    wvs::set_degradation_off(options);
    const wvs::InvariantLaw paper(options, scene.reference);
    auto paper_ws = paper.make_workspace();
    BOOST_CHECK_THROW(paper.compute(scene.camera, m, paper_ws), wvs::InsufficientFeatures);
  }
}

BOOST_AUTO_TEST_CASE(the_invariant_law_blends_continuously_into_the_image_based_law_as_S_degenerates) {
  Scene scene;
  wvs::InvariantLawOptions options;
  options.inverse = wvs::TaskInverse::kContinuous;  // continuous across the rank drop at the end too
  // The S factor alone: with the rank factor on, four of eight points measured give w_6 = 0 and
  // the law is image-based throughout (the test above on the rank factor).
  blend_on_S_alone(options);
  const wvs::InvariantLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  bool nominal = false, blended = false, image_based = false;
  const auto v_of_s = [&](double s) -> wvs::Vector6d {
    const auto& out = law.compute(scene.camera, fading(scene, s), ws);
    const auto mode = out.diagnostics.mode;
    nominal = nominal || mode == wvs::LawMode::kNominal || mode == wvs::LawMode::kDegraded;
    blended = blended || mode == wvs::LawMode::kBlended;
    image_based = image_based || mode == wvs::LawMode::kImageBased;
    return out.v_c;
  };
  const double ratio = continuity_ratio(v_of_s, 400);
  BOOST_TEST_MESSAGE("invariant blend: largest step ratio " << ratio);
  BOOST_TEST(ratio > 5.0);
  BOOST_TEST(nominal);
  BOOST_TEST(blended);
  BOOST_TEST(image_based);

  // Negative control: Mansard's inverse undamped spikes on the way (a subset of few points passes
  // near a singular configuration): the largest step no longer shrinks with the step (0.95).
  {
    wvs::InvariantLawOptions undamped = options;
    undamped.inverse_damping = 0.0;
    const wvs::InvariantLaw spiking(undamped, scene.reference);
    auto spiking_ws = spiking.make_workspace();
    const double undamped_ratio = continuity_ratio(
        [&](double s) -> wvs::Vector6d { return spiking.compute(scene.camera, fading(scene, s), spiking_ws).v_c; }, 400);
    BOOST_TEST_MESSAGE("invariant blend, undamped inverse: largest step ratio " << undamped_ratio);
    BOOST_TEST(undamped_ratio < 2.0);
  }

  // Negative control: the law of Section IV stops on the way.
  wvs::set_degradation_off(options);
  const wvs::InvariantLaw paper(options, scene.reference);
  auto paper_ws = paper.make_workspace();
  BOOST_CHECK_THROW(paper.compute(scene.camera, fading(scene, 1.0), paper_ws), wvs::Error);
}

BOOST_AUTO_TEST_CASE(the_continuous_inverse_keeps_the_image_based_law_continuous_where_the_pseudo_inverse_jumps) {
  Scene scene;
  for (const auto inverse : {wvs::TaskInverse::kContinuous, wvs::TaskInverse::kPseudo}) {
    wvs::ImageBasedLawOptions options;
    options.inverse = inverse;
    if (inverse == wvs::TaskInverse::kContinuous) {
      // Negative control: undamped, Mansard's inverse spikes where a subset of few points passes
      // near a singular configuration (ratio 0.15): the selective damping is what keeps it smooth.
      wvs::ImageBasedLawOptions undamped = options;
      undamped.inverse_damping = 0.0;
      const wvs::ImageBasedLaw spiking(undamped, scene.reference);
      auto spiking_ws = spiking.make_workspace();
      const double undamped_ratio = continuity_ratio(
          [&](double s) -> wvs::Vector6d { return spiking.compute(scene.camera, fading(scene, s), spiking_ws).v_c; },
          400);
      BOOST_TEST_MESSAGE("image-based law, continuous inverse undamped: largest step ratio " << undamped_ratio);
      BOOST_TEST(undamped_ratio < 2.0);
    }
    const wvs::ImageBasedLaw law(options, scene.reference);
    auto ws = law.make_workspace();
    const auto v_of_s = [&](double s) -> wvs::Vector6d { return law.compute(scene.camera, fading(scene, s), ws).v_c; };
    const double ratio = continuity_ratio(v_of_s, 400);
    BOOST_TEST_MESSAGE("image-based law, inverse " << static_cast<int>(inverse) << ": largest step ratio " << ratio);
    if (inverse == wvs::TaskInverse::kContinuous) {
      BOOST_TEST(ratio > 5.0);
    } else {
      BOOST_TEST(ratio < 2.0);  // negative control: (W L)^+ W jumps when the last of the two fading weights reaches 0
    }
  }
}

BOOST_AUTO_TEST_CASE(binary_weights_make_the_continuous_inverse_the_pseudo_inverse_law) {
  // Weighting off: W is 0/1, and L^(+W) = (W L)^+ = (W L)^+ W.
  Scene scene;
  wvs::FeatureMeasurement m = near_reference(scene);
  m.measured(3) = false;
  for (const bool invariant : {false, true}) {
    wvs::LawOptions options;
    options.weighting = false;
    wvs::LawOptions continuous = options;
    continuous.inverse = wvs::TaskInverse::kContinuous;
    continuous.inverse_damping = 0.0;  // Mansard's inverse exactly
    wvs::Vector6d v_pseudo, v_continuous;
    if (invariant) {
      const wvs::InvariantLaw a(options, scene.reference), b(continuous, scene.reference);
      auto wa = a.make_workspace();
      auto wb = b.make_workspace();
      v_pseudo = a.compute(scene.camera, m, wa).v_c;
      v_continuous = b.compute(scene.camera, m, wb).v_c;
    } else {
      wvs::ImageBasedLawOptions io, ic;
      static_cast<wvs::LawOptions&>(io) = options;
      static_cast<wvs::LawOptions&>(ic) = continuous;
      const wvs::ImageBasedLaw a(io, scene.reference), b(ic, scene.reference);
      auto wa = a.make_workspace();
      auto wb = b.make_workspace();
      v_pseudo = a.compute(scene.camera, m, wa).v_c;
      v_continuous = b.compute(scene.camera, m, wb).v_c;
    }
    // Eigendecomposition of G against the law's solve, |v| ~ 0.01, condition ~1e2-1e4.
    WVS_CHECK_MATRIX_CLOSE(v_continuous, v_pseudo, 1e-10);
    BOOST_TEST(v_pseudo.norm() > 1e-4);
  }
}

BOOST_AUTO_TEST_CASE(the_continuous_inverse_is_refused_with_C_fixed_or_with_eq_8) {
  Scene scene;
  wvs::ImageBasedLawOptions options;
  options.inverse = wvs::TaskInverse::kContinuous;
  options.gain_matrix = wvs::GainMatrix::kFixedAtReference;
  BOOST_CHECK_THROW(wvs::ImageBasedLaw(options, scene.reference), wvs::InvalidInput);
  options.gain_matrix = wvs::GainMatrix::kRecomputed;
  options.exact_weight_rate = true;
  BOOST_CHECK_THROW(wvs::ImageBasedLaw(options, scene.reference), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(the_invariant_law_hands_over_to_the_image_based_law_before_its_task_loses_rank) {
  Scene scene;
  const wvs::InvariantLawOptions options;
  const wvs::InvariantLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  bool degraded = false, blended = false;
  const auto v_of_s = [&](double s) -> wvs::Vector6d {
    const auto& out = law.compute(scene.camera, three_fading(scene, s), ws);
    degraded = degraded || out.diagnostics.mode == wvs::LawMode::kDegraded;
    blended = blended || out.diagnostics.mode == wvs::LawMode::kBlended;
    return out.v_c;
  };
  const double ratio = continuity_ratio(v_of_s, 400);
  BOOST_TEST_MESSAGE("rank-driven blend: largest step ratio " << ratio);
  BOOST_TEST(ratio > 5.0);  // continuous: about 10 (a jump gives about 1)
  BOOST_TEST(blended);
  BOOST_TEST(!degraded);  // the invariant law never runs on a task of rank < 6
  const auto& end = law.compute(scene.camera, three_fading(scene, 1.0), ws);
  BOOST_TEST(end.diagnostics.weighted_points == 5);
  BOOST_TEST(static_cast<int>(end.diagnostics.mode) == static_cast<int>(wvs::LawMode::kImageBased));
  BOOST_TEST(end.diagnostics.controlled_dof == 6);  // five points fix the six dof in the image

  // Negative control: blended on S alone, the law servos the rank-deficient invariant task.
  wvs::InvariantLawOptions on_S = options;
  blend_on_S_alone(on_S);
  const wvs::InvariantLaw law_on_S(on_S, scene.reference);
  auto ws_on_S = law_on_S.make_workspace();
  const auto& end_on_S = law_on_S.compute(scene.camera, three_fading(scene, 1.0), ws_on_S);
  BOOST_TEST(static_cast<int>(end_on_S.diagnostics.mode) == static_cast<int>(wvs::LawMode::kDegraded));
  BOOST_TEST(end_on_S.diagnostics.controlled_dof <= 5);  // 2n - 5 with n = 5
}

BOOST_AUTO_TEST_CASE(the_invariant_law_does_not_hand_back_to_an_invariant_task_of_three_points) {
  // Three well-spread points: S is well conditioned, but the three points define the space and
  // their q hardly move (L_q of rank <= 1), so the law stays the image-based one.
  Scene scene;
  wvs::FeatureMeasurement m = near_reference(scene);
  m.measured.setConstant(false);
  for (int i : {0, 1, 2}) m.measured(i) = true;
  const wvs::InvariantLawOptions options;
  const wvs::InvariantLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  const auto& out = law.compute(scene.camera, m, ws);
  BOOST_TEST(out.diagnostics.invariant_blend == 0.0);
  BOOST_TEST(out.diagnostics.controlled_dof == 6);
  // Negative control: on S alone the invariant law takes over, with a task of rank <= 1.
  wvs::InvariantLawOptions on_S = options;
  blend_on_S_alone(on_S);
  const wvs::InvariantLaw law_on_S(on_S, scene.reference);
  auto ws_on_S = law_on_S.make_workspace();
  const auto& out_on_S = law_on_S.compute(scene.camera, m, ws_on_S);
  BOOST_TEST(out_on_S.diagnostics.invariant_blend > 0.5);
  BOOST_TEST(out_on_S.diagnostics.rank <= 1);
}

BOOST_AUTO_TEST_CASE(a_bad_rank_band_of_the_blend_is_refused_by_name) {
  Scene scene;
  const auto refused = [&](double low, double high, const std::string& field) {
    wvs::InvariantLawOptions options;
    options.blend_weight_low = low;
    options.blend_weight_high = high;
    BOOST_CHECK_EXCEPTION(wvs::InvariantLaw(options, scene.reference), wvs::InvalidInput,
                          [&](const wvs::InvalidInput& e) { return e.field() == field; });
  };
  refused(-0.1, 0.1, "blend_weight_low");
  refused(0.2, 0.1, "blend_weight_high");
  refused(0.01, 1.5, "blend_weight_high");
  refused(std::nan(""), 0.1, "blend_weight_low");
  wvs::InvariantLawOptions fine;
  BOOST_CHECK_NO_THROW(wvs::InvariantLaw(fine, scene.reference));
}

namespace {

// The one image-based law the invariant law hands over to, built with these options on its own.
wvs::ImageBasedLaw image_based_law_of(const wvs::InvariantLawOptions& options, const Scene& scene,
                                      wvs::InteractionEstimate interaction) {
  wvs::ImageBasedLawOptions image_options;
  static_cast<wvs::LawOptions&>(image_options) = options;
  image_options.interaction = interaction;
  image_options.user_interaction.resize(0, 6);
  return wvs::ImageBasedLaw(image_options, scene.reference);
}

// Along three_fading, the blended law is beta v_invariant + (1 - beta) v_image_based, with
// v_invariant the law of Section IV (degradation off) and v_image_based `image` on its own, both
// with the same options: checks it at every step, and that the path is blended then image-based.
void check_blend_of_the_two_laws(const Scene& scene, const wvs::InvariantLawOptions& options,
                                 const wvs::ImageBasedLaw& image, const std::function<void(wvs::FeatureMeasurement&)>& edit) {
  const wvs::InvariantLaw law(options, scene.reference);
  wvs::InvariantLawOptions paper_options = options;
  wvs::set_degradation_off(paper_options);
  const wvs::InvariantLaw paper(paper_options, scene.reference);
  auto ws = law.make_workspace();
  auto paper_ws = paper.make_workspace();
  auto image_ws = image.make_workspace();
  bool blended = false, image_based = false;
  for (int k = 0; k <= 100; ++k) {
    wvs::FeatureMeasurement m = three_fading(scene, k / 100.0);
    edit(m);
    const auto& out = law.compute(scene.camera, m, ws);
    BOOST_REQUIRE(out.v_c.allFinite());
    const wvs::Vector6d v_image = image.compute(scene.camera, m, image_ws).v_c;
    const double beta = out.diagnostics.invariant_blend;
    if (out.diagnostics.mode == wvs::LawMode::kImageBased) {
      image_based = true;
      // The same law, the same workspace layout, the same solver: the same double.
      BOOST_CHECK_EQUAL((out.v_c - v_image).cwiseAbs().maxCoeff(), 0.0);
      BOOST_TEST(out.diagnostics.gain_condition_number == image_ws.output.diagnostics.gain_condition_number);
    } else if (out.diagnostics.mode == wvs::LawMode::kBlended) {
      blended = true;
      const wvs::Vector6d v_invariant = paper.compute(scene.camera, m, paper_ws).v_c;
      // v is linear in the terms (constant gain, no smooth start or saturation): a few roundings
      // of |v| < 1.
      WVS_CHECK_MATRIX_CLOSE(out.v_c, beta * v_invariant + (1.0 - beta) * v_image, 1e-14);
    }
  }
  BOOST_TEST(blended);
  BOOST_TEST(image_based);
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_user_defined_invariant_law_blends_into_the_image_based_law_without_reading_a_depth) {
  // interaction user: a constant L-hat of the invariant task (here W* L_q*), no depth measured
  // (NaN). The fallback reads none either: it is the image-based law with L-hat = L(s*, Z*).
  Scene scene;
  wvs::InvariantLawOptions desired;
  desired.interaction = wvs::InteractionEstimate::kDesired;
  wvs::InvariantLawOptions options;
  options.interaction = wvs::InteractionEstimate::kUserDefined;
  options.user_interaction = wvs::InvariantLaw(desired, scene.reference).WL_star();
  const wvs::ImageBasedLaw image = image_based_law_of(options, scene, wvs::InteractionEstimate::kDesired);
  check_blend_of_the_two_laws(scene, options, image, [](wvs::FeatureMeasurement& m) {
    m.depths.setConstant(std::numeric_limits<double>::quiet_NaN());
  });
}

BOOST_AUTO_TEST_CASE(the_fixed_gain_matrix_holds_in_the_image_based_fallback) {
  // gain_matrix fixed: the fallback uses C = (W* L*)^+ as the image-based law does, not C recomputed.
  Scene scene;
  wvs::InvariantLawOptions options;
  options.gain_matrix = wvs::GainMatrix::kFixedAtReference;
  const wvs::ImageBasedLaw image = image_based_law_of(options, scene, options.interaction);
  check_blend_of_the_two_laws(scene, options, image, [](wvs::FeatureMeasurement&) {});

  // Negative control: C recomputed is another twist where the image-based law takes over.
  const wvs::InvariantLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  const wvs::FeatureMeasurement end = three_fading(scene, 1.0);
  const auto& out = law.compute(scene.camera, end, ws);
  BOOST_REQUIRE(out.diagnostics.mode == wvs::LawMode::kImageBased);
  BOOST_TEST(out.diagnostics.gain_condition_number > 1.0);  // C W L-hat is not the identity
  wvs::InvariantLawOptions recomputed = options;
  recomputed.gain_matrix = wvs::GainMatrix::kRecomputed;
  const wvs::ImageBasedLaw image_recomputed = image_based_law_of(recomputed, scene, recomputed.interaction);
  auto recomputed_ws = image_recomputed.make_workspace();
  BOOST_TEST((out.v_c - image_recomputed.compute(scene.camera, end, recomputed_ws).v_c).norm() > 1e-6);
}

namespace {

// The eight points of the scene 10 to 24 pixels from the right border (u = 500) and spread in v,
// the reference's depths, at `d` pixels further in. For d = 0 every gamma_uv is below 1e-170 (the
// deepest, u = 476: f = 400), so that W L-hat's squares underflow and, before weights were
// rescaled, the law stopped there ("W L-hat is zero"); point 7 (u = 490) is exactly 0 either way.
wvs::FeatureMeasurement against_the_border(const Scene& scene, double d = 0.0) {
  auto m = wvs::FeatureMeasurement::of_size(8);
  m.measured.setConstant(true);
  for (int i = 0; i < 8; ++i)
    m.pixels.col(i) = Eigen::Vector2d(476.0 - d + 2.0 * (i % 3) + (i == 7 ? 12.0 : 0.0), 90.0 + 45.0 * i);
  m.depths = scene.reference.depths;
  return m;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_law_whose_weights_all_fade_keeps_servoing_the_points_in_view_by_their_ratios) {
  Scene scene;
  const wvs::FeatureMeasurement m = against_the_border(scene);
  wvs::ImageBasedLawOptions options;  // weighted, graceful, C recomputed
  double largest = 0.0;
  for (int i = 0; i < 8; ++i)
    largest = std::max(largest, wvs::point_weight(m.pixels.col(i), scene.camera.bounds, options.shape));
  BOOST_TEST(largest * largest == 0.0);  // G = (W L)^T (W L) would be 0
  // v = -lambda (W L)^+ W (s - s*) with W_i = exp(-(f_i - f_min)), the ratios of the bell, by an SVD.
  long double f_min = std::numeric_limits<long double>::infinity();
  for (int i = 0; i < 8; ++i) f_min = std::min(f_min, wvs::test::bell_exponent_44(m.pixels.col(i)));
  Eigen::MatrixXd WL(16, 6);
  Eigen::VectorXd We(16);
  for (int i = 0; i < 8; ++i) {
    const double w = static_cast<double>(std::exp(-(wvs::test::bell_exponent_44(m.pixels.col(i)) - f_min)));
    const Eigen::Vector2d mi = scene.camera.intrinsics.normalized(m.pixels.col(i));
    const Eigen::Vector2d ms = scene.camera.intrinsics.normalized(scene.reference.pixels.col(i));
    WL.middleRows<2>(2 * i) = w * wvs::point_interaction_matrix(mi.x(), mi.y(), m.depths(i));
    We.segment<2>(2 * i) = w * (mi - ms);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(WL, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(wvs::kRankThreshold);
  const wvs::Vector6d expected = -options.lambda * svd.solve(We);
  for (const wvs::PointKernel kernel : {wvs::PointKernel::kAuto, wvs::PointKernel::kReference}) {
    options.point_kernel = kernel;
    const wvs::ImageBasedLaw law(options, scene.reference);
    auto ws = law.make_workspace();
    const auto& out = law.compute(scene.camera, m, ws);
    BOOST_TEST(out.diagnostics.weight_log_scale > 0.0);
    BOOST_TEST(out.diagnostics.weighted_points >= 6);
    BOOST_TEST(out.weights(7) == 0.0);  // 12 px further out: beyond 700 of the deepest point's exponent
    // 1e-9 relative: the law solves the normal equations G = A^T A (task.cpp) where the SVD does
    // not, so its error grows with cond(W L-hat)^2, here dominated by the three points at u = 476
    // (the others weigh e^-197 and less); the weights themselves agree to a few ulps (std::exp in
    // both, the exponents to 1e-15 relative).
    WVS_CHECK_MATRIX_CLOSE(out.v_c, expected, 1e-9 * expected.norm());
  }
  // The invariant law (its weights redistributed by Eq. 10) servos them too, through its fallback.
  {
    const wvs::InvariantLaw law(wvs::InvariantLawOptions{}, scene.reference);
    auto ws = law.make_workspace();
    const auto& out = law.compute(scene.camera, m, ws);
    BOOST_TEST(out.diagnostics.weight_log_scale > 0.0);
    BOOST_TEST(out.v_c.allFinite());
    BOOST_TEST(out.v_c.norm() > 0.0);
  }
  // Negative controls: the laws whose twist a common factor on W changes keep the weights as they
  // are (C fixed: e = C* W (s - s*); the continuous inverse: the weights are its activations), and
  // have let go there: they stop, or their twist is nothing.
  wvs::ImageBasedLawOptions fixed;
  fixed.gain_matrix = wvs::GainMatrix::kFixedAtReference;
  wvs::ImageBasedLawOptions continuous;
  continuous.inverse = wvs::TaskInverse::kContinuous;
  for (const auto& o : {fixed, continuous}) {
    const wvs::ImageBasedLaw law(o, scene.reference);
    auto ws = law.make_workspace();
    try {
      const auto& out = law.compute(scene.camera, m, ws);
      BOOST_TEST(out.diagnostics.weight_log_scale == 0.0);
      BOOST_TEST(out.v_c.norm() < 1e-12 * expected.norm());
    } catch (const wvs::Error& e) {
      BOOST_TEST_MESSAGE("stops: " << e.what());
    }
  }
}

BOOST_AUTO_TEST_CASE(the_law_stays_continuous_where_its_weights_start_being_rescaled) {
  // The points move in from the border across the switch (the deepest weight crossing exp(-69), at
  // about 35 px, d = 10.6): the twist is continuous, as the bell's ratios are (ratio about 10).
  Scene scene;
  const wvs::ImageBasedLawOptions options;
  const wvs::ImageBasedLaw law(options, scene.reference);
  auto ws = law.make_workspace();
  int rescaled = 0;
  const auto v_of_s = [&](double s) {
    const auto& out = law.compute(scene.camera, against_the_border(scene, 14.0 * s), ws);
    if (out.diagnostics.weight_log_scale > 0.0) ++rescaled;
    return wvs::Vector6d(out.v_c);
  };
  BOOST_TEST(continuity_ratio(v_of_s, 50) > 5.0);
  BOOST_TEST(rescaled > 0);
  BOOST_TEST(rescaled < 50 + 500 + 2);  // some steps of the path are not rescaled
}

BOOST_AUTO_TEST_SUITE_END()  // graceful_degradation_test
