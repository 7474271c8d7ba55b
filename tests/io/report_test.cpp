// Tests of wvs/io/report.hpp: the two-panel figures of `wvs simulate` put both panels at the same
// abscissae (fixed margins), so that the event lines at one time line up.
#include "wvs/io/report.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/scenario_yaml.hpp"

#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

BOOST_AUTO_TEST_SUITE(report_test)

namespace {

wvs::LawRun run_with_events() {
  wvs::LawRun run;
  run.kind = wvs::LawKind::kWeightedImageBased;
  run.events.push_back({1.5, 2, false, 0.01});
  run.events.push_back({3.0, 2, true, 0.02});
  return run;
}

std::vector<std::size_t> positions_of(const std::string& text, const std::string& what) {
  std::vector<std::size_t> at;
  for (std::size_t k = text.find(what); k != std::string::npos; k = text.find(what, k + 1)) at.push_back(k);
  return at;
}

// Empty if both panels are drawn with the same fixed left and right margins: one `set lmargin at
// screen` and one `set rmargin at screen` before the first panel's `plot`, no change before the
// second, and both given back to gnuplot (`unset`) after it; else what is wrong.
std::string margin_problem(const std::string& script) {
  const auto plots = positions_of(script, "\nplot ");
  if (plots.size() != 2u) return std::to_string(plots.size()) + " plot commands, expected 2 panels";
  for (const std::string side : {"lmargin", "rmargin"}) {
    const auto fixed = positions_of(script, "set " + side + " at screen ");
    if (fixed.size() != 1u) return std::to_string(fixed.size()) + " 'set " + side + " at screen', expected 1";
    if (fixed[0] > plots[0]) return side + " is fixed after the first panel";
    for (std::size_t k : positions_of(script, side))
      if (k > plots[0] && k < plots[1]) return side + " changes between the two panels";
    const auto unset = positions_of(script, "unset " + side);
    if (unset.size() != 1u || unset[0] < plots[1]) return side + " is not unset after the figure";
  }
  return "";
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_velocity_figure_has_fixed_margins_in_both_panels) {
  const std::string script = wvs::velocity_plot_script("run.csv", "velocity.png", "test", run_with_events());
  const std::string problem = margin_problem(script);
  BOOST_TEST(problem.empty(), problem << " in\n" << script);
}

BOOST_AUTO_TEST_CASE(the_pose_figure_has_fixed_margins_in_both_panels) {
  const std::string script = wvs::pose_plot_script("run.csv", "pose.png", "test", run_with_events());
  const std::string problem = margin_problem(script);
  BOOST_TEST(problem.empty(), problem << " in\n" << script);
}

BOOST_AUTO_TEST_CASE(the_margin_check_fails_on_panels_that_size_their_own_margins) {
  // Negative control: the two-panel script as report.cpp wrote it before the margins were fixed.
  const std::string automatic =
      "set multiplot layout 2,1\nset ylabel 'a'\nplot 'f' using 1:2\nset ylabel 'b'\nplot 'f' using 1:5\n"
      "unset multiplot\n";
  BOOST_TEST(!margin_problem(automatic).empty());
  // ... and on margins fixed for the first panel only.
  const std::string first_only =
      "set multiplot layout 2,1\nset lmargin at screen 0.1\nset rmargin at screen 0.8\nplot 'f' using 1:2\n"
      "unset lmargin\nunset rmargin\nplot 'f' using 1:5\nunset multiplot\n";
  BOOST_TEST(!margin_problem(first_only).empty());
}

// Every event line of a figure is labelled with its point and direction ("P3 out", "P3 in"), on
// the weights and pose figures as on the velocity figure.
BOOST_AUTO_TEST_CASE(the_event_lines_of_every_figure_are_labelled) {
  const wvs::LawRun run = run_with_events();
  for (const auto& [name, script] :
       {std::pair{"velocity", wvs::velocity_plot_script("run.csv", "v.png", "test", run)},
        std::pair{"pose", wvs::pose_plot_script("run.csv", "p.png", "test", run)},
        std::pair{"weights", wvs::weights_plot_script("run.csv", "w.png", "test", run, 4)}}) {
    BOOST_TEST(positions_of(script, "set arrow ").size() == run.events.size(), name << ":\n" << script);
    BOOST_TEST(positions_of(script, "'P3 out'").size() == 1u, name << ":\n" << script);
    BOOST_TEST(positions_of(script, "'P3 in'").size() == 1u, name << ":\n" << script);
  }
  // Negative control: a run without events draws and labels none.
  const std::string none = wvs::weights_plot_script("run.csv", "w.png", "test", wvs::LawRun{}, 4);
  BOOST_TEST(positions_of(none, "set label ").empty(), none);
}

BOOST_AUTO_TEST_CASE(a_metrics_file_that_cannot_be_written_is_an_error_not_a_silent_loss) {
  namespace fs = std::filesystem;
  if (!fs::exists("/dev/full")) {
    BOOST_TEST_MESSAGE("no /dev/full on this system: nothing to check");
    return;
  }
  wvs::Experiment e;
  e.scenario = wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / "paper-constant-L.yaml");
  e.runs.push_back(run_with_events());
  e.csv_files.emplace_back();
  const fs::path dir = fs::temp_directory_path() / ("wvs-report-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Every write to /dev/full fails (ENOSPC) although opening it succeeds: a full disk.
  fs::create_symlink("/dev/full", dir / "metrics.json");
  wvs::ReportOptions options;
  options.plots = false;
  try {
    wvs::write_report(e, dir, options);
    BOOST_ERROR("metrics.json on a full disk was reported as written");
  } catch (const wvs::InvalidInput& error) {
    BOOST_TEST(error.field().find("metrics.json") != std::string::npos, error.what());
  }
  // Negative control: on a real file the same report is written.
  fs::remove(dir / "metrics.json");
  BOOST_CHECK_NO_THROW(wvs::write_report(e, dir, options));
  BOOST_TEST(fs::file_size(dir / "metrics.json") > 0u);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_SUITE_END()  // report_test
