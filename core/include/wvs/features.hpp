#pragma once
/// @file features.hpp
/// What a control law reads and returns, shared by the image-based and the invariant laws: the
/// reference image, the current measurement of the n points, and the output of one iteration.

#include <Eigen/Core>
#include <optional>

#include "wvs/camera.hpp"
#include "wvs/pose.hpp"
#include "wvs/task.hpp"

namespace wvs {

/// Which points are measured (inside the image); a point not measured is never read.
using MeasuredMask = Eigen::Array<bool, Eigen::Dynamic, 1>;

/// The reference (desired) image: pixels p_i*, depths Z_i* and the camera K* that took it.
struct ReferenceFeatures {
  Camera camera;
  Eigen::Matrix2Xd pixels;  ///< column i: (u_i*, v_i*)
  Eigen::VectorXd depths;   ///< Z_i* > 0, metres

  /// @throws wvs::InvalidInput naming the bad field (sizes, NaN, Z <= 0, a point outside the image).
  void validate() const;
};

/// The current measurement of the n points.
struct FeatureMeasurement {
  Eigen::Matrix2Xd pixels;  ///< column i: (u_i, v_i); read only where measured(i)
  MeasuredMask measured;    ///< inside the image
  Eigen::VectorXd depths;   ///< estimated Z_i for L-hat current/mean; read only where measured(i)

  /// A measurement of n points, none measured yet.
  static FeatureMeasurement of_size(int n);

  /// Checks the sizes against a law of n points with `rows_per_point` feature rows each (2 for
  /// image points, 3 for invariant points), and s*-dot if given.
  /// @throws wvs::InvalidInput naming the field whose size is wrong.
  void validate_sizes(int n, int rows_per_point,
                      const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot = std::nullopt) const;

  /// The per-point checks of both laws, in the order the errors name them: the pixel of measured
  /// point i, then its depth if L-hat reads it (`needs_depth`: current or mean).
  /// @throws wvs::InvalidInput("points[i].u", ".v": a finite number; ".Z": a finite depth > 0).
  void validate_point(int i, bool needs_depth) const;

  /// The feed-forward rows of measured point i (rows_per_point of them, from row rows_per_point i):
  /// a NaN there would be a NaN velocity.
  /// @throws wvs::InvalidInput("s_star_dot[k]") naming the first that is not finite.
  static void validate_feed_forward(const Eigen::Ref<const Eigen::VectorXd>& s_star_dot, int i, int rows_per_point);
};

/// What one iteration returns; lives in the workspace.
struct LawOutput {
  Vector6d v_c = Vector6d::Zero();  ///< camera-frame twist (vx, vy, vz, wx, wy, wz), m/s and rad/s
  Eigen::VectorXd weights;          ///< gamma_uv per point (0 when not measured)
  Eigen::VectorXd feature_error;    ///< s - s*, stacked (0 on rows of points not measured)
  Vector6d task_error = Vector6d::Zero();  ///< e = C W (s - s*), Eq. (4)
  LawDiagnostics diagnostics;
};

}  // namespace wvs
