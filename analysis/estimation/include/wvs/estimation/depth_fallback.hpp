#pragma once
/// @file depth_fallback.hpp
/// The caller's side of a depth estimate: turns any result, usable or not, into depths the law can
/// use (finite and > 0 for every point), falling back to the last good depth of a point or to its
/// reference depth Z_i*, and reports which was used.

#include <Eigen/Core>
#include <vector>

#include "wvs/estimation/depth_estimate.hpp"
#include "wvs/features.hpp"

namespace wvs {

/// Where the depth handed to the law came from, per point.
enum class DepthOrigin {
  kEstimated,  ///< this step's usable estimate
  kLastGood,   ///< the point's last usable estimate (at most max_age steps old)
  kReference,  ///< the reference depth Z_i* (what the law would use with L-hat at the desired pose)
};
const char* to_string(DepthOrigin source);

struct DepthFallbackOptions {
  int max_age = 25;  ///< steps after which a last good depth is too old and Z* is used instead (>= 0)
  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const;
};

struct DepthFallbackReport {
  std::vector<DepthOrigin> sources;  ///< per point
  int estimated = 0;                 ///< counts over the measured points
  int last_good = 0;
  int reference = 0;
  DepthStatus estimate_status = DepthStatus::kConverged;
  bool estimate_usable = false;
  /// The least trusted source used on a measured point (kEstimated if all are estimated).
  DepthOrigin worst = DepthOrigin::kEstimated;
};

/// Keeps the last good depths and turns any estimate into depths that the law can use: finite and
/// > 0 for every point, measured or not.
class DepthFallback {
 public:
  /// @throws wvs::InvalidInput if a reference depth is not finite and > 0 or the options are bad.
  explicit DepthFallback(Eigen::VectorXd reference_depths, const DepthFallbackOptions& options = {});

  int size() const { return static_cast<int>(reference_.size()); }

  /// Writes measurement.depths (resized to n) and reports the source of each.
  /// @throws wvs::InvalidInput if the estimate or the measurement does not have n points (a
  ///   programming error, not a measurement problem).
  const DepthFallbackReport& apply(const DepthEstimate& estimate, FeatureMeasurement& measurement);

  const DepthFallbackReport& report() const { return report_; }
  void reset();

 private:
  DepthFallbackOptions options_;
  Eigen::VectorXd reference_;
  Eigen::VectorXd last_good_;
  Eigen::VectorXi age_;  // steps since the last good depth; < 0 when none
  DepthFallbackReport report_;
};

}  // namespace wvs
