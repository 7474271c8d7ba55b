#include "wvs/camera.hpp"

#include <cmath>

#include "wvs/check.hpp"

namespace wvs {

void Intrinsics::validate() const {
  if (std::isnan(fx) && std::isnan(fy) && std::isnan(skew) && std::isnan(u0) && std::isnan(v0))
    throw InvalidInput("K", "the camera's intrinsics (Intrinsics has no default camera)", "none given");
  detail::require_positive("K.fx", fx);
  detail::require_positive("K.fy", fy);
  detail::require_finite("K.skew", skew);
  detail::require_finite("K.u0", u0);
  detail::require_finite("K.v0", v0);
}

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d K;
  K << fx, skew, u0, 0.0, fy, v0, 0.0, 0.0, 1.0;
  return K;
}

Eigen::Matrix3d Intrinsics::K_inverse() const {
  // Inverse of an upper-triangular K, in closed form.
  Eigen::Matrix3d K_inv;
  K_inv << 1.0 / fx, -skew / (fx * fy), (skew * v0 - fy * u0) / (fx * fy),  //
      0.0, 1.0 / fy, -v0 / fy,                                             //
      0.0, 0.0, 1.0;
  return K_inv;
}

Intrinsics Intrinsics::from_matrix(const Eigen::Ref<const Eigen::Matrix3d>& K) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(K(r, c))) detail::throw_not_finite("K[" + std::to_string(r) + "][" + std::to_string(c) + "]", K(r, c));
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0)
    throw InvalidInput("K", "an upper-triangular matrix", "non-zero entries below the diagonal");
  if (K(2, 2) != 1.0) throw InvalidInput("K[2][2]", "1", detail::to_text(K(2, 2)));
  Intrinsics intrinsics{K(0, 0), K(1, 1), K(0, 1), K(0, 2), K(1, 2)};
  if (!(intrinsics.fx > 0.0) || !(intrinsics.fy > 0.0))
    throw InvalidInput("K", "an invertible matrix with fx > 0 and fy > 0",
                       "fx = " + detail::to_text(intrinsics.fx) + ", fy = " + detail::to_text(intrinsics.fy));
  return intrinsics;
}

Camera Camera::centred(double fx, double fy, double width, double height) {
  Camera camera{{fx, fy, 0.0, 0.5 * width, 0.5 * height}, {0.0, width, 0.0, height}};
  camera.validate();
  return camera;
}

void ImageBounds::validate() const {
  if (std::isnan(u_min) && std::isnan(u_max) && std::isnan(v_min) && std::isnan(v_max))
    throw InvalidInput("bounds", "the image's bounds (ImageBounds has no default image)", "none given");
  detail::require_finite("bounds.u_min", u_min);
  detail::require_finite("bounds.u_max", u_max);
  detail::require_finite("bounds.v_min", v_min);
  detail::require_finite("bounds.v_max", v_max);
  if (!(u_min < u_max))
    throw InvalidInput("bounds.u_max", "greater than u_min = " + detail::to_text(u_min), detail::to_text(u_max));
  if (!(v_min < v_max))
    throw InvalidInput("bounds.v_max", "greater than v_min = " + detail::to_text(v_min), detail::to_text(v_max));
}

}  // namespace wvs
