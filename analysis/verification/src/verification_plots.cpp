#include "wvs/verification/verification_plots.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"

namespace wvs {
namespace {

using detail::kNaN;

}  // namespace

std::vector<std::filesystem::path> write_verification_plots(const Verification& v, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  std::vector<std::filesystem::path> files;
  // One series per law, its colour and dash type by its place in the scenario's list. On a log
  // axis (`positive_only`) a value <= 0 cannot be drawn: it is a gap, and the legend says how many
  // steps it holds (every step: the law is listed, nothing drawn).
  auto series_of = [&](auto value, bool positive_only = false) {
    std::vector<Series> series;
    for (std::size_t l = 0; l < v.laws.size(); ++l) {
      const LawVerification& lv = v.laws[l];
      Series s;
      s.label = std::string(law_name(lv.kind));
      s.style = line_style(l);
      std::size_t zeros = 0;
      for (const StepCheck& c : lv.steps) {
        s.x.push_back(c.t);
        const double y = value(c);
        if (positive_only && std::isfinite(y) && y <= 0.0) ++zeros;
        s.y.push_back(std::isfinite(y) && (!positive_only || y > 0.0) ? y : kNaN);
      }
      if (zeros == s.x.size() && zeros > 0)
        s.label += ": 0 at every step (not drawn on the log axis)";
      else if (zeros > 0)
        s.label += ": 0 at " + std::to_string(zeros) + " of " + std::to_string(s.x.size()) + " steps (gaps)";
      if (!s.x.empty()) series.push_back(std::move(s));
    }
    return series;
  };
  auto plot = [&](const std::string& file, const std::string& title, const std::string& y_label,
                  std::vector<Series> series, std::optional<double> threshold, bool log_y) {
    if (series.empty()) return;
    Figure fig;
    fig.title = v.scenario + ": " + title;
    fig.x_label = "t [s]";
    fig.y_label = y_label;
    fig.series = std::move(series);
    fig.log_y = log_y;
    fig.commands.push_back("set key outside right top");
    fig.width_px = 1200;
    if (threshold) fig.horizontal_lines.push_back({*threshold, "threshold"});
    files.push_back(write_png(dir / file, fig));
  };
  plot("closed-loop-eigenvalue.png", "lambda_min of sym(C W L (C W L-hat)^-1)", "lambda_min",
       series_of([](const StepCheck& c) { return c.closed_loop_min_eigenvalue; }), v.thresholds.min_eigenvalue, false);
  plot("paper-eigenvalue.png", "lambda_min of sym(C* W L), C* = (W* L*)^+", "lambda_min",
       series_of([](const StepCheck& c) { return c.paper_min_eigenvalue; }), v.thresholds.min_eigenvalue, false);
  // Log scale: zero ratios (the unweighted laws' W-dot is 0) are gaps, said in the legend.
  plot("wdot-ratio.png", "|(C W L)^-1 C W-dot (s - s*)| / |v|", "ratio",
       series_of([](const StepCheck& c) { return c.wdot_ratio; }, true),
       v.thresholds.max_wdot_ratio > 0.0 ? std::optional<double>(v.thresholds.max_wdot_ratio) : std::nullopt, true);
  // Eq. (8) against Eq. (9): translation and rotation on axes of their own (m/s, rad/s).
  auto gaps_of = [&](std::vector<double> ExactLawComparison::*part) {
    std::vector<Series> gaps;
    for (std::size_t l = 0; l < v.laws.size(); ++l) {
      const LawVerification& lv = v.laws[l];
      if (lv.exact && !lv.exact->t.empty())
        gaps.push_back({std::string(law_name(lv.kind)), lv.exact->t, (*lv.exact).*part, line_style(l)});
    }
    return gaps;
  };
  plot("exact-law-gap-translation.png", "translation of v (Eq. 8) - v (Eq. 9)", "|d(vx, vy, vz)| [m/s]",
       gaps_of(&ExactLawComparison::translation_gap), std::nullopt, false);
  plot("exact-law-gap-rotation.png", "rotation of v (Eq. 8) - v (Eq. 9)", "|d(wx, wy, wz)| [rad/s]",
       gaps_of(&ExactLawComparison::rotation_gap), std::nullopt, false);
  return files;
}

}  // namespace wvs
