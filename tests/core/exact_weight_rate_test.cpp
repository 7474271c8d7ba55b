// Tests of ImageBasedLawOptions::exact_weight_rate: the law of Eq. (8), which keeps the term
// C W-dot (s - s*) that Eq. (9) drops.
#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "../scene.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/weight.hpp"

BOOST_AUTO_TEST_SUITE(exact_weight_rate_test)

namespace {

using wvs::test::measure;

// The object shifted towards the right border: its points sit where the weights change fast
// (u from about 340 to 460 pixels of 500).
wvs::Pose near_border_pose() {
  return wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.25, 0.02, 1.05), Eigen::Vector3d(0.02, 0.04, 0.1));
}

struct Setup {
  wvs::Camera camera = wvs::test::paper_camera();
  Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  wvs::Pose cdMo = wvs::test::reference_pose();
  wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, cdMo, o_P);
};

wvs::ImageBasedLawOptions options(bool exact, wvs::GainMatrix gain = wvs::GainMatrix::kRecomputed) {
  wvs::ImageBasedLawOptions o;
  o.lambda = 0.7;
  o.exact_weight_rate = exact;
  o.gain_matrix = gain;
  return o;
}

wvs::Vector6d velocity(const wvs::ImageBasedLaw& law, const wvs::Camera& camera, const wvs::FeatureMeasurement& m) {
  auto ws = law.make_workspace();
  return law.compute(camera, m, ws).v_c;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(exact_weight_rate)

BOOST_AUTO_TEST_CASE(the_workspace_holds_D_only_when_the_law_uses_it) {
  // D (2n x 6) serves Eq. (8) only: exact weight rate with weighting on.
  Setup s;
  for (const bool exact : {false, true})
    for (const bool weighting : {false, true}) {
      wvs::ImageBasedLawOptions o = options(exact);
      o.weighting = weighting;
      const wvs::ImageBasedLaw law(o, s.reference);
      auto ws = law.make_workspace();
      BOOST_TEST_CONTEXT("exact " << exact << " weighting " << weighting) {
        BOOST_TEST(ws.weight_rate().rows() == (exact && weighting ? 16 : 0));
        auto m = wvs::FeatureMeasurement::of_size(8);
        measure(s.camera, near_border_pose(), s.o_P, m);
        BOOST_TEST(law.compute(s.camera, m, ws).v_c.allFinite());
      }
    }
}

BOOST_AUTO_TEST_CASE(reduces_to_eq_9_when_every_weight_is_flat) {
  // Image bounds so wide that the object sits at the centre of a flat bell: every gradient of
  // gamma_uv is below 1e-20, so D = 0 and Eq. (8) is Eq. (9).
  Setup s;
  s.camera.bounds = {250.0 - 1e5, 250.0 + 1e5, 250.0 - 1e5, 250.0 + 1e5};
  s.reference = wvs::test::reference_features(s.camera, s.cdMo, s.o_P);
  const wvs::ImageBasedLaw eq9(options(false), s.reference), eq8(options(true), s.reference);
  auto m = wvs::FeatureMeasurement::of_size(8);
  measure(s.camera, near_border_pose(), s.o_P, m);
  const wvs::Vector6d v9 = velocity(eq9, s.camera, m), v8 = velocity(eq8, s.camera, m);
  // Tolerance: rounding of two solves of a 16 x 6 system with condition number ~1e2.
  WVS_CHECK_MATRIX_CLOSE(v8, v9, 1e-12 * v9.norm());
  BOOST_TEST(v9.norm() > 0.01);  // a real error to correct, not a trivial zero
}

BOOST_AUTO_TEST_CASE(changes_nothing_without_weighting) {
  Setup s;
  auto o9 = options(false), o8 = options(true);
  o9.weighting = o8.weighting = false;
  const wvs::ImageBasedLaw eq9(o9, s.reference), eq8(o8, s.reference);
  auto m = wvs::FeatureMeasurement::of_size(8);
  measure(s.camera, near_border_pose(), s.o_P, m);
  const wvs::Vector6d v9 = velocity(eq9, s.camera, m), v8 = velocity(eq8, s.camera, m);
  // Exactly the same code path: W is constant, so no D is built.
  BOOST_TEST((v8 - v9).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(differs_from_eq_9_where_the_weights_change) {
  Setup s;
  const wvs::ImageBasedLaw eq9(options(false), s.reference), eq8(options(true), s.reference);
  auto m = wvs::FeatureMeasurement::of_size(8);
  measure(s.camera, near_border_pose(), s.o_P, m);
  const wvs::Vector6d v9 = velocity(eq9, s.camera, m), v8 = velocity(eq8, s.camera, m);
  BOOST_TEST_MESSAGE("|v8 - v9| / |v9| = " << (v8 - v9).norm() / v9.norm());
  // Points 80 to 160 pixels from the border move the weights by several percent per unit motion.
  BOOST_TEST((v8 - v9).norm() > 1e-3 * v9.norm());
}

BOOST_AUTO_TEST_CASE(D_v_is_the_finite_difference_of_the_weights_along_the_motion) {
  Setup s;
  const wvs::ImageBasedLaw law(options(true), s.reference);
  const wvs::Pose cMo = near_border_pose();
  auto m = wvs::FeatureMeasurement::of_size(8);
  measure(s.camera, cMo, s.o_P, m);
  auto ws = law.make_workspace();
  law.compute(s.camera, m, ws);

  std::mt19937 rng(7);
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());  // s
  for (int trial = 0; trial < 5; ++trial) {
    const wvs::Vector6d v = wvs::test::random_twist(rng, 0.2);
    auto weights_at = [&](double dt) {
      auto moved = wvs::FeatureMeasurement::of_size(8);
      measure(s.camera, wvs::integrate_camera_twist(cMo, v, dt), s.o_P, moved);
      Eigen::VectorXd w(8);
      for (int i = 0; i < 8; ++i) w(i) = wvs::point_weight(moved.pixels.col(i), s.camera.bounds, law.options().shape);
      return w;
    };
    const Eigen::VectorXd w_dot = (weights_at(h) - weights_at(-h)) / (2.0 * h);
    Eigen::VectorXd expected(16);
    for (int i = 0; i < 8; ++i) expected.segment<2>(2 * i) = w_dot(i) * ws.output.feature_error.segment<2>(2 * i);
    const Eigen::VectorXd D_v = ws.weight_rate() * v;
    // Tolerance: central difference, truncation O(h^2) times third derivatives of gamma along
    // the motion, rounding eps / h of the weights; ~1e-8 of the term's size.
    WVS_CHECK_MATRIX_CLOSE(D_v, expected, 1e-7 * std::max(1.0, expected.norm()));
    BOOST_TEST(expected.norm() > 1e-4);  // the weights do change along this motion
  }
}

BOOST_AUTO_TEST_CASE(solves_eq_8_for_both_choices_of_C) {
  Setup s;
  for (const auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference}) {
    const wvs::ImageBasedLaw law(options(true, gain), s.reference);
    auto m = wvs::FeatureMeasurement::of_size(8);
    measure(s.camera, near_border_pose(), s.o_P, m);
    auto ws = law.make_workspace();
    const wvs::LawOutput& out = law.compute(s.camera, m, ws);
    // C independently: (W L-hat)^+ now, or (W* L*)^+ at the reference pose.
    Eigen::MatrixXd C;
    if (gain == wvs::GainMatrix::kRecomputed) {
      C = Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(ws.WL_hat()), Eigen::ComputeThinU | Eigen::ComputeThinV)
              .solve(Eigen::MatrixXd::Identity(16, 16));
    } else {
      auto at_ref = wvs::FeatureMeasurement::of_size(8);
      measure(s.camera, s.cdMo, s.o_P, at_ref);
      const wvs::ImageBasedLaw plain(options(false, gain), s.reference);
      auto ws_ref = plain.make_workspace();
      plain.compute(s.camera, at_ref, ws_ref);
      C = Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(ws_ref.WL_hat()), Eigen::ComputeThinU | Eigen::ComputeThinV)
              .solve(Eigen::MatrixXd::Identity(16, 16));
    }
    // Eq. (6)-(7) with W-dot (s - s*) = D v: C W L-hat v + C D v = -lambda e.
    const Eigen::VectorXd lhs = C * (ws.WL_hat() + ws.weight_rate()) * out.v_c;
    const Eigen::VectorXd rhs = -law.options().lambda * (C * ws.weighted_error());
    // Tolerance: two least-squares solves of a well-conditioned 16 x 6 system.
    WVS_CHECK_MATRIX_CLOSE(lhs, rhs, 1e-10 * rhs.norm());
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE_END()  // exact_weight_rate_test
