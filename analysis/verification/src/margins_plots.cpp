#include "wvs/verification/margins_plots.hpp"

#include <cmath>
#include <string>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"

namespace wvs {

std::vector<std::filesystem::path> write_margin_maps(const MarginsResult& margins, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  std::vector<std::filesystem::path> files;
  for (const LawMargins& m : margins.laws) {
    Series stable{"converges", {}, {}, "points pt 7 ps 1.5 lc rgb '#1a9850'"};
    Series unstable{"does not converge", {}, {}, "points pt 2 ps 1.5 lw 2 lc rgb '#d73027'"};
    for (const MarginCell& c : m.map) {
      Series& s = c.stable ? stable : unstable;
      s.x.push_back(c.lambda);
      s.y.push_back(c.latency_frames);
    }
    Figure fig;
    fig.title = margins.scenario + ", " + std::string(law_name(m.kind)) + ": closed-loop runs (camera period " +
                detail::format_number(margins.camera_period, 4) + " s)";
    fig.x_label = "lambda [1/s]";
    fig.y_label = "latency [frames]";
    fig.log_x = true;
    // Half a frame of room around the latencies of the map, so that latency 0 is not on the frame.
    const double top = margins.map_latencies.empty() ? 1.0 : margins.map_latencies.back();
    fig.y_range = std::pair{-0.5, top + 0.5};
    for (Series* s : {&stable, &unstable})
      if (!s->x.empty()) fig.series.push_back(*s);
    if (fig.series.empty()) continue;
    // The scenario's own setting and the two margins found by bisection.
    fig.series.push_back({"scenario", {margins.lambda}, {static_cast<double>(margins.latency_frames)},
                          "points pt 6 ps 3 lw 2 lc rgb 'black'"});
    if (std::isfinite(m.gain.stable))
      fig.vertical_lines.push_back({m.gain.stable, "max lambda " + detail::format_number(m.gain.stable, 4)});
    if (m.latency.stable >= 0)
      fig.horizontal_lines.push_back({static_cast<double>(m.latency.stable),
                                      "max latency " + std::to_string(m.latency.stable)});
    fig.commands.push_back("set key outside right top");
    files.push_back(write_png(dir / ("margins-" + std::string(law_name(m.kind)) + ".png"), fig));
  }
  return files;
}

}  // namespace wvs
