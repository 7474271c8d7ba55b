#pragma once
/// @file verification_plots.hpp
/// The figures of `wvs verify` (plot.hpp): the positivity margins and the W-dot ratio along each
/// law's run, and the gap between Eq. (8) and Eq. (9).

#include <filesystem>
#include <vector>

#include "wvs/verification/verify.hpp"

namespace wvs {

/// Writes closed-loop-eigenvalue.png, paper-eigenvalue.png, wdot-ratio.png and (if compared)
/// exact-law-gap-translation.png and exact-law-gap-rotation.png into `dir`; returns the files written.
/// @throws wvs::InvalidInput if the folder cannot be created; wvs::Error if gnuplot fails.
std::vector<std::filesystem::path> write_verification_plots(const Verification& verification,
                                                            const std::filesystem::path& dir);

}  // namespace wvs
