"""The depth estimators from Python: exact depths without noise, a status (never an exception)
for a measurement problem, the fallback's depths."""

import math

import numpy as np
import pytest

import wvs

MODEL = np.array([[-0.10, -0.10, 0.00], [0.10, -0.10, 0.00], [0.10, 0.10, 0.00], [-0.10, 0.10, 0.00],
                  [-0.05, -0.06, 0.15], [0.07, -0.04, 0.10], [0.06, 0.08, 0.12], [0.12, 0.03, -0.05]])
CAMERA = wvs.Camera.centred(500.0, 500.0, 500.0, 500.0)


def seen_from(cMo):
    c_P = np.array([cMo.transform(p) for p in MODEL])
    return np.array([CAMERA.project(p) for p in c_P]), c_P[:, 2]


def test_model_based_depths_are_exact_without_noise():
    cMo = wvs.Pose.from_translation_rotation_vector([0.02, -0.01, 0.9], [0.05, -0.1, 0.02])
    pixels, depths = seen_from(cMo)
    result = wvs.ModelBasedDepthEstimator(MODEL).estimate(CAMERA, pixels)
    assert result.usable and result.status == wvs.DepthStatus.converged
    # docs: noise-free data reach depths to 1e-6 relative (the parameter tolerance stops at ~1e-10 m).
    np.testing.assert_allclose(result.depths, depths, rtol=1e-6)
    assert result.has_depth.all()


def test_model_based_without_enough_points_reports_a_status():
    cMo = wvs.Pose.from_translation_rotation_vector([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    pixels, _ = seen_from(cMo)
    pixels[3:] = math.nan
    result = wvs.ModelBasedDepthEstimator(MODEL).estimate(CAMERA, pixels)
    assert not result.usable and result.status == wvs.DepthStatus.too_few_points
    assert np.all(np.isfinite(result.depths)), "never NaN"


def test_model_free_depths_follow_the_motion():
    estimator = wvs.ModelFreeDepthEstimator(len(MODEL), wvs.ModelFreeDepthOptions(filter=False))
    cMo = wvs.Pose.from_translation_rotation_vector([0.0, 0.0, 0.8], [0.0, 0.0, 0.0])
    v_c = np.array([0.1, 0.05, 0.0, 0.0, 0.0, 0.02])  # m/s, rad/s
    dt = 0.04
    result = None
    for _ in range(6):
        pixels, depths = seen_from(cMo)
        result = estimator.estimate(CAMERA, pixels, wvs.exp_se3(v_c * dt))
        cMo = wvs.integrate_camera_twist(cMo, v_c, dt)
    assert result.usable and result.has_depth.sum() >= 6, result.brief()
    # Noise-free pixels and exact motion: the inverse depths fit to the solver's tolerance;
    # 1e-4 relative is far below what 1 px of noise gives (3 % RMS, docs/depth.md).
    np.testing.assert_allclose(result.depths[result.has_depth], depths[result.has_depth], rtol=1e-4)


def test_the_fallback_hands_reference_depths_for_an_unusable_estimate():
    reference = np.linspace(0.9, 1.1, len(MODEL))
    fallback = wvs.DepthFallback(reference)
    pixels, _ = seen_from(wvs.Pose.from_translation_rotation_vector([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]))
    pixels[3:] = math.nan
    bad = wvs.ModelBasedDepthEstimator(MODEL).estimate(CAMERA, pixels)
    depths, report = fallback.apply(bad, pixels)
    assert np.array_equal(depths, reference)
    assert report.worst == wvs.DepthOrigin.reference and not report.estimate_usable


def test_bad_estimator_options_are_named():
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.ModelFreeDepthEstimator(8, wvs.ModelFreeDepthOptions(window=1))
    assert error.value.field.endswith("window")
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.ModelBasedDepthEstimator(MODEL[:3])
    with pytest.raises(wvs.InvalidInput) as error:
        wvs.ModelBasedDepthOptions(loss="l1")
    assert error.value.field == "loss"
