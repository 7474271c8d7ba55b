// The certificate of proposition 9 (see positivity_box.hpp): interval arithmetic with outward
// rounding, interval forward differentiation, the mean value form, a vertex bound of the affine
// part, Weyl's inequality, and branch and bound.
#include "positivity_box.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <type_traits>
#include <utility>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"
#include "wvs/task.hpp"

namespace wvs::proofs::positivity {
namespace {

using wvs::detail::kInf;
constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2.0;  // u = 2^-53
constexpr int kTranscendentalUlps = 4;     // glibc sin/cos/exp: < 1 ulp; widened by 4
constexpr double kEigenvalueSlack = 1e-12;  // relative to ||V||_F, see the header

// ---------------------------------------------------------------------------------------------
// Outward rounding: the neighbouring doubles. A round-to-nearest result is within half an ulp
// of the exact one, so one step outward encloses it.
double next_up(double x) {
  if (!(x < kInf)) return x;  // +inf or NaN
  if (x == 0.0) return std::numeric_limits<double>::denorm_min();
  auto bits = std::bit_cast<std::int64_t>(x);
  bits += x > 0.0 ? 1 : -1;
  return std::bit_cast<double>(bits);
}
double next_down(double x) { return -next_up(-x); }
double up(double x, int ulps) {
  for (int i = 0; i < ulps; ++i) x = next_up(x);
  return x;
}
double down(double x, int ulps) {
  for (int i = 0; i < ulps; ++i) x = next_down(x);
  return x;
}

Interval entire() { return {-kInf, kInf}; }
bool finite(const Interval& a) { return std::isfinite(a.lo) && std::isfinite(a.hi); }

Interval operator+(const Interval& a, const Interval& b) { return {next_down(a.lo + b.lo), next_up(a.hi + b.hi)}; }
Interval operator-(const Interval& a, const Interval& b) { return {next_down(a.lo - b.hi), next_up(a.hi - b.lo)}; }
Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }  // exact
Interval operator*(const Interval& a, const Interval& b) {
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  if (std::isnan(p1) || std::isnan(p2) || std::isnan(p3) || std::isnan(p4)) return entire();  // 0 * inf
  return {next_down(std::min({p1, p2, p3, p4})), next_up(std::max({p1, p2, p3, p4}))};
}
Interval operator/(const Interval& a, const Interval& b) {
  if (!(b.lo > 0.0 || b.hi < 0.0)) return entire();  // b contains 0 (or is NaN)
  const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
  if (std::isnan(q1) || std::isnan(q2) || std::isnan(q3) || std::isnan(q4)) return entire();  // inf / inf
  return {next_down(std::min({q1, q2, q3, q4})), next_up(std::max({q1, q2, q3, q4}))};
}
Interval& operator+=(Interval& a, const Interval& b) { return a = a + b; }
// A point c times an interval (two products instead of four).
Interval scaled(double c, const Interval& b) {
  const double p = c * b.lo, q = c * b.hi;
  if (std::isnan(p) || std::isnan(q)) return entire();
  return c >= 0.0 ? Interval(next_down(p), next_up(q)) : Interval(next_down(q), next_up(p));
}

// x^k of a point, enclosed by repeated multiplication (each product rounded outward).
Interval power_of_point(double x, int k) {
  Interval r(1.0);
  for (int i = 0; i < k; ++i) r = r * Interval(x);
  return r;
}
// a^k, k >= 0: monotone on each side of 0 (odd k: increasing; even k: |a| decides).
Interval power(const Interval& a, int k) {
  if (k == 0) return Interval(1.0);
  const Interval at_lo = power_of_point(a.lo, k), at_hi = power_of_point(a.hi, k);
  if (k % 2 == 1 || a.lo >= 0.0) return {at_lo.lo, at_hi.hi};
  if (a.hi <= 0.0) return {at_hi.lo, at_lo.hi};
  return {0.0, std::max(at_lo.hi, at_hi.hi)};
}

// sin and cos on [a, b] within (-pi/2, pi/2): sin increasing; cos increasing then decreasing.
Interval sin_of(const Interval& a) {
  if (!(a.lo > -1.5 && a.hi < 1.5)) return {-1.0, 1.0};
  return {std::max(-1.0, down(std::sin(a.lo), kTranscendentalUlps)), std::min(1.0, up(std::sin(a.hi), kTranscendentalUlps))};
}
Interval cos_of(const Interval& a) {
  if (!(a.lo > -1.5 && a.hi < 1.5)) return {-1.0, 1.0};
  const double c_lo = std::cos(a.lo), c_hi = std::cos(a.hi);
  double lo = 0.0, hi = 0.0;
  if (a.hi <= 0.0) {
    lo = c_lo, hi = c_hi;
  } else if (a.lo >= 0.0) {
    lo = c_hi, hi = c_lo;
  } else {
    lo = std::min(c_lo, c_hi), hi = 1.0;
  }
  return {std::max(-1.0, down(lo, kTranscendentalUlps)), std::min(1.0, up(hi, kTranscendentalUlps))};
}
// exp(-f) for f >= 0: decreasing in f, within [0, 1].
Interval exp_of_minus(const Interval& f) {
  const double lo = std::exp(-f.hi), hi = std::exp(-std::max(0.0, f.lo));
  return {std::max(0.0, down(lo, kTranscendentalUlps)), std::min(1.0, up(hi, kTranscendentalUlps))};
}

// ---------------------------------------------------------------------------------------------
// Forward differentiation with interval values and derivatives: v encloses the function over the
// box, g[k] its partial derivative along p_k over the box.
struct Dual {
  Interval v;
  std::array<Interval, 6> g{};
  Dual() = default;
  Dual(const Interval& value) : v(value) {}  // NOLINT: a constant
};
Dual operator+(const Dual& a, const Dual& b) {
  Dual r(a.v + b.v);
  for (int k = 0; k < 6; ++k) r.g[k] = a.g[k] + b.g[k];
  return r;
}
Dual operator-(const Dual& a, const Dual& b) {
  Dual r(a.v - b.v);
  for (int k = 0; k < 6; ++k) r.g[k] = a.g[k] - b.g[k];
  return r;
}
Dual operator-(const Dual& a) {
  Dual r(-a.v);
  for (int k = 0; k < 6; ++k) r.g[k] = -a.g[k];
  return r;
}
Dual operator*(const Dual& a, const Dual& b) {
  Dual r(a.v * b.v);
  for (int k = 0; k < 6; ++k) r.g[k] = a.g[k] * b.v + a.v * b.g[k];
  return r;
}
Dual operator/(const Dual& a, const Dual& b) {
  Dual r(a.v / b.v);
  for (int k = 0; k < 6; ++k) r.g[k] = (a.g[k] - r.v * b.g[k]) / b.v;
  return r;
}
Dual square(const Dual& a) {
  Dual r(power(a.v, 2));
  const Interval twice = Interval(2.0) * a.v;
  for (int k = 0; k < 6; ++k) r.g[k] = twice * a.g[k];
  return r;
}
Interval square(const Interval& a) { return power(a, 2); }
Dual sin_of(const Dual& a) {
  Dual r(sin_of(a.v));
  const Interval c = cos_of(a.v);
  for (int k = 0; k < 6; ++k) r.g[k] = c * a.g[k];
  return r;
}
Dual cos_of(const Dual& a) {
  Dual r(cos_of(a.v));
  const Interval minus_s = -sin_of(a.v);
  for (int k = 0; k < 6; ++k) r.g[k] = minus_s * a.g[k];
  return r;
}

// ---------------------------------------------------------------------------------------------
// The bell gamma of Sec. III-A on one image axis: gamma(x) = exp(-d^{2n} / P^m), d = x - x_med,
// P = (x - x_min)(x_max - x) inside, 0 outside.
struct Axis {
  double x_min, x_max;
  Interval x_med;
  int n, m;
};

// gamma at one point (enclosed).
Interval gamma_at(const Axis& ax, double x) {
  if (!(x > ax.x_min && x < ax.x_max)) return Interval(0.0);
  const Interval X(x);
  const Interval P = (X - Interval(ax.x_min)) * (Interval(ax.x_max) - X);
  if (!(P.lo > 0.0)) return {0.0, 1.0};
  return exp_of_minus(power(X - ax.x_med, 2 * ax.n) / power(P, ax.m));
}

// gamma over [a, b]: gamma is increasing on (-inf, x_med] and decreasing after (proposition 2:
// |d| decreases and P increases towards x_med; 0 outside the image), so its endpoint values bound it.
Interval gamma_of(const Axis& ax, const Interval& X) {
  const Interval ga = gamma_at(ax, X.lo), gb = X.hi == X.lo ? ga : gamma_at(ax, X.hi);
  if (X.hi <= ax.x_med.lo) return {ga.lo, gb.hi};
  if (X.lo >= ax.x_med.hi) return {gb.lo, ga.hi};
  return {std::min(ga.lo, gb.lo), 1.0};
}

// gamma' = -f' gamma over [a, b] strictly inside the image,
// f' = 2n d^{2n-1} / P^m + 2m d^{2n+1} / P^{m+1}; unbounded (entire) if [a, b] reaches the border.
Interval gamma_derivative_of(const Axis& ax, const Interval& X) {
  if (!(X.lo > ax.x_min && X.hi < ax.x_max)) return entire();
  const Interval d = X - ax.x_med;
  const Interval P = (X - Interval(ax.x_min)) * (Interval(ax.x_max) - X);
  if (!(P.lo > 0.0)) return entire();
  const Interval f_prime = Interval(2.0 * ax.n) * power(d, 2 * ax.n - 1) / power(P, ax.m) +
                           Interval(2.0 * ax.m) * power(d, 2 * ax.n + 1) / power(P, ax.m + 1);
  return -(f_prime * gamma_of(ax, X));
}

Interval intersect(const Interval& a, const Interval& b) { return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)}; }
Interval hull(const Interval& a, const Interval& b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }

// |gamma'| on a border cell [x_min, b] (or [a, x_max]) where P reaches 0 and the naive enclosure
// is unbounded. With f = |d|^{2n} / P^m: |f'| <= f (2n / |d| + 2m |d| / P) and
// 1 / P = (f / |d|^{2n})^{1/m} <= f^{1/m} for |d| >= 1, so for f >= 1
// |gamma'| = |f'| e^{-f} <= (2n / |d|_min) f e^{-f} + 2m |d|_max f^2 e^{-f}; both terms decrease in f
// for f >= 2, and f >= f(inner end) on the cell (f grows towards the border). Beyond the border
// gamma = 0 and so is gamma'.
Interval border_slope(const Axis& ax, double inner) {
  const Interval X(inner);
  const Interval d_min = inner < ax.x_med.lo ? ax.x_med - X : X - ax.x_med;
  const Interval d_max = (Interval(ax.x_max) - Interval(ax.x_min)) * Interval(0.5);
  const Interval P = (X - Interval(ax.x_min)) * (Interval(ax.x_max) - X);
  if (!(d_min.lo >= 1.0 && P.lo > 0.0)) return entire();
  const Interval f = power(X - ax.x_med, 2 * ax.n) / power(P, ax.m);
  if (!(f.lo >= 2.0)) return entire();
  const Interval F(f.lo);  // the decreasing bounds at the least f
  const Interval e = exp_of_minus(F);
  const Interval B = Interval(2.0 * ax.n) / d_min * F * e + Interval(2.0 * ax.m) * d_max * power(F, 2) * e;
  return {-B.hi, B.hi};
}

// The cells of Model::slope_cells_*, each enclosing gamma' on [min + j w, min + (j + 1) w].
std::vector<Interval> slope_cells(const Axis& ax, double width) {
  const auto count = static_cast<std::size_t>(std::ceil((ax.x_max - ax.x_min) / width));
  std::vector<Interval> cells(count);
  for (std::size_t j = 0; j < count; ++j) {
    const double a = ax.x_min + static_cast<double>(j) * width;
    const double b = j + 1 == count ? ax.x_max : ax.x_min + static_cast<double>(j + 1) * width;
    if (j == 0) cells[j] = border_slope(ax, b);
    else if (j + 1 == count) cells[j] = border_slope(ax, a);
    else cells[j] = gamma_derivative_of(ax, Interval(a, b));
  }
  return cells;
}

// gamma' over X: the naive enclosure intersected with the hull of the cells X overlaps (one
// more cell each side covers the rounding of the cell index); 0 where X is beyond the border.
Interval slope_over(const Axis& ax, const std::vector<Interval>& cells, double width, const Interval& X) {
  if (X.hi <= ax.x_min || X.lo >= ax.x_max) return Interval(0.0);  // outside: gamma = 0
  const auto last = static_cast<long>(cells.size()) - 1;
  const double lo = std::max(X.lo, ax.x_min), hi = std::min(X.hi, ax.x_max);
  const long j0 = std::max(0L, static_cast<long>(std::floor((lo - ax.x_min) / width)) - 1);
  const long j1 = std::min(last, static_cast<long>(std::floor((hi - ax.x_min) / width)) + 1);
  Interval h = cells[static_cast<std::size_t>(j0)];
  for (long j = j0 + 1; j <= j1; ++j) h = hull(h, cells[static_cast<std::size_t>(j)]);
  if (!(X.lo > ax.x_min && X.hi < ax.x_max)) return hull(h, Interval(0.0));  // reaches beyond the border
  return intersect(gamma_derivative_of(ax, X), h);
}

struct AxisWithCells {
  Axis axis;
  const std::vector<Interval>* cells;
  double width;
};

Interval gamma(const AxisWithCells& ax, const Interval& X) { return gamma_of(ax.axis, X); }
Dual gamma(const AxisWithCells& ax, const Dual& X) {
  Dual r(gamma_of(ax.axis, X.v));
  const Interval slope = slope_over(ax.axis, *ax.cells, ax.width, X.v);
  for (int k = 0; k < 6; ++k) r.g[k] = slope * X.g[k];
  return r;
}

Axis axis_u_of(const Camera& camera, const BellShape& shape) {
  const ImageBounds& b = camera.bounds;
  return {b.u_min, b.u_max, (Interval(b.u_min) + Interval(b.u_max)) * Interval(0.5), static_cast<int>(shape.n),
          static_cast<int>(shape.m)};
}
Axis axis_v_of(const Camera& camera, const BellShape& shape) {
  const ImageBounds& b = camera.bounds;
  return {b.v_min, b.v_max, (Interval(b.v_min) + Interval(b.v_max)) * Interval(0.5), static_cast<int>(shape.n),
          static_cast<int>(shape.m)};
}

// ---------------------------------------------------------------------------------------------
// W L at the perturbation p (T = Interval: a point or a box, values only; T = Dual: values and
// derivatives over a box). WL(r, j) for row r = 2i, 2i + 1 of point i. False if a point may be
// behind the camera (Z not > 0 on the box).
template <class T>
bool weighted_interaction(const Model& model, const std::array<T, 6>& p, std::vector<std::array<T, 6>>& WL) {
  const T ca = cos_of(p[3]), sa = sin_of(p[3]);
  const T cb = cos_of(p[4]), sb = sin_of(p[4]);
  const T cc = cos_of(p[5]), sc = sin_of(p[5]);
  const Intrinsics& K = model.camera.intrinsics;
  const AxisWithCells axis_u{axis_u_of(model.camera, model.shape), &model.slope_cells_u, model.cell_width};
  const AxisWithCells axis_v{axis_v_of(model.camera, model.shape), &model.slope_cells_v, model.cell_width};
  const T one(Interval(1.0));
  const std::size_t n = model.cd_P_enclosure.size();
  WL.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& P = model.cd_P_enclosure[i];
    // c_P = R^T (cd_P - t) = Rx^T Ry^T Rz^T (cd_P - t).
    const T q0 = T(P[0]) - p[0], q1 = T(P[1]) - p[1], q2 = T(P[2]) - p[2];
    const T r0 = cc * q0 + sc * q1, r1 = cc * q1 - sc * q0;             // Rz^T
    const T s0 = cb * r0 - sb * q2, s2 = sb * r0 + cb * q2;             // Ry^T
    const T X = s0, Y = ca * r1 + sa * s2, Z = ca * s2 - sa * r1;       // Rx^T
    Interval Z_value;
    if constexpr (std::is_same_v<T, Dual>) Z_value = Z.v;
    else Z_value = Z;
    if (!(Z_value.lo > 0.0)) return false;
    const T inv_Z = one / Z;
    const T x = X * inv_Z, y = Y * inv_Z;
    const T u = T(Interval(K.fx)) * x + T(Interval(K.skew)) * y + T(Interval(K.u0));
    const T v = T(Interval(K.fy)) * y + T(Interval(K.v0));
    const T w = gamma(axis_u, u) * gamma(axis_v, v);
    const T xy = x * y;
    const T zero(Interval(0.0));
    // Chaumette-Hutchinson L of (x, y, Z), times w.
    WL[2 * i] = {-(w * inv_Z), zero, w * (x * inv_Z), w * xy, -(w * (one + square(x))), w * y};
    WL[2 * i + 1] = {zero, -(w * inv_Z), w * (y * inv_Z), w * (one + square(y)), -(w * xy), -(w * x)};
  }
  return true;
}

using IntervalMatrix6 = std::array<std::array<Interval, 6>, 6>;

// sym(C B) for an interval matrix B (2n x 6 rows, taken by `get`), C a point matrix.
template <class Get>
IntervalMatrix6 symmetric_product(const Eigen::Matrix<double, 6, Eigen::Dynamic>& C, std::size_t rows, Get get) {
  IntervalMatrix6 M;
  for (int j = 0; j < 6; ++j) {
    for (int k = 0; k < 6; ++k) {
      Interval sum(0.0);
      for (std::size_t r = 0; r < rows; ++r) sum += scaled(C(j, static_cast<Eigen::Index>(r)), get(r, k));
      M[j][k] = sum;
    }
  }
  IntervalMatrix6 S;
  for (int j = 0; j < 6; ++j)
    for (int k = 0; k < 6; ++k) S[j][k] = (M[j][k] + M[k][j]) * Interval(0.5);
  return S;
}

// Midpoint and radius, [lo, hi] within [mid - rad, mid + rad]. False if not finite.
bool split(const IntervalMatrix6& A, Matrix6d& mid, Matrix6d& rad) {
  for (int j = 0; j < 6; ++j) {
    for (int k = 0; k < 6; ++k) {
      const Interval& a = A[j][k];
      if (!finite(a)) return false;
      const double c = 0.5 * (a.lo + a.hi);
      mid(j, k) = c;
      rad(j, k) = std::max((Interval(a.hi) - Interval(c)).hi, (Interval(c) - Interval(a.lo)).hi);
      if (!std::isfinite(c) || !std::isfinite(rad(j, k))) return false;  // lo + hi overflowed
    }
  }
  return true;
}

// lambda_min of a symmetric V, and a rigorous margin below it: the eigensolver's error bound.
struct Eig {
  double min, max, slack;
};
Eig eigen_range(const Matrix6d& V) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(V, Eigen::EigenvaluesOnly);
  const auto& e = solver.eigenvalues();
  return {e(0), e(5), next_up(kEigenvalueSlack * next_up(V.norm()))};
}

// Largest row sum of a nonnegative matrix, rounded up; +infinity if an entry is not finite (NaN
// would be dropped by std::max).
double max_row_sum(const Matrix6d& D) {
  if (!D.allFinite()) return kInf;
  double worst = 0.0;
  for (int j = 0; j < 6; ++j) {
    Interval sum(0.0);
    for (int k = 0; k < 6; ++k) sum += Interval(D(j, k));
    worst = std::max(worst, sum.hi);
  }
  return worst;
}

Perturbation centre_of(const Box& box) {
  Perturbation c;
  for (int k = 0; k < 6; ++k) c(k) = 0.5 * (box[k].lo + box[k].hi);
  return c;
}

}  // namespace

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kCertified: return "certified";
    case Outcome::kRefuted: return "refuted";
    case Outcome::kUndecided: return "undecided";
  }
  return "undecided";
}

std::ostream& operator<<(std::ostream& out, Outcome outcome) { return out << to_string(outcome); }

Model make_model(const Scenario& scenario, const Pose& cMo_for_C) {
  for (double e : {scenario.shape.n, scenario.shape.m}) {
    if (!(e >= 1.0 && e <= 32.0 && std::floor(e) == e))
      throw InvalidInput("weighting.n, weighting.m", "integers in 1..32 (for the positivity certificate)",
                         std::to_string(e));
  }
  Model model;
  model.camera = scenario.camera;
  model.shape = scenario.shape;
  const Eigen::Index n = scenario.object_points.cols();
  model.cd_P.resize(3, n);
  model.cd_P_enclosure.resize(static_cast<std::size_t>(n));
  MatrixX6d WL_star(2 * n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d o_P = scenario.object_points.col(i);
    model.cd_P.col(i) = scenario.cdMo * o_P;
    auto& P = model.cd_P_enclosure[static_cast<std::size_t>(i)];
    for (int r = 0; r < 3; ++r) {
      Interval sum(scenario.cdMo.t(r));
      for (int c = 0; c < 3; ++c) sum += Interval(scenario.cdMo.R(r, c)) * Interval(o_P(c));
      P[static_cast<std::size_t>(r)] = sum;
    }
    const Eigen::Vector3d c_P = cMo_for_C * o_P;
    if (!(c_P.z() > 0.0)) throw InvalidInput("object.points[" + std::to_string(i) + "]", "in front of the camera of C", "Z = " + std::to_string(c_P.z()));
    const double w = point_weight(scenario.camera.project(c_P), scenario.camera.bounds, scenario.shape);
    WL_star.middleRows<2>(2 * i) = w * point_interaction_matrix(c_P.x() / c_P.z(), c_P.y() / c_P.z(), c_P.z());
  }
  model.C = WL_star.completeOrthogonalDecomposition().pseudoInverse();
  model.slope_cells_u = slope_cells(axis_u_of(model.camera, model.shape), model.cell_width);
  model.slope_cells_v = slope_cells(axis_v_of(model.camera, model.shape), model.cell_width);
  return model;
}

double lambda_min_at(const Model& model, const Perturbation& p) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(p(5), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(p(4), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(p(3), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Index n = model.cd_P.cols();
  MatrixX6d WL(2 * n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d c_P = R.transpose() * (model.cd_P.col(i) - p.head<3>());
    if (!(c_P.z() > 0.0)) return -kInf;
    const double w = point_weight(model.camera.project(c_P), model.camera.bounds, model.shape);
    WL.middleRows<2>(2 * i) = w * point_interaction_matrix(c_P.x() / c_P.z(), c_P.y() / c_P.z(), c_P.z());
  }
  const Matrix6d M = model.C * WL;
  const Matrix6d sym = 0.5 * (M + M.transpose());
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(sym, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

SubBoxBound bound_on(const Model& model, const Box& box) {
  SubBoxBound result;
  const Perturbation c = centre_of(box);
  result.centre = lambda_min_at(model, c);
  const std::size_t rows = 2 * model.cd_P_enclosure.size();

  // The centre: values only, on the point c.
  std::array<Interval, 6> p_centre;
  for (int k = 0; k < 6; ++k) p_centre[k] = Interval(c(k));
  std::vector<std::array<Interval, 6>> WL_centre;
  if (!weighted_interaction(model, p_centre, WL_centre)) return result;
  // The box: derivatives along each p_k over the whole box (p_k has derivative e_k).
  std::array<Dual, 6> p_box;
  for (int k = 0; k < 6; ++k) {
    p_box[k] = Dual(box[k]);
    p_box[k].g[k] = Interval(1.0);
  }
  std::vector<std::array<Dual, 6>> WL_box;
  if (!weighted_interaction(model, p_box, WL_box)) return result;
  result.in_front = true;

  Matrix6d A, A_rad;
  if (!split(symmetric_product(model.C, rows, [&](std::size_t r, int k) { return WL_centre[r][k]; }), A, A_rad))
    return result;
  std::array<Matrix6d, 6> S, S_rad;
  std::array<double, 6> h{};  // half-widths, rounded up: p_k - c_k in [-h_k, h_k]
  for (int k = 0; k < 6; ++k) {
    h[k] = std::max((Interval(box[k].hi) - Interval(c(k))).hi, (Interval(c(k)) - Interval(box[k].lo)).hi);
    if (!split(symmetric_product(model.C, rows, [&](std::size_t r, int j) { return WL_box[r][j].g[k]; }), S[k], S_rad[k]))
      return result;
  }
  // Delta: the radii, A_rad + sum_k h_k S_rad_k (rounded up).
  Matrix6d Delta;
  for (int j = 0; j < 6; ++j) {
    for (int l = 0; l < 6; ++l) {
      Interval sum(A_rad(j, l));
      for (int k = 0; k < 6; ++k) sum += Interval(h[k]) * Interval(S_rad[k](j, l));
      Delta(j, l) = sum.hi;
    }
  }
  // Cheap bound (Weyl twice): lambda_min(A) - sum_k h_k ||S_k||_2 - ||Delta||_2.
  const Eig eig_A = eigen_range(A);
  Interval cheap = Interval(eig_A.min) - Interval(eig_A.slack) - Interval(max_row_sum(Delta));
  double largest_share = -1.0;
  for (int k = 0; k < 6; ++k) {
    const Eig e = eigen_range(S[k]);
    const double norm = (Interval(std::max(std::abs(e.min), std::abs(e.max))) + Interval(e.slack)).hi;
    cheap = cheap - Interval(h[k]) * Interval(norm);
    // The coordinate whose terms take most from the bound (h_k ||S_k|| of the affine part and
    // h_k ||S_rad_k|| of Delta) is the one to bisect: 3 times fewer sub-boxes at s = 4 than the
    // widest coordinate, 1.5 times fewer at s = 5.
    const double share = h[k] * (norm + max_row_sum(S_rad[k]));
    if (share > largest_share) largest_share = share, result.split = k;
  }
  result.lower = std::isnan(cheap.lo) ? -kInf : cheap.lo;
  if (result.lower > 0.0) return result;

  // Vertex bound: lambda_min(A + sum_k d_k S_k) is concave in d, so its minimum over the box
  // d in [-h, h]^6 is at a vertex. V(d) is formed in double: its rounding is below
  // 16 u (|A| + sum_k h_k |S_k|) entrywise (7 terms, gamma_7 / (1 - gamma_7) < 8 u), added to Delta.
  result.vertex_bound_used = true;
  Matrix6d Q = A.cwiseAbs();
  for (int k = 0; k < 6; ++k) Q += h[k] * S[k].cwiseAbs();
  Matrix6d Delta_vertex;
  for (int j = 0; j < 6; ++j)
    for (int l = 0; l < 6; ++l)
      Delta_vertex(j, l) = (Interval(Delta(j, l)) + Interval(16.0 * kUnitRoundoff) * Interval(Q(j, l))).hi;
  const double delta_norm = max_row_sum(Delta_vertex);
  double vertex_min = kInf;
  for (int signs = 0; signs < 64; ++signs) {
    Matrix6d V = A;
    for (int k = 0; k < 6; ++k) V += (((signs >> k) & 1) != 0 ? h[k] : -h[k]) * S[k];
    const Eig e = eigen_range(V);
    vertex_min = std::min(vertex_min, (Interval(e.min) - Interval(e.slack)).lo);
    if (!(vertex_min > delta_norm)) return result;  // not certified here (lower: the cheap bound)
  }
  result.lower = std::max(result.lower, (Interval(vertex_min) - Interval(delta_norm)).lo);
  if (std::isnan(result.lower)) result.lower = -kInf;
  return result;
}

void Units::validate() const {
  for (const auto& [name, value] : {std::pair{"units.translation", translation}, std::pair{"units.rotation", rotation}})
    if (!(std::isfinite(value) && value > 0.0)) throw InvalidInput(name, "finite and positive", std::to_string(value));
}

void Budget::validate() const {
  if (max_sub_boxes < 1) throw InvalidInput("budget.max_sub_boxes", "at least 1", std::to_string(max_sub_boxes));
  if (max_depth < 0) throw InvalidInput("budget.max_depth", "at least 0", std::to_string(max_depth));
}

Box box_of_size(double s, const Units& units) {
  Box box;
  for (int k = 0; k < 6; ++k) {
    const double half = s * (k < 3 ? units.translation : units.rotation);
    box[k] = Interval(-half, half);
  }
  return box;
}

BoxCertificate certify_box(const Model& model, double s, const Units& units, const Budget& budget) {
  if (!(std::isfinite(s) && s >= 0.0)) throw InvalidInput("s", "finite and >= 0", std::to_string(s));
  units.validate();
  budget.validate();
  BoxCertificate cert;
  struct Node {
    Box box;
    int depth;
  };
  std::vector<Node> stack{{box_of_size(s, units), 0}};
  while (!stack.empty()) {
    const Node node = stack.back();
    stack.pop_back();
    if (cert.sub_boxes >= budget.max_sub_boxes) {
      cert.outcome = Outcome::kUndecided;
      cert.why = "budget of " + std::to_string(budget.max_sub_boxes) + " sub-boxes exhausted";
      return cert;
    }
    ++cert.sub_boxes;
    cert.deepest = std::max(cert.deepest, node.depth);
    const SubBoxBound b = bound_on(model, node.box);
    if (b.vertex_bound_used) ++cert.vertex_bounds;
    cert.min_centre = std::min(cert.min_centre, b.centre);
    if (!(b.centre > 0.0)) {
      cert.outcome = Outcome::kRefuted;
      cert.counterexample = centre_of(node.box);
      cert.counterexample_lambda = b.centre;
      std::ostringstream why;
      why << "lambda_min = " << b.centre << " at a sub-box centre";
      cert.why = why.str();
      return cert;
    }
    if (b.lower > 0.0) {
      cert.worst_lower = std::min(cert.worst_lower, b.lower);
      continue;
    }
    if (node.depth >= budget.max_depth) {
      cert.outcome = Outcome::kUndecided;
      std::ostringstream why;
      why << "a sub-box at the depth limit " << budget.max_depth << " has lower bound " << b.lower
          << (b.in_front ? "" : " (a point may be behind the camera)") << " and centre lambda_min " << b.centre;
      cert.why = why.str();
      return cert;
    }
    // Bisect along the coordinate bound_on suggests, else the widest one in units.
    int widest = b.split;
    double widest_width = -1.0;
    for (int k = 0; k < 6 && b.split < 0; ++k) {
      const double width = (node.box[k].hi - node.box[k].lo) / (k < 3 ? units.translation : units.rotation);
      if (width > widest_width) widest = k, widest_width = width;
    }
    const double mid = 0.5 * (node.box[widest].lo + node.box[widest].hi);
    Node left = node, right = node;
    left.box[widest].hi = mid;
    right.box[widest].lo = mid;
    left.depth = right.depth = node.depth + 1;
    stack.push_back(right);
    stack.push_back(left);
  }
  cert.outcome = Outcome::kCertified;
  return cert;
}

}  // namespace wvs::proofs::positivity
