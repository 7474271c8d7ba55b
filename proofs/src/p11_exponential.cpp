// Proposition 11: with an exact interaction matrix (and W, C constant), Eq. (7) holds: the task
// function decreases as e(t) = e(0) exp(-lambda t).
#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "propositions.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"

namespace wvs::proofs {
namespace {

// max_k |e(k dt) - e(0) exp(-lambda k dt)| / |e(0)| over [0, duration], in closed loop.
double deviation(const Scenario& sc, const ReferenceFeatures& reference, const Pose& cMo_start, double dt,
                 double depth_scale) {
  ImageBasedLawOptions options;
  options.lambda = 1.0;
  options.weighting = false;                          // W = I while every point is seen
  options.interaction = InteractionEstimate::kCurrent;  // L-hat = L(s, Z): exact with the true depths
  options.gain_matrix = GainMatrix::kFixedAtReference;  // C = (W* L*)^+ constant
  options.full_diagnostics = false;
  const ImageBasedLaw law(options, reference);
  ImageBasedLaw::Workspace ws = law.make_workspace();
  const int n = law.size();
  FeatureMeasurement measurement = FeatureMeasurement::of_size(n);
  Pose cMo = cMo_start;
  Vector6d e0 = Vector6d::Zero();
  double worst = 0.0;
  const int steps = static_cast<int>(std::lround(3.0 / dt));
  for (int k = 0; k <= steps; ++k) {
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c_P = cMo * Eigen::Vector3d(sc.object_points.col(i));
      if (!sc.camera.sees(c_P)) throw InvalidInput("start pose", "every point seen during the run", "a point left");
      measurement.pixels.col(i) = sc.camera.project(c_P);
      measurement.measured(i) = true;
      measurement.depths(i) = depth_scale * c_P.z();
    }
    const LawOutput& out = law.compute(sc.camera, measurement, ws);
    if (k == 0) e0 = out.task_error;
    worst = std::max(worst, (out.task_error - e0 * std::exp(-options.lambda * k * dt)).norm() / e0.norm());
    cMo = integrate_camera_twist(cMo, out.v_c, dt);
  }
  return worst;
}

}  // namespace

Proposition exponential_decrease_with_exact_L(double depth_scale) {
  Proposition p;
  p.title = depth_scale == 1.0 ? "Exponential decrease with an exact L" : "Exponential decrease with WRONG depths";
  p.equation = "Eq. (6)-(9)";
  p.claim = "imposing e-dot = -lambda e (Eq. 7), the law of Eq. (9) makes e decrease exponentially at rate lambda "
            "(exact when L-hat = L and W, C are constant: W-dot = 0)";
  p.method = "closed-loop run with exact pose integration, dt = 0.01 s and 0.001 s: the deviation from e(0) exp(-lambda t) "
             "is the O(dt) error of the zero-order hold";
  p.measure = "max_t |e(t) - e(0) exp(-lambda t)| / |e(0)| at dt = 0.001 s";
  p.comparison = Comparison::kAtMost;
  p.bound = 1e-3;  // the hold's error is about lambda dt / (2 e) = 1.8e-4 at dt = 0.001 s, lambda = 1
  Scenario sc = load_scenario(std::string(WVS_SOURCE_DIR) + "/scenarios/paper-constant-L.yaml");
  sc.object_points = Eigen::Matrix3Xd(sc.object_points.leftCols(7));  // P8 is near the border: left out
  const ReferenceFeatures reference = reference_features(sc);
  Vector6d delta;
  delta << 0.04, -0.03, 0.08, 0.06, -0.05, 0.1;  // m and rad
  const Pose cMo_start = integrate_camera_twist(sc.cdMo, delta, 1.0);
  const double coarse = deviation(sc, reference, cMo_start, 0.01, depth_scale);
  const double fine = deviation(sc, reference, cMo_start, 0.001, depth_scale);
  p.worst = fine;
  p.inputs = "paper-constant-L's first 7 points, lambda = 1, weights off, L-hat = L(s, Z) with " +
             std::string(depth_scale == 1.0 ? "the true depths" : "the true depths times " + fmt(depth_scale)) +
             ", C = (L*)^+ fixed, start 4-8 cm and 3-6 deg from the reference, 3 s";
  p.notes.push_back("Deviation " + fmt(coarse) + " at dt = 0.01 s, " + fmt(fine) + " at dt = 0.001 s (ratio " +
                    fmt(coarse / fine) + ": O(dt), so e -> e(0) exp(-lambda t) as dt -> 0).");
  p.notes.push_back("Reason: e = C (s - s*) with C constant gives e-dot = C L v = -lambda C L (C L-hat)^-1 e = -lambda e "
                    "when L-hat = L. With weights, e-dot gains C W-dot (s - s*), which Eq. (9) neglects.");
  return p;
}

}  // namespace wvs::proofs
