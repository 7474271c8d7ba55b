#include "wvs/arena/visibility_qp_law.hpp"

#include <gsl/gsl_errno.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpQuadProg.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {

// vpQuadProg and its problem in ViSP's types: min ||Q x - r||^2 s.t. C x <= d, x = (v, sigma).
struct VisibilityQpLaw::Workspace::Solver {
  vpQuadProg qp;
  vpMatrix Q, C;
  vpColVector r, d, x;
};

void VisibilityConstraint::validate(const std::string& path) const {
  detail::require_finite(path + "margin", margin);
  if (margin < 0.0) throw InvalidInput(path + "margin", "a margin >= 0 (pixels)", detail::to_text(margin));
  detail::require_finite(path + "band", band);
  if (!(band > margin))
    throw InvalidInput(path + "band", "a band wider than the margin (" + detail::to_text(margin) + " pixels)",
                       detail::to_text(band));
  detail::require_finite(path + "gain", gain);
  // The hold's give (stack) keeps v = 0 inside a held row by gain * 0.1 px/s; below 1e-3 1/s (a
  // time constant of over 15 min) that would approach vpQuadProg's tolerance.
  if (!(gain >= 1e-3)) throw InvalidInput(path + "gain", "a rate >= 1e-3 (1/s)", detail::to_text(gain));
}

void VisibilityQpLawOptions::validate() const {
  law.validate();
  visibility.validate("visibility.");
  detail::require_finite("regularization", regularization);
  if (regularization < 0.0)
    throw InvalidInput("regularization", "eps >= 0", detail::to_text(regularization));
  detail::require_positive("slack_penalty", slack_penalty);
  detail::require_positive("slack_tolerance", slack_tolerance);
  // The QP's cost is Eq. (9) as a least squares; these options have no form in it.
  if (law.inverse != TaskInverse::kPseudo)
    throw InvalidInput("inverse", "pseudo for the QP laws (the cost is the pseudo-inverse's least squares)",
                       "continuous");
  if (law.exact_weight_rate) throw InvalidInput("exact_weight_rate", "false for the QP laws", "true");
  if (law.control.smooth_start)
    throw InvalidInput("control.smooth_start", "none for the QP laws (no QP form of vpServo's smooth start)",
                       "a smooth start");
  if (!law.control.controlled_dof.all())
    throw InvalidInput("control.controlled_dof", "all six dof for the QP laws", "a subset");
}

VisibilityQpLaw::VisibilityQpLaw(const VisibilityQpLawOptions& options, ReferenceFeatures reference)
    : options_(options), law_([&] {
        options.validate();
        // The bounds on |v| scale the QP's answer (compute), not the unconstrained twist.
        ImageBasedLawOptions law = options.law;
        law.control.max_velocity.reset();
        return law;
      }(),
                             std::move(reference)) {
  const int n = size();
  L_star_.resize(2 * n, 6);
  for (int i = 0; i < n; ++i) {
    const auto m_star = law_.desired_features().segment<2>(2 * i);
    L_star_.middleRows<2>(2 * i) = point_interaction_matrix(m_star.x(), m_star.y(), law_.reference().depths(i));
  }
  // The ridge's floor (compute): the mean squared singular value of the cost's matrix at the
  // reference, unweighted (L*, or C* L* with C fixed).
  const bool fixed = options_.law.gain_matrix == GainMatrix::kFixedAtReference;
  reference_cost_scale_ = (fixed ? Eigen::MatrixXd(law_.C_star() * L_star_).squaredNorm() : L_star_.squaredNorm()) / 6.0;
  // Debian's ViSP 3.5 does vpQuadProg's SVDs with GSL, whose default error handler calls abort():
  // off (once, for the process), a failed decomposition returns its status instead (ViSP does not
  // read it), and solve_qp checks the answer.
  static std::once_flag gsl_handler;
  std::call_once(gsl_handler, [] { gsl_set_error_handler_off(); });
}

VisibilityQpLaw::Workspace VisibilityQpLaw::make_workspace() const {
  const int n = size();
  Workspace ws;
  ws.law = law_.make_workspace();
  ws.A = MatrixX6d::Zero(2 * n, 6);
  ws.b = Eigen::VectorXd::Zero(2 * n);
  ws.f = Eigen::VectorXd::Zero(2 * n);
  ws.G = MatrixX6d::Zero(4 * n, 6);
  ws.h = Eigen::VectorXd::Zero(4 * n);
  ws.deepest = Eigen::Array4Xd::Constant(4, n, std::numeric_limits<double>::quiet_NaN());
  ws.residual = Eigen::VectorXd::Zero(4 * n);
  ws.slack = Eigen::VectorXd::Zero(4 * n);
  ws.row_point = Eigen::VectorXi::Zero(4 * n);
  ws.row_border = Eigen::VectorXi::Zero(4 * n);
  ws.signature.reserve(static_cast<std::size_t>(4 * n));
  ws.last_signature.reserve(static_cast<std::size_t>(4 * n));
  ws.solver = std::make_shared<Workspace::Solver>();
  // The unconstrained twist with eps > 0: the task's rows (2n, or 6 with C fixed) and sqrt(eps) I.
  const int task_rows = options_.law.gain_matrix == GainMatrix::kFixedAtReference ? 6 : 2 * n;
  ws.A_augmented = MatrixX6d::Zero(task_rows + 6, 6);
  ws.b_augmented = Eigen::VectorXd::Zero(task_rows + 6);
  ws.f_augmented = Eigen::VectorXd::Zero(task_rows + 6);
  ws.output.weights = Eigen::VectorXd::Zero(n);
  ws.output.feature_error = Eigen::VectorXd::Zero(2 * n);
  return ws;
}

namespace {

// The ridge's floor, relative to the reference task's scale (compute): it binds once every
// remaining weight is below about 1e-50, far past any weight the task still feels; the ridge then
// stays at 1e-108 of that scale or more, whose square root and squares are normal doubles.
// Measured on docs/arena.md's 200-variant sweeps against the unfloored ridge (whose pull stays at
// full strength whatever the weights' scale): a floor of 1e-12 (weights 1e-6) turned 6 stable runs
// of paper-zoom's seed 1 into losses, 1e-30 (1e-15) 4, and 1e-100 4 in the 1000 runs compared
// (2 on paper-zoom seed 1, 1 on paper-constant-L seed 2, 1 on paper-updated-L seed 2).
constexpr double kFadedTaskFloor = 1e-100;

// Pixels: a held point's barrier holds it this much outside the deepest distance it reached
// (stack). Held exactly there, every barrier row of a point moving inward is 0 at v = 0: with the
// slack rows, v = 0 is then a vertex on which every inequality is active (2 p rows for 6 + p
// unknowns), and vpQuadProg 3.5's start from it (vpLinProg::colReduction, qrPivot of the wide
// active set) reads out of bounds (SIGSEGV; visibility_qp_law_test's infeasible-slack scene, where
// every point is held). 0.1 px puts v = 0 strictly inside those rows (gain * 0.1 px/s, 0.5 at the
// default gain, far above vpQuadProg's 1e-6 tolerance) at the cost of a drift of 0.1 px at most.
constexpr double kHoldGive = 0.1;

// The depth of point i in the law's L-hat: measured for L-hat current or mean, the reference one
// for L-hat desired or user-defined (the law reads no depth then; the barrier still needs one).
double barrier_depth(InteractionEstimate interaction, const FeatureMeasurement& measurement,
                     const ReferenceFeatures& reference, int i) {
  const bool measured_depth = interaction == InteractionEstimate::kCurrent || interaction == InteractionEstimate::kMean;
  return measured_depth ? measurement.depths(i) : reference.depths(i);
}

}  // namespace

// A = W L-hat, b = W (s - s*), f = W s*-dot over the measured points (zero rows elsewhere), from
// the unconstrained law's weights and errors; and the barriers G v <= h of the points in the band.
void VisibilityQpLaw::stack(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                            const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  const LawOptions& o = law_.options();
  const LawOutput& out = ws.law.output;
  const VisibilityConstraint& c = options_.visibility;
  const ImageBounds& bounds = camera.bounds;
  const Eigen::Matrix2d K_2x2 = camera.intrinsics.K().topLeftCorner<2, 2>();
  ws.rows = 0;
  ws.signature.clear();
  for (int i = 0; i < size(); ++i) {
    const int r = 2 * i;
    if (!measurement.measured(i)) {
      ws.deepest.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      ws.A.middleRows<2>(r).setZero();
      ws.b.segment<2>(r).setZero();
      ws.f.segment<2>(r).setZero();
      continue;
    }
    const double w = o.weighting ? out.weights(i) : 1.0;
    const Eigen::Vector2d m = law_.desired_features().segment<2>(r) + out.feature_error.segment<2>(r);
    const double Z = barrier_depth(o.interaction, measurement, law_.reference(), i);
    const Matrix26d L_m = point_interaction_matrix(m.x(), m.y(), Z);
    switch (o.interaction) {
      case InteractionEstimate::kCurrent: ws.A.middleRows<2>(r) = w * L_m; break;
      case InteractionEstimate::kDesired: ws.A.middleRows<2>(r) = w * L_star_.middleRows<2>(r); break;
      case InteractionEstimate::kMean: ws.A.middleRows<2>(r) = 0.5 * w * (L_m + L_star_.middleRows<2>(r)); break;
      case InteractionEstimate::kUserDefined: ws.A.middleRows<2>(r) = w * o.user_interaction.middleRows<2>(r); break;
    }
    ws.b.segment<2>(r) = w * out.feature_error.segment<2>(r);
    ws.f.segment<2>(r) = s_star_dot ? Eigen::Vector2d(w * s_star_dot->segment<2>(r)) : Eigen::Vector2d::Zero();

    // The barriers: p-dot = K_2x2 L_m v (the zoom's K-dot m is not known to the law).
    const Eigen::Vector2d p = measurement.pixels.col(i);
    const Matrix26d J_p_v = K_2x2 * L_m;
    const double distance[4] = {p.x() - bounds.u_min, bounds.u_max - p.x(), p.y() - bounds.v_min, bounds.v_max - p.y()};
    for (int border = 0; border < 4; ++border) {
      double& deepest = ws.deepest(border, i);
      deepest = std::isnan(deepest) ? distance[border] : std::max(deepest, distance[border]);
      if (!(distance[border] < c.band)) continue;
      // Towards the border the pixel moves at sign * p-dot: sign * p-dot <= gain (distance - held),
      // held = min(margin, deepest - kHoldGive). Kept at the margin itself, a point that comes back
      // into the image inside the margin would be asked for gain (margin - distance) inward at once
      // (50 px/s at the defaults), a jump of the twist when its row appears (docs/arena.md, the
      // replays); held where it entered, its row appears inactive (the point is moving inward) and
      // tightens continuously as the point goes deeper.
      const double sign = border % 2 == 0 ? -1.0 : 1.0;
      ws.G.row(ws.rows) = sign * J_p_v.row(border / 2);
      ws.h(ws.rows) = c.gain * (distance[border] - std::min(c.margin, deepest - kHoldGive));
      ws.row_point(ws.rows) = i;
      ws.row_border(ws.rows) = border;
      ws.signature.push_back(4 * i + border);
      ++ws.rows;
    }
  }
}

const LawOutput& VisibilityQpLaw::compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                          const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  // The unconstrained law: core's checks, weights, errors and diagnostics, and its twist.
  const LawOutput& unconstrained = law_.compute(camera, measurement, ws.law, s_star_dot);
  ws.output.weights = unconstrained.weights;
  ws.output.feature_error = unconstrained.feature_error;
  ws.output.task_error = unconstrained.task_error;
  ws.output.diagnostics = unconstrained.diagnostics;
  ws.qp = VisibilityQpDiagnostics{};
  stack(camera, measurement, ws, s_star_dot);
  ws.qp.constraints = ws.rows;
  const double lambda = unconstrained.diagnostics.gain;

  // The unconstrained minimiser: the law's own twist with eps = 0, else core's solve of the task
  // augmented by sqrt(eps) I (a ridge least squares; rank 6 always).
  Vector6d v = unconstrained.v_c;
  const bool fixed = options_.law.gain_matrix == GainMatrix::kFixedAtReference;
  const int task_rows = fixed ? 6 : 2 * size();
  // The cost's matrix: W L-hat, or C* W L-hat with C fixed (into the augmented task's top rows).
  if (fixed && options_.regularization > 0.0) ws.A_augmented.topRows(6).noalias() = law_.C_star() * ws.A;
  // The ridge relative to the task: eps times the mean squared singular value of the cost's
  // matrix, so that weights fading together do not hand the cost to the ridge; floored at
  // kFadedTaskFloor times the same at the reference, unweighted (every remaining weight below
  // about 1e-50). Unfloored, the ridge fell with it
  // to 1e-317 (paper-updated-L, seed 1, sweep variant 145: ||W L-hat|| = 8e-155), a subnormal
  // vpQuadProg's SVD did not converge on, and GSL aborted the process.
  ws.qp.regularization = 0.0;
  if (options_.regularization > 0.0) {
    const double task_scale = (fixed ? ws.A_augmented.topRows(6).squaredNorm() : ws.A.squaredNorm()) / 6.0;
    ws.qp.regularization = options_.regularization * std::max(task_scale, kFadedTaskFloor * reference_cost_scale_);
  }
  const double eps = ws.qp.regularization;
  if (eps > 0.0) {
    if (fixed) {
      ws.b_augmented.head(6).noalias() = law_.C_star() * ws.b;
      ws.f_augmented.head(6).noalias() = law_.C_star() * ws.f;
    } else {
      ws.A_augmented.topRows(task_rows) = ws.A;
      ws.b_augmented.head(task_rows) = ws.b;
      ws.f_augmented.head(task_rows) = ws.f;
    }
    ws.A_augmented.bottomRows<6>() = std::sqrt(eps) * Matrix6d::Identity();
    ws.b_augmented.tail<6>().setZero();
    ws.f_augmented.tail<6>().setZero();
    // A, b, f, lambda, C fixed (none: C = (A)^+ of the augmented task), D (none), full_diagnostics.
    const WeightedTaskInput in{ws.A_augmented, ws.b_augmented, Eigen::Ref<const Eigen::VectorXd>(ws.f_augmented),
                               lambda, std::nullopt, std::nullopt, false};
    Vector6d e;
    solve_weighted_task(in, ws.task_solver, v, e, ws.scratch_diagnostics);
  }

  // A convex QP whose unconstrained minimiser is feasible has it as its answer.
  ws.slack.setZero();
  ws.residual.head(ws.rows).noalias() = ws.G.topRows(ws.rows) * v;
  ws.residual.head(ws.rows) -= ws.h.head(ws.rows);
  if (ws.rows == 0 || ws.residual.head(ws.rows).maxCoeff() <= 0.0) {
    ws.output.v_c = v;
    ws.last_signature.clear();
  } else {
    solve_qp(ws);
  }
  // The bounds on |v| as core applies them (control.hpp): the whole twist scaled, its direction
  // kept. Not as QP bounds: vpQuadProg's active-set loop has no iteration cap, and box rows with
  // the slack rows can make it cycle (seen with bounds too tight for the barriers).
  const auto& bound = options_.law.control.max_velocity;
  ws.output.diagnostics.saturation_scale = bound ? saturation_scale(ws.output.v_c, *bound) : 1.0;
  ws.output.v_c *= ws.output.diagnostics.saturation_scale;
  if (bound && ws.output.diagnostics.saturation_scale < 1.0)
    for (int k = 0; k < 6; ++k)
      if (std::abs(ws.output.v_c(k)) >= (1.0 - 1e-12) * (*bound)(k)) ++ws.qp.active_bounds;
  return ws.output;
}

// min ||Q x - r||^2 over x = (v, sigma): Q = [Qm 0; sqrt(eps) I 0; 0 sqrt(rho) I], r = [-lambda bq + fq;
// 0; -sqrt(rho)/2], so that the slack costs rho (sigma^2 + sigma) + const; s.t. G v - sigma <= h,
// -sigma <= 0.
void VisibilityQpLaw::solve_qp(Workspace& ws) const {
  Workspace::Solver& s = *ws.solver;
  const bool fixed = options_.law.gain_matrix == GainMatrix::kFixedAtReference;
  const double lambda = ws.output.diagnostics.gain;
  const double eps = ws.qp.regularization;
  const double rho = options_.slack_penalty;
  const int p = ws.rows;
  const int task_rows = fixed ? 6 : 2 * size();
  const int cost_rows = task_rows + (eps > 0.0 ? 6 : 0) + p;
  const int vars = 6 + p;
  const int inequality_rows = 2 * p;

  // vpArray2D::resize keeps its buffer when the size does not change; the entries are all set here.
  s.Q.resize(static_cast<unsigned>(cost_rows), static_cast<unsigned>(vars), true);
  s.r.resize(static_cast<unsigned>(cost_rows), true);
  s.C.resize(static_cast<unsigned>(inequality_rows), static_cast<unsigned>(vars), true);
  s.d.resize(static_cast<unsigned>(inequality_rows), true);
  auto set_task_row = [&](int row, const Eigen::Matrix<double, 1, 6>& q, double target) {
    for (int j = 0; j < 6; ++j) s.Q[static_cast<unsigned>(row)][static_cast<unsigned>(j)] = q(j);
    s.r[static_cast<unsigned>(row)] = target;
  };
  if (fixed) {
    const Matrix6d Qm = law_.C_star() * ws.A;
    const Vector6d target = law_.C_star() * (-lambda * ws.b + ws.f);
    for (int row = 0; row < 6; ++row) set_task_row(row, Qm.row(row), target(row));
  } else {
    for (int row = 0; row < task_rows; ++row) set_task_row(row, ws.A.row(row), -lambda * ws.b(row) + ws.f(row));
  }
  int row = task_rows;
  if (eps > 0.0)
    for (int j = 0; j < 6; ++j, ++row) s.Q[static_cast<unsigned>(row)][static_cast<unsigned>(j)] = std::sqrt(eps);
  for (int j = 0; j < p; ++j, ++row) {
    s.Q[static_cast<unsigned>(row)][static_cast<unsigned>(6 + j)] = std::sqrt(rho);
    s.r[static_cast<unsigned>(row)] = -0.5 * std::sqrt(rho);
  }
  for (int j = 0; j < p; ++j) {
    const auto uj = static_cast<unsigned>(j);
    for (int k = 0; k < 6; ++k) s.C[uj][static_cast<unsigned>(k)] = ws.G(j, k);
    s.C[uj][static_cast<unsigned>(6 + j)] = -1.0;
    s.d[uj] = ws.h(j);
    s.C[static_cast<unsigned>(p + j)][static_cast<unsigned>(6 + j)] = -1.0;
  }

  // Warm start only from the same rows: vpQuadProg's active set is a list of row indices.
  ws.qp.warm_started = ws.signature == ws.last_signature;
  if (!ws.qp.warm_started) s.qp.resetActiveSet();
  ws.last_signature = ws.signature;
  if (!s.qp.solveQPi(s.Q, s.r, s.C, s.d, s.x))
    throw Error("vpQuadProg::solveQPi failed on the visibility QP with soft constraints (always feasible: " +
                std::to_string(p) + " barriers)");

  Vector6d v;
  for (int k = 0; k < 6; ++k) v(k) = s.x[static_cast<unsigned>(k)];
  bool finite = v.allFinite();
  for (int j = 0; j < p; ++j) finite = finite && std::isfinite(s.x[static_cast<unsigned>(6 + j)]);
  if (!finite)
    throw Error("vpQuadProg::solveQPi returned a non-finite answer on the visibility QP (" + std::to_string(p) +
                " barriers, ridge " + detail::to_text(eps) + ")");
  ws.output.v_c = v;
  ws.qp.solved_qp = true;
  for (int j = 0; j < p; ++j) {
    const double sigma = s.x[static_cast<unsigned>(6 + j)];
    ws.slack(j) = sigma;
    ws.qp.max_slack = std::max(ws.qp.max_slack, sigma);
    const double residual = ws.G.row(j).dot(v) - sigma - ws.h(j);
    if (std::abs(residual) <= 1e-9 * (1.0 + std::abs(ws.h(j)))) ++ws.qp.active_constraints;
  }
  ws.qp.slack_used = ws.qp.max_slack > options_.slack_tolerance;
}

}  // namespace wvs
