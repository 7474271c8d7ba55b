"""tune(), exact_pair() and check() against `wvs tune --json`."""

import json

import pytest

import wvs
from conftest import assert_close, run_cli


def check_json(c):
    return {"n": c.n, "m": c.m, "satisfies": c.satisfies, "satisfies_eq2": c.satisfies_eq2,
            "satisfies_eq3": c.satisfies_eq3, "x_beta": c.x_beta, "x_half_beta": c.x_half_beta,
            "required_at_beta": c.required_at_beta, "required_at_half_beta": c.required_at_half_beta,
            "gamma_at_beta": c.gamma_at_beta, "gamma_at_half_beta": c.gamma_at_half_beta,
            "margin_beta": c.margin_beta, "margin_half_beta": c.margin_half_beta,
            "eq3": {"x_beta_mirror": c.x_beta_mirror, "x_half_beta_mirror": c.x_half_beta_mirror,
                    "gamma_at_beta_mirror": c.gamma_at_beta_mirror,
                    "gamma_at_half_beta_mirror": c.gamma_at_half_beta_mirror,
                    "margin_beta_mirror": c.margin_beta_mirror, "margin_half_beta_mirror": c.margin_half_beta_mirror}}


def pair_json(o, objective):
    return {"n": o.n, "m": o.m, "objective": o.objective, "objective_name": objective, "method": o.method,
            "status": o.status, "nlopt_result": o.nlopt_result, "evaluations": o.evaluations,
            "feasible_points": o.feasible_points, "usable": o.usable, "message": o.message}


@pytest.mark.parametrize("arguments", [
    dict(alpha=0.1, beta=0.2, x_min=0.0, x_max=500.0, integer=False, objective="gentlest_transition"),
    dict(alpha=0.1, beta=0.2, x_min=0.0, x_max=500.0, integer=True, objective="gentlest_transition"),
    dict(alpha=0.05, beta=0.3, x_min=0.0, x_max=640.0, integer=False, objective="widest_flat_top"),
], ids=["paper", "paper-integer", "widest-640"])
def test_tune_equals_the_cli(wvs_program, arguments):
    a = arguments
    cli_args = ["tune", "--alpha", a["alpha"], "--beta", a["beta"], "--range", f"{a['x_min']},{a['x_max']}",
                "--objective", a["objective"], "--json", "--no-plots"]
    if a["integer"]:
        cli_args.append("--integer")
    cli = json.loads(run_cli(wvs_program, *cli_args).stdout)
    problem = wvs.TuningProblem(alpha=a["alpha"], beta=a["beta"], x_min=a["x_min"], x_max=a["x_max"])
    r = wvs.tune(problem, wvs.TuningOptions(integer=a["integer"], objective=a["objective"]))
    ours = {"problem": {"alpha": problem.alpha, "beta": problem.beta, "x_min": problem.x_min, "x_max": problem.x_max},
            "exact": {"n": r.exact.n, "m": r.exact.m, "usable": r.exact.usable, "objective": r.exact_objective,
                      "message": r.exact.message},
            "optimized": dict(pair_json(r.optimized, a["objective"]), integer=a["integer"]),
            "continuous": pair_json(r.continuous, a["objective"]),
            "equal_orders": {"exists": r.equal_orders.exists, "lo": r.equal_orders.lo,
                             "hi": r.equal_orders.hi if r.equal_orders.hi != float("inf") else "inf"},
            "check": check_json(wvs.check(problem, 3, 3)), "plots": []}
    if r.exact.usable:
        ours["exact"]["check"] = check_json(r.exact_check)
    assert_close(ours, cli)


def test_the_exact_pair_meets_eq2_with_equality():
    problem = wvs.TuningProblem()
    pair = wvs.exact_pair(problem)
    c = wvs.check(problem, pair.n, pair.m)
    assert abs(c.gamma_at_beta - 0.9) < 1e-12 and abs(c.gamma_at_half_beta - 0.1) < 1e-12  # a 2x2 solve, ~1e-15
    assert not wvs.check(problem, 3, 3).satisfies, "the paper's n = m = 3 misses Eq. (2) (README)"


def test_an_infeasible_box_raises_infeasible_tuning():
    with pytest.raises(wvs.InfeasibleTuning) as error:
        wvs.tune(wvs.TuningProblem(), wvs.TuningOptions(min_order=0.5, max_order=1.0))
    assert isinstance(error.value, wvs.InvalidInput)
