// Tests of analysis/estimation/include/wvs/estimation/pose_initialisation.hpp: the linear poses
// are exact on exact data, the DLT/POSIT choice is made in pixels of the actual camera, and
// POSIT says when it has not converged.
#include "wvs/estimation/pose_initialisation.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "estimation_test_scene.hpp"

BOOST_AUTO_TEST_SUITE(pose_initialisation_test)

using namespace wvs::test;

namespace {

Eigen::Matrix2Xd normalized_of(const Pose& cMo, const Eigen::Matrix3Xd& o_P) {
  Eigen::Matrix2Xd m(2, o_P.cols());
  for (int i = 0; i < o_P.cols(); ++i) {
    const Eigen::Vector3d c_P = cMo * o_P.col(i);
    m.col(i) = c_P.head<2>() / c_P.z();
  }
  return m;
}

/// The test's own copy of the selection cost: pixels of the given camera, each point truncated at 10 px.
double pixel_cost(const wvs::LinearPose& candidate, const Eigen::Matrix2Xd& m, const Eigen::Matrix3Xd& o_P,
                  const wvs::Intrinsics& K) {
  if (!candidate.cMo) return std::numeric_limits<double>::infinity();
  double c = 0.0;
  for (int i = 0; i < o_P.cols(); ++i) {
    const Eigen::Vector3d c_P = *candidate.cMo * o_P.col(i);
    const Eigen::Vector2d e = K.pixel(c_P.head<2>() / c_P.z()) - K.pixel(m.col(i));
    c += std::min(e.squaredNorm(), 100.0);
  }
  return c;
}

}  // namespace

BOOST_AUTO_TEST_CASE(dlt_and_posit_are_exact_on_exact_data) {
  const Eigen::Matrix3Xd o_P = object();
  const Pose cMo = camera_pose();
  const Eigen::Matrix2Xd m = normalized_of(cMo, o_P);
  const auto dlt = wvs::dlt_pose(m, o_P);
  BOOST_REQUIRE(dlt.cMo.has_value());
  // 1e-9 m: the DLT is exact on exact data up to the SVD's rounding (~1e-13 relative, amplified by
  // the normalisation's condition number).
  BOOST_TEST((dlt.cMo->t - cMo.t).norm() < 1e-9);
  const auto posit = wvs::posit_pose(m, o_P);
  BOOST_REQUIRE(posit.cMo.has_value());
  BOOST_TEST((posit.status == DepthStatus::kConverged), posit.reason);
  // POSIT's fixed point is the exact pose on exact perspective data; 1e-6 m: it stops when eps_i
  // changes by less than 1e-12, and the last SVD solves are good to ~1e-10.
  BOOST_TEST((posit.cMo->t - cMo.t).norm() < 1e-6);
}

BOOST_AUTO_TEST_CASE(the_dlt_posit_choice_is_made_in_pixels_of_the_actual_camera) {
  // One outlier of 20-150 px among 9 points with 1 px noise: linear_pose keeps the candidate with
  // the lower reprojection cost in pixels, each point truncated at 10 px, whatever the focal length.
  // A choice made in normalized coordinates with a fixed scale agrees only at one focal length.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> outlier(20.0, 150.0);
  std::uniform_int_distribution<int> which(0, 8);
  const Eigen::Matrix3Xd o_P = object();
  int wrong = 0;
  int decided = 0;
  for (double f : {200.0, 500.0, 2000.0, 8000.0}) {
    const wvs::Intrinsics K{f, f, 0.0, 250.0, 250.0};
    for (int trial = 0; trial < 40; ++trial) {
      const Pose cMo = camera_pose();
      Eigen::Matrix2Xd m = normalized_of(cMo, o_P);
      for (int i = 0; i < 9; ++i) m.col(i) += Eigen::Vector2d(noise(rng), noise(rng)) / f;
      const double angle = 6.283185307179586 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
      m.col(which(rng)) += outlier(rng) / f * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const auto dlt = wvs::dlt_pose(m, o_P);
      const auto posit = wvs::posit_pose(m, o_P);
      const double c_dlt = pixel_cost(dlt, m, o_P, K);
      const double c_posit = pixel_cost(posit, m, o_P, K);
      // Within 1e-6 relative the two are a tie and either choice is right.
      if (std::abs(c_dlt - c_posit) <= 1e-6 * std::max(c_dlt, c_posit)) continue;
      ++decided;
      const auto chosen = wvs::linear_pose(m, o_P, K);
      const auto expected = c_posit < c_dlt ? wvs::PoseInitialisation::kPosit : wvs::PoseInitialisation::kDlt;
      if (chosen.method != expected) {
        ++wrong;
        BOOST_TEST_MESSAGE("f = " << f << " px, trial " << trial << ": chose " << wvs::to_string(chosen.method)
                                  << ", pixel costs DLT " << c_dlt << ", POSIT " << c_posit);
      }
    }
  }
  BOOST_TEST(decided > 100);  // the property was exercised, not skipped
  BOOST_TEST(wrong == 0);
}

BOOST_AUTO_TEST_CASE(posit_reports_no_convergence_when_its_iteration_does_not_settle) {
  // An object as deep as it is far breaks scaled orthography's assumption and POSIT's iteration
  // may wander: it must then say so, not return its last guess as converged. (It may also settle
  // on a wrong fixed point, 0.2-0.7 m off here: that is a converged iteration, and the model-based
  // estimator's refinement and residual checks are what catch it.)
  Eigen::Matrix3Xd o_P(3, 5);
  o_P << -0.10, 0.10, 0.10, -0.10, 0.00,  //
      -0.10, -0.10, 0.10, 0.10, 0.00,     //
      0.00, 0.05, 0.00, 0.05, 0.10;
  int not_converged = 0;
  for (double scale : {1.0, 2.0, 4.0, 6.0}) {
    for (double z : {0.6, 0.3, 0.15}) {
      const Pose cMo =
          Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, z), Eigen::Vector3d(0.0, -0.15, 0.2));
      const Eigen::Matrix3Xd P = scale * o_P;
      bool in_front = true;
      for (int i = 0; i < 5; ++i) in_front = in_front && (cMo * P.col(i)).z() > 0.02;
      if (!in_front) continue;
      const auto posit = wvs::posit_pose(normalized_of(cMo, P), P);
      if (posit.status == DepthStatus::kConverged) {
        BOOST_TEST(posit.cMo.has_value());
        BOOST_TEST(posit.iterations < wvs::kPositMaxIterations, "scale " << scale << ", z " << z);
        if (scale == 1.0 && z == 0.6)  // 1e-6 m: as in dlt_and_posit_are_exact_on_exact_data
          BOOST_TEST((posit.cMo->t - cMo.t).norm() < 1e-6);
      } else {
        ++not_converged;
        BOOST_TEST((posit.status == DepthStatus::kNoConvergence), posit.reason);
        BOOST_TEST(!posit.cMo.has_value());
        BOOST_TEST(posit.iterations == wvs::kPositMaxIterations);
        BOOST_TEST_MESSAGE("scale " << scale << ", z " << z << ": " << posit.reason);
      }
      // The shallow, far object is the negative control: it converges.
      if (scale == 1.0 && z == 0.6) BOOST_TEST((posit.status == DepthStatus::kConverged), posit.reason);
    }
  }
  BOOST_TEST(not_converged > 0);  // the deep, near ones exercise the report
}

BOOST_AUTO_TEST_CASE(homography_is_exact_on_exact_coplanar_data) {
  Eigen::Matrix3Xd o_P = object();
  o_P.row(2).setZero();
  const Pose cMo = camera_pose();
  const auto pose = wvs::linear_pose(normalized_of(cMo, o_P), o_P, wvs::Intrinsics{500.0, 500.0, 0.0, 250.0, 250.0});
  BOOST_TEST((pose.method == wvs::PoseInitialisation::kHomography));
  BOOST_REQUIRE(pose.cMo.has_value());
  // 1e-9 m: closed form, exact up to the SVD's rounding.
  BOOST_TEST((pose.cMo->t - cMo.t).norm() < 1e-9);
}

BOOST_AUTO_TEST_CASE(collinear_points_are_degenerate_and_three_are_too_few) {
  Eigen::Matrix3Xd line = Eigen::Matrix3Xd::Zero(3, 5);
  line.row(0) << -0.1, -0.05, 0.0, 0.05, 0.1;
  const Pose cMo = camera_pose();
  BOOST_TEST(
      (wvs::linear_pose(normalized_of(cMo, line), line, wvs::Intrinsics{500.0, 500.0, 0.0, 250.0, 250.0}).status ==
       DepthStatus::kDegenerateConfiguration));
  const Eigen::Matrix3Xd three = object().leftCols(3);
  BOOST_TEST(
      (wvs::linear_pose(normalized_of(cMo, three), three, wvs::Intrinsics{500.0, 500.0, 0.0, 250.0, 250.0}).status ==
       DepthStatus::kTooFewPoints));
}

BOOST_AUTO_TEST_SUITE_END()  // pose_initialisation_test
