#include "wvs/arena/predictive_law.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/interaction.hpp"

namespace wvs {

// The state of one call (the measured points, the camera) and the prediction at the last V asked
// for, shared by the cost and the constraints (SLSQP asks for both at the same V).
struct PredictiveLaw::Problem {
  nlopt::opt opt;
  const PredictiveLaw* law = nullptr;
  Workspace* ws = nullptr;
  // The current points (normalized, depth) and which are measured.
  Eigen::ArrayXd x0, y0, Z0, x_star, y_star;
  // exp(-lambda (j + 1) T) per step j of the horizon with a reference trajectory, else 0.
  Eigen::ArrayXd decay;
  MeasuredMask measured;
  // Per point: the weight of its term in the cost, gamma_uv^2 of the current pixel with
  // law.weighting (the paper's weights, held over the horizon), 1 without.
  Eigen::ArrayXd w2;
  Eigen::Array4Xd margin;  // per point: the margin held at each border (u_min, u_max, v_min, v_max)
  double fx = 1.0, skew = 0.0, fy = 1.0, u0 = 0.0, v0 = 0.0;
  ImageBounds bounds;
  // The prediction: x_ij, y_ij (row j * n + i, j = 0 .. Np-1 for s_{j+1}) and their sensitivities.
  Eigen::VectorXd x, y;
  Eigen::MatrixXd Sx, Sy;  // (Np n) x (6 Nc)
  std::vector<double> predicted_at;
  bool predicted_with_gradient = false;
  // Scratch of one point's propagation.
  Eigen::Matrix<double, 3, Eigen::Dynamic> S;
  // The callbacks' copies of NLopt's arrays: assigned, not constructed, so that they allocate at
  // the first evaluation only (std::vector::assign keeps its capacity).
  std::vector<double> V_copy, gradient_copy, c_copy, jacobian_copy, no_gradient;
};

namespace {

int arena_index(int j, int n, int i) { return j * n + i; }

}  // namespace

void PredictiveLawOptions::validate() const {
  if (prediction_horizon < 1 || prediction_horizon > 1000)
    throw InvalidInput("prediction_horizon", "Np in [1, 1000]", std::to_string(prediction_horizon));
  if (control_horizon < 1 || control_horizon > prediction_horizon)
    throw InvalidInput("control_horizon", "Nc in [1, Np = " + std::to_string(prediction_horizon) + "]",
                       std::to_string(control_horizon));
  detail::require_positive("period", period);
  detail::require_finite("velocity_weight", velocity_weight);
  if (velocity_weight < 0.0) throw InvalidInput("velocity_weight", "r >= 0", detail::to_text(velocity_weight));
  detail::require_finite("margin", margin);
  if (margin < 0.0) throw InvalidInput("margin", "a margin >= 0 (pixels)", detail::to_text(margin));
  for (int k = 0; k < 6; ++k)
    detail::require_positive("max_velocity[" + std::to_string(k) + "]", max_velocity(k));
  detail::require_positive("tolerance", tolerance);
  if (max_evaluations < 1) throw InvalidInput("max_evaluations", ">= 1", std::to_string(max_evaluations));
  detail::require_positive("constraint_tolerance", constraint_tolerance);
  law.validate();
  if (law.gain_matrix != GainMatrix::kRecomputed)
    throw InvalidInput("gain_matrix", "recomputed for the predictive law (it has no C)", "fixed_at_reference");
  if (law.interaction != InteractionEstimate::kCurrent && law.interaction != InteractionEstimate::kDesired)
    throw InvalidInput("interaction", "current or desired for the predictive law",
                       law.interaction == InteractionEstimate::kMean ? "mean" : "user");
  if (law.inverse != TaskInverse::kPseudo)
    throw InvalidInput("inverse", "pseudo for the predictive law", "continuous");
  if (law.control.adaptive_gain || law.control.smooth_start || law.control.max_velocity ||
      !law.control.controlled_dof.all())
    throw InvalidInput("control", "no adaptive gain, smooth start, saturation or dof mask for the predictive law "
                                  "(its bounds are max_velocity)",
                       "control options");
}

PredictiveLaw::PredictiveLaw(const PredictiveLawOptions& options, ReferenceFeatures reference)
    : options_(options), one_step_([&] {
        options.validate();
        // The one-step law (Np = Nc = 1, r = 0, no active constraint): classic (weighted with
        // law.weighting), lambda = 1 / T, or (1 - exp(-lambda T)) / T on the reference trajectory.
        ImageBasedLawOptions law;
        static_cast<LawOptions&>(law) = options.law;
        law.lambda = options.reference_trajectory ? -std::expm1(-options.law.lambda * options.period) / options.period
                                                  : 1.0 / options.period;
        return law;
      }(),
                                   std::move(reference)) {
  const int n = size();
  L_star_.resize(2 * n, 6);
  for (int i = 0; i < n; ++i) {
    const auto m_star = one_step_.desired_features().segment<2>(2 * i);
    L_star_.middleRows<2>(2 * i) = point_interaction_matrix(m_star.x(), m_star.y(), one_step_.reference().depths(i));
  }
}

PredictiveLaw::Workspace PredictiveLaw::make_workspace() const {
  const int n = size();
  const int Np = options_.prediction_horizon;
  const int dim = 6 * options_.control_horizon;
  Workspace ws;
  ws.one_step = one_step_.make_workspace();
  ws.problem = std::make_shared<Problem>();
  Problem& p = *ws.problem;
  p.opt = nlopt::opt(nlopt::LD_SLSQP, static_cast<unsigned>(dim));
  p.law = this;
  p.x0 = p.y0 = p.Z0 = Eigen::ArrayXd::Zero(n);
  p.w2 = Eigen::ArrayXd::Ones(n);
  p.x_star = p.y_star = Eigen::ArrayXd::Zero(n);
  p.decay = Eigen::ArrayXd::Zero(Np);
  if (options_.reference_trajectory)
    for (int j = 0; j < Np; ++j) p.decay(j) = std::exp(-options_.law.lambda * (j + 1) * options_.period);
  for (int i = 0; i < n; ++i) {
    p.x_star(i) = one_step_.desired_features()(2 * i);
    p.y_star(i) = one_step_.desired_features()(2 * i + 1);
  }
  p.measured = MeasuredMask::Constant(n, false);
  p.margin = Eigen::Array4Xd::Zero(4, n);
  p.x = p.y = Eigen::VectorXd::Zero(Np * n);
  p.Sx = p.Sy = Eigen::MatrixXd::Zero(Np * n, dim);
  p.S = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, dim);
  std::vector<double> lower(static_cast<std::size_t>(dim)), upper(static_cast<std::size_t>(dim));
  for (int k = 0; k < dim; ++k) {
    upper[static_cast<std::size_t>(k)] = options_.max_velocity(k % 6);
    lower[static_cast<std::size_t>(k)] = -options_.max_velocity(k % 6);
  }
  p.opt.set_lower_bounds(lower);
  p.opt.set_upper_bounds(upper);
  p.opt.set_xtol_rel(options_.tolerance);
  p.opt.set_ftol_rel(1e-12);
  p.opt.set_maxeval(options_.max_evaluations);
  ws.V.assign(static_cast<std::size_t>(dim), 0.0);
  ws.output.weights = Eigen::VectorXd::Zero(n);
  ws.output.feature_error = Eigen::VectorXd::Zero(2 * n);
  return ws;
}

namespace {

// The prediction of every measured point over the horizon, and with `gradient` its sensitivities
// to V: per point, q = (x, y, Z), q_{j+1} = q_j + T f(q_j, v_j), S_{j+1} = S_j + T (F S_j + B dv_j/dV),
// F = df/dq, B = df/dv = [L_x; L_y; Z-dot].
void predict(const PredictiveLawOptions& o, const MatrixX6d& L_star, PredictiveLaw::Problem& p,
             const std::vector<double>& V, bool gradient) {
  if (p.predicted_at == V && (p.predicted_with_gradient || !gradient)) return;
  const int n = static_cast<int>(p.x0.size());
  const int Np = o.prediction_horizon;
  const int Nc = o.control_horizon;
  const double T = o.period;
  const bool current = o.law.interaction == InteractionEstimate::kCurrent;
  for (int i = 0; i < n; ++i) {
    if (!p.measured(i)) continue;
    double x = p.x0(i), y = p.y0(i), Z = p.Z0(i);
    if (gradient) p.S.setZero();
    for (int j = 0; j < Np; ++j) {
      const int k = std::min(j, Nc - 1);
      const Eigen::Map<const Vector6d> v(V.data() + 6 * k);
      Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
      Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
      if (current) {
        B.topRows<2>() = point_interaction_matrix(x, y, Z);
        B.row(2) << 0.0, 0.0, -1.0, -y * Z, x * Z, 0.0;
        if (gradient) {
          const double vx = v(0), vy = v(1), vz = v(2), wx = v(3), wy = v(4), wz = v(5);
          F << vz / Z + y * wx - 2.0 * x * wy, x * wx + wz, (vx - x * vz) / (Z * Z),  //
              -y * wy - wz, vz / Z + 2.0 * y * wx - x * wy, (vy - y * vz) / (Z * Z),  //
              Z * wy, -Z * wx, -y * wx + x * wy;
        }
      } else {
        B.topRows<2>() = L_star.middleRows<2>(2 * i);
      }
      const Eigen::Vector3d f = B * v;
      if (gradient) {
        const Eigen::Matrix<double, 3, Eigen::Dynamic> FS = F * p.S;
        p.S += T * FS;
        p.S.middleCols<6>(6 * k) += T * B;
      }
      x += T * f(0);
      y += T * f(1);
      if (current) Z += T * f(2);
      const int row = arena_index(j, n, i);
      p.x(row) = x;
      p.y(row) = y;
      if (gradient) {
        p.Sx.row(row) = p.S.row(0);
        p.Sy.row(row) = p.S.row(1);
      }
    }
  }
  p.predicted_at = V;
  p.predicted_with_gradient = gradient;
}

double cost_callback(unsigned dim, const double* V, double* gradient, void* data) {
  auto& p = *static_cast<PredictiveLaw::Problem*>(data);
  p.V_copy.assign(V, V + dim);
  p.gradient_copy.assign(gradient != nullptr ? dim : 0, 0.0);
  const double c = p.law->cost(p.V_copy, p.gradient_copy, *p.ws);
  if (gradient != nullptr) std::copy(p.gradient_copy.begin(), p.gradient_copy.end(), gradient);
  return c;
}

void constraints_callback(unsigned m, double* result, unsigned dim, const double* V, double* gradient, void* data) {
  auto& p = *static_cast<PredictiveLaw::Problem*>(data);
  p.V_copy.assign(V, V + dim);
  p.c_copy.assign(m, 0.0);
  p.jacobian_copy.assign(gradient != nullptr ? static_cast<std::size_t>(m) * dim : 0, 0.0);
  p.law->constraints(p.V_copy, p.c_copy, p.jacobian_copy, *p.ws);
  std::copy(p.c_copy.begin(), p.c_copy.end(), result);
  if (gradient != nullptr) std::copy(p.jacobian_copy.begin(), p.jacobian_copy.end(), gradient);
}

}  // namespace

double PredictiveLaw::cost(const std::vector<double>& V, std::vector<double>& gradient, Workspace& ws) const {
  Problem& p = *ws.problem;
  const bool with_gradient = !gradient.empty();
  predict(options_, L_star_, p, V, with_gradient);
  const int n = size();
  const int dim = 6 * options_.control_horizon;
  Eigen::Map<Eigen::VectorXd> g(gradient.data(), with_gradient ? dim : 0);
  if (with_gradient) g.setZero();
  double c = 0.0;
  for (int j = 0; j < options_.prediction_horizon; ++j)
    for (int i = 0; i < n; ++i) {
      if (!p.measured(i)) continue;
      const int row = arena_index(j, n, i);
      // The target: s* (decay 0), or the reference trajectory s* + decay_j (s - s*).
      const double ex = p.x(row) - p.x_star(i) - p.decay(j) * (p.x0(i) - p.x_star(i));
      const double ey = p.y(row) - p.y_star(i) - p.decay(j) * (p.y0(i) - p.y_star(i));
      const double w2 = p.w2(i);
      c += w2 * (ex * ex + ey * ey);
      if (with_gradient) g += (2.0 * w2) * (ex * p.Sx.row(row) + ey * p.Sy.row(row)).transpose();
    }
  const Eigen::Map<const Eigen::VectorXd> v(V.data(), dim);
  c += options_.velocity_weight * v.squaredNorm();
  if (with_gradient) g += 2.0 * options_.velocity_weight * v;
  return c;
}

void PredictiveLaw::constraints(const std::vector<double>& V, std::vector<double>& c, std::vector<double>& jacobian,
                                Workspace& ws) const {
  Problem& p = *ws.problem;
  const bool with_gradient = !jacobian.empty();
  predict(options_, L_star_, p, V, with_gradient);
  const int n = size();
  const int dim = 6 * options_.control_horizon;
  std::fill(jacobian.begin(), jacobian.end(), 0.0);
  const ImageBounds& b = p.bounds;
  for (int j = 0; j < options_.prediction_horizon; ++j)
    for (int i = 0; i < n; ++i) {
      const int row = arena_index(j, n, i);
      const std::size_t first = 4 * static_cast<std::size_t>(row);
      if (!p.measured(i)) {
        for (std::size_t k = 0; k < 4; ++k) c[first + k] = -1.0;  // inactive
        continue;
      }
      const double u = p.fx * p.x(row) + p.skew * p.y(row) + p.u0;
      const double v = p.fy * p.y(row) + p.v0;
      c[first + 0] = (b.u_min + p.margin(0, i)) - u;
      c[first + 1] = u - (b.u_max - p.margin(1, i));
      c[first + 2] = (b.v_min + p.margin(2, i)) - v;
      c[first + 3] = v - (b.v_max - p.margin(3, i));
      if (!with_gradient) continue;
      for (int k = 0; k < dim; ++k) {
        const double du = p.fx * p.Sx(row, k) + p.skew * p.Sy(row, k);
        const double dv = p.fy * p.Sy(row, k);
        jacobian[(first + 0) * dim + k] = -du;
        jacobian[(first + 1) * dim + k] = du;
        jacobian[(first + 2) * dim + k] = -dv;
        jacobian[(first + 3) * dim + k] = dv;
      }
    }
}

const LawOutput& PredictiveLaw::compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                        const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  if (s_star_dot) throw InvalidInput("s_star_dot", "none for the predictive law (s* is constant over its horizon)",
                                     "a feed-forward");
  const LawOutput& one_step = one_step_.compute(camera, measurement, ws.one_step);
  ws.output.weights = one_step.weights;
  ws.output.feature_error = one_step.feature_error;
  ws.output.task_error = one_step.task_error;
  ws.output.diagnostics = one_step.diagnostics;
  ws.output.diagnostics.gain = std::numeric_limits<double>::quiet_NaN();
  ws.output.diagnostics.saturation_scale = 1.0;

  // The state of this call.
  Problem& p = *ws.problem;
  p.ws = &ws;
  p.fx = camera.intrinsics.fx;
  p.skew = camera.intrinsics.skew;
  p.fy = camera.intrinsics.fy;
  p.u0 = camera.intrinsics.u0;
  p.v0 = camera.intrinsics.v0;
  p.bounds = camera.bounds;
  const ImageBounds& b = camera.bounds;
  for (int i = 0; i < size(); ++i) {
    p.measured(i) = measurement.measured(i);
    if (!p.measured(i)) continue;
    const Eigen::Vector2d m = one_step_.desired_features().segment<2>(2 * i) + one_step.feature_error.segment<2>(2 * i);
    p.x0(i) = m.x();
    p.y0(i) = m.y();
    p.Z0(i) = options_.law.interaction == InteractionEstimate::kCurrent ? measurement.depths(i) : 1.0;
    // gamma_uv of the one-step law (weighted with law.weighting, 1 on a measured point otherwise).
    p.w2(i) = one_step.weights(i) * one_step.weights(i);
    const Eigen::Vector2d px = measurement.pixels.col(i);
    const double distance[4] = {px.x() - b.u_min, b.u_max - px.x(), px.y() - b.v_min, b.v_max - px.y()};
    for (int border = 0; border < 4; ++border) p.margin(border, i) = std::min(options_.margin, distance[border]);
  }
  p.predicted_at.clear();

  // Warm start: the last solution shifted by one period (v_1 .. v_{Nc-1}, v_{Nc-1}); the one-step
  // law's twist, clipped to the bounds, at the first call.
  const int Nc = options_.control_horizon;
  std::vector<double>& V = ws.V;
  if (ws.has_solution) {
    std::rotate(V.begin(), V.begin() + 6, V.end());
    if (Nc > 1) std::copy(V.end() - 12, V.end() - 6, V.end() - 6);
  } else {
    for (int k = 0; k < 6 * Nc; ++k) V[static_cast<std::size_t>(k)] = one_step.v_c(k % 6);
  }
  for (int k = 0; k < 6 * Nc; ++k) {
    const double bound = options_.max_velocity(k % 6);
    V[static_cast<std::size_t>(k)] = std::clamp(V[static_cast<std::size_t>(k)], -bound, bound);
  }

  p.opt.remove_inequality_constraints();
  p.opt.set_min_objective(cost_callback, &p);
  const int m = constraint_count();
  p.opt.add_inequality_mconstraint(constraints_callback, &p,
                                   std::vector<double>(static_cast<std::size_t>(m), options_.constraint_tolerance * 1e-3));
  PredictiveDiagnostics& d = ws.predictive;
  d = PredictiveDiagnostics{};
  double value = 0.0;
  try {
    d.status = static_cast<int>(p.opt.optimize(V, value));
  } catch (const nlopt::roundoff_limited&) {
    d.status = static_cast<int>(nlopt::ROUNDOFF_LIMITED);
    d.message = "roundoff-limited (the last iterate is used)";
  } catch (const nlopt::forced_stop&) {
    d.status = static_cast<int>(nlopt::FORCED_STOP);
    d.message = "forced stop";
  } catch (const std::runtime_error& e) {
    d.status = static_cast<int>(nlopt::FAILURE);
    d.message = std::string("failure: ") + e.what();
  }
  d.evaluations = p.opt.get_numevals();
  for (double v : V)
    if (!std::isfinite(v)) {
      // A non-finite iterate is never sent: hold still and say so.
      std::fill(V.begin(), V.end(), 0.0);
      d.message += d.message.empty() ? "non-finite iterate: zero twist" : "; non-finite iterate: zero twist";
      break;
    }
  p.no_gradient.clear();
  d.cost = cost(V, p.no_gradient, ws);
  p.c_copy.assign(static_cast<std::size_t>(m), 0.0);
  constraints(V, p.c_copy, p.no_gradient, ws);
  for (double ci : p.c_copy) {
    d.max_violation = std::max(d.max_violation, ci);
    if (ci > -1e-6) ++d.active_constraints;
  }
  d.feasible = d.max_violation <= options_.constraint_tolerance;
  ws.has_solution = true;
  ws.output.v_c = Eigen::Map<const Vector6d>(V.data());
  return ws.output;
}

}  // namespace wvs
