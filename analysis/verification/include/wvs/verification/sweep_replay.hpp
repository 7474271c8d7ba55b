#pragma once
/// @file sweep_replay.hpp
/// One variant of a sweep (sweep.hpp) run again alone: the scenario the sweep ran for sample
/// `index` (drawn from (seed, index) with the same draw flags, then SweepOptions::adjust_variant),
/// each law's outcome as the sweep judged it, and per step what that judgement rests on (the
/// weighted points, the rank and the dof the law controls, its mode, the closed-loop lambda_min).
/// `wvs verify --sweep ... --replay K` writes it beside the files of an ordinary `wvs simulate`
/// of the same scenario (run_experiment with ExperimentOptions::full_diagnostics off, the sweep's
/// real-time path: the same run bit for bit).

#include <limits>
#include <vector>

#include "wvs/simulation/scenario.hpp"
#include "wvs/task.hpp"
#include "wvs/verification/sweep.hpp"

namespace wvs {

/// One control step of a replayed run.
struct ReplayStep {
  double t = 0.0;  ///< s
  int measured = 0;
  int weighted = 0;
  int rank = 0;            ///< of W L-hat (LawDiagnostics::rank)
  int controlled_dof = 0;  ///< LawDiagnostics::controlled_dof
  LawMode mode = LawMode::kNominal;
  double invariant_blend = std::numeric_limits<double>::quiet_NaN();  ///< beta; NaN if the law does not blend
  /// lambda_min of sym(C W L (C W L-hat)^-1) where the sweep checks it (sweep_outcome), NaN elsewhere.
  double closed_loop_min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
};

/// One law on the replayed variant.
struct LawReplay {
  LawKind kind = LawKind::kImageBased;
  SweepOutcome outcome;  ///< what sweep.csv records for (index, law)
  std::vector<ReplayStep> steps;
};

struct SweepReplay {
  SweepVariant variant;
  Scenario scenario;            ///< the scenario with the variant applied (apply_variant)
  std::vector<LawReplay> laws;  ///< in the order of the scenario's laws
};

/// Replays sample `index` of run_sweep(scenario, options), every law of the scenario.
/// @throws wvs::InvalidInput("index", ...) if index is not in [0, options.samples); as run_sweep
///   if the scenario or the options are invalid.
SweepReplay replay_sweep_variant(const Scenario& scenario, const SweepOptions& options, int index);

}  // namespace wvs
