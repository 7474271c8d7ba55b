// Uses wvs::core and wvs::estimation from outside the project: the depths of four points
// estimated from the object's model (wvs::estimation), then one weighted image-based iteration
// with them (wvs::core).
#include <cmath>
#include <iostream>

#include "wvs/estimation/depth_fallback.hpp"
#include "wvs/estimation/model_based_depth_estimator.hpp"
#include "wvs/image_based_law.hpp"

int main() {
  wvs::ReferenceFeatures reference;
  reference.camera = wvs::Camera::centred(500.0, 500.0, 500.0, 500.0);  // fx, fy, image (px): no default camera
  reference.pixels.resize(2, 4);
  reference.pixels << 200, 300, 300, 200, 200, 200, 300, 300;
  reference.depths = Eigen::Vector4d(1.0, 1.1, 1.2, 0.9);
  const wvs::ImageBasedLaw law(wvs::ImageBasedLawOptions{}, reference);
  auto ws = law.make_workspace();

  // A square of 0.2 m seen from 1 m, slightly turned: its pixels, then its depths estimated.
  Eigen::Matrix3Xd o_P(3, 4);
  o_P << -0.1, 0.1, 0.1, -0.1, -0.1, -0.1, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0;
  const wvs::Pose cMo =
      wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.01, 0.0, 1.0), Eigen::Vector3d(0.1, -0.05, 0.0));
  auto measurement = wvs::FeatureMeasurement::of_size(4);
  for (int i = 0; i < 4; ++i) measurement.pixels.col(i) = reference.camera.project(cMo * o_P.col(i));
  measurement.measured.setConstant(true);
  wvs::ModelBasedDepthEstimator estimator(wvs::ModelBasedDepthOptions{}, o_P);
  const auto estimate = estimator.estimate(reference.camera, measurement);
  wvs::DepthFallback fallback(reference.depths);
  fallback.apply(estimate, measurement);
  std::cout << "estimate: " << estimate.brief() << "\ndepths = " << measurement.depths.transpose() << '\n';
  const double Z0 = (cMo * o_P.col(0)).z();
  if (!estimate.usable() || std::abs(measurement.depths(0) - Z0) > 1e-6 * Z0) return 1;

  const auto& out = law.compute(reference.camera, measurement, ws);
  std::cout << "v_c = " << out.v_c.transpose() << '\n';
  return out.v_c.allFinite() && out.v_c.norm() > 0.0 ? 0 : 1;
}
