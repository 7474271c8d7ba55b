#pragma once
/// @file camera.hpp
/// Pinhole camera: upper-triangular intrinsics K, image bounds and visibility.
///
/// Pixel coordinates p = (u, v, 1) and normalized coordinates m = (x, y, 1) are related by p = K m
/// (the paper's Section IV). K may change over time (zoom): it is a value, passed at each call.

#include <Eigen/Core>
#include <limits>

namespace wvs {

/// Intrinsic parameters, K = [fx s u0; 0 fy v0; 0 0 1] (pixels). No default camera: every field
/// is NaN until given (a law servoing on a camera it was not given would move the robot wrong),
/// and `validate`, which every law and estimator runs on its camera, refuses it. Give all five
/// (`Intrinsics{fx, fy, skew, u0, v0}`), or use `from_matrix` or `Camera::centred`.
struct Intrinsics {
  double fx = std::numeric_limits<double>::quiet_NaN();
  double fy = std::numeric_limits<double>::quiet_NaN();
  double skew = std::numeric_limits<double>::quiet_NaN();
  double u0 = std::numeric_limits<double>::quiet_NaN();
  double v0 = std::numeric_limits<double>::quiet_NaN();

  /// @throws wvs::InvalidInput if a field is not finite or fx, fy <= 0 (K not invertible); field
  ///   "K" with "none given" if every field is still NaN (the intrinsics were never set).
  void validate() const;

  Eigen::Matrix3d K() const;
  Eigen::Matrix3d K_inverse() const;

  /// Reads K from a 3x3 matrix.
  /// @throws wvs::InvalidInput if K is not upper triangular with K(2,2) = 1, or not invertible.
  static Intrinsics from_matrix(const Eigen::Ref<const Eigen::Matrix3d>& K);

  /// m = K^-1 p for the first two coordinates (the third is 1).
  Eigen::Vector2d normalized(const Eigen::Ref<const Eigen::Vector2d>& p) const {
    const double y = (p.y() - v0) / fy;
    return {(p.x() - u0 - skew * y) / fx, y};
  }

  /// p = K m.
  Eigen::Vector2d pixel(const Eigen::Ref<const Eigen::Vector2d>& m) const {
    return {fx * m.x() + skew * m.y() + u0, fy * m.y() + v0};
  }
};

/// The rectangle of the image in pixels; a point is measured only strictly inside it, where the
/// weight of Section III-A is positive. No default image: NaN until given, as Intrinsics.
struct ImageBounds {
  double u_min = std::numeric_limits<double>::quiet_NaN();
  double u_max = std::numeric_limits<double>::quiet_NaN();
  double v_min = std::numeric_limits<double>::quiet_NaN();
  double v_max = std::numeric_limits<double>::quiet_NaN();

  /// @throws wvs::InvalidInput if a bound is not finite or u_min >= u_max, v_min >= v_max; field
  ///   "bounds" with "none given" if every bound is still NaN.
  void validate() const;

  bool contains(const Eigen::Ref<const Eigen::Vector2d>& p) const {
    return p.x() > u_min && p.x() < u_max && p.y() > v_min && p.y() < v_max;
  }
};

/// A pinhole camera: intrinsics plus image bounds. Like its parts, it has no default: a
/// default-constructed Camera fails `validate`.
struct Camera {
  Intrinsics intrinsics;
  ImageBounds bounds;

  /// The common camera: no skew, the principal point at the image centre (width / 2, height / 2),
  /// bounds [0, width] x [0, height]; focal lengths and sizes in pixels.
  /// @throws wvs::InvalidInput as `validate` (e.g. fx <= 0, width <= 0).
  static Camera centred(double fx, double fy, double width, double height);

  /// @throws wvs::InvalidInput naming the bad field.
  void validate() const {
    intrinsics.validate();
    bounds.validate();
  }

  /// Pixel coordinates of a point c_P given in the camera frame (metres). The caller checks
  /// c_P.z() > 0; see `sees`.
  Eigen::Vector2d project(const Eigen::Ref<const Eigen::Vector3d>& c_P) const {
    return intrinsics.pixel(Eigen::Vector2d(c_P.x() / c_P.z(), c_P.y() / c_P.z()));
  }

  /// Visible: in front of the camera and projected strictly inside the image bounds.
  bool sees(const Eigen::Ref<const Eigen::Vector3d>& c_P) const {
    return c_P.z() > 0.0 && bounds.contains(project(c_P));
  }
};

}  // namespace wvs
