#pragma once
/// @file robot.hpp
/// A robot between the law and the camera pose (the PA-10 of Section VI, not an ideal integrator):
/// a camera that takes images at its own frame period, a measurement that reaches the law some
/// frames late, pixel noise and rounding to whole pixels, points the tracker loses for a frame, and
/// an actuator that follows the commanded twist with a first-order lag under velocity and
/// acceleration limits. The scenario's `robot:` section (docs/simulate.md); without it the
/// closed loop is the ideal one (simulator.hpp), bit for bit.
///
/// Time: the control period is the scenario's dt; the camera period is an integer number N of
/// control periods, so image j is taken at control step j N and the law holds the measurement it
/// has between images. With a latency of d frames the law reads at control step k the image
/// j - d, j = floor(k / N); before t = d N dt it reads image 0 (the robot was at rest at the
/// initial pose before t = 0). Everything random is drawn from generators seeded by `seed`.

#include <Eigen/Core>
#include <limits>
#include <random>
#include <vector>

#include "wvs/camera.hpp"
#include "wvs/features.hpp"
#include "wvs/task.hpp"

namespace wvs {

/// The robot of a scenario. Defaults: a camera at the control rate, no latency, no lag, no
/// limits, no noise, no loss: the ideal loop.
struct RobotModel {
  /// Latencies beyond this are typos, not robots (the latency buffer holds d + 1 images).
  static constexpr int kMaxLatencyFrames = 100'000;
  /// Camera periods beyond this many control periods likewise.
  static constexpr double kMaxFrameSteps = 1e9;

  /// s; 0 means one image per control step. Otherwise an integer multiple of the control period.
  double camera_period = 0.0;
  int latency_frames = 0;  ///< frames between an image and the control step that first reads it
  /// First-order lag of each axis (vx, vy, vz, wx, wy, wz), s; 0 means the axis follows at once.
  Vector6d time_constant = Vector6d::Zero();
  /// |applied twist| per axis, m/s and rad/s; infinity means none.
  Vector6d max_velocity = Vector6d::Constant(std::numeric_limits<double>::infinity());
  /// |change of the applied twist| per axis, m/s^2 and rad/s^2; infinity means none.
  Vector6d max_acceleration = Vector6d::Constant(std::numeric_limits<double>::infinity());
  double pixel_noise = 0.0;  ///< sigma of the Gaussian noise on u and v, pixels
  bool round_pixels = false;  ///< measured pixels rounded to the nearest whole pixel
  double dropout_probability = 0.0;  ///< probability that the tracker loses a point for one frame
  unsigned seed = 1;

  /// The camera period in control steps, N >= 1.
  /// @throws wvs::InvalidInput("robot.camera_period") if it is not an integer multiple of dt.
  long frame_steps(double dt) const;

  /// @throws wvs::InvalidInput naming the field ("robot.latency_frames", "robot.time_constant[2]",
  ///   ...): a camera period that is negative, not finite or not a multiple of dt (to 1e-9), a
  ///   negative latency or one over kMaxLatencyFrames, a negative or NaN time constant, a limit that is
  ///   not > 0, noise < 0, a dropout probability outside [0, 1).
  void validate(double dt) const;
};

/// One image as the law receives it: the camera that took it (its intrinsics at that time) and
/// the measurement (noisy, rounded, with the lost points not measured).
struct RobotFrame {
  long index = 0;  ///< image number, 0 at t = 0
  double t = 0.0;  ///< s, when it was taken
  Camera camera;
  FeatureMeasurement measurement;
};

/// The camera side of the robot: images at the camera period, noise, rounding, tracking faults and
/// the latency buffer (d + 1 images). Sizes are fixed at construction: capture allocates nothing.
class RobotCamera {
 public:
  /// @throws wvs::InvalidInput as RobotModel::validate.
  RobotCamera(const RobotModel& model, double dt, int points);

  /// True if an image is taken at control step k.
  bool captures_at(long k) const { return k % frame_steps_ == 0; }

  /// Takes the image of control step k (captures_at(k) must hold) of the true points c_points
  /// (camera frame, metres): a point is measured if it is in front of the camera, its noisy and
  /// rounded pixel is strictly inside the image, and the tracker did not lose it. The frame's
  /// depths are left NaN for the caller's depth source. Returns the new frame.
  RobotFrame& capture(long k, double t, const Camera& camera, const Eigen::Matrix3Xd& c_points);

  /// The image the law reads now: the last one captured, d images late (image 0 before that).
  const RobotFrame& delayed() const;

  /// Whether the tracker lost point i in the last image captured (whatever its visibility).
  bool dropped(int i) const { return static_cast<bool>(dropped_(i)); }

  /// The age of the delayed image at time t, s.
  double latency(double t) const { return t - delayed().t; }

 private:
  RobotModel model_;
  long frame_steps_;
  long latest_ = -1;
  std::vector<RobotFrame> frames_;
  MeasuredMask dropped_;
  std::mt19937 noise_rng_;
  std::mt19937 dropout_rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
};

/// The actuator: the applied twist follows the commanded one, axis by axis, with the exact
/// discretisation of a first-order lag over one control period, a_{k} = a_{k-1} + (1 - exp(-dt /
/// tau)) (u_k - a_{k-1}), then its change clamped to max_acceleration dt and its value to
/// max_velocity. The applied twist is held over the period. With tau = 0 and no limits a_k = u_k
/// exactly.
class RobotActuator {
 public:
  RobotActuator(const RobotModel& model, double dt);

  /// The twist applied over the next control period, given the commanded one.
  const Vector6d& step(const Vector6d& commanded);
  const Vector6d& applied() const { return applied_; }

 private:
  Vector6d alpha_;  ///< 1 - exp(-dt / tau) per axis; 1 when tau = 0
  Vector6d lag_;    ///< 1 where the axis has a lag
  Vector6d max_change_;
  Vector6d max_velocity_;
  Vector6d applied_ = Vector6d::Zero();
};

}  // namespace wvs
