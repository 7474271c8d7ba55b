#include "wvs/estimation/depth_fallback.hpp"

#include <cmath>
#include <string>

#include "estimation_support.hpp"
#include "wvs/errors.hpp"

namespace wvs {

const char* to_string(DepthOrigin source) {
  switch (source) {
    case DepthOrigin::kEstimated:
      return "estimated";
    case DepthOrigin::kLastGood:
      return "last good";
    case DepthOrigin::kReference:
      return "reference";
  }
  return "unknown";
}

void DepthFallbackOptions::validate() const { require_at_least("max_age", max_age, 0); }

DepthFallback::DepthFallback(Eigen::VectorXd reference_depths, const DepthFallbackOptions& options)
    : options_(options), reference_(std::move(reference_depths)) {
  options_.validate();
  for (int i = 0; i < reference_.size(); ++i)
    if (!std::isfinite(reference_(i)) || !(reference_(i) > 0.0))
      throw InvalidInput("reference_depths[" + std::to_string(i) + "]", "a finite depth > 0",
                         estimation_text(reference_(i)));
  reset();
}

void DepthFallback::reset() {
  last_good_ = reference_;
  age_ = Eigen::VectorXi::Constant(reference_.size(), -1);
  report_ = DepthFallbackReport{};
  report_.sources.assign(static_cast<std::size_t>(reference_.size()), DepthOrigin::kReference);
}

const DepthFallbackReport& DepthFallback::apply(const DepthEstimate& estimate, FeatureMeasurement& measurement) {
  const int n = size();
  if (estimate.depths.size() != n || estimate.has_depth.size() != n)
    throw InvalidInput("estimate.depths", std::to_string(n) + " depths", std::to_string(estimate.depths.size()));
  if (measurement.measured.size() != n)
    throw InvalidInput("measurement.measured", std::to_string(n) + " flags",
                       std::to_string(measurement.measured.size()));
  measurement.depths.resize(n);
  DepthFallbackReport& r = report_;
  r.estimated = r.last_good = r.reference = 0;
  r.estimate_status = estimate.status;
  r.estimate_usable = estimate.usable();
  r.worst = DepthOrigin::kEstimated;
  for (int i = 0; i < n; ++i) {
    const double Z = estimate.depths(i);
    DepthOrigin source;
    if (estimate.usable() && estimate.has_depth(i) && std::isfinite(Z) && Z > 0.0) {
      source = DepthOrigin::kEstimated;
      last_good_(i) = Z;
      age_(i) = 0;
    } else {
      if (age_(i) >= 0) ++age_(i);
      source = age_(i) >= 0 && age_(i) <= options_.max_age ? DepthOrigin::kLastGood : DepthOrigin::kReference;
    }
    measurement.depths(i) = source == DepthOrigin::kReference ? reference_(i) : last_good_(i);
    r.sources[static_cast<std::size_t>(i)] = source;
    if (!measurement.measured(i)) continue;
    switch (source) {
      case DepthOrigin::kEstimated:
        ++r.estimated;
        break;
      case DepthOrigin::kLastGood:
        ++r.last_good;
        break;
      case DepthOrigin::kReference:
        ++r.reference;
        break;
    }
    if (static_cast<int>(source) > static_cast<int>(r.worst)) r.worst = source;
  }
  return r;
}

}  // namespace wvs
