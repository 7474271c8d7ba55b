// Tests of wvs/image_based_law.hpp: the weighted image-based law of Eq. (4)-(9).
#include "wvs/image_based_law.hpp"

#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>
#include <utility>

#include "../scene.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"

BOOST_AUTO_TEST_SUITE(image_based_law_test)

namespace {

using wvs::test::measure;

struct Scene {
  wvs::Camera camera = wvs::test::paper_camera();
  Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  wvs::Pose cdMo = wvs::test::reference_pose();
  wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, cdMo, o_P);
};

wvs::ImageBasedLawOptions options(bool weighting, wvs::InteractionEstimate interaction) {
  wvs::ImageBasedLawOptions o;
  o.weighting = weighting;
  o.interaction = interaction;
  return o;
}

// The classic law computed independently: v = -lambda L-hat^+ (s - s*) on the measured points,
// with a JacobiSVD pseudo-inverse, as ViSP's vpServo does.
wvs::Vector6d classic_law(const Scene& scene, const wvs::FeatureMeasurement& m, wvs::InteractionEstimate interaction,
                          double lambda) {
  std::vector<int> visible;
  for (int i = 0; i < m.measured.size(); ++i)
    if (m.measured(i)) visible.push_back(i);
  const int k = static_cast<int>(visible.size());
  Eigen::MatrixXd L(2 * k, 6);
  Eigen::VectorXd e(2 * k);
  for (int j = 0; j < k; ++j) {
    const int i = visible[j];
    const Eigen::Vector2d mi = scene.camera.intrinsics.normalized(m.pixels.col(i));
    const Eigen::Vector2d ms = scene.reference.camera.intrinsics.normalized(scene.reference.pixels.col(i));
    const wvs::Matrix26d Lc = wvs::point_interaction_matrix(mi.x(), mi.y(), m.depths(i));
    const wvs::Matrix26d Ld = wvs::point_interaction_matrix(ms.x(), ms.y(), scene.reference.depths(i));
    L.middleRows<2>(2 * j) = interaction == wvs::InteractionEstimate::kCurrent   ? Lc
                             : interaction == wvs::InteractionEstimate::kDesired ? Ld
                                                                                 : wvs::Matrix26d(0.5 * (Lc + Ld));
    e.segment<2>(2 * j) = mi - ms;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(L, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return -lambda * svd.solve(e);
}

}  // namespace

BOOST_AUTO_TEST_CASE(weighting_off_is_the_classic_law_minus_lambda_L_pseudo_inverse_e) {
  Scene scene;
  std::mt19937 rng(2);
  for (auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired,
                           wvs::InteractionEstimate::kMean}) {
    for (bool full : {true, false}) {
      auto o = options(false, interaction);
      o.full_diagnostics = full;
      const wvs::ImageBasedLaw law(o, scene.reference);
      auto ws = law.make_workspace();
      auto m = wvs::FeatureMeasurement::of_size(law.size());
      for (int k = 0; k < 10; ++k) {
        const wvs::Pose cMo = wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.15), 1.0);
        measure(scene.camera, cMo, scene.o_P, m);
        if (m.measured.count() < 4) continue;
        const auto& out = law.compute(scene.camera, m, ws);
        // Normal equations against an SVD: cond(L)^2 eps ~ 1e-12 relative on |v| ~ 0.1.
        WVS_CHECK_MATRIX_CLOSE(out.v_c, classic_law(scene, m, interaction, o.lambda), 1e-11);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(velocity_is_zero_at_the_reference_pose_with_and_without_weights) {
  Scene scene;
  for (bool weighting : {true, false}) {
    const wvs::ImageBasedLaw law(options(weighting, wvs::InteractionEstimate::kCurrent), scene.reference);
    auto ws = law.make_workspace();
    auto m = wvs::FeatureMeasurement::of_size(law.size());
    measure(scene.camera, scene.cdMo, scene.o_P, m);
    const auto& out = law.compute(scene.camera, m, ws);
    // s = s* exactly (the same projection), so e = 0 and v = 0 up to rounding of the projection.
    BOOST_CHECK_SMALL(out.v_c.norm(), 1e-13);
    BOOST_CHECK_EQUAL(out.diagnostics.rank, 6);
    BOOST_CHECK_EQUAL(out.diagnostics.measured_points, 8);
  }
}

BOOST_AUTO_TEST_CASE(closed_loop_with_exact_interaction_matrix_decreases_the_error_at_rate_lambda) {
  // With three points W L is square and invertible, so s-dot = L v = -lambda (s - s*): the feature
  // error decays as exp(-lambda t) exactly in continuous time, whatever the weights.
  Scene scene;
  Eigen::Matrix3Xd o_P(3, 3);
  o_P << -0.1, 0.12, 0.0, -0.08, -0.05, 0.1, 0.0, 0.05, 0.1;
  scene.o_P = o_P;
  scene.reference = wvs::test::reference_features(scene.camera, scene.cdMo, o_P);
  for (bool weighting : {true, false}) {
    auto o = options(weighting, wvs::InteractionEstimate::kCurrent);
    o.lambda = 0.8;
    const wvs::ImageBasedLaw law(o, scene.reference);
    auto ws = law.make_workspace();
    auto m = wvs::FeatureMeasurement::of_size(3);
    std::mt19937 rng(9);
    wvs::Pose cMo = wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.05), 1.0);
    const double dt = 1e-3;
    measure(scene.camera, cMo, o_P, m);
    const double e0 = law.compute(scene.camera, m, ws).feature_error.norm();
    const int steps = 2000;
    for (int k = 0; k < steps; ++k) {
      measure(scene.camera, cMo, o_P, m);
      cMo = wvs::integrate_camera_twist(cMo, law.compute(scene.camera, m, ws).v_c, dt);
    }
    measure(scene.camera, cMo, o_P, m);
    const double e1 = law.compute(scene.camera, m, ws).feature_error.norm();
    const double rate = -std::log(e1 / e0) / (steps * dt);
    // Explicit Euler with lambda dt = 8e-4 gives rate -ln(1 - lambda dt)/dt = lambda (1 + 4e-4).
    BOOST_CHECK_CLOSE(rate, o.lambda, 0.1);
  }
}

BOOST_AUTO_TEST_CASE(a_point_out_of_view_is_never_read) {
  Scene scene;
  for (bool weighting : {true, false}) {
    const wvs::ImageBasedLaw law(options(weighting, wvs::InteractionEstimate::kMean), scene.reference);
    auto ws = law.make_workspace();
    auto m = wvs::FeatureMeasurement::of_size(law.size());
    std::mt19937 rng(4);
    const wvs::Pose cMo = wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.05), 1.0);
    measure(scene.camera, cMo, scene.o_P, m);
    m.measured(2) = false;
    m.pixels.col(2) << 1e6, -3.0;
    m.depths(2) = -1.0;
    const wvs::Vector6d v_garbage = law.compute(scene.camera, m, ws).v_c;
    m.pixels.col(2).setConstant(std::nan(""));
    m.depths(2) = std::nan("");
    const auto& out = law.compute(scene.camera, m, ws);
    BOOST_CHECK(out.v_c.allFinite());
    WVS_CHECK_MATRIX_CLOSE(out.v_c, v_garbage, 0.0);  // bit for bit: the column is not read
    BOOST_CHECK_EQUAL(out.weights(2), 0.0);
  }
}

// Property (README): NaN in every input of a point not measured (pixels, depth, s*-dot rows)
// gives the same twist as finite values there, bit for bit, for every option combination.
BOOST_AUTO_TEST_CASE(nan_in_every_input_of_a_point_not_measured_gives_the_same_twist_for_every_option) {
  Scene scene;
  std::mt19937 rng(5);
  const wvs::Pose cMo = wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.05), 1.0);
  auto m = wvs::FeatureMeasurement::of_size(static_cast<int>(scene.o_P.cols()));
  measure(scene.camera, cMo, scene.o_P, m);
  const int n = static_cast<int>(scene.o_P.cols());
  constexpr int k = 2;
  const double nan = std::nan("");
  m.measured(k) = false;
  m.pixels.col(k) << 40.0, 60.0;
  m.depths(k) = 1.0;
  std::normal_distribution<double> normal(0.0, 0.01);
  Eigen::VectorXd s_star_dot(2 * n);
  for (auto& x : s_star_dot) x = normal(rng);
  wvs::FeatureMeasurement m_nan = m;
  m_nan.pixels.col(k).setConstant(nan);
  m_nan.depths(k) = nan;
  Eigen::VectorXd s_star_dot_nan = s_star_dot;
  s_star_dot_nan.segment<2>(2 * k).setConstant(nan);
  int combinations = 0;
  for (const bool weighting : {true, false})
    for (const auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired,
                                   wvs::InteractionEstimate::kMean})
      for (const auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference})
        for (const bool exact : {true, false})
          for (const bool full : {true, false})
            for (const bool feed_forward : {true, false}) {
              wvs::ImageBasedLawOptions o = options(weighting, interaction);
              o.gain_matrix = gain;
              o.exact_weight_rate = exact;
              o.full_diagnostics = full;
              const wvs::ImageBasedLaw law(o, scene.reference);
              auto ws = law.make_workspace();
              const wvs::Vector6d v_finite =
                  feed_forward ? law.compute(scene.camera, m, ws, s_star_dot).v_c : law.compute(scene.camera, m, ws).v_c;
              const wvs::Vector6d v_nan = feed_forward ? law.compute(scene.camera, m_nan, ws, s_star_dot_nan).v_c
                                                       : law.compute(scene.camera, m_nan, ws).v_c;
              BOOST_TEST_CONTEXT("weighting " << weighting << " interaction " << static_cast<int>(interaction)
                                              << " gain " << static_cast<int>(gain) << " exact " << exact << " full "
                                              << full << " feed-forward " << feed_forward << "\nv(finite) = "
                                              << v_finite.transpose() << "\nv(NaN)    = " << v_nan.transpose()) {
                BOOST_TEST(v_nan.allFinite());
                BOOST_TEST((v_nan.array() == v_finite.array()).all());  // bit for bit
              }
              ++combinations;
            }
  BOOST_TEST(combinations == 96);
  // Negative control: NaN in the s*-dot of a measured point is read, and refused with its row.
  const wvs::ImageBasedLaw law(wvs::ImageBasedLawOptions{}, scene.reference);
  auto ws = law.make_workspace();
  Eigen::VectorXd measured_nan = s_star_dot;
  measured_nan(1) = nan;
  BOOST_REQUIRE(m.measured(0));
  try {
    law.compute(scene.camera, m, ws, measured_nan);
    BOOST_ERROR("NaN in the s*-dot of a measured point was accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "s_star_dot[1]", e.what());
  }
}

BOOST_AUTO_TEST_CASE(with_three_weighted_points_the_weights_change_nothing) {
  // W L is 6 x 6: (W L)^+ W = L^-1 W^-1 W = L^-1. The weights only matter from four points on.
  Scene scene;
  std::mt19937 rng(6);
  const wvs::Pose cMo = wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.05), 1.0);
  auto m = wvs::FeatureMeasurement::of_size(8);
  measure(scene.camera, cMo, scene.o_P, m);
  for (int i = 3; i < 8; ++i) m.measured(i) = false;
  const wvs::ImageBasedLaw weighted(options(true, wvs::InteractionEstimate::kCurrent), scene.reference);
  const wvs::ImageBasedLaw classic(options(false, wvs::InteractionEstimate::kCurrent), scene.reference);
  auto ws_w = weighted.make_workspace();
  auto ws_c = classic.make_workspace();
  const auto& out_w = weighted.compute(scene.camera, m, ws_w);
  const auto& out_c = classic.compute(scene.camera, m, ws_c);
  BOOST_CHECK(out_w.weights.head<3>().minCoeff() < 0.999);  // the weights are not all one...
  // ...yet both laws agree to the rounding of a 6 x 6 solve of condition ~1e3.
  WVS_CHECK_MATRIX_CLOSE(out_w.v_c, out_c.v_c, 1e-10);
  BOOST_CHECK(!out_w.diagnostics.weights_effective);
  m.measured(3) = true;
  m.pixels.col(3) = scene.camera.project(cMo * scene.o_P.col(3));
  m.depths(3) = (cMo * scene.o_P.col(3)).z();
  BOOST_CHECK(weighted.compute(scene.camera, m, ws_w).diagnostics.weights_effective);
}

BOOST_AUTO_TEST_CASE(weights_make_the_law_continuous_as_a_point_leaves_the_image) {
  // Slide the camera so that points cross the right border. The velocity drifts smoothly with the
  // pose; a discontinuity shows in the second difference of v along the slide, which is O(step^2)
  // for a smooth law and O(1) at a jump. The camera is also turned 0.4 rad about its axis so that
  // the error is far from the range of L and dropping a point matters.
  Scene scene;
  const wvs::ImageBasedLaw weighted(options(true, wvs::InteractionEstimate::kCurrent), scene.reference);
  const wvs::ImageBasedLaw classic(options(false, wvs::InteractionEstimate::kCurrent), scene.reference);
  auto ws_w = weighted.make_workspace();
  auto ws_c = classic.make_workspace();
  auto m = wvs::FeatureMeasurement::of_size(8);
  double worst_w = 0.0, worst_c = 0.0;
  wvs::Vector6d prev_w = wvs::Vector6d::Zero(), prev_c = prev_w, prev_dw = prev_w, prev_dc = prev_w;
  int k = 0;
  int crossings = 0;
  bool prev_all = true;
  // A 0.35 m shift at 1 m moves the points ~210 px: the rightmost ones cross u = 500.
  for (double shift = 0.0; shift < 0.35; shift += 2.5e-4, ++k) {
    wvs::Pose cMo = scene.cdMo;
    cMo.t.x() += shift;
    cMo.R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix() * cMo.R;
    measure(scene.camera, cMo, scene.o_P, m);
    const bool all = m.measured.all();
    if (k > 0 && all != prev_all) ++crossings;
    const wvs::Vector6d v_w = weighted.compute(scene.camera, m, ws_w).v_c;
    const wvs::Vector6d v_c = classic.compute(scene.camera, m, ws_c).v_c;
    if (k > 0) {
      const wvs::Vector6d dw = v_w - prev_w, dc = v_c - prev_c;
      if (k > 1) {
        worst_w = std::max(worst_w, (dw - prev_dw).norm());
        worst_c = std::max(worst_c, (dc - prev_dc).norm());
      }
      prev_dw = dw;
      prev_dc = dc;
    }
    prev_w = v_w;
    prev_c = v_c;
    prev_all = all;
  }
  BOOST_REQUIRE_GE(crossings, 1);
  BOOST_TEST_MESSAGE("largest second difference of v: weighted " << worst_w << ", classic " << worst_c);
  BOOST_CHECK_LT(worst_w * 100.0, worst_c);
}

BOOST_AUTO_TEST_CASE(fixed_C_equals_recomputed_C_at_the_reference_weights_and_uses_C_star) {
  Scene scene;
  auto o_fixed = options(true, wvs::InteractionEstimate::kDesired);
  o_fixed.gain_matrix = wvs::GainMatrix::kFixedAtReference;
  const auto o_rec = options(true, wvs::InteractionEstimate::kDesired);
  const wvs::ImageBasedLaw fixed(o_fixed, scene.reference), recomputed(o_rec, scene.reference);
  auto ws_f = fixed.make_workspace();
  auto ws_r = recomputed.make_workspace();
  auto m = wvs::FeatureMeasurement::of_size(8);
  // Pixels displaced without changing the weights' support: at identical weights W = W*,
  // C = (W* L*)^+ and (W L*)^+ coincide, so both laws agree.
  measure(scene.camera, scene.cdMo, scene.o_P, m);
  m.pixels.array() += 0.5;
  const auto& vf = fixed.compute(scene.camera, m, ws_f).v_c;
  const auto& vr = recomputed.compute(scene.camera, m, ws_r).v_c;
  // The weights move by ~1e-3 with a 0.5 px shift, which changes C W L by as much: 1e-3 relative.
  WVS_CHECK_MATRIX_CLOSE(vf, vr, 2e-3 * vr.norm());
  BOOST_CHECK_GT(ws_f.output.diagnostics.gain_condition_number, 0.99);
}

BOOST_AUTO_TEST_CASE(feed_forward_adds_the_term_of_eq_9) {
  Scene scene;
  const wvs::ImageBasedLaw law(options(true, wvs::InteractionEstimate::kCurrent), scene.reference);
  auto ws = law.make_workspace();
  auto m = wvs::FeatureMeasurement::of_size(8);
  measure(scene.camera, scene.cdMo, scene.o_P, m);
  // At the reference, e = 0 and v = (W L)^+ W s*-dot; choosing s*-dot = L xi gives v = xi.
  wvs::Vector6d xi;
  xi << 0.01, -0.02, 0.03, 0.01, 0.02, -0.01;
  Eigen::VectorXd s_star_dot(16);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector2d ms = scene.camera.intrinsics.normalized(scene.reference.pixels.col(i));
    s_star_dot.segment<2>(2 * i) = wvs::point_interaction_matrix(ms.x(), ms.y(), scene.reference.depths(i)) * xi;
  }
  const auto& out = law.compute(scene.camera, m, ws, s_star_dot);
  // Normal equations of condition ~1e3 on |xi| ~ 0.04.
  WVS_CHECK_MATRIX_CLOSE(out.v_c, xi, 1e-12);
}

BOOST_AUTO_TEST_CASE(each_bad_input_gets_its_typed_error) {
  Scene scene;
  // Degradation off (the paper's law): below three weighted points it stops.
  auto paper = options(true, wvs::InteractionEstimate::kCurrent);
  wvs::set_degradation_off(paper);
  const wvs::ImageBasedLaw law(paper, scene.reference);
  auto ws = law.make_workspace();
  auto good = wvs::FeatureMeasurement::of_size(8);
  measure(scene.camera, scene.cdMo, scene.o_P, good);

  auto expect_field = [&](wvs::FeatureMeasurement m, const std::string& field) {
    try {
      law.compute(scene.camera, m, ws);
      BOOST_ERROR("no throw for " << field);
    } catch (const wvs::InvalidInput& e) {
      BOOST_CHECK_EQUAL(e.field(), field);
    }
  };
  auto m = good;
  m.pixels(0, 1) = std::nan("");
  expect_field(m, "points[1].u");
  m = good;
  m.depths(4) = 0.0;
  expect_field(m, "points[4].Z");
  m = good;
  m.depths(4) = -2.0;
  expect_field(m, "points[4].Z");
  m = good;
  m.depths(5) = std::nan("");
  expect_field(m, "points[5].Z");
  m = good;
  m.pixels.conservativeResize(2, 7);
  expect_field(m, "points");
  m = good;
  m.measured.setConstant(false);
  m.measured(0) = m.measured(1) = true;
  BOOST_CHECK_THROW(law.compute(scene.camera, m, ws), wvs::InsufficientFeatures);

  // Weighted points, not measured ones, are what counts: eight measured points on the border, where
  // the bell is 0 (a point strictly inside, however close, keeps a weight relative to the others
  // once they have all faded: rescale_faded_weights).
  m = good;
  for (int i = 0; i < 8; ++i) m.pixels(0, i) = 0.0;
  BOOST_CHECK_THROW(law.compute(scene.camera, m, ws), wvs::InsufficientFeatures);

  wvs::Camera bad_camera = scene.camera;
  bad_camera.intrinsics.fx = -1.0;
  BOOST_CHECK_THROW(law.compute(bad_camera, good, ws), wvs::InvalidInput);

  auto reference = scene.reference;
  reference.depths(0) = -1.0;
  BOOST_CHECK_THROW(wvs::ImageBasedLaw(options(true, wvs::InteractionEstimate::kCurrent), reference), wvs::InvalidInput);
  reference = scene.reference;
  reference.pixels.conservativeResize(2, 2);
  reference.depths.conservativeResize(2);
  BOOST_CHECK_THROW(wvs::ImageBasedLaw(options(true, wvs::InteractionEstimate::kCurrent), reference),
                    wvs::InsufficientFeatures);
  auto o = options(true, wvs::InteractionEstimate::kCurrent);
  o.lambda = 0.0;
  BOOST_CHECK_THROW(wvs::ImageBasedLaw(o, scene.reference), wvs::InvalidInput);
}

BOOST_AUTO_TEST_CASE(collinear_points_are_reported_rank_deficient_not_nan) {
  Scene scene;
  Eigen::Matrix3Xd line(3, 4);
  line << -0.1, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  scene.reference = wvs::test::reference_features(scene.camera, scene.cdMo, line);
  const wvs::ImageBasedLaw law(options(false, wvs::InteractionEstimate::kCurrent), scene.reference);
  auto ws = law.make_workspace();
  auto m = wvs::FeatureMeasurement::of_size(4);
  wvs::Pose cMo = scene.cdMo;
  cMo.t.x() += 0.01;
  measure(scene.camera, cMo, line, m);
  const auto& out = law.compute(scene.camera, m, ws);
  BOOST_CHECK(out.v_c.allFinite());
  BOOST_CHECK_LT(out.diagnostics.rank, 6);
  BOOST_TEST_MESSAGE("collinear: rank " << out.diagnostics.rank << ", sigma_min " << out.diagnostics.smallest_singular_value);
}

BOOST_AUTO_TEST_CASE(without_the_exact_weight_rate_the_weights_take_the_vectorised_path) {
  // The law's hot path is point_weights over all the points at once, gamma_uv = exp(-(f_u + f_v))
  // with its vectorised exponential (within 2 ulp of point_weight's std::exp, weight_test.cpp):
  // the shapes (4, 4) and (3, 3) take its loops compiled for their exponents, (2.5, 5) the loop on
  // exponents known when it runs, (2.2, 1.3) Eigen's pow. With the gradient it is point_weight's exp(-f_u) exp(-f_v), which rounds
  // differently at the last bits. The law asks for the gradient only for Eq. (8): its weights are
  // then bit for bit those of the gradient path, and otherwise those of point_weights on the same
  // pixels.
  Scene scene;
  std::mt19937 rng(31);
  int paths_apart = 0;  // points where the two paths round differently
  for (const wvs::BellShape& shape :
       {wvs::BellShape{}, wvs::BellShape{3.0, 3.0}, wvs::BellShape{2.5, 5.0}, wvs::BellShape{2.2, 1.3}})
    for (int trial = 0; trial < 10; ++trial) {
      auto m = wvs::FeatureMeasurement::of_size(8);
      measure(scene.camera, wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.05), 1.0), scene.o_P,
              m);
      for (const bool exact : {false, true}) {
        auto o = options(true, wvs::InteractionEstimate::kCurrent);
        o.exact_weight_rate = exact;
        o.shape = shape;
        const wvs::ImageBasedLaw law(o, scene.reference);
        auto ws = law.make_workspace();
        const Eigen::VectorXd weights = law.compute(scene.camera, m, ws).weights;
        const Eigen::VectorXd u = m.pixels.row(0).transpose(), v = m.pixels.row(1).transpose();
        Eigen::VectorXd vectorised(8);
        wvs::point_weights(u, v, scene.camera.bounds, o.shape, vectorised);
        for (int i = 0; i < 8; ++i) {
          BOOST_TEST_CONTEXT("n = " << shape.n << ", m = " << shape.m << ", trial " << trial << ", point " << i
                                    << ", exact " << exact) {
            if (!m.measured(i)) {
              BOOST_TEST(weights(i) == 0.0);
              continue;
            }
            Eigen::Vector2d J_gamma_p;
            const double with_gradient = wvs::point_weight(m.pixels.col(i), scene.camera.bounds, o.shape, J_gamma_p);
            if (!exact && vectorised(i) != with_gradient) ++paths_apart;
            // Exact equality: the same function on the same input, no tolerance.
            BOOST_TEST(weights(i) == (exact ? with_gradient : vectorised(i)));
          }
        }
      }
    }
  // The test can tell the paths apart only where they round differently; it needs such points.
  BOOST_TEST(paths_apart > 0);
}

BOOST_AUTO_TEST_CASE(WL_star_is_the_weighted_reference_interaction_matrix_and_C_star_its_pseudo_inverse) {
  Scene scene;
  for (const auto gain : {wvs::GainMatrix::kRecomputed, wvs::GainMatrix::kFixedAtReference}) {
    auto o = options(true, wvs::InteractionEstimate::kCurrent);
    o.gain_matrix = gain;
    const wvs::ImageBasedLaw law(o, scene.reference);
    // W* L* from its definition: L(m_i*, Z_i*) scaled by gamma_uv(p_i*).
    wvs::MatrixX6d WL_expected(16, 6);
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector2d ms = scene.reference.camera.intrinsics.normalized(scene.reference.pixels.col(i));
      WL_expected.middleRows<2>(2 * i) =
          wvs::point_weight(scene.reference.pixels.col(i), scene.camera.bounds, o.shape) *
          wvs::point_interaction_matrix(ms.x(), ms.y(), scene.reference.depths(i));
    }
    BOOST_TEST_CONTEXT("W* L* =\n" << law.WL_star() << "\nexpected\n" << WL_expected) {
      // The same products in the same order: exact.
      BOOST_TEST((law.WL_star() - WL_expected).cwiseAbs().maxCoeff() == 0.0);
    }
    // C* W* L* = I (rank 6): its error is eps cond(W* L*), cond < 1e3 for this target.
    const wvs::Matrix6d CWL = law.C_star() * law.WL_star();
    WVS_CHECK_MATRIX_CLOSE(CWL, wvs::Matrix6d::Identity(), 1e-12);
  }
  // With C fixed the law's task error is e = C* W (s - s*), Eq. (4).
  auto o = options(true, wvs::InteractionEstimate::kDesired);
  o.gain_matrix = wvs::GainMatrix::kFixedAtReference;
  const wvs::ImageBasedLaw law(o, scene.reference);
  auto ws = law.make_workspace();
  std::mt19937 rng(32);
  const auto m = measure(scene.camera, wvs::integrate_camera_twist(scene.cdMo, wvs::test::random_twist(rng, 0.1), 1.0),
                         scene.o_P);
  const wvs::LawOutput& out = law.compute(scene.camera, m, ws);
  Eigen::VectorXd W_error(16);
  for (int i = 0; i < 8; ++i) W_error.segment<2>(2 * i) = out.weights(i) * out.feature_error.segment<2>(2 * i);
  const wvs::Vector6d e_expected = law.C_star() * W_error;
  // The same product as the law's, evaluated alike: rounding only (|e| ~ 0.1).
  WVS_CHECK_MATRIX_CLOSE(out.task_error, e_expected, 1e-14);
}

BOOST_AUTO_TEST_CASE(C_star_is_the_pseudo_inverse_of_JacobiSVD_bit_for_bit_without_a_2n_by_2n_identity) {
  // C* = V_r Sigma_r^-1 U_r^T is svd.solve(I) with the same products in the same order (issue 22:
  // the 2n x 2n identity of a 10^6-point request asked for 32 TB).
  Scene scene;
  for (const bool weighting : {false, true}) {
    const wvs::ImageBasedLaw law(options(weighting, wvs::InteractionEstimate::kDesired), scene.reference);
    const Eigen::MatrixXd WL_star = law.WL_star();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(WL_star, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(wvs::kRankThreshold);  // as the law
    const Eigen::MatrixXd by_solve = svd.solve(Eigen::MatrixXd::Identity(WL_star.rows(), WL_star.rows()));
    BOOST_TEST((law.C_star() - by_solve).cwiseAbs().maxCoeff() == 0.0, "weighting " << weighting);
  }
  // Negative control: with one reference point moved, C* is another matrix.
  Scene moved;
  moved.reference.pixels(0, 0) += 5.0;
  const wvs::ImageBasedLaw law(options(false, wvs::InteractionEstimate::kDesired), scene.reference);
  const wvs::ImageBasedLaw other(options(false, wvs::InteractionEstimate::kDesired), moved.reference);
  BOOST_TEST((law.C_star() - other.C_star()).cwiseAbs().maxCoeff() > 1e-6);
}

BOOST_AUTO_TEST_CASE(a_workspace_copied_moved_or_assigned_serves_as_the_one_it_came_from) {
  // The workspace keeps the kernel's arrays and the solver's scratch behind value-semantic
  // pointers (wvs/indirect.hpp): a copy owns its own, a move is a copy (so the workspace moved
  // from still works), an assignment copies into the existing scratch. Each then gives the twist
  // of a fresh workspace bit for bit, and a copy's stacks are its own.
  Scene scene;
  const wvs::ImageBasedLaw law(options(true, wvs::InteractionEstimate::kCurrent), scene.reference);
  wvs::Pose cMo = scene.cdMo;
  cMo.t.x() += 0.04;
  const wvs::FeatureMeasurement near = measure(scene.camera, cMo, scene.o_P);
  cMo.t.y() -= 0.03;
  const wvs::FeatureMeasurement far = measure(scene.camera, cMo, scene.o_P);
  auto fresh = law.make_workspace();
  const wvs::Vector6d v_near = law.compute(scene.camera, near, fresh).v_c;
  const wvs::Vector6d v_far = law.compute(scene.camera, far, fresh).v_c;
  BOOST_REQUIRE(v_near != v_far);

  auto original = law.make_workspace();
  law.compute(scene.camera, near, original);
  auto copy = original;
  auto moved_to = std::move(original);
  wvs::ImageBasedLaw::Workspace assigned;
  assigned = copy;
  BOOST_CHECK(law.compute(scene.camera, far, copy).v_c == v_far);
  BOOST_CHECK(copy.WL_hat() != moved_to.WL_hat());  // the copy's stacks are its own
  BOOST_CHECK(law.compute(scene.camera, near, moved_to).v_c == v_near);
  BOOST_CHECK(law.compute(scene.camera, far, original).v_c == v_far);  // NOLINT(bugprone-use-after-move)
  BOOST_CHECK(law.compute(scene.camera, far, assigned).v_c == v_far);
  // A workspace of no law has no size, and the law says so.
  wvs::ImageBasedLaw::Workspace empty;
  BOOST_CHECK_EXCEPTION(law.compute(scene.camera, near, empty), wvs::InvalidInput,
                        [](const wvs::InvalidInput& e) { return e.field() == "workspace"; });
}

BOOST_AUTO_TEST_SUITE_END()  // image_based_law_test
