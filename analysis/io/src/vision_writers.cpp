#include "wvs/io/vision_writers.hpp"

#include <cmath>
#include <string>

#include "wvs/io/plot.hpp"

namespace wvs {
namespace {

nlohmann::json finite_or_null(double x, long samples) {
  return samples > 0 && std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json vision_json(const VisionSummary& s) {
  nlohmann::json frames = nlohmann::json::array();
  for (const std::filesystem::path& png : s.saved_frames) frames.push_back(png.filename().string());
  return {{"frames", s.frames},
          {"units", "pixels; inside: dots not touching the image border, border: dots cut by it"},
          {"error_rms_inside", finite_or_null(s.rms_inside, s.samples_inside)},
          {"error_max_inside", finite_or_null(s.max_inside, s.samples_inside)},
          {"samples_inside", s.samples_inside},
          {"error_rms_border", finite_or_null(s.rms_border, s.samples_border)},
          {"error_max_border", finite_or_null(s.max_border, s.samples_border)},
          {"samples_border", s.samples_border},
          {"lost_events", s.lost_events},
          {"reacquired_events", s.reacquired_events},
          {"saved_frames", frames}};
}

std::vector<std::filesystem::path> write_vision_plots(const Experiment& e, const std::filesystem::path& out_dir) {
  std::vector<std::filesystem::path> written;
  for (const LawRun& run : e.runs) {
    if (!run.vision || run.vision->samples.empty()) continue;
    Series inside{"tracked (fully inside)", {}, {}, "points pt 7 ps 0.4"};
    Series cut{"cut by the border", {}, {}, "points pt 7 ps 0.6"};
    Series back{"re-acquired", {}, {}, "points pt 6 ps 1.5"};
    for (const TrackSample& sample : run.vision->samples) {
      Series& series = sample.status == TrackStatus::kCut ? cut : sample.status == TrackStatus::kReacquired ? back : inside;
      series.x.push_back(sample.border_distance);
      series.y.push_back(sample.error);
    }
    Figure figure;
    figure.title = e.scenario.name + ", " + std::string(law_name(run.kind)) + ": vpDot2's error against the border";
    figure.x_label = "distance of the true dot centre to the nearest image border [px] (< 0: outside)";
    figure.y_label = "|measured - true| [px]";
    for (Series* series : {&inside, &cut, &back})
      if (!series->x.empty()) figure.series.push_back(std::move(*series));
    figure.log_y = false;
    figure.commands.push_back("set key top right");
    written.push_back(write_png(out_dir / (std::string(law_name(run.kind)) + "-tracking-error.png"), figure));
  }
  return written;
}

}  // namespace wvs
