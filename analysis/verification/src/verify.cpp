#include "wvs/verification/verify.hpp"

#include <algorithm>
#include <cmath>

#include "wvs/check.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

void track_min(WorstValue& worst, double value, const StepCheck& c) {
  if (std::isnan(value)) return;
  if (worst.step < 0 || value < worst.value) worst = {value, c.step, c.t};
}
void track_max(WorstValue& worst, double value, const StepCheck& c) {
  if (std::isnan(value)) return;
  if (worst.step < 0 || value > worst.value) worst = {value, c.step, c.t};
}

// Four significant digits (%.4g) for the reasons of a verdict.
std::string number(double x) { return detail::format_number(x, 4); }

}  // namespace

Verification verify_scenario(const Scenario& scenario, const VerifyOptions& options) {
  scenario.validate();
  options.thresholds.validate();
  require_step_count(scenario.duration, scenario.dt, options.max_steps);
  Verification result;
  result.scenario = scenario.name;
  result.thresholds = options.thresholds;
  result.passed = true;
  const VerifyThresholds& th = options.thresholds;

  for (LawKind kind : scenario.laws) {
    LawVerification lv;
    lv.kind = kind;
    StepChecker checker(scenario);
    std::vector<Vector6d> v9;
    SimulationOptions sim;
    sim.max_steps = options.max_steps;
    sim.observer = [&](const StepView& view) {
      lv.steps.push_back(checker(view));
      v9.push_back(view.output.v_c);
    };
    if (options.progress) sim.progress = [&](double t) { options.progress(kind, false, t); };
    try {
      lv.run = simulate_law(scenario, kind, sim);
    } catch (const DegenerateConfiguration& e) {
      lv.run.kind = kind;
      lv.run.completed = false;
      lv.run.stop_reason = e.what();
    }
    for (const StepCheck& c : lv.steps) {
      track_min(lv.paper_min_eigenvalue, c.paper_min_eigenvalue, c);
      track_min(lv.closed_loop_min_eigenvalue, c.closed_loop_min_eigenvalue, c);
      track_max(lv.wdot_ratio, c.wdot_ratio, c);
      track_max(lv.delayed_spectral_radius, c.delayed_spectral_radius, c);
    }
    const bool any = !lv.steps.empty();
    lv.positive = any && lv.closed_loop_min_eigenvalue.value > th.min_eigenvalue;
    lv.paper_condition = any && lv.paper_min_eigenvalue.value > th.min_eigenvalue;
    lv.wdot_small = any && !(lv.wdot_ratio.value > th.max_wdot_ratio);
    // With a robot the delay enters the verdict (step_check.hpp); a latency beyond the check's
    // reach leaves it out (the radius stays NaN) and says so.
    const bool delay_checked = scenario.robot && lv.delayed_spectral_radius.step >= 0;
    if (delay_checked) lv.delay_stable = lv.delayed_spectral_radius.value < 1.0;
    lv.passed = lv.run.completed && lv.positive && lv.wdot_small && lv.delay_stable;
    auto add_reason = [&](const std::string& why) { lv.reason += (lv.reason.empty() ? "" : "; ") + why; };
    if (!lv.positive)
      add_reason("closed-loop lambda_min = " + number(lv.closed_loop_min_eigenvalue.value) + " <= " +
                 number(th.min_eigenvalue) + " at t = " + number(lv.closed_loop_min_eigenvalue.t) + " s");
    if (!lv.wdot_small)
      add_reason("W-dot ratio = " + number(lv.wdot_ratio.value) + " > " + number(th.max_wdot_ratio) + " at t = " +
                 number(lv.wdot_ratio.t) + " s");
    if (!lv.delay_stable)
      add_reason("delayed-loop spectral radius = " + number(lv.delayed_spectral_radius.value) + " >= 1 at t = " +
                 number(lv.delayed_spectral_radius.t) + " s");
    if (!lv.run.completed) add_reason("the run stopped " + lv.run.stop_reason);

    if (options.compare_exact_law && kind == LawKind::kWeightedImageBased) {
      ExactLawComparison cmp;
      std::vector<Vector6d> v8;
      SimulationOptions sim8;
      sim8.exact_weight_rate = true;
      sim8.max_steps = options.max_steps;
      sim8.observer = [&](const StepView& view) { v8.push_back(view.output.v_c); };
      if (options.progress) sim8.progress = [&](double t) { options.progress(kind, true, t); };
      cmp.run = simulate_law(scenario, kind, sim8);
      cmp.compared_steps = static_cast<int>(std::min(v8.size(), v9.size()));
      double sum_sq = 0.0;
      for (int s = 0; s < cmp.compared_steps; ++s) {
        const double gap = (v8[s] - v9[s]).norm();
        const double t = lv.steps[s].t;
        cmp.t.push_back(t);
        cmp.gap.push_back(gap);
        const double translation = (v8[s].head<3>() - v9[s].head<3>()).norm();
        const double rotation = (v8[s].tail<3>() - v9[s].tail<3>()).norm();
        cmp.translation_gap.push_back(translation);
        cmp.rotation_gap.push_back(rotation);
        cmp.max_translation_gap = std::max(cmp.max_translation_gap, translation);
        cmp.max_rotation_gap = std::max(cmp.max_rotation_gap, rotation);
        sum_sq += gap * gap;
        if (gap > cmp.max_velocity_gap) {
          cmp.max_velocity_gap = gap;
          cmp.max_velocity_gap_time = t;
        }
        cmp.peak_velocity = std::max(cmp.peak_velocity, v9[s].norm());
      }
      cmp.rms_velocity_gap = cmp.compared_steps > 0 ? std::sqrt(sum_sq / cmp.compared_steps) : 0.0;
      lv.exact = std::move(cmp);
    }
    result.passed = result.passed && lv.passed;
    result.laws.push_back(std::move(lv));
  }
  return result;
}

}  // namespace wvs
