#include "wvs/simulation/robot.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

using detail::kNaN;
/// A camera period is a multiple of dt if T / dt is within this (relative) of an integer: far
/// above the rounding of a ratio of two decimals (1e-16), far below any intended mismatch.
constexpr double kPeriodTolerance = 1e-9;

const char* const kAxes[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

std::string axis_field(const char* key, int j) {
  return std::string("robot.") + key + "[" + std::to_string(j) + "] (" + kAxes[j] + ")";
}

// A generator of its own for each random stream of the robot (1: pixel noise, 2: tracking faults).
std::mt19937 seeded(unsigned seed, unsigned stream) {
  std::seed_seq sequence{seed, stream};
  return std::mt19937(sequence);
}

const RobotModel& validated(const RobotModel& model, double dt) {
  model.validate(dt);
  return model;
}

}  // namespace

long RobotModel::frame_steps(double dt) const {
  if (camera_period == 0.0) return 1;
  const double ratio = camera_period / dt;
  const double steps = std::round(ratio);
  // Checked before the conversion to long, which a huge ratio would overflow.
  if (!std::isfinite(ratio) || steps < 1.0 || steps > kMaxFrameSteps || std::abs(ratio - steps) > kPeriodTolerance * steps)
    throw InvalidInput("robot.camera_period",
                       "0 or an integer multiple of the control period dt = " + detail::to_text(dt) + " s, at most " +
                           detail::format_number(kMaxFrameSteps, 3) + " of them",
                       detail::to_text(camera_period) + " s");
  return static_cast<long>(steps);
}

void RobotModel::validate(double dt) const {
  if (!std::isfinite(camera_period) || camera_period < 0.0)
    throw InvalidInput("robot.camera_period", "a period >= 0 (s)", detail::to_text(camera_period));
  frame_steps(dt);
  if (latency_frames < 0 || latency_frames > kMaxLatencyFrames)
    throw InvalidInput("robot.latency_frames", "a whole number of frames in [0, " + std::to_string(kMaxLatencyFrames) + "]",
                       std::to_string(latency_frames));
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(time_constant(j)) || time_constant(j) < 0.0)
      throw InvalidInput(axis_field("time_constant", j), "a time constant >= 0 (s)", detail::to_text(time_constant(j)));
    // Infinity is allowed (no limit), NaN and non-positive values are not.
    if (!(max_velocity(j) > 0.0))
      throw InvalidInput(axis_field("max_velocity", j), "a limit > 0 (m/s or rad/s)", detail::to_text(max_velocity(j)));
    if (!(max_acceleration(j) > 0.0))
      throw InvalidInput(axis_field("max_acceleration", j), "a limit > 0 (m/s^2 or rad/s^2)",
                         detail::to_text(max_acceleration(j)));
  }
  if (!std::isfinite(pixel_noise) || pixel_noise < 0.0)
    throw InvalidInput("robot.pixel_noise", "a standard deviation >= 0 (pixels)", detail::to_text(pixel_noise));
  if (!(dropout_probability >= 0.0 && dropout_probability < 1.0))
    throw InvalidInput("robot.dropout_probability", "a probability in [0, 1)", detail::to_text(dropout_probability));
}

RobotCamera::RobotCamera(const RobotModel& model, double dt, int points)
    : model_(validated(model, dt)),
      frame_steps_(model.frame_steps(dt)),
      frames_(static_cast<std::size_t>(model.latency_frames) + 1),
      dropped_(MeasuredMask::Constant(points, false)),
      // Two generators, so that noise and tracking faults do not shift each other's draws.
      noise_rng_(seeded(model.seed, 1u)),
      dropout_rng_(seeded(model.seed, 2u)) {
  for (RobotFrame& frame : frames_) frame.measurement = FeatureMeasurement::of_size(points);
}

RobotFrame& RobotCamera::capture(long k, double t, const Camera& camera, const Eigen::Matrix3Xd& c_points) {
  latest_ = k / frame_steps_;
  RobotFrame& frame = frames_[static_cast<std::size_t>(latest_ % static_cast<long>(frames_.size()))];
  frame.index = latest_;
  frame.t = t;
  frame.camera = camera;
  FeatureMeasurement& m = frame.measurement;
  for (int i = 0; i < static_cast<int>(c_points.cols()); ++i) {
    // Every draw is made whatever the point's visibility, so that the sequence of each generator
    // depends on the seed and the frame alone.
    Eigen::Vector2d noise = Eigen::Vector2d::Zero();
    if (model_.pixel_noise > 0.0) noise = model_.pixel_noise * Eigen::Vector2d(normal_(noise_rng_), normal_(noise_rng_));
    dropped_(i) = model_.dropout_probability > 0.0 && unit_(dropout_rng_) < model_.dropout_probability;
    const Eigen::Vector3d c_P = c_points.col(i);
    bool seen = c_P.z() > 0.0 && !dropped_(i);
    Eigen::Vector2d p = Eigen::Vector2d::Constant(kNaN);
    if (seen) {
      p = camera.project(c_P) + noise;
      if (model_.round_pixels) p = p.array().round().matrix();
      seen = camera.bounds.contains(p);
    }
    m.measured(i) = seen;
    m.pixels.col(i) = seen ? p : Eigen::Vector2d::Constant(kNaN);
    m.depths(i) = kNaN;
  }
  return frame;
}

const RobotFrame& RobotCamera::delayed() const {
  const long index = std::max<long>(latest_ - model_.latency_frames, 0);
  return frames_[static_cast<std::size_t>(index % static_cast<long>(frames_.size()))];
}

RobotActuator::RobotActuator(const RobotModel& model, double dt) {
  for (int j = 0; j < 6; ++j) {
    const double tau = model.time_constant(j);
    lag_(j) = tau > 0.0 ? 1.0 : 0.0;
    // Exact discretisation of tau a-dot = u - a with u held over dt.
    alpha_(j) = tau > 0.0 ? -std::expm1(-dt / tau) : 1.0;
    max_change_(j) = model.max_acceleration(j) * dt;
    max_velocity_(j) = model.max_velocity(j);
  }
}

const Vector6d& RobotActuator::step(const Vector6d& commanded) {
  for (int j = 0; j < 6; ++j) {
    const double previous = applied_(j);
    // Without a lag the axis takes the command itself (not a + (u - a), which rounds).
    double next = lag_(j) > 0.0 ? previous + alpha_(j) * (commanded(j) - previous) : commanded(j);
    if (std::isfinite(max_change_(j))) next = std::clamp(next, previous - max_change_(j), previous + max_change_(j));
    // std::clamp with infinite bounds returns next unchanged.
    applied_(j) = std::clamp(next, -max_velocity_(j), max_velocity_(j));
  }
  return applied_;
}

}  // namespace wvs
