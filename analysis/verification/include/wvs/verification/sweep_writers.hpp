#pragma once
/// @file sweep_writers.hpp
/// The files of a sweep (sweep.hpp): its CSV tables and its figure (plot.hpp).

#include <filesystem>
#include <vector>

#include "wvs/verification/sweep.hpp"

namespace wvs {

/// Writes sweep.csv (one row per sample and law) and sweep-by-amplitude.csv; returns the files.
std::vector<std::filesystem::path> write_sweep_csv(const SweepResult& result, const std::filesystem::path& dir);
/// Writes sweep-stability.png: the stable fraction against the amplitude, one curve per law.
std::filesystem::path write_sweep_plot(const SweepResult& result, const std::filesystem::path& dir);

}  // namespace wvs
