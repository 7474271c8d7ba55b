#pragma once
/// @file depth_estimation.hpp (wvs::estimation: all of it)
/// Depth of each image point for the interaction matrix updated every iteration (Section VI-A-2:
/// "an estimation of the depth of each considered point", obtained "from the knowledge of a 3D
/// model of the object"). A real loop has no true depths; these estimators give it estimated ones.
///
/// Two estimators, both meant to be called once per control step:
///  - `ModelBasedDepthEstimator`: the object's 3D points o_P are known. The pose cMo is estimated
///    from the measured points by minimising the reprojection error in pixels under a robust loss
///    with ceres::TinySolver (Levenberg-Marquardt, automatic derivatives, a rotation vector applied
///    to the initial rotation), warm started from the previous estimate moved by the known camera
///    motion, and initialised by a linear method (pose_initialisation.hpp) when there is none. Every point's depth, visible or not, follows from the pose:
///    Z_i = (cMo * o_P_i).z().
///  - `ModelFreeDepthEstimator`: no 3D model. A sliding window of the last k frames and the
///    camera motion between them (from the commanded, integrated twists) give each point's inverse
///    depth rho_i = 1/Z_i in the current frame, one Ceres parameter per point, the residual being
///    the reprojection in the other frames of the window; each rho_i is then filtered over time.
///
/// Measurement problems (too few points, NaN pixels, points behind the camera, no parallax) never
/// throw: the result says it is not usable and why (Ceres' Summary in spirit). Options and models are checked
/// when an estimator is built and throw wvs::InvalidInput naming the bad field. `DepthFallback`
/// turns any result into depths the law can use (finite and > 0 for every point), falling back to
/// the last good depth of a point or to its reference depth, and reports which was used.
///
/// Typical control step (the simulator does the same):
/// @code
///   const wvs::Pose cprevMc = wvs::exp_se3(v_c * dt);           // commanded motion since last step
///   auto estimate = estimator.estimate(camera, measurement, cprevMc);
///   const auto& report = fallback.apply(estimate, measurement);  // writes measurement.depths
///   const auto& out = law.compute(camera, measurement, ws);
/// @endcode

#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/estimation/depth_fallback.hpp"
#include "wvs/estimation/model_based_depth_estimator.hpp"
#include "wvs/estimation/model_free_depth_estimator.hpp"
#include "wvs/estimation/pose_initialisation.hpp"
