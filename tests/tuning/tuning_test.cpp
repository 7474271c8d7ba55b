#include "wvs/tuning/tuning.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <iomanip>
#include <limits>
#include <vector>

#include "wvs/weight.hpp"

BOOST_AUTO_TEST_SUITE(tuning_test)

using wvs::check;
using wvs::TuningObjective;
using wvs::TuningOptions;
using wvs::TuningProblem;

namespace {

TuningProblem problem(double alpha, double beta, double x_min, double x_max) {
  TuningProblem p;
  p.alpha = alpha;
  p.beta = beta;
  p.x_min = x_min;
  p.x_max = x_max;
  return p;
}

/// The paper's case and a few others whose exact pair lies inside the default box [0.5, 20]^2.
std::vector<TuningProblem> cases() {
  return {problem(0.1, 0.2, 0.0, 500.0), problem(0.1, 0.2, 0.0, 640.0), problem(0.05, 0.1, 0.0, 480.0),
          problem(0.2, 0.3, 100.0, 600.0), problem(0.01, 0.02, 0.0, 500.0)};
}

template <typename F>
void expect_invalid(F&& f, const std::string& field) {
  try {
    f();
    BOOST_ERROR("expected wvs::InvalidInput naming " << field << ", nothing was thrown");
  } catch (const wvs::InvalidInput& e) {
    BOOST_TEST(e.field() == field, "named " << e.field() << " (" << e.what() << "), expected " << field);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_exact_pair_meets_both_conditions_of_eq2_with_equality) {
  for (const TuningProblem& p : cases()) {
    const auto exact = wvs::exact_pair(p);
    BOOST_REQUIRE_MESSAGE(exact.usable, exact.message);
    const auto c = check(p, exact.n, exact.m);
    // 1e-12: the 2x2 solve has coefficients ~10-25 and a condition number below 1e3, so the
    // residual of ln(-ln gamma) is ~1e-13 and gamma = exp(-f) moves by gamma f 1e-13 < 1e-13.
    BOOST_TEST(std::abs(c.margin_beta) <= 1e-12, std::setprecision(17) << "gamma(x_beta) = " << c.gamma_at_beta
                                                                        << " vs " << c.required_at_beta
                                                                        << " at alpha = " << p.alpha);
    BOOST_TEST(std::abs(c.margin_half_beta) <= 1e-12, std::setprecision(17)
                                                          << "gamma(x_half_beta) = " << c.gamma_at_half_beta
                                                          << " vs " << c.required_at_half_beta);
    // On the boundary up to rounding, so it reads as meeting Eq. (2) and (3) (kEq2RoundingTolerance).
    BOOST_TEST(c.satisfies, "the exact pair at alpha = " << p.alpha << " reads as missing Eq. (2)");
  }
}

// The rounding allowance does not admit a real miss: the exact pair moved by 1e-6 out of the wedge
// (n down, a wider top at x_half_beta) misses by far more than kEq2RoundingTolerance.
BOOST_AUTO_TEST_CASE(a_pair_just_outside_the_wedge_still_misses_eq2) {
  for (const TuningProblem& p : cases()) {
    const auto exact = wvs::exact_pair(p);
    BOOST_REQUIRE(exact.usable);
    const auto c = check(p, exact.n * (1.0 - 1e-6), exact.m * (1.0 - 1e-6));
    BOOST_TEST(!c.satisfies, "n, m 1e-6 below the exact pair at alpha = " << p.alpha);
    BOOST_TEST(std::min(c.margin_beta, c.margin_half_beta) < -100.0 * wvs::kEq2RoundingTolerance);
  }
}

BOOST_AUTO_TEST_CASE(the_paper_case_has_its_exact_pair_near_n_2_65_m_2_71_not_3_3) {
  const TuningProblem paper;  // alpha = 0.1, beta = 0.2, [0, 500]
  const auto exact = wvs::exact_pair(paper);
  // Independent closed form: the two log-log equations with |d| = 150, 200 and P = 40000, 22500.
  const double a1 = 2 * std::log(150.0), b1 = std::log(40000.0), r1 = std::log(-std::log(0.9));
  const double a2 = 2 * std::log(200.0), b2 = std::log(22500.0), r2 = std::log(-std::log(0.1));
  const double det = -a1 * b2 + b1 * a2;
  const double n = (-r1 * b2 + b1 * r2) / det;
  const double m = (a1 * r2 - r1 * a2) / det;
  // 1e-12: both are the same 2x2 solve in a different order of operations.
  BOOST_TEST(std::abs(exact.n - n) <= 1e-12, exact.n << " vs " << n);
  BOOST_TEST(std::abs(exact.m - m) <= 1e-12, exact.m << " vs " << m);
  BOOST_TEST(std::abs(exact.n - 3.0) > 0.3, "the exact n = " << exact.n << " is not the paper's 3");
}

BOOST_AUTO_TEST_CASE(the_paper_pair_n_m_3_misses_the_first_condition_of_eq2) {
  const TuningProblem paper;
  const auto c = check(paper, 3.0, 3.0);
  // For n = m, -ln gamma = (d^2 / P)^n; at x = 100: d^2 / P = 150^2 / (100 * 400) = 0.5625.
  const double expected_at_beta = std::exp(-std::pow(0.5625, 3.0));
  const double expected_at_half_beta = std::exp(-std::pow(200.0 * 200.0 / (50.0 * 450.0), 3.0));
  // 1e-14: one pow and one exp of numbers of order 1 in both computations.
  BOOST_TEST(std::abs(c.gamma_at_beta - expected_at_beta) <= 1e-14, c.gamma_at_beta << " vs " << expected_at_beta);
  BOOST_TEST(std::abs(c.gamma_at_half_beta - expected_at_half_beta) <= 1e-14,
             c.gamma_at_half_beta << " vs " << expected_at_half_beta);
  BOOST_TEST(c.gamma_at_beta < 0.9, "gamma(100) = " << c.gamma_at_beta);  // 0.837: fails
  BOOST_TEST(c.margin_beta < 0.0);
  BOOST_TEST(c.margin_half_beta > 0.0);  // gamma(50) = 0.0036 <= 0.1: passes
  BOOST_TEST(!c.satisfies_eq2);
  BOOST_TEST(!c.satisfies);
}

BOOST_AUTO_TEST_CASE(equal_orders_pass_from_the_closed_form_bound_on_and_n_m_4_passes) {
  const TuningProblem paper;
  const auto k = wvs::equal_orders(paper);
  BOOST_REQUIRE(k.exists);
  // k ln(0.5625) <= ln(-ln 0.9) binds; k ln(1.778) >= ln(-ln 0.1) gives k >= 1.45 only.
  const double lo = std::log(-std::log(0.9)) / std::log(0.5625);
  BOOST_TEST(std::abs(k.lo - lo) <= 1e-12, k.lo << " vs " << lo);  // same expression, other rounding
  BOOST_TEST(std::isinf(k.hi));
  BOOST_TEST(check(paper, k.lo * (1 + 1e-9), k.lo * (1 + 1e-9)).satisfies);
  BOOST_TEST(!check(paper, k.lo * (1 - 1e-6), k.lo * (1 - 1e-6)).satisfies);
  BOOST_TEST(check(paper, 4.0, 4.0).satisfies);
}

BOOST_AUTO_TEST_CASE(check_margins_are_positive_on_a_passing_pair_and_negative_where_it_fails) {
  const TuningProblem paper;
  const auto pass = check(paper, 4.0, 4.0);
  BOOST_TEST(pass.margin_beta > 0.0);
  BOOST_TEST(pass.margin_half_beta > 0.0);
  BOOST_TEST(pass.margin_beta_mirror > 0.0);
  BOOST_TEST(pass.margin_half_beta_mirror > 0.0);
  BOOST_TEST(pass.satisfies);
  // Too flat a bell: n = m = 1 keeps too much weight at x_half_beta (second condition fails).
  const auto flat = check(paper, 1.0, 1.0);
  BOOST_TEST(flat.margin_half_beta < 0.0, "gamma(50) = " << flat.gamma_at_half_beta);
  BOOST_TEST(!flat.satisfies);
  // Unbalanced degrees: n = 6, m = 3 is far too low everywhere (numerator dominates).
  const auto low = check(paper, 6.0, 3.0);
  BOOST_TEST(low.margin_beta < 0.0, "gamma(100) = " << low.gamma_at_beta);
  BOOST_TEST(!low.satisfies);
}

BOOST_AUTO_TEST_CASE(eq3_gives_the_values_of_eq2_by_symmetry) {
  for (const TuningProblem& p : cases()) {
    for (const auto& [n, m] : std::vector<std::pair<double, double>>{{3, 3}, {2.5, 2.9}, {7, 8}, {1, 1.5}}) {
      const auto c = check(p, n, m);
      // 1e-12: the mirrored abscissae agree up to an ulp of x_max (~1e-13 px) and |gamma'| < 1/px.
      BOOST_TEST(std::abs(c.gamma_at_beta - c.gamma_at_beta_mirror) <= 1e-12,
                 c.gamma_at_beta << " vs " << c.gamma_at_beta_mirror << " at n = " << n << ", m = " << m);
      BOOST_TEST(std::abs(c.gamma_at_half_beta - c.gamma_at_half_beta_mirror) <= 1e-12,
                 c.gamma_at_half_beta << " vs " << c.gamma_at_half_beta_mirror);
      BOOST_TEST(c.satisfies_eq2 == c.satisfies_eq3);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_optimized_pair_satisfies_eq2_and_is_at_least_as_good_as_the_exact_pair) {
  for (const TuningObjective objective : {TuningObjective::gentlest_transition, TuningObjective::widest_flat_top}) {
    for (const TuningProblem& p : cases()) {
      TuningOptions options;
      options.objective = objective;
      const auto r = wvs::tune(p, options);
      BOOST_TEST(r.optimized.usable, r.optimized.status << ": " << r.optimized.message);
      BOOST_TEST(r.optimized_check.satisfies, "n = " << r.optimized.n << ", m = " << r.optimized.m);
      BOOST_TEST(r.optimized.n >= options.min_order);
      BOOST_TEST(r.optimized.m <= options.max_order);
      // 1e-7 relative: the optimum keeps a 1e-9 log-log margin off the boundary that the exact pair
      // sits on, which moves the objective by ~1e-9 relative; the rest is COBYLA's xtol 1e-10.
      const double slack = 1e-7 * std::abs(r.exact_objective);
      const double shifted = objective == TuningObjective::gentlest_transition ? r.optimized.objective - slack
                                                                               : r.optimized.objective + slack;
      BOOST_TEST(wvs::at_least_as_good(objective, shifted, r.exact_objective),
                 to_string(objective) << ": optimized " << r.optimized.objective << " vs exact " << r.exact_objective);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_gentlest_bell_is_the_exact_pair_so_the_two_answers_cross_check) {
  for (const TuningProblem& p : cases()) {
    const auto r = wvs::tune(p);
    // 1e-5 relative: COBYLA stops at xtol_rel = 1e-10 on a vertex that both constraints pin, but
    // the 1e-9 margin moves the optimum off it by ~1e-9 / |det| of the log-log system.
    BOOST_TEST(std::abs(r.optimized.n - r.exact.n) <= 1e-5 * r.exact.n, r.optimized.n << " vs " << r.exact.n);
    BOOST_TEST(std::abs(r.optimized.m - r.exact.m) <= 1e-5 * r.exact.m, r.optimized.m << " vs " << r.exact.m);
  }
}

BOOST_AUTO_TEST_CASE(the_widest_flat_top_of_the_exact_pair_ends_exactly_at_x_beta) {
  for (const TuningProblem& p : cases()) {
    const auto exact = wvs::exact_pair(p);
    const double width = wvs::objective_value(p, TuningObjective::widest_flat_top, exact.n, exact.m);
    const double expected = p.x_beta_mirror() - p.x_beta();
    // 1e-6 px: the bisection stops at 1e-13 L; the exact pair meets gamma(x_beta) = 1 - alpha to
    // 1e-13, which moves the edge by 1e-13 / |gamma'| < 1e-9 px.
    BOOST_TEST(std::abs(width - expected) <= 1e-6, width << " vs " << expected);
  }
}

BOOST_AUTO_TEST_CASE(the_gentlest_objective_is_the_largest_central_difference_slope) {
  const TuningProblem p = problem(0.1, 0.2, 0.0, 500.0);
  for (const auto& [n, m] : std::vector<std::pair<double, double>>{{2.646, 2.715}, {4, 4}, {12, 13}}) {
    const wvs::BellShape shape{n, m};
    const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * p.length();
    double brute = 0.0;
    for (int k = 1; k < 100000; ++k) {
      const double x = p.x_min + p.length() * k / 100000.0;
      const double slope = (wvs::bell_value(x + h, p.x_min, p.x_max, shape) -
                            wvs::bell_value(x - h, p.x_min, p.x_max, shape)) /
                           (2 * h);
      brute = std::max(brute, std::abs(slope));
    }
    const double value = wvs::objective_value(p, TuningObjective::gentlest_transition, n, m);
    // 1e-5 relative: a 0.005 px grid misses the peak by (0.0025 px)^2 |gamma'''| / 2 ~ 1e-6 of it,
    // and the central difference's error is h^2 |gamma'''| / 6 ~ 1e-8.
    BOOST_TEST(std::abs(value - brute) <= 1e-5 * brute, value << " vs brute force " << brute);
    BOOST_TEST(value >= brute * (1 - 1e-9), "the refined max cannot be below a sampled value");
  }
}

BOOST_AUTO_TEST_CASE(the_integer_option_gives_integers_that_satisfy_eq2) {
  for (const TuningProblem& p : cases()) {
    TuningOptions options;
    options.integer = true;
    const auto r = wvs::tune(p, options);
    BOOST_TEST(r.optimized.n == std::round(r.optimized.n));
    BOOST_TEST(r.optimized.m == std::round(r.optimized.m));
    BOOST_TEST(r.optimized_check.satisfies, "n = " << r.optimized.n << ", m = " << r.optimized.m);
    BOOST_TEST(r.optimized.feasible_points >= 1);
    // The continuous optimum is a relaxation: no integer pair beats it (1e-7: as above).
    BOOST_TEST(r.continuous.objective <= r.optimized.objective * (1 + 1e-7),
               "continuous " << r.continuous.objective << " vs integer " << r.optimized.objective);
  }
  // The paper's case: the gentlest integer pair is n = m = 4, the first integer above 3.91.
  TuningOptions options;
  options.integer = true;
  const auto paper = wvs::tune(TuningProblem{}, options);
  BOOST_TEST(paper.optimized.n == 4.0);
  BOOST_TEST(paper.optimized.m == 4.0);
}

BOOST_AUTO_TEST_CASE(an_integer_request_with_no_feasible_lattice_point_is_reported) {
  // In [1, 3]^2 the wedge of the paper's case holds its vertex (2.65, 2.71) but no integer point.
  TuningOptions options;
  options.integer = true;
  options.max_order = 3.0;
  BOOST_CHECK_THROW(wvs::tune(TuningProblem{}, options), wvs::InfeasibleTuning);
  expect_invalid([&] { wvs::tune(TuningProblem{}, options); }, "integer");
  options.integer = false;  // the real-valued request still has an answer
  BOOST_TEST(wvs::tune(TuningProblem{}, options).optimized_check.satisfies);
  // A box that misses the wedge entirely.
  options.min_order = 0.5;
  options.max_order = 2.0;
  expect_invalid([&] { wvs::tune(TuningProblem{}, options); }, "max_order");
}

BOOST_AUTO_TEST_CASE(unequal_orders_depend_on_the_pixel_range_equal_orders_do_not) {
  const auto small = problem(0.1, 0.2, 0.0, 500.0);
  const auto large = problem(0.1, 0.2, 0.0, 5000.0);
  const auto a = wvs::exact_pair(small);
  const auto b = wvs::exact_pair(large);
  BOOST_TEST(std::abs(a.n - b.n) > 1e-3, a.n << " vs " << b.n);  // 2.646 vs 2.657
  const auto c_small = check(small, 4.0, 4.0);
  const auto c_large = check(large, 4.0, 4.0);
  // 1e-12: the same d^2 / P up to rounding.
  BOOST_TEST(std::abs(c_small.gamma_at_beta - c_large.gamma_at_beta) <= 1e-12);
  BOOST_TEST(std::abs(c_small.gamma_at_half_beta - c_large.gamma_at_half_beta) <= 1e-12);
  const auto u_small = check(small, a.n, a.m);
  const auto u_large = check(large, a.n, a.m);
  BOOST_TEST(std::abs(u_small.gamma_at_beta - u_large.gamma_at_beta) > 1e-3,
             u_small.gamma_at_beta << " vs " << u_large.gamma_at_beta);
}

BOOST_AUTO_TEST_CASE(bad_input_throws_naming_the_field) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { problem(0.0, 0.2, 0, 500).validate(); }, "alpha");
  expect_invalid([&] { problem(0.5, 0.2, 0, 500).validate(); }, "alpha");
  expect_invalid([&] { problem(nan, 0.2, 0, 500).validate(); }, "alpha");
  expect_invalid([&] { problem(0.1, 0.5, 0, 500).validate(); }, "beta");
  expect_invalid([&] { problem(0.1, -0.1, 0, 500).validate(); }, "beta");
  expect_invalid([&] { problem(0.1, nan, 0, 500).validate(); }, "beta");
  expect_invalid([&] { problem(0.1, 0.2, 500, 500).validate(); }, "x_max");
  expect_invalid([&] { problem(0.1, 0.2, 600, 500).validate(); }, "x_max");
  expect_invalid([&] { problem(0.1, 0.2, nan, 500).validate(); }, "x_min");
  expect_invalid([&] { problem(0.1, 0.2, 0, nan).validate(); }, "x_max");
  expect_invalid([&] { wvs::tune(problem(0.6, 0.2, 0, 500)); }, "alpha");
  expect_invalid([&] { check(TuningProblem{}, 0.0, 3.0); }, "n");
  expect_invalid([&] { check(TuningProblem{}, 3.0, nan); }, "m");
  TuningOptions o;
  o.max_order = 0.4;
  expect_invalid([&] { o.validate(); }, "max_order");
  o = {};
  o.min_order = 0.0;
  expect_invalid([&] { o.validate(); }, "min_order");
  o = {};
  o.max_evaluations = 0;
  expect_invalid([&] { o.validate(); }, "max_evaluations");
  expect_invalid([&] { wvs::tuning_objective_from_string("fastest"); }, "objective");
}

BOOST_AUTO_TEST_CASE(the_feasible_polygon_holds_passing_pairs_and_is_empty_for_a_box_that_misses_the_wedge) {
  for (const TuningProblem& p : cases()) {
    const auto poly = wvs::feasible_polygon(p, 0.5, 20.0);
    BOOST_REQUIRE(poly.size() >= 3);
    double n = 0.0, m = 0.0;
    for (const auto& [vn, vm] : poly) {
      n += vn / static_cast<double>(poly.size());
      m += vm / static_cast<double>(poly.size());
    }
    BOOST_TEST(check(p, n, m).satisfies, "centroid n = " << n << ", m = " << m);
    const auto exact = wvs::exact_pair(p);
    // Far from the wedge on either side: too steep in n, too steep in m.
    BOOST_TEST(!check(p, exact.n + 2.0, exact.m).satisfies);
    BOOST_TEST(!check(p, exact.n, exact.m + 2.0).satisfies);
  }
  BOOST_TEST(wvs::feasible_polygon(TuningProblem{}, 0.5, 2.0).empty());
}

BOOST_AUTO_TEST_CASE(no_sampled_feasible_pair_is_gentler_than_the_exact_pair) {
  const TuningProblem paper;
  const auto exact = wvs::exact_pair(paper);
  const double best = wvs::objective_value(paper, TuningObjective::gentlest_transition, exact.n, exact.m);
  const auto poly = wvs::feasible_polygon(paper, 0.5, 8.0);
  BOOST_REQUIRE(poly.size() >= 3);
  // Deterministic pseudo-random convex combinations of the polygon's vertices (convex region).
  unsigned state = 12345u;
  const auto uniform = [&] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / 16777216.0;
  };
  int sampled = 0;
  for (int k = 0; k < 200; ++k) {
    double n = 0.0, m = 0.0, total = 0.0;
    for (const auto& [vn, vm] : poly) {
      const double w = -std::log(1.0 - uniform());  // exponential weights: a Dirichlet(1) mix
      n += w * vn;
      m += w * vm;
      total += w;
    }
    n /= total;
    m /= total;
    if (!check(paper, n, m).satisfies) continue;  // rounding at the edge
    ++sampled;
    const double value = wvs::objective_value(paper, TuningObjective::gentlest_transition, n, m);
    BOOST_TEST(value >= best, "n = " << n << ", m = " << m << ": " << value << " < exact " << best);
  }
  // And a fine grid next to the vertex, where the wedge is narrowest.
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) {
      const double n = exact.n + 0.005 * i;
      const double m = exact.m + 0.005 * j;
      if (!check(paper, n, m).satisfies) continue;
      ++sampled;
      const double value = wvs::objective_value(paper, TuningObjective::gentlest_transition, n, m);
      BOOST_TEST(value >= best, "n = " << n << ", m = " << m << ": " << value << " < exact " << best);
    }
  }
  BOOST_TEST(sampled > 250, sampled << " feasible samples");
}

BOOST_AUTO_TEST_SUITE_END()  // tuning_test
