// Proposition 9: the positivity condition C W L > 0 (after Eq. 9) of the constant-L image-based law
// around the reference: the largest box of pose perturbations in which it is certified, by interval
// arithmetic and branch and bound (proofs/positivity_box.hpp).
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "common.hpp"
#include "positivity_box.hpp"
#include "propositions.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/io/scenario_yaml.hpp"

namespace wvs::proofs {
namespace {

namespace pb = positivity;

// The search: box sizes s on a grid of kStep (cm and degrees), in [0, kLargest]; each box gets
// the budget below. A certified box needs ~640 sub-boxes at s = 4, ~3900 at s = 5, ~8900 at 5.5
// and ~23000 at 6 (~220 us each in Release): with this grid and budget the search bounds ~21000
// sub-boxes, ~3 s in Release and ~15 s under ASan + UBSan.
constexpr double kStep = 0.5;
constexpr double kLargest = 8.0;
constexpr long kSubBoxBudget = 10000;
constexpr int kDepthLimit = 36;  // 6 bisections per coordinate

std::string exact(double x) {
  std::ostringstream os;
  os << std::setprecision(6) << x;
  return os.str();
}

// p as "t = (..) cm, r = (..) deg".
std::string in_cm_deg(const positivity::Perturbation& p) {
  std::ostringstream os;
  os << "t = (" << fmt(p(0) * 100.0) << ", " << fmt(p(1) * 100.0) << ", " << fmt(p(2) * 100.0) << ") cm, r = ("
     << fmt(p(3) * 180.0 / 3.141592653589793) << ", " << fmt(p(4) * 180.0 / 3.141592653589793) << ", "
     << fmt(p(5) * 180.0 / 3.141592653589793) << ") deg";
  return os.str();
}

std::string describe(double s, const pb::BoxCertificate& c) {
  std::ostringstream os;
  os << "s = " << exact(s) << ": " << pb::to_string(c.outcome) << " after " << c.sub_boxes << " sub-boxes";
  if (c.outcome != pb::Outcome::kCertified) os << " (" << c.why << ")";
  if (c.outcome == pb::Outcome::kRefuted) {
    os << " at " << in_cm_deg(c.counterexample);
  }
  return os.str();
}

}  // namespace

Proposition positivity_box_of_the_constant_L_law() {
  Proposition p;
  p.title = "C W L > 0 around the reference (constant L)";
  p.equation = "Eq. (9) and the condition after it";
  p.claim = "with C = (W* L*)^+, if C W L > 0 the task function converges: certified on the largest box of pose "
            "perturbations found around the reference";
  p.method = "interval arithmetic (outward rounding) + branch and bound, Weyl bound on the eigenvalue: on each sub-box "
             "the mean value form (interval forward derivatives), the 64 vertices of its affine part, then Weyl; "
             "bisection on the box size";
  p.measure = "certified lower bound of lambda_min(sym(C W L)) over the largest certified box";
  p.comparison = Comparison::kAtLeast;
  p.bound = 0.0;

  const Scenario sc =
      load_scenario(std::string(WVS_SOURCE_DIR) + "/scenarios/paper-constant-L.yaml");
  const pb::Model model = pb::make_model(sc, sc.cdMo);
  const pb::Units units;  // 1 cm, 1 degree
  pb::Budget budget;
  budget.max_sub_boxes = kSubBoxBudget;
  budget.max_depth = kDepthLimit;

  const long k_max = std::lround(kLargest / kStep);
  // 1. The vertices: the smallest s on the grid where a vertex of the box has lambda_min < 0 (64
  // evaluations per size); no box that large can be certified.
  long k_negative = k_max + 1;
  double negative_lambda = 0.0;
  pb::Perturbation negative_p = pb::Perturbation::Zero();
  for (long k = 1; k <= k_max && k_negative > k_max; ++k) {
    const double size = static_cast<double>(k) * kStep;
    for (int corner = 0; corner < 64; ++corner) {
      pb::Perturbation q;
      for (int j = 0; j < 6; ++j)
        q(j) = (((corner >> j) & 1) != 0 ? size : -size) * (j < 3 ? units.translation : units.rotation);
      const double lambda = pb::lambda_min_at(model, q);
      if (lambda < 0.0 && (k_negative > k_max || lambda < negative_lambda)) {
        k_negative = k, negative_lambda = lambda, negative_p = q;
      }
    }
  }
  // 2. Bisection on s = k kStep below it: k_lo certified, k_hi failed (the negative vertex, or a
  // box refuted or undecided within the budget).
  long k_lo = 0, k_hi = k_negative;
  pb::BoxCertificate best = pb::certify_box(model, 0.0, units, budget);
  pb::BoxCertificate first_failure;
  bool failure_certified_run = false;  // k_hi failed in certify_box (not only by the vertex)
  long total_sub_boxes = best.sub_boxes;
  while (k_hi - k_lo > 1) {
    const long k = (k_lo + k_hi) / 2;
    const pb::BoxCertificate c = pb::certify_box(model, static_cast<double>(k) * kStep, units, budget);
    total_sub_boxes += c.sub_boxes;
    if (c.outcome == pb::Outcome::kCertified) {
      k_lo = k;
      best = c;
    } else {
      k_hi = k;
      first_failure = c;
      failure_certified_run = true;
    }
  }
  const double s = static_cast<double>(k_lo) * kStep;
  const bool certified = best.outcome == pb::Outcome::kCertified && k_lo > 0;
  p.worst = certified ? best.worst_lower : -1.0;  // no box certified: the claim is not shown

  std::ostringstream in;
  in << "scenario paper-constant-L (8 points, 500 x 500 px, f = 500 px, bell n = m = 4 with the exact gamma, L = "
        "true point interaction matrices at the displaced pose, W = diag(gamma(u_i) gamma(v_i)), C = (W* L*)^+ in "
        "double at the reference); perturbation p = (t, rx, ry, rz): cMo = cdMc^-1 cdMo with cdMc = (Rz(rz) Ry(ry) "
        "Rx(rx), t), t in the reference camera frame; the box |t_k| <= s cm, |r_k| <= s deg, s on a grid of "
     << kStep << " in [0, " << kLargest << "]; per box at most " << kSubBoxBudget << " sub-boxes, depth "
     << kDepthLimit << " (bisection of the coordinate that takes most from the bound)";
  p.inputs = in.str();
  {
    std::ostringstream n;
    n << "Largest certified box: |tx|, |ty|, |tz| <= " << exact(s) << " cm and |rx|, |ry|, |rz| <= " << exact(s)
      << " deg, in " << best.sub_boxes << " sub-boxes (" << best.vertex_bounds << " needed the vertex bound, deepest "
      << best.deepest << " bisections); lambda_min(sym(C W L)) >= " << best.worst_lower
      << " on the whole box, and <= " << best.min_centre
      << " (the smallest value at a sub-box centre; a sub-box is bisected only until its bound is positive, so the "
         "certified bound is small by construction); at the reference C W L = I.";
    p.notes.push_back(n.str());
  }
  if (failure_certified_run) {
    p.notes.push_back("First size that fails: " + describe(static_cast<double>(k_hi) * kStep, first_failure) + ".");
  } else if (k_hi <= k_max) {
    p.notes.push_back("First size that fails: s = " + exact(static_cast<double>(k_hi) * kStep) +
                      ", refuted at a vertex of the box.");
  } else {
    p.notes.push_back("The whole range is certified (s = " + exact(kLargest) + ").");
  }
  if (k_negative <= k_max) {
    std::ostringstream n;
    n << "At s = " << exact(static_cast<double>(k_negative) * kStep) << " a vertex of the box has lambda_min = "
      << negative_lambda << " (" << in_cm_deg(negative_p) << "), so the largest box where C W L > 0 holds has s in ["
      << exact(s) << ", " << exact(static_cast<double>(k_negative) * kStep) << ").";
    p.notes.push_back(n.str());
  }
  {
    std::ostringstream n;
    n << "Search: " << total_sub_boxes << " sub-boxes over all the sizes tried.";
    p.notes.push_back(n.str());
  }
  p.notes.push_back("Per sub-box: c_P = R^T (cd_P - t), x, y, 1/Z, (u, v), w = gamma(u) gamma(v) (gamma bounded by its "
                    "values at the ends of the interval, being monotone on each side of x_med: proposition 2; gamma' "
                    "on 0.5 px cells) and w L_i are enclosed at the centre and, with their derivatives, over the box; "
                    "M = C W L; by the mean value theorem sym M = A + sum_k (p_k - c_k) S_k + E, |E| <= Delta; "
                    "lambda_min >= min over the 64 vertices of lambda_min(A + sum_k +-h_k S_k) - max row sum of Delta "
                    "(Weyl). A point that may be behind the camera leaves the sub-box uncertified.");
  p.notes.push_back("Assumptions: IEEE double with round-to-nearest (every interval operation widened one ulp each "
                    "side); glibc sin, cos, exp within 1 ulp (widened by 4 ulps); the symmetric eigensolver's error "
                    "below 1e-12 ||V||_F (backward stable, a small multiple of eps ||V||_2).");
  return p;
}

}  // namespace wvs::proofs
