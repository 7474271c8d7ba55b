#include "wvs/tuning/basin_tuning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nlopt_status.hpp"
#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {
namespace {

using detail::kNaN;

using detail::require_finite;

// The candidate's scenario: its shape and gain, this one law.
Scenario candidate_scenario(const Scenario& scenario, LawKind law, double n, double m, double lambda) {
  Scenario s = scenario;
  s.shape = {n, m};
  s.lambda = lambda;
  s.laws = {law};
  return s;
}

// The sweep of a candidate: the sweep's variants drawn from `seed`, with the candidate's shape (and
// gain, if tuned) put in.
SweepResult candidate_sweep(const Scenario& candidate, const BasinTuningOptions& options, double n, double m,
                            double lambda, unsigned seed) {
  SweepOptions sweep = options.sweep;
  sweep.seed = seed;
  sweep.adjust_variant = [&](SweepVariant& v) {
    v.n = n;
    v.m = m;
    if (options.tune_lambda) v.lambda = lambda;
  };
  return run_sweep(candidate, sweep);
}

// Whether the law ended stable on each variant (the sweep's criterion: positive and converged).
std::vector<bool> stable_per_variant(const SweepResult& sweep) {
  std::vector<bool> stable;
  for (const SweepSample& sample : sweep.samples)
    stable.push_back(sample.outcomes.front().positive && sample.outcomes.front().converged);
  return stable;
}

struct Box {
  std::vector<double> lower, upper;
};

Box search_box(const Scenario& scenario, const BasinTuningOptions& o) {
  Box box{{o.min_order, o.min_order}, {o.max_order, o.max_order}};
  if (o.tune_lambda) {
    box.lower.push_back(o.min_lambda_factor * scenario.lambda);
    box.upper.push_back(o.max_lambda_factor * scenario.lambda);
  }
  return box;
}

struct ObjectiveData {
  const Scenario* scenario;
  const BasinTuningOptions* options;
  BasinTuningResult* result;
};

double nlopt_basin_objective(unsigned dimensions, const double* x, double* gradient, void* data) {
  (void)gradient;  // DIRECT asks for none
  auto& d = *static_cast<ObjectiveData*>(data);
  const double lambda = dimensions == 3 ? x[2] : d.scenario->lambda;
  BasinEvaluation e = evaluate_basin(*d.scenario, *d.options, x[0], x[1], lambda);
  e.index = static_cast<int>(d.result->evaluations.size());
  d.result->evaluations.push_back(e);
  if (d.options->progress) d.options->progress(e.index + 1, d.options->max_evaluations);
  return e.objective;
}

}  // namespace

void BasinTuningOptions::validate() const {
  if (!is_weighted(law))
    throw InvalidInput("law", "a weighted law (weighted-ibvs, weighted-invariant or their variants)", std::string(law_name(law)));
  sweep.validate();
  require_finite("min_order", min_order);
  require_finite("max_order", max_order);
  if (!(min_order > 0.0) || !(max_order > min_order))
    throw InvalidInput("min_order", "0 < min_order < max_order", detail::to_text(min_order) + ", " + detail::to_text(max_order));
  require_finite("min_lambda_factor", min_lambda_factor);
  require_finite("max_lambda_factor", max_lambda_factor);
  if (!(min_lambda_factor > 0.0) || !(max_lambda_factor > min_lambda_factor))
    throw InvalidInput("min_lambda_factor", "0 < min_lambda_factor < max_lambda_factor",
                       detail::to_text(min_lambda_factor) + ", " + detail::to_text(max_lambda_factor));
  require_finite("min_continuity_ratio", min_continuity_ratio);
  if (min_continuity_ratio < 0.0)
    throw InvalidInput("min_continuity_ratio", "a ratio >= 0", detail::to_text(min_continuity_ratio));
  if (eq2) eq2->validate();
  if (max_evaluations < 1) throw InvalidInput("max_evaluations", "at least 1", std::to_string(max_evaluations));
  if (holdout_seed && *holdout_seed == sweep.seed)
    throw InvalidInput("holdout_seed", "a seed other than the sweep's (" + std::to_string(sweep.seed) + ")",
                       std::to_string(*holdout_seed));
}

double sign_test_p_value(int gained, int lost) {
  if (gained < 0 || lost < 0)
    throw InvalidInput("gained, lost", "counts >= 0", std::to_string(gained) + ", " + std::to_string(lost));
  const int n = gained + lost;
  if (n == 0) return 1.0;
  // P(X <= k) for X ~ Binomial(n, 1/2), summed in logs (n may be thousands).
  const int k = std::min(gained, lost);
  double tail = 0.0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

BasinEvaluation evaluate_basin(const Scenario& scenario, const BasinTuningOptions& options, double n, double m,
                               double lambda) {
  BasinEvaluation e;
  e.n = n;
  e.m = m;
  e.lambda = lambda;
  const Scenario candidate = candidate_scenario(scenario, options.law, n, m, lambda);

  // The basin: the sweep's variants with the candidate's shape (and gain, if tuned) put in.
  const SweepResult basin = candidate_sweep(candidate, options, n, m, lambda, options.sweep.seed);
  e.stable_fraction = basin.overall.front().stable;

  // Continuity on the scenario itself: the largest velocity change per step at dt against dt / 10
  // (about 10 for a continuous law, about 1 for one that jumps).
  SimulationOptions sim;
  sim.max_steps = options.sweep.max_steps;
  const LawRun coarse = simulate_law(candidate, options.law, sim);
  Scenario fine_scenario = candidate;
  fine_scenario.dt = candidate.dt / 10.0;
  const LawRun fine = simulate_law(fine_scenario, options.law, sim);
  e.continuity_ratio = continuity(coarse, fine).ratio;
  e.continuous = coarse.completed && fine.completed && e.continuity_ratio >= options.min_continuity_ratio;

  // The penalty: how far from feasible, in units that are each about 1 at a clear miss.
  double violation = 0.0;
  if (!e.continuous) {
    const double ratio = std::isnan(e.continuity_ratio) ? 0.0 : e.continuity_ratio;
    violation += std::max(0.0, options.min_continuity_ratio - ratio) / std::max(options.min_continuity_ratio, 1.0) +
                 ((coarse.completed && fine.completed) ? 0.0 : 1.0);
  }
  if (options.eq2) {
    const Eq2Check c = check(*options.eq2, n, m);
    e.satisfies_eq2 = c.satisfies;
    if (!c.satisfies)
      violation += std::max({0.0, -c.margin_beta, -c.margin_half_beta, -c.margin_beta_mirror, -c.margin_half_beta_mirror}) +
                   1e-3;
  }
  e.feasible = e.continuous && e.satisfies_eq2.value_or(true);
  e.objective = e.feasible ? e.stable_fraction : -1.0 - violation;
  return e;
}

BasinTuningResult tune_basin(const Scenario& scenario, const BasinTuningOptions& options) {
  scenario.validate();
  options.validate();
  BasinTuningResult result;
  result.scenario = scenario.name;
  result.law = options.law;

  // References, with the scenario's lambda, evaluated first: they are candidates too (with Eq. (2)
  // the feasible wedge is thin, and a global search over the box may not land in it near its
  // vertex, the exact pair), so the answer is never worse than a reference.
  auto reference = [&](double n, double m, std::string label) {
    BasinEvaluation e = evaluate_basin(scenario, options, n, m, scenario.lambda);
    e.index = -1;
    e.label = std::move(label);
    result.references.push_back(e);
  };
  reference(4.0, 4.0, "n = m = 4");
  reference(scenario.shape.n, scenario.shape.m, "scenario's shape");
  if (options.eq2) {
    const ExactPair exact = exact_pair(*options.eq2);
    if (exact.usable) reference(exact.n, exact.m, "exact Eq. (2) pair");
  }
  const Box box = search_box(scenario, options);
  const auto dimensions = static_cast<unsigned>(box.lower.size());
  nlopt::opt opt(nlopt::GN_DIRECT_L, dimensions);
  opt.set_lower_bounds(box.lower);
  opt.set_upper_bounds(box.upper);
  ObjectiveData data{&scenario, &options, &result};
  opt.set_max_objective(nlopt_basin_objective, &data);
  opt.set_maxeval(options.max_evaluations);
  // A fraction of `samples` runs cannot improve by less than 1 / samples: no finer stop.
  opt.set_ftol_abs(0.5 / options.sweep.samples);
  std::vector<double> x(dimensions);
  for (unsigned k = 0; k < dimensions; ++k) x[k] = 0.5 * (box.lower[k] + box.upper[k]);
  double best_value = kNaN;
  nlopt::result status = nlopt::FAILURE;
  try {
    status = opt.optimize(x, best_value);
  } catch (const nlopt::roundoff_limited&) {
    status = nlopt::ROUNDOFF_LIMITED;
  } catch (const nlopt::forced_stop&) {
    status = nlopt::FORCED_STOP;
  } catch (const InvalidInput&) {
    throw;  // a candidate's sweep refused its input: the caller's error, not the optimiser's
  } catch (const std::exception& e) {
    result.message = e.what();
  }
  result.status = detail::nlopt_name(status);

  // The best feasible candidate, references first: the first of equals, so that a tie keeps
  // n = m = 4 (or the scenario's shape) and the answer does not depend on the order of ties.
  const BasinEvaluation* best = nullptr;
  for (const auto* candidates : {&result.references, &result.evaluations})
    for (const BasinEvaluation& e : *candidates)
      if (e.feasible && (!best || e.objective > best->objective)) best = &e;
  result.usable = best != nullptr;
  if (best) result.best = *best;
  if (result.message.empty())
    result.message = best ? "best feasible candidate of " + std::to_string(result.evaluations.size()) + " evaluations and " +
                                 std::to_string(result.references.size()) + " references"
                          : "no candidate met the constraints (continuity" + std::string(options.eq2 ? ", Eq. (2)" : "") + ")";


  // The answer and the references again, on variants that no choice saw.
  if (best && options.holdout_seed) {
    result.holdout_seed = *options.holdout_seed;
    auto held_out = [&](const BasinEvaluation& e) {
      return stable_per_variant(candidate_sweep(candidate_scenario(scenario, options.law, e.n, e.m, e.lambda), options,
                                                e.n, e.m, e.lambda, *options.holdout_seed));
    };
    const std::vector<bool> answer = held_out(result.best);
    const auto fraction = [](const std::vector<bool>& v) {
      return static_cast<double>(std::count(v.begin(), v.end(), true)) / static_cast<double>(v.size());
    };
    for (const BasinEvaluation& ref : result.references) {
      const std::vector<bool> other = held_out(ref);
      HoldoutComparison c;
      c.reference = ref.label;
      c.answer_stable_fraction = fraction(answer);
      c.reference_stable_fraction = fraction(other);
      for (std::size_t i = 0; i < answer.size(); ++i) {
        c.gained += answer[i] && !other[i];
        c.lost += other[i] && !answer[i];
      }
      c.p_value = sign_test_p_value(c.gained, c.lost);
      result.holdout.push_back(c);
    }
  }
  return result;
}

}  // namespace wvs
