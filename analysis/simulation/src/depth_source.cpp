#include "wvs/simulation/depth_source.hpp"

#include <memory>
#include <optional>

#include "wvs/errors.hpp"

namespace wvs {

ModelFreeDepthOptions simulator_model_free_options() {
  ModelFreeDepthOptions options;
  options.keyframe_spacing = 2e-3;
  return options;
}

DepthEstimator make_depth_estimator(const Scenario& scenario, DepthSource source,
                                    const ModelBasedDepthOptions& model_based, const ModelFreeDepthOptions& model_free,
                                    std::shared_ptr<DepthSourceCounters> counters) {
  if (source != DepthSource::kModelBased && source != DepthSource::kModelFree)
    throw InvalidInput("control.depth", "model_based or model_free for an estimated depth source", "another source");
  const ReferenceFeatures reference = reference_features(scenario);
  auto fallback = std::make_shared<DepthFallback>(reference.depths);
  auto scratch = std::make_shared<FeatureMeasurement>();
  if (!counters) counters = std::make_shared<DepthSourceCounters>();
  // Hands the estimate to the fallback and copies the depths it chose (finite, > 0) out.
  auto finish = [fallback, scratch, counters](const DepthEstimate& estimate, const FeatureMeasurement& m,
                                              Eigen::Ref<Eigen::VectorXd> depths) {
    *scratch = m;
    const DepthFallbackReport& report = fallback->apply(estimate, *scratch);
    depths = scratch->depths;
    ++counters->steps;
    if (estimate.usable()) ++counters->usable;
    if (!estimate.usable()) {
      counters->last_status = estimate.status;
      counters->last_reason = estimate.reason;
    }
    if (report.worst != DepthOrigin::kEstimated) ++counters->fallback_steps;
    if (report.reference > 0) ++counters->reference_steps;
  };
  if (source == DepthSource::kModelBased) {
    auto estimator = std::make_shared<ModelBasedDepthEstimator>(model_based, scenario.object_points);
    return [estimator, finish](const DepthEstimatorInput& in, Eigen::Ref<Eigen::VectorXd> depths) {
      const std::optional<Pose> cpMc = in.step > 0 ? std::optional<Pose>(in.cpMc) : std::nullopt;
      finish(estimator->estimate(in.camera, in.measurement, cpMc), in.measurement, depths);
    };
  }
  auto estimator = std::make_shared<ModelFreeDepthEstimator>(model_free, static_cast<int>(scenario.object_points.cols()));
  return [estimator, finish](const DepthEstimatorInput& in, Eigen::Ref<Eigen::VectorXd> depths) {
    finish(estimator->estimate(in.camera, in.measurement, in.cpMc), in.measurement, depths);
  };
}

}  // namespace wvs
