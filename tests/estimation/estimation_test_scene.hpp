#pragma once
// Shared by the tests of tests/estimation/: a non-planar object of 9 points in front of the
// default camera, its noisy projections and a camera trajectory with parallax.

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "wvs/camera.hpp"
#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/pose.hpp"

namespace wvs::test {

using wvs::Camera;
using wvs::DepthStatus;
using wvs::FeatureMeasurement;
using wvs::Pose;

/// A non-planar object of 9 points, about 0.2 m across and 0.15 m deep (metres, object frame).
inline Eigen::Matrix3Xd object(int n = 9) {
  Eigen::Matrix3Xd o_P(3, 9);
  o_P << -0.10, 0.10, 0.10, -0.10, 0.00, 0.05, -0.06, 0.02, -0.08,  //
      -0.10, -0.10, 0.10, 0.10, 0.00, -0.03, 0.04, 0.08, -0.02,     //
      0.00, 0.05, 0.00, 0.05, 0.10, -0.05, -0.03, 0.08, 0.02;
  return o_P.leftCols(n);
}

inline Pose camera_pose() {
  return Pose::from_translation_rotation_vector(Eigen::Vector3d(0.02, -0.01, 0.6), Eigen::Vector3d(0.1, -0.15, 0.2));
}

inline Eigen::VectorXd true_depths(const Pose& cMo, const Eigen::Matrix3Xd& o_P) {
  Eigen::VectorXd Z(o_P.cols());
  for (int i = 0; i < o_P.cols(); ++i) Z(i) = (cMo * o_P.col(i)).z();
  return Z;
}

/// Pixels of the points seen from cMo, with Gaussian noise of sigma pixels; unmeasured points NaN.
inline FeatureMeasurement measure(const Camera& camera, const Pose& cMo, const Eigen::Matrix3Xd& o_P,
                                  double sigma = 0.0, std::mt19937* rng = nullptr) {
  const int n = static_cast<int>(o_P.cols());
  FeatureMeasurement m = FeatureMeasurement::of_size(n);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c_P = cMo * o_P.col(i);
    m.pixels.col(i) = camera.project(c_P);
    if (sigma > 0.0) m.pixels.col(i) += sigma * Eigen::Vector2d(noise(*rng), noise(*rng));
    m.measured(i) = true;
  }
  return m;
}

inline double max_relative_error(const Eigen::VectorXd& Z, const Eigen::VectorXd& Z_true) {
  return ((Z - Z_true).array() / Z_true.array()).abs().maxCoeff();
}

inline double rms_relative_error(const Eigen::VectorXd& Z, const Eigen::VectorXd& Z_true) {
  return std::sqrt(((Z - Z_true).array() / Z_true.array()).square().mean());
}

/// The camera translates sideways (1 cm per frame, 8 px of parallax at 0.6 m) and turns a little.
inline Pose trajectory(int k) {
  const Pose c0Mck = wvs::exp_se3((wvs::Vector6d() << 0.01, 0.004, 0.002, 0.002, -0.01, 0.003).finished() * k);
  return c0Mck.inverse() * camera_pose();
}

/// cprevMc between frames k-1 and k: the motion the commanded twist integrates to.
inline Pose motion(int k) { return trajectory(k - 1) * trajectory(k).inverse(); }

inline bool no_nan(const wvs::DepthEstimate& r) { return r.depths.allFinite(); }

}  // namespace wvs::test
