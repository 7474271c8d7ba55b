// With weighting off, wvs's image-based law is ViSP's vpServo (EYEINHAND_CAMERA, PSEUDO_INVERSE):
// the same velocity for the same inputs, for L-hat current, desired and mean; and, over whole
// closed loops on vpSimulatorCamera, for each control option of control.hpp against its ViSP
// counterpart (vpAdaptiveGain, computeControlLaw(t), vpRobot::saturateVelocities, setCameraDoF,
// USER_DEFINED). Built only with -DWVS_WITH_VISP=ON (Debian's libvisp-dev).
#include <boost/test/unit_test.hpp>
#include <random>
#include <visp3/robot/vpRobot.h>
#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

#include "../scene.hpp"
#include "wvs/image_based_law.hpp"

namespace {

wvs::Vector6d visp_velocity(const wvs::ReferenceFeatures& reference, const wvs::Camera& camera,
                            const wvs::FeatureMeasurement& m, vpServo::vpServoIteractionMatrixType type) {
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(type, vpServo::PSEUDO_INVERSE);
  task.setLambda(0.5);
  std::vector<vpFeaturePoint> s(static_cast<size_t>(m.measured.count())), s_star(s.size());
  size_t j = 0;
  for (int i = 0; i < m.measured.size(); ++i) {
    if (!m.measured(i)) continue;  // a point out of view is not a feature
    const Eigen::Vector2d mi = camera.intrinsics.normalized(m.pixels.col(i));
    const Eigen::Vector2d ms = reference.camera.intrinsics.normalized(reference.pixels.col(i));
    s[j].buildFrom(mi.x(), mi.y(), m.depths(i));
    s_star[j].buildFrom(ms.x(), ms.y(), reference.depths(i));
    task.addFeature(s[j], s_star[j]);
    ++j;
  }
  const vpColVector v = task.computeControlLaw();
  wvs::Vector6d out;
  for (unsigned k = 0; k < 6; ++k) out(k) = v[k];
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(unweighted_law_agrees_with_visp_vpservo_to_rounding) {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::Pose cdMo = wvs::test::reference_pose();
  const auto reference = wvs::test::reference_features(camera, cdMo, o_P);
  std::mt19937 rng(21);
  const std::pair<wvs::InteractionEstimate, vpServo::vpServoIteractionMatrixType> types[] = {
      {wvs::InteractionEstimate::kCurrent, vpServo::CURRENT},
      {wvs::InteractionEstimate::kDesired, vpServo::DESIRED},
      {wvs::InteractionEstimate::kMean, vpServo::MEAN}};
  int compared = 0;
  for (const auto& [ours, theirs] : types) {
    wvs::ImageBasedLawOptions options;
    options.weighting = false;
    options.interaction = ours;
    const wvs::ImageBasedLaw law(options, reference);
    auto ws = law.make_workspace();
    auto m = wvs::FeatureMeasurement::of_size(law.size());
    for (int k = 0; k < 20; ++k) {
      const wvs::Pose cMo = wvs::integrate_camera_twist(cdMo, wvs::test::random_twist(rng, 0.2), 1.0);
      wvs::test::measure(camera, cMo, o_P, m);
      if (m.measured.count() < 4) continue;
      const wvs::Vector6d v_visp = visp_velocity(reference, camera, m, theirs);
      // Normal equations against ViSP's SVD: cond(L)^2 eps relative, cond(L) ~ 30 here.
      WVS_CHECK_MATRIX_CLOSE(law.compute(camera, m, ws).v_c, v_visp, 1e-12 * (1.0 + v_visp.norm()));
      ++compared;
    }
  }
  BOOST_CHECK_GE(compared, 30);
}

namespace {

// The options of control.hpp, as bits, each with its ViSP counterpart.
enum Option : unsigned {
  kAdaptiveGain = 1,  // vpServo::setLambda(4, 0.4, 30): a vpAdaptiveGain
  kSmoothStart = 2,   // vpServo::computeControlLaw(t)
  kSaturation = 4,    // vpRobot::saturateVelocities
  kDofMask = 8,       // vpServo::setCameraDoF
  kUserDefined = 16,  // vpServo::USER_DEFINED with vpServo::L set
  kOptionCount = 5,
};

std::string option_name(unsigned options) {
  const char* names[] = {"adaptive gain", "smooth start", "saturation", "dof mask", "user-defined L-hat"};
  std::string out;
  for (unsigned b = 0; b < kOptionCount; ++b)
    if (options & (1u << b)) out += (out.empty() ? "" : " + ") + std::string(names[b]);
  return out.empty() ? "none" : out;
}

bool has(unsigned set, Option one) { return (set & one) != 0; }

const wvs::Vector6d kMaxVelocity = (wvs::Vector6d() << 0.004, 0.004, 0.005, 0.01, 0.01, 0.01).finished();
const wvs::DofMask kDof = (wvs::DofMask() << true, true, true, true, true, false).finished();

vpHomogeneousMatrix to_visp(const wvs::Pose& aMb) {
  vpHomogeneousMatrix out;
  for (unsigned i = 0; i < 3; ++i) {
    for (unsigned j = 0; j < 3; ++j) out[i][j] = aMb.R(i, j);
    out[i][3] = aMb.t(i);
  }
  return out;
}

wvs::Pose from_visp(const vpHomogeneousMatrix& aMb) {
  wvs::Pose out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.R(i, j) = aMb[static_cast<unsigned>(i)][static_cast<unsigned>(j)];
    out.t(i) = aMb[static_cast<unsigned>(i)][3];
  }
  return out;
}

void set_up(vpSimulatorCamera& robot, const wvs::Pose& cMo, double dt) {
  robot.setSamplingTime(dt);
  // The simulator's own saturation (0.2 m/s and 0.7 rad/s by default) out of the way: the
  // saturation compared is the law's.
  robot.setMaxTranslationVelocity(100.0);
  robot.setMaxRotationVelocity(100.0);
  robot.setPosition(to_visp(cMo.inverse()));  // wMc with w = o
}

// The closed loop of ViSP's vpServo with that option; the twists of every step.
std::vector<wvs::Vector6d> visp_loop(unsigned option, const wvs::ReferenceFeatures& reference,
                                     const Eigen::Matrix3Xd& o_P, const wvs::Pose& cMo_start, double dt, int steps,
                                     const wvs::MatrixX6d& L_user) {
  vpSimulatorCamera robot;
  set_up(robot, cMo_start, dt);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(has(option, kUserDefined) ? vpServo::USER_DEFINED : vpServo::CURRENT,
                                vpServo::PSEUDO_INVERSE);
  if (has(option, kAdaptiveGain)) task.setLambda(4.0, 0.4, 30.0);
  else task.setLambda(0.5);
  if (has(option, kDofMask)) {
    vpColVector dof(6);
    for (unsigned k = 0; k < 6; ++k) dof[k] = kDof(k) ? 1.0 : 0.0;
    task.setCameraDoF(dof);
  }
  const int n = static_cast<int>(o_P.cols());
  std::vector<vpFeaturePoint> s(static_cast<size_t>(n)), s_star(s.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d ms = reference.camera.intrinsics.normalized(reference.pixels.col(i));
    s_star[static_cast<size_t>(i)].buildFrom(ms.x(), ms.y(), reference.depths(i));
    task.addFeature(s[static_cast<size_t>(i)], s_star[static_cast<size_t>(i)]);
  }
  if (has(option, kUserDefined)) {
    task.L.resize(static_cast<unsigned>(2 * n), 6);
    for (int r = 0; r < 2 * n; ++r)
      for (int c = 0; c < 6; ++c) task.L[static_cast<unsigned>(r)][static_cast<unsigned>(c)] = L_user(r, c);
  }
  vpColVector v_max(6);
  for (unsigned k = 0; k < 6; ++k) v_max[k] = kMaxVelocity(static_cast<int>(k));
  std::vector<wvs::Vector6d> twists;
  for (int k = 0; k < steps; ++k) {
    const wvs::Pose cMo = from_visp(robot.getPosition().inverse());
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c_P = cMo * Eigen::Vector3d(o_P.col(i));
      s[static_cast<size_t>(i)].buildFrom(c_P.x() / c_P.z(), c_P.y() / c_P.z(), c_P.z());
    }
    vpColVector v = has(option, kSmoothStart) ? task.computeControlLaw(k * dt) : task.computeControlLaw();
    if (has(option, kSaturation)) v = vpRobot::saturateVelocities(v, v_max);
    wvs::Vector6d out;
    for (unsigned j = 0; j < 6; ++j) out(j) = v[j];
    twists.push_back(out);
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
  }
  task.kill();
  return twists;
}

// The same loop with wvs's unweighted image-based law on its own vpSimulatorCamera.
std::vector<wvs::Vector6d> wvs_loop(unsigned option, bool full_diagnostics, const wvs::Camera& camera,
                                    const wvs::ReferenceFeatures& reference, const Eigen::Matrix3Xd& o_P,
                                    const wvs::Pose& cMo_start, double dt, int steps, const wvs::MatrixX6d& L_user) {
  vpSimulatorCamera robot;
  set_up(robot, cMo_start, dt);
  wvs::ImageBasedLawOptions options;
  options.weighting = false;
  options.full_diagnostics = full_diagnostics;
  if (has(option, kAdaptiveGain)) options.control.adaptive_gain = wvs::AdaptiveGain{4.0, 0.4, 30.0};
  if (has(option, kSmoothStart)) options.control.smooth_start = wvs::SmoothStart{4.0};
  if (has(option, kSaturation)) options.control.max_velocity = kMaxVelocity;
  if (has(option, kDofMask)) options.control.controlled_dof = kDof;
  if (has(option, kUserDefined)) {
    options.interaction = wvs::InteractionEstimate::kUserDefined;
    options.user_interaction = L_user;
  }
  const wvs::ImageBasedLaw law(options, reference);
  auto ws = law.make_workspace();
  auto m = wvs::FeatureMeasurement::of_size(law.size());
  std::vector<wvs::Vector6d> twists;
  for (int k = 0; k < steps; ++k) {
    wvs::test::measure(camera, from_visp(robot.getPosition().inverse()), o_P, m);
    BOOST_REQUIRE_EQUAL(m.measured.count(), law.size());  // the loop keeps every point in view
    ws.control.t = k * dt;
    const wvs::Vector6d v_c = law.compute(camera, m, ws).v_c;
    twists.push_back(v_c);
    vpColVector v(6);
    for (unsigned j = 0; j < 6; ++j) v[j] = v_c(j);
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
  }
  return twists;
}

}  // namespace

BOOST_AUTO_TEST_CASE(each_control_option_agrees_with_vpservo_over_a_whole_closed_loop) {
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::Pose cdMo = wvs::test::reference_pose();
  const auto reference = wvs::test::reference_features(camera, cdMo, o_P);
  // A start 4 cm and 6 degrees away: every point stays in view, the twists start well above the
  // saturation bounds and end far below them.
  const wvs::Pose cMo_start =
      wvs::integrate_camera_twist(cdMo, (wvs::Vector6d() << 0.03, -0.02, 0.02, 0.05, -0.06, 0.08).finished(), 1.0);
  wvs::ImageBasedLawOptions unweighted;
  unweighted.weighting = false;
  const wvs::MatrixX6d L_user = wvs::ImageBasedLaw(unweighted, reference).WL_star() * 1.2;  // L*, scaled
  const double dt = 0.04;
  const int steps = 150;
  // Each option alone, every pair, and all together, except the smooth start with the dof mask:
  // ViSP 3.5's computeControlLaw(double t) builds J1 = L cVa aJe without cJc, so it ignores
  // setCameraDoF (computeControlLaw() applies it); wvs applies the mask with every option (the
  // next test shows ViSP's twist there moves a dof left out).
  const unsigned all = (1u << kOptionCount) - 1;
  std::vector<unsigned> sets{0};
  for (unsigned a = 0; a < kOptionCount; ++a) {
    sets.push_back(1u << a);
    for (unsigned b = a + 1; b < kOptionCount; ++b)
      if (((1u << a) | (1u << b)) != (kSmoothStart | kDofMask)) sets.push_back((1u << a) | (1u << b));
  }
  sets.push_back(all & ~kDofMask);
  sets.push_back(all & ~kSmoothStart);
  for (unsigned option : sets)
    for (bool full : {false, true}) {
      BOOST_TEST_CONTEXT("option " << option_name(option) << ", full diagnostics " << full) {
        const auto theirs = visp_loop(option, reference, o_P, cMo_start, dt, steps, L_user);
        const auto ours = wvs_loop(option, full, camera, reference, o_P, cMo_start, dt, steps, L_user);
        double worst = 0.0;
        int saturated = 0;
        for (int k = 0; k < steps; ++k) {
          // Normal equations against ViSP's SVD: cond(L)^2 eps relative per step, cond(L) ~ 30,
          // and the loops' poses differ by as much: 1e-12 of 1 + |v| holds with a margin of ~10.
          const double error = (ours[k] - theirs[k]).cwiseAbs().maxCoeff() / (1.0 + theirs[k].norm());
          worst = std::max(worst, error);
          if ((theirs[k].cwiseAbs() - kMaxVelocity).maxCoeff() > -1e-15) ++saturated;
        }
        BOOST_TEST(worst <= 1e-12);
        BOOST_TEST_MESSAGE(option_name(option) << (full ? ", full" : ", lean") << ": worst relative difference " << worst
                                               << " over " << steps << " steps, " << saturated << " steps with vpServo's twist at or beyond the bounds");
        // The loops do something: the twist moves the camera and, with the option, changes.
        BOOST_TEST(theirs[10].norm() > 1e-3);
        if (has(option, kSmoothStart)) BOOST_TEST(theirs.front().norm() <= 1e-15);
        if (has(option, kSaturation)) BOOST_TEST(saturated >= 10);
        if (has(option, kDofMask)) BOOST_TEST(ours[5](5) == 0.0);
      }
    }
}

BOOST_AUTO_TEST_CASE(vpservo_ignores_the_dof_mask_in_its_smooth_start_law_and_wvs_does_not) {
  // Why the agreement above leaves out the smooth start with the dof mask: ViSP 3.5 moves wz
  // although setCameraDoF left it out; wvs keeps it at zero, and agrees with ViSP's
  // (without the mask both agree: the first test).
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::Pose cdMo = wvs::test::reference_pose();
  const auto reference = wvs::test::reference_features(camera, cdMo, o_P);
  const wvs::Pose cMo_start =
      wvs::integrate_camera_twist(cdMo, (wvs::Vector6d() << 0.03, -0.02, 0.02, 0.05, -0.06, 0.08).finished(), 1.0);
  const auto theirs = visp_loop(kSmoothStart | kDofMask, reference, o_P, cMo_start, 0.04, 20, wvs::MatrixX6d());
  const auto ours = wvs_loop(kSmoothStart | kDofMask, false, camera, reference, o_P, cMo_start, 0.04, 20,
                             wvs::MatrixX6d());
  BOOST_TEST(std::fabs(theirs[10](5)) > 1e-4);
  BOOST_TEST(ours[10](5) == 0.0);
}

BOOST_AUTO_TEST_CASE(the_closed_loop_comparison_can_fail) {
  // Negative control: the option on one side only (the adaptive gain), the twists disagree.
  const wvs::Camera camera = wvs::test::paper_camera();
  const Eigen::Matrix3Xd o_P = wvs::test::non_planar_object();
  const wvs::Pose cdMo = wvs::test::reference_pose();
  const auto reference = wvs::test::reference_features(camera, cdMo, o_P);
  const wvs::Pose cMo_start =
      wvs::integrate_camera_twist(cdMo, (wvs::Vector6d() << 0.03, -0.02, 0.02, 0.05, -0.06, 0.08).finished(), 1.0);
  const auto theirs = visp_loop(kAdaptiveGain, reference, o_P, cMo_start, 0.04, 20, wvs::MatrixX6d());
  const auto ours = wvs_loop(0, false, camera, reference, o_P, cMo_start, 0.04, 20, wvs::MatrixX6d());
  BOOST_TEST((ours[0] - theirs[0]).norm() > 0.1 * theirs[0].norm());
}
