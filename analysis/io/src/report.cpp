#include "wvs/io/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "report_stages.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"
#include "wvs/io/vision_writers.hpp"

namespace wvs {
namespace {

namespace fs = std::filesystem;

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::string fixed(double x, int digits = 3) {
  if (!std::isfinite(x)) return "n/a";
  const double a = std::abs(x);
  if (a != 0.0 && (a < 1e-3 || a >= 1e5)) return detail::format_number(x, 2, detail::NumberStyle::kScientific);
  return detail::format_number(x, digits, detail::NumberStyle::kFixed);
}

const char* interaction_text(InteractionEstimate e) {
  switch (e) {
    case InteractionEstimate::kCurrent: return "current, updated each iteration (Section VI-A-2)";
    case InteractionEstimate::kDesired: return "constant, desired L(s*, Z*) computed off-line (Section VI-A-1)";
    case InteractionEstimate::kMean: return "mean of current and desired";
    case InteractionEstimate::kUserDefined: return "user-defined, constant";
  }
  return "?";
}
const char* depth_text(DepthSource d) {
  switch (d) {
    case DepthSource::kTrue: return "true depth (3D model)";
    case DepthSource::kReference: return "constant Z* at the reference";
    case DepthSource::kEstimator: return "estimator";
    case DepthSource::kModelBased: return "estimated from the 3D model (pose by Ceres)";
    case DepthSource::kModelFree: return "estimated from the motion (inverse depths over a window)";
  }
  return "?";
}

std::string vector_text(const Vector6d& v) {
  std::ostringstream os;
  for (int i = 0; i < 6; ++i) os << (i ? ", " : "") << (std::isfinite(v(i)) ? fixed(v(i), 4) : std::string("none"));
  return os.str();
}

// The control options of control.hpp and the robot of robot.hpp, as (setting, value) rows of the
// report and fields of metrics.json: what a run was made with must be in what it wrote.
std::vector<std::pair<std::string, std::string>> control_rows(const ControlOptions& c) {
  std::vector<std::pair<std::string, std::string>> rows;
  if (c.adaptive_gain)
    rows.emplace_back("adaptive gain", "lambda(0) = " + fixed(c.adaptive_gain->at_zero, 4) + ", lambda(inf) = " +
                                           fixed(c.adaptive_gain->at_infinity, 4) + ", lambda'(0) = " +
                                           fixed(c.adaptive_gain->slope_at_zero, 4) + " (vpAdaptiveGain)");
  if (c.smooth_start) rows.emplace_back("smooth start", "mu = " + fixed(c.smooth_start->mu, 4) + " 1/s");
  if (c.max_velocity) rows.emplace_back("velocity saturation (vx..wz)", vector_text(*c.max_velocity));
  if (!c.controlled_dof.all()) {
    static const char* const names[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};
    std::string dof;
    for (int i = 0; i < 6; ++i)
      if (c.controlled_dof(i)) dof += (dof.empty() ? "" : ", ") + std::string(names[i]);
    rows.emplace_back("controlled dof", dof.empty() ? "none" : dof);
  }
  return rows;
}

std::vector<std::pair<std::string, std::string>> robot_rows(const RobotModel& r, double dt) {
  std::vector<std::pair<std::string, std::string>> rows;
  rows.emplace_back("robot: camera period", fixed(static_cast<double>(r.frame_steps(dt)) * dt, 4) + " s (" +
                                                std::to_string(r.frame_steps(dt)) + " control steps)");
  rows.emplace_back("robot: latency", std::to_string(r.latency_frames) + " frames");
  if (!r.time_constant.isZero()) rows.emplace_back("robot: lag time constants (vx..wz)", vector_text(r.time_constant) + " s");
  if ((r.max_velocity.array().isFinite()).any())
    rows.emplace_back("robot: velocity limits (vx..wz)", vector_text(r.max_velocity));
  if ((r.max_acceleration.array().isFinite()).any())
    rows.emplace_back("robot: acceleration limits (vx..wz)", vector_text(r.max_acceleration));
  if (r.pixel_noise > 0.0) rows.emplace_back("robot: pixel noise", fixed(r.pixel_noise, 4) + " pixel (sigma)");
  if (r.round_pixels) rows.emplace_back("robot: pixels", "rounded to whole pixels");
  if (r.dropout_probability > 0.0) rows.emplace_back("robot: tracker dropouts", fixed(r.dropout_probability, 4) + " per point and frame");
  if (r.pixel_noise > 0.0 || r.dropout_probability > 0.0) rows.emplace_back("robot: seed", std::to_string(r.seed));
  return rows;
}

std::string quoted(const fs::path& p) { return gnuplot_quote(p.string()); }
std::string quoted(const std::string& text) { return gnuplot_quote(text); }

int law_index(const Experiment& e, LawKind kind) {
  for (std::size_t k = 0; k < e.runs.size(); ++k)
    if (e.runs[k].kind == kind) return static_cast<int>(k);
  return -1;
}

// Vertical dashed lines at the visibility events, labelled with the point number.
void mark_events(std::ostream& gp, const LawRun& run, bool labels) {
  int tag = 1;
  for (const VisibilityEvent& event : run.events) {
    gp << "set arrow " << tag << " from " << event.t << ", graph 0 to " << event.t
       << ", graph 1 nohead dashtype 2 linewidth 1 linecolor rgb '" << (event.entered ? "#2ca02c" : "#d62728")
       << "'\n";
    if (labels)
      gp << "set label " << tag << " '" << (event.entered ? "P" : "P") << event.point + 1
         << (event.entered ? " in" : " out") << "' at " << event.t << ", graph 0.97 right rotate by 90 offset -1.4,0 font ',9' textcolor rgb '"
         << (event.entered ? "#2ca02c" : "#d62728") << "'\n";
    ++tag;
    if (tag > 60) break;  // a noisy run may flicker; the first events are the ones that matter
  }
}

void unmark(std::ostream& gp) { gp << "unset arrow\nunset label\n"; }

// The common set-up of the figures; `png_terminal()` is pngcairo when gnuplot has it.
std::string terminal(int width, int height) {
  return "set terminal " + png_terminal() + " size " + std::to_string(width) + "," + std::to_string(height) +
         (png_terminal() == "pngcairo" ? " enhanced font 'Sans,11' linewidth 1.5" : " enhanced") + "\n";
}

// The two panels of the velocity and pose figures share one time axis; with margins left to
// gnuplot each panel sizes its own to its tick labels and key, so the same t falls at different x
// in the two panels and the event lines do not line up. Fixed margins, as fractions of the
// figure's width, put the plot areas at the same place: 0.10 leaves room for the y label and ticks,
// 0.80 for the key outside at the right.
constexpr double kPanelLeftMargin = 0.10;
constexpr double kPanelRightMargin = 0.80;

void fix_panel_margins(std::ostream& gp) {
  gp << "set lmargin at screen " << kPanelLeftMargin << "\nset rmargin at screen " << kPanelRightMargin << "\n";
}
void unfix_panel_margins(std::ostream& gp) { gp << "unset lmargin\nunset rmargin\n"; }

void plot_velocity(std::ostream& gp, const fs::path& csv, const fs::path& png, const std::string& title, const LawRun& run) {
  gp << "set output " << quoted(png) << "\n";
  gp << "set multiplot layout 2,1 title " << quoted(title + ": camera velocity (dashed: a point leaves (red) or enters (green))") << "\n";
  gp << "set grid\nset key outside right\nset xlabel 'time (s)'\n";
  fix_panel_margins(gp);
  mark_events(gp, run, true);
  gp << "set ylabel 'translation (m/s)'\n";
  gp << "plot " << quoted(csv) << " using 1:2 with lines title 'v_x', '' using 1:3 with lines title 'v_y', '' using 1:4 with lines title 'v_z'\n";
  gp << "set ylabel 'rotation (rad/s)'\n";
  gp << "plot " << quoted(csv) << " using 1:5 with lines title '{/Symbol w}_x', '' using 1:6 with lines title '{/Symbol w}_y', '' using 1:7 with lines title '{/Symbol w}_z'\n";
  gp << "unset multiplot\n";
  unfix_panel_margins(gp);
  unmark(gp);
  gp << "set output\n";
}

void plot_pose(std::ostream& gp, const fs::path& csv, const fs::path& png, const std::string& title, const LawRun& run) {
  gp << "set output " << quoted(png) << "\n";
  gp << "set multiplot layout 2,1 title " << quoted(title + ": camera pose relative to the reference pose") << "\n";
  gp << "set grid\nset key outside right\nset xlabel 'time (s)'\n";
  fix_panel_margins(gp);
  mark_events(gp, run, true);
  gp << "set ylabel 'position (m)'\n";
  gp << "plot " << quoted(csv) << " using 1:14 with lines title 'x', '' using 1:15 with lines title 'y', '' using 1:16 with lines title 'z'\n";
  gp << "set ylabel 'orientation {/Symbol q}u (rad)'\n";
  gp << "plot " << quoted(csv) << " using 1:17 with lines title '{/Symbol q}u_x', '' using 1:18 with lines title '{/Symbol q}u_y', '' using 1:19 with lines title '{/Symbol q}u_z'\n";
  gp << "unset multiplot\n";
  unfix_panel_margins(gp);
  unmark(gp);
  gp << "set output\n";
}

void plot_weights(std::ostream& gp, const fs::path& csv, const fs::path& png, const std::string& title, const LawRun& run,
                  int n) {
  gp << "set output " << quoted(png) << "\n";
  gp << "set title " << quoted(title + (is_weighted(run.kind) ? ": weight {/Symbol g}_{uv} of each point" : ": weight of each point (1 visible, 0 not)")) << "\n";
  gp << "set grid\nset key outside right\nset xlabel 'time (s)'\nset ylabel 'weight (1)'\nset yrange [-0.05:1.05]\n";
  mark_events(gp, run, true);
  gp << "plot ";
  for (int i = 0; i < n; ++i)
    gp << (i ? ", " : "") << quoted(csv) << " using 1:" << 23 + i << " with lines title 'P" << i + 1 << "'";
  gp << "\n";
  unmark(gp);
  gp << "unset title\nset yrange [*:*]\nset output\n";
}

void plot_image(std::ostream& gp, const fs::path& csv, const fs::path& png, const std::string& title, const Camera& camera,
                const ReferenceFeatures& reference) {
  const int n = static_cast<int>(reference.pixels.cols());
  const ImageBounds& b = camera.bounds;
  const double mu = 0.12 * (b.u_max - b.u_min);
  const double mv = 0.12 * (b.v_max - b.v_min);
  gp << terminal(760, 720);
  gp << "set output " << quoted(png) << "\n";
  gp << "set title " << quoted(title + ": image trajectories (box: image border, x: reference)") << "\n";
  gp << "set size ratio -1\nset grid\nset key outside right\nset xlabel 'u (pixel)'\nset ylabel 'v (pixel)'\n";
  gp << "set xrange [" << b.u_min - mu << ":" << b.u_max + mu << "]\nset yrange [" << b.v_max + mv << ":" << b.v_min - mv
     << "]\n";
  gp << "set object 1 rectangle from " << b.u_min << "," << b.v_min << " to " << b.u_max << "," << b.v_max
     << " fillstyle empty border linecolor rgb 'black' linewidth 2\n";
  for (int i = 0; i < n; ++i)
    gp << "set label " << 100 + i << " 'P" << i + 1 << "*' at " << reference.pixels(0, i) << "," << reference.pixels(1, i)
       << " point pointtype 2 pointsize 2 linecolor " << i + 1 << " offset 0.8,0.8 font ',9'\n";
  gp << "plot ";
  for (int i = 0; i < n; ++i)
    gp << (i ? ", " : "") << quoted(csv) << " using " << 23 + n + 2 * i << ":" << 24 + n + 2 * i
       << " with lines linecolor " << i + 1 << " title 'P" << i + 1 << "'";
  gp << "\n";
  gp << "unset label\nunset object 1\nunset title\nset size noratio\nset xrange [*:*]\nset yrange [*:*]\nset output\n" << terminal(900, 620);
}

// The figures of the paper a law's plots correspond to, per scenario: the paper's experiments run
// the invariant laws (Section II-A: Fig. 2 unweighted, Fig. 4 weighted, zoom; Section VI-A-1:
// Fig. 6 / 7, L constant; Section VI-A-2: Fig. 8 / 9, L updated). Empty where the paper has none.
struct PaperFigures {
  const char* velocity = "";
  const char* pose = "";
  const char* weights = "";
  const char* image = "";
};

PaperFigures paper_figures(const std::string& scenario, LawKind kind) {
  if (!is_invariant(kind)) return {};
  const bool weighted = is_weighted(kind);
  if (scenario == "paper-zoom") return weighted ? PaperFigures{"Fig. 4a-b", "Fig. 4c-d"} : PaperFigures{"Fig. 2a-b", "Fig. 2c"};
  if (scenario == "paper-constant-L" || scenario == "paper-robot-constant-L")
    return weighted ? PaperFigures{"Fig. 7b-d", "", "Fig. 7f"} : PaperFigures{"Fig. 6b-d", "", "", "Fig. 6a"};
  if (scenario == "paper-updated-L") return weighted ? PaperFigures{"Fig. 9b-c", "", "Fig. 9d"} : PaperFigures{"Fig. 8b-c"};
  return {};
}

// "velocity" or "velocity (as Fig. 4a-b)".
std::string caption(const char* what, const char* figure) {
  return std::string(what) + (figure[0] != '\0' ? std::string(" (as ") + figure + ")" : std::string());
}

// Why the dt : dt/10 ratio says nothing about continuity in this scenario, or empty if it does:
// with a robot the dt/10 run keeps the robot's camera period, so the command changes once per
// image in both runs and the ratio is about 1 for every law (docs/simulate.md).
std::string ratio_withheld_reason(const Scenario& s) {
  if (!s.robot) return {};
  return "the robot's camera gives an image every " + fixed(static_cast<double>(s.robot->frame_steps(s.dt)) * s.dt, 4) +
         " s in the run at dt and in the run at dt/10 alike, so the command changes once per image in both and the "
         "ratio reads about 1 whatever the law";
}

std::string img(const fs::path& png, const std::string& alt) { return "![" + alt + "](" + png.filename().string() + ")"; }

}  // namespace

std::string velocity_plot_script(const fs::path& csv, const fs::path& png, const std::string& title, const LawRun& run) {
  std::ostringstream gp;
  plot_velocity(gp, csv, png, title, run);
  return gp.str();
}

std::string pose_plot_script(const fs::path& csv, const fs::path& png, const std::string& title, const LawRun& run) {
  std::ostringstream gp;
  plot_pose(gp, csv, png, title, run);
  return gp.str();
}

std::string weights_plot_script(const fs::path& csv, const fs::path& png, const std::string& title, const LawRun& run,
                                int points) {
  std::ostringstream gp;
  plot_weights(gp, csv, png, title, run, points);
  return gp.str();
}

nlohmann::json metrics_json(const Experiment& e) {
  nlohmann::json j;
  j["scenario"] = e.scenario.name;
  j["dt"] = e.scenario.dt;
  j["duration"] = e.scenario.duration;
  j["units"] = "SI: s, m, rad, m/s and rad/s; step changes are 2-norms of the 6-vector (v, w)";
  // The settings beyond the paper's: the control options and the robot (absent when not used).
  const Scenario& s = e.scenario;
  auto six = [](const Vector6d& v) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) a.push_back(number_or_null(v(i)));  // null: no bound
    return a;
  };
  nlohmann::json control = nlohmann::json::object();
  if (s.control.adaptive_gain)
    control["lambda"] = {{"at_zero", s.control.adaptive_gain->at_zero},
                         {"at_infinity", s.control.adaptive_gain->at_infinity},
                         {"slope_at_zero", s.control.adaptive_gain->slope_at_zero}};
  if (s.control.smooth_start) control["smooth_start"] = {{"mu", s.control.smooth_start->mu}};
  if (s.control.max_velocity) control["max_velocity"] = six(*s.control.max_velocity);
  if (!s.control.controlled_dof.all()) {
    nlohmann::json dof = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) dof.push_back(static_cast<bool>(s.control.controlled_dof(i)));
    control["controlled_dof"] = dof;
  }
  if (!control.empty()) j["control"] = control;
  if (s.robot) {
    const RobotModel& r = *s.robot;
    j["robot"] = {{"camera_period", static_cast<double>(r.frame_steps(s.dt)) * s.dt},
                  {"latency_frames", r.latency_frames},
                  {"time_constant", six(r.time_constant)},
                  {"max_velocity", six(r.max_velocity)},
                  {"max_acceleration", six(r.max_acceleration)},
                  {"pixel_noise", r.pixel_noise},
                  {"round_pixels", r.round_pixels},
                  {"dropout_probability", r.dropout_probability},
                  {"seed", r.seed}};
  }
  nlohmann::json laws = nlohmann::json::object();
  for (std::size_t k = 0; k < e.runs.size(); ++k) {
    const LawRun& run = e.runs[k];
    nlohmann::json m;
    m["completed"] = run.completed;
    m["stop_time"] = run.stop_time;
    if (!run.completed) m["stop_reason"] = run.stop_reason;
    m["max_step_change"] = run.max_step_change;
    m["max_step_change_time"] = run.max_step_change_time;
    if (k < e.fine_runs.size()) {
      const ContinuityMeasure c = continuity(run, e.fine_runs[k]);
      m["max_step_change_at_dt_over_10"] = c.max_step_change_at_dt_over_10;
      m["ratio"] = number_or_null(c.ratio);
      m["completed_at_dt_over_10"] = e.fine_runs[k].completed;
    }
    m["peak_position_deviation"] = run.peak_position_deviation;
    m["peak_orientation_deviation"] = run.peak_orientation_deviation;
    m["final_error"] = run.final_error;
    m["final_position_error"] = run.final_position_error;
    m["final_orientation_error"] = run.final_orientation_error;
    m["settling_time"] = run.settling_time ? nlohmann::json(*run.settling_time) : nlohmann::json(nullptr);
    m["fewest_measured_points"] = run.fewest_measured;
    m["fewest_weighted_points"] = run.fewest_weighted;
    m["smallest_singular_value"] = number_or_null(run.smallest_singular_value);
    nlohmann::json events = nlohmann::json::array();
    for (const VisibilityEvent& event : run.events)
      events.push_back({{"t", event.t}, {"point", event.point + 1}, {"event", event.entered ? "enters" : "leaves"},
                        {"jump", event.jump}});
    m["visibility_events"] = events;
    if (run.vision) m["vision"] = vision_json(*run.vision);  // docs/vision.md
    laws[std::string(law_name(run.kind))] = m;
  }
  j["laws"] = laws;
  return j;
}

// The stages of write_report, whose contracts are stated in report_stages.hpp.
namespace detail {

void write_metrics(const Experiment& e, const fs::path& file) {
  std::ofstream out(file);
  if (!out) throw InvalidInput(file.string(), "a writable file", "cannot open it");
  out << metrics_json(e).dump(2) << '\n';
  if (!out.flush()) throw InvalidInput(file.string(), "a file that can be written", "a failed write");
}

std::vector<LawPlots> law_plot_paths(const Experiment& e, const fs::path& out_dir) {
  std::vector<LawPlots> plots(e.runs.size());
  for (std::size_t k = 0; k < e.runs.size(); ++k) {
    if (e.runs[k].steps == 0) continue;
    const std::string name(law_name(e.runs[k].kind));
    plots[k] = {out_dir / (name + "-velocity.png"), out_dir / (name + "-pose.png"), out_dir / (name + "-weights.png"),
                out_dir / (name + "-image.png")};
  }
  return plots;
}

std::string law_plots_script(const Experiment& e, const std::vector<LawPlots>& plots) {
  const Scenario& s = e.scenario;
  const ReferenceFeatures reference = reference_features(s);
  const int n = static_cast<int>(s.object_points.cols());
  std::ostringstream script;
  script << terminal(900, 620) << "set datafile separator ','\nset datafile missing 'nan'\n";
  for (std::size_t k = 0; k < e.runs.size(); ++k) {
    const LawRun& run = e.runs[k];
    const fs::path& csv = e.csv_files[k];
    if (run.steps == 0) continue;
    const std::string title = s.name + ", " + std::string(law_name(run.kind));
    plot_velocity(script, csv, plots[k].velocity, title, run);
    plot_pose(script, csv, plots[k].pose, title, run);
    plot_weights(script, csv, plots[k].weights, title, run, n);
    plot_image(script, csv, plots[k].image, title, s.camera, reference);
  }
  return script.str();
}

std::vector<fs::path> draw_plots(const Experiment& e, const fs::path& out_dir, const std::vector<LawPlots>& plots) {
  std::vector<fs::path> files;
  for (const LawPlots& p : plots)
    if (!p.velocity.empty())
      for (const auto* png : {&p.velocity, &p.pose, &p.weights, &p.image}) files.push_back(*png);
  for (const fs::path& png : write_vision_plots(e, out_dir)) files.push_back(png);  // docs/vision.md
  const std::string errors = run_gnuplot({law_plots_script(e, plots)});
  for (const fs::path& png : files)
    if (!fs::exists(png) || fs::file_size(png) == 0)
      throw Error("plot: gnuplot wrote no " + png.string() + (errors.empty() ? std::string() : ": " + errors));
  return files;
}

void write_scenario_section(std::ostream& md, const Scenario& s) {
  md << "# wvs simulate: " << s.name << "\n\n";
  if (!s.description.empty()) md << s.description << "\n\n";
  md << "| setting | value |\n|---|---|\n";
  md << "| control period dt | " << s.dt << " s (continuity measure also at dt/10 = " << s.dt / 10.0 << " s) |\n";
  md << "| duration | " << s.duration << " s |\n";
  md << "| gain lambda | " << s.lambda << " 1/s |\n";
  md << "| interaction matrix | " << interaction_text(s.interaction) << " |\n";
  md << "| combination matrix C | "
     << (s.gain_matrix == GainMatrix::kRecomputed ? "(W L-hat)^+ recomputed each iteration" : "(W* L*)^+ fixed at the reference")
     << " |\n";
  md << "| depth in L-hat | " << depth_text(s.depth) << " |\n";
  md << "| weight shape | n = " << s.shape.n << ", m = " << s.shape.m << " |\n";
  md << "| object | " << s.object_points.cols() << " points |\n";
  md << "| image | " << s.camera.bounds.u_max - s.camera.bounds.u_min << " x " << s.camera.bounds.v_max - s.camera.bounds.v_min
     << " pixels, f* = " << s.camera.intrinsics.fx << " pixels |\n";
  if (s.zoom.final_focal_scale != 1.0)
    md << "| zoom | f from f* to " << s.zoom.final_focal_scale << " f* between t = " << s.zoom.start << " s and "
       << s.zoom.start + s.zoom.duration << " s |\n";
  for (std::size_t k = 0; k < s.perturbations.size(); ++k) {
    const Perturbation& p = s.perturbations[k];
    md << "| perturbation " << k + 1 << " | " << (p.profile == PerturbationProfile::kBump ? "bump" : "constant")
       << " twist (" << p.twist.transpose().format(Eigen::IOFormat(4, Eigen::DontAlignCols, ", ")) << ") m/s, rad/s in the "
       << (p.frame == TwistFrame::kCamera ? "camera" : "world") << " frame, t = " << p.start << " to "
       << p.start + p.duration << " s |\n";
  }
  if (s.noise.sigma > 0.0) md << "| image noise | " << s.noise.sigma << " pixel, seed " << s.noise.seed << " |\n";
  for (const auto& [name, value] : control_rows(s.control)) md << "| " << name << " | " << value << " |\n";
  if (s.robot)
    for (const auto& [name, value] : robot_rows(*s.robot, s.dt)) md << "| " << name << " | " << value << " |\n";
  md << "\n";
}

void write_measures_section(std::ostream& md, const Experiment& e) {
  const std::string withheld = ratio_withheld_reason(e.scenario);
  md << "## Measures\n\n| measure |";
  for (const LawRun& run : e.runs) md << " " << law_name(run.kind) << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < e.runs.size(); ++k) md << "---|";
  md << "\n";
  auto row = [&](const std::string& label, auto value) {
    md << "| " << label << " |";
    for (std::size_t k = 0; k < e.runs.size(); ++k) md << " " << value(k) << " |";
    md << "\n";
  };
  const bool fine = e.fine_runs.size() == e.runs.size();
  row("largest velocity change between two steps, at dt", [&](std::size_t k) { return fixed(e.runs[k].max_step_change, 5); });
  if (fine) {
    row("... at dt/10", [&](std::size_t k) { return fixed(e.fine_runs[k].max_step_change, 5); });
    if (withheld.empty())
      row("**ratio dt : dt/10** (about 10: continuous, about 1: jumps)",
          [&](std::size_t k) { return "**" + fixed(continuity(e.runs[k], e.fine_runs[k]).ratio, 2) + "**"; });
    else
      row("ratio dt : dt/10 (no verdict here: see below)",
          [&](std::size_t k) { return fixed(continuity(e.runs[k], e.fine_runs[k]).ratio, 2); });
  }
  row("largest jump at a visibility event", [&](std::size_t k) {
    double jump = 0.0;
    for (const auto& event : e.runs[k].events) jump = std::max(jump, event.jump);
    return e.runs[k].events.empty() ? std::string("no event") : fixed(jump, 5);
  });
  row("visibility events", [&](std::size_t k) { return std::to_string(e.runs[k].events.size()); });
  row("peak position deviation (m)", [&](std::size_t k) { return fixed(e.runs[k].peak_position_deviation, 4); });
  row("peak orientation deviation (rad)", [&](std::size_t k) { return fixed(e.runs[k].peak_orientation_deviation, 4); });
  row("final feature error (RMS, normalized)", [&](std::size_t k) { return fixed(e.runs[k].final_error, 6); });
  row("final position error (m)", [&](std::size_t k) { return fixed(e.runs[k].final_position_error, 6); });
  row("final orientation error (rad)", [&](std::size_t k) { return fixed(e.runs[k].final_orientation_error, 6); });
  row("settling time (s)", [&](std::size_t k) {
    return e.runs[k].settling_time ? fixed(*e.runs[k].settling_time, 2) : std::string("not settled");
  });
  row("fewest measured points", [&](std::size_t k) { return std::to_string(e.runs[k].fewest_measured); });
  row("fewest weighted points", [&](std::size_t k) { return std::to_string(e.runs[k].fewest_weighted); });
  row("smallest singular value of W L-hat", [&](std::size_t k) { return fixed(e.runs[k].smallest_singular_value, 4); });
  row("ran to the end", [&](std::size_t k) {
    return e.runs[k].completed ? std::string("yes") : "**no**, stopped " + e.runs[k].stop_reason;
  });
  md << "\nStep changes are the 2-norm of the change of the 6-vector (v, w) (m/s and rad/s) between two control "
        "steps. A continuous law changes by O(dt) per step, so its largest change shrinks about 10 times at "
        "dt/10; a law that jumps when a point leaves or enters keeps the same jump.";
  if (!withheld.empty()) md << " **Not in this scenario:** " << withheld << "; the report gives no continuity verdict.";
  md << "\n\n";
}

LawPairing pair_laws(const Experiment& e) {
  LawPairing pairing;
  for (std::size_t k = 0; k < e.runs.size(); ++k) {
    const LawKind kind = e.runs[k].kind;
    if (is_weighted(kind)) {
      // In a pair only if its counterpart ran and pairs with it: a -continuous law's counterpart
      // (the -graceful law) pairs with the weighted -graceful law, so the -continuous law is alone.
      const bool paired = law_index(e, counterpart(kind)) >= 0 && counterpart(counterpart(kind)) == kind;
      if (!paired) pairing.singles.push_back(static_cast<int>(k));
      continue;
    }
    const int other = law_index(e, counterpart(kind));
    // Every law's counterpart has the other weighting (scenario.cpp; tests/io/scenario_yaml_test.cpp).
    if (other >= 0) pairing.pairs.emplace_back(static_cast<int>(k), other);
    else pairing.singles.push_back(static_cast<int>(k));
  }
  return pairing;
}

std::string continuity_verdict(LawKind kind, double ratio) {
  std::string name = "`" + std::string(law_name(kind)) + "`";
  if (std::isnan(ratio)) return name + ": no step change to compare";
  if (ratio >= 5.0)
    return name + ": its largest step change shrinks " + fixed(ratio, 1) + " times at dt/10: continuous";
  if (ratio < 2.0)
    return name + ": its largest step change stays about the same at dt/10 (ratio " + fixed(ratio, 2) + "): a jump";
  return name + ": its largest step change shrinks " + fixed(ratio, 1) +
         " times at dt/10: neither clearly continuous nor a jump";
}

void write_pair_section(std::ostream& md, const Experiment& e, int unweighted, int weighted,
                        const std::vector<LawPlots>& plots) {
  const std::string withheld = ratio_withheld_reason(e.scenario);
  const bool fine = e.fine_runs.size() == e.runs.size();
  md << "## " << law_name(e.runs[unweighted].kind) << " against " << law_name(e.runs[weighted].kind) << "\n\n";
  md << "| | " << law_name(e.runs[unweighted].kind) << " | " << law_name(e.runs[weighted].kind)
     << " |\n|---|---|---|\n";
  auto pair_row = [&](const std::string& label, auto value) {
    md << "| " << label << " | " << value(unweighted) << " | " << value(weighted) << " |\n";
  };
  if (fine) {
    pair_row("largest step change at dt / at dt/10 (ratio)", [&](int k) {
      const ContinuityMeasure c = continuity(e.runs[k], e.fine_runs[k]);
      return fixed(c.max_step_change, 5) + " / " + fixed(c.max_step_change_at_dt_over_10, 5) + " (" +
             fixed(c.ratio, 2) + ")";
    });
  }
  pair_row("peak deviation, position (m) / orientation (rad)", [&](int k) {
    return fixed(e.runs[k].peak_position_deviation, 4) + " / " + fixed(e.runs[k].peak_orientation_deviation, 4);
  });
  md << "\n";
  if (fine && !withheld.empty()) {
    md << "- No continuity verdict: " << withheld << ".\n\n";
  } else if (fine) {
    // What the numbers say, stated from the numbers.
    auto verdict = [&](int k) {
      return continuity_verdict(e.runs[k].kind, continuity(e.runs[k], e.fine_runs[k]).ratio);
    };
    md << "- " << verdict(unweighted) << ".\n- " << verdict(weighted) << ".\n\n";
  }
  write_figure_rows(md, e, {unweighted, weighted}, plots);
}

void write_figure_rows(std::ostream& md, const Experiment& e, const std::vector<int>& columns,
                       const std::vector<LawPlots>& plots) {
  md << "|";
  for (int k : columns) md << " " << law_name(e.runs[k].kind) << " |";
  md << "\n|";
  for (std::size_t c = 0; c < columns.size(); ++c) md << "---|";
  md << "\n";
  for (int f = 0; f < 4; ++f) {
    md << "|";
    for (int k : columns) {
      const LawPlots& p = plots[static_cast<std::size_t>(k)];
      const PaperFigures figures = paper_figures(e.scenario.name, e.runs[k].kind);
      const std::string label = f == 0   ? caption("velocity", figures.velocity)
                                : f == 1 ? caption("pose", figures.pose)
                                : f == 2 ? caption("weights", figures.weights)
                                         : caption("image trajectories", figures.image);
      const fs::path& png = f == 0 ? p.velocity : f == 1 ? p.pose : f == 2 ? p.weights : p.image;
      md << " "
         << (png.empty() ? std::string("(no plot)") : img(png, std::string(law_name(e.runs[k].kind)) + " " + label))
         << " |";
    }
    md << "\n";
  }
  md << "\n";
}

void write_events_section(std::ostream& md, const Experiment& e) {
  md << "## Visibility events\n\n";
  for (const LawRun& run : e.runs) {
    md << "- **" << law_name(run.kind) << "**: ";
    if (run.events.empty()) md << "none";
    for (std::size_t i = 0; i < run.events.size() && i < 20; ++i) {
      const auto& event = run.events[i];
      md << (i ? "; " : "") << "t = " << fixed(event.t, 3) << " s, P" << event.point + 1
         << (event.entered ? " enters" : " leaves") << " (jump " << fixed(event.jump, 5) << ")";
    }
    if (run.events.size() > 20) md << "; ... (" << run.events.size() << " in all, see metrics.json)";
    md << "\n";
  }
}

}  // namespace detail

ReportFiles write_report(const Experiment& e, const fs::path& out_dir, const ReportOptions& options) {
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) throw InvalidInput(out_dir.string(), "a folder that can be created", error.message());
  ReportFiles files;
  files.metrics = out_dir / "metrics.json";
  files.report = out_dir / "report.md";
  detail::write_metrics(e, files.metrics);

  // The plots, from the CSV files (one gnuplot process for all); without them the report says "(no plot)".
  std::vector<detail::LawPlots> plots(e.runs.size());
  const bool have_csv =
      std::all_of(e.csv_files.begin(), e.csv_files.end(), [](const fs::path& p) { return !p.empty(); }) &&
      e.csv_files.size() == e.runs.size();
  if (options.plots && have_csv) {
    plots = detail::law_plot_paths(e, out_dir);
    files.plots = detail::draw_plots(e, out_dir, plots);
  }

  std::ofstream md(files.report);
  if (!md) throw InvalidInput(files.report.string(), "a writable file", "cannot open it");
  detail::write_scenario_section(md, e.scenario);
  detail::write_measures_section(md, e);
  // Side by side, unweighted then weighted; a law without its counterpart alone.
  const detail::LawPairing pairing = detail::pair_laws(e);
  for (const auto& [unweighted, weighted] : pairing.pairs)
    detail::write_pair_section(md, e, unweighted, weighted, plots);
  for (int k : pairing.singles) {
    md << "## " << law_name(e.runs[k].kind) << "\n\n";
    detail::write_figure_rows(md, e, {k}, plots);
  }
  detail::write_events_section(md, e);
  md << "\nTime series: `<law>.csv` (t, twist, perturbation twist, pose of the camera in the reference camera "
        "frame, focal length, measured and weighted counts, each point's weight and pixels); all measures in "
        "`metrics.json`.\n";
  if (!md.flush()) throw InvalidInput(files.report.string(), "a file that can be written", "a failed write");
  return files;
}

}  // namespace wvs
