#pragma once
/// @file report.hpp
/// What `wvs simulate` writes next to the CSV files of an experiment: `metrics.json` (SI units,
/// law names as in the report), PNG plots drawn by gnuplot (velocities against time with the
/// visibility events marked; the camera pose; the weights of each feature; the feature trajectories
/// in the image with its border; each captioned with the paper's figure where the scenario is one of
/// the paper's experiments) and `report.md`, which puts each unweighted law beside its weighted
/// counterpart. With a robot section no continuity verdict is given: the dt/10 run keeps the
/// camera period, so the ratio cannot tell (the report says so).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "wvs/simulation/simulator.hpp"

namespace wvs {

/// The measures of an experiment:
/// `{"scenario": .., "dt": .., "laws": {"<law>": {"max_step_change": .., "ratio": .., ...}}}`.
nlohmann::json metrics_json(const Experiment& experiment);

struct ReportOptions {
  bool plots = true;  ///< draw the PNG files (needs gnuplot)
};

/// The files written.
struct ReportFiles {
  std::filesystem::path metrics;
  std::filesystem::path report;
  std::vector<std::filesystem::path> plots;
};

/// The gnuplot commands that draw the two-panel velocity (Fig. 2a-b) and pose (Fig. 2c) figures
/// of one law from its CSV file into `png` (the caller sets the terminal). Both panels have fixed
/// left and right margins (`set lmargin/rmargin at screen`), so that a time falls at the same
/// abscissa in both and the event lines line up. Exposed for tests.
std::string velocity_plot_script(const std::filesystem::path& csv, const std::filesystem::path& png,
                                 const std::string& title, const LawRun& run);
std::string pose_plot_script(const std::filesystem::path& csv, const std::filesystem::path& png,
                             const std::string& title, const LawRun& run);
/// The weights figure (as Fig. 7f) of one law with `points` points, its event lines labelled
/// ("P8 out", "P8 in") as in the velocity figure. Exposed for tests.
std::string weights_plot_script(const std::filesystem::path& csv, const std::filesystem::path& png,
                                const std::string& title, const LawRun& run, int points);

/// Writes metrics.json, the plots (from the experiment's CSV files) and report.md into out_dir.
/// @throws wvs::InvalidInput if a file cannot be written.
ReportFiles write_report(const Experiment& experiment, const std::filesystem::path& out_dir,
                         const ReportOptions& options = {});

}  // namespace wvs
