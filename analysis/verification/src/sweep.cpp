#include "wvs/verification/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/parallel/runs.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {
namespace {

using detail::kInf;
using detail::kNaN;

using detail::require_finite;

// The outcomes of one sample as bytes, every double bit for bit (wvs::run_indexed).
void encode_outcomes(const std::vector<SweepOutcome>& outcomes, ByteWriter& out) {
  out.put(static_cast<std::uint64_t>(outcomes.size()));
  for (const SweepOutcome& o : outcomes) {
    out.put(static_cast<std::uint8_t>(o.completed));
    out.put(static_cast<std::uint8_t>(o.positive));
    out.put(static_cast<std::uint8_t>(o.converged));
    out.put(o.min_eigenvalue);
    out.put(o.final_error);
    out.put(static_cast<std::int32_t>(o.steps));
    out.put(static_cast<std::int32_t>(o.fewest_measured));
    out.put(static_cast<std::uint8_t>(o.point_left));
    out.put(o.stop_reason);
    out.put(static_cast<std::int32_t>(o.failure));
  }
}

std::vector<SweepOutcome> decode_outcomes(ByteReader& in) {
  std::vector<SweepOutcome> outcomes(in.get<std::uint64_t>());
  for (SweepOutcome& o : outcomes) {
    o.completed = in.get<std::uint8_t>() != 0;
    o.positive = in.get<std::uint8_t>() != 0;
    o.converged = in.get<std::uint8_t>() != 0;
    o.min_eigenvalue = in.get<double>();
    o.final_error = in.get<double>();
    o.steps = in.get<std::int32_t>();
    o.fewest_measured = in.get<std::int32_t>();
    o.point_left = in.get<std::uint8_t>() != 0;
    o.stop_reason = in.get_string();
    o.failure = static_cast<SweepFailure>(in.get<std::int32_t>());
  }
  return outcomes;
}

// The robot's draws of sample `index` (SweepOptions::max_latency_frames, lag_spread), from a
// generator of their own so that the other draws of the sample stay those of a scenario without one.
void draw_robot(const Scenario& scenario, const SweepOptions& options, int index, SweepVariant& v) {
  std::seed_seq seq{options.seed, static_cast<unsigned>(index), 0x0b07u};
  std::mt19937_64 rng(seq);
  const int d = scenario.robot->latency_frames;
  const int max_latency = options.max_latency_frames >= 0 ? options.max_latency_frames : 2 * d + 2;
  v.latency_frames = std::uniform_int_distribution<int>(0, max_latency)(rng);
  v.lag_scale = std::exp(std::log(options.lag_spread) * std::uniform_real_distribution<double>(-1.0, 1.0)(rng));
}

}  // namespace

std::string_view failure_name(SweepFailure failure) {
  switch (failure) {
    case SweepFailure::kNone: return "stable";
    case SweepFailure::kAllPointsLost: return "all-points-lost";
    case SweepFailure::kTooFewPoints: return "too-few-points";
    case SweepFailure::kSingularS: return "S-singular";
    case SweepFailure::kStoppedOther: return "stopped-other";
    case SweepFailure::kDiverged: return "diverged";
    case SweepFailure::kNotConverged: return "not-converged";
    case SweepFailure::kNotPositive: return "not-positive";
  }
  return "?";
}

void SweepOptions::validate() const {
  if (samples < 1) throw InvalidInput("samples", "at least 1", std::to_string(samples));
  if (threads < 0) throw InvalidInput("threads", "a count >= 0 (0: all cores)", std::to_string(threads));
  thresholds.validate();
  require_finite("max_amplitude", max_amplitude);
  if (max_amplitude < 0.0) throw InvalidInput("max_amplitude", "a factor >= 0", detail::to_text(max_amplitude));
  require_finite("max_direction_angle", max_direction_angle);
  if (max_direction_angle < 0.0)
    throw InvalidInput("max_direction_angle", "an angle >= 0 (rad)", detail::to_text(max_direction_angle));
  require_finite("zoom_spread", zoom_spread);
  if (zoom_spread < 0.0 || zoom_spread >= 1.0) throw InvalidInput("zoom_spread", "a number in [0, 1)", detail::to_text(zoom_spread));
  require_finite("gain_spread", gain_spread);
  if (gain_spread < 1.0) throw InvalidInput("gain_spread", "a factor >= 1", detail::to_text(gain_spread));
  require_finite("shape_min", shape_min);
  require_finite("shape_max", shape_max);
  if (!(shape_min > 0.0) || shape_max < shape_min)
    throw InvalidInput("shape_min", "0 < shape_min <= shape_max", detail::to_text(shape_min));
  if (amplitude_bins < 1) throw InvalidInput("amplitude_bins", "at least 1", std::to_string(amplitude_bins));
  if (max_latency_frames < -1)
    throw InvalidInput("max_latency_frames", "a count >= 0 (-1: twice the scenario's + 2)", std::to_string(max_latency_frames));
  require_finite("lag_spread", lag_spread);
  if (lag_spread < 1.0) throw InvalidInput("lag_spread", "a factor >= 1", detail::to_text(lag_spread));
}

SweepVariant draw_variant(const Scenario& scenario, const SweepOptions& options, int index) {
  // Each sample has its own generator: the same variants whatever the number of threads.
  std::seed_seq seq{options.seed, static_cast<unsigned>(index), 0x5eedu};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  SweepVariant v;
  v.index = index;
  v.amplitude = options.max_amplitude * unit(rng);
  Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
  axis /= std::max(axis.norm(), 1e-12);
  v.direction_rotation = options.max_direction_angle * unit(rng) * axis;
  v.focal_scale = 1.0 + (scenario.zoom.final_focal_scale - 1.0) * (1.0 + options.zoom_spread * (2.0 * unit(rng) - 1.0));
  v.lambda = scenario.lambda * std::exp(std::log(options.gain_spread) * (2.0 * unit(rng) - 1.0));
  v.n = options.shape_min + (options.shape_max - options.shape_min) * unit(rng);
  v.m = options.shape_min + (options.shape_max - options.shape_min) * unit(rng);
  if (scenario.robot) draw_robot(scenario, options, index, v);
  // What is not drawn keeps the scenario's value (the draws above still advanced the generator).
  if (!options.draw_amplitude) v.amplitude = 1.0;
  if (!options.draw_direction) v.direction_rotation.setZero();
  if (!options.draw_zoom) v.focal_scale = scenario.zoom.final_focal_scale;
  if (!options.draw_gain) v.lambda = scenario.lambda;
  if (!options.draw_shape) {
    v.n = scenario.shape.n;
    v.m = scenario.shape.m;
  }
  return v;
}

SweepVariant sweep_variant(const Scenario& scenario, const SweepOptions& options, int index) {
  SweepVariant v = draw_variant(scenario, options, index);
  if (options.adjust_variant) options.adjust_variant(v);
  return v;
}

Scenario apply_variant(const Scenario& scenario, const SweepVariant& variant) {
  Scenario s = scenario;
  const Eigen::Matrix3d R = exp_se3((Vector6d() << Eigen::Vector3d::Zero(), variant.direction_rotation).finished()).R;
  for (Perturbation& p : s.perturbations) {
    p.twist.head<3>() = variant.amplitude * (R * p.twist.head<3>());
    p.twist.tail<3>() = variant.amplitude * (R * p.twist.tail<3>());
  }
  s.zoom.final_focal_scale = variant.focal_scale;
  s.lambda = variant.lambda;
  s.shape.n = variant.n;
  s.shape.m = variant.m;
  if (s.robot) {
    s.robot->latency_frames = variant.latency_frames;
    s.robot->time_constant *= variant.lag_scale;
  }
  return s;
}

namespace {

// The failure class of a run (SweepFailure), positivity aside.
SweepFailure classify(const LawRun& run, bool converged) {
  if (!run.completed) {
    switch (run.stop_cause) {
      case StopCause::kAllPointsLost: return SweepFailure::kAllPointsLost;
      case StopCause::kTooFewPoints: return SweepFailure::kTooFewPoints;
      case StopCause::kSingularS: return SweepFailure::kSingularS;
      default: return SweepFailure::kStoppedOther;
    }
  }
  if (converged) return SweepFailure::kNone;
  // Ending at (within 1 % of) its largest deviation in position or orientation: moving away.
  const bool away = run.final_position_error >= 0.99 * run.peak_position_deviation ||
                    run.final_orientation_error >= 0.99 * run.peak_orientation_deviation;
  return away ? SweepFailure::kDiverged : SweepFailure::kNotConverged;
}

}  // namespace

SweepOutcome sweep_outcome(const Scenario& scenario, LawKind kind, const SweepOptions& options,
                           const SweepStepObserver& observer) {
  const VerifyThresholds& th = options.thresholds;
  SweepOutcome o;
  StepChecker checker(scenario);
  double min_eig = kInf;
  SimulationOptions sim;
  sim.full_diagnostics = false;
  sim.max_steps = options.max_steps;
  // Positivity, lambda_min of sym(C W L (C W L-hat)^-1) with C = (W L-hat)^+, is defined for a
  // task of rank 6 solved by the pseudo-inverse. The laws that degrade gracefully are checked on
  // their nominal steps only (rank 6, invariant law unblended), and the continuous laws on none
  // (their C is not (W L-hat)^+): they are judged on convergence. The paper's laws are checked
  // at every step, as before.
  const bool graceful = degrades_gracefully(kind);
  // The arena's laws likewise (a QP with a binding barrier, or a predictive law, is not (W L-hat)^+).
  const bool continuous = task_inverse(kind) == TaskInverse::kContinuous || is_arena(kind);
  sim.observer = [&](const StepView& view) {
    const bool checked = !continuous && !(graceful && view.output.diagnostics.mode != LawMode::kNominal);
    const double e = checked ? checker(view).closed_loop_min_eigenvalue : kNaN;
    if (!std::isnan(e)) min_eig = std::min(min_eig, e);
    if (observer) observer(view, e);
  };
  try {
    const LawRun run = simulate_law(scenario, kind, sim);
    o.completed = run.completed;
    // Back near the reference by the end (the margins' and replays' test too).
    o.converged = converged(run, scenario.settling);
    o.final_error = run.final_error;
    o.steps = run.steps;
    o.fewest_measured = run.fewest_measured;
    o.point_left = run.fewest_measured < scenario.object_points.cols();
    o.stop_reason = run.stop_reason;
    o.failure = classify(run, o.converged);
  } catch (const Error& e) {
    o.stop_reason = e.what();
    o.failure = SweepFailure::kStoppedOther;
  }
  o.min_eigenvalue = std::isfinite(min_eig) || min_eig < 0.0 ? min_eig : kNaN;
  // No step checked (a continuous law): positive by default, the verdict is convergence.
  const bool unchecked = (graceful || continuous) && min_eig == kInf;
  o.positive = o.completed && (unchecked || (min_eig > th.min_eigenvalue && std::isfinite(min_eig)));
  if (o.failure == SweepFailure::kNone && !o.positive) o.failure = SweepFailure::kNotPositive;
  return o;
}

namespace {

void add(SweepFractions& f, const SweepOutcome& o) {
  ++f.samples;
  f.positive += o.positive ? 1.0 : 0.0;
  f.converged += o.converged ? 1.0 : 0.0;
  f.stable += o.positive && o.converged ? 1.0 : 0.0;
  f.point_left += o.point_left ? 1.0 : 0.0;
}
void normalize(SweepFractions& f) {
  if (f.samples == 0) {
    f.positive = f.converged = f.stable = f.point_left = kNaN;
    return;
  }
  f.positive /= f.samples;
  f.converged /= f.samples;
  f.stable /= f.samples;
  f.point_left /= f.samples;
}

}  // namespace

SweepResult run_sweep(const Scenario& scenario, const SweepOptions& options) {
  scenario.validate();
  options.validate();
  require_step_count(scenario.duration, scenario.dt, options.max_steps);
  SweepResult result;
  result.scenario = scenario.name;
  result.laws = scenario.laws;
  result.samples.resize(static_cast<std::size_t>(options.samples));
  for (int i = 0; i < options.samples; ++i) result.samples[i].variant = sweep_variant(scenario, options, i);

  // Sample i depends on (seed, i) alone: spread over threads and MPI processes (wvs::parallel),
  // gathered in index order, the same bits whatever the split.
  IndexedRunOptions run_options;
  run_options.threads = options.threads;
  run_options.progress = options.progress;
  const std::vector<std::vector<SweepOutcome>> outcomes = run_indexed<std::vector<SweepOutcome>>(
      options.samples, run_options,
      [&](int i) {
        const Scenario variant = apply_variant(scenario, result.samples[i].variant);
        std::vector<SweepOutcome> of_sample;
        for (LawKind kind : scenario.laws) of_sample.push_back(sweep_outcome(variant, kind, options));
        return of_sample;
      },
      encode_outcomes, decode_outcomes, "sample");
  for (int i = 0; i < options.samples; ++i) result.samples[i].outcomes = outcomes[i];

  const std::size_t laws = scenario.laws.size();
  const int bins = options.amplitude_bins;
  for (int b = 0; b <= bins; ++b) result.bin_edges.push_back(options.max_amplitude * b / bins);
  result.overall.assign(laws, {});
  result.by_amplitude.assign(laws, std::vector<SweepFractions>(static_cast<std::size_t>(bins)));
  result.failures.assign(laws, std::vector<int>(kSweepFailureCount, 0));
  for (const SweepSample& s : result.samples) {
    int bin = options.max_amplitude > 0.0 ? static_cast<int>(s.variant.amplitude / options.max_amplitude * bins) : 0;
    bin = std::clamp(bin, 0, bins - 1);
    for (std::size_t l = 0; l < laws; ++l) {
      add(result.overall[l], s.outcomes[l]);
      ++result.failures[l][static_cast<std::size_t>(s.outcomes[l].failure)];
      add(result.by_amplitude[l][static_cast<std::size_t>(bin)], s.outcomes[l]);
    }
  }
  for (std::size_t l = 0; l < laws; ++l) {
    normalize(result.overall[l]);
    for (SweepFractions& f : result.by_amplitude[l]) normalize(f);
  }
  return result;
}

}  // namespace wvs
