#include "wvs/estimation/depth_estimate.hpp"

#include <sstream>

namespace wvs {

const char* to_string(DepthStatus status) {
  switch (status) {
    case DepthStatus::kConverged:
      return "converged";
    case DepthStatus::kKeptPrevious:
      return "kept previous";
    case DepthStatus::kTooFewPoints:
      return "too few points";
    case DepthStatus::kTooManyOutliers:
      return "too many outliers";
    case DepthStatus::kNonFiniteMeasurement:
      return "non-finite measurement";
    case DepthStatus::kPointBehindCamera:
      return "point behind camera";
    case DepthStatus::kNoParallax:
      return "no parallax";
    case DepthStatus::kDegenerateConfiguration:
      return "degenerate configuration";
    case DepthStatus::kNoConvergence:
      return "no convergence";
    case DepthStatus::kResidualTooLarge:
      return "residual too large";
    case DepthStatus::kSizeMismatch:
      return "size mismatch";
  }
  return "unknown";
}

std::string DepthEstimate::brief() const {
  std::ostringstream os;
  os.precision(3);
  os << to_string(status) << ": " << points_used << " points, " << iterations << " iterations, rms " << inlier_rms_px
     << " px (" << outliers << " outliers)";
  if (!reason.empty()) os << "; " << reason;
  return os.str();
}

}  // namespace wvs
