// Tests of core/include/wvs/invariant_law.hpp: the weighted invariant law of Section IV.
#include "wvs/invariant_law.hpp"

#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "invariant_test_scene.hpp"
#include "wvs/errors.hpp"

namespace wvs {
BOOST_AUTO_TEST_SUITE(invariant_law_test)
namespace {

using test::measure;
using test::random_intrinsics;
using test::random_object;
using test::random_pose;
using test::reference_features;

double max_abs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

Camera camera_with(const Intrinsics& K) {
  Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);  // the bounds; K below
  camera.intrinsics = K;
  return camera;
}

// Every combination of the options that change the computation.
std::vector<InvariantLawOptions> all_options() {
  std::vector<InvariantLawOptions> result;
  for (const bool weighting : {true, false})
    for (const auto interaction : {InteractionEstimate::kCurrent, InteractionEstimate::kDesired, InteractionEstimate::kMean})
      for (const auto gain : {GainMatrix::kRecomputed, GainMatrix::kFixedAtReference})
        for (const bool full : {true, false}) {
          InvariantLawOptions options;
          options.weighting = weighting;
          options.interaction = interaction;
          options.gain_matrix = gain;
          options.full_diagnostics = full;
          result.push_back(options);
        }
  return result;
}

// A focal length that the reference camera never had, to show that K does not matter.
Intrinsics small_zoom(const Intrinsics& K) {
  Intrinsics zoomed = K;
  zoomed.fx *= 0.8;
  zoomed.fy *= 0.8;
  zoomed.u0 += 10.0;
  return zoomed;
}

BOOST_AUTO_TEST_CASE(invariant_points_equal_their_reference_at_the_reference_pose_whatever_K_and_K_star) {
  std::mt19937 rng(21);
  int checked = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Matrix3Xd o_P = random_object(rng, 6 + trial % 4);
    const Pose cdMo = random_pose(rng, 0.05);
    // K and K* random and different; keep the whole object in the image of both.
    const Camera reference_camera = camera_with(small_zoom(random_intrinsics(rng)));
    const Camera camera = camera_with(small_zoom(random_intrinsics(rng)));
    const ReferenceFeatures reference = reference_features(reference_camera, cdMo, o_P);
    const FeatureMeasurement measurement = measure(camera, cdMo, o_P);
    if ((measurement.measured.count() != o_P.cols()) ||
        !(reference.pixels.array() > 0.0 && reference.pixels.array() < 500.0).all())
      continue;  // a point outside one of the images: not this test's subject
    ++checked;
    for (const InvariantLawOptions& options : all_options()) {
      const InvariantLaw law(options, reference);
      auto ws = law.make_workspace();
      const LawOutput& out = law.compute(camera, measurement, ws);
      BOOST_TEST_CONTEXT("trial " << trial << " weighting " << options.weighting << " interaction "
                                  << static_cast<int>(options.interaction) << " gain "
                                  << static_cast<int>(options.gain_matrix) << "\nq - q* = "
                                  << out.feature_error.transpose() << "\nv = " << out.v_c.transpose()) {
        // 1e-12: q and q* are O(1), computed from different pixels through different T_p.
        BOOST_TEST(max_abs(out.feature_error) <= 1e-12);
        // 1e-10: v = (W L)^+ W (q - q*) amplifies the rounding of q by |L^+| ~ 10-100.
        BOOST_TEST(max_abs(out.v_c) <= 1e-10);
        BOOST_TEST(out.diagnostics.measured_points == o_P.cols());
      }
    }
  }
  BOOST_TEST(checked >= 5);  // most random draws keep the object in both images
}

BOOST_AUTO_TEST_CASE(with_L_desired_the_law_reads_no_current_intrinsics) {
  std::mt19937 rng(22);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera reference_camera = camera_with(small_zoom(random_intrinsics(rng)));
  const ReferenceFeatures reference = reference_features(reference_camera, random_pose(rng, 0.05), o_P);
  const Camera camera = camera_with(small_zoom(random_intrinsics(rng)));
  const FeatureMeasurement measurement = measure(camera, random_pose(rng, 0.1), o_P);
  BOOST_REQUIRE(measurement.measured.count() >= 6);
  Camera other = camera;
  other.intrinsics = random_intrinsics(rng);  // same pixels, another current K
  for (const bool weighting : {true, false}) {
    InvariantLawOptions options;
    options.weighting = weighting;
    options.interaction = InteractionEstimate::kDesired;
    const InvariantLaw law(options, reference);
    auto ws = law.make_workspace();
    const Vector6d v = law.compute(camera, measurement, ws).v_c;
    const Vector6d v_other = law.compute(other, measurement, ws).v_c;
    BOOST_TEST_CONTEXT("weighting " << weighting << "\nv(K) = " << v.transpose() << "\nv(K') = " << v_other.transpose()) {
      BOOST_TEST(max_abs(v) > 1e-3);            // the pose is not the reference: a real velocity
      BOOST_TEST(max_abs(v - v_other) == 0.0);  // exactly: K is not read
    }
    // L-hat current does read K (m = K^-1 p): there the same pixels give another velocity.
    options.interaction = InteractionEstimate::kCurrent;
    const InvariantLaw current(options, reference);
    auto ws_current = current.make_workspace();
    const Vector6d w = current.compute(camera, measurement, ws_current).v_c;
    const Vector6d w_other = current.compute(other, measurement, ws_current).v_c;
    BOOST_TEST(max_abs(w - w_other) > 1e-6);
  }
}

// Closed loop: integrate the pose, project with a camera that zooms (K changes during the run).
struct RunResult {
  Pose final_cMo;
  double max_jump = 0.0;  // largest |v(k+1) - v(k)|
  int min_measured = 1 << 20;
};

RunResult run(const InvariantLaw& law, const Eigen::Matrix3Xd& o_P, Pose cMo, double duration, double dt,
              const Intrinsics& K_start, const Intrinsics& K_end) {
  auto ws = law.make_workspace();
  RunResult result;
  Vector6d previous = Vector6d::Zero();
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    // A zoom over the first half of the run, then constant.
    const double s = std::min(1.0, 2.0 * k / steps);
    Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);  // the bounds; K below
    camera.intrinsics.fx = (1 - s) * K_start.fx + s * K_end.fx;
    camera.intrinsics.fy = (1 - s) * K_start.fy + s * K_end.fy;
    camera.intrinsics.skew = (1 - s) * K_start.skew + s * K_end.skew;
    camera.intrinsics.u0 = (1 - s) * K_start.u0 + s * K_end.u0;
    camera.intrinsics.v0 = (1 - s) * K_start.v0 + s * K_end.v0;
    const FeatureMeasurement measurement = measure(camera, cMo, o_P);
    result.min_measured = std::min(result.min_measured, static_cast<int>(measurement.measured.count()));
    const Vector6d v = law.compute(camera, measurement, ws).v_c;
    if (k > 0) result.max_jump = std::max(result.max_jump, max_abs(v - previous));
    previous = v;
    cMo = integrate_camera_twist(cMo, v, dt);
  }
  result.final_cMo = cMo;
  return result;
}

double pose_distance(const Pose& a, const Pose& b) {
  return max_abs(log_se3(a.inverse() * b));
}

BOOST_AUTO_TEST_CASE(closed_loop_returns_to_the_reference_pose_while_the_camera_zooms) {
  std::mt19937 rng(23);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Pose cdMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d::Zero());
  const Intrinsics K_star{500.0, 500.0, 0.0, 250.0, 250.0};  // f = 500, centred
  Intrinsics K_start;
  K_start.fx = K_start.fy = 450.0;
  K_start.skew = 5.0;
  K_start.u0 = 240.0;
  K_start.v0 = 260.0;
  Intrinsics K_end;  // zoom in by 40%, principal point moves
  K_end.fx = 700.0;
  K_end.fy = 690.0;
  K_end.skew = -3.0;
  K_end.u0 = 265.0;
  K_end.v0 = 245.0;
  const ReferenceFeatures reference = reference_features(camera_with(K_star), cdMo, o_P);
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.05, -0.04, 1.3), Eigen::Vector3d(0.08, -0.06, 0.15));
  for (const bool weighting : {true, false})
    for (const auto interaction : {InteractionEstimate::kCurrent, InteractionEstimate::kDesired, InteractionEstimate::kMean}) {
      InvariantLawOptions options;
      options.weighting = weighting;
      options.interaction = interaction;
      options.lambda = 1.0;
      options.full_diagnostics = false;
      const InvariantLaw law(options, reference);
      const RunResult result = run(law, o_P, cMo, 20.0, 0.02, K_start, K_end);
      BOOST_TEST_CONTEXT("weighting " << weighting << " interaction " << static_cast<int>(interaction)
                                      << "\nfinal cMo t = " << result.final_cMo.t.transpose()
                                      << " theta u = " << result.final_cMo.rotation_vector().transpose()) {
        BOOST_TEST(pose_distance(cMo, cdMo) > 0.1);  // it did start away from the reference
        // 1e-6 m / rad: 20 s at lambda = 1 decays the error by e^-20 ~ 2e-9 after the zoom ends.
        BOOST_TEST(pose_distance(result.final_cMo, cdMo) <= 1e-6);
      }
    }
}

BOOST_AUTO_TEST_CASE(weighted_law_is_continuous_and_unweighted_law_jumps_when_a_point_leaves) {
  // Fig. 2 vs Fig. 4: the same measurement with one point just inside the border, then gone.
  std::mt19937 rng(24);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const ReferenceFeatures reference =
      reference_features(camera, Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d::Zero()), o_P);
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.03, 0.02, 1.1), Eigen::Vector3d(0.02, -0.03, 0.1));
  FeatureMeasurement inside = measure(camera, cMo, o_P);
  BOOST_REQUIRE(inside.measured.all());
  // Move point 0 onto the border: u = u_max - 1e-3 pixel (pixels only, as a tracker would report).
  inside.pixels(0, 0) = camera.bounds.u_max - 1e-3;
  FeatureMeasurement gone = inside;
  gone.measured(0) = false;
  gone.pixels.col(0).setConstant(std::numeric_limits<double>::quiet_NaN());
  for (const bool weighting : {true, false}) {
    InvariantLawOptions options;
    options.weighting = weighting;
    const InvariantLaw law(options, reference);
    auto ws = law.make_workspace();
    const Vector6d v_inside = law.compute(camera, inside, ws).v_c;
    const Vector6d v_gone = law.compute(camera, gone, ws).v_c;
    BOOST_TEST_CONTEXT("weighting " << weighting << "\nv inside = " << v_inside.transpose() << "\nv gone = " << v_gone.transpose()) {
      if (weighting) {
        BOOST_TEST(max_abs(v_inside - v_gone) <= 1e-12);  // the weight at 1e-3 px is ~exp(-1e10)
      } else {
        BOOST_TEST(max_abs(v_inside - v_gone) > 1e-3);  // both spaces rebuilt without it
      }
    }
  }
}

// Property (README): a point not measured is never read, through any input. NaN in its pixels,
// its depth and its s*-dot rows gives the same twist as finite values there, bit for bit, for
// every option and with or without the feed-forward. It used to fail with s*-dot given: the law
// formed 0 * NaN on the rows of the unmeasured point.
BOOST_AUTO_TEST_CASE(nan_in_every_input_of_a_point_not_measured_gives_the_same_twist_bit_for_bit) {
  std::mt19937 rng(25);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const ReferenceFeatures reference = reference_features(camera, random_pose(rng, 0.05), o_P);
  FeatureMeasurement measurement = measure(camera, random_pose(rng, 0.1), o_P);
  BOOST_REQUIRE(measurement.measured.count() >= 7);
  constexpr int k = 3;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  measurement.measured(k) = false;
  measurement.pixels.col(k).setConstant(123.0);
  measurement.depths(k) = 1.0;
  std::normal_distribution<double> normal(0.0, 0.01);
  Eigen::VectorXd s_star_dot(24);
  for (auto& x : s_star_dot) x = normal(rng);
  FeatureMeasurement with_nan = measurement;
  with_nan.pixels.col(k).setConstant(nan);
  with_nan.depths(k) = nan;
  Eigen::VectorXd s_star_dot_nan = s_star_dot;
  s_star_dot_nan.segment<3>(3 * k).setConstant(nan);
  for (const InvariantLawOptions& options : all_options()) {
    for (const bool feed_forward : {false, true}) {
      const InvariantLaw law(options, reference);
      auto ws = law.make_workspace();
      const Vector6d v_finite = feed_forward ? law.compute(camera, measurement, ws, s_star_dot).v_c
                                             : law.compute(camera, measurement, ws).v_c;
      const LawOutput& out = feed_forward ? law.compute(camera, with_nan, ws, s_star_dot_nan)
                                          : law.compute(camera, with_nan, ws);
      BOOST_TEST_CONTEXT("weighting " << options.weighting << " interaction " << static_cast<int>(options.interaction)
                                      << " gain " << static_cast<int>(options.gain_matrix) << " full diagnostics "
                                      << options.full_diagnostics << " feed-forward " << feed_forward
                                      << "\nv(finite) = " << v_finite.transpose() << "\nv(NaN)    = "
                                      << out.v_c.transpose()) {
        BOOST_TEST(out.v_c.allFinite());
        BOOST_TEST((out.v_c.array() == v_finite.array()).all());  // bit for bit: nothing of it is read
        BOOST_TEST(max_abs(out.feature_error.segment<3>(3 * k)) == 0.0);
      }
    }
  }
  // Negative control: the same NaN in the s*-dot rows of a MEASURED point is read, and refused.
  const InvariantLaw law(InvariantLawOptions{}, reference);
  auto ws = law.make_workspace();
  Eigen::VectorXd measured_nan = s_star_dot;
  measured_nan(3 * 0 + 1) = nan;
  BOOST_REQUIRE(measurement.measured(0));
  BOOST_CHECK_THROW(law.compute(camera, measurement, ws, measured_nan), InvalidInput);
}

// The same property through reference_rate: the weights of the last iteration are 0 on the point
// not measured, and a NaN rate (or NaN already in the output buffer) there changes nothing.
BOOST_AUTO_TEST_CASE(reference_rate_reads_nothing_of_a_point_with_zero_weight) {
  std::mt19937 rng(26);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const ReferenceFeatures reference = reference_features(camera, random_pose(rng, 0.05), o_P);
  FeatureMeasurement measurement = measure(camera, random_pose(rng, 0.1), o_P);
  BOOST_REQUIRE(measurement.measured.count() >= 7);
  constexpr int k = 5;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  measurement.measured(k) = false;
  for (const InvariantLawOptions& options : all_options()) {
    const InvariantLaw law(options, reference);
    auto ws = law.make_workspace();
    const Eigen::VectorXd weights = law.compute(camera, measurement, ws).weights;
    BOOST_REQUIRE(weights(k) == 0.0);
    std::normal_distribution<double> normal;
    Eigen::VectorXd rate(8);
    for (auto& x : rate) x = normal(rng);
    Eigen::VectorXd rate_nan = rate;
    rate_nan(k) = nan;
    Eigen::VectorXd finite(24), with_nan = Eigen::VectorXd::Constant(24, nan);
    law.reference_rate(weights, rate, ws, finite);
    law.reference_rate(weights, rate_nan, ws, with_nan);
    BOOST_TEST_CONTEXT("finite: " << finite.transpose() << "\nNaN:    " << with_nan.transpose()) {
      BOOST_TEST(with_nan.allFinite());
      BOOST_TEST((with_nan.array() == finite.array()).all());
      BOOST_TEST(max_abs(finite) > 0.0);  // the rate is not trivially zero
    }
    // Fed forward, with NaN in the unmeasured point's pixels too: a finite twist.
    FeatureMeasurement garbage = measurement;
    garbage.pixels.col(k).setConstant(nan);
    garbage.depths(k) = nan;
    BOOST_TEST(law.compute(camera, garbage, ws, with_nan).v_c.allFinite());
  }
}

BOOST_AUTO_TEST_CASE(diagnostics_report_the_conditioning_of_S_and_of_W_L_q) {
  std::mt19937 rng(26);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  InvariantLawOptions full;
  full.full_diagnostics = true;  // the defaults are the real-time path (law_options.hpp)
  const InvariantLaw law(full, reference_features(camera, random_pose(rng, 0.05), o_P));
  auto ws = law.make_workspace();
  const LawDiagnostics& diag = law.compute(camera, measure(camera, random_pose(rng, 0.1), o_P), ws).diagnostics;
  BOOST_TEST(diag.measured_points == 8);
  BOOST_TEST(diag.weighted_points == 8);
  BOOST_TEST(diag.rank == 6);
  BOOST_TEST(diag.weights_effective);
  BOOST_TEST(std::isfinite(diag.condition_number));
  BOOST_TEST(diag.condition_number >= 1.0);
  BOOST_TEST(diag.S_condition_number >= 1.0);
  BOOST_TEST(diag.S_condition_number < 1e4);  // image-normalized pixels of a spread-out object
  // The real-time path (the default options) skips the eigensolvers and says so with NaN.
  InvariantLawOptions fast;
  const InvariantLaw fast_law(fast, law.reference());
  auto fast_ws = fast_law.make_workspace();
  const LawDiagnostics& fast_diag = fast_law.compute(camera, measure(camera, random_pose(rng, 0.1), o_P), fast_ws).diagnostics;
  BOOST_TEST(std::isnan(fast_diag.S_condition_number));
  BOOST_TEST(fast_diag.rank == 6);
}

BOOST_AUTO_TEST_CASE(rank_diagnostic_shows_a_fronto_parallel_plane_blinds_the_law_to_translations) {
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> coordinate(-0.3, 0.3);
  Eigen::Matrix3Xd o_P(3, 8);
  for (int i = 0; i < 8; ++i) o_P.col(i) = Eigen::Vector3d(coordinate(rng), coordinate(rng), 0.0);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Pose cdMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d::Zero());
  const InvariantLaw law(InvariantLawOptions{}, reference_features(camera, cdMo, o_P));
  auto ws = law.make_workspace();
  // Translated parallel to the plane (and towards it): the invariant error stays zero.
  const Pose cMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.05, -0.03, 1.4), Eigen::Vector3d::Zero());
  const LawOutput& out = law.compute(camera, measure(camera, cMo, o_P), ws);
  BOOST_TEST_CONTEXT("q - q* = " << out.feature_error.transpose() << "\nv = " << out.v_c.transpose()) {
    BOOST_TEST(out.diagnostics.rank == 3);
    BOOST_TEST(max_abs(out.feature_error) <= 1e-12);  // rounding of O(1) q
    BOOST_TEST(max_abs(out.v_c) <= 1e-10);             // the translation is not corrected
  }
  // A C fixed at such a reference cannot be built.
  InvariantLawOptions fixed;
  fixed.gain_matrix = GainMatrix::kFixedAtReference;
  BOOST_CHECK_THROW(InvariantLaw(fixed, reference_features(camera, cdMo, o_P)), DegenerateConfiguration);
}

BOOST_AUTO_TEST_CASE(with_four_points_the_real_time_path_gives_the_pseudo_inverse_velocity_of_the_rank_deficient_law) {
  // Four points: L_q has rank <= 2n - 5 = 3 by construction, so the real-time path takes the
  // minimum-norm branch of its pivoted Cholesky solve. It must give the pseudo-inverse velocity
  // (the full-diagnostics path, an eigendecomposition, and an independent JacobiSVD of W L_q).
  std::mt19937 rng(31);
  int cases = 0;
  for (int trial = 0; trial < 6; ++trial)
    for (const bool weighting : {true, false}) {
      const Eigen::Matrix3Xd o_P = random_object(rng, 4);
      const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
      InvariantLawOptions options;
      options.weighting = weighting;
      options.full_diagnostics = true;
      const InvariantLaw full(options, reference_features(camera, random_pose(rng, 0.05), o_P));
      options.full_diagnostics = false;
      const InvariantLaw lean(options, full.reference());
      auto ws_full = full.make_workspace();
      auto ws_lean = lean.make_workspace();
      const FeatureMeasurement measurement = measure(camera, random_pose(rng, 0.08), o_P);
      if (!measurement.measured.all()) continue;
      const LawOutput& out_full = full.compute(camera, measurement, ws_full);
      const LawOutput& out_lean = lean.compute(camera, measurement, ws_lean);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(ws_lean.WL_hat()),
                                            Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd.setThreshold(1e-6);
      const Vector6d expected = -options.lambda * svd.solve(ws_lean.weighted_error());
      BOOST_TEST_CONTEXT("trial " << trial << " weighting " << weighting << "\nsingular values of W L_q "
                                  << svd.singularValues().transpose() << "\nv lean = " << out_lean.v_c.transpose()
                                  << "\nv full = " << out_full.v_c.transpose() << "\nv SVD  = " << expected.transpose()) {
        BOOST_TEST(out_lean.diagnostics.rank <= 3);
        BOOST_TEST(out_lean.diagnostics.rank == out_full.diagnostics.rank);
        BOOST_TEST(out_lean.diagnostics.rank == svd.rank());
        BOOST_TEST(max_abs(expected) > 1e-4);  // not at the reference: a real velocity
        // The normal equations of both wvs paths lose eps cond(W L_q kept)^2, cond < 1e3 here.
        BOOST_TEST((out_lean.v_c - expected).norm() <= 1e-10 * expected.norm());
        BOOST_TEST((out_lean.v_c - out_full.v_c).norm() <= 1e-10 * expected.norm());
      }
      ++cases;
    }
  BOOST_TEST(cases >= 8);
}

BOOST_AUTO_TEST_CASE(reference_rate_matches_central_differences_of_s_star_over_the_weights) {
  std::mt19937 rng(28);
  const Eigen::Matrix3Xd o_P = random_object(rng, 7);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  InvariantLawOptions full;
  full.full_diagnostics = true;  // the defaults are the real-time path (law_options.hpp)
  const InvariantLaw law(full, reference_features(camera, random_pose(rng, 0.05), o_P));
  auto ws = law.make_workspace();
  std::uniform_real_distribution<double> weight(0.1, 1.0);
  std::normal_distribution<double> normal;
  Eigen::VectorXd gamma(7), gamma_dot(7);
  for (int i = 0; i < 7; ++i) {
    gamma(i) = weight(rng);
    gamma_dot(i) = normal(rng);
  }
  Eigen::VectorXd analytic(21);
  law.reference_rate(gamma, gamma_dot, ws, analytic);
  // s*(gamma) through the law: the feature error at a measurement that equals... the reference
  // space is what reference_rate rebuilds, so difference its q* directly.
  const auto s_star = [&](const Eigen::VectorXd& g) {
    Eigen::VectorXd rate(21);
    law.reference_rate(g, Eigen::VectorXd::Zero(7), ws, rate);
    return Eigen::VectorXd(ws.q_star().reshaped());
  };
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());
  const Eigen::VectorXd numeric = (s_star(gamma + h * gamma_dot) - s_star(gamma - h * gamma_dot)) / (2.0 * h);
  BOOST_TEST_CONTEXT("analytic = " << analytic.transpose() << "\nnumeric = " << numeric.transpose()) {
    // 1e-7 relative: truncation ~h^2 = 4e-11, rounding ~eps / h = 4e-11, in normalized pixels.
    BOOST_TEST(max_abs(analytic - numeric) <= 1e-7 * max_abs(numeric));
    BOOST_TEST(max_abs(numeric) > 1e-3);
  }
}

BOOST_AUTO_TEST_CASE(feed_forward_of_s_star_dot_adds_its_least_squares_velocity) {
  std::mt19937 rng(29);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Pose cdMo = random_pose(rng, 0.05);
  const InvariantLaw law(InvariantLawOptions{}, reference_features(camera, cdMo, o_P));
  auto ws = law.make_workspace();
  const FeatureMeasurement measurement = measure(camera, cdMo, o_P);
  // At the reference pose e = 0, so v is the feed-forward alone: (W L)^+ W s*-dot.
  Eigen::VectorXd s_star_dot = Eigen::VectorXd::Zero(24);
  for (int i = 0; i < 8; ++i) s_star_dot.segment<2>(3 * i) = Eigen::Vector2d(0.01 * i, -0.02);
  const LawOutput& out = law.compute(camera, measurement, ws, s_star_dot);
  const Eigen::VectorXd W = out.weights.replicate(1, 3).transpose().reshaped();
  const MatrixX6d WL = ws.WL_hat();
  const Vector6d expected = WL.completeOrthogonalDecomposition().solve(Eigen::VectorXd(W.asDiagonal() * s_star_dot));
  BOOST_TEST_CONTEXT("v = " << out.v_c.transpose() << "\nexpected = " << expected.transpose()) {
    BOOST_TEST(max_abs(out.v_c - expected) <= 1e-9 * max_abs(expected));  // two least-squares solvers
    BOOST_TEST(max_abs(expected) > 1e-4);
  }
}

BOOST_AUTO_TEST_CASE(each_degenerate_input_gets_its_typed_error) {
  std::mt19937 rng(30);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const ReferenceFeatures reference = reference_features(camera, random_pose(rng, 0.05), o_P);
  // Degradation off (the law of Section IV): too few or collinear points stop it.
  InvariantLawOptions paper;
  set_degradation_off(paper);
  const InvariantLaw law(paper, reference);
  auto ws = law.make_workspace();
  const FeatureMeasurement good = measure(camera, random_pose(rng, 0.05), o_P);
  BOOST_REQUIRE(good.measured.all());

  // Fewer than three points measured.
  FeatureMeasurement two = good;
  two.measured.tail(6).setConstant(false);
  BOOST_CHECK_THROW(law.compute(camera, two, ws), InsufficientFeatures);
  // Collinear measured points: S singular.
  FeatureMeasurement collinear = good;
  for (int i = 0; i < 8; ++i) collinear.pixels.col(i) = Eigen::Vector2d(100.0 + 30.0 * i, 120.0 + 20.0 * i);
  BOOST_CHECK_THROW(law.compute(camera, collinear, ws), DegenerateConfiguration);
  // NaN in a measured point; a bad depth with L-hat current.
  FeatureMeasurement nan = good;
  nan.pixels(1, 4) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(law.compute(camera, nan, ws), InvalidInput);
  FeatureMeasurement behind = good;
  behind.depths(2) = -1.0;
  try {
    law.compute(camera, behind, ws);
    BOOST_FAIL("expected InvalidInput");
  } catch (const InvalidInput& e) {
    BOOST_TEST(e.field() == "points[2].Z");
  }
  // ... which L-hat desired never reads.
  InvariantLawOptions desired;
  desired.interaction = InteractionEstimate::kDesired;
  const InvariantLaw desired_law(desired, reference);
  auto ws_desired = desired_law.make_workspace();
  BOOST_CHECK_NO_THROW(desired_law.compute(camera, behind, ws_desired));
  // Sizes.
  FeatureMeasurement short_measurement = FeatureMeasurement::of_size(7);
  BOOST_CHECK_THROW(law.compute(camera, short_measurement, ws), InvalidInput);
  auto ws_desired_wrong = desired_law.make_workspace();
  Eigen::VectorXd wrong_rate(16);
  BOOST_CHECK_THROW(law.compute(camera, good, ws_desired_wrong, wrong_rate), InvalidInput);

  // The constructor: options, too few reference points, collinear reference, C fixed with too few.
  InvariantLawOptions bad;
  bad.lambda = 0.0;
  try {
    InvariantLaw(bad, reference);
    BOOST_FAIL("expected InvalidInput");
  } catch (const InvalidInput& e) {
    BOOST_TEST(e.field() == "lambda");
  }
  ReferenceFeatures two_points = reference;
  two_points.pixels.conservativeResize(2, 2);
  two_points.depths.conservativeResize(2);
  BOOST_CHECK_THROW(InvariantLaw(InvariantLawOptions{}, two_points), InsufficientFeatures);
  ReferenceFeatures collinear_reference = reference;
  for (int i = 0; i < 8; ++i) collinear_reference.pixels.col(i) = Eigen::Vector2d(100.0 + 30.0 * i, 120.0 + 20.0 * i);
  BOOST_CHECK_THROW(InvariantLaw(InvariantLawOptions{}, collinear_reference), DegenerateConfiguration);
  ReferenceFeatures five_points = reference;
  five_points.pixels.conservativeResize(2, 5);
  five_points.depths.conservativeResize(5);
  InvariantLawOptions fixed;
  fixed.gain_matrix = GainMatrix::kFixedAtReference;
  BOOST_CHECK_THROW(InvariantLaw(fixed, five_points), DegenerateConfiguration);  // rank 2*5 - 5 = 5
  BOOST_CHECK_NO_THROW(InvariantLaw(fixed, reference));
}

BOOST_AUTO_TEST_CASE(C_star_is_the_pseudo_inverse_of_WL_star_and_the_fixed_law_uses_it) {
  std::mt19937 rng(41);
  const Eigen::Matrix3Xd o_P = random_object(rng, 8);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const ReferenceFeatures reference = reference_features(camera, random_pose(rng, 0.05), o_P);
  InvariantLawOptions fixed;
  fixed.gain_matrix = GainMatrix::kFixedAtReference;
  fixed.interaction = InteractionEstimate::kDesired;
  const InvariantLaw fixed_law(fixed, reference), recomputed_law(InvariantLawOptions{}, reference);
  // Computed whatever the gain option, from the same reference: the same matrices.
  BOOST_TEST((fixed_law.WL_star() - recomputed_law.WL_star()).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST((fixed_law.C_star() - recomputed_law.C_star()).cwiseAbs().maxCoeff() == 0.0);
  // Eight non-coplanar points: W* L_q* has rank 6 and C* W* L_q* = I (eps cond, cond < 1e4 here).
  const Matrix6d CWL = fixed_law.C_star() * fixed_law.WL_star();
  BOOST_TEST_CONTEXT("C* W* L_q* =\n" << CWL) { BOOST_TEST(max_abs(CWL - Matrix6d::Identity()) <= 1e-10); }
  auto ws = fixed_law.make_workspace();
  const LawOutput& out = fixed_law.compute(camera, measure(camera, random_pose(rng, 0.1), o_P), ws);
  // With C fixed, e = C* W (q - q*), Eq. (4).
  Eigen::VectorXd W_error(24);
  for (int i = 0; i < 8; ++i) W_error.segment<3>(3 * i) = out.weights(i) * out.feature_error.segment<3>(3 * i);
  const Vector6d e_expected = fixed_law.C_star() * W_error;
  BOOST_TEST_CONTEXT("e = " << out.task_error.transpose() << "\nC* W (q - q*) = " << e_expected.transpose()) {
    BOOST_TEST(max_abs(out.task_error - e_expected) <= 1e-14);  // the same product: rounding of |e| < 1
  }
}

BOOST_AUTO_TEST_CASE(C_star_of_a_planar_target_is_the_rank_3_pseudo_inverse) {
  // With C recomputed a planar reference is allowed: C* is then the pseudo-inverse of a rank-3
  // W* L_q*, so C* W* L_q* is the projector on its row space (symmetric, idempotent, trace 3).
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> coordinate(-0.3, 0.3);
  Eigen::Matrix3Xd o_P(3, 8);
  for (int i = 0; i < 8; ++i) o_P.col(i) = Eigen::Vector3d(coordinate(rng), coordinate(rng), 0.0);
  const Camera camera = Camera::centred(500.0, 500.0, 500.0, 500.0);
  const Pose cdMo = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d::Zero());
  const InvariantLaw law(InvariantLawOptions{}, reference_features(camera, cdMo, o_P));
  const Matrix6d P = law.C_star() * law.WL_star();
  BOOST_TEST_CONTEXT("C* W* L_q* =\n" << P) {
    // Rounding of a projector built from an SVD with cond < 1e3 of the kept part.
    BOOST_TEST(max_abs(P - P.transpose()) <= 1e-10);
    BOOST_TEST(max_abs(P * P - P) <= 1e-10);
    BOOST_TEST(std::abs(P.trace() - 3.0) <= 1e-10);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE_END()  // invariant_law_test
}  // namespace wvs
