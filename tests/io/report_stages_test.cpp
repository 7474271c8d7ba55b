// Tests of analysis/io/src/report_stages.hpp, the stages of write_report: the pairing of the laws,
// the continuity verdict, the sections of report.md and the figures' names and script, each on a
// hand-made experiment whose numbers give the expected text.
#include "../../analysis/io/src/report_stages.hpp"

#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "wvs/io/report.hpp"
#include "wvs/io/scenario_yaml.hpp"

BOOST_AUTO_TEST_SUITE(report_stages_test)

namespace {

namespace fs = std::filesystem;

wvs::LawKind law(const char* name) {
  const auto kind = wvs::parse_law_name(name);
  BOOST_REQUIRE_MESSAGE(kind, "no law named " << name);
  return *kind;
}

wvs::LawRun run_of(const char* name, double max_step_change = 0.1) {
  wvs::LawRun run;
  run.kind = law(name);
  run.steps = 100;
  run.completed = true;
  run.max_step_change = max_step_change;
  return run;
}

// An experiment of the shipped scenario `scenario` with the runs `laws` at dt; with `fine_change`,
// a dt/10 run of each whose largest step change is that.
wvs::Experiment experiment(const std::string& scenario, const std::vector<const char*>& laws,
                           std::optional<double> fine_change = std::nullopt) {
  wvs::Experiment e;
  e.scenario = wvs::load_scenario(fs::path(WVS_SOURCE_DIR) / "scenarios" / (scenario + ".yaml"));
  for (const char* name : laws) {
    e.runs.push_back(run_of(name));
    if (fine_change) e.fine_runs.push_back(run_of(name, *fine_change));
    e.csv_files.push_back(fs::path("csv") / (std::string(name) + ".csv"));
  }
  return e;
}

// "pairs (2, 0); alone 1 3 4", to compare and print.
std::string text_of(const wvs::detail::LawPairing& pairing) {
  std::string out = "pairs";
  for (const auto& [unweighted, weighted] : pairing.pairs)
    out += " (" + std::to_string(unweighted) + ", " + std::to_string(weighted) + ")";
  out += "; alone";
  for (int k : pairing.singles) out += " " + std::to_string(k);
  return out;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t k = text.find(what); k != std::string::npos; k = text.find(what, k + 1)) ++n;
  return n;
}

}  // namespace

BOOST_AUTO_TEST_CASE(each_unweighted_law_is_paired_with_its_weighted_counterpart_in_any_run_order) {
  const wvs::Experiment e =
      experiment("paper-zoom", {"weighted-ibvs", "invariant", "ibvs", "weighted-invariant-graceful", "ibvs-graceful"});
  // ibvs (run 2) with weighted-ibvs (run 0); invariant, weighted-invariant-graceful and ibvs-graceful
  // have no counterpart among the runs.
  BOOST_TEST(text_of(wvs::detail::pair_laws(e)) == "pairs (2, 0); alone 1 3 4");
  // Negative control: with both counterparts present, invariant is paired too and nothing is alone.
  const wvs::Experiment full = experiment("paper-zoom", {"weighted-invariant", "invariant", "weighted-ibvs", "ibvs"});
  BOOST_TEST(text_of(wvs::detail::pair_laws(full)) == "pairs (1, 0) (3, 2); alone");
  // A -continuous law beside the -graceful pair is alone, not dropped from both lists.
  const wvs::Experiment continuous = experiment(
      "paper-zoom",
      {"ibvs-graceful", "weighted-ibvs-graceful", "weighted-ibvs-continuous", "weighted-invariant-continuous"});
  BOOST_TEST(text_of(wvs::detail::pair_laws(continuous)) == "pairs (0, 1); alone 2 3");
}

BOOST_AUTO_TEST_CASE(the_continuity_verdict_reads_the_ratio_as_continuous_a_jump_or_neither) {
  const wvs::LawKind ibvs = law("ibvs");
  BOOST_TEST(wvs::detail::continuity_verdict(ibvs, 10.0) ==
             "`ibvs`: its largest step change shrinks 10.0 times at dt/10: continuous");
  // The thresholds: 5 is continuous, just below it neither; 2 is neither, just below it a jump.
  BOOST_TEST(wvs::detail::continuity_verdict(ibvs, 5.0).ends_with(": continuous"));
  BOOST_TEST(wvs::detail::continuity_verdict(ibvs, 4.99).ends_with(": neither clearly continuous nor a jump"));
  BOOST_TEST(wvs::detail::continuity_verdict(ibvs, 2.0).ends_with(": neither clearly continuous nor a jump"));
  BOOST_TEST(wvs::detail::continuity_verdict(ibvs, 1.02) ==
             "`ibvs`: its largest step change stays about the same at dt/10 (ratio 1.02): a jump");
  BOOST_TEST(wvs::detail::continuity_verdict(law("weighted-ibvs"), std::numeric_limits<double>::quiet_NaN()) ==
             "`weighted-ibvs`: no step change to compare");
}

BOOST_AUTO_TEST_CASE(the_measures_give_the_ratio_in_bold_without_a_robot_and_withhold_it_with_one) {
  // 0.1 at dt, 0.01 at dt/10: the ratio is 10.
  std::ostringstream ideal;
  wvs::detail::write_measures_section(ideal, experiment("paper-constant-L", {"ibvs", "weighted-ibvs"}, 0.01));
  const std::string md = ideal.str();
  const std::string bold_ratio =
      "| **ratio dt : dt/10** (about 10: continuous, about 1: jumps) | **10.00** | **10.00** |\n";
  BOOST_TEST(count_of(md, bold_ratio) == 1u, md);
  BOOST_TEST(count_of(md, "Not in this scenario") == 0u, md);

  std::ostringstream robot;
  wvs::detail::write_measures_section(robot, experiment("paper-robot-constant-L", {"ibvs", "weighted-ibvs"}, 0.01));
  const std::string withheld = robot.str();
  const std::string plain_ratio = "| ratio dt : dt/10 (no verdict here: see below) | 10.00 | 10.00 |\n";
  const std::string why = " **Not in this scenario:** the robot's camera gives an image every 0.0400 s";
  BOOST_TEST(count_of(withheld, plain_ratio) == 1u, withheld);
  BOOST_TEST(count_of(withheld, "**ratio") == 0u, withheld);
  BOOST_TEST(count_of(withheld, why) == 1u, withheld);

  // Without dt/10 runs there is no ratio row at all.
  std::ostringstream at_dt;
  wvs::detail::write_measures_section(at_dt, experiment("paper-constant-L", {"ibvs"}));
  const std::string coarse = at_dt.str();
  BOOST_TEST(count_of(coarse, "ratio dt : dt/10") == 0u, coarse);
  BOOST_TEST(count_of(coarse, "| largest velocity change between two steps, at dt | 0.10000 |\n") == 1u, coarse);
}

BOOST_AUTO_TEST_CASE(the_pair_section_gives_both_verdicts_without_a_robot_and_none_with_one) {
  const std::vector<wvs::detail::LawPlots> no_plots(2);
  std::ostringstream ideal;
  wvs::detail::write_pair_section(ideal, experiment("paper-constant-L", {"ibvs", "weighted-ibvs"}, 0.01), 0, 1,
                                  no_plots);
  const std::string md = ideal.str();
  BOOST_TEST(md.starts_with("## ibvs against weighted-ibvs\n\n| | ibvs | weighted-ibvs |\n"), md);
  const std::string changes =
      "| largest step change at dt / at dt/10 (ratio) | 0.10000 / 0.01000 (10.00) | 0.10000 / 0.01000 (10.00) |\n";
  BOOST_TEST(count_of(md, changes) == 1u, md);
  BOOST_TEST(count_of(md, "- `ibvs`: its largest step change shrinks 10.0 times at dt/10: continuous.\n") == 1u, md);
  BOOST_TEST(
      count_of(md, "- `weighted-ibvs`: its largest step change shrinks 10.0 times at dt/10: continuous.\n") == 1u, md);

  std::ostringstream with_robot;
  wvs::detail::write_pair_section(with_robot, experiment("paper-robot-constant-L", {"ibvs", "weighted-ibvs"}, 0.01), 0,
                                  1, no_plots);
  const std::string robot = with_robot.str();
  BOOST_TEST(count_of(robot, "- No continuity verdict: the robot's camera gives an image every 0.0400 s") == 1u, robot);
  BOOST_TEST(count_of(robot, ": continuous") == 0u, robot);
}

BOOST_AUTO_TEST_CASE(the_figure_rows_caption_the_paper_figures_and_mark_a_missing_plot) {
  const wvs::Experiment e = experiment("paper-zoom", {"invariant", "ibvs"});
  std::ostringstream drawn;
  wvs::detail::write_figure_rows(drawn, e, {0}, wvs::detail::law_plot_paths(e, "out"));
  const std::string md = drawn.str();
  // The invariant laws of paper-zoom are Fig. 2 (Section II-A); the link is to the file in the folder.
  BOOST_TEST(count_of(md, "![invariant velocity (as Fig. 2a-b)](invariant-velocity.png)") == 1u, md);
  BOOST_TEST(count_of(md, "![invariant pose (as Fig. 2c)](invariant-pose.png)") == 1u, md);
  BOOST_TEST(count_of(md, "![invariant weights](invariant-weights.png)") == 1u, md);
  BOOST_TEST(count_of(md, "(no plot)") == 0u, md);
  // ibvs is not one of the paper's figures; without plots each of the four cells says so.
  std::ostringstream none;
  wvs::detail::write_figure_rows(none, e, {1}, std::vector<wvs::detail::LawPlots>(2));
  BOOST_TEST(none.str() == "| ibvs |\n|---|\n| (no plot) |\n| (no plot) |\n| (no plot) |\n| (no plot) |\n\n",
             none.str());
}

BOOST_AUTO_TEST_CASE(the_events_section_lists_twenty_events_of_a_law_and_counts_the_rest) {
  wvs::Experiment e = experiment("paper-zoom", {"ibvs", "weighted-ibvs"});
  for (int i = 0; i < 25; ++i) e.runs[1].events.push_back({0.5 * i, 7, i % 2 == 1, 0.001});
  std::ostringstream events;
  wvs::detail::write_events_section(events, e);
  const std::string md = events.str();
  BOOST_TEST(count_of(md, "- **ibvs**: none\n") == 1u, md);
  BOOST_TEST(count_of(md, "- **weighted-ibvs**: t = 0.000 s, P8 leaves (jump 0.00100); t = 0.500 s, P8 enters") == 1u,
             md);
  BOOST_TEST(count_of(md, "t = ") == 20u, md);
  BOOST_TEST(count_of(md, "t = 9.500 s") == 1u, md);   // the 20th
  BOOST_TEST(count_of(md, "t = 10.000 s") == 0u, md);  // the 21st
  BOOST_TEST(count_of(md, "; ... (25 in all, see metrics.json)\n") == 1u, md);
}

BOOST_AUTO_TEST_CASE(the_scenario_section_has_a_zoom_row_and_robot_rows_only_where_the_scenario_has_them) {
  std::ostringstream with_zoom, with_robot;
  wvs::detail::write_scenario_section(with_zoom, experiment("paper-zoom", {}).scenario);
  wvs::detail::write_scenario_section(with_robot, experiment("paper-robot-constant-L", {}).scenario);
  const std::string zoom = with_zoom.str();
  const std::string robot = with_robot.str();
  BOOST_TEST(zoom.starts_with("# wvs simulate: paper-zoom\n\n"), zoom);
  BOOST_TEST(count_of(zoom, "| zoom | f from f* to ") == 1u, zoom);
  BOOST_TEST(count_of(zoom, "| robot: ") == 0u, zoom);
  BOOST_TEST(count_of(robot, "| zoom |") == 0u, robot);
  BOOST_TEST(count_of(robot, "| robot: latency | 2 frames |\n") == 1u, robot);
  BOOST_TEST(count_of(robot, "| object | 8 points |\n") == 1u, robot);
  BOOST_TEST(robot.ends_with(" |\n\n"), robot);
}

BOOST_AUTO_TEST_CASE(each_law_that_ran_gets_four_figures_and_the_script_draws_each_of_them) {
  wvs::Experiment e = experiment("paper-zoom", {"ibvs", "weighted-ibvs"});
  e.runs[1].steps = 0;  // it stopped before its first step
  const std::vector<wvs::detail::LawPlots> plots = wvs::detail::law_plot_paths(e, "out");
  BOOST_REQUIRE(plots.size() == 2u);
  BOOST_TEST(plots[0].velocity == fs::path("out") / "ibvs-velocity.png");
  BOOST_TEST(plots[0].pose == fs::path("out") / "ibvs-pose.png");
  BOOST_TEST(plots[0].weights == fs::path("out") / "ibvs-weights.png");
  BOOST_TEST(plots[0].image == fs::path("out") / "ibvs-image.png");
  const wvs::detail::LawPlots& none = plots[1];
  BOOST_TEST((none.velocity.empty() && none.pose.empty() && none.weights.empty() && none.image.empty()));

  const std::string script = wvs::detail::law_plots_script(e, plots);
  for (const std::string figure : {"velocity", "pose", "weights", "image"})
    BOOST_TEST(count_of(script, "set output 'out/ibvs-" + figure + ".png'\n") == 1u, figure << ":\n" << script);
  // Two panels of velocity, two of pose, one plot of weights and one of image trajectories.
  BOOST_TEST(count_of(script, "plot 'csv/ibvs.csv'") == 6u, script);
  BOOST_TEST(count_of(script, "weighted-ibvs") == 0u, script);
}

BOOST_AUTO_TEST_CASE(the_metrics_file_is_the_metrics_json_with_a_final_newline) {
  const wvs::Experiment e = experiment("paper-constant-L", {"ibvs", "weighted-ibvs"}, 0.01);
  const fs::path file = fs::temp_directory_path() / ("wvs-report-stages-test-" + std::to_string(::getpid()) + ".json");
  wvs::detail::write_metrics(e, file);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  fs::remove(file);
  BOOST_TEST(text.str() == wvs::metrics_json(e).dump(2) + "\n");
  BOOST_TEST(nlohmann::json::parse(text.str())["laws"]["weighted-ibvs"]["ratio"] == 10.0);
  // A file that cannot be opened is an error naming it.
  const fs::path nowhere = fs::path("/nonexistent-wvs-folder") / "metrics.json";
  try {
    wvs::detail::write_metrics(e, nowhere);
    BOOST_ERROR("metrics.json in a folder that does not exist was reported as written");
  } catch (const wvs::InvalidInput& error) {
    BOOST_TEST(error.field() == nowhere.string(), error.what());
  }
}

BOOST_AUTO_TEST_SUITE_END()  // report_stages_test
