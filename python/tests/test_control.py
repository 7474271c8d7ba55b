"""The control options of ViSP's vpServo from Python (wvs.ControlOptions): equal to `wvs step`
with the same keys, the smooth start's d(0) carried by the law between calls, and each option
visibly acting."""

import json

import numpy as np

import wvs
from conftest import EXAMPLES, law_from_request, load_json, run_cli

ADAPTIVE = {"at_zero": 4.0, "at_infinity": 0.4, "slope_at_zero": 30.0}
BOUNDS = [0.01, 0.01, 0.01, 0.05, 0.05, 0.05]


def cli_step(wvs_program, request, tmp_path, name):
    path = tmp_path / name
    path.write_text(json.dumps(request))
    return json.loads(run_cli(wvs_program, "step", "--input", path).stdout)


def controlled_law(request, **control):
    law, arguments = law_from_request(request)
    options = law.options.replace(control=wvs.ControlOptions(**control))
    return type(law)(law.reference, options), arguments


def test_adaptive_gain_saturation_and_smooth_start_equal_the_cli(wvs_program, tmp_path):
    request = load_json(EXAMPLES[0])
    law, arguments = controlled_law(request, adaptive_gain=wvs.AdaptiveGain(**ADAPTIVE),
                                    smooth_start=wvs.SmoothStart(mu=4.0), max_velocity=np.array(BOUNDS))
    request.update({"lambda": ADAPTIVE, "max_velocity": BOUNDS, "smooth_start": {"mu": 4.0}, "t": 0.0})
    first_cli = cli_step(wvs_program, request, tmp_path, "t0.json")
    first = law.compute(**arguments, t=0.0)
    # At t = 0 the smooth start cancels the whole twist (no feed-forward here).
    assert np.allclose(first.v_c, 0.0, atol=1e-15)
    assert np.allclose(first.v_c, first_cli["velocity"], rtol=0, atol=1e-12)
    assert np.allclose(law.smooth_start_initial, first_cli["smooth_start_initial"], rtol=0, atol=1e-12)
    # Later: the CLI is stateless and gets d(0) back; the Python law kept it.
    request.update({"t": 0.25, "smooth_start": {"mu": 4.0, "initial": first_cli["smooth_start_initial"]}})
    later_cli = cli_step(wvs_program, request, tmp_path, "t1.json")
    later = law.compute(**arguments, t=0.25)
    assert np.allclose(later.v_c, later_cli["velocity"], rtol=0, atol=1e-12)
    assert abs(later.diagnostics.gain - later_cli["diagnostics"]["gain"]) < 1e-12
    assert later.diagnostics.gain != request["lambda"]["at_infinity"]  # the adaptive gain acted
    assert np.all(np.abs(later.v_c) <= np.array(BOUNDS) * (1 + 1e-12))
    assert later.diagnostics.saturation_scale < 1.0  # the bounds acted


def test_a_dof_mask_zeroes_the_dof_it_leaves_out(wvs_program, tmp_path):
    request = load_json(EXAMPLES[0])
    mask = np.array([True, True, False, True, True, False])
    law, arguments = controlled_law(request, controlled_dof=mask)
    output = law.compute(**arguments)
    assert output.v_c[2] == 0.0 and output.v_c[5] == 0.0
    request["controlled_dof"] = mask.tolist()
    cli = cli_step(wvs_program, request, tmp_path, "dof.json")
    assert np.allclose(output.v_c, cli["velocity"], rtol=0, atol=1e-12)
    # Negative control: without the mask those dof move.
    free, _ = law_from_request(load_json(EXAMPLES[0]))
    assert free.compute(**arguments).v_c[2] != 0.0


def test_bad_control_options_name_their_field():
    for options, field in ((dict(adaptive_gain=wvs.AdaptiveGain(at_zero=-1.0)), "lambda.at_zero"),
                           (dict(smooth_start=wvs.SmoothStart(mu=0.0)), "smooth_start.mu"),
                           (dict(max_velocity=np.array([1, 1, 0, 1, 1, 1.0])), "max_velocity[2]")):
        try:
            wvs.ControlOptions(**options).validate()
        except wvs.InvalidInput as error:
            assert error.field == field, (error.field, field)
        else:
            raise AssertionError(f"{options} accepted")
