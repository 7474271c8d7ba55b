#pragma once
/// @file depth_study_plots.hpp
/// The files of `wvs depth`: the study's CSV tables (DepthStudyTable::write_csv) and its two
/// figures (plot.hpp).

#include <string>
#include <vector>

#include "wvs/simulation/depth_study.hpp"

namespace wvs {

/// Writes depth_study.csv, depth_loop.csv, depth_loop_trace.csv (every loop step by step) and, unless the study ran
/// the loops only, depth_error_vs_noise.png and depth_error_vs_window.png
/// (plot.hpp) into dir (created).
/// @return the paths written.
/// @throws wvs::InvalidInput if the folder or a file cannot be written.
std::vector<std::string> write_depth_study(const DepthStudyTable& table, const std::string& dir);

}  // namespace wvs
