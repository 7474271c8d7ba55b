// Proposition 12: the paper's n = m = 3 for alpha = 0.1, beta = 0.2 on a 500-pixel image, checked
// against its own Eq. (2). It does not hold as printed.
#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "propositions.hpp"
#include "wvs/tuning/tuning.hpp"

namespace wvs::proofs {

Proposition paper_orders_meet_eq2() {
  Proposition p;
  p.title = "n = m = 3 for alpha = 0.1, beta = 0.2 (500 px)";
  p.equation = "Sec. III-A, Eq. (2)";
  p.claim = "for x_min = 0, x_max = 500, alpha = 0.1 and beta = 0.2, n and m will be 3";
  p.method = "closed form: Eq. (2) evaluated at n = m = 3 (wvs::check), plus the exact pair and the n = m range";
  p.measure = "min of the two margins of Eq. (2) at n = m = 3";
  p.comparison = Comparison::kAtLeast;
  p.bound = 0.0;
  p.expectation = Expectation::kFailsAsPrinted;
  const TuningProblem problem;  // the paper's case
  const Eq2Check c = check(problem, 3.0, 3.0);
  p.worst = std::min(c.margin_beta, c.margin_half_beta);
  p.inputs = "alpha = 0.1, beta = 0.2, [0, 500] px, n = m = 3";
  p.notes.push_back("gamma(100 px) = " + fmt(c.gamma_at_beta) + " (Eq. (2) asks >= 0.9), gamma(50 px) = " +
                    fmt(c.gamma_at_half_beta) + " (asks <= 0.1).");
  const EqualOrders k = equal_orders(problem);
  if (k.exists) p.notes.push_back("The pairs n = m = k that satisfy Eq. (2): k in [" + fmt(k.lo) + ", " + fmt(k.hi) +
                                  "]; the smallest integer is k = 4 (gamma(100) = " +
                                  fmt(check(problem, 4.0, 4.0).gamma_at_beta) + ").");
  const ExactPair exact = exact_pair(problem);
  if (exact.usable) p.notes.push_back("Both conditions with equality: n = " + fmt(exact.n) + ", m = " + fmt(exact.m) + ".");
  return p;
}

}  // namespace wvs::proofs
