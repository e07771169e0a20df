"""Euler symmetric parameters and direction cosine matrices (report Sec. 5.1.2, Figure 5-3).

The report's attitude is p = (xi, eta, zeta, chi), scalar LAST, |p| = 1, and A(p) maps ECI
components to PADS components: u_pads = A(p) a_eci (its rows are the PADS axes in ECI).
This is the Wertz / Shuster attitude matrix; the Hamilton quaternion (chi, xi, eta, zeta)
rotates PADS vectors into ECI, so A(p) = scipy ``Rotation.from_quat(p).as_matrix().T``.

Arrays: batch axes first, components last: p is (..., 4), vectors (..., 3), matrices (..., 3, 3).
"""

from __future__ import annotations

import numpy as np

_SMALL_ANGLE_RAD = 1e-6


def skew(v: np.ndarray) -> np.ndarray:
    """[v x]: skew(v) @ w = v x w, shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def dcm_from_esp(p: np.ndarray) -> np.ndarray:
    """A(p), the ECI -> PADS direction cosine matrix of Figure 5-3, shape (..., 3, 3)."""
    p = np.asarray(p, dtype=float)
    x, y, z, w = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    return np.stack(
        [
            np.stack([x * x - y * y - z * z + w * w, 2 * (x * y + z * w), 2 * (x * z - y * w)], -1),
            np.stack(
                [2 * (x * y - z * w), -x * x + y * y - z * z + w * w, 2 * (y * z + x * w)], -1
            ),
            np.stack(
                [2 * (x * z + y * w), 2 * (y * z - x * w), -x * x - y * y + z * z + w * w], -1
            ),
        ],
        -2,
    )


def esp_from_dcm(A: np.ndarray) -> np.ndarray:
    """Euler symmetric parameters of an ECI -> PADS matrix (chi >= 0), shape (..., 4)."""
    A = np.asarray(A, dtype=float)
    tr = np.trace(A, axis1=-2, axis2=-1)
    cand = np.stack(
        [1 + 2 * A[..., 0, 0] - tr, 1 + 2 * A[..., 1, 1] - tr, 1 + 2 * A[..., 2, 2] - tr, 1 + tr],
        -1,
    )
    k = np.argmax(cand, axis=-1)
    # the four ways of recovering p from A (each stable when its component is largest)
    rows = np.stack(
        [
            np.stack(
                [
                    cand[..., 0],
                    A[..., 0, 1] + A[..., 1, 0],
                    A[..., 0, 2] + A[..., 2, 0],
                    A[..., 1, 2] - A[..., 2, 1],
                ],
                -1,
            ),
            np.stack(
                [
                    A[..., 0, 1] + A[..., 1, 0],
                    cand[..., 1],
                    A[..., 1, 2] + A[..., 2, 1],
                    A[..., 2, 0] - A[..., 0, 2],
                ],
                -1,
            ),
            np.stack(
                [
                    A[..., 0, 2] + A[..., 2, 0],
                    A[..., 1, 2] + A[..., 2, 1],
                    cand[..., 2],
                    A[..., 0, 1] - A[..., 1, 0],
                ],
                -1,
            ),
            np.stack(
                [
                    A[..., 1, 2] - A[..., 2, 1],
                    A[..., 2, 0] - A[..., 0, 2],
                    A[..., 0, 1] - A[..., 1, 0],
                    cand[..., 3],
                ],
                -1,
            ),
        ],
        -2,
    )
    p = np.take_along_axis(rows, k[..., None, None], axis=-2)[..., 0, :]
    p = p / np.linalg.norm(p, axis=-1, keepdims=True)
    return np.where(p[..., 3:4] < 0, -p, p)


def esp_multiply(p2: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """p2 (x) p1 with A(p2 (x) p1) = A(p2) A(p1): rotate by p1, then by p2 (Wertz product)."""
    p2, p1 = np.asarray(p2, dtype=float), np.asarray(p1, dtype=float)
    x2, y2, z2, w2 = p2[..., 0], p2[..., 1], p2[..., 2], p2[..., 3]
    x1, y1, z1, w1 = p1[..., 0], p1[..., 1], p1[..., 2], p1[..., 3]
    out = np.empty(np.broadcast_shapes(p2.shape, p1.shape))
    out[..., 0] = w2 * x1 + z2 * y1 - y2 * z1 + x2 * w1
    out[..., 1] = -z2 * x1 + w2 * y1 + x2 * z1 + y2 * w1
    out[..., 2] = y2 * x1 - x2 * y1 + w2 * z1 + z2 * w1
    out[..., 3] = -x2 * x1 - y2 * y1 - z2 * z1 + w2 * w1
    return out


def esp_conjugate(p: np.ndarray) -> np.ndarray:
    """The inverse attitude: A(conj(p)) = A(p)^T."""
    p = np.asarray(p, dtype=float)
    return np.concatenate([-p[..., :3], p[..., 3:]], -1)


def esp_from_rotation_vector(theta_rad: np.ndarray) -> np.ndarray:
    """p of a frame rotation by the vector theta (axis e, angle |theta|):
    A(p) = cos|theta| I + (1 - cos) e e^T - sin|theta| [e x], about I - [theta x] when small."""
    theta = np.asarray(theta_rad, dtype=float)
    angle = np.linalg.norm(theta, axis=-1, keepdims=True)
    half = 0.5 * angle
    small = angle < _SMALL_ANGLE_RAD
    scale = np.where(small, 0.5 - angle**2 / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([theta * scale, np.cos(half)], -1)


def rotation_vector_from_esp(p: np.ndarray) -> np.ndarray:
    """Inverse of ``esp_from_rotation_vector`` (angle in [0, pi]).  Below 1e-3 rad of half
    angle the series 2 v / chi (1 - t^2/3 + t^4/5), t = |v| / chi, is exact to rounding."""
    p = np.asarray(p, dtype=float)
    p = np.where(p[..., 3:4] < 0, -p, p)
    v, w = p[..., :3], p[..., 3:4]
    s2 = np.einsum("...i,...i->...", v, v)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t2 = s2 / (w * w)
        series = (2.0 / w) * (1.0 - t2 / 3.0 + t2 * t2 / 5.0)
        s = np.sqrt(s2)
        exact = 2.0 * np.arctan2(s, w) / s
    # element by element, so that no element's value depends on the others in the array
    return v * np.where(t2 < 1e-6, series, exact)


def esp_normalize(p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    return p / np.sqrt(np.einsum("...i,...i->...", p, p))[..., None]


def omega_matrix(w: np.ndarray) -> np.ndarray:
    """Omega(w) of the kinematics dp/dt = 1/2 Omega(w) p (Sec. 5.1.2), shape (..., 4, 4)."""
    w = np.asarray(w, dtype=float)
    a, b, c = w[..., 0], w[..., 1], w[..., 2]
    z = np.zeros(w.shape[:-1])
    return np.stack(
        [
            np.stack([z, c, -b, a], -1),
            np.stack([-c, z, a, b], -1),
            np.stack([b, -a, z, c], -1),
            np.stack([-a, -b, -c, z], -1),
        ],
        -2,
    )


def xi_matrix(p: np.ndarray) -> np.ndarray:
    """Xi(p) (4 x 3) with Omega(w) p = Xi(p) w, Xi^T Xi = I, Xi^T p = 0."""
    p = np.asarray(p, dtype=float)
    x, y, z, w = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    return np.stack(
        [
            np.stack([w, -z, y], -1),
            np.stack([z, w, -x], -1),
            np.stack([-y, x, w], -1),
            np.stack([-x, -y, -z], -1),
        ],
        -2,
    )


def esp_transition(theta_rad: np.ndarray) -> np.ndarray:
    """The closed-form transition R = exp(Omega(theta)/2) = C0 I + S0 Omega(theta) of
    Figure 5-3 for an angle increment theta = w dT, with C0 = cos(|theta|/2) and
    S0 = sin(|theta|/2)/|theta| (series below 1e-6 rad).  p_{k+1} = R p_k."""
    theta = np.asarray(theta_rad, dtype=float)
    angle = np.linalg.norm(theta, axis=-1)
    small = angle < _SMALL_ANGLE_RAD
    c0 = np.cos(0.5 * angle)
    s0 = np.where(small, 0.5 - angle**2 / 48.0, np.sin(0.5 * angle) / np.where(small, 1.0, angle))
    return c0[..., None, None] * np.eye(4) + s0[..., None, None] * omega_matrix(theta)


def unit_vector(ra_rad: np.ndarray, dec_rad: np.ndarray) -> np.ndarray:
    """Unit vector of right ascension and declination, (cos d cos a, cos d sin a, sin d)."""
    ra, dec = np.asarray(ra_rad, dtype=float), np.asarray(dec_rad, dtype=float)
    cd = np.cos(dec)
    return np.stack([cd * np.cos(ra), cd * np.sin(ra), np.sin(dec)], -1)


def ra_dec(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right ascension in [0, 2 pi) and declination of unit vectors."""
    u = np.asarray(u, dtype=float)
    return (
        np.mod(np.arctan2(u[..., 1], u[..., 0]), 2 * np.pi),
        np.arcsin(np.clip(u[..., 2], -1.0, 1.0)),
    )


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between vectors (rad), accurate at small and large angles."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))
