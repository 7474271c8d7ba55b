#include "wvs/features.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "wvs/check.hpp"

namespace wvs {

void ReferenceFeatures::validate() const {
  camera.validate();
  const auto n = pixels.cols();
  if (depths.size() != n)
    throw InvalidInput("reference.depths", std::to_string(n) + " depths (one per point)", std::to_string(depths.size()));
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(pixels(0, i))) detail::throw_not_finite(detail::indexed("points", i, "u_ref"), pixels(0, i));
    if (!std::isfinite(pixels(1, i))) detail::throw_not_finite(detail::indexed("points", i, "v_ref"), pixels(1, i));
    // 1 / Z* enters L* (the point's interaction matrix) and so C = (W* L*)^+ after Eq. (9): a
    // subnormal depth (1e-320) is > 0, and its inverse is infinite.
    if (!(depths(i) > 0.0) || !std::isfinite(depths(i)) || !std::isfinite(1.0 / depths(i)))
      throw InvalidInput(detail::indexed("points", i, "Z_ref"), "a finite depth > 0 with a finite 1 / Z",
                         detail::to_text(depths(i)));
    if (!camera.bounds.contains(pixels.col(i)))
      throw InvalidInput(detail::indexed("points", i, "u_ref/v_ref"), "a reference point inside the image",
                         "(" + detail::to_text(pixels(0, i)) + ", " + detail::to_text(pixels(1, i)) + ")");
  }
}

FeatureMeasurement FeatureMeasurement::of_size(int n) {
  FeatureMeasurement measurement;
  measurement.pixels = Eigen::Matrix2Xd::Constant(2, n, std::numeric_limits<double>::quiet_NaN());
  measurement.measured = MeasuredMask::Constant(n, false);
  measurement.depths = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  return measurement;
}

void FeatureMeasurement::validate_sizes(int n, int rows_per_point,
                                        const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  if (pixels.cols() != n) throw InvalidInput("points", std::to_string(n) + " pixel columns", std::to_string(pixels.cols()));
  if (measured.size() != n) throw InvalidInput("measured", std::to_string(n) + " flags", std::to_string(measured.size()));
  if (depths.size() != n) throw InvalidInput("depths", std::to_string(n) + " depths", std::to_string(depths.size()));
  if (s_star_dot && s_star_dot->size() != rows_per_point * n)
    throw InvalidInput("s_star_dot", std::to_string(rows_per_point * n) + " rates", std::to_string(s_star_dot->size()));
}

void FeatureMeasurement::validate_point(int i, bool needs_depth) const {
  const auto p = pixels.col(i);
  if (!std::isfinite(p.x())) detail::throw_not_finite(detail::indexed("points", i, "u"), p.x());
  if (!std::isfinite(p.y())) detail::throw_not_finite(detail::indexed("points", i, "v"), p.y());
  if (!needs_depth) return;
  const double Z = depths(i);
  if (!(Z > 0.0) || !std::isfinite(Z))
    throw InvalidInput(detail::indexed("points", i, "Z"), "a finite depth > 0", detail::to_text(Z));
}

void FeatureMeasurement::validate_feed_forward(const Eigen::Ref<const Eigen::VectorXd>& s_star_dot, int i,
                                               int rows_per_point) {
  for (int k = rows_per_point * i; k < rows_per_point * (i + 1); ++k)
    if (!std::isfinite(s_star_dot(k))) detail::throw_not_finite("s_star_dot[" + std::to_string(k) + "]", s_star_dot(k));
}

}  // namespace wvs
