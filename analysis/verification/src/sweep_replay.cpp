#include "wvs/verification/sweep_replay.hpp"

#include <string>

#include "wvs/errors.hpp"
#include "wvs/simulation/simulator.hpp"

namespace wvs {

SweepReplay replay_sweep_variant(const Scenario& scenario, const SweepOptions& options, int index) {
  scenario.validate();
  options.validate();
  if (index < 0 || index >= options.samples)
    throw InvalidInput("index", "a sample of the sweep, in [0, " + std::to_string(options.samples) + ") (its samples)",
                       std::to_string(index));
  require_step_count(scenario.duration, scenario.dt, options.max_steps);
  SweepReplay replay;
  // The same variant as run_sweep's sample `index`: its own generator, seeded with (seed, index).
  replay.variant = sweep_variant(scenario, options, index);
  replay.scenario = apply_variant(scenario, replay.variant);
  for (LawKind kind : scenario.laws) {
    LawReplay law;
    law.kind = kind;
    law.outcome = sweep_outcome(replay.scenario, kind, options, [&law](const StepView& view, double eigenvalue) {
      const LawDiagnostics& d = view.output.diagnostics;
      law.steps.push_back({view.t, d.measured_points, d.weighted_points, d.rank, d.controlled_dof, d.mode,
                           d.invariant_blend, eigenvalue});
    });
    replay.laws.push_back(std::move(law));
  }
  return replay;
}

}  // namespace wvs
