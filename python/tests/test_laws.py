"""The laws from Python: equal to `wvs step` on the shipped examples, NaN rows and masks, options
as keywords or objects, and properties of the laws themselves."""

import json
import subprocess

import numpy as np
import pytest

import wvs
from conftest import EXAMPLES, assert_close, law_from_request, load_json, response_of, run_cli


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_law_compute_equals_the_cli_step_on_the_shipped_examples(wvs_program, example):
    request = load_json(example)
    cli = json.loads(run_cli(wvs_program, "step", "--input", example).stdout)
    law, arguments = law_from_request(request)
    output = law.compute(**arguments)
    measured = ~np.isnan(arguments["pixels"][:, 0])
    rows = 2 if request["method"] == "ibvs" else 3
    assert_close(response_of(output, measured, rows), cli)


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_step_on_a_dict_equals_the_cli(wvs_program, example):
    cli = json.loads(run_cli(wvs_program, "step", "--input", example).stdout)
    assert_close(wvs.step(load_json(example)), cli)


def test_a_nan_row_and_a_mask_give_the_same_twist_bit_for_bit():
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    by_nan = law.compute(**arguments)
    pixels = arguments["pixels"].copy()
    measured = ~np.isnan(pixels[:, 0])
    pixels[~measured] = [1e9, -3.0]  # never read: the mask says not measured
    by_mask = law.compute(pixels, arguments["depths"], measured=measured, camera=arguments["camera"])
    assert np.array_equal(by_nan.v_c, by_mask.v_c)
    assert not measured.all(), "the example must have a point not measured, or this test proves nothing"


def test_a_point_not_measured_changes_the_twist():
    """Negative control of the test above: measuring the point does change the answer."""
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    pixels = arguments["pixels"].copy()
    missing = np.isnan(pixels[:, 0])
    pixels[missing] = [300.0, 200.0]
    depths = np.where(np.isnan(arguments["depths"]), 0.9, arguments["depths"])
    assert not np.array_equal(law.compute(**arguments).v_c,
                              law.compute(pixels, depths, camera=arguments["camera"]).v_c)


def test_any_array_layout_gives_the_same_twist():
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    fortran = np.asfortranarray(arguments["pixels"])
    as_list = arguments["pixels"].tolist()
    expected = law.compute(**arguments).v_c
    strided = np.zeros((len(as_list), 4))
    strided[:, ::2] = arguments["pixels"]
    for pixels in (fortran, as_list, strided[:, ::2]):
        assert np.array_equal(law.compute(pixels, arguments["depths"], camera=arguments["camera"]).v_c, expected)


def test_options_as_keywords_equal_options_as_an_object():
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    options = wvs.ImageBasedLawOptions(lambda_=0.5, shape=wvs.BellShape(n=3, m=3), full_diagnostics=True)
    assert options == law.options
    by_object = wvs.ImageBasedLaw(law.reference, options).compute(**arguments)
    assert np.array_equal(by_object.v_c, law.compute(**arguments).v_c)
    assert options.replace(lambda_=1.0).lambda_ == 1.0 and options.lambda_ == 0.5
    assert "lambda_=0.5" in repr(options)
    assert wvs.ImageBasedLawOptions.fields()[:2] == ["lambda_", "weighting"]


def test_enum_options_take_their_scenario_word():
    options = wvs.LawOptions(lambda_=0.5, interaction="desired", gain_matrix="fixed_at_reference")
    assert options.interaction == wvs.InteractionEstimate.desired
    assert options.gain_matrix == wvs.GainMatrix.fixed_at_reference
    options.shape.n = 4.5
    assert options.shape.n == 4.5, "the nested shape is a reference into the options"


def test_the_invariant_law_with_L_desired_reads_no_current_intrinsics():
    """Section IV: the same pixels with another current K give the same twist. The law of Section
    IV itself: on the shipped example the sixth-strongest point has weight 0.0066, below the
    blend's rank band, so the graceful default serves it with the weighted image-based law."""
    request = load_json(EXAMPLES[-1])
    request["degradation"] = "off"
    law, arguments = law_from_request(request)
    assert law.options.interaction == wvs.InteractionEstimate.desired
    assert law.options.minimum_weighted_points == 3
    other = wvs.Camera.from_matrix(np.array([[500.0, 0, 260], [0, 530, 240], [0, 0, 1]]), 500, 500)
    a = law.compute(arguments["pixels"], camera=arguments["camera"]).v_c
    b = law.compute(arguments["pixels"], camera=other).v_c
    assert np.array_equal(a, b)


def test_the_image_based_law_reads_the_current_intrinsics():
    """Negative control: the image-based law normalizes with the current K, so K changes the twist."""
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    other = wvs.Camera.from_matrix(np.array([[500.0, 0, 260], [0, 530, 240], [0, 0, 1]]), 500, 500)
    assert not np.array_equal(law.compute(**arguments).v_c,
                              law.compute(arguments["pixels"], arguments["depths"], camera=other).v_c)


def test_the_error_decays_at_rate_lambda_with_the_exact_interaction_matrix():
    """Eq. (9) with C W L-hat = I: e-dot = -lambda e, so at the reference + small offset
    L v = -lambda (s - s*) exactly, to first order."""
    camera = wvs.Camera.centred(500.0, 500.0, 500.0, 500.0)
    rng = np.random.default_rng(3)
    c_P = np.column_stack([rng.uniform(-0.2, 0.2, 8), rng.uniform(-0.2, 0.2, 8), rng.uniform(0.8, 1.2, 8)])
    pixels_ref = np.array([camera.project(p) for p in c_P])
    law = wvs.ImageBasedLaw(wvs.Reference(camera, pixels_ref, c_P[:, 2]), lambda_=0.7, weighting=False)
    pixels = pixels_ref + rng.normal(0, 0.5, pixels_ref.shape)
    out = law.compute(pixels, c_P[:, 2])
    K = camera.intrinsics
    L = np.vstack([wvs.point_interaction_matrix((u - K.u0) / K.fx, (v - K.v0) / K.fy, Z)
                   for (u, v), Z in zip(pixels, c_P[:, 2])])
    # (L^+ L) v = v: the least-squares twist satisfies L^T (L v + lambda e) = 0 exactly.
    residual = L.T @ (L @ out.v_c + 0.7 * out.feature_error)
    assert np.max(np.abs(residual)) < 1e-12  # rounding of a 16 x 6 solve with entries ~1


def test_the_output_arrays_are_the_callers_own():
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    first = law.compute(**arguments)
    kept = first.v_c.copy()
    pixels = arguments["pixels"] + 1.0
    law.compute(pixels, arguments["depths"], camera=arguments["camera"])
    assert np.array_equal(first.v_c, kept), "a later call must not change an earlier result"


def test_help_documents_the_laws():
    assert "pixels: (n, 2)" in wvs.ImageBasedLaw.compute.__doc__
    assert "wvs.InvalidInput" in wvs.ImageBasedLaw.compute.__doc__
    assert "Section III" in wvs.ImageBasedLaw.__doc__
    assert "(n, 2)" in wvs.__doc__


def test_the_comparison_with_the_cli_sees_a_difference_of_1e_10():
    """Negative control of the CLI comparisons: assert_close is not vacuous."""
    with pytest.raises(AssertionError):
        assert_close({"v": [1.0, 2.0 + 1e-10]}, {"v": [1.0, 2.0]})
    with pytest.raises(AssertionError):
        assert_close({"v": [1.0]}, {"v": [1.0], "w": 2})


def test_a_law_by_name_is_the_law_of_that_kind():
    law, arguments = law_from_request(load_json(EXAMPLES[0]))
    # The request degrades gracefully (wvs step's default): weighted-ibvs-graceful in the CLI's names.
    assert np.array_equal(wvs.law("weighted-ibvs-graceful", law.reference, law.options).compute(**arguments).v_c,
                          law.compute(**arguments).v_c)
    assert wvs.law("invariant", law.reference, lambda_=0.5).options.weighting is False
    assert sorted(wvs.law_names()) == sorted(["ibvs", "weighted-ibvs", "invariant", "weighted-invariant"])
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.law("ibvz", law.reference)
    assert error.value.field == "law"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.law("ibvs-graceful", law.reference, law.options)  # the options say weighted
    assert error.value.field == "weighting"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.law("weighted-ibvs", law.reference, law.options)  # the options degrade gracefully
    assert error.value.field == "minimum_weighted_points"
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.law("invariant", law.reference, lambda_=0.5, exact_weight_rate=True)  # Eq. (8) is the image-based law's only
    assert error.value.field == "exact_weight_rate"


def test_the_law_names_are_the_clis_and_each_sets_its_degradation_and_inverse(wvs_program):
    # wvs.law takes exactly the names of `--laws` (the C++ kAllLawVariants, listed in the CLI's error).
    assert sorted(wvs._LAWS) == sorted(wvs.law_variant_names())
    message = subprocess.run([wvs_program, "simulate", "--laws", "no-such-law"], capture_output=True, text=True).stderr
    assert sorted(message.split("names among ")[1].split(", got")[0].split(", ")) == sorted(wvs.law_variant_names())
    law, _ = law_from_request(load_json(EXAMPLES[0]))
    paper = wvs.law("weighted-invariant", law.reference, lambda_=0.5).options
    assert (paper.minimum_weighted_points, paper.invariant_fallback) == (3, wvs.InvariantFallback.none)
    graceful = wvs.law("ibvs-graceful", law.reference, lambda_=0.5).options
    assert (graceful.weighting, graceful.minimum_weighted_points, graceful.inverse) == (False, 1, wvs.TaskInverse.pseudo)
    continuous = wvs.law("weighted-invariant-continuous", law.reference, lambda_=0.5).options
    assert (continuous.weighting, continuous.invariant_fallback, continuous.inverse) == (
        True, wvs.InvariantFallback.blend_to_image_based, wvs.TaskInverse.continuous)
    # A keyword that contradicts the name is refused by its field, as an options object is.
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.law("weighted-ibvs-continuous", law.reference, lambda_=0.5, inverse="pseudo")
    assert error.value.field == "inverse"
