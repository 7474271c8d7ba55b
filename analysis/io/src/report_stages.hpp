#pragma once
// The stages of write_report (report.hpp), in the order it calls them: metrics.json, the plots,
// then the sections of report.md. Internal to wvs::io (not installed); tests/io/report_stages_test.cpp
// calls them.

#include <filesystem>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "wvs/simulation/simulator.hpp"

namespace wvs::detail {

/// The four figures of one law; all empty for a law that is not drawn.
struct LawPlots {
  std::filesystem::path velocity, pose, weights, image;
};

/// Writes metrics_json(e) with two-space indents and a final newline into `file`.
/// @throws wvs::InvalidInput naming the file if it cannot be opened or the write fails.
void write_metrics(const Experiment& e, const std::filesystem::path& file);

/// Each run's four figures in out_dir (`<law>-velocity.png`, -pose, -weights, -image); none for a run of no step.
std::vector<LawPlots> law_plot_paths(const Experiment& e, const std::filesystem::path& out_dir);

/// The one gnuplot script that draws `plots` (law_plot_paths) from e.csv_files, one per run.
std::string law_plots_script(const Experiment& e, const std::vector<LawPlots>& plots);

/// Draws `plots` (one gnuplot process) and the vision plots; returns every PNG, the laws' in run order first.
/// @throws wvs::Error naming a PNG that gnuplot did not write, with gnuplot's errors.
std::vector<std::filesystem::path> draw_plots(const Experiment& e, const std::filesystem::path& out_dir,
                                              const std::vector<LawPlots>& plots);

/// The title, the description and the settings table of the scenario, its control options and robot included.
void write_scenario_section(std::ostream& md, const Scenario& s);

/// "## Measures", a column per run; the ratio dt : dt/10 in bold, or without verdict (and why) with a robot.
void write_measures_section(std::ostream& md, const Experiment& e);

/// Run indices: each unweighted law with its weighted counterpart if it ran, in run order; the rest alone.
/// A -continuous law is alone: its counterpart (the -graceful law) pairs with the weighted -graceful law.
struct LawPairing {
  std::vector<std::pair<int, int>> pairs;  ///< (unweighted, weighted)
  std::vector<int> singles;
};
LawPairing pair_laws(const Experiment& e);

/// "`<law>`: ..." (no final period): a ratio dt : dt/10 >= 5 is continuous, < 2 a jump, NaN nothing to compare.
std::string continuity_verdict(LawKind kind, double ratio);

/// "## <unweighted> against <weighted>": step changes, peak deviations, verdicts (or why none), figures.
void write_pair_section(std::ostream& md, const Experiment& e, int unweighted, int weighted,
                        const std::vector<LawPlots>& plots);

/// The four figures of the runs `columns` as a table, captioned with the paper's figures; "(no plot)" if empty.
void write_figure_rows(std::ostream& md, const Experiment& e, const std::vector<int>& columns,
                       const std::vector<LawPlots>& plots);

/// "## Visibility events": each run's first 20 events (time, point, direction, jump), and the count if more.
void write_events_section(std::ostream& md, const Experiment& e);

}  // namespace wvs::detail
