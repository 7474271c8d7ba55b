#include "wvs/io/plot.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <fstream>
#include <set>
#include <string>
#include <unistd.h>

#include "wvs/errors.hpp"

BOOST_AUTO_TEST_SUITE(plot_test)

namespace {

std::filesystem::path scratch_dir() {
  const auto dir = std::filesystem::temp_directory_path() / ("wvs-plot-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

wvs::Figure sine_figure() {
  // Designated initialisers: GCC 12 gives a false -Wrestrict on std::string = "literal" here.
  wvs::Figure fig{.title = "sin(x) with a_marker", .x_label = "x [rad]", .y_label = "y"};
  wvs::Series s{"sin", {}, {}};
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(0.1 * i);
    s.y.push_back(std::sin(0.1 * i));
  }
  s.y[50] = std::nan("");  // a gap, must not break the plot
  fig.series.push_back(s);
  fig.series.push_back({"", {1.0, 2.0}, {0.5, -0.5}, "points pt 7 ps 2"});
  fig.vertical_lines.push_back({3.14159, "pi"});
  fig.horizontal_lines.push_back({0.5, "it's one half"});  // a quote inside a label
  return fig;
}

std::string first_bytes(const std::filesystem::path& path, std::size_t count) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(count, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(count));
  return bytes;
}

}  // namespace

BOOST_AUTO_TEST_CASE(write_png_writes_a_png_file_with_markers_gaps_and_quotes) {
  const auto path = scratch_dir() / "sub" / "sine.png";
  const auto written = wvs::write_png(path, sine_figure());
  BOOST_TEST(written == path);
  BOOST_REQUIRE(std::filesystem::exists(path));
  BOOST_TEST(first_bytes(path, 4) == std::string("\x89PNG", 4));
  std::filesystem::remove_all(scratch_dir());
}

BOOST_AUTO_TEST_CASE(a_gnuplot_error_in_raw_commands_is_reported_not_swallowed) {
  // run_gnuplot returns what gnuplot said on stderr.
  const std::string said = wvs::run_gnuplot({"set this_is_not_a_gnuplot_command"});
  BOOST_TEST(!said.empty(), "gnuplot's complaint must come back to the caller");
}

BOOST_AUTO_TEST_CASE(figure_validate_names_the_bad_field) {
  auto fig = sine_figure();
  fig.series[1].y.pop_back();
  try {
    fig.validate();
    BOOST_FAIL("a series with fewer y than x must not validate");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "figure.series[1].y");
  }
  wvs::Figure empty;
  BOOST_CHECK_THROW(empty.validate(), wvs::InvalidInput);
  auto bad_range = sine_figure();
  bad_range.x_range = {{2.0, 1.0}};
  try {
    bad_range.validate();
    BOOST_FAIL("an inverted range must not validate");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == "figure.x_range");
  }
}

namespace {
// The colour of a style: the text after "lc rgb '", up to the next quote.
std::string colour_of(const std::string& style) {
  const auto at = style.find("lc rgb '");
  if (at == std::string::npos) return "";
  return style.substr(at + 8, style.find('\'', at + 8) - at - 8);
}
}  // namespace

// Twelve laws (the paper's four, the six of graceful degradation, the comparators) get twelve
// colours; the dash type changes every four series; the `with` clause is kept.
BOOST_AUTO_TEST_CASE(twelve_series_get_twelve_distinct_colours) {
  std::set<std::string> colours;
  for (std::size_t k = 0; k < wvs::kDistinctLineStyles; ++k) {
    const std::string style = wvs::line_style(k, "linespoints lw 2 pt 7");
    BOOST_TEST(style.rfind("linespoints lw 2 pt 7 ", 0) == 0u, style);
    BOOST_TEST(colour_of(style).size() == 7u, style);  // '#rrggbb'
    BOOST_TEST(colour_of(style) != "#ffffff", style);  // not the background
    colours.insert(colour_of(style));
  }
  BOOST_TEST(colours.size() == wvs::kDistinctLineStyles);
  BOOST_TEST(wvs::line_style(0) != wvs::line_style(4));  // same family, other dash type
  // Negative control: the check sees a repeat (the thirteenth series reuses the first colour).
  BOOST_TEST(colour_of(wvs::line_style(wvs::kDistinctLineStyles)) == colour_of(wvs::line_style(0)));
  BOOST_TEST(wvs::line_style(wvs::kDistinctLineStyles) != wvs::line_style(0));  // told apart by its dash
}

BOOST_AUTO_TEST_CASE(the_png_terminal_is_pngcairo_when_this_gnuplot_has_it_else_png) {
  // What this gnuplot offers, asked independently of png_terminal(): gnuplot prints on stderr,
  // which run_gnuplot returns. A png_terminal() that always answered "png" (or a name this gnuplot
  // lacks) fails here; the old check (t is "pngcairo" or "png") held by construction.
  std::string listing = wvs::run_gnuplot({"print GPVAL_TERMINALS"});
  for (char& c : listing)
    if (c == '\n') c = ' ';
  auto offers = [&](const std::string& name) { return (" " + listing + " ").find(" " + name + " ") != std::string::npos; };
  BOOST_REQUIRE_MESSAGE(offers("png") || offers("pngcairo"), "gnuplot lists no PNG terminal: " << listing);
  const std::string& t = wvs::png_terminal();
  BOOST_TEST(offers(t), "png_terminal() = " << t << " is not among " << listing);
  BOOST_TEST(t == (offers("pngcairo") ? "pngcairo" : "png"), "png_terminal() = " << t << ", gnuplot offers " << listing);
}

BOOST_AUTO_TEST_SUITE_END()  // plot_test
