#pragma once
/// @file margins_plots.hpp
/// The figures of `wvs verify --margins` (margins.hpp, through plot.hpp): one lambda x latency
/// stability map per law.

#include <filesystem>
#include <vector>

#include "wvs/verification/margins.hpp"

namespace wvs {

/// Writes margins-<law>.png into `dir`: the map's runs, stable and not, with the two margins
/// marked; returns the files written.
/// @throws wvs::InvalidInput if the folder cannot be created; wvs::Error if gnuplot fails.
std::vector<std::filesystem::path> write_margin_maps(const MarginsResult& margins, const std::filesystem::path& dir);

}  // namespace wvs
