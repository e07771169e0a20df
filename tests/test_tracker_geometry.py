"""Gimbal geometry of Figure 5-8: the angle formulas invert the boresight exactly."""

import numpy as np
import pytest

from pads_models.flight import tracker_reference as tg

RNG = np.random.default_rng(3)


def test_gimbal_angles_invert_the_boresight():
    eps_o = RNG.uniform(-np.pi / 4, np.pi / 4, 500)
    eps_i = RNG.uniform(-np.pi / 12, np.pi / 12, 500)
    got_o, got_i = tg.gimbal_angles(tg.boresight(eps_o, eps_i))
    assert np.allclose(got_o, eps_o, atol=1e-14) and np.allclose(got_i, eps_i, atol=1e-14)


def test_sensor_axes_are_right_handed_and_orthonormal():
    axes = tg.sensor_axes(RNG.uniform(-1, 1, 50), RNG.uniform(-0.3, 0.3, 50))
    assert np.allclose(axes @ np.swapaxes(axes, -1, -2), np.eye(3), atol=1e-14)
    assert np.allclose(np.linalg.det(axes), 1.0)


def test_measurement_is_the_sines_of_the_gimbal_angles():
    u = tg.boresight(np.radians(30.0), np.radians(-10.0))
    y = tg.measurement(u)
    assert y == pytest.approx([np.sin(np.radians(-10.0)), np.sin(np.radians(30.0))])


def test_observed_direction_with_zero_offsets_is_the_boresight():
    eps_o, eps_i = np.radians([20.0, -5.0])
    assert np.allclose(tg.observed_direction(eps_o, eps_i, 0.0, 0.0), tg.boresight(eps_o, eps_i))
    # a small offset along n moves the outer angle by d3 / cos eps_I (first order)
    d3 = 1e-5
    got_o, _ = tg.gimbal_angles(tg.observed_direction(eps_o, eps_i, 0.0, d3))
    assert got_o - eps_o == pytest.approx(d3 / np.cos(eps_i), rel=1e-4)


def test_measurement_jacobian_against_finite_differences():
    u = tg.boresight(0.4, 0.1)
    J = tg.measurement_jacobian(u)
    h = 1e-7
    num = np.stack(
        [(tg.measurement(u + h * e) - tg.measurement(u - h * e)) / (2 * h) for e in np.eye(3)], -1
    )
    assert np.allclose(J, num, atol=1e-8)


def test_gimbal_limits():
    inside = tg.boresight(np.radians(44.0), np.radians(14.0))
    outside_o = tg.boresight(np.radians(46.0), 0.0)
    outside_i = tg.boresight(0.0, np.radians(16.0))
    assert tg.within_gimbal_limits(np.stack([inside, outside_o, outside_i])).tolist() == [
        True,
        False,
        False,
    ]
    assert not tg.within_gimbal_limits(np.array([0.0, -1.0, 0.0]))


@pytest.mark.parametrize("eps_o_deg, eps_i_deg", [(0, 0), (30, 10), (-40, -15), (45, 15)])
def test_sensor_noise_covariance_against_finite_differences(eps_o_deg, eps_i_deg):
    """R = J diag(sigma^2) J^T with J = dy/d(d1, d3) of the observed direction's measurement."""
    eps_o, eps_i, h, sigma = np.radians(eps_o_deg), np.radians(eps_i_deg), 1e-7, 1.3e-5

    def y(d1, d3):
        return tg.measurement(tg.observed_direction(eps_o, eps_i, d1, d3))

    J = np.stack([(y(h, 0.0) - y(-h, 0.0)) / (2 * h), (y(0.0, h) - y(0.0, -h)) / (2 * h)], -1)
    np.testing.assert_allclose(
        tg.sensor_noise_covariance(sigma, eps_o, eps_i),
        sigma**2 * J @ J.T,
        rtol=1e-6,
        atol=1e-6 * sigma**2,
    )
