#include "wvs/verification/margins.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"
#include "wvs/parallel/runs.hpp"

namespace wvs {
namespace {

using detail::require_finite;

// The results of the bisections and the map as bytes, every double bit for bit (wvs::run_indexed).
void encode_bracket(const Bracket& b, ByteWriter& out) {
  out.put(b.stable);
  out.put(b.unstable);
  out.put(static_cast<std::int32_t>(b.evaluations));
}

Bracket decode_bracket(ByteReader& in) {
  Bracket b;
  b.stable = in.get<double>();
  b.unstable = in.get<double>();
  b.evaluations = in.get<std::int32_t>();
  return b;
}

void encode_integer_bracket(const IntegerBracket& b, ByteWriter& out) {
  out.put(static_cast<std::int32_t>(b.stable));
  out.put(static_cast<std::int32_t>(b.unstable));
  out.put(static_cast<std::int32_t>(b.evaluations));
}

IntegerBracket decode_integer_bracket(ByteReader& in) {
  IntegerBracket b;
  b.stable = in.get<std::int32_t>();
  b.unstable = in.get<std::int32_t>();
  b.evaluations = in.get<std::int32_t>();
  return b;
}

// The lowest failing index's error, the same on every process.
void throw_first_error(const std::vector<IndexedResult>& results, const char* what) {
  for (std::size_t i = 0; i < results.size(); ++i)
    if (!results[i].ok())
      throw InvalidInput("margins", "runs that can be simulated", std::string(what) + " " + std::to_string(i) + ": " + results[i].error);
}

// n values from lo to hi, evenly spaced in log (n = 1: lo).
std::vector<double> log_spaced(double lo, double hi, int n) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i)
    out.push_back(n == 1 ? lo : lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  return out;
}

// Up to n distinct whole numbers from 0 to hi, evenly spaced.
std::vector<int> whole_spaced(int hi, int n) {
  std::vector<int> out;
  for (int i = 0; i < n; ++i) {
    const int d = n == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(hi) * i / (n - 1)));
    if (out.empty() || d != out.back()) out.push_back(d);
  }
  return out;
}

}  // namespace

void MarginOptions::validate() const {
  require_finite("lambda_resolution", lambda_resolution);
  if (!(lambda_resolution > 0.0)) throw InvalidInput("lambda_resolution", "a relative resolution > 0", detail::to_text(lambda_resolution));
  require_finite("lambda_search_factor", lambda_search_factor);
  if (!(lambda_search_factor >= 2.0))
    throw InvalidInput("lambda_search_factor", "a factor >= 2", detail::to_text(lambda_search_factor));
  if (max_latency_frames < 0) throw InvalidInput("max_latency_frames", "a count >= 0", std::to_string(max_latency_frames));
  if (map_lambdas < 1) throw InvalidInput("map_lambdas", "at least 1", std::to_string(map_lambdas));
  if (map_latencies < 1) throw InvalidInput("map_latencies", "at least 1", std::to_string(map_latencies));
  require_finite("converged_fraction", converged_fraction);
  if (!(converged_fraction > 0.0 && converged_fraction < 1.0))
    throw InvalidInput("converged_fraction", "a fraction in (0, 1)", detail::to_text(converged_fraction));
  if (threads < 0) throw InvalidInput("threads", "a count >= 0 (0: all cores)", std::to_string(threads));
}

Bracket largest_stable_value(const std::function<bool(double)>& stable, double start, double resolution,
                             double search_factor) {
  if (!(start > 0.0) || !std::isfinite(start)) throw InvalidInput("start", "a finite value > 0", detail::to_text(start));
  if (!(resolution > 0.0)) throw InvalidInput("resolution", "a relative resolution > 0", detail::to_text(resolution));
  if (!(search_factor >= 2.0)) throw InvalidInput("search_factor", "a factor >= 2", detail::to_text(search_factor));
  Bracket b;
  auto probe = [&](double x) {
    ++b.evaluations;
    return stable(x);
  };
  if (probe(start)) {
    b.stable = start;
    for (double x = 2.0 * start; x <= start * search_factor; x *= 2.0) {
      if (!probe(x)) {
        b.unstable = x;
        break;
      }
      b.stable = x;
    }
    if (!b.bounded()) return b;  // stable up to the end of the search
  } else {
    b.unstable = start;
    for (double x = 0.5 * start; x >= start / search_factor; x *= 0.5) {
      if (probe(x)) {
        b.stable = x;
        break;
      }
      b.unstable = x;
    }
    if (std::isnan(b.stable)) return b;  // unstable down to the end of the search
  }
  // Geometric bisection: the midpoint in log, as the bracket spans a factor of 2 to start with.
  while (b.unstable / b.stable > 1.0 + resolution) {
    const double mid = std::sqrt(b.stable * b.unstable);
    if (probe(mid))
      b.stable = mid;
    else
      b.unstable = mid;
  }
  return b;
}

IntegerBracket largest_stable_integer(const std::function<bool(int)>& stable, int start, int limit) {
  if (start < 0) throw InvalidInput("start", "a whole number >= 0", std::to_string(start));
  if (limit < start) throw InvalidInput("limit", "at least the start (" + std::to_string(start) + ")", std::to_string(limit));
  IntegerBracket b;
  auto probe = [&](int x) {
    ++b.evaluations;
    return stable(x);
  };
  if (probe(start)) {
    b.stable = start;
    // Steps of 1, 2, 4, ... above the start, the last one at the limit.
    for (int step = 1; b.stable < limit; step *= 2) {
      const int x = std::min(start + step, limit);
      if (!probe(x)) {
        b.unstable = x;
        break;
      }
      b.stable = x;
    }
    if (!b.bounded()) return b;
  } else {
    b.unstable = start;
    for (int step = 1; b.unstable > 0; step *= 2) {
      const int x = std::max(start - step, 0);
      if (probe(x)) {
        b.stable = x;
        break;
      }
      b.unstable = x;
    }
    if (b.stable < 0) return b;
  }
  while (b.unstable - b.stable > 1) {
    const int mid = b.stable + (b.unstable - b.stable) / 2;
    if (probe(mid))
      b.stable = mid;
    else
      b.unstable = mid;
  }
  return b;
}

Scenario with_gain_and_latency(const Scenario& scenario, double lambda, int latency_frames) {
  Scenario s = scenario;
  s.lambda = lambda;
  if (!s.robot) s.robot = RobotModel{};
  s.robot->latency_frames = latency_frames;
  return s;
}

Scenario without_measurement_noise(const Scenario& scenario) {
  Scenario s = scenario;
  if (s.robot) {
    s.robot->pixel_noise = 0.0;
    s.robot->round_pixels = false;
    s.robot->dropout_probability = 0.0;
  }
  return s;
}

bool converges(const Scenario& scenario, LawKind kind, const MarginOptions& options) {
  SimulationOptions sim;
  sim.full_diagnostics = false;
  sim.max_steps = options.max_steps;
  LawRun run;
  try {
    run = simulate_law(scenario, kind, sim);
  } catch (const DegenerateConfiguration&) {
    return false;  // the law cannot even start (C* undefined): it does not converge
  }
  return converged(run, scenario.settling, options.converged_fraction);
}

MarginsResult compute_margins(const Scenario& scenario, const MarginOptions& options) {
  scenario.validate();
  options.validate();
  require_step_count(scenario.duration, scenario.dt, options.max_steps);
  const RobotModel robot = scenario.robot.value_or(RobotModel{});
  MarginsResult result;
  result.scenario = scenario.name;
  result.lambda = scenario.lambda;
  result.latency_frames = robot.latency_frames;
  result.camera_period = static_cast<double>(robot.frame_steps(scenario.dt)) * scenario.dt;
  const int laws = static_cast<int>(scenario.laws.size());
  result.laws.resize(static_cast<std::size_t>(laws));
  for (int l = 0; l < laws; ++l) result.laws[l].kind = scenario.laws[l];
  IndexedRunOptions run_options;
  run_options.threads = options.threads;

  // Progress counts this process's runs: those of the bisections as they happen, then the map's
  // (under mpirun each process has its share; rank 0 reports its own).
  std::atomic<int> runs{0};
  int planned = 0;
  const Scenario base = options.deterministic ? without_measurement_noise(scenario) : scenario;
  auto stable = [&](LawKind kind, double lambda, int latency) {
    ++runs;
    return converges(with_gain_and_latency(base, lambda, latency), kind, options);
  };
  if (options.progress)
    run_options.progress = [&](int, int) { options.progress(runs.load(), std::max(planned, runs.load())); };

  // Two bisections per law, one index each (a bisection is sequential): even indices the gain,
  // odd ones the latency. Each index runs on process index mod P; every process gets every result.
  planned = (2 * laws * 8 + Processes::count() - 1) / Processes::count();  // about 8 runs each, until the map is planned
  const std::vector<IndexedResult> brackets = run_indexed(2 * laws, run_options, [&](int task) {
    const LawKind kind = result.laws[static_cast<std::size_t>(task / 2)].kind;
    ByteWriter out;
    if (task % 2 == 0) {
      encode_bracket(largest_stable_value([&](double lambda) { return stable(kind, lambda, robot.latency_frames); },
                                          scenario.lambda, options.lambda_resolution, options.lambda_search_factor),
                     out);
    } else {
      const int start = std::min(robot.latency_frames, options.max_latency_frames);
      encode_integer_bracket(
          largest_stable_integer([&](int d) { return stable(kind, scenario.lambda, d); }, start, options.max_latency_frames),
          out);
    }
    return out.take();
  });
  throw_first_error(brackets, "bisection");
  int bisection_runs = 0;
  for (int task = 0; task < 2 * laws; ++task) {
    LawMargins& m = result.laws[static_cast<std::size_t>(task / 2)];
    ByteReader in(brackets[static_cast<std::size_t>(task)].bytes);
    if (task % 2 == 0) {
      m.gain = decode_bracket(in);
      bisection_runs += m.gain.evaluations;
    } else {
      m.latency = decode_integer_bracket(in);
      bisection_runs += m.latency.evaluations;
    }
  }

  // The map covers the margins found.
  double lambda_lo = scenario.lambda, lambda_hi = scenario.lambda;
  int latency_hi = robot.latency_frames;
  for (const LawMargins& m : result.laws) {
    if (!std::isnan(m.gain.stable)) lambda_lo = std::min(lambda_lo, m.gain.stable);
    lambda_hi = std::max(lambda_hi, m.gain.bounded() ? m.gain.unstable : m.gain.stable);
    latency_hi = std::max(latency_hi, m.latency.bounded() ? m.latency.unstable : m.latency.stable);
  }
  if (!std::isfinite(lambda_hi)) lambda_hi = scenario.lambda;
  result.map_lambdas = log_spaced(0.25 * lambda_lo, 1.5 * lambda_hi, options.map_lambdas);
  result.map_latencies = whole_spaced(std::min(latency_hi + 1, options.max_latency_frames), options.map_latencies);
  const int per_law = static_cast<int>(result.map_lambdas.size() * result.map_latencies.size());
  const int nd = static_cast<int>(result.map_latencies.size());
  planned = runs.load() + (laws * per_law + Processes::count() - 1) / Processes::count();
  const std::vector<IndexedResult> cells = run_indexed(laws * per_law, run_options, [&](int task) {
    const int cell = task % per_law;
    ByteWriter out;
    out.put(static_cast<std::uint8_t>(stable(result.laws[static_cast<std::size_t>(task / per_law)].kind,
                                             result.map_lambdas[static_cast<std::size_t>(cell / nd)],
                                             result.map_latencies[static_cast<std::size_t>(cell % nd)])));
    return out.take();
  });
  throw_first_error(cells, "map cell");
  for (int task = 0; task < laws * per_law; ++task) {
    const int cell = task % per_law;
    ByteReader in(cells[static_cast<std::size_t>(task)].bytes);
    MarginCell c;
    c.lambda = result.map_lambdas[static_cast<std::size_t>(cell / nd)];
    c.latency_frames = result.map_latencies[static_cast<std::size_t>(cell % nd)];
    c.stable = in.get<std::uint8_t>() != 0;
    result.laws[static_cast<std::size_t>(task / per_law)].map.push_back(c);
  }
  // Every run of every process: the bisections' evaluations and one per map cell.
  result.runs = bisection_runs + laws * per_law;
  return result;
}

}  // namespace wvs
