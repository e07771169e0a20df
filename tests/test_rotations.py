"""Euler symmetric parameters (Sec. 5.1.2) against scipy.spatial.transform.Rotation."""

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from pads_models.ground import rotations as r

RNG = np.random.default_rng(7)
P = Rotation.random(200, random_state=11).as_quat()  # scipy: scalar last, like the report


def test_dcm_is_the_transpose_of_scipys_active_matrix():
    assert np.allclose(
        r.dcm_from_esp(P), np.swapaxes(Rotation.from_quat(P).as_matrix(), -1, -2), atol=1e-14
    )


def test_dcm_round_trip_and_orthogonality():
    A = r.dcm_from_esp(P)
    assert np.allclose(A @ np.swapaxes(A, -1, -2), np.eye(3), atol=1e-14)
    assert np.allclose(np.linalg.det(A), 1.0)
    back = r.esp_from_dcm(A)
    assert np.allclose(np.abs(np.sum(back * P, axis=-1)), 1.0, atol=1e-12)


def test_composition_order():
    p1, p2 = P[:100], P[100:]
    assert np.allclose(
        r.dcm_from_esp(r.esp_multiply(p2, p1)), r.dcm_from_esp(p2) @ r.dcm_from_esp(p1), atol=1e-13
    )
    assert np.allclose(
        r.dcm_from_esp(r.esp_conjugate(p1)), np.swapaxes(r.dcm_from_esp(p1), -1, -2), atol=1e-14
    )


@pytest.mark.parametrize("scale", [1e-9, 1e-4, 0.3, 2.5])
def test_rotation_vectors(scale):
    theta = RNG.normal(size=(50, 3)) * scale
    p = r.esp_from_rotation_vector(theta)
    # a frame rotation: A = exp(-[theta x])
    assert np.allclose(r.dcm_from_esp(p), np.array([expm(-r.skew(t)) for t in theta]), atol=1e-13)
    inside = np.linalg.norm(theta, axis=-1) < np.pi  # the inverse returns angles <= pi
    assert np.allclose(r.rotation_vector_from_esp(p)[inside], theta[inside], rtol=1e-9, atol=1e-18)


def test_closed_form_transition_equals_the_matrix_exponential():
    """exp(Omega dT/2) = cos(b dT) I + sin(b dT)/b Omega/2, b = |w|/2 (Sec. 5.1.2)."""
    for w in RNG.normal(size=(20, 3)) * [1e-3, 0.02, 0.5]:
        dt = 0.2
        exact = expm(0.5 * r.omega_matrix(w) * dt)
        assert np.allclose(r.esp_transition(w * dt), exact, atol=1e-14)


def test_kinematics_match_body_rate_propagation():
    """Integrating dp/dt = 1/2 Omega(w) p gives dA/dt = -[w x] A (ECI -> body, body rates)."""
    p0 = P[0]
    w = np.array([0.01, -0.02, 0.005])
    p1 = r.esp_transition(w * 10.0) @ p0
    assert np.allclose(r.dcm_from_esp(p1), expm(-r.skew(w) * 10.0) @ r.dcm_from_esp(p0), atol=1e-13)
    xi = r.xi_matrix(p0)
    assert np.allclose(xi.T @ xi, np.eye(3)) and np.allclose(xi.T @ p0, 0)
    assert np.allclose(r.omega_matrix(w) @ p0, xi @ w)


def test_unit_vectors_and_angles():
    u = r.unit_vector(np.radians(78.5433), np.radians(45.966))
    ra, dec = r.ra_dec(u)
    assert np.degrees(ra) == pytest.approx(78.5433) and np.degrees(dec) == pytest.approx(45.966)


def test_each_element_is_independent_of_the_others():
    """A large rotation (or a NaN) in one element must not change the others' bits."""
    small = r.esp_from_rotation_vector(RNG.normal(size=(5, 3)) * 1e-5)
    alone = r.rotation_vector_from_esp(small)
    mixed = np.concatenate(
        [small, r.esp_from_rotation_vector(np.array([[2.0, 0.0, 0.0]])), np.full((1, 4), np.nan)]
    )
    assert np.array_equal(r.rotation_vector_from_esp(mixed)[:5], alone)
