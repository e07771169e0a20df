"""Kalman filter module (Sec. 5.3) and the tracker truth model (Sec. 2.3.1, 4.2.1)."""

import numpy as np
import pytest
from scipy import stats

from pads_models.flight import kalman, tracker_reference
from pads_models.ground.rotations import dcm_from_esp, esp_from_rotation_vector, esp_normalize
from pads_models.hardware import star_tracker
from pads_models.units import RAD_PER_ARCSEC

RNG = np.random.default_rng(9)
C_TB = np.diag([1.0, -1.0, -1.0])


def test_measurement_matrix_against_finite_differences():
    """dy = H_theta dtheta for A_true = (I - [dtheta x]) A^; rotation about the LOS unseen."""
    p = esp_normalize(RNG.normal(size=4))
    A = dcm_from_esp(p)
    a = C_TB.T @ tracker_reference.boresight(0.3, -0.1) @ A  # a star inside the field
    u_hat = C_TB @ A @ a
    H = kalman.measurement_matrix(u_hat[None], C_TB)[0]
    assert np.allclose(H[:, 3:], 0)
    assert np.allclose(H[:, :3] @ (C_TB.T @ u_hat), 0, atol=1e-12)  # LOS unobservable
    for dtheta in RNG.normal(size=(5, 3)) * 1e-6:
        A_true = dcm_from_esp(esp_from_rotation_vector(dtheta)) @ A
        dy = tracker_reference.measurement(C_TB @ A_true @ a) - tracker_reference.measurement(u_hat)
        assert dy == pytest.approx(H[:, :3] @ dtheta, abs=1e-11)  # second order: 1e-12


def test_joseph_equals_the_simple_form_at_the_optimal_gain():
    A = RNG.normal(size=(4, 6, 6))
    P = A @ np.swapaxes(A, -1, -2) + 0.1 * np.eye(6)
    H = RNG.normal(size=(4, 2, 6))
    R = np.eye(2) * 0.3
    joseph = kalman.update(P, H, R, np.zeros((4, 2)), joseph=True)
    simple = kalman.update(P, H, R, np.zeros((4, 2)), joseph=False)
    assert np.allclose(joseph.P, simple.P, atol=1e-10)
    assert np.allclose(joseph.P, np.swapaxes(joseph.P, -1, -2))
    assert kalman.positive_definite(joseph.P).all()


def test_filter_is_consistent_on_a_linear_gaussian_problem():
    """NEES of the update averages to the state dimension within chi-square bounds."""
    n = 4000
    P = np.tile(np.diag([4.0, 1.0, 2.0, 0.5, 0.5, 0.5]), (n, 1, 1))
    x = np.einsum("rij,rj->ri", np.linalg.cholesky(P), RNG.standard_normal((n, 6)))
    H = np.tile(RNG.normal(size=(2, 6)), (n, 1, 1))
    R = np.eye(2) * 0.2
    y = np.einsum("rij,rj->ri", H, x) + RNG.standard_normal((n, 2)) * np.sqrt(0.2)
    upd = kalman.update(P, H, R, y)
    nees = kalman.nees(x - upd.dx, upd.P)
    lo, hi = stats.chi2.ppf([0.005, 0.995], 6 * n) / n
    assert lo < nees.mean() < hi
    lo, hi = stats.chi2.ppf([0.005, 0.995], 2 * n) / n
    assert lo < upd.nis.mean() < hi


def test_correction_is_multiplicative():
    p = esp_normalize(RNG.normal(size=(1, 4)))
    dx = np.array([[1e-4, -2e-4, 3e-4, 1e-8, 0, 0]])
    p_new, b_new = kalman.correct(p, np.zeros((1, 3)), dx)
    assert np.allclose(
        dcm_from_esp(p_new), dcm_from_esp(esp_from_rotation_vector(dx[:, :3])) @ dcm_from_esp(p)
    )
    assert b_new[0, 0] == 1e-8


def perfect_errors(n, **change):
    base = dict(
        sensor_bias_rad=np.zeros((n, 2)),
        sensor_noise_rad=0.0,
        perpendicularity_rad=np.zeros(n),
        runout_rad=np.zeros((n, 2)),
        runout_phase_rad=np.zeros((n, 2)),
        harmonic_rad=np.zeros(3),
        harmonic_phase_rad=np.zeros((n, 2, 3)),
        readout_noise_rad=0.0,
        encoder_lsb_rad=0.0,
    )
    return star_tracker.TrackerErrors(**{**base, **change})


def observed_y(u, errors, normals=None):
    obs = star_tracker.observe(u, errors, np.zeros((len(u), 6)) if normals is None else normals)
    return tracker_reference.measurement(
        tracker_reference.observed_direction(obs.eps_o_read_rad, obs.eps_i_read_rad, obs.d1, obs.d3)
    )


def test_a_perfect_tracker_measures_the_true_direction():
    u = tracker_reference.boresight(RNG.uniform(-0.7, 0.7, 20), RNG.uniform(-0.25, 0.25, 20))
    assert np.allclose(
        observed_y(u, perfect_errors(20)), tracker_reference.measurement(u), atol=1e-15
    )
    # the tracking error is seen by the SSU and cancels
    errors = perfect_errors(20, track_error_rad=10 * RAD_PER_ARCSEC)
    normals = np.zeros((20, 6))
    normals[:, :2] = RNG.standard_normal((20, 2))
    assert np.allclose(observed_y(u, errors, normals), tracker_reference.measurement(u), atol=1e-12)


def test_perpendicularity_error_grows_with_the_inner_angle():
    """LOS error ~ gamma tan(eps_I) on the outer channel (report-reading.md Sec. 3.8)."""
    gamma = 5 * RAD_PER_ARCSEC
    eps_i = np.radians([0.0, 5.0, 15.0])
    u = tracker_reference.boresight(np.radians(20.0), eps_i)
    err = observed_y(
        u, perfect_errors(3, perpendicularity_rad=np.full(3, gamma))
    ) - tracker_reference.measurement(u)
    outer_angle_error = err[:, 1] / np.cos(np.radians(20.0))
    assert np.abs(outer_angle_error) == pytest.approx(gamma * np.tan(eps_i), rel=0.02, abs=1e-13)


def test_readout_quantization_and_harmonics():
    errors = perfect_errors(
        1,
        harmonic_rad=np.array([0.7, 0.0, 0.0]) * RAD_PER_ARCSEC,
        harmonic_phase_rad=np.zeros((1, 2, 3)),
        encoder_lsb_rad=0.309e-6,
    )
    eps = np.array([0.5])
    assert star_tracker.readout_error(eps, 0, errors) == pytest.approx(
        0.7 * RAD_PER_ARCSEC * np.sin(0.5)
    )
    obs = star_tracker.observe(
        tracker_reference.boresight(0.5, 0.0)[None], errors, np.zeros((1, 6))
    )
    assert obs.eps_o_read_rad[0] / 0.309e-6 == pytest.approx(
        round(obs.eps_o_read_rad[0] / 0.309e-6)
    )
