#include "wvs/io/depth_study_plots.hpp"

#include <algorithm>
#include <filesystem>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"

namespace wvs {

std::vector<std::string> write_depth_study(const DepthStudyTable& table, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InvalidInput("out", "a folder that can be created", dir + " (" + ec.message() + ")");
  const std::string study_csv = (std::filesystem::path(dir) / "depth_study.csv").string();
  const std::string loop_csv = (std::filesystem::path(dir) / "depth_loop.csv").string();
  const std::string trace_csv = (std::filesystem::path(dir) / "depth_loop_trace.csv").string();
  table.write_csv(study_csv, loop_csv, trace_csv);
  if (table.rows.empty()) return {study_csv, loop_csv, trace_csv};  // loops only: no sweep to draw

  // Two figures (plot.hpp): error against noise (both estimators, with and without outliers),
  // and the model-free error against the window length. Log scale; zero noise gives errors near
  // 1e-9 %, drawn at a floor of 1e-6 % so that the curves stay visible.
  auto series = [&](const std::string& label, const std::string& estimator, const std::string& sweep, bool outliers) {
    Series s{label, {}, {}, "linespoints lw 2"};
    for (const auto& r : table.rows) {
      if (r.estimator != estimator || r.sweep != sweep || r.outliers != outliers || r.samples == 0) continue;
      s.x.push_back(sweep == "noise" ? r.noise_px : r.window);
      s.y.push_back(std::max(100.0 * r.rms_error, 1e-6));
    }
    return s;
  };
  Figure noise;
  noise.title = "Depth RMS error against image noise (model-free window " + std::to_string(table.options.window) + ")";
  noise.x_label = "image noise sigma (px)";
  noise.y_label = "depth RMS error (%)";
  noise.log_y = true;
  noise.series = {series("model-based", "model_based", "noise", false),
                  series("model-based, outliers", "model_based", "noise", true),
                  series("model-free", "model_free", "noise", false),
                  series("model-free, outliers", "model_free", "noise", true)};
  noise.commands.push_back("set key bottom right");
  noise.commands.push_back("set format y '%g'");
  Figure window;
  window.title = "Model-free depth RMS error against window length (" + detail::format_number(table.options.window_sweep_noise_px, 2, detail::NumberStyle::kFixed) +
                 " px noise)";
  window.x_label = "window length k (frames)";
  window.y_label = "depth RMS error (%)";
  window.log_y = true;
  window.series = {series("model-free", "model_free", "window", false),
                   series("model-free, outliers", "model_free", "window", true)};
  window.commands.push_back("set format y '%g'");
  const std::string noise_png =
      write_png(std::filesystem::path(dir) / "depth_error_vs_noise.png", noise).string();
  const std::string window_png =
      write_png(std::filesystem::path(dir) / "depth_error_vs_window.png", window).string();
  return {study_csv, loop_csv, trace_csv, noise_png, window_png};
}

}  // namespace wvs
