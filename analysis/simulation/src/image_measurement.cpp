#include "wvs/simulation/image_measurement.hpp"

#include "wvs/errors.hpp"
#include "wvs/simulation/scenario.hpp"

#ifdef WVS_HAVE_VISION
#include "wvs/vision/dot_tracker.hpp"
#endif

namespace wvs {

void refuse_vision_without_visp() {
  throw InvalidInput("vision", "a wvs built with ViSP (libvisp-dev) to render images and track dots",
                     "this build has no ViSP (install libvisp-dev and configure again, or remove the vision section)");
}

#ifdef WVS_HAVE_VISION

bool vision_available() { return true; }

std::unique_ptr<ImageTracker> make_image_tracker(const Scenario& scenario, bool collect_samples) {
  return std::make_unique<RenderedDotTracker>(*scenario.vision, scenario.object_points, scenario.cdMo, scenario.camera,
                                              collect_samples);
}

const VisionSummary& vision_summary(const ImageTracker& tracker) {
  return static_cast<const RenderedDotTracker&>(tracker).summary();
}

#else

bool vision_available() { return false; }

std::unique_ptr<ImageTracker> make_image_tracker(const Scenario&, bool) { refuse_vision_without_visp(); }

const VisionSummary& vision_summary(const ImageTracker&) { refuse_vision_without_visp(); }

#endif

}  // namespace wvs
