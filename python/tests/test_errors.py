"""Typed errors become Python exceptions naming the field, with the C++ hierarchy; the messages
are the CLI's."""

import json
import math
import subprocess

import numpy as np
import pytest

import wvs
from conftest import EXAMPLES, SOURCE_DIR, law_from_request, load_json


def test_the_exception_hierarchy_is_the_cpp_one():
    assert issubclass(wvs.Error, RuntimeError)
    assert issubclass(wvs.InvalidInput, wvs.Error) and issubclass(wvs.InvalidInput, ValueError)
    assert issubclass(wvs.InsufficientFeatures, wvs.InvalidInput)
    assert issubclass(wvs.InfeasibleTuning, wvs.InvalidInput)
    assert issubclass(wvs.DegenerateConfiguration, wvs.Error)
    assert not issubclass(wvs.DegenerateConfiguration, ValueError)
    assert "field" in wvs.InvalidInput.__doc__


def example_law():
    return law_from_request(load_json(EXAMPLES[0]))


@pytest.mark.parametrize("change, field", [
    (lambda a: a["depths"].__setitem__(2, -1.0), "points[2].Z"),
    (lambda a: a["depths"].__setitem__(0, math.nan), "points[0].Z"),
    (lambda a: a["pixels"].__setitem__((3, 0), math.inf), "points[3].u"),
    (lambda a: a["pixels"].__setitem__((4, 1), math.nan), "pixels[4]"),
    (lambda a: a.__setitem__("pixels", a["pixels"][:5]), "pixels"),
    (lambda a: a.__setitem__("pixels", a["pixels"].ravel()), "pixels"),
    (lambda a: a.__setitem__("depths", a["depths"][:3]), "depths"),
], ids=["negative-Z", "nan-Z", "inf-u", "half-nan-row", "too-few-rows", "flat-pixels", "short-depths"])
def test_bad_input_raises_invalid_input_naming_the_field(change, field):
    law, arguments = example_law()
    arguments = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in arguments.items()}
    change(arguments)
    with pytest.raises(wvs.InvalidInput) as error:
        law.compute(**arguments)
    assert error.value.field == field
    assert str(error.value).startswith(field + ": expected ")


def test_a_bad_option_is_named():
    law, _ = example_law()
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.ImageBasedLaw(law.reference, lambda_=-1.0)
    assert error.value.field == "lambda"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.ImageBasedLaw(law.reference, lamda=0.5)
    assert error.value.field == "lamda"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.LawOptions(weighting=1)
    assert error.value.field == "weighting"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.LawOptions(lambda_=True)
    assert error.value.field == "lambda_"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.InvariantLaw(law.reference, lambda_=0.5, shape=wvs.BellShape(n=0.0))
    assert error.value.field == "weighting.n"


def test_a_law_has_no_default_gain():
    """A gain moves a robot: the caller gives it, by keyword or in the options (issue 23)."""
    law, _ = example_law()
    for make in (lambda: wvs.ImageBasedLaw(law.reference), lambda: wvs.InvariantLaw(law.reference),
                 lambda: wvs.ImageBasedLaw(law.reference, wvs.ImageBasedLawOptions(weighting=False)),
                 lambda: wvs.InvariantLaw(law.reference, wvs.LawOptions(interaction="desired"))):
        with pytest.raises(wvs.InvalidInput) as error:
            make()
        assert error.value.field == "lambda_"
    # Negative control: with a gain, by keyword or in the options, the same laws are built.
    assert wvs.ImageBasedLaw(law.reference, lambda_=0.5).options.lambda_ == 0.5
    assert wvs.InvariantLaw(law.reference, wvs.LawOptions(lambda_=0.7)).options.lambda_ == 0.7


def test_too_few_weighted_points_raise_insufficient_features():
    # The paper's law (degradation off) stops below three weighted points; the default, graceful
    # law servos what one point fixes (test_graceful_law_servos_with_one_point).
    law, arguments = example_law()
    law = type(law)(law.reference, law.options.replace(minimum_weighted_points=3))
    pixels = arguments["pixels"].copy()
    pixels[2:] = math.nan
    with pytest.raises(wvs.InsufficientFeatures) as error:
        law.compute(pixels, arguments["depths"], camera=arguments["camera"])
    assert error.value.needed == 3 and error.value.got == 1
    assert isinstance(error.value, ValueError)


def test_graceful_law_servos_with_one_point():
    law, arguments = example_law()
    pixels = arguments["pixels"].copy()
    pixels[2:] = math.nan
    output = law.compute(pixels, arguments["depths"], camera=arguments["camera"])
    assert output.diagnostics.mode == wvs.LawMode.degraded
    assert output.diagnostics.controlled_dof == 2  # one point fixes two dof
    assert np.all(np.isfinite(output.v_c))


def test_collinear_reference_points_raise_degenerate_configuration():
    camera = wvs.Camera.centred(500.0, 500.0, 500.0, 500.0)
    pixels = [[100.0 + 50 * k, 100.0 + 50 * k] for k in range(6)]
    with pytest.raises(wvs.DegenerateConfiguration):
        wvs.InvariantLaw(wvs.Reference(camera, pixels, [1.0] * 6), lambda_=0.5)


def test_a_bad_reference_is_named():
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.Reference(wvs.Camera.centred(500.0, 500.0, 500.0, 500.0), [[100.0, 100.0], [200.0, 200.0], [300.0, 100.0]], [1.0, 0.0, 1.0])
    assert error.value.field == "points[1].Z_ref"


def test_the_messages_are_the_clis(wvs_program):
    request = load_json(EXAMPLES[0])
    request["points"][3]["Z"] = -1
    cli = subprocess.run([wvs_program, "step"], input=json.dumps(request), capture_output=True, text=True)
    assert cli.returncode == 2
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.step(request)
    assert cli.stderr.strip() == f"wvs step: error: {error.value}"
    assert error.value.field == "points[3].Z"


def test_a_scenario_dict_with_an_unknown_key_is_refused():
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.scenario({"dt": 0.01, "bogus": 1})
    assert "bogus" in str(error.value)
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.scenario({"dt": math.nan})
    assert error.value.field == "scenario"
    with pytest.raises(wvs.InvalidInput):
        wvs.simulate(42)
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.load_scenario("/nonexistent/scenario.yaml")


def test_a_step_request_that_is_not_json_is_refused():
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.step({"lambda": math.nan})
    assert error.value.field == "request"


def test_simulate_refuses_a_bad_dt_and_an_unknown_law():
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.simulate(wvs.load_scenario(str(EXAMPLES[0].parents[1] / "scenarios" / "paper-zoom.yaml")), dt=-1.0)
    assert error.value.field == "dt"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.simulate(str(EXAMPLES[0].parents[1] / "scenarios" / "paper-zoom.yaml"), laws=["ibvz"])
    assert error.value.field == "laws"


def test_a_camera_that_is_not_a_camera_is_named():
    law, arguments = example_law()
    with pytest.raises(wvs.InvalidInput) as error:
        law.compute(arguments["pixels"], arguments["depths"], camera="front")
    assert error.value.field == "camera"


def test_an_unknown_law_lists_every_law_the_cli_accepts(wvs_program, tmp_path):
    # The list of wvs.simulate(laws=...) is the one `wvs simulate --laws` prints: the same table.
    with pytest.raises(wvs.InvalidInput) as python:
        wvs.simulate(SOURCE_DIR / "scenarios" / "paper-zoom.yaml", laws=["x"])
    cli = subprocess.run([str(wvs_program), "simulate", "--laws", "x", "--quiet", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True)
    assert cli.returncode == 2
    listed = str(python.value).split("names among ", 1)[1].rsplit(", got", 1)[0]
    assert listed == cli.stderr.split("names among ", 1)[1].rsplit(", got", 1)[0]
    assert listed.split(", ") == list(wvs.law_variant_names())  # exactly what is accepted
    assert len(wvs.law_variant_names()) >= 10
