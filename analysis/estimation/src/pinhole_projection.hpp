#pragma once
// Internal to wvs::estimation: the pinhole projection shared by the Ceres cost functors of both
// estimators, templated on the scalar so that Ceres' Jets differentiate it.

#include "wvs/camera.hpp"

namespace wvs {

/// Smallest depth (metres) at which a point still projects; nearer or behind, the residual is undefined.
constexpr double kMinProjectableDepth = 1e-9;

/// r = K (X / Z, Y / Z) - p: the reprojection error in pixels of the camera-frame point (X, Y, Z)
/// against the measured pixel p. False (r untouched) when Z <= kMinProjectableDepth.
template <typename T>
bool pinhole_residual(const Intrinsics& K, const T& X, const T& Y, const T& Z, const double* p, T* r) {
  if (!(Z > T(kMinProjectableDepth))) return false;
  const T x = X / Z;
  const T y = Y / Z;
  r[0] = K.fx * x + K.skew * y + K.u0 - p[0];
  r[1] = K.fy * y + K.v0 - p[1];
  return true;
}

}  // namespace wvs
