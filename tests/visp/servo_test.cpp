// wvs::visp::Servo against ViSP's vpServo: the same calls, the same twists (weighting off), for
// every supported interaction matrix type, gain and option; what it refuses, by name; the weights
// and the visibility that vpServo lacks; continuity when a point leaves the image with the weights.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>
#include <vector>

#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeatureBuilder.h>

#include "wvs/errors.hpp"
#include "wvs/visp/servo.hpp"

namespace {

// The scene of ViSP's tutorial-ibvs-4pts, with a fifth point off the plane (a non-planar target
// keeps L-hat well conditioned for every interaction type).
struct Scene {
  std::vector<vpPoint> points;
  vpHomogeneousMatrix cdMo = vpHomogeneousMatrix(0, 0, 0.75, 0, 0, 0);
  Scene() {
    const double o_P[5][3] = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}, {0.02, 0.03, 0.05}};
    for (const auto& P : o_P) {
      points.emplace_back();
      points.back().setWorldCoordinates(P[0], P[1], P[2]);
    }
  }
  void features(const vpHomogeneousMatrix& cMo, std::vector<vpFeaturePoint>& s) {
    s.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      points[i].track(cMo);
      vpFeatureBuilder::create(s[i], points[i]);
    }
  }
};

double max_abs_difference(const vpColVector& a, const vpColVector& b) {
  BOOST_REQUIRE_EQUAL(a.getRows(), b.getRows());
  double worst = 0.0;
  for (unsigned i = 0; i < a.getRows(); ++i) worst = std::max(worst, std::fabs(a[i] - b[i]));
  return worst;
}

vpHomogeneousMatrix random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> t(-0.05, 0.05), r(-0.15, 0.15);
  return vpHomogeneousMatrix(t(rng), t(rng), 0.75 + t(rng), r(rng), r(rng), r(rng));
}

}  // namespace

BOOST_AUTO_TEST_CASE(each_interaction_type_gives_vpservo_twist_error_matrix_and_rank) {
  Scene scene;
  std::vector<vpFeaturePoint> s_star, s;
  scene.features(scene.cdMo, s_star);
  std::mt19937 rng(27);
  vpMatrix L_user(10, 6);  // USER_DEFINED: L* scaled, a constant L-hat no other type gives
  {
    for (unsigned i = 0; i < 5; ++i) {
      const vpMatrix L_i = s_star[i].interaction();
      for (unsigned r = 0; r < 2; ++r)
        for (unsigned c = 0; c < 6; ++c) L_user[2 * i + r][c] = 1.3 * L_i[r][c];
    }
  }
  int compared = 0;
  for (auto type : {vpServo::CURRENT, vpServo::DESIRED, vpServo::MEAN, vpServo::USER_DEFINED}) {
    vpServo theirs;
    wvs::visp::Servo ours;
    theirs.setServo(vpServo::EYEINHAND_CAMERA);
    ours.setServo(vpServo::EYEINHAND_CAMERA);
    theirs.setInteractionMatrixType(type, vpServo::PSEUDO_INVERSE);
    ours.setInteractionMatrixType(type, vpServo::PSEUDO_INVERSE);
    theirs.setLambda(0.7);
    ours.setLambda(0.7);
    scene.features(random_pose(rng), s);
    for (size_t i = 0; i < s.size(); ++i) {
      theirs.addFeature(s[i], s_star[i]);
      ours.addFeature(s[i], s_star[i]);
    }
    if (type == vpServo::USER_DEFINED) {
      theirs.L = L_user;
      ours.setInteractionMatrix(L_user);
    }
    for (int k = 0; k < 10; ++k) {
      BOOST_TEST_CONTEXT("interaction type " << type << ", pose " << k) {
        scene.features(random_pose(rng), s);  // the features the tasks hold, updated in place
        const vpColVector v_theirs = theirs.computeControlLaw();
        const vpColVector v_ours = ours.computeControlLaw();
        // Normal equations against ViSP's SVD: cond(L)^2 eps relative, cond(L) ~ 30 here.
        BOOST_TEST(max_abs_difference(v_ours, v_theirs) <= 1e-12 * (1.0 + v_theirs.frobeniusNorm()));
        // s - s* and L-hat are the same numbers (ViSP's and wvs's interaction matrix: 1e-15 of |L| ~ 5).
        BOOST_TEST(max_abs_difference(ours.getError(), theirs.getError()) == 0.0);
        const vpMatrix L_ours = ours.getInteractionMatrix(), L_theirs = theirs.getInteractionMatrix();
        BOOST_TEST((L_ours - L_theirs).frobeniusNorm() <= 1e-14);
        BOOST_TEST(ours.getTaskRank() == theirs.getTaskRank());
        BOOST_TEST(v_theirs.frobeniusNorm() > 1e-3);  // the poses are off the reference: a twist to compare
        ++compared;
      }
    }
  }
  BOOST_TEST(compared == 40);
}

namespace {

// A closed loop on vpSimulatorCamera (the tutorial's, 40 ms), any task type; the twists.
template <class Task>
std::vector<vpColVector> closed_loop(Task& task, Scene& scene, const vpHomogeneousMatrix& cMo_start, bool smooth_start,
                                     int steps) {
  std::vector<vpFeaturePoint> s, s_star;
  scene.features(scene.cdMo, s_star);
  scene.features(cMo_start, s);
  for (size_t i = 0; i < s.size(); ++i) task.addFeature(s[i], s_star[i]);
  vpSimulatorCamera robot;
  robot.setSamplingTime(0.04);
  vpHomogeneousMatrix wMc;
  robot.getPosition(wMc);
  const vpHomogeneousMatrix wMo = wMc * cMo_start;
  std::vector<vpColVector> twists;
  for (int k = 0; k < steps; ++k) {
    robot.getPosition(wMc);
    scene.features(wMc.inverse() * wMo, s);
    const vpColVector v = smooth_start ? task.computeControlLaw(k * 0.04) : task.computeControlLaw();
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
    twists.push_back(v);
  }
  return twists;
}

}  // namespace

BOOST_AUTO_TEST_CASE(adaptive_gain_smooth_start_and_dof_give_vpservo_twists_over_a_closed_loop) {
  const vpHomogeneousMatrix cMo_start(0.05, -0.04, 0.85, vpMath::rad(5), vpMath::rad(-5), vpMath::rad(20));
  vpColVector dof(6, 1.0);
  dof[5] = 0.0;
  struct Case {
    const char* name;
    bool adaptive_from_object, adaptive_from_values, smooth, mask;
  };
  // The dof mask with the smooth start is left out: ViSP 3.5's computeControlLaw(t) ignores
  // setCameraDoF (tests/visp/visp_agreement_test.cpp), wvs honours it (the next test).
  for (const Case& c : {Case{"constant gain", false, false, false, false}, Case{"vpAdaptiveGain", true, false, false, false},
                        Case{"setLambda(4, 0.4, 30)", false, true, false, false},
                        Case{"vpAdaptiveGain + smooth start", true, false, true, false},
                        Case{"constant gain + smooth start", false, false, true, false},
                        Case{"dof mask", false, false, false, true}, Case{"vpAdaptiveGain + dof mask", true, false, false, true}}) {
    BOOST_TEST_CONTEXT(c.name) {
      Scene scene_theirs, scene_ours;
      vpServo theirs;
      wvs::visp::Servo ours;
      theirs.setServo(vpServo::EYEINHAND_CAMERA);
      ours.setServo(vpServo::EYEINHAND_CAMERA);
      theirs.setInteractionMatrixType(vpServo::CURRENT);
      ours.setInteractionMatrixType(vpServo::CURRENT);
      const vpAdaptiveGain gain(4, 0.4, 30);
      if (c.adaptive_from_object) {
        theirs.setLambda(gain);
        ours.setLambda(gain);
      } else if (c.adaptive_from_values) {
        theirs.setLambda(4, 0.4, 30);
        ours.setLambda(4, 0.4, 30);
      } else {
        theirs.setLambda(0.5);
        ours.setLambda(0.5);
      }
      if (c.mask) {
        theirs.setCameraDoF(dof);
        ours.setCameraDoF(dof);
      }
      const auto v_theirs = closed_loop(theirs, scene_theirs, cMo_start, c.smooth, 100);
      const auto v_ours = closed_loop(ours, scene_ours, cMo_start, c.smooth, 100);
      double worst = 0.0;
      for (size_t k = 0; k < v_theirs.size(); ++k)
        worst = std::max(worst, max_abs_difference(v_ours[k], v_theirs[k]) / (1.0 + v_theirs[k].frobeniusNorm()));
      // Normal equations against ViSP's SVD (cond(L)^2 eps per step, cond(L) ~ 30) over a loop
      // whose poses drift apart by as much; the recovered vpAdaptiveGain adds ~1e-15 relative.
      BOOST_TEST(worst <= 1e-12);
      BOOST_TEST(v_theirs[10].frobeniusNorm() > 1e-3);
      if (c.smooth) BOOST_TEST(v_theirs.front().frobeniusNorm() <= 1e-15);
      if (c.mask) BOOST_TEST(v_ours[10][5] == 0.0);
      BOOST_TEST_MESSAGE(c.name << ": worst relative difference " << worst);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_dof_mask_holds_with_the_smooth_start_where_vpservo_ignores_it) {
  const vpHomogeneousMatrix cMo_start(0.05, -0.04, 0.85, vpMath::rad(5), vpMath::rad(-5), vpMath::rad(20));
  vpColVector dof(6, 1.0);
  dof[5] = 0.0;
  Scene scene_theirs, scene_ours;
  vpServo theirs;
  wvs::visp::Servo ours;
  theirs.setServo(vpServo::EYEINHAND_CAMERA);
  ours.setServo(vpServo::EYEINHAND_CAMERA);
  theirs.setLambda(0.5);
  ours.setLambda(0.5);
  theirs.setCameraDoF(dof);
  ours.setCameraDoF(dof);
  const auto v_theirs = closed_loop(theirs, scene_theirs, cMo_start, true, 20);
  const auto v_ours = closed_loop(ours, scene_ours, cMo_start, true, 20);
  BOOST_TEST(std::fabs(v_theirs[10][5]) > 1e-4);  // ViSP 3.5 moves wz, left out
  BOOST_TEST(v_ours[10][5] == 0.0);
}

BOOST_AUTO_TEST_CASE(the_comparison_with_vpservo_can_fail) {
  // Negative control: another gain on one side, the twists differ.
  Scene scene_theirs, scene_ours;
  const vpHomogeneousMatrix cMo_start(0.05, -0.04, 0.85, vpMath::rad(5), vpMath::rad(-5), vpMath::rad(20));
  vpServo theirs;
  wvs::visp::Servo ours;
  theirs.setServo(vpServo::EYEINHAND_CAMERA);
  theirs.setLambda(0.5);
  ours.setLambda(0.6);
  const auto v_theirs = closed_loop(theirs, scene_theirs, cMo_start, false, 2);
  const auto v_ours = closed_loop(ours, scene_ours, cMo_start, false, 2);
  BOOST_TEST(max_abs_difference(v_ours[0], v_theirs[0]) > 0.1 * v_theirs[0].frobeniusNorm());
}

BOOST_AUTO_TEST_CASE(what_vpservo_offers_and_wvs_does_not_is_refused_by_name) {
  wvs::visp::Servo task;
  auto field_of = [](auto&& call) -> std::string {
    try {
      call();
    } catch (const wvs::InvalidInput& e) {
      BOOST_TEST_MESSAGE(e.what());
      return e.field();
    }
    return "(nothing thrown)";
  };
  BOOST_TEST(field_of([&] { task.setServo(vpServo::EYETOHAND_L_cVe_eJe); }) == "servo_type");
  BOOST_TEST(field_of([&] { task.setServo(vpServo::EYEINHAND_L_cVe_eJe); }) == "servo_type");
  BOOST_TEST(field_of([&] { task.setInteractionMatrixType(vpServo::CURRENT, vpServo::TRANSPOSE); }) == "inversion_type");
  BOOST_TEST(field_of([&] { task.setLambda(-1.0); }) == "lambda");
  BOOST_TEST(field_of([&] { task.setLambda(std::nan("")); }) == "lambda");
  BOOST_TEST(field_of([&] { task.setLambda(vpAdaptiveGain(0.4, 4, 30)); }) == "lambda.at_infinity");
  BOOST_TEST(field_of([&] { task.setMu(0.0); }) == "smooth_start.mu");
  BOOST_TEST(field_of([&] { task.setCameraDoF(vpColVector(5, 1.0)); }) == "dof");
  BOOST_TEST(field_of([&] { task.setCameraDoF(vpColVector(6, 0.0)); }) == "dof");
  BOOST_TEST(field_of([&] { task.setVisible(0, false); }) == "feature");
  BOOST_TEST(field_of([&] { task.setWeighting(vpCameraParameters(800, 800, 320, 240), 0, 480, wvs::BellShape{}); }) == "width");
  BOOST_TEST(field_of([&] { task.setWeighting(vpCameraParameters(800, 800, 320, 240), 640, 480, wvs::BellShape{-1, 3}); }) ==
             "weighting.n");
  BOOST_TEST(field_of([&] { task.getError(); }) == "getError");
  // No gain: refused (vpServo would servo with its default; a gain moves a robot, it has no default).
  Scene scene;
  std::vector<vpFeaturePoint> s, s_star;
  scene.features(scene.cdMo, s_star);
  scene.features(vpHomogeneousMatrix(0.01, 0, 0.8, 0, 0, 0), s);
  for (size_t i = 0; i < s.size(); ++i) task.addFeature(s[i], s_star[i]);
  BOOST_TEST(field_of([&] { task.computeControlLaw(); }) == "lambda");
  task.setLambda(0.5);
  task.setInteractionMatrixType(vpServo::CURRENT);
  s[2].set_Z(-1.0);  // a point behind the camera, L-hat current needs its depth
  BOOST_TEST(field_of([&] { task.computeControlLaw(); }) == "points[2].Z");
  s[2].set_Z(0.8);
  task.setInteractionMatrixType(vpServo::USER_DEFINED);
  task.setInteractionMatrix(vpMatrix(8, 6));  // 4 points' rows for a task of 5
  BOOST_TEST(field_of([&] { task.computeControlLaw(); }) == "user_interaction");
  task.setInteractionMatrixType(vpServo::CURRENT);
  BOOST_TEST(field_of([&] { task.computeControlLaw(); }) == "(nothing thrown)");
  for (unsigned i = 0; i < 5; ++i) task.setVisible(i, false);
  BOOST_TEST(field_of([&] { task.computeControlLaw(); }) == "points");  // InsufficientFeatures: no point left
}

BOOST_AUTO_TEST_CASE(a_recovered_vpadaptivegain_gives_the_same_gain_as_vpadaptivegain) {
  // ViSP keeps a, b, c private: the gain is recovered from its values, and must be ViSP's at any x.
  for (const auto& [at_zero, at_inf, slope] : {std::tuple{4.0, 0.4, 30.0}, std::tuple{2.0, 0.1, 1e4}, std::tuple{1.0, 0.9, 1e-3}}) {
    const vpAdaptiveGain theirs(at_zero, at_inf, slope);
    wvs::visp::Servo task;
    task.setLambda(theirs);
    const wvs::AdaptiveGain ours = *task.options().control.adaptive_gain;
    for (double x : {0.0, 1e-4, 1e-2, 0.1, 1.0, 10.0}) {
      // 1e-14 relative: the log recovers b to a few eps (1 + c/a), times b x <= ~30 here.
      BOOST_TEST(std::fabs(ours(x) - theirs.value_const(x)) <= 1e-14 * theirs.value_const(x), "x = " << x);
    }
  }
  wvs::visp::Servo constant;
  constant.setLambda(vpAdaptiveGain(0.8));  // a constant vpAdaptiveGain is a constant gain
  BOOST_TEST(!constant.options().control.adaptive_gain.has_value());
  BOOST_TEST(constant.options().lambda == 0.8);
}

BOOST_AUTO_TEST_CASE(a_point_not_visible_is_not_read_and_leaves_the_task) {
  // Weighting off: setVisible(i, false) is vpServo with the point not added.
  Scene scene;
  std::vector<vpFeaturePoint> s, s_star;
  scene.features(scene.cdMo, s_star);
  scene.features(vpHomogeneousMatrix(0.03, -0.02, 0.8, 0.05, 0.02, 0.1), s);
  wvs::visp::Servo ours;
  vpServo theirs;
  theirs.setServo(vpServo::EYEINHAND_CAMERA);
  ours.setLambda(0.5);
  theirs.setLambda(0.5);
  for (size_t i = 0; i < s.size(); ++i) {
    ours.addFeature(s[i], s_star[i]);
    if (i != 1) theirs.addFeature(s[i], s_star[i]);
  }
  const vpColVector all = ours.computeControlLaw();
  ours.setVisible(1, false);
  s[1].set_x(std::nan(""));  // a lost point's coordinates are whatever the tracker left: not read
  const vpColVector v = ours.computeControlLaw();
  const vpColVector v_theirs = theirs.computeControlLaw();
  BOOST_TEST(max_abs_difference(v, v_theirs) <= 1e-12 * (1.0 + v_theirs.frobeniusNorm()));  // as above
  BOOST_TEST(max_abs_difference(v, all) > 1e-4);  // and it did change the twist
  BOOST_TEST(ours.getWeights()[1] == 0.0);
  BOOST_TEST(ours.getWeights()[0] == 1.0);
  BOOST_TEST(ours.getError()[2] == 0.0);
  BOOST_TEST(ours.getDiagnostics().measured_points == 4);
}

BOOST_AUTO_TEST_CASE(weights_are_the_bell_of_each_pixel_and_vanish_at_the_border) {
  const vpCameraParameters cam(800, 800, 320, 240);
  Scene scene;
  std::vector<vpFeaturePoint> s, s_star;
  scene.features(scene.cdMo, s_star);
  scene.features(vpHomogeneousMatrix(0.03, -0.02, 0.8, 0.05, 0.02, 0.1), s);
  wvs::visp::Servo task;
  task.setLambda(0.5);
  task.setWeighting(cam, 640, 480, wvs::BellShape{4, 4});
  for (size_t i = 0; i < s.size(); ++i) task.addFeature(s[i], s_star[i]);
  task.computeControlLaw();
  const vpColVector w = task.getWeights();
  const wvs::ImageBounds bounds{0, 640, 0, 480};
  for (unsigned i = 0; i < w.getRows(); ++i) {
    double u = 0.0, v = 0.0;
    vpMeterPixelConversion::convertPoint(cam, s[i].get_x(), s[i].get_y(), u, v);
    // The same pixel to rounding (x -> u -> x): 1e-12 of a weight <= 1.
    BOOST_TEST(std::fabs(w[i] - wvs::point_weight(Eigen::Vector2d(u, v), bounds, wvs::BellShape{4, 4})) <= 1e-12);
    BOOST_TEST(w[i] > 0.0);
    BOOST_TEST(w[i] < 1.0);
  }
  // A point pushed beyond the right border: weight 0, not read (its depth may be anything there).
  s[0].set_x((650.0 - 320.0) / 800.0);
  s[0].set_Z(-1.0);
  task.computeControlLaw();
  BOOST_TEST(task.getWeights()[0] == 0.0);
  BOOST_TEST(task.getDiagnostics().measured_points == 4);
}

namespace {

// The scene of examples/visp/tutorial-ibvs-4pts-leaving.cpp: L-hat desired, a start from which a
// point leaves a 640 x 480 image for a while and comes back; the tracker's state through
// setVisible. The largest change of the twist between two steps over a run of 8 s at dt.
double largest_step(bool weighting, double dt, int& crossings) {
  const vpCameraParameters cam(800, 800, 320, 240);
  Scene scene;
  scene.points.pop_back();  // the tutorial's four points
  std::vector<vpFeaturePoint> s, s_star;
  scene.features(scene.cdMo, s_star);
  const vpHomogeneousMatrix cMo_start(0.15, -0.1, 1., vpMath::rad(10), vpMath::rad(-10), vpMath::rad(70));
  scene.features(cMo_start, s);
  wvs::visp::Servo task;
  task.setInteractionMatrixType(vpServo::DESIRED);
  task.setLambda(0.5);
  if (weighting) task.setWeighting(cam, 640, 480, wvs::BellShape{4, 4});
  for (size_t i = 0; i < s.size(); ++i) task.addFeature(s[i], s_star[i]);
  vpSimulatorCamera robot;
  robot.setSamplingTime(dt);
  vpHomogeneousMatrix wMc;
  robot.getPosition(wMc);
  const vpHomogeneousMatrix wMo = wMc * cMo_start;
  vpColVector previous;
  double largest = 0.0;
  bool was_inside[4] = {true, true, true, true};
  crossings = 0;
  for (int k = 0; k < static_cast<int>(std::lround(8.0 / dt)); ++k) {
    robot.getPosition(wMc);
    scene.features(wMc.inverse() * wMo, s);
    for (unsigned i = 0; i < 4; ++i) {
      double u = 0.0, v = 0.0;
      vpMeterPixelConversion::convertPoint(cam, s[i].get_x(), s[i].get_y(), u, v);
      const bool inside = u > 0 && u < 640 && v > 0 && v < 480;
      task.setVisible(i, inside);  // the tracker's state
      if (inside != was_inside[i]) ++crossings;
      was_inside[i] = inside;
    }
    const vpColVector v = task.computeControlLaw();
    if (k > 0) largest = std::max(largest, (v - previous).frobeniusNorm());
    previous = v;
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
  }
  return largest;
}

}  // namespace

BOOST_AUTO_TEST_CASE(with_weights_the_twist_stays_continuous_as_a_point_leaves_where_vpservo_jumps) {
  // The paper's measure: the largest step at dt over the same at dt/10; ~10 continuous, ~1 a jump.
  int crossings = 0, crossings_10 = 0;
  const double weighted = largest_step(true, 0.04, crossings) / largest_step(true, 0.004, crossings_10);
  BOOST_TEST_MESSAGE("weighted: ratio " << weighted << ", " << crossings << " border crossings");
  BOOST_TEST(crossings >= 1);  // the scene does what it is for: a point leaves
  BOOST_TEST(crossings_10 == crossings);
  const double classic = largest_step(false, 0.04, crossings) / largest_step(false, 0.004, crossings_10);
  BOOST_TEST_MESSAGE("unweighted (vpServo's law): ratio " << classic);
  BOOST_TEST(weighted >= 5.0);  // halfway between a jump (1) and a continuous twist (10)
  BOOST_TEST(classic <= 2.0);
}
