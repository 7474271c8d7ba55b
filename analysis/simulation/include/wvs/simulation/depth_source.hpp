#pragma once
/// @file depth_source.hpp
/// The simulator's estimated depth sources (`control.depth: model_based | model_free` in a
/// scenario): a DepthEstimator closure, called once per control step with the camera, the
/// measurement and the camera motion since the previous step, that runs one estimator of
/// depth_estimation.hpp and a DepthFallback (last good depths, then the reference depths Z*).

#include "wvs/estimation/depth_estimation.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/simulation/depth_estimator.hpp"

namespace wvs {

/// What the estimated depth source did over a run (shared with the closure, read after it).
struct DepthSourceCounters {
  int steps = 0;
  int usable = 0;            ///< steps whose estimate was usable
  int fallback_steps = 0;    ///< steps where a measured point did not get this step's estimate
  int reference_steps = 0;   ///< steps where a measured point got its reference depth
  DepthStatus last_status = DepthStatus::kConverged;
  std::string last_reason;   ///< reason of the last unusable estimate
};

/// The model-free options of the simulator's source: the defaults with keyframes 2 mm apart, so
/// that a 5-frame window spans 8 mm of motion at any control rate.
ModelFreeDepthOptions simulator_model_free_options();

/// A fresh estimator for one run: kModelBased uses the scenario's object points as the model,
/// kModelFree a window of the last frames and the motion cpMc the simulator gives (odometry).
/// @param counters if not null, filled step by step.
/// @throws wvs::InvalidInput if source is not kModelBased or kModelFree, or the options are bad.
DepthEstimator make_depth_estimator(const Scenario& scenario, DepthSource source,
                                    const ModelBasedDepthOptions& model_based = {},
                                    const ModelFreeDepthOptions& model_free = simulator_model_free_options(),
                                    std::shared_ptr<DepthSourceCounters> counters = nullptr);

}  // namespace wvs
