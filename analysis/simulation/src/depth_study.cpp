#include "wvs/simulation/depth_study.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <random>
#include <sstream>

#include "wvs/estimation/depth_estimation.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/image_based_law.hpp"

namespace wvs {
namespace {

/// A random non-planar object: 9 points in a 0.2 x 0.2 x 0.14 m box, object frame at its centre.
Eigen::Matrix3Xd random_object(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-0.1, 0.1);
  std::uniform_real_distribution<double> z(-0.07, 0.07);
  Eigen::Matrix3Xd o_P(3, 9);
  for (int i = 0; i < 9; ++i) o_P.col(i) = Eigen::Vector3d(xy(rng), xy(rng), z(rng));
  return o_P;
}

/// The camera of both studies: f = 500 px on a 500 x 500 image, the paper's (there is no default).
Camera study_camera() { return Camera::centred(500.0, 500.0, 500.0, 500.0); }

/// cMo of a camera at o_p (object frame) looking at the object's origin, image y roughly along o_y.
Pose look_at(const Eigen::Vector3d& o_p) {
  const Eigen::Vector3d z = (-o_p).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z);
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Pose oMc;
  oMc.R.col(0) = x;
  oMc.R.col(1) = y;
  oMc.R.col(2) = z;
  oMc.t = o_p;
  return oMc.inverse();
}

/// A camera moving past the object at `speed`, always looking at it, 0.5-0.8 m away.
std::vector<Pose> random_trajectory(std::mt19937_64& rng, int steps, double dt, double speed) {
  std::uniform_real_distribution<double> distance(0.5, 0.8);
  std::uniform_real_distribution<double> offset(-0.1, 0.1);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  const Eigen::Vector3d start(offset(rng), offset(rng), -distance(rng));
  const double a = angle(rng);
  const Eigen::Vector3d velocity = speed * Eigen::Vector3d(std::cos(a), std::sin(a), 0.2 * std::sin(3.0 * a)).normalized();
  std::vector<Pose> cMo;
  for (int k = 0; k < steps; ++k) cMo.push_back(look_at(start + velocity * (k * dt)));
  return cMo;
}

/// Pixels with Gaussian noise (sigma px) and, with probability p_out, a gross error of out_px.
FeatureMeasurement observe(const Camera& camera, const Pose& cMo, const Eigen::Matrix3Xd& o_P, double sigma,
                           double p_out, double out_px, std::mt19937_64& rng) {
  const int n = static_cast<int>(o_P.cols());
  FeatureMeasurement m = FeatureMeasurement::of_size(n);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c_P = cMo * o_P.col(i);
    if (!camera.sees(c_P)) continue;
    Eigen::Vector2d p = camera.project(c_P) + sigma * Eigen::Vector2d(noise(rng), noise(rng));
    if (p_out > 0.0 && uniform(rng) < p_out) {
      const double phi = 2.0 * M_PI * uniform(rng);
      p += out_px * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    }
    m.pixels.col(i) = p;
    m.measured(i) = true;
  }
  return m;
}

struct Accumulator {
  std::vector<double> errors;  // |Z-hat - Z| / Z
  int estimates = 0;
  int usable = 0;
  double iterations = 0.0;
  double time_s = 0.0;

  void add(const DepthEstimate& r, const FeatureMeasurement& m, const Pose& cMo, const Eigen::Matrix3Xd& o_P) {
    ++estimates;
    iterations += r.iterations;
    time_s += r.solve_time_s;
    if (!r.usable()) return;
    ++usable;
    for (int i = 0; i < o_P.cols(); ++i) {
      if (!m.measured(i) || !r.has_depth(i)) continue;
      const double Z = (cMo * o_P.col(i)).z();
      errors.push_back(std::abs(r.depths(i) - Z) / Z);
    }
  }

  void fill(DepthStudyRow& row) const {
    row.samples = static_cast<int>(errors.size());
    if (!errors.empty()) {
      double sum = 0.0;
      for (double e : errors) sum += e * e;
      row.rms_error = std::sqrt(sum / static_cast<double>(errors.size()));
      std::vector<double> sorted = errors;
      std::sort(sorted.begin(), sorted.end());
      row.p95_error = sorted[static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1))];
    }
    row.usable_fraction = estimates > 0 ? static_cast<double>(usable) / estimates : 0.0;
    row.mean_iterations = estimates > 0 ? iterations / estimates : 0.0;
    row.mean_time_us = estimates > 0 ? 1e6 * time_s / estimates : 0.0;
  }
};

DepthStudyRow run_configuration(const DepthStudyOptions& options, const std::string& estimator, const std::string& sweep,
                                double noise, int window, bool outliers) {
  DepthStudyRow row;
  row.estimator = estimator;
  row.sweep = sweep;
  row.noise_px = noise;
  row.window = estimator == "model_free" ? window : 0;
  row.outliers = outliers;
  const Camera camera = study_camera();
  Accumulator acc;
  // Same scenes for every configuration: the seed depends on the trial only.
  for (int trial = 0; trial < options.trials; ++trial) {
    std::mt19937_64 rng(options.seed * 1000003ULL + static_cast<std::uint64_t>(trial));
    const Eigen::Matrix3Xd o_P = random_object(rng);
    const std::vector<Pose> cMo = random_trajectory(rng, options.steps, options.dt, options.speed);
    const double p_out = outliers ? options.outlier_probability : 0.0;
    if (estimator == "model_based") {
      ModelBasedDepthEstimator est({}, o_P);
      for (int k = 0; k < options.steps; ++k) {
        const FeatureMeasurement m = observe(camera, cMo[k], o_P, noise, p_out, options.outlier_px, rng);
        const Pose cprevMc = k > 0 ? cMo[k - 1] * cMo[k].inverse() : Pose::identity();
        acc.add(est.estimate(camera, m, k > 0 ? std::optional<Pose>(cprevMc) : std::nullopt), m, cMo[k], o_P);
      }
    } else {
      ModelFreeDepthOptions mf;
      mf.window = window;
      ModelFreeDepthEstimator est(mf, 9);
      for (int k = 0; k < options.steps; ++k) {
        const FeatureMeasurement m = observe(camera, cMo[k], o_P, noise, p_out, options.outlier_px, rng);
        const Pose cprevMc = k > 0 ? cMo[k - 1] * cMo[k].inverse() : Pose::identity();
        const ModelFreeDepthResult r = est.estimate(camera, m, cprevMc);
        if (k + 1 >= window) acc.add(r, m, cMo[k], o_P);  // once the window is full
      }
    }
  }
  acc.fill(row);
  return row;
}

/// RMS over the points of |p - p*| per coordinate (pixels); infinity when no point is in front.
double image_error_px(const Eigen::Matrix2Xd& pixels, const Eigen::Matrix2Xd& reference, const std::vector<bool>& use) {
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < pixels.cols(); ++i) {
    if (!use[static_cast<std::size_t>(i)]) continue;
    sum += (pixels.col(i) - reference.col(i)).squaredNorm();
    ++count;
  }
  return count > 0 ? std::sqrt(sum / (2.0 * count)) : std::numeric_limits<double>::infinity();
}

}  // namespace

DepthLoopRow run_depth_loop(const DepthStudyOptions& options, const std::string& source) {
  options.validate();
  if (source != "true" && source != "model_based" && source != "model_free" && source != "reference")
    throw InvalidInput("source", "true, model_based, model_free or reference", source);
  DepthLoopRow row;
  row.depth_source = source;
  const Camera camera = study_camera();
  std::mt19937_64 rng(options.seed);
  const Eigen::Matrix3Xd o_P = random_object(rng);
  const Pose cdMo = look_at(Eigen::Vector3d(0.0, 0.0, -0.6));
  ReferenceFeatures reference;
  reference.camera = camera;
  reference.pixels.resize(2, 9);
  reference.depths.resize(9);
  for (int i = 0; i < 9; ++i) {
    const Eigen::Vector3d c_P = cdMo * o_P.col(i);
    reference.pixels.col(i) = camera.project(c_P);
    reference.depths(i) = c_P.z();
  }
  const ImageBasedLaw law(ImageBasedLawOptions{}, reference);
  auto ws = law.make_workspace();
  // Start 12 cm and ~14 degrees away from the desired pose.
  Pose cMo = exp_se3((Vector6d() << 0.06, -0.05, 0.09, 0.12, -0.1, 0.15).finished()).inverse() * cdMo;

  ModelBasedDepthEstimator model_based({}, o_P);
  ModelFreeDepthEstimator model_free(options.loop_model_free, 9);
  DepthFallback fallback(reference.depths);
  Pose cprevMc = Pose::identity();
  Vector6d v_previous = Vector6d::Zero();
  double error_px = 0.0;
  for (int k = 0; k < options.loop_steps; ++k) {
    FeatureMeasurement m = observe(camera, cMo, o_P, options.loop_noise_px, 0.0, 0.0, rng);
    DepthLoopStep step;
    step.step = k;
    if (source == "true") {
      m.depths.resize(9);
      for (int i = 0; i < 9; ++i) m.depths(i) = (cMo * o_P.col(i)).z();
      step.estimated = 9;
    } else if (source == "reference") {
      m.depths = reference.depths;
    } else if (source == "model_based") {
      const DepthFallbackReport& report = fallback.apply(model_based.estimate(camera, m, cprevMc), m);
      if (report.worst != DepthOrigin::kEstimated) ++row.fallback_steps;
      step.estimated = report.estimated;
    } else {
      // One estimate per control step, then the fallback fills what the estimate cannot give.
      const ModelFreeDepthResult r = model_free.estimate(camera, m, cprevMc);
      const DepthFallbackReport& report = fallback.apply(r, m);
      if (report.worst != DepthOrigin::kEstimated) ++row.fallback_steps;
      step.estimated = r.points_used;
      step.max_parallax_px = r.parallax_px.size() > 0 ? r.parallax_px.maxCoeff() : 0.0;
    }
    try {
      const LawOutput& out = law.compute(camera, m, ws);
      if (k > 0) row.max_twist_jump = std::max(row.max_twist_jump, (out.v_c - v_previous).norm());
      v_previous = out.v_c;
    } catch (const Error& e) {
      row.note = std::string("stopped at step ") + std::to_string(k) + ": " + e.what();
      break;
    }
    // Image error in pixels, from the true projection (the noise is not the law's fault); the
    // error of the noisy pixels the law was given is traced beside it.
    Eigen::Matrix2Xd true_pixels(2, 9);
    std::vector<bool> in_front(9, false);
    double depth_sum = 0.0;
    for (int i = 0; i < 9; ++i) {
      const Eigen::Vector3d c_P = cMo * o_P.col(i);
      in_front[static_cast<std::size_t>(i)] = c_P.z() > 0.0;
      true_pixels.col(i) = c_P.z() > 0.0 ? camera.project(c_P) : Eigen::Vector2d::Zero();
      const double e = std::abs(m.depths(i) - c_P.z()) / c_P.z();
      depth_sum += e * e;
      step.depth_max_error = std::max(step.depth_max_error, e);
    }
    std::vector<bool> measured(9, false);
    for (int i = 0; i < 9; ++i) measured[static_cast<std::size_t>(i)] = m.measured(i);
    error_px = image_error_px(true_pixels, reference.pixels, in_front);
    step.error_px = error_px;
    step.measured_error_px = image_error_px(m.pixels, reference.pixels, measured);
    step.depth_rms_error = std::sqrt(depth_sum / 9.0);
    step.twist = v_previous.norm();
    row.trace.push_back(step);
    if (row.steps_to_1px < 0 && error_px < 1.0) row.steps_to_1px = k;
    cprevMc = exp_se3(v_previous * options.dt);
    cMo = integrate_camera_twist(cMo, v_previous, options.dt);
  }
  row.final_error_px = error_px;
  row.converged = row.note.empty() && error_px < 1.0 + 2.0 * options.loop_noise_px;
  return row;
}

namespace {

std::string fixed(double x, int precision) { return detail::format_number(x, precision, detail::NumberStyle::kFixed); }

}  // namespace

ModelFreeDepthOptions depth_loop_model_free_options() {
  ModelFreeDepthOptions options;
  // 5 mm: over seeds 1-10 of the loop, 2 mm (the simulator's choice for dt = 10 ms) still ends
  // above 0.5 px on one seed (0.87 px); 5 and 10 mm end within 0.005 px of the true depths.
  options.keyframe_spacing = 5e-3;
  return options;
}

void DepthStudyOptions::validate() const {
  auto at_least = [](const char* field, int x, int minimum) {
    if (x < minimum) throw InvalidInput(field, "at least " + std::to_string(minimum), std::to_string(x));
  };
  auto positive = [](const char* field, double x) {
    if (!std::isfinite(x) || !(x > 0.0)) throw InvalidInput(field, "a finite number > 0", fixed(x, 6));
  };
  at_least("trials", trials, 1);
  at_least("steps", steps, 2);
  positive("dt", dt);
  positive("speed", speed);
  if (noise_px.empty()) throw InvalidInput("noise_px", "at least one noise level", "none");
  for (double s : noise_px)
    if (!std::isfinite(s) || s < 0.0) throw InvalidInput("noise_px", "noise levels >= 0", fixed(s, 6));
  if (windows.empty()) throw InvalidInput("windows", "at least one window length", "none");
  for (int w : windows) at_least("windows", w, 2);
  if (!std::isfinite(window_sweep_noise_px) || window_sweep_noise_px < 0.0)
    throw InvalidInput("window_sweep_noise_px", "a noise level >= 0", fixed(window_sweep_noise_px, 6));
  at_least("window", window, 2);
  if (!(outlier_probability >= 0.0 && outlier_probability <= 1.0))
    throw InvalidInput("outlier_probability", "a probability in [0, 1]", fixed(outlier_probability, 6));
  positive("outlier_px", outlier_px);
  at_least("loop_steps", loop_steps, 1);
  if (!std::isfinite(loop_noise_px) || loop_noise_px < 0.0)
    throw InvalidInput("loop_noise_px", "a noise level >= 0", fixed(loop_noise_px, 6));
  try {
    loop_model_free.validate();
  } catch (const InvalidInput& e) {
    // Name the field as the caller sees it (`window` alone would be the sweep's): the message is
    // "<field>: expected <what>, got <value>" (wvs/errors.hpp).
    const std::string what = e.what();
    const std::size_t expected = what.find(": expected ");
    const std::size_t got = what.rfind(", got ");
    if (expected == std::string::npos || got == std::string::npos || got < expected) throw;
    throw InvalidInput("loop_model_free." + e.field(), what.substr(expected + 11, got - expected - 11),
                       what.substr(got + 6));
  }
}

DepthStudyTable run_depth_study(const DepthStudyOptions& options) {
  options.validate();
  DepthStudyTable table;
  table.options = options;
  for (bool outliers : {false, true}) {
    if (options.loop_only) break;
    for (double noise : options.noise_px) {
      table.rows.push_back(run_configuration(options, "model_based", "noise", noise, 0, outliers));
      table.rows.push_back(run_configuration(options, "model_free", "noise", noise, options.window, outliers));
    }
    for (int window : options.windows)
      table.rows.push_back(
          run_configuration(options, "model_free", "window", options.window_sweep_noise_px, window, outliers));
  }
  for (const char* source : {"true", "model_based", "model_free", "reference"})
    table.loop.push_back(run_depth_loop(options, source));
  return table;
}

std::string DepthStudyTable::to_text() const {
  std::ostringstream os;
  os << "depth error over " << options.trials << " trials x " << options.steps << " frames (seed " << options.seed
     << "), outliers: " << 100.0 * options.outlier_probability << " % of points off by " << options.outlier_px
     << " px\n";
  os << std::left << std::setw(12) << "estimator" << std::setw(8) << "sweep" << std::right << std::setw(7) << "noise"
     << std::setw(7) << "window" << std::setw(9) << "outliers" << std::setw(10) << "rms %" << std::setw(10) << "p95 %"
     << std::setw(9) << "usable" << std::setw(7) << "iter" << std::setw(9) << "us" << std::setw(8) << "samples"
     << '\n';
  for (const auto& r : rows) {
    os << std::left << std::setw(12) << r.estimator << std::setw(8) << r.sweep << std::right << std::setw(7)
       << fixed(r.noise_px, 2) << std::setw(7) << (r.window > 0 ? std::to_string(r.window) : "-") << std::setw(9)
       << (r.outliers ? "yes" : "no") << std::setw(10) << fixed(100.0 * r.rms_error, 3) << std::setw(10)
       << fixed(100.0 * r.p95_error, 3) << std::setw(9) << fixed(r.usable_fraction, 3) << std::setw(7)
       << fixed(r.mean_iterations, 1) << std::setw(9) << fixed(r.mean_time_us, 0) << std::setw(8) << r.samples
       << '\n';
  }
  os << "\nweighted law (L-hat current) from a perturbed pose, " << options.loop_steps << " steps of " << options.dt
     << " s, " << options.loop_noise_px << " px noise\n";
  os << std::left << std::setw(13) << "depths" << std::right << std::setw(10) << "converged" << std::setw(12)
     << "final px" << std::setw(10) << "to 1 px" << std::setw(12) << "max |dv|" << std::setw(10) << "fallback"
     << "  note\n";
  for (const auto& r : loop) {
    os << std::left << std::setw(13) << r.depth_source << std::right << std::setw(10) << (r.converged ? "yes" : "no")
       << std::setw(12) << fixed(r.final_error_px, 3) << std::setw(10) << r.steps_to_1px << std::setw(12)
       << fixed(r.max_twist_jump, 4) << std::setw(10) << r.fallback_steps << "  " << r.note << '\n';
  }
  return os.str();
}

void DepthStudyTable::write_csv(const std::string& study_path, const std::string& loop_path,
                                const std::string& trace_path) const {
  std::ofstream study(study_path);
  if (!study) throw InvalidInput("study_path", "a writable file", study_path);
  study << "estimator,sweep,noise_px,window,outliers,rms_error,p95_error,usable_fraction,mean_iterations,"
           "mean_time_us,samples\n";
  study.precision(9);
  for (const auto& r : rows)
    study << r.estimator << ',' << r.sweep << ',' << r.noise_px << ',' << r.window << ',' << (r.outliers ? 1 : 0)
          << ',' << r.rms_error << ',' << r.p95_error << ',' << r.usable_fraction << ',' << r.mean_iterations << ','
          << r.mean_time_us << ',' << r.samples << '\n';
  std::ofstream loop_file(loop_path);
  if (!loop_file) throw InvalidInput("loop_path", "a writable file", loop_path);
  loop_file << "depth_source,converged,final_error_px,steps_to_1px,max_twist_jump,fallback_steps,note\n";
  loop_file.precision(9);
  for (const auto& r : loop)
    loop_file << r.depth_source << ',' << (r.converged ? 1 : 0) << ',' << r.final_error_px << ',' << r.steps_to_1px
              << ',' << r.max_twist_jump << ',' << r.fallback_steps << ",\"" << r.note << "\"\n";
  if (trace_path.empty()) return;
  std::ofstream trace(trace_path);
  if (!trace) throw InvalidInput("trace_path", "a writable file", trace_path);
  trace << "depth_source,step,error_px,measured_error_px,depth_rms_error,depth_max_error,estimated,max_parallax_px,"
           "twist\n";
  trace.precision(9);
  for (const auto& r : loop)
    for (const auto& s : r.trace)
      trace << r.depth_source << ',' << s.step << ',' << s.error_px << ',' << s.measured_error_px << ','
            << s.depth_rms_error << ',' << s.depth_max_error << ',' << s.estimated << ',' << s.max_parallax_px << ','
            << s.twist << '\n';
}

}  // namespace wvs
