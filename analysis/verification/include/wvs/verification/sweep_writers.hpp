#pragma once
/// @file sweep_writers.hpp
/// The files of a sweep (sweep.hpp) and of a replay of one of its variants (sweep_replay.hpp):
/// CSV tables and figures (plot.hpp).

#include <filesystem>
#include <string>
#include <vector>

#include "wvs/verification/sweep.hpp"
#include "wvs/verification/sweep_replay.hpp"

namespace wvs {

/// Writes sweep.csv (one row per sample and law), sweep-by-amplitude.csv, sweep-failures.csv (the
/// variants of each failure class, per law) and sweep-failed-runs.csv (one row per law and variant
/// that did not end stable, with the command that replays it: `replay_command`, the sweep's own
/// command line, then " --replay K --laws LAW"); returns the files.
std::vector<std::filesystem::path> write_sweep_csv(const SweepResult& result, const std::filesystem::path& dir,
                                                   const std::string& replay_command = "");
/// Writes sweep-stability.png: the stable fraction against the amplitude, one curve per law.
std::filesystem::path write_sweep_plot(const SweepResult& result, const std::filesystem::path& dir);

/// Writes replay-<law>.csv per law (one row per step: t, measured, weighted, rank, controlled_dof,
/// mode, invariant_blend, closed_loop_min_eigenvalue; NaN as "nan"); returns the files.
std::vector<std::filesystem::path> write_replay_csv(const SweepReplay& replay, const std::filesystem::path& dir);
/// Draws replay-<law>-checks.png per law: measured and weighted points, the rank of W L-hat and the
/// dof the law controls (left axis), the closed-loop lambda_min the sweep checks and the invariant
/// law's blend beta (right axis), against t; returns the files.
std::vector<std::filesystem::path> write_replay_plots(const SweepReplay& replay, const std::filesystem::path& dir);

}  // namespace wvs
