// Visual predictive control (wvs/arena/predictive_law.hpp): the gradients of its cost and
// constraints against central finite differences, its one-step reduction to the classic law with
// lambda = 1 / T, and its predicted points kept inside the margin.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../scene.hpp"
#include "wvs/arena/predictive_law.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"

BOOST_AUTO_TEST_SUITE(predictive_law_test)

namespace {

struct Scene {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, wvs::test::reference_pose(), o_P);
  wvs::Pose moved(double dx, double wz) const {
    wvs::Pose p = wvs::test::reference_pose();
    p.t.x() += dx;
    p.R = Eigen::AngleAxisd(wz, Eigen::Vector3d::UnitZ()).toRotationMatrix() * p.R;
    return p;
  }
  /// The classic law's twist (ibvs, or weighted-ibvs with `weighting`) at the gain lambda on m.
  wvs::Vector6d classic_twist(const wvs::FeatureMeasurement& m, double lambda, bool weighting = false) const {
    wvs::ImageBasedLawOptions ibvs;
    ibvs.weighting = weighting;
    ibvs.lambda = lambda;
    const wvs::ImageBasedLaw classic(ibvs, reference);
    auto ws = classic.make_workspace();
    return classic.compute(camera, m, ws).v_c;
  }
};

wvs::PredictiveLawOptions options(int Np, int Nc, double r) {
  wvs::PredictiveLawOptions o;
  o.prediction_horizon = Np;
  o.control_horizon = Nc;
  o.velocity_weight = r;
  o.max_velocity = wvs::Vector6d::Constant(5.0);  // far from the twists below
  o.law.weighting = false;                        // the unweighted cost (LawOptions' default is the weighted one)
  return o;
}

}  // namespace

BOOST_FIXTURE_TEST_CASE(the_gradients_of_the_horizon_match_finite_differences, Scene) {
  for (const bool weighted : {false, true})
    for (auto interaction : {wvs::InteractionEstimate::kCurrent, wvs::InteractionEstimate::kDesired}) {
      BOOST_TEST_CONTEXT("interaction " << static_cast<int>(interaction) << ", weighted cost " << weighted) {
        auto o = options(6, 3, 1e-3);
        o.law.interaction = interaction;
        o.law.weighting = weighted;
        const wvs::PredictiveLaw law(o, reference);
        auto ws = law.make_workspace();
        const auto m = wvs::test::measure(camera, moved(0.1, 0.3), o_P);
        law.compute(camera, m, ws);  // sets up the state
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> twist(-0.3, 0.3);
        std::vector<double> V(18);
        for (double& v : V) v = twist(rng);
        std::vector<double> g(18), none;
        law.cost(V, g, ws);
        std::vector<double> c(static_cast<std::size_t>(law.constraint_count()));
        std::vector<double> J(c.size() * 18);
        law.constraints(V, c, J, ws);
        const double h = std::cbrt(std::numeric_limits<double>::epsilon());
        double worst_cost = 0.0, worst_constraint = 0.0, scale_cost = 0.0, scale_constraint = 0.0;
        for (std::size_t k = 0; k < 18; ++k) {
          std::vector<double> plus = V, minus = V;
          plus[k] += h;
          minus[k] -= h;
          const double fd = (law.cost(plus, none, ws) - law.cost(minus, none, ws)) / (2.0 * h);
          worst_cost = std::max(worst_cost, std::abs(fd - g[k]));
          scale_cost = std::max(scale_cost, std::abs(g[k]));
          std::vector<double> c_plus(c.size()), c_minus(c.size());
          law.constraints(plus, c_plus, none, ws);
          law.constraints(minus, c_minus, none, ws);
          for (std::size_t i = 0; i < c.size(); ++i) {
            const double fd_c = (c_plus[i] - c_minus[i]) / (2.0 * h);
            worst_constraint = std::max(worst_constraint, std::abs(fd_c - J[i * 18 + k]));
            scale_constraint = std::max(scale_constraint, std::abs(J[i * 18 + k]));
          }
        }
        // Central differences at h = cbrt(eps): error ~ h^2 |f'''| ~ 1e-10 relative; 1e-6 leaves room
        // for the horizon's products (the third derivatives grow with Np T).
        BOOST_TEST(worst_cost <= 1e-6 * scale_cost);
        BOOST_TEST(worst_constraint <= 1e-6 * scale_constraint);
        BOOST_TEST(scale_constraint > 1.0);  // the test compares something: pixels per (m/s)
      }
    }
}

BOOST_FIXTURE_TEST_CASE(a_gradient_that_holds_L_constant_misses_the_finite_differences, Scene) {
  // Negative control of the test above: the sensitivities of the constant-L model (kDesired, F = 0)
  // against the finite differences of the model with L re-evaluated along the prediction.
  auto o = options(6, 3, 1e-3);
  const wvs::PredictiveLaw current(o, reference);
  o.law.interaction = wvs::InteractionEstimate::kDesired;
  const wvs::PredictiveLaw constant(o, reference);
  auto ws_current = current.make_workspace();
  auto ws_constant = constant.make_workspace();
  const auto m = wvs::test::measure(camera, moved(0.1, 0.3), o_P);
  current.compute(camera, m, ws_current);
  constant.compute(camera, m, ws_constant);
  std::vector<double> V(18, 0.2), g(18), none;
  constant.cost(V, g, ws_constant);
  const double h = std::cbrt(std::numeric_limits<double>::epsilon());
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < 18; ++k) {
    std::vector<double> plus = V, minus = V;
    plus[k] += h;
    minus[k] -= h;
    const double fd = (current.cost(plus, none, ws_current) - current.cost(minus, none, ws_current)) / (2.0 * h);
    worst = std::max(worst, std::abs(fd - g[k]));
    scale = std::max(scale, std::abs(fd));
  }
  BOOST_TEST(worst > 1e-3 * scale);
}

BOOST_FIXTURE_TEST_CASE(one_step_prediction_without_weight_or_active_constraint_is_ibvs_with_lambda_one_over_T,
                        Scene) {
  // Np = Nc = 1, r = 0: min ||s + T L v - s*||^2, so v = -(1/T) L^+ (s - s*), the classic law.
  const auto m = wvs::test::measure(camera, moved(0.02, 0.05), o_P);
  auto o = options(1, 1, 0.0);
  o.margin = 0.0;
  const wvs::PredictiveLaw law(o, reference);
  auto ws = law.make_workspace();
  const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
  BOOST_TEST(ws.predictive.status > 0, ws.predictive.message);
  BOOST_TEST(ws.predictive.active_constraints == 0);
  const wvs::Vector6d v_classic = classic_twist(m, 1.0 / o.period);
  // SLSQP on a linear least squares: its LSQ subproblem solves it to about 1e-10 relative, stopped
  // by xtol_rel 1e-8 at worst.
  BOOST_TEST((v - v_classic).norm() <= 1e-7 * v_classic.norm(), "MPC " << v.transpose() << "\nibvs " << v_classic.transpose());
  // Negative control: a longer horizon is another law.
  const wvs::PredictiveLaw longer(options(5, 1, 0.0), reference);
  auto longer_ws = longer.make_workspace();
  BOOST_TEST((longer.compute(camera, m, longer_ws).v_c - v_classic).norm() > 1e-3 * v_classic.norm());
}

BOOST_FIXTURE_TEST_CASE(one_step_prediction_with_the_weighted_cost_is_weighted_ibvs_with_lambda_one_over_T, Scene) {
  // Np = Nc = 1, r = 0, weights W = gamma_uv: min ||W (s + T L v - s*)||^2, so
  // v = -(1/T) (W L)^+ W (s - s*), the weighted image-based law. 0.16 m to the side and 0.3 rad
  // about the axis put points near a border, where the weights are well below 1.
  const auto m = wvs::test::measure(camera, moved(0.16, 0.3), o_P);
  auto o = options(1, 1, 0.0);
  o.margin = 0.0;
  o.max_velocity = wvs::Vector6d::Constant(50.0);  // the gain 1 / T = 25 1/s on this error: about 7 rad/s
  o.law.weighting = true;
  const wvs::PredictiveLaw law(o, reference);
  auto ws = law.make_workspace();
  const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
  BOOST_TEST(ws.predictive.status > 0, ws.predictive.message);
  BOOST_TEST(ws.predictive.active_constraints == 0);
  BOOST_TEST(ws.output.weights.minCoeff() < 0.5);  // the weights act in this scene
  const wvs::Vector6d v_weighted = classic_twist(m, 1.0 / o.period, true);
  // As the unweighted case: SLSQP's LSQ subproblem to about 1e-10, stopped by xtol_rel 1e-8.
  BOOST_TEST((v - v_weighted).norm() <= 1e-7 * v_weighted.norm(),
             "MPC " << v.transpose() << "\nweighted-ibvs " << v_weighted.transpose());
  // Negative control: the unweighted law is another twist here (1e-3: 1e4 times the tolerance above).
  BOOST_TEST((classic_twist(m, 1.0 / o.period) - v).norm() > 1e-3 * v_weighted.norm());
}

BOOST_FIXTURE_TEST_CASE(with_the_weighted_cost_a_point_at_the_border_changes_nothing_as_it_leaves, Scene) {
  // A point 0.5 px inside the right border has gamma_uv = 0 (f > 700): with the weighted cost its
  // term is zero, so the twist is the same whether it is measured or not (it leaves): only its
  // visibility constraint differs, and it does not bind here. With the unweighted cost its term
  // is whole until it leaves: the twist jumps.
  auto m = wvs::test::measure(camera, moved(0.03, 0.05), o_P);
  int right = 0;
  for (int i = 1; i < m.pixels.cols(); ++i)
    if (m.pixels(0, i) > m.pixels(0, right)) right = i;
  m.pixels(0, right) = camera.bounds.u_max - 0.5;
  auto left = m;
  left.measured(right) = false;
  for (const bool weighted : {true, false}) {
    auto o = options(4, 2, 1e-4);
    o.margin = 0.0;
    o.law.weighting = weighted;
    const wvs::PredictiveLaw law(o, reference);
    auto ws_in = law.make_workspace();
    auto ws_out = law.make_workspace();
    const wvs::Vector6d v_in = law.compute(camera, m, ws_in).v_c;
    const int active = ws_in.predictive.active_constraints;
    const wvs::Vector6d v_out = law.compute(camera, left, ws_out).v_c;
    BOOST_TEST_CONTEXT("weighted cost " << weighted) {
      BOOST_TEST(ws_in.predictive.status > 0, ws_in.predictive.message);
      BOOST_TEST(ws_out.predictive.status > 0, ws_out.predictive.message);
      BOOST_TEST(active == 0);  // the premise: the point's constraint does not bind
      if (weighted) {
        BOOST_TEST(ws_in.output.weights(right) == 0.0);
        // SLSQP's tolerance on two problems that differ by a zero term.
        BOOST_TEST((v_in - v_out).norm() <= 1e-6 * v_out.norm(),
                   "in " << v_in.transpose() << "\nout " << v_out.transpose());
      } else {
        // A whole point's term leaves: measured 7.6 |v| here; 1e-2 is 1e4 times the weighted bound.
        BOOST_TEST((v_in - v_out).norm() > 1e-2 * v_out.norm(),
                   "in " << v_in.transpose() << "\nout " << v_out.transpose());
      }
    }
  }
}

BOOST_FIXTURE_TEST_CASE(one_step_prediction_on_a_reference_trajectory_is_ibvs_at_the_laws_gain, Scene) {
  // With the reference trajectory the one-step target is s* + exp(-lambda T) (s - s*), so
  // v = -((1 - exp(-lambda T)) / T) L^+ (s - s*): the classic law at that gain, lambda = 1 here
  // (0.9803 1/s at T = 0.04 s), where the regulating law's gain is 1 / T = 25 1/s.
  const auto m = wvs::test::measure(camera, moved(0.02, 0.05), o_P);
  auto o = options(1, 1, 0.0);
  o.margin = 0.0;
  o.reference_trajectory = true;
  o.law.lambda = 1.0;
  const wvs::PredictiveLaw law(o, reference);
  auto ws = law.make_workspace();
  const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
  BOOST_TEST(ws.predictive.status > 0, ws.predictive.message);
  BOOST_TEST(ws.predictive.active_constraints == 0);
  const wvs::Vector6d v_classic = classic_twist(m, (1.0 - std::exp(-o.law.lambda * o.period)) / o.period);
  // As the regulating case above: SLSQP's tolerance.
  BOOST_TEST((v - v_classic).norm() <= 1e-7 * v_classic.norm(), "MPC " << v.transpose() << "\nibvs " << v_classic.transpose());
  // Negative control: lambda itself as the gain without the exponential's correction differs
  // by the 2 % that separates (1 - exp(-1 T)) / T from 1.
  BOOST_TEST((classic_twist(m, o.law.lambda) - v).norm() > 1e-2 * v_classic.norm());
}

BOOST_FIXTURE_TEST_CASE(predicted_points_stay_inside_the_margin, Scene) {
  // 0.24 m to the side: the right points 50 to 60 px from the border; a 40 px margin binds over the
  // horizon of a fast law (the one-step twist would carry them there).
  const auto m = wvs::test::measure(camera, moved(0.24, 0.4), o_P);
  auto o = options(10, 2, 1e-4);
  o.margin = 40.0;
  const wvs::PredictiveLaw law(o, reference);
  auto ws = law.make_workspace();
  const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
  BOOST_TEST(v.allFinite());
  BOOST_TEST(ws.predictive.feasible, "violation " << ws.predictive.max_violation << " px");
  BOOST_TEST(ws.predictive.max_violation <= 1e-6);  // px: SLSQP's constraint tolerance
  // Warm-started second call from the same state: converges again.
  law.compute(camera, m, ws);
  BOOST_TEST(ws.predictive.status > 0, ws.predictive.message);
}

BOOST_AUTO_TEST_CASE(bad_options_are_refused_by_name) {
  auto expect_field = [](const wvs::PredictiveLawOptions& o, const std::string& field) {
    try {
      o.validate();
      BOOST_ERROR("accepted a bad " << field);
    } catch (const wvs::InvalidInput& e) {
      BOOST_TEST(e.field() == field);
    }
  };
  wvs::PredictiveLawOptions o;
  o.prediction_horizon = 0;
  expect_field(o, "prediction_horizon");
  o = {};
  o.control_horizon = 11;
  expect_field(o, "control_horizon");
  o = {};
  o.period = -1.0;
  expect_field(o, "period");
  o = {};
  o.max_velocity(4) = 0.0;
  expect_field(o, "max_velocity[4]");
  o = {};
  o.law.gain_matrix = wvs::GainMatrix::kFixedAtReference;
  expect_field(o, "gain_matrix");
}

BOOST_AUTO_TEST_SUITE_END()  // predictive_law_test
