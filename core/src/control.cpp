#include "wvs/control.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "wvs/check.hpp"
#include "wvs/task.hpp"

namespace wvs {

double AdaptiveGain::operator()(double x) const {
  // vpAdaptiveGain::initStandard: a = lambda(0) - lambda(inf), b = lambda'(0) / a, c = lambda(inf);
  // a within an epsilon of zero is a constant gain (b = 0).
  const double a = at_zero - at_infinity;
  const double b = std::fabs(a) <= std::numeric_limits<double>::epsilon() ? 0.0 : slope_at_zero / a;
  return a * std::exp(-b * x) + at_infinity;
}

void AdaptiveGain::validate(const std::string& path) const {
  detail::require_positive(path + "lambda.at_zero", at_zero);
  detail::require_positive(path + "lambda.at_infinity", at_infinity);
  detail::require_finite(path + "lambda.slope_at_zero", slope_at_zero);
  // lambda(0) < lambda(inf) makes b < 0 with a positive slope: lambda(x) then falls below zero as
  // ||e|| grows (a gain that reverses the robot), which no user means.
  if (!(at_zero >= at_infinity))
    throw InvalidInput(path + "lambda.at_infinity", "a gain at infinity <= the gain at zero (" + detail::to_text(at_zero) + ")",
                       detail::to_text(at_infinity));
  if (!(slope_at_zero >= 0.0))
    throw InvalidInput(path + "lambda.slope_at_zero", "a slope >= 0", detail::to_text(slope_at_zero));
}

void SmoothStart::validate(const std::string& path) const { detail::require_positive(path + "smooth_start.mu", mu); }

void ControlOptions::validate(const std::string& path) const {
  if (adaptive_gain) adaptive_gain->validate(path);
  if (smooth_start) smooth_start->validate(path);
  if (max_velocity) {
    for (int i = 0; i < 6; ++i) {
      const std::string field = path + "max_velocity[" + std::to_string(i) + "]";
      const double bound = (*max_velocity)(i);
      if (!(bound > 0.0) || !std::isfinite(bound))
        throw InvalidInput(field, "a finite bound > 0 (m/s or rad/s; leave a dof out with controlled_dof)",
                           detail::to_text(bound));
    }
  }
  if (!controlled_dof.any()) throw InvalidInput(path + "controlled_dof", "at least one controlled dof", "none");
}

double saturation_scale(const Vector6d& v, const Vector6d& max_velocity) {
  // vpRobot::saturateVelocities: the smallest max_i / |v_i| over the components beyond their bound.
  double scale = 1.0;
  for (int i = 0; i < 6; ++i) {
    const double magnitude = std::fabs(v(i));
    if (magnitude > max_velocity(i)) scale = std::min(scale, max_velocity(i) / magnitude);
  }
  return scale;
}

void apply_control(const ControlOptions& options, double lambda, const TaskTerms& terms, ControlState& state,
                   Vector6d& v, LawDiagnostics& diag) {
  // vpServo evaluates its vpAdaptiveGain at ||e1||_inf, e1 = L-hat^+ (s - s*): Eq. (4)'s e here.
  const double gain = options.adaptive_gain ? (*options.adaptive_gain)(terms.e.lpNorm<Eigen::Infinity>()) : lambda;
  diag.gain = gain;
  if (options.smooth_start) {
    // vpServo::computeControlLaw(t): d(0) is taken at the first call or when t is 0 (to within
    // an epsilon), then v = -lambda (d - d(0) exp(-mu t)).
    if (!(state.t >= 0.0) || !std::isfinite(state.t))
      throw InvalidInput("t", "a finite time >= 0 since the run began (s)", detail::to_text(state.t));
    if (!state.initial || std::fabs(state.t) < std::numeric_limits<double>::epsilon()) state.initial = terms.d;
    v = -gain * terms.d + gain * *state.initial * std::exp(-options.smooth_start->mu * state.t) + terms.v_ff;
  } else {
    v = -gain * terms.d + terms.v_ff;
  }
  diag.saturation_scale = 1.0;
  if (options.max_velocity) {
    diag.saturation_scale = saturation_scale(v, *options.max_velocity);
    v *= diag.saturation_scale;
  }
}

}  // namespace wvs
