// Proposition 2: gamma is in [0, 1], increasing on (x_min, x_med], decreasing after; hence Eq. (2)
// at its two points bounds gamma on whole bands. Certified with interval arithmetic.
#include <algorithm>
#include <boost/numeric/interval.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "propositions.hpp"
#include "wvs/tuning/tuning.hpp"
#include "wvs/weight.hpp"

namespace wvs::proofs {
namespace {

// Boost.Interval with outward rounding of + - * / and integer powers (the FPU rounding mode is
// switched for each operation), so every enclosure below is rigorous. exp is not part of it: its
// result is widened by 4 ulps (glibc's exp is correct to within 1 ulp).
using Interval = boost::numeric::interval<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

struct Band {
  double lo, hi;
  bool central;  // true: gamma >= 1 - alpha is to be certified; false: gamma <= alpha
};

struct BandResult {
  double worst_margin = std::numeric_limits<double>::infinity();  // certified lower bound
  long intervals = 0;
  long enclosure_misses = 0;  // wvs::bell outside the enclosure at a midpoint
};

// Certified margin of the band on [a, b]: for the central band a lower bound of
// gamma - (1 - alpha); for an outer band a lower bound of alpha - gamma.
double interval_margin(double a, double b, const TuningProblem& pr, int n, int m, bool central,
                       const BellShape& shape, long& misses) {
  const Interval X(a, b);
  const Interval D = X - pr.x_min - (pr.x_max - pr.x_min) / Interval(2.0);
  const Interval P = (X - pr.x_min) * (pr.x_max - X);
  const Interval D2 = boost::numeric::square(D);
  const double mid = 0.5 * (a + b);
  const double g = bell_value(mid, pr.x_min, pr.x_max, shape);
  if (central) {
    // P > 0 on the central band: f = D2^n / P^m.
    const Interval F = boost::numeric::pow(D2, n) / boost::numeric::pow(P, m);
    const double gamma_lo = std::exp(-boost::numeric::upper(F)) * (1.0 - 4.0 * kEps);
    const double gamma_hi = std::exp(-boost::numeric::lower(F)) * (1.0 + 4.0 * kEps);
    if (g < gamma_lo || g > gamma_hi) ++misses;
    return gamma_lo - (1.0 - pr.alpha);
  }
  // D2 > 0 on the outer bands, P may reach 0 at the border: bound 1/f = P^m / D2^n instead.
  const Interval R = boost::numeric::pow(P, m) / boost::numeric::pow(D2, n);
  const double r_hi = boost::numeric::upper(R);
  const double f_lo = r_hi > 0.0 ? (1.0 / r_hi) * (1.0 - 2.0 * kEps) : std::numeric_limits<double>::infinity();
  const double gamma_hi = std::exp(-f_lo) * (1.0 + 4.0 * kEps);
  if (g > gamma_hi) ++misses;
  return pr.alpha - gamma_hi;
}

BandResult certify(const Band& band, const TuningProblem& pr, int n, int m) {
  const BellShape shape{static_cast<double>(n), static_cast<double>(m)};
  BandResult result;
  const int pieces = 128;
  const double min_width = 1e-9 * pr.length();
  struct Piece {
    double a, b;
  };
  std::vector<Piece> stack;
  for (int k = pieces - 1; k >= 0; --k) {
    const double a = band.lo + (band.hi - band.lo) * k / pieces;
    const double b = k + 1 == pieces ? band.hi : band.lo + (band.hi - band.lo) * (k + 1) / pieces;
    stack.push_back({a, b});
  }
  while (!stack.empty()) {
    const Piece piece = stack.back();
    stack.pop_back();
    const double margin = interval_margin(piece.a, piece.b, pr, n, m, band.central, shape, result.enclosure_misses);
    ++result.intervals;
    if (margin < 0.0 && piece.b - piece.a > min_width) {  // not certified yet: bisect
      const double c = 0.5 * (piece.a + piece.b);
      stack.push_back({c, piece.b});
      stack.push_back({piece.a, c});
      continue;
    }
    result.worst_margin = std::min(result.worst_margin, margin);
  }
  return result;
}

}  // namespace

Proposition bands_of_the_bell() {
  Proposition p;
  p.title = "Eq. (2) bounds gamma on whole bands";
  p.equation = "Sec. III-A, Eq. (2)";
  p.claim = "gamma in [0, 1], increasing on (x_min, x_med] and decreasing after, so the two conditions of Eq. (2) give "
            "gamma >= 1 - alpha on [x_min + beta L, x_max - beta L] and gamma <= alpha on [x_min, x_min + beta/2 L] and "
            "[x_max - beta/2 L, x_max]";
  p.method = "interval arithmetic (Boost.Interval, outward rounding; exp widened by 4 ulps), adaptive bisection; "
             "monotonicity in closed form";
  p.measure = "certified min over the bands of gamma - (1 - alpha) (central) and alpha - gamma (outer)";
  p.comparison = Comparison::kAtLeast;
  p.bound = 0.0;

  double worst = std::numeric_limits<double>::infinity();
  long pairs = 0, skipped_tight = 0, intervals = 0, misses = 0;
  double paper_central = 0.0, paper_outer = 0.0;
  const double alphas[] = {0.05, 0.1, 0.2, 0.3, 0.45};
  const double betas[] = {0.05, 0.1, 0.2, 0.3, 0.45};
  for (double alpha : alphas) {
    for (double beta : betas) {
      TuningProblem pr;
      pr.alpha = alpha;
      pr.beta = beta;
      for (int n = 1; n <= 10; ++n) {
        for (int m = 1; m <= 10; ++m) {
          const Eq2Check c = check(pr, n, m);
          if (!c.satisfies_eq2) continue;
          // A pair that meets Eq. (2) by less than 1e-9 would need the bisection below the rounding
          // of the endpoints; it is left out (and counted).
          if (std::min(c.margin_beta, c.margin_half_beta) < 1e-9) {
            ++skipped_tight;
            continue;
          }
          ++pairs;
          const Band bands[] = {{pr.x_beta(), pr.x_beta_mirror(), true},
                                {pr.x_min, pr.x_half_beta(), false},
                                {pr.x_half_beta_mirror(), pr.x_max, false}};
          double central = 0.0, outer = std::numeric_limits<double>::infinity();
          for (const Band& band : bands) {
            const BandResult r = certify(band, pr, n, m);
            intervals += r.intervals;
            misses += r.enclosure_misses;
            worst = std::min(worst, r.worst_margin);
            if (band.central) central = r.worst_margin;
            else outer = std::min(outer, r.worst_margin);
          }
          if (alpha == 0.1 && beta == 0.2 && n == 4 && m == 4) {
            paper_central = central;
            paper_outer = outer;
          }
        }
      }
    }
  }
  p.worst = misses == 0 ? worst : -1.0;
  std::ostringstream in;
  in << "alpha, beta in {0.05, 0.1, 0.2, 0.3, 0.45}^2, integer n, m in 1..10 on [0, 500] px: the " << pairs
     << " pairs that satisfy Eq. (2) (" << skipped_tight << " left out with an Eq. (2) margin below 1e-9); "
     << intervals << " interval evaluations";
  p.inputs = in.str();
  std::ostringstream paper;
  paper << "alpha = 0.1, beta = 0.2, n = m = 4 (the scenarios' shape): certified gamma >= 0.9 + " << paper_central
        << " on [100, 400] px, gamma <= " << 0.1 - paper_outer << " on [0, 50] and [450, 500] px.";
  p.notes.push_back(paper.str());
  p.notes.push_back("Reason: gamma = exp(-f), f = |d|^{2n} / P^m >= 0, so 0 < gamma <= 1 (gamma = 0 at the border by "
                    "definition); on x < x_med, |d| decreases and P = (x - x_min)(x_max - x) increases with x, so f "
                    "decreases and gamma increases (and symmetrically after x_med). The interval check does not use "
                    "this: it encloses f on every piece of each band.");
  std::ostringstream m;
  m << "wvs::bell at the midpoint of every piece lies in the interval enclosure: " << misses << " misses.";
  p.notes.push_back(m.str());
  return p;
}

}  // namespace wvs::proofs
