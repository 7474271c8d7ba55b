#include "wvs/tuning/tuning.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "nlopt_status.hpp"
#include "wvs/check.hpp"
#include "wvs/weight.hpp"

namespace wvs {
namespace {

using detail::kInf;
using detail::kNaN;

using detail::require_finite;

void require_open_interval(const char* field, double x, double lo, double hi) {
  if (!(x > lo && x < hi)) {
    throw InvalidInput(field, "a number in (" + detail::to_text(lo) + ", " + detail::to_text(hi) + ")", detail::to_text(x));
  }
}

void require_positive(const char* field, double x) {
  require_finite(field, x);
  if (!(x > 0.0)) throw InvalidInput(field, "a positive number", detail::to_text(x));
}

/// One condition of Eq. (2) in the log-log form: row . (n, m) compared with rhs, where
/// row = (2 ln|d|, -ln P) and rhs = ln(-ln gamma_bound).
struct LogRow {
  double a_n = 0.0;
  double a_m = 0.0;
  double rhs = 0.0;
  double at(double n, double m) const { return a_n * n + a_m * m; }
};

LogRow log_row(const TuningProblem& p, double x, double gamma_bound) {
  const double x_med = 0.5 * (p.x_min + p.x_max);
  const double d = x - x_med;
  const double P = (x - p.x_min) * (p.x_max - x);
  return {2.0 * std::log(std::abs(d)), -std::log(P), std::log(-std::log(gamma_bound))};
}

/// Eq. (2), first line: ln(-ln gamma(x_beta)) <= ln(-ln(1 - alpha)), i.e. row . z <= rhs.
LogRow beta_row(const TuningProblem& p) { return log_row(p, p.x_beta(), 1.0 - p.alpha); }
/// Eq. (2), second line: ln(-ln gamma(x_half_beta)) >= ln(-ln(alpha)), i.e. row . z >= rhs.
LogRow half_beta_row(const TuningProblem& p) { return log_row(p, p.x_half_beta(), p.alpha); }

using Polygon = std::vector<std::pair<double, double>>;

/// Sutherland-Hodgman: keeps the part of `poly` where a_n n + a_m m <= c.
Polygon clip(const Polygon& poly, double a_n, double a_m, double c) {
  Polygon out;
  const std::size_t count = poly.size();
  for (std::size_t i = 0; i < count; ++i) {
    const auto [n0, m0] = poly[i];
    const auto [n1, m1] = poly[(i + 1) % count];
    const double s0 = a_n * n0 + a_m * m0 - c;
    const double s1 = a_n * n1 + a_m * m1 - c;
    if (s0 <= 0.0) out.emplace_back(n0, m0);
    if ((s0 < 0.0 && s1 > 0.0) || (s0 > 0.0 && s1 < 0.0)) {
      const double t = s0 / (s0 - s1);
      out.emplace_back(n0 + t * (n1 - n0), m0 + t * (m1 - m0));
    }
  }
  return out;
}

double polygon_area(const Polygon& poly) {
  double twice = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& [n0, m0] = poly[i];
    const auto& [n1, m1] = poly[(i + 1) % poly.size()];
    twice += n0 * m1 - n1 * m0;
  }
  return 0.5 * twice;
}

/// max over (x_min, x_med) of |gamma'(x)| [1/px]; by symmetry it is the max over the image.
/// A grid finds the bracket, a golden-section search refines it (gamma' >= 0 rises and falls once
/// on the left half for the bells of interest; the grid guards against a second bump).
double max_slope(const TuningProblem& p, double n, double m) {
  const BellShape shape{n, m};
  const double half = 0.5 * p.length();
  const auto slope = [&](double x) { return std::abs(bell(x, p.x_min, p.x_max, shape).derivative); };
  constexpr int kGrid = 512;
  const double h = half / kGrid;
  int best = 0;
  double best_value = -1.0;
  for (int k = 0; k < kGrid; ++k) {
    const double value = slope(p.x_min + (k + 0.5) * h);
    if (value > best_value) {
      best_value = value;
      best = k;
    }
  }
  double lo = p.x_min + std::max(0.5, best - 0.5) * h;
  double hi = p.x_min + std::min(kGrid - 0.5, best + 1.5) * h;
  constexpr double kGolden = 0.6180339887498949;
  double x1 = hi - kGolden * (hi - lo);
  double x2 = lo + kGolden * (hi - lo);
  double f1 = slope(x1);
  double f2 = slope(x2);
  for (int it = 0; it < 80 && hi - lo > 1e-13 * p.length(); ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kGolden * (hi - lo);
      f2 = slope(x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kGolden * (hi - lo);
      f1 = slope(x1);
    }
  }
  return std::max({best_value, f1, f2});
}

/// Width [px] of the band around x_med where gamma >= 1 - alpha. Its left edge solves
/// 2n ln|d| - m ln P = ln(-ln(1 - alpha)), whose left side falls monotonically from +inf at
/// x_min to -inf at x_med (|d| falls, P grows): bisection.
double flat_top_width(const TuningProblem& p, double n, double m) {
  const double x_med = 0.5 * (p.x_min + p.x_max);
  const double rhs = std::log(-std::log(1.0 - p.alpha));
  const auto h = [&](double x) {
    return 2.0 * n * std::log(std::abs(x - x_med)) - m * std::log((x - p.x_min) * (p.x_max - x)) - rhs;
  };
  double lo = p.x_min;  // h > 0
  double hi = x_med;    // h < 0
  for (int it = 0; it < 200 && hi - lo > 1e-13 * p.length(); ++it) {
    const double mid = 0.5 * (lo + hi);
    if (h(mid) > 0.0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double edge = 0.5 * (lo + hi);
  return p.x_min + p.x_max - 2.0 * edge;
}

struct NloptData {
  const TuningProblem* problem;
  TuningObjective objective;
  LogRow row;
  double margin;
};

double nlopt_shape_objective(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  const auto* d = static_cast<const NloptData*>(data);
  if (!grad.empty()) std::fill(grad.begin(), grad.end(), 0.0);  // COBYLA asks for none
  return objective_value(*d->problem, d->objective, z[0], z[1]);
}

/// Eq. (2), first line, as c(z) <= 0: row . z - (rhs - margin).
double nlopt_beta_constraint(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  const auto* d = static_cast<const NloptData*>(data);
  if (!grad.empty()) grad = {d->row.a_n, d->row.a_m};
  return d->row.at(z[0], z[1]) - (d->row.rhs - d->margin);
}

/// Eq. (2), second line, as c(z) <= 0: (rhs + margin) - row . z.
double nlopt_half_beta_constraint(const std::vector<double>& z, std::vector<double>& grad, void* data) {
  const auto* d = static_cast<const NloptData*>(data);
  if (!grad.empty()) grad = {-d->row.a_n, -d->row.a_m};
  return (d->row.rhs + d->margin) - d->row.at(z[0], z[1]);
}

OptimizedPair optimize_continuous(const TuningProblem& p, const TuningOptions& o, const Polygon& feasible) {
  OptimizedPair out;
  out.method = "NLopt LN_COBYLA";
  nlopt::opt opt(nlopt::LN_COBYLA, 2);
  NloptData objective_data{&p, o.objective, {}, 0.0};
  NloptData beta_data{&p, o.objective, beta_row(p), o.constraint_margin};
  NloptData half_beta_data{&p, o.objective, half_beta_row(p), o.constraint_margin};
  opt.set_lower_bounds({o.min_order, o.min_order});
  opt.set_upper_bounds({o.max_order, o.max_order});
  if (o.objective == TuningObjective::gentlest_transition) {
    opt.set_min_objective(nlopt_shape_objective, &objective_data);
  } else {
    opt.set_max_objective(nlopt_shape_objective, &objective_data);
  }
  opt.add_inequality_constraint(nlopt_beta_constraint, &beta_data, 0.0);
  opt.add_inequality_constraint(nlopt_half_beta_constraint, &half_beta_data, 0.0);
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_maxeval(o.max_evaluations);

  // Start at the centroid of the feasible polygon: strictly inside, since the polygon is convex.
  std::vector<double> z{0.0, 0.0};
  for (const auto& [n, m] : feasible) {
    z[0] += n / static_cast<double>(feasible.size());
    z[1] += m / static_cast<double>(feasible.size());
  }
  double value = kNaN;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(z, value);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;  // z holds the last iterate; judged by the check below
  } catch (const nlopt::forced_stop&) {
    result = nlopt::FORCED_STOP;
  } catch (const std::exception& e) {
    result = nlopt::FAILURE;
    out.message = e.what();
  }
  out.n = z[0];
  out.m = z[1];
  out.nlopt_result = static_cast<int>(result);
  out.status = detail::nlopt_name(result);
  out.evaluations = opt.get_numevals();
  out.objective = objective_value(p, o.objective, out.n, out.m);
  const bool ended_normally = result > 0 || result == nlopt::ROUNDOFF_LIMITED;
  const bool feasible_pair = check(p, out.n, out.m).satisfies;
  out.usable = ended_normally && feasible_pair;
  if (out.message.empty()) {
    out.message = !ended_normally ? "NLopt failed" : !feasible_pair ? "NLopt's pair misses Eq. (2)" : "converged";
  }
  return out;
}

OptimizedPair enumerate_integers(const TuningProblem& p, const TuningOptions& o) {
  OptimizedPair out;
  out.method = "integer lattice enumeration";
  out.status = "ENUMERATED";
  const int lo = static_cast<int>(std::ceil(o.min_order));
  const int hi = static_cast<int>(std::floor(o.max_order));
  bool found = false;
  for (int n = lo; n <= hi; ++n) {
    for (int m = lo; m <= hi; ++m) {
      ++out.evaluations;
      if (!check(p, n, m).satisfies) continue;
      ++out.feasible_points;
      const double value = objective_value(p, o.objective, n, m);
      // Strictly better replaces, so ties keep the smallest n, then the smallest m.
      const bool better = o.objective == TuningObjective::gentlest_transition ? value < out.objective
                                                                               : value > out.objective;
      if (!found || better) {
        found = true;
        out.n = n;
        out.m = m;
        out.objective = value;
      }
    }
  }
  if (!found) {
    throw InfeasibleTuning("integer", "an integer pair in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                          "]^2 that satisfies Eq. (2)",
                           "none of the " + std::to_string(out.evaluations) + " lattice points");
  }
  out.usable = true;
  out.message = std::to_string(out.feasible_points) + " of " + std::to_string(out.evaluations) +
                " lattice points satisfy Eq. (2)";
  return out;
}

}  // namespace

void TuningProblem::validate() const {
  require_open_interval("alpha", alpha, 0.0, 0.5);
  require_open_interval("beta", beta, 0.0, 0.5);
  require_finite("x_min", x_min);
  require_finite("x_max", x_max);
  if (!(x_max > x_min)) throw InvalidInput("x_max", "a number > x_min = " + detail::to_text(x_min), detail::to_text(x_max));
}

void TuningOptions::validate() const {
  require_positive("min_order", min_order);
  require_finite("max_order", max_order);
  if (!(max_order > min_order)) {
    throw InvalidInput("max_order", "a number > min_order = " + detail::to_text(min_order), detail::to_text(max_order));
  }
  require_positive("xtol_rel", xtol_rel);
  if (max_evaluations < 1) {
    throw InvalidInput("max_evaluations", "at least 1", std::to_string(max_evaluations));
  }
  require_finite("constraint_margin", constraint_margin);
  if (constraint_margin < 0.0) throw InvalidInput("constraint_margin", "a number >= 0", detail::to_text(constraint_margin));
}

const char* to_string(TuningObjective objective) {
  switch (objective) {
    case TuningObjective::gentlest_transition: return "gentlest_transition";
    case TuningObjective::widest_flat_top: return "widest_flat_top";
  }
  return "unknown";
}

TuningObjective tuning_objective_from_string(const std::string& name) {
  if (name == "gentlest_transition" || name == "gentlest-transition") return TuningObjective::gentlest_transition;
  if (name == "widest_flat_top" || name == "widest-flat-top") return TuningObjective::widest_flat_top;
  throw InvalidInput("objective", "gentlest_transition or widest_flat_top", name);
}

Eq2Check check(const TuningProblem& p, double n, double m) {
  p.validate();
  require_positive("n", n);
  require_positive("m", m);
  const BellShape shape{n, m};
  Eq2Check c;
  c.n = n;
  c.m = m;
  c.x_beta = p.x_beta();
  c.x_half_beta = p.x_half_beta();
  c.x_beta_mirror = p.x_beta_mirror();
  c.x_half_beta_mirror = p.x_half_beta_mirror();
  c.required_at_beta = 1.0 - p.alpha;
  c.required_at_half_beta = p.alpha;
  // Eq. (2)
  c.gamma_at_beta = bell_value(c.x_beta, p.x_min, p.x_max, shape);
  c.gamma_at_half_beta = bell_value(c.x_half_beta, p.x_min, p.x_max, shape);
  // Eq. (3): the mirrored points, equal to Eq. (2) by the symmetry of gamma about x_med.
  c.gamma_at_beta_mirror = bell_value(c.x_beta_mirror, p.x_min, p.x_max, shape);
  c.gamma_at_half_beta_mirror = bell_value(c.x_half_beta_mirror, p.x_min, p.x_max, shape);
  c.margin_beta = c.gamma_at_beta - c.required_at_beta;
  c.margin_half_beta = c.required_at_half_beta - c.gamma_at_half_beta;
  c.margin_beta_mirror = c.gamma_at_beta_mirror - c.required_at_beta;
  c.margin_half_beta_mirror = c.required_at_half_beta - c.gamma_at_half_beta_mirror;
  const double tol = -kEq2RoundingTolerance;
  c.satisfies_eq2 = c.margin_beta >= tol && c.margin_half_beta >= tol;
  c.satisfies_eq3 = c.margin_beta_mirror >= tol && c.margin_half_beta_mirror >= tol;
  c.satisfies = c.satisfies_eq2 && c.satisfies_eq3;
  return c;
}

ExactPair exact_pair(const TuningProblem& p) {
  p.validate();
  // Eq. (2) with equality, logarithms taken twice:
  //   2n ln|d_beta|      - m ln P_beta      = ln(-ln(1 - alpha))
  //   2n ln|d_half_beta| - m ln P_half_beta = ln(-ln(alpha))
  const LogRow r1 = beta_row(p);
  const LogRow r2 = half_beta_row(p);
  const double det = r1.a_n * r2.a_m - r1.a_m * r2.a_n;
  const double scale = std::max({std::abs(r1.a_n * r2.a_m), std::abs(r1.a_m * r2.a_n), 1e-300});
  ExactPair out;
  if (!(std::abs(det) > 1e-12 * scale)) {
    out.n = out.m = kNaN;
    out.message = "the two conditions are parallel in (n, m): no single exact pair";
    return out;
  }
  // Cramer's rule.
  out.n = (r1.rhs * r2.a_m - r1.a_m * r2.rhs) / det;
  out.m = (r1.a_n * r2.rhs - r1.rhs * r2.a_n) / det;
  out.usable = std::isfinite(out.n) && std::isfinite(out.m) && out.n > 0.0 && out.m > 0.0;
  out.message = out.usable ? "both conditions of Eq. (2) met with equality"
                           : "the equality solution is not positive (n = " + detail::to_text(out.n) + ", m = " + detail::to_text(out.m) + ")";
  return out;
}

double objective_value(const TuningProblem& p, TuningObjective objective, double n, double m) {
  switch (objective) {
    case TuningObjective::gentlest_transition: return max_slope(p, n, m);
    case TuningObjective::widest_flat_top: return flat_top_width(p, n, m);
  }
  return kNaN;
}

bool at_least_as_good(TuningObjective objective, double a, double b) {
  return objective == TuningObjective::gentlest_transition ? a <= b : a >= b;
}

EqualOrders equal_orders(const TuningProblem& p) {
  p.validate();
  // With n = m = k: k ln(d^2 / P) compared with the same right-hand sides.
  const LogRow r1 = beta_row(p);
  const LogRow r2 = half_beta_row(p);
  const double s1 = r1.a_n + r1.a_m;  // k s1 <= rhs1
  const double s2 = r2.a_n + r2.a_m;  // k s2 >= rhs2
  double lo = 0.0;
  double hi = kInf;
  bool possible = true;
  if (s1 > 0.0) hi = std::min(hi, r1.rhs / s1);
  else if (s1 < 0.0) lo = std::max(lo, r1.rhs / s1);
  else possible = possible && r1.rhs >= 0.0;
  if (s2 > 0.0) lo = std::max(lo, r2.rhs / s2);
  else if (s2 < 0.0) hi = std::min(hi, r2.rhs / s2);
  else possible = possible && r2.rhs <= 0.0;
  return {lo, hi, possible && lo < hi};
}

Polygon feasible_polygon(const TuningProblem& problem, double lo, double hi) {
  problem.validate();
  // The feasible set in the box: two half-planes of the log-log form of Eq. (2).
  const LogRow r1 = beta_row(problem);
  const LogRow r2 = half_beta_row(problem);
  Polygon poly{{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  poly = clip(poly, r1.a_n, r1.a_m, r1.rhs);
  poly = clip(poly, -r2.a_n, -r2.a_m, -r2.rhs);
  if (poly.size() < 3 || !(polygon_area(poly) > 1e-12 * (hi - lo) * (hi - lo))) return {};
  return poly;
}

TuningResult tune(const TuningProblem& problem, const TuningOptions& options) {
  problem.validate();
  options.validate();
  TuningResult out;
  out.problem = problem;
  out.options = options;
  out.exact = exact_pair(problem);
  out.exact_objective = kNaN;
  if (out.exact.usable) {
    out.exact_check = check(problem, out.exact.n, out.exact.m);
    out.exact_objective = objective_value(problem, options.objective, out.exact.n, out.exact.m);
  }
  out.equal_orders = equal_orders(problem);

  const double lo = options.min_order;
  const double hi = options.max_order;
  const Polygon poly = feasible_polygon(problem, lo, hi);
  if (poly.empty()) {
    throw InfeasibleTuning("max_order",
                           "a box [min_order, max_order]^2 = [" + detail::to_text(lo) + ", " + detail::to_text(hi) +
                               "]^2 that meets the feasible wedge of Eq. (2)",
                           out.exact.usable ? "a box that misses it (its vertex is n = " + detail::to_text(out.exact.n) +
                                                  ", m = " + detail::to_text(out.exact.m) + ")"
                                            : "a box that misses it");
  }
  out.feasible_polygon = poly;

  out.continuous = optimize_continuous(problem, options, poly);
  out.optimized = options.integer ? enumerate_integers(problem, options) : out.continuous;
  out.optimized_check = check(problem, out.optimized.n, out.optimized.m);
  return out;
}

}  // namespace wvs
