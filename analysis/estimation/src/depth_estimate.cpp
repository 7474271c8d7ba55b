#include "wvs/estimation/depth_estimate.hpp"

#include "wvs/check.hpp"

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
    case DepthStatus::kNonFiniteInitialPose:
      return "non-finite initial pose";
    case DepthStatus::kNonFiniteResult:
      return "non-finite result";
  }
  return "unknown";
}

std::string DepthEstimate::brief() const {
  std::string text = std::string(to_string(status)) + ": " + std::to_string(points_used) + " points, " +
                     std::to_string(iterations) + " iterations, rms " + detail::format_number(inlier_rms_px, 3) +
                     " px (" + std::to_string(outliers) + " outliers)";
  if (!reason.empty()) text += "; " + reason;
  return text;
}

}  // namespace wvs
