// Proposition 10: the weighted law is continuous (its change per step is O(dt)), the unweighted one
// jumps (O(1)) when a point leaves or enters the image; closed loop on paper-zoom at dt and dt / 10.
#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "propositions.hpp"
#include "wvs/simulation/scenario.hpp"
#include "wvs/io/scenario_yaml.hpp"
#include "wvs/simulation/simulator.hpp"
#include "wvs/errors.hpp"

namespace wvs::proofs {

Proposition weighted_law_is_continuous(bool weighting, const std::string& scenario_file) {
  Proposition p;
  p.title = weighting ? "Continuity: O(dt) with weights, O(1) without" : "Continuity with the weights OFF";
  p.equation = "Sec. III-B, Eq. (4)-(9); Sec. V, Fig. 2 vs Fig. 4";
  p.claim = "with weighted features the control law is continuous when features leave or enter the image; without "
            "weights it jumps";
  p.method = "closed-loop run (wvs::simulate_law) at dt and dt / 10: the largest step change "
             "max_k ||v_c(k) - v_c(k-1)|| shrinks ~10 times for an O(dt) law and stays for an O(1) jump";
  p.measure = "min(ratio of the weighted law / 5, 2 / ratio of the unweighted law)";
  p.comparison = Comparison::kAtLeast;
  p.bound = 1.0;  // ratio > 5 (half the ideal 10) weighted, < 2 unweighted
  const std::string file = scenario_file.empty() ? std::string(WVS_SOURCE_DIR) + "/scenarios/paper-zoom.yaml" : scenario_file;
  Scenario coarse = load_scenario(file);
  Scenario fine = coarse;
  fine.dt = coarse.dt / 10.0;
  SimulationOptions options;
  options.full_diagnostics = false;
  // The law claimed continuous: the weighted invariant law (Sec. IV-V), or, as a wrong variant,
  // the same law with the weights off.
  const LawKind claimed = weighting ? LawKind::kWeightedInvariant : LawKind::kInvariant;
  const LawKind other = LawKind::kInvariant;
  auto ratio_of = [&](LawKind kind, ContinuityMeasure& c, std::size_t& events) {
    const LawRun a = simulate_law(coarse, kind, options);
    const LawRun b = simulate_law(fine, kind, options);
    if (!a.completed || !b.completed)
      throw InvalidInput("scenario", "a run that completes", a.completed ? b.stop_reason : a.stop_reason);
    events = a.events.size();
    c = continuity(a, b);
    return c.ratio;
  };
  ContinuityMeasure c_claimed, c_other;
  std::size_t events_claimed = 0, events_other = 0;
  const double r_claimed = ratio_of(claimed, c_claimed, events_claimed);
  const double r_other = ratio_of(other, c_other, events_other);
  if (events_other == 0) throw InvalidInput("scenario", "a point that leaves or enters the image", "no visibility event");
  p.worst = std::min(r_claimed / 5.0, 2.0 / r_other);
  p.inputs = "scenario " + coarse.name + " (" + fmt(coarse.duration) + " s, zoom f x" + fmt(coarse.zoom.final_focal_scale) +
             ", a push; " + std::to_string(events_other) + " visibility events), dt = " + fmt(coarse.dt) + " s and " +
             fmt(fine.dt) + " s";
  p.notes.push_back(std::string(law_name(claimed)) + ": largest step change " + fmt(c_claimed.max_step_change) +
                    " at dt, " + fmt(c_claimed.max_step_change_at_dt_over_10) + " at dt / 10, ratio " + fmt(r_claimed) +
                    " (O(dt): ~10).");
  p.notes.push_back(std::string(law_name(other)) + ": largest step change " + fmt(c_other.max_step_change) +
                    " at dt, " + fmt(c_other.max_step_change_at_dt_over_10) + " at dt / 10, ratio " + fmt(r_other) +
                    " (a jump: ~1).");
  return p;
}

}  // namespace wvs::proofs
