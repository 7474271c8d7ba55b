#pragma once
/// @file positivity_box.hpp
/// The certificate behind proposition 9: a rigorous lower bound of lambda_min(sym(C W L)) of the
/// constant-L image-based law (Eq. 9 and the positivity condition after it) over a box of pose
/// perturbations around the reference, by interval arithmetic with outward rounding and branch and
/// bound.
///
/// The perturbation p = (tx, ty, tz, rx, ry, rz) (metres, radians) moves the camera from its
/// reference pose: cdMc = (R, t) with R = Rz(rz) Ry(ry) Rx(rx) and t = (tx, ty, tz) expressed in
/// the reference camera frame, and cMo = cdMc^-1 cdMo, so a point seen at cd_P from the reference
/// is at c_P = R^T (cd_P - t). At that pose, with L_i the Chaumette-Hutchinson interaction matrix
/// of point i (true x, y, Z) and w_i = gamma(u_i) gamma(v_i) its weight (Sec. III-A, the exact bell
/// formula), M(p) = C W L with W L = [w_1 L_1; ...; w_n L_n] and the constant C = (W* L*)^+ computed
/// in double at a pose given to make_model (the reference, for the law).
///
/// On a sub-box B with centre c and half-widths h: M(c) is enclosed by interval arithmetic, and
/// the derivatives dM/dp_k over the whole of B by interval forward differentiation; by the mean
/// value theorem (entrywise) sym M(p) = A + sum_k (p_k - c_k) S_k + E for p in B, with A, S_k the
/// midpoints of the enclosures and |E| <= Delta entrywise (their radii, times h_k, plus the
/// rounding of what is computed in double). lambda_min of the affine part is concave in p, so its
/// minimum over B is at one of the 64 vertices; by Weyl, lambda_min(sym M(p)) >= min over the
/// vertices of lambda_min(A + sum_k +-h_k S_k) - ||Delta||_2, and ||Delta||_2 <= the largest row
/// sum of Delta (Delta >= 0, symmetric). A cheaper Weyl bound lambda_min(A) - sum_k h_k ||S_k||_2
/// - ||Delta||_2 is tried first.
///
/// Assumptions, stated: double arithmetic rounds to nearest (IEEE 754 binary64, no x87 excess
/// precision); every interval operation widens its round-to-nearest result by one ulp on each side,
/// which encloses the exact result; glibc's sin, cos and exp are accurate to within 1 ulp, so
/// their results are widened by 4 ulps; Eigen's symmetric eigensolver is backward stable, so a
/// computed eigenvalue of a 6 x 6 symmetric V is within 1e-12 ||V||_F of an exact one (the
/// backward error is a small multiple of eps ||V||_2, ~1e-15 here). The bell's exponents n, m must
/// be integers (the scenarios' n = m = 4), so that the derivative enclosure uses integer powers.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "wvs/simulation/scenario.hpp"
#include "wvs/camera.hpp"
#include "wvs/pose.hpp"
#include "wvs/weight.hpp"

namespace wvs::proofs::positivity {

/// A closed interval [lo, hi] of reals.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  Interval() = default;
  Interval(double x) : lo(x), hi(x) {}  // NOLINT: a point is an interval
  Interval(double l, double h) : lo(l), hi(h) {}
};

/// Pose perturbation (tx, ty, tz [m], rx, ry, rz [rad]), as in the file comment.
using Perturbation = Eigen::Matrix<double, 6, 1>;

/// A box of perturbations, one interval per coordinate of Perturbation.
using Box = std::array<Interval, 6>;

/// The scene and the constant C of the law, ready for the certificate.
struct Model {
  Camera camera;
  BellShape shape;                         ///< integer n, m (checked by make_model)
  Eigen::Matrix3Xd cd_P;                   ///< points in the reference camera frame (double)
  std::vector<std::array<Interval, 3>> cd_P_enclosure;  ///< the same, enclosing cdMo * o_P exactly
  Eigen::Matrix<double, 6, Eigen::Dynamic> C;          ///< (W* L*)^+ (double, a point matrix)
  /// Enclosures of gamma' on cells of `cell_width` pixels covering [u_min, u_max] and
  /// [v_min, v_max] (cell j: [min + j w, min + (j + 1) w]): a narrow cell's interval enclosure is
  /// tight, where one over a wide interval multiplies the spread of f' by that of exp(-f).
  double cell_width = 0.5;
  std::vector<Interval> slope_cells_u, slope_cells_v;
};

/// The model of a scenario; C = (W* L*)^+ computed at the camera pose cMo_for_C (pass the
/// scenario's cdMo for the law; another pose gives a deliberately wrong C).
/// @throws wvs::InvalidInput if the bell's n or m is not a positive integer, or a point is behind
///   the camera at cMo_for_C.
Model make_model(const Scenario& scenario, const Pose& cMo_for_C);

/// lambda_min(sym(C W L)) at one perturbation, in double with wvs's own point_weight and
/// point_interaction_matrix (an implementation independent of the enclosures); -infinity if a
/// point is behind the camera (Z <= 0).
double lambda_min_at(const Model& model, const Perturbation& p);

/// The certificate on one sub-box.
struct SubBoxBound {
  double lower = -std::numeric_limits<double>::infinity();  ///< lambda_min >= lower on the box
  double centre = 0.0;  ///< lambda_min_at(centre), double
  bool in_front = false;  ///< every point has Z > 0 over the whole box (else lower = -inf)
  bool vertex_bound_used = false;  ///< the cheap Weyl bound was not enough
  int split = -1;  ///< the coordinate to bisect (largest share of the bound's spread), -1 if none
};

/// Certified lower bound of lambda_min(sym(C W L)) over the box (see the file comment).
SubBoxBound bound_on(const Model& model, const Box& box);

/// Units of the normalized box: the box of size s is |t_k| <= s * translation, |r_k| <= s * rotation.
struct Units {
  double translation = 0.01;                  ///< m (1 cm)
  double rotation = 3.141592653589793 / 180;  ///< rad (1 degree)

  /// @throws wvs::InvalidInput if a unit is not finite and positive.
  void validate() const;
};

/// Limits of the branch and bound.
struct Budget {
  long max_sub_boxes = 20000;  ///< sub-boxes bounded before giving up (undecided)
  int max_depth = 36;          ///< bisections from the root box (6 per coordinate)

  /// @throws wvs::InvalidInput if max_sub_boxes < 1 or max_depth < 0.
  void validate() const;
};

enum class Outcome {
  kCertified,  ///< lambda_min > 0 on the whole box
  kRefuted,    ///< a sub-box centre has lambda_min <= 0 (computed in double)
  kUndecided,  ///< neither within the budget
};
const char* to_string(Outcome outcome);
std::ostream& operator<<(std::ostream& out, Outcome outcome);

struct BoxCertificate {
  Outcome outcome = Outcome::kUndecided;
  long sub_boxes = 0;      ///< sub-boxes bounded
  long vertex_bounds = 0;  ///< of which needed the 64-vertex bound
  int deepest = 0;         ///< deepest bisection level reached
  double worst_lower = std::numeric_limits<double>::infinity();  ///< min of the certified leaves' bounds
  double min_centre = std::numeric_limits<double>::infinity();   ///< smallest lambda_min at a sub-box centre
  Perturbation counterexample = Perturbation::Zero();  ///< kRefuted: where lambda_min <= 0
  double counterexample_lambda = 0.0;
  std::string why;  ///< one line: why not certified
};

/// The box |t_k| <= s * units.translation, |r_k| <= s * units.rotation.
Box box_of_size(double s, const Units& units);

/// Branch and bound on the box of size s: a sub-box is certified if its bound is > 0, refutes the
/// box if its centre has lambda_min <= 0, and is otherwise bisected along the coordinate whose
/// terms take most from its bound (SubBoxBound::split; else the widest in units), depth first,
/// within the budget.
/// @throws wvs::InvalidInput if s is not finite and >= 0, or the units or the budget are invalid.
BoxCertificate certify_box(const Model& model, double s, const Units& units, const Budget& budget);

}  // namespace wvs::proofs::positivity
