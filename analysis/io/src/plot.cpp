#include "wvs/io/plot.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <gnuplot-iostream.h>
#include <limits>
#include <sstream>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::filesystem::path fresh_log_path() {
  static std::atomic<int> counter{0};
  return std::filesystem::temp_directory_path() /
         ("wvs-gnuplot-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".log");
}

std::string read_and_remove(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  in.close();
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  return text.str();
}

using detail::require_finite;

/// Runs gnuplot with its stderr captured in a temporary file; `send` writes the script.
template <typename Send>
std::string with_gnuplot(Send&& send) {
  const std::filesystem::path log = fresh_log_path();
  {
    Gnuplot gp(shell_quote(WVS_GNUPLOT) + " 2>" + shell_quote(log.string()));
    if (!gp.good()) throw Error("plot: cannot start gnuplot (" WVS_GNUPLOT ")");
    send(gp);
    gp << "\nexit\n";
  }  // the destructor waits for gnuplot (pclose)
  return read_and_remove(log);
}

}  // namespace

std::string line_style(std::size_t k, const std::string& with) {
  static constexpr const char* kColours[kDistinctLineStyles] = {
      "#000000", "#e69f00", "#56b4e9", "#009e73", "#0072b2", "#d55e00",
      "#cc79a7", "#999933", "#7f3c8d", "#8c510a", "#17becf", "#b2182b"};
  static constexpr int kDashTypes[] = {1, 2, 4, 5};  // solid, dashed, dash-dot, dash-dot-dot
  const std::size_t colour = k % kDistinctLineStyles;
  const int dash = kDashTypes[(k / 4) % 4];  // 0-11: three dash types; 12-15: the fourth
  return with + " lc rgb '" + kColours[colour] + "' dt " + std::to_string(dash);
}

std::string gnuplot_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c != '\n') {
      out += c;
    }
  }
  return out + "'";
}

const std::string& png_terminal() {
  static const std::string terminal = [] {
    const std::string command = shell_quote(WVS_GNUPLOT) + " -e 'set terminal' 2>&1";
    std::string listing;
    if (FILE* pipe = ::popen(command.c_str(), "r")) {
      char buffer[512];
      while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) listing += buffer;
      ::pclose(pipe);
    }
    return std::string(listing.find("pngcairo") != std::string::npos ? "pngcairo" : "png");
  }();
  return terminal;
}

void Figure::validate() const {
  if (series.empty()) throw InvalidInput("figure.series", "at least one series", "none");
  for (std::size_t i = 0; i < series.size(); ++i) {
    const std::string field = "figure.series[" + std::to_string(i) + "]";
    if (series[i].x.size() != series[i].y.size()) {
      throw InvalidInput(field + ".y", "as many values as x (" + std::to_string(series[i].x.size()) + ")",
                         std::to_string(series[i].y.size()));
    }
    if (series[i].x.empty()) throw InvalidInput(field + ".x", "at least one value", "none");
  }
  for (std::size_t i = 0; i < vertical_lines.size(); ++i) {
    require_finite("figure.vertical_lines[" + std::to_string(i) + "].at", vertical_lines[i].at);
  }
  for (std::size_t i = 0; i < horizontal_lines.size(); ++i) {
    require_finite("figure.horizontal_lines[" + std::to_string(i) + "].at", horizontal_lines[i].at);
  }
  for (const auto& [name, range] : {std::pair{"figure.x_range", x_range}, std::pair{"figure.y_range", y_range}}) {
    if (!range) continue;
    require_finite(name, range->first);
    require_finite(name, range->second);
    if (!(range->first < range->second)) {
      throw InvalidInput(name, "first < second",
                         detail::to_text(range->first) + " >= " + detail::to_text(range->second));
    }
  }
  if (width_px <= 0) throw InvalidInput("figure.width_px", "a positive size", std::to_string(width_px));
  if (height_px <= 0) throw InvalidInput("figure.height_px", "a positive size", std::to_string(height_px));
}

std::filesystem::path write_png(const std::filesystem::path& path, const Figure& figure) {
  figure.validate();
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::error_code ignored;
  std::filesystem::remove(path, ignored);  // so that a stale file cannot pass for a new one

  const std::string errors = with_gnuplot([&](Gnuplot& gp) {
    gp << "set terminal " << png_terminal() << " size " << figure.width_px << "," << figure.height_px
       << (figure.enhanced_text ? " enhanced" : " noenhanced") << "\n";
    gp << "set output " << gnuplot_quote(path.string()) << "\n";
    if (!figure.title.empty()) gp << "set title " << gnuplot_quote(figure.title) << "\n";
    if (!figure.x_label.empty()) gp << "set xlabel " << gnuplot_quote(figure.x_label) << "\n";
    if (!figure.y_label.empty()) gp << "set ylabel " << gnuplot_quote(figure.y_label) << "\n";
    if (figure.grid) gp << "set grid\n";
    if (figure.log_x) gp << "set logscale x\n";
    if (figure.log_y) gp << "set logscale y\n";
    if (figure.x_range) gp << "set xrange [" << figure.x_range->first << ":" << figure.x_range->second << "]\n";
    if (figure.y_range) gp << "set yrange [" << figure.y_range->first << ":" << figure.y_range->second << "]\n";
    gp << "set key top right\n";
    for (const MarkerLine& line : figure.vertical_lines) {
      gp << "set arrow from first " << line.at << ", graph 0 to first " << line.at
         << ", graph 1 nohead dashtype 2 linecolor rgb 'gray40'\n";
      if (!line.label.empty()) {
        gp << "set label " << gnuplot_quote(line.label) << " at first " << line.at
           << ", graph 0.97 rotate by 90 right offset -1,0 textcolor rgb 'gray30'\n";
      }
    }
    for (const MarkerLine& line : figure.horizontal_lines) {
      gp << "set arrow from graph 0, first " << line.at << " to graph 1, first " << line.at
         << " nohead dashtype 3 linecolor rgb 'gray40'\n";
      if (!line.label.empty()) {
        gp << "set label " << gnuplot_quote(line.label) << " at graph 0.99, first " << line.at
           << " right offset 0,0.6 textcolor rgb 'gray30'\n";
      }
    }
    for (const std::string& command : figure.commands) gp << command << "\n";

    gp << "plot ";
    for (std::size_t i = 0; i < figure.series.size(); ++i) {
      const Series& s = figure.series[i];
      gp << (i == 0 ? "" : ", ") << "'-' using 1:2 with " << s.style << " "
         << (s.label.empty() ? std::string("notitle") : "title " + gnuplot_quote(s.label));
    }
    gp << "\n";
    for (const Series& s : figure.series) {
      std::vector<std::pair<double, double>> xy(s.x.size());
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        const bool finite = std::isfinite(s.x[k]) && std::isfinite(s.y[k]);
        xy[k] = {s.x[k], finite ? s.y[k] : std::numeric_limits<double>::quiet_NaN()};
      }
      gp.send1d(xy);
    }
    gp << "unset output\n";
  });

  if (!std::filesystem::exists(path) || std::filesystem::file_size(path) == 0) {
    throw Error("plot: gnuplot wrote no " + path.string() + (errors.empty() ? "" : ": " + errors));
  }
  return path;
}

std::string run_gnuplot(const std::vector<std::string>& commands) {
  return with_gnuplot([&](Gnuplot& gp) {
    for (const std::string& command : commands) gp << command << "\n";
  });
}

}  // namespace wvs
