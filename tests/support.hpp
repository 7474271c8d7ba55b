#pragma once
// Shared helpers of the wvs tests: a printable matrix comparison and a standard scene.

#include <Eigen/Core>
#include <boost/test/unit_test.hpp>
#include <random>
#include <sstream>

#include "wvs/camera.hpp"
#include "wvs/pose.hpp"

namespace wvs::test {

/// Checks |a - b|_max <= tol; on failure prints both matrices.
#define WVS_CHECK_MATRIX_CLOSE(a, b, tol)                                                                 \
  do {                                                                                                   \
    const Eigen::MatrixXd wvs_a_ = (a);                                                                  \
    const Eigen::MatrixXd wvs_b_ = (b);                                                                  \
    BOOST_REQUIRE_EQUAL(wvs_a_.rows(), wvs_b_.rows());                                                   \
    BOOST_REQUIRE_EQUAL(wvs_a_.cols(), wvs_b_.cols());                                                   \
    const double wvs_err_ = (wvs_a_ - wvs_b_).cwiseAbs().maxCoeff();                                     \
    std::ostringstream wvs_os_;                                                                          \
    wvs_os_ << #a << " =\n" << wvs_a_ << "\n" << #b << " =\n" << wvs_b_ << "\nmax |diff| = " << wvs_err_ \
            << " > " << (tol);                                                                           \
    BOOST_CHECK_MESSAGE(wvs_err_ <= (tol), wvs_os_.str());                                               \
  } while (false)

/// A non-planar object: 8 points on two planes, 0.5 m apart in depth, in the object frame (metres).
inline Eigen::Matrix3Xd non_planar_object() {
  Eigen::Matrix3Xd o_P(3, 8);
  o_P << -0.10, 0.10, 0.10, -0.10, -0.05, 0.07, 0.06, -0.08,  //
      -0.10, -0.10, 0.10, 0.10, -0.06, -0.04, 0.08, 0.05,     //
      0.00, 0.00, 0.00, 0.00, 0.15, 0.10, 0.12, 0.08;
  return o_P;
}

/// The reference pose: the object 1 m in front of the camera, slightly turned.
inline Pose reference_pose() {
  return Pose::from_translation_rotation_vector(Eigen::Vector3d(0.01, -0.02, 1.0), Eigen::Vector3d(0.05, -0.03, 0.02));
}

inline Camera paper_camera() {
  Camera camera;
  camera.intrinsics = {600.0, 600.0, 0.0, 250.0, 250.0};
  camera.bounds = {0.0, 500.0, 0.0, 500.0};
  return camera;
}

/// A random upper-triangular K with skew and an off-centre principal point.
inline Intrinsics random_intrinsics(std::mt19937& rng) {
  std::uniform_real_distribution<double> f(400.0, 1200.0), s(-20.0, 20.0), c(200.0, 300.0);
  return {f(rng), f(rng), s(rng), c(rng), c(rng)};
}

inline Vector6d random_twist(std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  Vector6d v;
  for (int i = 0; i < 6; ++i) v(i) = g(rng);
  return v;
}

/// The exponent f = f(u) + f(v) of gamma_uv = exp(-f) for the default bell (n = m = 4) on the
/// 500 x 500 image of paper_camera(), in long double and independently of weight.cpp:
/// |x - 250|^8 / (x (500 - x))^4 per coordinate.
inline long double bell_exponent_44(const Eigen::Vector2d& p) {
  const auto f = [](long double x) {
    const long double d = x - 250.0L, P = x * (500.0L - x);
    return (d * d * d * d * d * d * d * d) / (P * P * P * P);
  };
  return f(p.x()) + f(p.y());
}

}  // namespace wvs::test
