// A 1 kHz visual servoing loop with wvs, as a robot program writes it: the law and its workspace
// are built once, before the loop; each cycle measures the points, calls `compute` (which allocates
// nothing), reads the diagnostics and sends the twist. One point is lost by the tracker for good
// half-way (not at the border, where its weight would have faded: the twist changes at once there):
// the law keeps servoing on the other seven and says so in its diagnostics.
//
// Built and run by ctest against the installed package and the build tree (tests/package/:
// package_consumer_from_install_prefix, package_consumer_from_build_tree).
// The robot and the camera are simulated here (a perfect tracker and an ideal velocity
// controller); on a robot, `measure` is the tracker and `integrate_camera_twist` the driver.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"

namespace {

constexpr double kPeriod = 1e-3;  // s: a 1 kHz control loop
constexpr int kCycles = 4000;     // 4 s
constexpr int kLostPoint = 5;     // lost by the tracker from cycle kLostAt on
constexpr int kLostAt = 1500;

// The camera: a camera must be given (K and the image bounds), there is no default one.
// Camera::centred puts the principal point at the image centre: K = (600, 600, 0, 320, 240), bounds
// [0, 640] x [0, 480] (pixels); `Camera{Intrinsics{fx, fy, skew, u0, v0}, ImageBounds{...}}` for any other.
wvs::Camera make_camera() { return wvs::Camera::centred(600.0, 600.0, 640.0, 480.0); }

// The tracker: the pixels and depths of the points the camera sees at cMo.
void measure(const wvs::Camera& camera, const wvs::Pose& cMo, const Eigen::Matrix3Xd& o_P, int cycle,
             wvs::FeatureMeasurement& measurement) {
  for (int i = 0; i < o_P.cols(); ++i) {
    const Eigen::Vector3d c_P = cMo * o_P.col(i);
    measurement.measured(i) = camera.sees(c_P) && !(i == kLostPoint && cycle >= kLostAt);
    if (!measurement.measured(i)) continue;  // its pixels and depth are never read
    measurement.pixels.col(i) = camera.project(c_P);
    measurement.depths(i) = c_P.z();
  }
}

}  // namespace

int main() try {
  const wvs::Camera camera = make_camera();
  // Eight points of a non-planar object (metres, object frame), and the pose to servo to.
  Eigen::Matrix3Xd o_P(3, 8);
  o_P << -0.1, 0.1, 0.1, -0.1, -0.05, 0.07, 0.06, -0.08,  //
      -0.1, -0.1, 0.1, 0.1, -0.06, -0.04, 0.08, 0.05,      //
      0.0, 0.0, 0.0, 0.0, 0.15, 0.1, 0.12, 0.08;
  const wvs::Pose cdMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 1.0),
                                                                     Eigen::Vector3d(0.0, 0.0, 0.0));

  // Once, before the loop: the reference image, the law, its workspace, the measurement.
  wvs::ReferenceFeatures reference;
  reference.camera = camera;
  reference.pixels.resize(2, o_P.cols());
  reference.depths.resize(o_P.cols());
  for (int i = 0; i < o_P.cols(); ++i) {
    reference.pixels.col(i) = camera.project(cdMo * o_P.col(i));
    reference.depths(i) = (cdMo * o_P.col(i)).z();
  }
  wvs::ImageBasedLawOptions options;
  options.lambda = 2.0;             // 1/s: a gain moves a robot, choose it
  options.shape = {4.0, 4.0};       // n, m of the weight (Eq. 2 for alpha = 0.1, beta = 0.2)
  options.control.max_velocity = (wvs::Vector6d() << 0.25, 0.25, 0.25, 0.5, 0.5, 0.5).finished();
  const wvs::ImageBasedLaw law(options, reference);  // throws wvs::InvalidInput on bad options
  wvs::ImageBasedLaw::Workspace ws = law.make_workspace();
  auto measurement = wvs::FeatureMeasurement::of_size(law.size());

  wvs::Pose cMo = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.05, -0.04, 1.25),
                                                              Eigen::Vector3d(0.1, -0.08, 0.25));
  std::vector<double> compute_times(kCycles);  // s; sized before the loop, as the workspace
  double largest_jump = 0.0;   // the largest change of the twist between two cycles at the loss
  wvs::Vector6d previous = wvs::Vector6d::Zero();
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    measure(camera, cMo, o_P, cycle, measurement);
    const auto start = std::chrono::steady_clock::now();
    const wvs::LawOutput& out = law.compute(camera, measurement, ws);  // no allocation
    compute_times[static_cast<std::size_t>(cycle)] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    const wvs::LawDiagnostics& d = out.diagnostics;
    if (d.mode == wvs::LawMode::kDegraded)  // fewer than six dof fixed: the others are left at rest
      std::printf("cycle %d: %d dof controlled of 6\n", cycle, d.controlled_dof);
    if (cycle == kLostAt - 1 || cycle == kLostAt)
      std::printf("cycle %d: %d points measured, %d weighted, rank %d\n", cycle, d.measured_points,
                  d.weighted_points, d.rank);
    if (cycle >= kLostAt - 1 && cycle <= kLostAt + 1) largest_jump = std::max(largest_jump, (out.v_c - previous).norm());
    previous = out.v_c;
    cMo = wvs::integrate_camera_twist(cMo, out.v_c, kPeriod);  // send v_c to the robot
  }

  const wvs::Pose cdMc = cdMo * cMo.inverse();
  const double position_error = cdMc.t.norm();
  std::printf("after %d cycles: position error %.2e m, orientation error %.2e rad\n", kCycles, position_error,
              cdMc.rotation_vector().norm());
  // The median is the law's cost; the slowest call is the scheduler's (a robot runs this on a
  // real-time kernel, not on a loaded desktop).
  std::sort(compute_times.begin(), compute_times.end());
  std::printf("twist change when point %d was lost: %.2e; compute: median %.1f us, slowest %.1f us\n", kLostPoint,
              largest_jump, 1e6 * compute_times[kCycles / 2], 1e6 * compute_times.back());
  // Converged (lambda = 2 1/s over 4 s: e^-8 of a 0.3 m / 0.3 rad start, with the saturation
  // at the start) with the point lost.
  return position_error < 1e-3 && cdMc.rotation_vector().norm() < 1e-3 ? 0 : 1;
} catch (const wvs::Error& e) {
  // Bad input (a NaN pixel, a bad option) or too few points: a typed error, never a NaN twist.
  std::fprintf(stderr, "realtime_loop: %s\n", e.what());
  return 2;
}
