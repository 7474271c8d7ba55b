"""Shared fixtures of the pytest suite: the wvs program (its path in WVS_EXECUTABLE, set by
ctest), the source tree (WVS_SOURCE_DIR) and the comparison of Python results with the CLI's."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import wvs

SOURCE_DIR = pathlib.Path(os.environ.get("WVS_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXAMPLES = sorted((SOURCE_DIR / "examples").glob("step-*.json"))
SCENARIOS = sorted((SOURCE_DIR / "scenarios").glob("*.yaml"))

# The same C++ code runs behind the CLI and the module; the CLI's JSON writes 17 significant
# digits, which read back to the same double. 1e-12 (relative, absolute below 1) leaves room
# only for a different code path, not for rounding.
TOLERANCE = 1e-12


@pytest.fixture(scope="session")
def wvs_program():
    path = os.environ.get("WVS_EXECUTABLE")
    if not path:
        pytest.fail("WVS_EXECUTABLE is not set: run the suite through ctest (it passes the wvs program)")
    return path


def run_cli(program, *args, check=True, cwd=None):
    result = subprocess.run([program, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    if check and result.returncode not in (0, 1):
        raise AssertionError(f"wvs {' '.join(map(str, args))} exited {result.returncode}: {result.stderr}")
    return result


def assert_close(python, cli, path="result"):
    """Recursive comparison of a Python value with the CLI's JSON value, numbers to TOLERANCE."""
    if isinstance(cli, dict):
        assert isinstance(python, dict), f"{path}: {python!r} is not a dict"
        assert set(python) == set(cli), f"{path}: keys {sorted(python)} != {sorted(cli)}"
        for key in cli:
            assert_close(python[key], cli[key], f"{path}.{key}")
    elif isinstance(cli, list):
        assert len(python) == len(cli), f"{path}: {len(python)} entries != {len(cli)}"
        for k, (a, b) in enumerate(zip(python, cli)):
            assert_close(a, b, f"{path}[{k}]")
    elif isinstance(cli, bool) or cli is None or isinstance(cli, str):
        assert python == cli, f"{path}: {python!r} != {cli!r}"
    else:
        a, b = float(python), float(cli)
        if math.isnan(b):
            assert math.isnan(a), f"{path}: {a} != nan"
        else:
            assert abs(a - b) <= TOLERANCE * max(1.0, abs(b)), f"{path}: python {a!r} != cli {b!r}"


def law_from_request(request):
    """The Python law and compute() arguments equivalent to a `wvs step` request."""
    def camera(c):
        return wvs.Camera.from_matrix(np.array(c["K"], dtype=float), c["width"], c["height"])

    current = camera(request["camera"])
    reference_camera = camera(request["reference_camera"]) if "reference_camera" in request else current
    points = request["points"]
    nan = float("nan")
    reference = wvs.Reference(reference_camera, [[p["u_ref"], p["v_ref"]] for p in points],
                              [p["Z_ref"] for p in points])
    pixels = np.array([[nan if p["u"] is None else p["u"], nan if p["v"] is None else p["v"]] for p in points])
    depths = np.array([p.get("Z", nan) for p in points], dtype=float)
    weighting = request.get("weighting", {})
    # `wvs step` reports the full diagnostics (singular values, condition numbers).
    options = dict(lambda_=request["lambda"], weighting=weighting.get("enabled", True), full_diagnostics=True,
                   shape=wvs.BellShape(n=weighting.get("n", 4.0), m=weighting.get("m", 4.0)),
                   interaction=request.get("interaction", "current"),
                   gain_matrix={"fixed": "fixed_at_reference"}.get(request.get("gain_matrix"),
                                                                   request.get("gain_matrix", "recomputed")))
    if request.get("degradation", "graceful") == "off":  # the paper's laws (set_degradation_off)
        options.update(minimum_weighted_points=3, invariant_fallback=wvs.InvariantFallback.none)
    if request["method"] == "ibvs":
        law = wvs.ImageBasedLaw(reference, exact_weight_rate=request.get("exact_weight_rate", False), **options)
    else:
        law = wvs.InvariantLaw(reference, **options)
    return law, dict(pixels=pixels, depths=depths, camera=current)


def response_of(output, measured, rows_per_point):
    """A LawOutput in the shape of `wvs step`'s response."""
    def finite_or_none(x):
        return x if math.isfinite(x) else None

    error = [None if not measured[k // rows_per_point] else x for k, x in enumerate(output.feature_error.tolist())]
    diagnostics = {k: finite_or_none(v) if isinstance(v, float) else v
                   for k, v in output.diagnostics.as_dict().items()}
    return {"velocity": output.v_c.tolist(), "weights": output.weights.tolist(), "error": error,
            "task_error": output.task_error.tolist(), "diagnostics": diagnostics}


def load_json(path):
    return json.loads(pathlib.Path(path).read_text())
