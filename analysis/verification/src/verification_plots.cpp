#include "wvs/verification/verification_plots.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "wvs/errors.hpp"
#include "wvs/io/plot.hpp"

namespace wvs {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::vector<std::filesystem::path> write_verification_plots(const Verification& v, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InvalidInput(dir.string(), "a folder that can be created", error.message());
  std::vector<std::filesystem::path> files;
  auto series_of = [&](auto value) {
    std::vector<Series> series;
    for (const LawVerification& lv : v.laws) {
      Series s;
      s.label = std::string(law_name(lv.kind));
      for (const StepCheck& c : lv.steps) {
        s.x.push_back(c.t);
        const double y = value(c);
        s.y.push_back(std::isfinite(y) ? y : kNaN);
      }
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
    if (threshold) fig.horizontal_lines.push_back({*threshold, "threshold"});
    files.push_back(write_png(dir / file, fig));
  };
  plot("closed-loop-eigenvalue.png", "lambda_min of sym(C W L (C W L-hat)^-1)", "lambda_min",
       series_of([](const StepCheck& c) { return c.closed_loop_min_eigenvalue; }), v.thresholds.min_eigenvalue, false);
  plot("paper-eigenvalue.png", "lambda_min of sym(C* W L), C* = (W* L*)^+", "lambda_min",
       series_of([](const StepCheck& c) { return c.paper_min_eigenvalue; }), v.thresholds.min_eigenvalue, false);
  // Log scale: zero ratios (unweighted laws, no error) are sent as gaps.
  plot("wdot-ratio.png", "|(C W L)^-1 C W-dot (s - s*)| / |v|", "ratio",
       series_of([](const StepCheck& c) { return c.wdot_ratio > 0.0 ? c.wdot_ratio : kNaN; }),
       v.thresholds.max_wdot_ratio > 0.0 ? std::optional<double>(v.thresholds.max_wdot_ratio) : std::nullopt, true);
  std::vector<Series> gaps;
  for (const LawVerification& lv : v.laws)
    if (lv.exact && !lv.exact->t.empty()) gaps.push_back({std::string(law_name(lv.kind)), lv.exact->t, lv.exact->gap});
  plot("exact-law-gap.png", "|v (Eq. 8) - v (Eq. 9)|", "|dv| [m/s, rad/s]", std::move(gaps), std::nullopt, false);
  return files;
}

}  // namespace wvs
