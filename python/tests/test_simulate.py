"""simulate() against `wvs simulate` on the shipped scenarios: metrics.json to 1e-12, the time
series to the CSV's 10 significant digits; scenarios as files, dicts and Scenario objects."""

import csv
import json
import os

import numpy as np
import pytest

import wvs
from conftest import SCENARIOS, SOURCE_DIR, assert_close, load_json, run_cli

# The CSV holds %.10g: a number read back is within half a unit of its 10th digit.
CSV_RELATIVE = 5e-10


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array([[float(x) for x in row] for row in rows[1:]])
    return {name: values[:, k] for k, name in enumerate(header)}


# The analytic scenarios: wvs.simulate does not yet return what a `vision:` section records (the
# tracker's CSV columns, the saved frames), so the rendered ones (*-rendered.yaml) are compared by
# the CLI's own tests only (tests/vision/).
ANALYTIC = [p for p in SCENARIOS if "vision:" not in p.read_text()]


@pytest.fixture(scope="module", params=ANALYTIC, ids=lambda p: p.stem)
def both(request, wvs_program, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param.stem)
    run_cli(wvs_program, "simulate", request.param, "--out", out, "--no-plots", "--quiet")
    return request.param, out, wvs.simulate(request.param)


def test_metrics_equal_the_cli_metrics_json(both):
    _, out, result = both
    assert_close(result.metrics, load_json(out / "metrics.json"))


def test_trajectories_equal_the_cli_csv_files(both):
    _, out, result = both
    for law, trajectory in result.trajectories.items():
        columns = read_csv(out / f"{law}.csv")
        n = trajectory.weights.shape[1]
        python = {"t": trajectory.t, "focal": trajectory.focal, "measured": trajectory.measured,
                  "weighted": trajectory.weighted}
        for j, name in enumerate(["vx", "vy", "vz", "wx", "wy", "wz"]):
            python[name] = trajectory.v_c[:, j]
            python["p" + name] = trajectory.v_perturbation[:, j]
            if name + "_applied" in columns:  # a robot section's columns
                python[name + "_applied"] = trajectory.v_applied[:, j]
        for j, name in enumerate("xyz"):
            python[name] = trajectory.position[:, j]
            python["thetau" + name] = trajectory.theta_u[:, j]
        for i in range(n):
            python[f"w{i + 1}"] = trajectory.weights[:, i]
            python[f"u{i + 1}"] = trajectory.pixels[:, i, 0]
            python[f"v{i + 1}"] = trajectory.pixels[:, i, 1]
        # The robot's per-step latency and dropped-point count are CSV columns only (not bound).
        for robot_only in ("latency", "dropped"):
            columns.pop(robot_only, None)
        assert set(python) == set(columns)
        for name, cli in columns.items():
            ours = np.asarray(python[name], dtype=float)
            assert ours.shape == cli.shape, f"{law}.{name}"
            assert np.array_equal(np.isnan(ours), np.isnan(cli)), f"{law}.{name}: NaN where not measured"
            ok = ~np.isnan(cli)
            assert np.all(np.abs(ours[ok] - cli[ok]) <= CSV_RELATIVE * np.abs(cli[ok]) + 1e-300), f"{law}.{name}"
        assert result.runs[law].steps == len(trajectory.t)


def test_nothing_is_written_without_out(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    wvs.simulate(SCENARIOS[0], laws=["weighted-ibvs"], continuity=False)
    assert os.listdir(tmp_path) == []


def test_out_writes_what_the_cli_writes(wvs_program, tmp_path):
    scenario = SOURCE_DIR / "scenarios" / "paper-zoom.yaml"
    run_cli(wvs_program, "simulate", scenario, "--out", tmp_path / "cli", "--no-plots", "--quiet")
    result = wvs.simulate(scenario, out=str(tmp_path / "py"), plots=False)
    # The CLI also records its run (wvs-run.txt, for the next run into the folder); the files are the same.
    assert sorted(os.listdir(tmp_path / "py")) == sorted(set(os.listdir(tmp_path / "cli")) - {"wvs-run.txt"})
    for name in os.listdir(tmp_path / "py"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert len(result.files) == len(os.listdir(tmp_path / "py"))


def paper_zoom_as_a_dict():
    """scenarios/paper-zoom.yaml written out by hand as a dict (no YAML reader in the standard library)."""
    return {
        "name": "paper-zoom", "dt": 0.01, "duration": 10,
        "camera": {"fx": 500, "fy": 500, "u0": 250, "v0": 250, "width": 500, "height": 500},
        "object": {"points": [[-0.10, -0.10, 0.00], [0.10, -0.10, 0.00], [0.10, 0.10, 0.00], [-0.10, 0.10, 0.00],
                              [-0.05, -0.06, 0.15], [0.07, -0.04, 0.10], [0.06, 0.08, 0.12], [0.22, 0.03, -0.05]]},
        "reference_pose": {"translation": [0, 0, 1.0], "rotation_vector": [0, 0, 0]},
        "perturbations": [{"start": 1.5, "duration": 3.0, "twist": [0, 0, 0, 0, -0.25, 0.1], "frame": "camera",
                           "profile": "bump"}],
        "zoom": {"start": 0.0, "duration": 6.0, "final_focal_scale": 1.6},
        "control": {"lambda": 1.0, "interaction": "current", "gain_matrix": "recomputed", "depth": True,
                    "weighting": {"n": 4, "m": 4}},
        "laws": ["invariant", "weighted-invariant", "ibvs", "weighted-ibvs"],
        "settling": {"position": 0.001, "orientation": 0.001},
    }


def test_a_dict_is_read_as_the_file_is():
    from_dict = wvs.simulate(paper_zoom_as_a_dict(), continuity=False).metrics
    from_file = wvs.simulate(SOURCE_DIR / "scenarios" / "paper-zoom.yaml", continuity=False).metrics
    assert from_dict == from_file


def test_a_changed_dict_changes_the_run():
    """Negative control of the test above: the dict is really read."""
    changed = paper_zoom_as_a_dict()
    changed["control"]["lambda"] = 0.5
    assert wvs.simulate(changed, continuity=False).metrics != wvs.simulate(paper_zoom_as_a_dict(), continuity=False).metrics


def test_laws_and_dt_override_the_scenario():
    result = wvs.simulate(SCENARIOS[0], laws=["ibvs"], dt=0.02, continuity=False)
    assert list(result.runs) == ["ibvs"] and result.runs["ibvs"].dt == 0.02
    assert result.fine_runs == {}


def test_the_paper_zoom_continuity_ratios_are_the_readmes():
    """README: about 10 for the weighted laws, about 1 for the unweighted ones."""
    metrics = wvs.simulate(SOURCE_DIR / "scenarios" / "paper-zoom.yaml").metrics["laws"]
    assert metrics["weighted-ibvs"]["ratio"] > 9 and metrics["weighted-invariant"]["ratio"] > 9
    assert metrics["ibvs"]["ratio"] < 2 and metrics["invariant"]["ratio"] < 2
