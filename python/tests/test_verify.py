"""verify() and sweep() against `wvs verify --json` and `wvs verify --sweep --json`."""

import json
import math

import pytest

import wvs
from conftest import SCENARIOS, assert_close, run_cli


def worst(w):
    if w.step < 0:
        return None
    value = w.value if math.isfinite(w.value) else str(w.value)  # the CLI writes std::to_string
    return {"value": value, "step": w.step, "t": w.t}


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_verify_equals_the_cli(wvs_program, scenario, tmp_path):
    cli = json.loads(run_cli(wvs_program, "verify", scenario, "--json", "--no-plots", "--quiet",
                             "--out", tmp_path).stdout)
    v = wvs.verify(scenario)
    ours = {"scenario": v.scenario, "passed": v.passed,
            "thresholds": {"min_eigenvalue": v.thresholds.min_eigenvalue, "max_wdot_ratio": v.thresholds.max_wdot_ratio},
            "laws": {}}
    for name, lv in v.laws.items():
        law = {"passed": lv.passed, "completed": lv.run.completed, "positive": lv.positive,
               "paper_condition": lv.paper_condition, "wdot_small": lv.wdot_small, "reason": lv.reason,
               "closed_loop_min_eigenvalue": worst(lv.closed_loop_min_eigenvalue),
               "paper_min_eigenvalue": worst(lv.paper_min_eigenvalue), "wdot_ratio": worst(lv.wdot_ratio),
               "delayed_spectral_radius": worst(lv.delayed_spectral_radius),
               "steps": len(lv.steps["t"])}
        if lv.exact is not None:
            law["exact_law"] = {"max_velocity_gap": lv.exact.max_velocity_gap,
                                "max_velocity_gap_time": lv.exact.max_velocity_gap_time,
                                "rms_velocity_gap": lv.exact.rms_velocity_gap,
                                "peak_velocity": lv.exact.peak_velocity,
                                "max_translation_gap": lv.exact.max_translation_gap,
                                "max_rotation_gap": lv.exact.max_rotation_gap,
                                "compared_steps": lv.exact.compared_steps, "completed": lv.exact.run.completed}
        ours["laws"][name] = law
    assert_close(ours, cli)


def test_the_exact_law_gap_is_split_by_units():
    # Translation (m/s) and rotation (rad/s) apart: each is the max of its per-step series, and the
    # whole twist's gap (units mixed) is their Euclidean combination at every step.
    v = wvs.verify(SCENARIOS[0])
    exact = [lv.exact for lv in v.laws.values() if lv.exact is not None]
    assert exact
    for e in exact:
        assert e.max_translation_gap == max(e.translation_gap)
        assert e.max_rotation_gap == max(e.rotation_gap)
        assert e.max_translation_gap > 0.0 and e.max_rotation_gap > 0.0
        for g, t, r in zip(e.gap, e.translation_gap, e.rotation_gap):
            assert math.isclose(g, math.hypot(t, r), rel_tol=1e-12, abs_tol=1e-300)


def test_the_worst_values_are_those_of_the_steps():
    v = wvs.verify(SCENARIOS[0], compare_exact_law=False)
    for lv in v.laws.values():
        steps = lv.steps
        if lv.closed_loop_min_eigenvalue.step >= 0:
            assert lv.closed_loop_min_eigenvalue.value == min(steps["closed_loop_min_eigenvalue"])
        assert lv.exact is None


def test_sweep_equals_the_cli(wvs_program, tmp_path):
    scenario = SCENARIOS[-1]
    cli = json.loads(run_cli(wvs_program, "verify", scenario, "--sweep", "--samples", 6, "--json", "--no-plots",
                             "--quiet", "--out", tmp_path).stdout)
    result = wvs.sweep(scenario, samples=6)
    ours = {"scenario": result.scenario, "samples": len(result.samples), "seed": 1, "laws": {}}
    for name in result.laws:
        f = result.overall[name]
        law = {"positive": f.positive, "converged": f.converged, "stable": f.stable, "point_left": f.point_left,
               "by_amplitude": [], "failures": result.failures[name]}
        for b, fb in enumerate(result.by_amplitude[name]):
            law["by_amplitude"].append({"amplitude_min": result.bin_edges[b], "amplitude_max": result.bin_edges[b + 1],
                                        "samples": fb.samples, "stable": None if math.isnan(fb.stable) else fb.stable,
                                        "point_left": None if math.isnan(fb.point_left) else fb.point_left})
        ours["laws"][name] = law
    assert_close(ours, cli)


def test_a_sweep_does_not_depend_on_its_threads():
    one = wvs.sweep(SCENARIOS[-1], wvs.SweepOptions(samples=4, threads=1))
    two = wvs.sweep(SCENARIOS[-1], samples=4, threads=2)
    def numbers(result):  # repr: NaN (a run that stopped) equals itself
        return [[(repr(o.min_eigenvalue), repr(o.final_error), o.stop_reason) for o in s.outcomes]
                for s in result.samples]

    assert numbers(one) == numbers(two)
