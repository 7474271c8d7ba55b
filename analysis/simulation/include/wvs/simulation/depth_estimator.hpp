#pragma once
/// @file depth_estimator.hpp
/// What the simulator asks of a depth source: a closure called once per control step that writes
/// the depths of L-hat. The simulator (simulator.hpp) calls it; the estimated sources
/// (depth_source.hpp) and the tests provide it. Its own header so that neither of those two
/// includes the other.

#include <Eigen/Core>
#include <functional>

#include "wvs/camera.hpp"
#include "wvs/image_based_law.hpp"
#include "wvs/pose.hpp"
#include "wvs/simulation/scenario.hpp"

namespace wvs {

/// What a depth estimator receives at each step.
struct DepthEstimatorInput {
  int step = 0;
  double t = 0.0;   ///< s
  double dt = 0.0;  ///< s, since the previous step (0 at the first)
  const Camera& camera;
  const FeatureMeasurement& measurement;  ///< pixels and `measured`; depths not yet filled
  /// The motion of the camera since the previous step: the pose of the current camera frame in
  /// the previous one (c_prev M c), as odometry would give it. Identity at the first step.
  const Pose& cpMc;
};

/// Writes one depth (metres, > 0) per measured point into `depths` (size n); entries of points not
/// measured are ignored. A stateful estimator keeps its state in the closure.
using DepthEstimator = std::function<void(const DepthEstimatorInput&, Eigen::Ref<Eigen::VectorXd> depths)>;
/// Makes a fresh estimator for one run of one law.
using DepthEstimatorFactory = std::function<DepthEstimator(const Scenario&, LawKind)>;

}  // namespace wvs
