#pragma once
/// @file vision_writers.hpp
/// What `wvs simulate` writes for a scenario with a `vision:` section (docs/vision.md), next to the
/// report's own files: metrics.json's `vision` block per law and the plot of the tracker's error
/// against the distance of the true dot centre to the image border. The rendered frames of the
/// visibility events are written during the run (frames/<law>-t<time>.png, simulator.cpp).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "wvs/simulation/simulator.hpp"

namespace wvs {

/// metrics.json's `vision` block: frames, tracking error RMS and max (px) over points fully inside
/// and over points touching the border, lost and re-acquired events, the frames saved.
nlohmann::json vision_json(const VisionSummary& summary);

/// One PNG per law that has tracking samples: `<law>-tracking-error.png` in out_dir. Returns the
/// files written (none without a vision section).
/// @throws wvs::Error if gnuplot writes no file.
std::vector<std::filesystem::path> write_vision_plots(const Experiment& experiment, const std::filesystem::path& out_dir);

}  // namespace wvs
