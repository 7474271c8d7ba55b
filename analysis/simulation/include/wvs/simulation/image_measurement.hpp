#pragma once
/// @file image_measurement.hpp
/// The simulator's measurement hook for the `vision:` section (wvs/vision/vision_model.hpp): the
/// rendered images and their trackers come from wvs::vision where this build has ViSP; otherwise a
/// scenario with a vision section is refused by Scenario::validate with one line saying so.

#include <memory>

#include "wvs/vision/vision_model.hpp"

namespace wvs {

struct Scenario;

/// True if this build renders images and tracks dots (wvs::vision, ViSP found at configure time).
bool vision_available();

/// The line a build without ViSP answers a scenario's `vision:` section with.
/// @throws wvs::InvalidInput("vision", ...) always.
[[noreturn]] void refuse_vision_without_visp();

/// The renderer and trackers of a scenario with a vision section (scenario.vision set, validated).
/// @param collect_samples keep every tracked point's (distance to border, error) for the plot.
/// @throws wvs::InvalidInput as refuse_vision_without_visp in a build without ViSP.
std::unique_ptr<ImageTracker> make_image_tracker(const Scenario& scenario, bool collect_samples);

/// The summary of a tracker made by make_image_tracker.
const VisionSummary& vision_summary(const ImageTracker& tracker);

}  // namespace wvs
