#include "wvs/verification/step_check.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <variant>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"
#include "wvs/invariant_space.hpp"
#include "wvs/verification/positivity.hpp"
#include "wvs/weight.hpp"

namespace wvs {
namespace {

using detail::kInf;
using detail::kNaN;

}  // namespace

void VerifyThresholds::validate() const {
  detail::require_finite("min_eigenvalue", min_eigenvalue);
  detail::require_finite("max_wdot_ratio", max_wdot_ratio);
  if (max_wdot_ratio < 0.0) throw InvalidInput("max_wdot_ratio", "a ratio >= 0", detail::to_text(max_wdot_ratio));
}

struct StepChecker::State {
  Scenario scenario;
  bool initialized = false;
  Matrix6Xd C_star;
  bool C_star_valid = false;
  MatrixX6d WL;        // W L, true
  Eigen::VectorXd r;   // W-dot (s - s*)
};

StepChecker::StepChecker(const Scenario& scenario) : state_(std::make_unique<State>()) { state_->scenario = scenario; }
StepChecker::~StepChecker() = default;
StepChecker::StepChecker(StepChecker&&) noexcept = default;
StepChecker& StepChecker::operator=(StepChecker&&) noexcept = default;

StepCheck StepChecker::operator()(const StepView& view) {
  State& st = *state_;
  const ServoLaw::Law& law_variant = view.law.law();
  const int n = view.law.size();
  const bool weighted = is_weighted(view.law.kind());
  const ImageBasedLaw* image_law = std::get_if<ImageBasedLaw>(&law_variant);
#ifdef WVS_WITH_ARENA
  // The arena's laws are checked on the linearisation of the image-based law they hold (the QP
  // laws': their unconstrained law, which they are while no barrier binds; mpc-visibility's: its
  // one-step law, docs/arena.md).
  if (const auto* qp = std::get_if<VisibilityQpLaw>(&law_variant)) image_law = &qp->unconstrained_law();
  if (const auto* mpc = std::get_if<PredictiveLaw>(&law_variant)) image_law = &mpc->one_step_law();
#endif
  const int rows_per_point = image_law != nullptr ? 2 : 3;
  const int k = rows_per_point * n;

  if (!st.initialized) {
    // C* = (W* L*)^+ as the law holds it (computed whatever its gain option).
    if (image_law != nullptr) st.C_star = image_law->C_star();
    else st.C_star = std::get<InvariantLaw>(law_variant).C_star();
    // The laws' rank rule (kRankThreshold): C* has the rank of W* L*.
    const int rank = numerical_rank(st.C_star);
    // A law with C recomputed does not need C*: the paper's condition is then left as NaN.
    st.C_star_valid = rank == 6;
    if (!st.C_star_valid && st.scenario.gain_matrix == GainMatrix::kFixedAtReference)
      throw DegenerateConfiguration("W* L* has rank " + std::to_string(rank) + " < 6: C* = (W* L*)^+ is undefined");
    st.WL.resize(k, 6);
    st.r.resize(k);
    st.initialized = true;
  }

  const Camera& camera = view.camera;
  const Eigen::Matrix3d K = camera.intrinsics.K();
  const Eigen::Matrix2d K_2x2 = K.topLeftCorner<2, 2>();
  // K-dot of the zoom, central difference (the profile is a smoothstep; h well inside it).
  const double h = 1e-5;
  const Eigen::Matrix3d K_dot = (st.scenario.zoom.at(st.scenario.camera, view.t + h).intrinsics.K() -
                                 st.scenario.zoom.at(st.scenario.camera, view.t - h).intrinsics.K()) /
                                (2.0 * h);
  const LawOutput& out = view.output;
  // The camera moves under the applied twist (the commanded one in the ideal loop, robot.hpp).
  const Vector6d v_total = view.v_applied + view.v_perturbation;
  const MatrixX6d* A = nullptr;

  // True W L and the dropped term W-dot (s - s*), row by row.
  st.WL.setZero();
  st.r.setZero();
  Eigen::VectorXd w_dot = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (!view.measurement.measured(i)) continue;
    const Eigen::Vector2d p = view.measurement.pixels.col(i);
    const Eigen::Vector2d m = camera.intrinsics.normalized(p);
    const double Z = view.c_points(2, i);
    const Matrix26d L_i = point_interaction_matrix(m.x(), m.y(), Z);
    if (image_law != nullptr) st.WL.middleRows<2>(2 * i) = out.weights(i) * L_i;
    if (weighted) {
      Eigen::Vector2d J_gamma_p;
      point_weight(p, camera.bounds, st.scenario.shape, J_gamma_p);
      // p-dot = K-dot m + K_2x2 m-dot, m-dot = L_i v (true image motion, zoom included).
      const Eigen::Vector2d p_dot = (K_dot * Eigen::Vector3d(m.x(), m.y(), 1.0)).head<2>() + K_2x2 * (L_i * v_total);
      w_dot(i) = J_gamma_p.dot(p_dot);
      st.r.segment(rows_per_point * i, rows_per_point) =
          w_dot(i) * out.feature_error.segment(rows_per_point * i, rows_per_point);
    }
  }
  if (const auto* ws = std::get_if<ImageBasedLaw::Workspace>(&view.workspace)) A = &ws->WL_hat();
#ifdef WVS_WITH_ARENA
  if (const auto* ws = std::get_if<VisibilityQpLaw::Workspace>(&view.workspace)) A = &ws->A;
  if (const auto* ws = std::get_if<PredictiveLaw::Workspace>(&view.workspace)) A = &ws->one_step.WL_hat();
#endif
  if (const auto* ws = std::get_if<InvariantLaw::Workspace>(&view.workspace)) {
    A = &ws->WL_hat();
    // L_q with the true depths and the true current K: T_m^-1 = T_p~^-1 N K (Eq. 15).
    const Eigen::Matrix3d N = image_normalization(camera.bounds);
    Eigen::Matrix2Xd m(2, n);
    Eigen::VectorXd Z(n);
    for (int i = 0; i < n; ++i) {
      const bool seen = view.measurement.measured(i);
      m.col(i) = seen ? camera.intrinsics.normalized(view.measurement.pixels.col(i)) : Eigen::Vector2d::Zero();
      Z(i) = seen ? view.c_points(2, i) : 1.0;
    }
    invariant_interaction_matrix(ws->space().T_inverse * N * K, m, ws->q(), Z, ws->redistributed_weights(), st.WL);
    for (int i = 0; i < n; ++i) st.WL.middleRows<3>(3 * i) *= out.weights(i);
  }

  if (A == nullptr) throw DegenerateConfiguration("verify: a law whose workspace holds no W L-hat");
  // The law's C: recomputed (W L-hat)^+, or fixed C*.
  const bool fixed = st.scenario.gain_matrix == GainMatrix::kFixedAtReference;
  const Matrix6Xd C = fixed ? st.C_star : pseudo_inverse(*A).matrix;
  const Matrix6d CWL = C * st.WL;
  const Matrix6d CWL_hat = C * (*A);

  StepCheck check;
  check.step = view.step;
  check.t = view.t;
  if (st.C_star_valid) check.paper_min_eigenvalue = min_symmetric_eigenvalue(st.C_star * st.WL);
  Eigen::PartialPivLU<Matrix6d> lu(CWL_hat);
  if (!(lu.rcond() > kSingularGainRcond)) {
    check.closed_loop_min_eigenvalue = -kInf;
    check.wdot_ratio = kNaN;
    return check;
  }
  // M = C W L (C W L-hat)^-1.
  const Matrix6d M = CWL * lu.inverse();
  check.closed_loop_min_eigenvalue = min_symmetric_eigenvalue(M);
  if (const auto& robot = st.scenario.robot; robot && robot->latency_frames <= kMaxDelayedFrames) {
    const double T = static_cast<double>(robot->frame_steps(st.scenario.dt)) * st.scenario.dt;
    check.delayed_spectral_radius = delayed_spectral_radius(M, st.scenario.lambda * T, robot->latency_frames);
  }
  const Vector6d term = lu.solve(C * st.r);
  const double v_norm = out.v_c.norm();
  if (term.norm() < 1e-12 && v_norm < 1e-12) check.wdot_ratio = 0.0;
  else check.wdot_ratio = v_norm > 0.0 ? term.norm() / v_norm : kInf;
  return check;
}

}  // namespace wvs
