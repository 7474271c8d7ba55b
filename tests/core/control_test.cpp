// The control options of control.hpp (adaptive gain, smooth start, saturation, dof mask) and the
// user-defined L-hat, on both laws: each checked against its defining property, with a negative
// control where one makes sense. Agreement with ViSP itself is tests/visp/visp_agreement_test.cpp;
// continuity in closed loop is tests/simulation/simulator_test.cpp.
#include <boost/test/unit_test.hpp>
#include <Eigen/SVD>
#include <cmath>

#include "../scene.hpp"
#include "wvs/control.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"

BOOST_AUTO_TEST_SUITE(control_test)

using namespace wvs;

namespace {

struct Setup {
  Camera camera = test::paper_camera();
  Eigen::Matrix3Xd o_P = test::non_planar_object();
  ReferenceFeatures reference = test::reference_features(camera, test::reference_pose(), o_P);
  FeatureMeasurement measurement = FeatureMeasurement::of_size(8);
  Setup() {
    Pose cMo = test::reference_pose();
    cMo.t += Eigen::Vector3d(0.03, -0.02, 0.05);
    cMo = integrate_camera_twist(cMo, (Vector6d() << 0, 0, 0, 0.05, -0.04, 0.1).finished(), 1.0);
    test::measure(camera, cMo, o_P, measurement);
  }
};

Vector6d image_twist(const ImageBasedLawOptions& options, const Setup& s, double t = 0.0,
                     const std::optional<Vector6d>& initial = std::nullopt) {
  const ImageBasedLaw law(options, s.reference);
  auto ws = law.make_workspace();
  ws.control.t = t;
  ws.control.initial = initial;
  return law.compute(s.camera, s.measurement, ws).v_c;
}

}  // namespace

BOOST_AUTO_TEST_CASE(adaptive_gain_meets_its_three_conditions) {
  const AdaptiveGain gain{4.0, 0.4, 30.0};
  // lambda(0) = a + c exactly in floating point for these values.
  BOOST_TEST(gain(0.0) == 4.0);
  // exp(-b x) < 1e-300 at x = 1e3 (b = 30 / 3.6): the gain at infinity to rounding.
  BOOST_TEST(std::fabs(gain(1e3) - 0.4) <= 1e-15);
  // ViSP's b = lambda'(0) / a: the slope at zero is -slope_at_zero (the gain falls with ||e||).
  // Central difference, step cbrt(eps) ~ 6e-6: error ~ h^2 |lambda'''| = 4e-11 * 2.1e3.
  const double h = 6e-6;
  const double slope = (gain(h) - gain(-h)) / (2.0 * h);
  BOOST_TEST(std::fabs(slope + 30.0) <= 1e-6);
  // Decreasing between the two gains.
  BOOST_TEST(gain(0.05) < gain(0.01));
  BOOST_TEST(gain(0.05) > 0.4);
  // a = 0: a constant gain whatever the slope (ViSP's initStandard sets b = 0).
  BOOST_TEST(AdaptiveGain({0.5, 0.5, 30.0})(10.0) == 0.5);
}

BOOST_AUTO_TEST_CASE(adaptive_gain_is_evaluated_at_the_infinity_norm_of_the_task_error) {
  const Setup s;
  ImageBasedLawOptions options;
  options.weighting = false;
  const ImageBasedLaw law(options, s.reference);
  auto ws = law.make_workspace();
  const LawOutput constant = law.compute(s.camera, s.measurement, ws);
  const AdaptiveGain gain{4.0, 0.4, 30.0};
  options.control.adaptive_gain = gain;
  const ImageBasedLaw adaptive_law(options, s.reference);
  auto ws_adaptive = adaptive_law.make_workspace();
  const LawOutput& adaptive = adaptive_law.compute(s.camera, s.measurement, ws_adaptive);
  const double expected = gain(constant.task_error.lpNorm<Eigen::Infinity>());
  BOOST_TEST(adaptive.diagnostics.gain == expected);
  // Same direction, scaled by lambda(x) / 0.5: the gain multiplies -e. 4 eps relative.
  WVS_CHECK_MATRIX_CLOSE(adaptive.v_c, constant.v_c * (expected / 0.5), 4e-16 * constant.v_c.norm() * expected / 0.5);
  // Negative control: the euclidean norm gives another gain (the norms differ here).
  BOOST_TEST(std::fabs(gain(constant.task_error.norm()) - expected) > 1e-3);
}

BOOST_AUTO_TEST_CASE(smooth_start_removes_the_initial_twist_and_decays_at_rate_mu) {
  const Setup s;
  ImageBasedLawOptions options;
  const Vector6d plain = image_twist(options, s);
  options.control.smooth_start = SmoothStart{4.0};
  // At t = 0 the twist is zero: the initial value is taken there and removed whole.
  const Vector6d at_zero = image_twist(options, s, 0.0);
  BOOST_TEST(at_zero.cwiseAbs().maxCoeff() <= 1e-17);
  // With the same image at t and d(0) = e (C recomputed, same image): v = v_plain (1 - exp(-mu t)).
  const Vector6d d0 = plain / -options.lambda;
  for (double t : {0.1, 0.5, 2.0}) {
    const Vector6d v = image_twist(options, s, t, d0);
    // A few eps of |v_plain|: two products and a sum.
    WVS_CHECK_MATRIX_CLOSE(v, plain * (1.0 - std::exp(-4.0 * t)), 1e-15 * plain.norm());
  }
  // The initial value passed in is the one used: twice d(0), twice the decaying term.
  const Vector6d doubled = image_twist(options, s, 0.5, 2.0 * d0);
  WVS_CHECK_MATRIX_CLOSE(doubled, plain * (1.0 - 2.0 * std::exp(-2.0)), 1e-15 * plain.norm());
  BOOST_TEST((doubled - plain * (1.0 - std::exp(-2.0))).norm() > 0.1 * plain.norm());
}

BOOST_AUTO_TEST_CASE(smooth_start_refuses_a_time_that_is_not_finite_and_non_negative) {
  const Setup s;
  ImageBasedLawOptions options;
  options.control.smooth_start = SmoothStart{};
  for (double t : {-0.1, std::nan("")}) {
    try {
      image_twist(options, s, t);
      BOOST_FAIL("no error for t = " << t);
    } catch (const InvalidInput& e) {
      BOOST_TEST(e.field() == "t");
    }
  }
}

BOOST_AUTO_TEST_CASE(saturation_scales_the_whole_twist_so_every_component_is_within_its_bound) {
  const Setup s;
  ImageBasedLawOptions options;
  const Vector6d plain = image_twist(options, s);
  Vector6d bound = plain.cwiseAbs() * 2.0;
  bound(2) = 0.25 * std::fabs(plain(2));  // vz must shrink 4 times
  bound(4) = 0.5 * std::fabs(plain(4));   // wy 2 times: the smaller factor wins
  options.control.max_velocity = bound;
  const ImageBasedLaw law(options, s.reference);
  auto ws = law.make_workspace();
  const LawOutput& out = law.compute(s.camera, s.measurement, ws);
  BOOST_TEST(out.diagnostics.saturation_scale == 0.25);
  WVS_CHECK_MATRIX_CLOSE(out.v_c, 0.25 * plain, 1e-16 * plain.norm());  // one product
  BOOST_TEST((out.v_c.cwiseAbs().array() <= bound.array()).all());
  // Within bounds: untouched, scale 1.
  options.control.max_velocity = plain.cwiseAbs() * 1.01;
  BOOST_TEST(image_twist(options, s) == plain);
  // Negative control: clamping each component instead changes the direction.
  const Vector6d clamped = plain.cwiseMax(-bound).cwiseMin(bound);
  BOOST_TEST(std::fabs(clamped.normalized().dot(plain.normalized())) < 1.0 - 1e-6);
}

BOOST_AUTO_TEST_CASE(dof_mask_gives_zero_twist_on_the_dof_left_out_and_least_squares_on_the_others) {
  const Setup s;
  DofMask dof;
  dof << true, true, false, true, true, false;  // no vz, no wz
  for (bool weighting : {false, true})
    for (bool full : {false, true}) {
      ImageBasedLawOptions options;
      options.weighting = weighting;
      options.full_diagnostics = full;
      const ImageBasedLaw plain_law(options, s.reference);
      auto ws = plain_law.make_workspace();
      plain_law.compute(s.camera, s.measurement, ws);
      // The task on the four controlled columns of W L-hat, by SVD.
      Eigen::MatrixXd A(ws.WL_hat().rows(), 4);
      A << ws.WL_hat().col(0), ws.WL_hat().col(1), ws.WL_hat().col(3), ws.WL_hat().col(4);
      const Eigen::VectorXd x =
          Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeThinU | Eigen::ComputeThinV).solve(ws.weighted_error());
      Vector6d expected;
      expected << -0.5 * x(0), -0.5 * x(1), 0.0, -0.5 * x(2), -0.5 * x(3), 0.0;
      options.control.controlled_dof = dof;
      const Vector6d v = image_twist(options, s);
      BOOST_TEST(v(2) == 0.0);
      BOOST_TEST(v(5) == 0.0);
      // Normal equations against an SVD: cond(A)^2 eps relative, cond ~ 30.
      WVS_CHECK_MATRIX_CLOSE(v, expected, 1e-12 * expected.norm());
      // Negative control: the full law's controlled components are not these.
      BOOST_TEST((ws.output.v_c - expected).norm() > 1e-3 * expected.norm());
    }
}

BOOST_AUTO_TEST_CASE(dof_mask_with_the_fixed_gain_matrix_solves_the_controlled_dof_only) {
  const Setup s;
  DofMask dof;
  dof << true, true, true, false, false, true;
  ImageBasedLawOptions options;
  options.gain_matrix = GainMatrix::kFixedAtReference;
  options.control.controlled_dof = dof;
  const ImageBasedLaw law(options, s.reference);
  auto ws = law.make_workspace();
  const Vector6d v = law.compute(s.camera, s.measurement, ws).v_c;
  BOOST_TEST(v(3) == 0.0);
  BOOST_TEST(v(4) == 0.0);
  // C = (W* L* S)^+ has zero rows on the dof left out, and (C W L S) v = -lambda C W (s - s*)
  // on the controlled ones: the residual of the 4 x 4 system is zero to rounding.
  const Eigen::VectorXd Cb = law.C_star() * ws.weighted_error();
  const Eigen::MatrixXd CAS = law.C_star() * ws.WL_hat() * dof.cast<double>().matrix().asDiagonal();
  const Eigen::VectorXd residual = CAS * v + 0.5 * Cb;
  BOOST_TEST(law.C_star().row(3).norm() == 0.0);
  BOOST_TEST(residual.norm() <= 1e-12 * Cb.norm());  // an LU of a 6 x 6, cond ~ 10
  BOOST_TEST(v.norm() > 0.0);
}

BOOST_AUTO_TEST_CASE(user_defined_interaction_matrix_equal_to_the_desired_one_gives_the_desired_law) {
  const Setup s;
  for (bool weighting : {false, true}) {
    ImageBasedLawOptions desired;
    desired.weighting = weighting;
    desired.interaction = InteractionEstimate::kDesired;
    // L* unweighted: the law weights the user's rows itself.
    ImageBasedLawOptions unweighted = desired;
    unweighted.weighting = false;
    ImageBasedLawOptions user = desired;
    user.interaction = InteractionEstimate::kUserDefined;
    user.user_interaction = ImageBasedLaw(unweighted, s.reference).WL_star();
    FeatureMeasurement no_depth = s.measurement;
    no_depth.depths.setConstant(std::nan(""));  // not read with a user-defined L-hat
    const ImageBasedLaw law(user, s.reference);
    auto ws = law.make_workspace();
    const Vector6d v_user = law.compute(s.camera, no_depth, ws).v_c;
    // L-hat desired runs the vectorised per-point kernel, a user-defined L-hat the scalar loop
    // (detail/image_point_kernel.hpp): the same W L-hat, its Gram matrix summed in another order,
    // so equal to rounding times cond(G) (< 1e3 here): 1e-12 relative.
    const Vector6d v_desired = image_twist(desired, s);
    WVS_CHECK_MATRIX_CLOSE(v_user, v_desired, 1e-12 * v_desired.norm());
    // Negative control: another L-hat, another twist.
    user.user_interaction *= 1.1;
    BOOST_TEST((image_twist(user, s) - v_user).norm() > 1e-3 * v_user.norm());
  }
}

BOOST_AUTO_TEST_CASE(invariant_law_applies_the_same_options) {
  const Setup s;
  InvariantLawOptions options;
  const InvariantLaw plain_law(options, s.reference);
  auto plain_ws = plain_law.make_workspace();
  const LawOutput plain = plain_law.compute(s.camera, s.measurement, plain_ws);

  options.control.adaptive_gain = AdaptiveGain{4.0, 0.4, 30.0};
  options.control.max_velocity = plain.v_c.cwiseAbs() * 2.0;
  const InvariantLaw law(options, s.reference);
  auto ws = law.make_workspace();
  const LawOutput& out = law.compute(s.camera, s.measurement, ws);
  const double gain = (*options.control.adaptive_gain)(plain.task_error.lpNorm<Eigen::Infinity>());
  BOOST_TEST(out.diagnostics.gain == gain);
  const double scale = saturation_scale(plain.v_c * (gain / 0.5), *options.control.max_velocity);
  BOOST_TEST(scale < 1.0);  // lambda(x) ~ 4 > 2 * 0.5: the bound is reached
  BOOST_TEST(out.diagnostics.saturation_scale == scale);
  WVS_CHECK_MATRIX_CLOSE(out.v_c, plain.v_c * (gain / 0.5) * scale, 1e-15 * plain.v_c.norm() * gain / 0.5);

  InvariantLawOptions masked;
  masked.control.controlled_dof << false, true, true, true, true, true;
  const InvariantLaw masked_law(masked, s.reference);
  auto masked_ws = masked_law.make_workspace();
  BOOST_TEST(masked_law.compute(s.camera, s.measurement, masked_ws).v_c(0) == 0.0);

  InvariantLawOptions smooth;
  smooth.control.smooth_start = SmoothStart{};
  const InvariantLaw smooth_law(smooth, s.reference);
  auto smooth_ws = smooth_law.make_workspace();
  BOOST_TEST(smooth_law.compute(s.camera, s.measurement, smooth_ws).v_c.cwiseAbs().maxCoeff() <= 1e-17);
  BOOST_TEST(smooth_ws.control.initial.has_value());
}

BOOST_AUTO_TEST_CASE(nonsense_control_options_are_refused_naming_the_field) {
  const Setup s;
  const auto field_of = [&](const ImageBasedLawOptions& options) -> std::string {
    try {
      const ImageBasedLaw law(options, s.reference);
    } catch (const InvalidInput& e) {
      return e.field();
    }
    return "accepted";
  };
  ImageBasedLawOptions o;
  o.control.adaptive_gain = AdaptiveGain{0.0, 0.4, 30.0};
  BOOST_TEST(field_of(o) == "lambda.at_zero");
  o.control.adaptive_gain = AdaptiveGain{0.4, 4.0, 30.0};
  BOOST_TEST(field_of(o) == "lambda.at_infinity");
  o.control.adaptive_gain = AdaptiveGain{4.0, 0.4, -1.0};
  BOOST_TEST(field_of(o) == "lambda.slope_at_zero");
  o = {};
  o.control.smooth_start = SmoothStart{0.0};
  BOOST_TEST(field_of(o) == "smooth_start.mu");
  o = {};
  o.control.max_velocity = Vector6d::Ones();
  (*o.control.max_velocity)(3) = std::nan("");
  BOOST_TEST(field_of(o) == "max_velocity[3]");
  (*o.control.max_velocity)(3) = 0.0;
  BOOST_TEST(field_of(o) == "max_velocity[3]");
  o = {};
  o.control.controlled_dof.setConstant(false);
  BOOST_TEST(field_of(o) == "controlled_dof");
  o = {};
  o.interaction = InteractionEstimate::kUserDefined;
  BOOST_TEST(field_of(o) == "user_interaction");  // missing
  o.user_interaction = MatrixX6d::Zero(4, 6);
  BOOST_TEST(field_of(o) == "user_interaction");  // 4 rows, not 16
  o.user_interaction = MatrixX6d::Zero(16, 6);
  o.user_interaction(3, 2) = std::nan("");
  BOOST_TEST(field_of(o) == "user_interaction[3][2]");
  o.interaction = InteractionEstimate::kCurrent;
  o.user_interaction = MatrixX6d::Zero(16, 6);
  BOOST_TEST(field_of(o) == "user_interaction");  // given and not used
  o = {};
  BOOST_TEST(field_of(o) == "accepted");
}

BOOST_AUTO_TEST_SUITE_END()  // control_test
