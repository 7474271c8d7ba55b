// Tests of wvs/pose.hpp: the exponential map and the integration of a camera twist.
#include "wvs/pose.hpp"

#include <boost/test/unit_test.hpp>
#include <random>

#include "../support.hpp"

BOOST_AUTO_TEST_SUITE(pose_test)

BOOST_AUTO_TEST_CASE(log_inverts_exp_for_random_twists_and_near_zero_rotation) {
  std::mt19937 rng(5);
  for (double scale : {1.0, 0.3, 1e-5, 1e-9}) {
    for (int k = 0; k < 30; ++k) {
      wvs::Vector6d xi = wvs::test::random_twist(rng, scale);
      // log returns the rotation angle in [0, pi]: keep the drawn one below pi.
      if (xi.tail<3>().norm() > 3.0) xi.tail<3>() *= 3.0 / xi.tail<3>().norm();
      const wvs::Pose pose = wvs::exp_se3(xi);
      // R orthonormal to rounding.
      WVS_CHECK_MATRIX_CLOSE(pose.R * pose.R.transpose(), Eigen::Matrix3d::Identity(), 1e-14);
      BOOST_CHECK_CLOSE(pose.R.determinant(), 1.0, 1e-12);
      // log(exp(xi)) = xi: a few eps relative to |xi| (the rotation angle stays below pi).
      WVS_CHECK_MATRIX_CLOSE(wvs::log_se3(pose), xi, 1e-12 * (1.0 + xi.norm()));
    }
  }
}

BOOST_AUTO_TEST_CASE(exp_of_a_twist_is_the_limit_of_many_small_steps) {
  // Integrating a constant twist in n small first-order steps converges to exp (error O(1/n)).
  wvs::Vector6d xi;
  xi << 0.3, -0.2, 0.1, 0.4, -0.5, 0.6;
  wvs::Pose stepped;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    wvs::Pose delta;
    const Eigen::Vector3d w = xi.tail<3>() / n;
    delta.R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    delta.t = xi.head<3>() / n;
    stepped = stepped * delta;
  }
  const wvs::Pose exact = wvs::exp_se3(xi);
  // First-order splitting error ~ |v||w| / (2n) = 1e-5.
  WVS_CHECK_MATRIX_CLOSE(stepped.t, exact.t, 2e-5);
  WVS_CHECK_MATRIX_CLOSE(stepped.R, exact.R, 1e-10);
}

BOOST_AUTO_TEST_CASE(integrating_a_camera_twist_moves_the_camera_not_the_object) {
  // A camera moving forward (vz > 0) brings the object closer: its z in the camera frame drops.
  const wvs::Pose cMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::Zero());
  wvs::Vector6d v_c = wvs::Vector6d::Zero();
  v_c(2) = 0.1;
  const wvs::Pose moved = wvs::integrate_camera_twist(cMo, v_c, 2.0);
  BOOST_CHECK_CLOSE(moved.t.z(), 0.8, 1e-12);
  // A zero twist leaves the pose alone, and the inverse twist brings it back.
  std::mt19937 rng(1);
  const wvs::Vector6d v = wvs::test::random_twist(rng, 0.2);
  const wvs::Pose there = wvs::integrate_camera_twist(cMo, v, 0.5);
  const wvs::Pose back = wvs::integrate_camera_twist(there, -v, 0.5);
  WVS_CHECK_MATRIX_CLOSE(back.t, cMo.t, 1e-14);
  WVS_CHECK_MATRIX_CLOSE(back.R, cMo.R, 1e-14);
}

BOOST_AUTO_TEST_SUITE_END()  // pose_test
