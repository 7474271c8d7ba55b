#pragma once
/// @file plot.hpp
/// A small wrapper around gnuplot (through gnuplot-iostream) for the PNG figures of the wvs tools.
///
/// Usage:
///
///   wvs::Figure fig;
///   fig.title = "gamma(x)";
///   fig.x_label = "x [px]";
///   fig.y_label = "gamma";
///   fig.series.push_back({"n = m = 3", xs, ys});                   // lines by default
///   fig.series.push_back({"samples", xs2, ys2, "points pt 7 ps 1"});  // any gnuplot `with` clause
///   fig.vertical_lines.push_back({100.0, "x_min + beta L"});
///   fig.horizontal_lines.push_back({0.9, "1 - alpha"});
///   fig.commands.push_back("set key bottom center");                // raw gnuplot, before `plot`
///   const std::filesystem::path png = wvs::write_png("out/gamma.png", fig);
///
/// The terminal is `pngcairo` when this gnuplot has it, else `png`. Labels are literal text
/// (gnuplot's enhanced-text markup is off unless Figure::enhanced_text is set), so underscores in
/// names print as underscores. For anything the Figure does not cover, run_gnuplot() sends raw
/// commands to a fresh gnuplot process.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace wvs {

/// One xy data set. `style` is what follows `with` in gnuplot's plot command, e.g. "lines lw 2",
/// "points pt 7 ps 1.5", "linespoints", "filledcurves closed fs transparent solid 0.3".
struct Series {
  std::string label{};  ///< legend entry; empty for no entry (`notitle`)
  std::vector<double> x{};
  std::vector<double> y{};
  std::string style = "lines lw 2";
};

/// A dashed marker line at a fixed abscissa (vertical, label at the top along the line) or
/// ordinate (horizontal, label at the right end above the line).
struct MarkerLine {
  double at = 0.0;     ///< in the units of the axis
  std::string label{};  ///< written next to the line; empty for none
};

/// Everything one PNG shows. Defaults give an 900 x 600 px figure with a key at the top right.
struct Figure {
  std::string title{};
  std::string x_label{};
  std::string y_label{};
  std::vector<Series> series{};
  std::vector<MarkerLine> vertical_lines{};
  std::vector<MarkerLine> horizontal_lines{};
  std::optional<std::pair<double, double>> x_range{};  ///< autoscaled if empty
  std::optional<std::pair<double, double>> y_range{};  ///< autoscaled if empty
  bool log_x = false;
  bool log_y = false;
  bool grid = true;
  bool enhanced_text = false;     ///< gnuplot's enhanced text (^ _ { } as markup) in labels
  int width_px = 900;
  int height_px = 600;
  std::vector<std::string> commands{};  ///< raw gnuplot commands sent after the set-up, before `plot`

  /// @throws wvs::InvalidInput naming the field: no series, a series with x and y of different
  ///   sizes or empty, a non-finite marker or range, a non-positive size.
  void validate() const;
};

/// Draws `figure` into the PNG file `path` (its parent folder is created if missing) and returns
/// `path`. Non-finite samples are sent as gaps, so a curve may be undefined somewhere.
/// @throws wvs::InvalidInput if the figure does not validate.
/// @throws wvs::Error if gnuplot cannot be started or writes no file (the message carries
///   gnuplot's own error output).
std::filesystem::path write_png(const std::filesystem::path& path, const Figure& figure);

/// Sends raw commands, one per line, to a fresh gnuplot process and waits for it to finish; the
/// caller sets terminal and output itself. Returns gnuplot's error output (empty if it said nothing).
/// gnuplot stops at the first bad command; gnuplot-iostream then writes "pclose returned error" on
/// stderr (not ours to silence).
/// @throws wvs::Error if gnuplot cannot be started.
std::string run_gnuplot(const std::vector<std::string>& commands);

/// The number of series line_style() tells apart by colour alone.
inline constexpr std::size_t kDistinctLineStyles = 12;

/// The style of the k-th of several series drawn `with` (e.g. "lines lw 2", "linespoints lw 2 pt 7"):
/// `with` plus a colour, of twelve distinct ones for k < kDistinctLineStyles (Okabe and Ito's
/// colour-blind-safe palette without its yellow, then five more), and a dash type that changes every four
/// series, so that neighbours in the legend differ in two ways and a grey print still tells them
/// apart. Beyond twelve the colours repeat with another dash type.
std::string line_style(std::size_t k, const std::string& with = "lines lw 2");

/// "pngcairo" if this gnuplot (the one found at configure time) has it, else "png".
const std::string& png_terminal();

/// A gnuplot single-quoted string literal of `text` ('' stands for one quote inside).
std::string gnuplot_quote(const std::string& text);

}  // namespace wvs
