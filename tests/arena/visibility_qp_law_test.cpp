// The visibility QP law (wvs/arena/visibility_qp_law.hpp): its answer satisfies the KKT
// conditions of its QP (and a wrong active set does not), it is the unconstrained law when no
// point is in the band, and in closed loop it keeps a point inside that the unconstrained law loses.
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "../scene.hpp"
#include "wvs/arena/visibility_qp_law.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"

BOOST_AUTO_TEST_SUITE(visibility_qp_law_test)

namespace {

// The paper's camera, the non-planar object, the camera 0.28 m to the side of the reference: the
// rightmost points are 20 to 25 px from the right border, inside the 30 px margin below.
struct Scene {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, wvs::test::reference_pose(), o_P);
  wvs::Pose shifted(double dx) const {
    wvs::Pose p = wvs::test::reference_pose();
    p.t.x() += dx;
    return p;
  }
};

wvs::VisibilityQpLawOptions qp_options(bool weighting, double lambda, double regularization) {
  wvs::VisibilityQpLawOptions options;
  options.law.weighting = weighting;
  options.law.lambda = lambda;
  options.law.shape = {4.0, 4.0};
  options.regularization = regularization;
  options.visibility.margin = 30.0;
  options.visibility.band = 60.0;
  options.visibility.gain = 5.0;
  return options;
}

// The KKT conditions of the hard QP min ||A v + lambda b - f||^2 + eps ||v||^2, G v <= h, at v
// with the given active rows: the multipliers solve the stationarity in least squares.
struct Kkt {
  double stationarity = 0.0;    // ||grad + G_a^T mu|| / ||grad||
  double min_multiplier = 0.0;  // the most negative mu (>= 0 at the answer)
  double max_violation = 0.0;   // max (G v - h), px/s
};

Kkt kkt(const wvs::VisibilityQpLaw::Workspace& ws, double lambda, double eps, const wvs::Vector6d& v,
        const std::vector<int>& active) {
  const Eigen::VectorXd residual = ws.A * v + lambda * ws.b - ws.f;
  const wvs::Vector6d grad = 2.0 * (ws.A.transpose() * residual + eps * v);
  Kkt k;
  Eigen::MatrixXd G_a(6, static_cast<int>(active.size()));
  for (std::size_t j = 0; j < active.size(); ++j) G_a.col(static_cast<int>(j)) = ws.G.row(active[j]).transpose();
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(static_cast<int>(active.size()));
  if (!active.empty()) mu = G_a.colPivHouseholderQr().solve(-grad);
  k.stationarity = (grad + G_a * mu).norm() / grad.norm();
  k.min_multiplier = active.empty() ? 0.0 : mu.minCoeff();
  k.max_violation = (ws.G.topRows(ws.rows) * v - ws.h.head(ws.rows)).maxCoeff();
  return k;
}

// The answer of the equality-constrained QP on `active` (G_a v = h_a): a candidate with that active set.
wvs::Vector6d equality_qp(const wvs::VisibilityQpLaw::Workspace& ws, double lambda, double eps,
                          const std::vector<int>& active) {
  const int a = static_cast<int>(active.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6 + a, 6 + a);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(6 + a);
  M.topLeftCorner<6, 6>() = 2.0 * (ws.A.transpose() * ws.A + eps * wvs::Matrix6d::Identity());
  rhs.head<6>() = -2.0 * ws.A.transpose() * (lambda * ws.b - ws.f);
  for (int j = 0; j < a; ++j) {
    M.block<1, 6>(6 + j, 0) = ws.G.row(active[static_cast<std::size_t>(j)]);
    M.block<6, 1>(0, 6 + j) = ws.G.row(active[static_cast<std::size_t>(j)]).transpose();
    rhs(6 + j) = ws.h(active[static_cast<std::size_t>(j)]);
  }
  return Eigen::VectorXd(M.fullPivLu().solve(rhs)).head<6>();
}

}  // namespace

BOOST_FIXTURE_TEST_CASE(the_qp_answer_satisfies_kkt_and_a_wrong_active_set_does_not, Scene) {
  for (bool weighting : {false, true})
    for (double eps : {0.0, 1e-8}) {
      BOOST_TEST_CONTEXT("weighting " << weighting << ", eps " << eps) {
        const double lambda = 0.1;  // slow: the barrier asks for more inward motion than the law gives
        const wvs::VisibilityQpLaw law(qp_options(weighting, lambda, eps), reference);
        auto ws = law.make_workspace();
        // Seen first at 0.24 m, every point at least the 30 px margin inside: the barriers then
        // hold the margin itself (Workspace::deepest) when the points are 20 to 25 px inside.
        law.compute(camera, wvs::test::measure(camera, shifted(0.24), o_P), ws);
        const auto m = wvs::test::measure(camera, shifted(0.28), o_P);
        const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
        BOOST_REQUIRE(ws.qp.solved_qp);
        // The ridge relative to the task: eps times the mean squared singular value of A (to
        // rounding: the same sum of squares); the KKT conditions below are those of that ridge.
        BOOST_TEST(ws.qp.regularization == eps * ws.A.squaredNorm() / 6.0, boost::test_tools::tolerance(1e-14));
        BOOST_TEST((eps == 0.0) == (ws.qp.regularization == 0.0));
        const double ridge = ws.qp.regularization;
        BOOST_TEST(!ws.qp.slack_used);  // feasible: the slack's exact penalty leaves it at 0
        BOOST_TEST(ws.qp.active_constraints >= 1);
        std::vector<int> active;
        for (int j = 0; j < ws.rows; ++j)
          if (std::abs(ws.G.row(j).dot(v) - ws.h(j)) <= 1e-7 * (1.0 + std::abs(ws.h(j)))) active.push_back(j);
        BOOST_TEST(static_cast<int>(active.size()) == ws.qp.active_constraints);
        const Kkt at_answer = kkt(ws, lambda, ridge, v, active);
        // 1e-8: vpQuadProg's steps stop at 1e-6 absolute on v ~ 0.03, on a Hessian of condition ~1e4.
        BOOST_TEST(at_answer.stationarity <= 1e-8);
        BOOST_TEST(at_answer.min_multiplier >= -1e-12);
        BOOST_TEST(at_answer.max_violation <= 1e-6);  // px/s, against |h| ~ 40 px/s

        // Negative controls: the empty active set (the unconstrained twist) violates a barrier; the
        // active set without its strongest row violates that row.
        const Kkt none = kkt(ws, lambda, ridge, equality_qp(ws, lambda, ridge, {}), {});
        BOOST_TEST(none.max_violation > 1.0);  // px/s
        Eigen::MatrixXd G_a(6, static_cast<int>(active.size()));
        for (std::size_t j = 0; j < active.size(); ++j) G_a.col(static_cast<int>(j)) = ws.G.row(active[j]).transpose();
        const Eigen::VectorXd residual = ws.A * v + lambda * ws.b - ws.f;
        const wvs::Vector6d grad = 2.0 * (ws.A.transpose() * residual + ridge * v);
        const Eigen::VectorXd mu = G_a.colPivHouseholderQr().solve(-grad);
        Eigen::Index strongest = 0;
        mu.maxCoeff(&strongest);
        std::vector<int> fewer = active;
        fewer.erase(fewer.begin() + strongest);
        const wvs::Vector6d v_fewer = equality_qp(ws, lambda, ridge, fewer);
        const Kkt wrong = kkt(ws, lambda, ridge, v_fewer, fewer);
        BOOST_TEST(wrong.max_violation > 1e-3);
        // And the answer itself is that of the equality QP on its active set.
        BOOST_TEST((v - equality_qp(ws, lambda, ridge, active)).norm() <= 1e-9 * v.norm());  // same solve, 1e4 condition
      }
    }
}

BOOST_FIXTURE_TEST_CASE(the_qp_law_is_the_unconstrained_law_when_no_point_is_in_the_band, Scene) {
  // 3 cm to the side: every point is more than 60 px from every border.
  const auto m = wvs::test::measure(camera, shifted(0.03), o_P);
  for (bool weighting : {false, true}) {
    BOOST_TEST_CONTEXT("weighting " << weighting) {
      const wvs::VisibilityQpLaw law(qp_options(weighting, 1.0, 0.0), reference);
      auto ws = law.make_workspace();
      const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
      BOOST_TEST(ws.qp.constraints == 0);
      BOOST_TEST(!ws.qp.solved_qp);
      const wvs::ImageBasedLaw plain(law.unconstrained_law().options(), reference);
      auto plain_ws = plain.make_workspace();
      const wvs::Vector6d v_plain = plain.compute(camera, m, plain_ws).v_c;
      BOOST_TEST((v - v_plain).norm() <= 1e-12);  // the same computation: equal to rounding
      // Negative control: eps = 1e-2 moves the twist, so the comparison can fail.
      const wvs::VisibilityQpLaw ridge(qp_options(weighting, 1.0, 1e-2), reference);
      auto ridge_ws = ridge.make_workspace();
      BOOST_TEST((ridge.compute(camera, m, ridge_ws).v_c - v_plain).norm() > 1e-6);
    }
  }
}

BOOST_FIXTURE_TEST_CASE(points_in_the_band_with_a_barrier_that_does_not_bind_leave_the_twist_alone, Scene) {
  // 0.24 m to the side: points within 60 px of the right border, all outside the 30 px margin and
  // moving inward under the law, so no barrier binds.
  const auto m = wvs::test::measure(camera, shifted(0.24), o_P);
  const wvs::VisibilityQpLaw law(qp_options(false, 1.0, 0.0), reference);
  auto ws = law.make_workspace();
  const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
  BOOST_TEST(ws.qp.constraints > 0);
  BOOST_TEST(ws.qp.active_constraints == 0);
  const wvs::ImageBasedLaw plain(law.unconstrained_law().options(), reference);
  auto plain_ws = plain.make_workspace();
  BOOST_TEST((v - plain.compute(camera, m, plain_ws).v_c).norm() <= 1e-12);  // the same computation
}

BOOST_FIXTURE_TEST_CASE(a_point_first_seen_inside_the_margin_is_held_there_not_kicked_back, Scene) {
  // The scene of the KKT test above, without its history: the points are first seen 20 to 25 px
  // inside, within the 30 px margin. Held where they are (sign * p-dot <= 0) and moving inward
  // under the law, no barrier binds: the twist is the unconstrained law's, for a point that
  // re-enters the image inside the margin as for one seen first there. The KKT test is the
  // negative control: with the margin held (points seen deeper first) the barriers bind.
  for (bool weighting : {false, true}) {
    BOOST_TEST_CONTEXT("weighting " << weighting) {
      const wvs::VisibilityQpLaw law(qp_options(weighting, 0.1, 0.0), reference);
      auto ws = law.make_workspace();
      const auto m = wvs::test::measure(camera, shifted(0.28), o_P);
      const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
      BOOST_TEST(ws.qp.constraints > 0);
      BOOST_TEST(ws.qp.active_constraints == 0);
      const wvs::ImageBasedLaw plain(law.unconstrained_law().options(), reference);
      auto plain_ws = plain.make_workspace();
      BOOST_TEST((v - plain.compute(camera, m, plain_ws).v_c).norm() <= 1e-12);
      // A point lost and found again starts a new hold: seen at 0.24 m, then lost (the second
      // half of the points unmeasured), then at 0.28 m, each found point is held at its distance
      // again, not at the 0.24 m one; the points never lost keep their history.
      const auto deeper = wvs::test::measure(camera, shifted(0.24), o_P);
      law.compute(camera, deeper, ws);
      wvs::FeatureMeasurement lost = m;
      const int half = law.size() / 2;
      lost.measured.tail(law.size() - half).setConstant(false);
      law.compute(camera, lost, ws);
      law.compute(camera, m, ws);
      for (int i = half; i < law.size(); ++i) BOOST_TEST(ws.deepest(1, i) == camera.bounds.u_max - m.pixels(0, i));
      for (int i = 0; i < half; ++i) BOOST_TEST(ws.deepest(1, i) == camera.bounds.u_max - deeper.pixels(0, i));
    }
  }
}

BOOST_FIXTURE_TEST_CASE(infeasible_barriers_use_the_slack_and_say_so, Scene) {
  // A 260 px margin on a 500 px image: every point gets both barriers of each axis, u-dot >=
  // 5 (260 - d_left) and u-dot <= -5 (260 - d_right), which no twist meets (their sum is 5 (520 -
  // 500) > 0 px/s): the hard barriers are infeasible.
  auto options = qp_options(false, 1.0, 1e-8);
  options.visibility.margin = 260.0;
  options.visibility.band = 270.0;
  const wvs::VisibilityQpLaw law(options, reference);
  auto ws = law.make_workspace();
  // The barriers hold min(margin, the deepest distance seen): seen 0.1 m to either side first, the
  // central points have been more than 260 px from both vertical borders, so both hold 260 px.
  law.compute(camera, wvs::test::measure(camera, shifted(-0.1), o_P), ws);
  law.compute(camera, wvs::test::measure(camera, shifted(0.1), o_P), ws);
  const auto m = wvs::test::measure(camera, shifted(0.03), o_P);
  const wvs::Vector6d v = law.compute(camera, m, ws).v_c;
  BOOST_TEST(v.allFinite());
  BOOST_TEST(ws.qp.solved_qp);
  BOOST_TEST(ws.qp.slack_used);
  BOOST_TEST(ws.qp.max_slack > 1.0);  // px/s: at least half of the 100 px/s the two barriers disagree by
}

BOOST_AUTO_TEST_CASE(bad_options_are_refused_by_name) {
  auto expect_field = [](wvs::VisibilityQpLawOptions o, const std::string& field) {
    try {
      o.validate();
      BOOST_ERROR("accepted a bad " << field);
    } catch (const wvs::InvalidInput& e) {
      BOOST_TEST(e.field() == field);
    }
  };
  wvs::VisibilityQpLawOptions o;
  o.visibility.margin = -1.0;
  expect_field(o, "visibility.margin");
  o = {};
  o.visibility.band = 5.0;  // below the 10 px margin
  expect_field(o, "visibility.band");
  o = {};
  o.visibility.gain = 0.0;
  expect_field(o, "visibility.gain");
  o.visibility.gain = 1e-6;  // too slow for the hold's give to keep the start point off a vertex
  expect_field(o, "visibility.gain");
  o = {};
  o.regularization = -1e-3;
  expect_field(o, "regularization");
  o = {};
  o.law.inverse = wvs::TaskInverse::kContinuous;
  expect_field(o, "inverse");
  o = {};
  o.law.control.smooth_start = wvs::SmoothStart{};
  expect_field(o, "control.smooth_start");
}

namespace {

// The eight points of scenarios/paper-updated-L.yaml (P8 near the right border), 1 m in front of
// the reference camera (f = 500, 500 x 500 px).
Eigen::Matrix3Xd updated_L_object() {
  Eigen::Matrix3Xd o_P(3, 8);
  o_P << -0.10, 0.10, 0.10, -0.10, -0.05, 0.07, 0.06, 0.36,  //
      -0.10, -0.10, 0.10, 0.10, -0.06, -0.04, 0.08, 0.03,     //
      0.00, 0.00, 0.00, 0.00, 0.15, 0.10, 0.12, -0.05;
  return o_P;
}

struct LoopOutcome {
  int most_lost = 0;             // points not measured, worst step
  double closest = 1e9;          // px, the smallest distance of a measured point to a border
  double final_position = 0.0;  // m, |t(cd M c)| at the end
};

// 8 s of the ideal loop at dt = 0.01 s (pose integrated exactly, as the simulator does).
template <class Law>
LoopOutcome closed_loop(const Law& law, const wvs::Camera& camera, const wvs::Pose& cdMo, const Eigen::Matrix3Xd& o_P,
                        wvs::Pose cMo) {
  LoopOutcome out;
  auto ws = law.make_workspace();
  auto m = wvs::FeatureMeasurement::of_size(static_cast<int>(o_P.cols()));
  for (int k = 0; k < 800; ++k) {
    wvs::test::measure(camera, cMo, o_P, m);
    out.most_lost = std::max(out.most_lost, static_cast<int>(o_P.cols() - m.measured.count()));
    for (int i = 0; i < o_P.cols(); ++i)
      if (m.measured(i)) {
        const auto p = m.pixels.col(i);
        out.closest = std::min({out.closest, p.x(), 500.0 - p.x(), p.y(), 500.0 - p.y()});
      }
    cMo = wvs::integrate_camera_twist(cMo, law.compute(camera, m, ws).v_c, 0.01);
  }
  out.final_position = (cdMo * cMo.inverse()).t.norm();
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_point_the_unconstrained_law_loses_is_kept_at_least_margin_inside) {
  // L-hat = L(s*, Z*) (Section VI-A-1), the camera started turned 1 rad about its axis, 0.15 rad
  // about y and 0.1 m aside: the classic law's eight-point task drives a point out of the image
  // (no perturbation: the law alone); the QP law's barriers keep every point 10 px inside.
  wvs::Camera camera;
  camera.intrinsics = {500.0, 500.0, 0.0, 250.0, 250.0};
  camera.bounds = {0.0, 500.0, 0.0, 500.0};
  const Eigen::Matrix3Xd o_P = updated_L_object();
  const wvs::Pose cdMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero());
  const wvs::ReferenceFeatures reference = wvs::test::reference_features(camera, cdMo, o_P);
  const wvs::Pose cMo =
      wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.15, 1.0)) * cdMo;
  auto options = qp_options(false, 1.0, 0.0);
  options.law.interaction = wvs::InteractionEstimate::kDesired;
  options.visibility.margin = 10.0;
  const wvs::VisibilityQpLaw qp(options, reference);
  const wvs::ImageBasedLaw classic(qp.unconstrained_law().options(), reference);
  const LoopOutcome unconstrained = closed_loop(classic, camera, cdMo, o_P, cMo);
  const LoopOutcome constrained = closed_loop(qp, camera, cdMo, o_P, cMo);
  BOOST_TEST(unconstrained.most_lost >= 1);  // the control: without barriers a point leaves
  BOOST_TEST(constrained.most_lost == 0);
  BOOST_TEST(constrained.closest >= options.visibility.margin);  // 10.79 px when written
  BOOST_TEST(constrained.final_position <= 1e-3);  // m: and it still converges
}

BOOST_AUTO_TEST_SUITE_END()  // visibility_qp_law_test
