// Proposition 1: Eq. (2) implies Eq. (3), by the symmetry of gamma about x_med.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "propositions.hpp"
#include "wvs/tuning/tuning.hpp"
#include "wvs/weight.hpp"

namespace wvs::proofs {

Proposition symmetry_of_the_bell() {
  Proposition p;
  p.title = "Eq. (2) implies Eq. (3)";
  p.equation = "Eq. (2)-(3)";
  p.claim = "if gamma(x_min + beta L) >= 1 - alpha and gamma(x_min + beta/2 L) <= alpha, then the same holds at "
            "x_max - beta L and x_max - beta/2 L";
  p.method = "closed form (symmetry) + exhaustive grid";
  p.measure = "max |gamma(x_med + d) - gamma(x_med - d)| and Eq. (3) violations after Eq. (2)";
  p.comparison = Comparison::kAtMost;
  // The mirror points are computed in floating point (x_max - beta L against x_min + beta L): they
  // agree to an ulp of x (6e-14 px at 400 px), and |gamma'| < 0.1 / px, plus the ulps of exp.
  p.bound = 1e-13;

  const int grid = 24;  // alpha, beta in (0, 0.5)
  double worst_defect = 0.0;
  long checked = 0, eq2 = 0, eq3_violations = 0;
  double worst_eq3_violation = 0.0;
  for (int ia = 1; ia <= grid; ++ia) {
    for (int ib = 1; ib <= grid; ++ib) {
      TuningProblem problem;
      problem.alpha = 0.5 * ia / (grid + 1);
      problem.beta = 0.5 * ib / (grid + 1);
      for (int in = 1; in <= 16; ++in) {
        for (int im = 1; im <= 16; ++im) {
          const double n = 0.5 * in, m = 0.5 * im;
          const Eq2Check c = check(problem, n, m);
          ++checked;
          worst_defect = std::max({worst_defect, std::abs(c.gamma_at_beta - c.gamma_at_beta_mirror),
                                   std::abs(c.gamma_at_half_beta - c.gamma_at_half_beta_mirror)});
          if (c.satisfies_eq2) {
            ++eq2;
            if (!c.satisfies_eq3) {
              ++eq3_violations;
              worst_eq3_violation = std::max(worst_eq3_violation, -std::min(c.margin_beta_mirror, c.margin_half_beta_mirror));
            }
          }
        }
      }
    }
  }
  // The symmetry itself at arbitrary points, for a few shapes.
  const BellShape shapes[] = {{1.0, 1.0}, {3.0, 3.0}, {4.0, 4.0}, {2.5, 4.5}, {7.0, 2.0}};
  for (const BellShape& shape : shapes) {
    for (int k = 1; k < 250; ++k) {
      const double d = static_cast<double>(k);
      worst_defect = std::max(worst_defect, std::abs(bell_value(250.0 + d, 0.0, 500.0, shape) -
                                                     bell_value(250.0 - d, 0.0, 500.0, shape)));
    }
  }
  // An Eq. (3) violation after Eq. (2) counts as a defect of its own size.
  p.worst = std::max(worst_defect, worst_eq3_violation);
  std::ostringstream in;
  in << grid << " x " << grid << " (alpha, beta) in (0, 0.5)^2 times n, m in {0.5, 1, ..., 8}^2 on [0, 500] px ("
     << checked << " pairs, " << eq2 << " satisfy Eq. (2)); plus |d| = 1..249 px for 5 shapes";
  p.inputs = in.str();
  p.notes.push_back("Reason: with d = x - x_med and P = (x - x_min)(x_max - x), the map x -> x_min + x_max - x sends d to "
                    "-d and leaves P unchanged, so -ln gamma = |d|^{2n} / P^m is even in d; x_max - beta L and "
                    "x_max - beta/2 L are the mirrors of the two points of Eq. (2).");
  std::ostringstream v;
  v << "Pairs that satisfy Eq. (2) but not Eq. (3): " << eq3_violations << " of " << eq2 << ".";
  p.notes.push_back(v.str());
  return p;
}

}  // namespace wvs::proofs
