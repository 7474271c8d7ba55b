"""The weights of Section III-A and their derivatives, checked against central finite differences
(step cbrt(eps) times the scale of x, as the C++ tests do)."""

import numpy as np
import pytest

import wvs

EPS = np.finfo(float).eps
STEP = np.cbrt(EPS) * 500.0  # x in pixels over a 500-pixel image


def central(f, x):
    return (f(x + STEP) - f(x - STEP)) / (2 * STEP)


@pytest.mark.parametrize("shape", [wvs.BellShape(), wvs.BellShape(n=4, m=4), wvs.BellShape(n=2.6, m=2.7)],
                         ids=repr)
def test_the_bell_derivative_matches_central_differences(shape):
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.uniform(20, 480, 50), [250.0, 251.0, 30.0, 470.0]])  # random, centre, near borders
    value, derivative = wvs.bell(x, 0.0, 500.0, shape)
    numeric = central(lambda y: wvs.bell(y, 0.0, 500.0, shape)[0], x)
    # Central differences err by ~ (f''' h^2 + eps / h) ~ 1e-9 / px at this scale.
    np.testing.assert_allclose(derivative, numeric, atol=1e-8, rtol=1e-6)
    assert np.all((value >= 0) & (value <= 1))


def test_the_bell_shape_is_n_m_positional_and_its_default_meets_eq_2():
    assert wvs.BellShape(4, 4) == wvs.BellShape(n=4, m=4)
    assert (wvs.BellShape(2.6, 2.7).n, wvs.BellShape(2.6, 2.7).m) == (2.6, 2.7)
    # Eq. (2) for the paper's alpha = 0.1, beta = 0.2 on a 500-pixel image is gamma(100) >= 0.9
    # and gamma(50) <= 0.1 (README, `wvs tune`).
    default = wvs.BellShape()
    assert wvs.bell(100.0, 0.0, 500.0, default)[0] >= 0.9
    assert wvs.bell(50.0, 0.0, 500.0, default)[0] <= 0.1
    # Negative control: the paper's n = m = 3 misses the first condition (0.837).
    assert wvs.bell(100.0, 0.0, 500.0, wvs.BellShape(3, 3))[0] < 0.9


def test_a_wrong_derivative_is_caught():
    """Negative control: the same check fails for a derivative off by 1 %."""
    x = np.linspace(30, 470, 20)
    _, derivative = wvs.bell(x, 0.0, 500.0, wvs.BellShape())
    numeric = central(lambda y: wvs.bell(y, 0.0, 500.0, wvs.BellShape())[0], x)
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(1.01 * derivative, numeric, atol=1e-8, rtol=1e-6)


def test_the_bell_of_a_number_is_the_bell_of_an_array():
    value, derivative = wvs.bell(123.0, 0.0, 500.0)
    values, derivatives = wvs.bell(np.array([123.0]), 0.0, 500.0)
    assert value == values[0] and derivative == derivatives[0]
    assert wvs.bell(250.0, 0.0, 500.0)[0] == 1.0
    assert wvs.bell(-1.0, 0.0, 500.0) == (0.0, 0.0)


def test_point_weight_gradients_match_central_differences():
    bounds = wvs.ImageBounds(u_min=0.0, u_max=500.0, v_min=0.0, v_max=500.0)
    rng = np.random.default_rng(2)
    pixels = rng.uniform(30, 470, (40, 2))
    weights, gradients = wvs.point_weights(pixels, bounds)
    for axis in (0, 1):
        e = np.zeros(2)
        e[axis] = STEP
        numeric = (wvs.point_weights(pixels + e, bounds)[0] - wvs.point_weights(pixels - e, bounds)[0]) / (2 * STEP)
        np.testing.assert_allclose(gradients[:, axis], numeric, atol=1e-8, rtol=1e-6)  # as above
    u, _ = wvs.bell(pixels[:, 0], 0.0, 500.0)
    v, _ = wvs.bell(pixels[:, 1], 0.0, 500.0)
    np.testing.assert_allclose(weights, u * v, rtol=1e-15)  # gamma_uv = gamma(u) gamma(v), one rounding


def test_redistributed_weights_square_sum_to_n():
    gamma = wvs.redistribute_weights(np.array([1.0, 0.5, 0.0, 0.25]))
    assert abs(np.sum(gamma ** 2) - 4.0) < 1e-14  # Eq. (10); four roundings of numbers ~1
    with pytest.raises(wvs.InsufficientFeatures):
        wvs.redistribute_weights(np.zeros(3))


def test_the_interaction_matrix_predicts_the_image_motion():
    """m-dot = L_m v for a point moving with the camera, against a finite difference of the motion."""
    x, y, Z = 0.1, -0.2, 1.3
    L = wvs.point_interaction_matrix(x, y, Z)
    v = np.array([0.01, -0.02, 0.03, 0.02, -0.01, 0.015])
    c_P = np.array([x * Z, y * Z, Z])
    h = 1e-6
    moved = wvs.integrate_camera_twist(wvs.Pose(t=c_P), v, h).t
    before = wvs.integrate_camera_twist(wvs.Pose(t=c_P), v, -h).t
    m_dot = (moved[:2] / moved[2] - before[:2] / before[2]) / (2 * h)
    np.testing.assert_allclose(L @ v, m_dot, atol=1e-9)  # central difference, h^2 ~ 1e-12 times ~1
