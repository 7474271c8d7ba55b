// Tests of wvs/simulation/simulator.hpp: the closed loop converges, weighted laws are continuous
// (their step change shrinks with dt) while unweighted ones jump, a law that loses its points stops
// cleanly, runs are reproducible, and the observer and depth hooks see what they should.
#include "wvs/simulation/simulator.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(simulator_test)

namespace fs = std::filesystem;

namespace {

wvs::Scenario shipped(const std::string& name) {
  return wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / (name + ".yaml"));
}

// A scenario without perturbation: the camera starts away from the reference pose.
wvs::Scenario offset_start() {
  wvs::Scenario s = shipped("paper-updated-L");
  s.perturbations.clear();
  s.duration = 8.0;
  s.cMo_initial = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.03, -0.02, 1.1),
                                                               Eigen::Vector3d(0.05, -0.08, 0.1));
  return s;
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("wvs-simulator-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

int count_lines(const fs::path& file) {
  std::ifstream in(file);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string last;
  for (std::string line; std::getline(in, line);) last = line;
  return last;
}

}  // namespace

BOOST_AUTO_TEST_CASE(both_image_based_laws_bring_the_camera_back_to_the_reference_pose) {
  const wvs::Scenario s = offset_start();
  for (auto kind : {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased}) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      const wvs::LawRun run = wvs::simulate_law(s, kind);
      BOOST_TEST_REQUIRE(run.completed, run.stop_reason);
      // exp(-lambda t) = exp(-8) = 3e-4 of an initial error of about 0.1 m / 0.14 rad (the loop is
      // not exactly exponential in the pose): 1e-4 leaves a margin of 3.
      BOOST_TEST(run.final_position_error < 1e-4);
      BOOST_TEST(run.final_orientation_error < 1e-4);
      BOOST_TEST(run.final_error < 1e-4);
      BOOST_TEST_REQUIRE(run.settling_time.has_value());
      BOOST_TEST(*run.settling_time < s.duration);
      BOOST_TEST(run.events.empty());
    }
  }
}

BOOST_AUTO_TEST_CASE(without_perturbation_a_camera_at_the_reference_stays_there) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.perturbations.clear();
  s.duration = 1.0;
  const wvs::LawRun run = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased);
  BOOST_TEST(run.completed);
  // Only rounding moves it: 1e-12 m is 10^4 times the rounding of a 1 m translation.
  BOOST_TEST(run.peak_position_deviation < 1e-12);
  BOOST_TEST(run.max_step_change < 1e-12);
  BOOST_TEST(*run.settling_time == 0.0);
}

// The continuity claim of the paper on a short version of paper-constant-L (P8 leaves at 2.5 s
// and comes back at 3.7 s): the weighted law's largest step change shrinks about 10 times with dt,
// the unweighted law's stays the jump at the visibility events. Every law built in is checked.
BOOST_AUTO_TEST_CASE(the_weighted_law_step_change_shrinks_with_dt_while_the_unweighted_law_jumps) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 4.5;
  wvs::Scenario fine = s;
  fine.dt = s.dt / 10.0;
  for (auto kind : s.laws) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      const wvs::LawRun coarse_run = wvs::simulate_law(s, kind);
      const wvs::LawRun fine_run = wvs::simulate_law(fine, kind);
      BOOST_TEST_REQUIRE(coarse_run.completed, coarse_run.stop_reason);
      BOOST_TEST_REQUIRE(fine_run.completed, fine_run.stop_reason);
      BOOST_TEST_REQUIRE(!coarse_run.events.empty(), "no point left the image: the test shows nothing");
      const wvs::ContinuityMeasure c = wvs::continuity(coarse_run, fine_run);
      BOOST_TEST_MESSAGE(wvs::law_name(kind) << ": " << c.max_step_change << " at dt, " << c.max_step_change_at_dt_over_10
                                            << " at dt/10, ratio " << c.ratio);
      if (wvs::is_weighted(kind)) {
        BOOST_TEST(c.ratio > 5.0, "ratio " << c.ratio << " = " << c.max_step_change << " / " << c.max_step_change_at_dt_over_10);
      } else {
        // A jump does not depend on dt: the ratio stays near 1 (it moves by the O(dt) part).
        BOOST_TEST(c.ratio < 2.0, "ratio " << c.ratio << " = " << c.max_step_change << " / " << c.max_step_change_at_dt_over_10);
        BOOST_TEST(c.ratio > 0.5);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(the_invariant_pair_shows_the_same_on_a_short_zoom_scenario) {
  wvs::Scenario s = shipped("paper-zoom");
  s.duration = 5.0;
  wvs::Scenario fine = s;
  fine.dt = s.dt / 10.0;
  for (auto kind : {wvs::LawKind::kInvariant, wvs::LawKind::kWeightedInvariant}) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      const wvs::LawRun coarse_run = wvs::simulate_law(s, kind);
      const wvs::LawRun fine_run = wvs::simulate_law(fine, kind);
      BOOST_TEST_REQUIRE(coarse_run.completed, coarse_run.stop_reason);
      BOOST_TEST_REQUIRE(fine_run.completed, fine_run.stop_reason);
      BOOST_TEST_REQUIRE(!coarse_run.events.empty());
      const double ratio = wvs::continuity(coarse_run, fine_run).ratio;
      if (wvs::is_weighted(kind)) BOOST_TEST(ratio > 5.0);
      else BOOST_TEST(ratio < 2.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_continuous_invariant_law_stays_continuous_on_the_zoom_only_with_its_subsets_damped) {
  // The whole shipped paper-zoom (10 s). Mansard's inverse sums the pseudo-inverses of every subset
  // of the points in transition; on this run a subset passes near a singular configuration and,
  // undamped or at the selective damping's old default 1e-3, the twist jumps there (ratio 2.77
  // and 2.56 measured, peak deviation 146 and 108 mm). At the default (law_options.hpp): 10.39, 33 mm.
  const wvs::Scenario base = shipped("paper-zoom");
  struct Case {
    double damping;
    bool continuous;
  };
  for (const Case c : {Case{wvs::LawOptions{}.inverse_damping, true}, Case{1e-3, false}, Case{0.0, false}}) {
    BOOST_TEST_CONTEXT("inverse_damping " << c.damping) {
      wvs::Scenario s = base;
      s.inverse_damping = c.damping;
      wvs::Scenario fine = s;
      fine.dt = s.dt / 10.0;
      const wvs::LawRun coarse_run = wvs::simulate_law(s, wvs::LawKind::kContinuousWeightedInvariant);
      const wvs::LawRun fine_run = wvs::simulate_law(fine, wvs::LawKind::kContinuousWeightedInvariant);
      BOOST_TEST_REQUIRE(coarse_run.completed, coarse_run.stop_reason);
      BOOST_TEST_REQUIRE(fine_run.completed, fine_run.stop_reason);
      BOOST_TEST_REQUIRE(!coarse_run.events.empty(), "no point left the image: the test shows nothing");
      const wvs::ContinuityMeasure m = wvs::continuity(coarse_run, fine_run);
      BOOST_TEST_MESSAGE("inverse_damping " << c.damping << ": ratio " << m.ratio << ", peak deviation "
                                            << coarse_run.peak_position_deviation << " m");
      if (c.continuous) {
        BOOST_TEST(m.ratio > 8.0, "ratio " << m.ratio);
        BOOST_TEST(coarse_run.peak_position_deviation < 0.05);
      } else {
        BOOST_TEST(m.ratio < 5.0, "ratio " << m.ratio);
        BOOST_TEST(coarse_run.peak_position_deviation > 0.08);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(a_run_that_loses_all_points_stops_cleanly_and_keeps_the_csv_written_so_far) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 3.0;
  wvs::Perturbation push;
  push.start = 0.5;
  push.duration = 10.0;
  push.profile = wvs::PerturbationProfile::kConstant;
  push.twist << 0.0, 0.0, 0.0, 0.0, 1.5, 0.0;  // turns the camera away at 1.5 rad/s
  s.perturbations = {push};
  const fs::path csv = temp_file("lost.csv");
  wvs::SimulationOptions options;
  options.csv_file = csv;
  for (auto kind : {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased}) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      const wvs::LawRun run = wvs::simulate_law(s, kind, options);
      BOOST_TEST(!run.completed);
      BOOST_TEST(run.stop_time > push.start);
      BOOST_TEST(run.stop_time < s.duration);
      BOOST_TEST_MESSAGE(run.stop_reason);
      BOOST_TEST(run.stop_reason.find("at t = ") != std::string::npos, run.stop_reason);
      BOOST_TEST(run.stop_reason.find("points") != std::string::npos, run.stop_reason);
      // Header plus one row per step computed; the last row is the step before the failure.
      BOOST_TEST(count_lines(csv) == run.steps + 1);
      const double t_last = std::stod(last_line(csv).substr(0, last_line(csv).find(',')));
      BOOST_TEST(t_last == run.stop_time - s.dt, boost::test_tools::tolerance(1e-9));  // printed with 10 digits
    }
  }
  fs::remove_all(csv.parent_path());
}

BOOST_AUTO_TEST_CASE(a_run_with_image_noise_is_reproducible_with_its_seed) {
  wvs::Scenario s = shipped("paper-updated-L");
  s.duration = 1.5;
  s.noise.sigma = 0.5;
  s.noise.seed = 7;
  wvs::SimulationOptions options;
  options.record_trajectory = true;
  const wvs::LawRun a = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased, options);
  const wvs::LawRun b = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased, options);
  s.noise.seed = 8;
  const wvs::LawRun c = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased, options);
  BOOST_TEST_REQUIRE(a.trajectory.size() == b.trajectory.size());
  BOOST_TEST_REQUIRE(a.trajectory.size() == c.trajectory.size());
  double same = 0.0, different = 0.0;
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
    same = std::max(same, (a.trajectory[k].v_c - b.trajectory[k].v_c).cwiseAbs().maxCoeff());
    different = std::max(different, (a.trajectory[k].v_c - c.trajectory[k].v_c).cwiseAbs().maxCoeff());
  }
  BOOST_TEST(same == 0.0);  // bit for bit
  BOOST_TEST(different > 0.0);
}

BOOST_AUTO_TEST_CASE(the_observer_sees_every_step_and_points_out_of_view_carry_no_pixels) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 3.0;  // P8 leaves at about 2.5 s
  int steps = 0;
  int unmeasured_steps = 0;
  double previous_t = -1.0;
  wvs::SimulationOptions options;
  options.observer = [&](const wvs::StepView& step) {
    const double expected_t = previous_t < 0.0 ? 0.0 : previous_t + s.dt;
    BOOST_TEST(step.t == expected_t, boost::test_tools::tolerance(1e-9));  // k dt against a running sum
    previous_t = step.t;
    ++steps;
    for (int i = 0; i < step.law.size(); ++i) {
      const bool seen = step.camera.sees(step.c_points.col(i));
      BOOST_TEST(static_cast<bool>(step.measurement.measured(i)) == seen);
      if (!seen) {
        ++unmeasured_steps;
        BOOST_TEST(std::isnan(step.measurement.pixels(0, i)));
        BOOST_TEST(step.output.weights(i) == 0.0);
      } else {
        // The scenario's depth source is the reference: the law is given Z* > 0 where measured.
        BOOST_TEST(step.measurement.depths(i) > 0.0);
      }
    }
    BOOST_TEST(std::holds_alternative<wvs::ImageBasedLaw::Workspace>(step.workspace));
  };
  const wvs::LawRun run = wvs::simulate_law(s, wvs::LawKind::kImageBased, options);
  BOOST_TEST(steps == run.steps);
  BOOST_TEST(unmeasured_steps > 0, "no point left the view: the test shows nothing");
}

BOOST_AUTO_TEST_CASE(a_depth_estimator_hook_returning_the_reference_depths_reproduces_the_reference_source) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 3.0;
  s.interaction = wvs::InteractionEstimate::kCurrent;  // so that the depths are read
  const wvs::LawRun reference_run = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased);

  const wvs::ReferenceFeatures reference = wvs::reference_features(s);
  int calls = 0;
  double largest_motion = 0.0;
  wvs::SimulationOptions options;
  options.depth_estimator = [&](const wvs::Scenario&, wvs::LawKind) -> wvs::DepthEstimator {
    return [&](const wvs::DepthEstimatorInput& in, Eigen::Ref<Eigen::VectorXd> depths) {
      if (in.step == 0) BOOST_TEST(in.cpMc.t.norm() == 0.0);
      largest_motion = std::max(largest_motion, in.cpMc.t.norm() + Eigen::AngleAxisd(in.cpMc.R).angle());
      ++calls;
      depths = reference.depths;
    };
  };
  s.depth = wvs::DepthSource::kEstimator;
  const wvs::LawRun hooked = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased, options);
  BOOST_TEST(calls == hooked.steps);
  BOOST_TEST(largest_motion > 0.0);  // the perturbation moves the camera between steps
  BOOST_TEST(hooked.max_step_change == reference_run.max_step_change);
  BOOST_TEST(hooked.peak_position_deviation == reference_run.peak_position_deviation);

  BOOST_CHECK_THROW(wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased), wvs::InvalidInput);  // no estimator
}

BOOST_AUTO_TEST_CASE(an_experiment_writes_one_csv_per_law_and_measures_both_periods) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 1.0;
  s.laws = {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased};
  wvs::ExperimentOptions options;
  options.out_dir = temp_file("experiment");
  const wvs::Experiment e = wvs::run_experiment(s, options);
  BOOST_TEST(e.runs.size() == s.laws.size());
  BOOST_TEST(e.fine_runs.size() == s.laws.size());
  for (std::size_t k = 0; k < e.runs.size(); ++k) {
    BOOST_TEST(fs::exists(e.csv_files[k]));
    BOOST_TEST(count_lines(e.csv_files[k]) == e.runs[k].steps + 1);
    BOOST_TEST(e.fine_runs[k].steps == 10 * (e.runs[k].steps - 1) + 1);
  }
  fs::remove_all(options.out_dir.parent_path());
}

BOOST_AUTO_TEST_CASE(an_experiment_records_the_trajectories_at_dt_only_when_asked) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 0.5;
  s.laws = {wvs::LawKind::kWeightedImageBased};
  wvs::ExperimentOptions options;
  const wvs::Experiment plain = wvs::run_experiment(s, options);
  BOOST_TEST(plain.runs[0].trajectory.empty());
  options.record_trajectory = true;
  const wvs::Experiment recorded = wvs::run_experiment(s, options);
  BOOST_TEST(recorded.runs[0].trajectory.size() == static_cast<std::size_t>(recorded.runs[0].steps));
  BOOST_TEST(recorded.fine_runs[0].trajectory.empty());  // the dt / 10 runs keep their scalars only
  BOOST_TEST(recorded.runs[0].max_step_change == plain.runs[0].max_step_change);  // recording changes nothing
}

BOOST_AUTO_TEST_CASE(a_world_frame_perturbation_is_applied_in_the_camera_axes_of_each_step) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 3.0;
  wvs::Perturbation push = s.perturbations.at(0);
  push.frame = wvs::TwistFrame::kWorld;
  push.twist << 0.02, -0.01, 0.0, 0.0, 0.3, 0.1;
  s.perturbations = {push};
  int checked = 0;
  double largest_rotation = 0.0;
  wvs::SimulationOptions options;
  options.observer = [&](const wvs::StepView& step) {
    const double k = push.mean_factor(step.t, step.t + s.dt);
    // v_c = cRo v_o and w_c = cRo w_o: the same velocity, its components in the camera axes.
    {
      wvs::Vector6d expected;
      expected << k * (step.cMo.R * push.twist.head<3>()), k * (step.cMo.R * push.twist.tail<3>());
      const double error = (step.v_perturbation - expected).cwiseAbs().maxCoeff();
      BOOST_TEST(error < 1e-15, "at t = " << step.t << ": " << step.v_perturbation.transpose() << " against "
                                            << expected.transpose());  // the same products, rounding only
    }
    largest_rotation = std::max(largest_rotation, Eigen::AngleAxisd(step.cMo.R).angle());
    ++checked;
  };
  const wvs::LawRun run = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased, options);
  BOOST_TEST(checked == run.steps);
  BOOST_TEST(largest_rotation > 0.05, "the camera hardly turned: world and camera axes stayed the same");
}

BOOST_AUTO_TEST_CASE(a_run_of_too_many_steps_is_refused_before_it_starts) {
  wvs::Scenario s = offset_start();
  s.duration = 1.0;
  s.dt = 1e-9;  // 10^9 + 1 steps: hours of work, refused at once
  try {
    wvs::simulate_law(s, wvs::LawKind::kImageBased);
    BOOST_ERROR("a run of 10^9 steps was accepted");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "dt", e.what());
  }
  // A huge duration would overflow a long step counter; it is refused the same way.
  s.dt = 0.01;
  s.duration = 1e300;
  BOOST_CHECK_THROW(wvs::simulate_law(s, wvs::LawKind::kImageBased), wvs::InvalidInput);

  // The dt / 10 runs of an experiment are checked before the first law writes anything:
  // 101 steps at dt = 0.01 pass a bound of 200, the 1001 steps at dt / 10 do not.
  s.duration = 1.0;
  wvs::ExperimentOptions options;
  options.out_dir = temp_file("too-many-steps");
  fs::remove_all(options.out_dir);
  options.max_steps = 200;
  BOOST_CHECK_THROW(wvs::run_experiment(s, options), wvs::InvalidInput);
  BOOST_TEST(!fs::exists(options.out_dir / "ibvs.csv"));
  // Negative control: the same experiment without the fine runs goes through.
  options.continuity = false;
  const wvs::Experiment e = wvs::run_experiment(s, options);
  BOOST_TEST(e.runs.front().steps == 101);
  BOOST_TEST(count_lines(options.out_dir / "ibvs.csv") == 102);  // header and 101 rows
}

BOOST_AUTO_TEST_CASE(a_csv_that_cannot_be_written_is_an_error_not_a_silent_loss) {
  if (!fs::exists("/dev/full")) return;  // Linux: every write to /dev/full fails with ENOSPC
  wvs::Scenario s = offset_start();
  s.duration = 1.0;
  wvs::SimulationOptions options;
  options.csv_file = "/dev/full";
  try {
    wvs::simulate_law(s, wvs::LawKind::kImageBased, options);
    BOOST_ERROR("writing the CSV to /dev/full was reported as a success");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "/dev/full", e.what());
  }
}

// Each control option of wvs/control.hpp keeps the weighted laws continuous (the paper's claim
// with the options of ViSP's vpServo): on the same short paper-constant-L, the largest step change
// shrinks about 10 times from dt to dt / 10 with the option on, while the option visibly acts.
BOOST_AUTO_TEST_CASE(the_weighted_laws_stay_continuous_with_every_control_option) {
  wvs::Scenario base = shipped("paper-constant-L");
  base.duration = 4.5;
  base.laws = {wvs::LawKind::kWeightedImageBased, wvs::LawKind::kWeightedInvariant};
  const char* names[] = {"adaptive gain", "smooth start", "saturation", "dof mask"};
  for (int option = 0; option < 4; ++option) {
    wvs::Scenario s = base;
    if (option == 0) s.control.adaptive_gain = wvs::AdaptiveGain{1.0, 0.4, 30.0};
    if (option == 1) s.control.smooth_start = wvs::SmoothStart{4.0};
    if (option == 2) s.control.max_velocity = (wvs::Vector6d() << 0.004, 0.004, 0.004, 0.01, 0.01, 0.01).finished();
    if (option == 3) s.control.controlled_dof << true, true, false, true, true, true;
    wvs::Scenario fine = s;
    fine.dt = s.dt / 10.0;
    for (auto kind : s.laws) {
      BOOST_TEST_CONTEXT(names[option] << ", " << wvs::law_name(kind)) {
        // What shows the option acting: the gain used, the saturation scale, |vz|, the first twist.
        double lowest_gain = 1e9, highest_gain = 0.0, smallest_scale = 1.0, largest_vz = 0.0, first_twist = -1.0;
        wvs::SimulationOptions options;
        options.observer = [&](const wvs::StepView& view) {
          lowest_gain = std::min(lowest_gain, view.output.diagnostics.gain);
          highest_gain = std::max(highest_gain, view.output.diagnostics.gain);
          smallest_scale = std::min(smallest_scale, view.output.diagnostics.saturation_scale);
          largest_vz = std::max(largest_vz, std::fabs(view.output.v_c(2)));
          if (first_twist < 0.0) first_twist = view.output.v_c.norm();
        };
        const wvs::LawRun coarse_run = wvs::simulate_law(s, kind, options);
        const wvs::LawRun fine_run = wvs::simulate_law(fine, kind);
        BOOST_TEST_REQUIRE(coarse_run.completed, coarse_run.stop_reason);
        BOOST_TEST_REQUIRE(fine_run.completed, fine_run.stop_reason);
        BOOST_TEST_REQUIRE(!coarse_run.events.empty(), "no point left the image: the test shows nothing");
        const wvs::ContinuityMeasure c = wvs::continuity(coarse_run, fine_run);
        BOOST_TEST_MESSAGE(names[option] << ", " << wvs::law_name(kind) << ": ratio " << c.ratio);
        BOOST_TEST(c.ratio > 5.0, "ratio " << c.ratio << " = " << c.max_step_change << " / " << c.max_step_change_at_dt_over_10);
        if (option == 0) BOOST_TEST(highest_gain - lowest_gain > 0.1);
        if (option == 1) BOOST_TEST(first_twist == 0.0);
        if (option == 2) BOOST_TEST(smallest_scale < 0.9);
        if (option == 3) BOOST_TEST(largest_vz == 0.0);
      }
    }
  }
}

// ---- The robot section (robot.hpp) in the closed loop ----

namespace {

// The CSV of one run, as text.
std::string run_csv(const wvs::Scenario& s, wvs::LawKind kind, const std::string& name) {
  wvs::SimulationOptions options;
  options.csv_file = temp_file(name);
  wvs::simulate_law(s, kind, options);
  std::ifstream in(options.csv_file);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The first `columns` comma-separated fields of every line.
std::string leading_columns(const std::string& csv, int columns) {
  std::string out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    std::size_t at = 0;
    for (int c = 0; c < columns && at != std::string::npos; ++c) at = line.find(',', at + 1);
    out += line.substr(0, at) + '\n';
  }
  return out;
}

}  // namespace

// A robot of defaults (an image per control step, no latency, no lag, no limits, no noise, no
// loss) is the ideal loop bit for bit: the same CSV columns, byte for byte, for every law.
BOOST_AUTO_TEST_CASE(an_ideal_robot_reproduces_the_ideal_loop_bit_for_bit) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 4.5;  // P8 leaves and comes back
  wvs::Scenario with_robot = s;
  with_robot.robot = wvs::RobotModel{};
  for (auto kind : s.laws) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      const std::string ideal = run_csv(s, kind, "ideal.csv");
      const std::string robot = run_csv(with_robot, kind, "robot.csv");
      const int columns = 22 + 3 * static_cast<int>(s.object_points.cols());
      BOOST_TEST(ideal.size() > 1000u);
      BOOST_TEST(ideal == leading_columns(robot, columns));
      // The robot's own columns follow, and its applied twist is the commanded one.
      BOOST_TEST(robot.find("vx_applied") != std::string::npos);
      BOOST_TEST(ideal.find("vx_applied") == std::string::npos);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_lagging_limited_robot_applies_twists_within_its_limits) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 4.5;
  wvs::RobotModel robot;
  robot.camera_period = 0.04;
  robot.latency_frames = 1;
  robot.time_constant = wvs::Vector6d::Constant(0.05);
  robot.max_velocity << 0.05, 0.05, 0.05, 0.06, 0.06, 0.06;
  robot.max_acceleration = wvs::Vector6d::Constant(0.5);
  s.robot = robot;
  for (auto kind : {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased}) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      wvs::Vector6d previous = wvs::Vector6d::Zero();
      bool command_beyond_limits = false;
      int steps = 0;
      wvs::SimulationOptions options;
      options.observer = [&](const wvs::StepView& view) {
        ++steps;
        for (int j = 0; j < 6; ++j) {
          BOOST_TEST(std::abs(view.v_applied(j)) <= robot.max_velocity(j));
          // 1e-15 relative: the clamp bound is rounded once.
          BOOST_TEST(std::abs(view.v_applied(j) - previous(j)) <= robot.max_acceleration(j) * s.dt * (1.0 + 1e-15) + 1e-17);
          command_beyond_limits = command_beyond_limits || std::abs(view.output.v_c(j)) > robot.max_velocity(j);
        }
        previous = view.v_applied;
      };
      const wvs::LawRun run = wvs::simulate_law(s, kind, options);
      BOOST_TEST(steps > 400);
      // Negative control: the law asks for more than the robot can do, so the limits are exercised.
      BOOST_TEST(command_beyond_limits);
      BOOST_TEST(run.completed, run.stop_reason);
    }
  }
}

// A point the tracker lost is handed to the law as not measured, and the law's velocity does not
// depend on whatever its pixels and depth hold: the same twist with garbage in them.
BOOST_AUTO_TEST_CASE(a_dropped_point_is_never_read_that_frame) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 2.0;
  s.perturbations.clear();
  s.cMo_initial = wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.01, -0.01, 1.02), Eigen::Vector3d(0.02, 0.0, 0.01));
  wvs::RobotModel robot;
  robot.dropout_probability = 0.15;
  robot.seed = 9;
  s.robot = robot;
  for (auto kind : {wvs::LawKind::kImageBased, wvs::LawKind::kWeightedImageBased}) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      int dropped = 0;
      wvs::SimulationOptions options;
      options.observer = [&](const wvs::StepView& view) {
        const int n = static_cast<int>(view.measurement.measured.size());
        wvs::FeatureMeasurement garbage = view.measurement;
        for (int i = 0; i < n; ++i) {
          const bool visible = view.camera.sees(view.c_points.col(i));
          if (visible && !view.measurement.measured(i)) {
            ++dropped;
            BOOST_TEST(view.output.weights(i) == 0.0);
            garbage.pixels.col(i) << 1e6, -1e6;  // finite nonsense, would change v if read
            garbage.depths(i) = 1e-3;
          }
        }
        BOOST_TEST(view.output.diagnostics.measured_points == view.measurement.measured.count());
        auto ws = view.law.make_workspace();
        const wvs::Vector6d v = view.law.compute(view.camera, garbage, ws).v_c;
        BOOST_TEST((v.array() == view.output.v_c.array()).all());
      };
      const wvs::LawRun run = wvs::simulate_law(s, kind, options);
      BOOST_TEST_REQUIRE(run.completed, run.stop_reason);
      // 201 images of 8 points at p = 0.15: about 240 lost; more than 100 shows the test saw them.
      BOOST_TEST(dropped > 100);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_robot_scenario_is_refused_with_noise_or_a_depth_estimator) {
  wvs::Scenario s = shipped("paper-constant-L");
  s.robot = wvs::RobotModel{};
  s.noise.sigma = 0.5;
  BOOST_CHECK_THROW(s.validate(), wvs::InvalidInput);
  s.noise.sigma = 0.0;
  s.depth = wvs::DepthSource::kModelBased;
  BOOST_CHECK_THROW(s.validate(), wvs::InvalidInput);
  s.depth = wvs::DepthSource::kReference;
  BOOST_CHECK_NO_THROW(s.validate());
}

BOOST_AUTO_TEST_CASE(a_graceful_law_servos_longer_than_the_paper_law_and_both_say_why_they_stopped) {
  // The camera turned away: the paper's law stops below three weighted points, the graceful law
  // only when no point carries weight, later.
  wvs::Scenario s = shipped("paper-constant-L");
  s.duration = 3.0;
  wvs::Perturbation push;
  push.start = 0.5;
  push.duration = 10.0;
  push.profile = wvs::PerturbationProfile::kConstant;
  push.twist << 0.0, 0.0, 0.0, 0.0, 1.5, 0.0;
  s.perturbations = {push};
  const wvs::LawRun paper = wvs::simulate_law(s, wvs::LawKind::kWeightedImageBased);
  const wvs::LawRun graceful = wvs::simulate_law(s, wvs::LawKind::kGracefulWeightedImageBased);
  BOOST_TEST(!paper.completed);
  BOOST_TEST(!graceful.completed);
  BOOST_TEST(static_cast<int>(paper.stop_cause) == static_cast<int>(wvs::StopCause::kTooFewPoints));
  BOOST_TEST(static_cast<int>(graceful.stop_cause) == static_cast<int>(wvs::StopCause::kAllPointsLost));
  BOOST_TEST(graceful.stop_time > paper.stop_time);
}

BOOST_AUTO_TEST_CASE(every_law_name_reads_back_and_only_the_new_variants_degrade) {
  for (const wvs::LawKind kind : wvs::kAllLawVariants) {
    BOOST_TEST_CONTEXT(wvs::law_name(kind)) {
      const auto parsed = wvs::parse_law_name(wvs::law_name(kind));
      BOOST_REQUIRE(parsed.has_value());
      BOOST_TEST(static_cast<int>(*parsed) == static_cast<int>(kind));
      const bool paper = std::find(std::begin(wvs::kAllLaws), std::end(wvs::kAllLaws), kind) != std::end(wvs::kAllLaws);
      BOOST_TEST(wvs::degrades_gracefully(kind) == !paper);
    }
  }
  BOOST_TEST(!wvs::parse_law_name("weighted-ibvs-sometimes").has_value());
}

BOOST_AUTO_TEST_SUITE_END()  // simulator_test
