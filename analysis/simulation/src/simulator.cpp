#include "wvs/simulation/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <fstream>
#include <limits>
#include <memory>
#include <random>

#include "wvs/simulation/depth_source.hpp"
#include "wvs/simulation/image_measurement.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

using detail::kNaN;
/// At most this many rendered frames saved per run (one at each visibility event): a run whose
/// dots flicker at the border must not fill the disk.
constexpr int kMaxSavedFrames = 40;

// Appends x to a CSV line with 10 significant digits (%.10g); NaN as "nan".
void append_number(std::string& line, double x) {
  if (!line.empty()) line += ',';
  if (std::isnan(x)) {
    line += "nan";
    return;
  }
  line += detail::format_number(x, 10);
}

std::string csv_header(int n, bool robot, bool vision) {
  std::string header = "t,vx,vy,vz,wx,wy,wz,pvx,pvy,pvz,pwx,pwy,pwz,x,y,z,thetaux,thetauy,thetauz,focal,measured,weighted";
  for (int i = 0; i < n; ++i) header += ",w" + std::to_string(i + 1);
  for (int i = 0; i < n; ++i) header += ",u" + std::to_string(i + 1) + ",v" + std::to_string(i + 1);
  // With a robot (robot.hpp), after the columns of the ideal loop so that those keep their places:
  // the applied twist, the age of the image the law read (s) and the points the tracker lost in
  // the last image.
  if (robot) header += ",vx_applied,vy_applied,vz_applied,wx_applied,wy_applied,wz_applied,latency,dropped";
  // With a vision section (vision_model.hpp), last: per point the true projection of the image the
  // law read, the tracker's error (px) and its status (0 tracked, 1 cut, 2 lost, 3 re-acquired).
  if (vision)
    for (int i = 0; i < n; ++i) {
      const std::string k = std::to_string(i + 1);
      header += ",u_true" + k + ",v_true" + k + ",track_error" + k + ",status" + k;
    }
  return header;
}

// Sum of the perturbation twists over [t0, t1], in the camera frame of cMo.
Vector6d perturbation_twist(const Scenario& scenario, const Pose& cMo, double t0, double t1) {
  Vector6d v = Vector6d::Zero();
  for (const Perturbation& p : scenario.perturbations) {
    const double k = p.mean_factor(t0, t1);
    if (k == 0.0) continue;
    if (p.frame == TwistFrame::kCamera) {
      v += k * p.twist;
    } else {
      // World (object) axes to camera axes: v_c = cRo v_o, w_c = cRo w_o (the same physical
      // velocity of the camera, its components in the camera frame).
      v.head<3>() += k * (cMo.R * p.twist.head<3>());
      v.tail<3>() += k * (cMo.R * p.twist.tail<3>());
    }
  }
  return v;
}

}  // namespace

double step_count(double duration, double dt) { return std::floor(duration / dt + 1e-9) + 1.0; }

void require_step_count(double duration, double dt, long max_steps, const std::string& what) {
  if (max_steps < 1) throw InvalidInput("max_steps", "at least 1", std::to_string(max_steps));
  const double steps = step_count(duration, dt);
  // Written as !(steps <= max) so that a NaN count (dt or duration NaN) is refused too.
  if (!(steps <= static_cast<double>(max_steps)))
    throw InvalidInput("dt", "at most " + std::to_string(max_steps) + " steps in " + what +
                                 " (duration / dt; --max-steps raises the limit)",
                       detail::format_number(steps, 6) + " steps (duration " + detail::format_number(duration, 6) +
                           " s, dt " + detail::format_number(dt, 6) + " s)");
}

namespace {

// The cause of a stop, from the type of the error (and, for a degenerate configuration, whether it
// is the invariant space's: build_invariant_space's messages start with "S is").
StopCause stop_cause(const Error& e) {
  if (const auto* few = dynamic_cast<const InsufficientFeatures*>(&e))
    return few->got() == 0 ? StopCause::kAllPointsLost : StopCause::kTooFewPoints;
  if (dynamic_cast<const DegenerateConfiguration*>(&e)) {
    const std::string_view what = e.what();
    if (what.rfind("S is", 0) == 0) return StopCause::kSingularS;
    // Weights so small that W L-hat rounds to zero: no point carries weight in effect.
    if (what.rfind("W L-hat is zero", 0) == 0 || what.rfind("H J is zero", 0) == 0) return StopCause::kAllPointsLost;
    return StopCause::kOtherDegenerate;
  }
  return StopCause::kInvalidInput;
}

// The closed loop of one law through one scenario, one named step per stage of a control period
// (measure, estimate depth, compute the law, record, integrate). simulate_law runs it.
class ClosedLoop {
 public:
  ClosedLoop(const Scenario& scenario, LawKind kind, const SimulationOptions& options)
      : scenario_(scenario),
        options_(options),
        reference_(reference_features(scenario)),
        law_(kind, law_settings(scenario, options), reference_),
        ws_(law_.make_workspace()),
        n_(law_.size()),
        dt_(scenario.dt),
        steps_(static_cast<long>(std::floor(scenario.duration / dt_ + 1e-9))),
        rng_(scenario.noise.seed),
        noise_(0.0, 1.0),
        m_star_(2, n_),
        cMo_(scenario.cMo_initial),
        cMo_previous_(cMo_),
        measurement_(FeatureMeasurement::of_size(n_)),
        previously_measured_(MeasuredMask::Constant(n_, false)),
        c_points_(3, n_),
        progress_every_(std::max<long>(1, steps_ / 50)) {
    if (scenario.robot) {
      robot_camera_.emplace(*scenario.robot, dt_, n_);
      actuator_.emplace(*scenario.robot, dt_);
    }
    if (scenario.vision) {
      // The samples of the error plot and the saved frames for the run that writes files only.
      vision_ = make_image_tracker(scenario, !options.csv_file.empty());
      vision_frames_.resize(scenario.robot ? static_cast<std::size_t>(scenario.robot->latency_frames) + 1 : 1);
      if (!options.csv_file.empty() && scenario.vision->save_frames) frames_dir_ = options.csv_file.parent_path() / "frames";
    }
    if (!options.csv_file.empty()) {
      csv_.open(options.csv_file);
      if (!csv_) throw InvalidInput(options.csv_file.string(), "a writable CSV file", "cannot open it");
      csv_ << csv_header(n_, robot_camera_.has_value(), scenario.vision.has_value()) << '\n';
    }
    if (scenario.depth == DepthSource::kEstimator) estimator_ = options.depth_estimator(scenario, kind);
    if (scenario.depth == DepthSource::kModelBased || scenario.depth == DepthSource::kModelFree)
      estimator_ = make_depth_estimator(scenario, scenario.depth);
    // m_i* for the final feature error.
    for (int i = 0; i < n_; ++i) m_star_.col(i) = reference_.camera.intrinsics.normalized(reference_.pixels.col(i));
    run_.kind = kind;
    run_.dt = dt_;
    run_.fewest_measured = n_;
    run_.fewest_weighted = n_;
    run_.smallest_singular_value = std::numeric_limits<double>::infinity();
  }

  LawRun run() {
    for (long k = 0; k <= steps_; ++k) {
      const double t = static_cast<double>(k) * dt_;
      const Camera camera = scenario_.zoom.at(scenario_.camera, t);
      const LawOutput* output = robot_camera_ ? robot_step(k, t, camera) : ideal_step(k, t, camera);
      if (output == nullptr) break;
      const Vector6d v_perturbation = perturbation_twist(scenario_, cMo_, t, t + dt_);
      // The ideal loop applies the command itself; a robot's actuator follows it (robot.hpp).
      const Vector6d& v_applied = actuator_ ? actuator_->step(output->v_c) : output->v_c;
      record(k, t, camera, *output, v_perturbation, v_applied);
      if (k == steps_) {
        run_.completed = true;
        break;
      }
      integrate(v_applied, v_perturbation);
    }
    finish();
    return std::move(run_);
  }

 private:
  static LawSettings law_settings(const Scenario& scenario, const SimulationOptions& options) {
    LawSettings settings;
    settings.lambda = scenario.lambda;
    settings.shape = scenario.shape;
    settings.interaction = scenario.interaction;
    settings.gain_matrix = scenario.gain_matrix;
    settings.full_diagnostics = options.full_diagnostics;
    settings.exact_weight_rate = options.exact_weight_rate;
    settings.control = scenario.control;
    settings.inverse_damping = scenario.inverse_damping;
    settings.max_transition_points = scenario.max_transition_points;
    settings.qp = scenario.qp;
    settings.predictive = scenario.predictive;
    return settings;
  }

  // The pose of the camera in the reference camera frame, and its rotation angle.
  std::pair<Pose, double> deviation(const Pose& c_M_o) const {
    const Pose cdMc = scenario_.cdMo * c_M_o.inverse();
    return std::pair{cdMc, Eigen::AngleAxisd(cdMc.R).angle()};
  }

  // The ideal loop: the law reads the image of this step.
  const LawOutput* ideal_step(long k, double t, const Camera& camera) {
    if (vision_) {
      for (int i = 0; i < n_; ++i) c_points_.col(i) = cMo_ * Eigen::Vector3d(scenario_.object_points.col(i));
      take_rendered(t, camera, 0, measurement_);
      vision_given_ = &vision_frames_[0];
    } else {
      measure(camera);
    }
    estimate_depths(k, t, camera);
    given_ = &measurement_;
    return compute_law(t, camera, measurement_);
  }

  // With a robot: an image every camera period (noise, rounding, tracking faults), its depths from
  // the scenario's source (true at the time of the image, or the reference ones), and the law
  // reads the image of `latency_frames` frames ago with the camera that took it.
  const LawOutput* robot_step(long k, double t, const Camera& camera) {
    for (int i = 0; i < n_; ++i) c_points_.col(i) = cMo_ * Eigen::Vector3d(scenario_.object_points.col(i));
    if (robot_camera_->captures_at(k)) {
      RobotFrame& captured = robot_camera_->capture(k, t, camera, c_points_);
      FeatureMeasurement& image = captured.measurement;
      if (vision_) take_rendered(t, camera, captured.index, image);
      for (int i = 0; i < n_; ++i)
        if (image.measured(i))
          image.depths(i) = scenario_.depth == DepthSource::kTrue ? c_points_(2, i) : reference_.depths(i);
    }
    const RobotFrame& frame = robot_camera_->delayed();
    given_ = &frame.measurement;
    if (vision_) vision_given_ = &vision_frames_[static_cast<std::size_t>(frame.index) % vision_frames_.size()];
    return compute_law(t, frame.camera, frame.measurement);
  }

  // Image formation and visibility (Camera::sees); pixels NaN where not measured.
  void measure(const Camera& camera) {
    for (int i = 0; i < n_; ++i) {
      const Eigen::Vector3d c_P = cMo_ * Eigen::Vector3d(scenario_.object_points.col(i));
      c_points_.col(i) = c_P;
      bool seen = c_P.z() > 0.0;
      Eigen::Vector2d p = Eigen::Vector2d::Constant(kNaN);
      if (seen) {
        p = camera.project(c_P);
        if (scenario_.noise.sigma > 0.0) p += scenario_.noise.sigma * Eigen::Vector2d(noise_(rng_), noise_(rng_));
        seen = camera.bounds.contains(p);
      }
      measurement_.measured(i) = seen;
      measurement_.pixels.col(i) = seen ? p : Eigen::Vector2d::Constant(kNaN);
      measurement_.depths(i) = kNaN;
    }
  }

  // With a vision section: the image of the true pose rendered and tracked (vision_model.hpp); the law
  // reads the centroids of the dots not lost. Its frame record is kept with the image's index (the
  // robot's latency buffer), and the image is saved at a visibility event.
  void take_rendered(double t, const Camera& camera, long index, FeatureMeasurement& m) {
    const VisionFrame& frame = vision_->measure(camera, cMo_);
    for (int i = 0; i < n_; ++i) {
      const bool seen = is_measured(frame.status[static_cast<std::size_t>(i)]);
      m.measured(i) = seen;
      m.pixels.col(i) = seen ? Eigen::Vector2d(frame.measured_pixels.col(i)) : Eigen::Vector2d::Constant(kNaN);
      m.depths(i) = kNaN;
    }
    vision_frames_[static_cast<std::size_t>(index) % vision_frames_.size()] = frame;
    if (frame.event && !frames_dir_.empty() && saved_frames_ < kMaxSavedFrames) {
      vision_->save_frame(frames_dir_ / (std::string(law_name(run_.kind)) + "-t" +
                                         detail::format_number(t, 3, detail::NumberStyle::kFixed) + ".png"));
      ++saved_frames_;
    }
  }

  // The depths of L-hat for the measured points, from the scenario's depth source.
  void estimate_depths(long k, double t, const Camera& camera) {
    switch (scenario_.depth) {
      case DepthSource::kTrue:
        for (int i = 0; i < n_; ++i)
          if (measurement_.measured(i)) measurement_.depths(i) = c_points_(2, i);
        break;
      case DepthSource::kReference:
        for (int i = 0; i < n_; ++i)
          if (measurement_.measured(i)) measurement_.depths(i) = reference_.depths(i);
        break;
      case DepthSource::kEstimator:
      case DepthSource::kModelBased:
      case DepthSource::kModelFree: {
        const Pose cpMc = cMo_previous_ * cMo_.inverse();
        const DepthEstimatorInput input{static_cast<int>(k), t, k == 0 ? 0.0 : dt_, camera, measurement_, cpMc};
        estimator_(input, measurement_.depths);
        break;
      }
    }
  }

  // One iteration of the law; nullptr (and the run stopped, with the reason) if it throws.
  const LawOutput* compute_law(double t, const Camera& camera, const FeatureMeasurement& measurement) {
    try {
      ServoLaw::control_state(ws_).t = t;  // the smooth start's time: since the run began
      return &law_.compute(camera, measurement, ws_);
    } catch (const Error& e) {
      run_.completed = false;
      run_.stop_time = t;
      run_.stop_reason = "at t = " + detail::format_number(t, 6) + " s: " + e.what();
      run_.stop_cause = stop_cause(e);
      return nullptr;
    }
  }

  // The measures of the run, the CSV row, the trajectory sample, the observer and the progress.
  void record(long k, double t, const Camera& camera, const LawOutput& output, const Vector6d& v_perturbation,
              const Vector6d& v_applied) {
    const Vector6d& v_c = output.v_c;
    const FeatureMeasurement& measurement = *given_;
    const LawDiagnostics& diag = output.diagnostics;
    ++run_.steps;
    run_.stop_time = t;
    if (k > 0) {
      const double change = (v_c - v_previous_).norm();
      if (change > run_.max_step_change) {
        run_.max_step_change = change;
        run_.max_step_change_time = t;
      }
      for (int i = 0; i < n_; ++i)
        if (measurement.measured(i) != previously_measured_(i))
          run_.events.push_back({t, i, static_cast<bool>(measurement.measured(i)), change});
    }
    const auto [cdMc, angle] = deviation(cMo_);
    const double distance = cdMc.t.norm();
    run_.peak_position_deviation = std::max(run_.peak_position_deviation, distance);
    run_.peak_orientation_deviation = std::max(run_.peak_orientation_deviation, angle);
    if (distance > scenario_.settling.position || angle > scenario_.settling.orientation) last_unsettled_ = k;
    run_.fewest_measured = std::min(run_.fewest_measured, diag.measured_points);
    run_.fewest_weighted = std::min(run_.fewest_weighted, diag.weighted_points);
    if (std::isfinite(diag.smallest_singular_value))
      run_.smallest_singular_value = std::min(run_.smallest_singular_value, diag.smallest_singular_value);

    if (csv_.is_open()) write_csv_row(t, camera, output, v_perturbation, cdMc, v_applied);
    if (options_.record_trajectory) {
      run_.trajectory.push_back({t, v_c, v_perturbation, cdMc, camera.intrinsics.fx, diag.measured_points,
                                 diag.weighted_points, output.weights, measurement.pixels, v_applied});
    }
    if (options_.observer) {
      options_.observer(StepView{static_cast<int>(k), t, camera, cMo_, scenario_.cdMo, c_points_, measurement, law_,
                                 ws_, output, v_perturbation, v_applied});
    }
    if (options_.progress && k % progress_every_ == 0) options_.progress(t);
    v_previous_ = v_c;
    previously_measured_ = measurement.measured;
    cMo_previous_ = cMo_;
  }

  void write_csv_row(double t, const Camera& camera, const LawOutput& output, const Vector6d& v_perturbation,
                     const Pose& cdMc, const Vector6d& v_applied) {
    line_.clear();
    append_number(line_, t);
    for (int j = 0; j < 6; ++j) append_number(line_, output.v_c(j));
    for (int j = 0; j < 6; ++j) append_number(line_, v_perturbation(j));
    for (int j = 0; j < 3; ++j) append_number(line_, cdMc.t(j));
    const Eigen::Vector3d theta_u = cdMc.rotation_vector();
    for (int j = 0; j < 3; ++j) append_number(line_, theta_u(j));
    append_number(line_, camera.intrinsics.fx);
    append_number(line_, output.diagnostics.measured_points);
    append_number(line_, output.diagnostics.weighted_points);
    for (int i = 0; i < n_; ++i) append_number(line_, output.weights(i));
    for (int i = 0; i < n_; ++i) {
      append_number(line_, given_->pixels(0, i));
      append_number(line_, given_->pixels(1, i));
    }
    if (robot_camera_) {
      for (int j = 0; j < 6; ++j) append_number(line_, v_applied(j));
      append_number(line_, robot_camera_->latency(t));
      int dropped = 0;
      for (int i = 0; i < n_; ++i) dropped += robot_camera_->dropped(i) ? 1 : 0;
      append_number(line_, dropped);
    }
    if (vision_given_ != nullptr) {
      const VisionFrame& frame = *vision_given_;
      for (int i = 0; i < n_; ++i) {
        append_number(line_, frame.true_pixels(0, i));
        append_number(line_, frame.true_pixels(1, i));
        append_number(line_, frame.error(i));
        append_number(line_, static_cast<int>(frame.status[static_cast<std::size_t>(i)]));
      }
    }
    csv_ << line_ << '\n';
    if (!csv_) throw InvalidInput(options_.csv_file.string(), "a CSV file that can be written", "a failed write");
  }

  // Exact integration of the constant twist over [t, t + dt].
  void integrate(const Vector6d& v_c, const Vector6d& v_perturbation) {
    cMo_ = integrate_camera_twist(cMo_, v_c + v_perturbation, dt_);
  }

  // Final state: the last pose simulated (the pose at stop_time).
  void finish() {
    if (csv_.is_open() && !csv_.flush())
      throw InvalidInput(options_.csv_file.string(), "a CSV file that can be written", "a failed write");
    const auto [cdMc, angle] = deviation(cMo_);
    run_.final_position_error = cdMc.t.norm();
    run_.final_orientation_error = angle;
    double sum_sq = 0.0;
    for (int i = 0; i < n_; ++i) {
      const Eigen::Vector3d c_P = cMo_ * Eigen::Vector3d(scenario_.object_points.col(i));
      const Eigen::Vector2d m(c_P.x() / c_P.z(), c_P.y() / c_P.z());
      sum_sq += (m - m_star_.col(i)).squaredNorm();
    }
    run_.final_error = std::sqrt(sum_sq / n_);
    if (run_.completed && last_unsettled_ < steps_)
      run_.settling_time = static_cast<double>(last_unsettled_ + 1) * dt_;
    if (!std::isfinite(run_.smallest_singular_value)) run_.smallest_singular_value = kNaN;
    if (vision_) run_.vision = vision_summary(*vision_);
  }

  const Scenario& scenario_;
  const SimulationOptions& options_;
  const ReferenceFeatures reference_;
  const ServoLaw law_;
  ServoLaw::Workspace ws_;
  const int n_;
  const double dt_;
  const long steps_;
  std::ofstream csv_;
  DepthEstimator estimator_ = nullptr;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_;
  Eigen::Matrix2Xd m_star_;
  LawRun run_;
  Pose cMo_;
  Pose cMo_previous_;
  FeatureMeasurement measurement_;
  MeasuredMask previously_measured_;
  Eigen::Matrix3Xd c_points_;
  Vector6d v_previous_ = Vector6d::Zero();
  long last_unsettled_ = -1;  // last step outside the settling thresholds
  std::string line_;
  const long progress_every_;
  std::optional<RobotCamera> robot_camera_;  // with a robot section only
  std::optional<RobotActuator> actuator_;
  const FeatureMeasurement* given_ = nullptr;  // what the law read this step
  std::unique_ptr<ImageTracker> vision_;        // with a vision section only
  std::vector<VisionFrame> vision_frames_;      // the tracker's record of each image in the latency buffer
  const VisionFrame* vision_given_ = nullptr;   // that of the image the law read this step
  std::filesystem::path frames_dir_;            // where the frames of visibility events go; none if empty
  int saved_frames_ = 0;
};

}  // namespace

LawRun simulate_law(const Scenario& scenario, LawKind kind, const SimulationOptions& options) {
  scenario.validate();
  require_step_count(scenario.duration, scenario.dt, options.max_steps);
  if (scenario.depth == DepthSource::kEstimator && !options.depth_estimator)
    throw InvalidInput("control.depth", "a depth estimator plugged into the simulator for 'estimator'", "none");
  return ClosedLoop(scenario, kind, options).run();
}

bool converged(const LawRun& run, const SettlingThresholds& settling, double fraction) {
  return run.completed &&
         run.final_position_error <= std::max(settling.position, fraction * run.peak_position_deviation) &&
         run.final_orientation_error <= std::max(settling.orientation, fraction * run.peak_orientation_deviation);
}

ContinuityMeasure continuity(const LawRun& at_dt, const LawRun& at_dt_over_10) {
  ContinuityMeasure c;
  c.max_step_change = at_dt.max_step_change;
  c.max_step_change_at_dt_over_10 = at_dt_over_10.max_step_change;
  c.ratio = c.max_step_change_at_dt_over_10 > 0.0 ? c.max_step_change / c.max_step_change_at_dt_over_10 : kNaN;
  return c;
}

Experiment run_experiment(const Scenario& scenario, const ExperimentOptions& options) {
  scenario.validate();
  // Every run is checked before the first starts: no law's files written, then a refusal.
  require_step_count(scenario.duration, scenario.dt, options.max_steps);
  if (options.continuity) require_step_count(scenario.duration, scenario.dt / 10.0, options.max_steps, "the dt / 10 run");
  Experiment experiment;
  experiment.scenario = scenario;
  if (!options.out_dir.empty()) {
    std::error_code error;
    std::filesystem::create_directories(options.out_dir, error);
    if (error) throw InvalidInput(options.out_dir.string(), "a folder that can be created", error.message());
  }
  Scenario fine = scenario;
  fine.dt = scenario.dt / 10.0;
  for (LawKind kind : scenario.laws) {
    SimulationOptions sim;
    sim.depth_estimator = options.depth_estimator;
    sim.max_steps = options.max_steps;
    sim.record_trajectory = options.record_trajectory;
    sim.full_diagnostics = options.full_diagnostics;
    if (!options.out_dir.empty()) sim.csv_file = options.out_dir / (std::string(law_name(kind)) + ".csv");
    if (options.progress) sim.progress = [&, kind](double t) { options.progress(kind, false, t); };
    experiment.runs.push_back(simulate_law(scenario, kind, sim));
    experiment.csv_files.push_back(sim.csv_file);
    if (options.continuity) {
      SimulationOptions sim_fine;
      sim_fine.depth_estimator = options.depth_estimator;
      sim_fine.max_steps = options.max_steps;
      sim_fine.full_diagnostics = options.full_diagnostics;
      if (options.progress) sim_fine.progress = [&, kind](double t) { options.progress(kind, true, t); };
      experiment.fine_runs.push_back(simulate_law(fine, kind, sim_fine));
    }
  }
  return experiment;
}

}  // namespace wvs
