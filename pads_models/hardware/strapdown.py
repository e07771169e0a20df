"""A strapdown star tracker: a camera fixed in the body that measures many stars per frame
and outputs the attitude of its frame with a covariance (``tracker.type: strapdown``).

Not the report's tracker (Sec. 2.3.1's is gimballed and measures one star at a time): the
second tracker type of a current mission.  Its frame is the gimballed tracker's at zero
gimbal angles (``tracker_geometry.tracker_mount``): the boresight is its second axis, so an error
"about the boresight" is the second component of a tracker-axis vector.

- The stars of a frame: the catalogue stars within ``half_field_rad`` of the boresight and
  no fainter than ``mag_limit``, the brightest ``max_stars`` of them (``stars_in_field``);
  a frame with fewer than ``min_stars`` gives no attitude.
- Each star's centroid error (NEA, 1 sigma per focal-plane axis) is photon-limited:
  sigma(m) = star_nea_rad 10^(0.2 (m - nea_magnitude)) (signal ~ 10^(-0.4 m), noise ~
  sqrt(signal)), as the Sec. 4.1.1 chain of the report's SSU scales with magnitude.
- The attitude of a frame is the weighted least-squares (Wahba) solution, by Davenport's
  q-method (``q_method``), with weights 1/sigma_i^2; its covariance is
  (sum_i w_i (I - b_i b_i^T))^-1 (Shuster and Oh 1981), in which the error about the
  boresight is several times the error across it for a field a few tens of degrees wide
  (``solution_covariance``).
- The solution's systematic errors: a constant ``bias_rad`` (tracker axes) and a
  low-frequency error (``low_frequency_rad``, a first-order Gauss-Markov process per axis
  with ``low_frequency_time_s``), as datasheets give them.

Arrays: batch axes first, stars next, components last; attitudes are Euler symmetric
parameters, scalar last, of the ECI -> frame matrix (``ground.rotations``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models import checks
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG


@dataclass(frozen=True)
class StrapdownConfig:
    """A strapdown tracker's optics, detection and error terms (SI inside).  Defaults: a
    current commercial small-satellite unit (docs/your-mission.md lists the figures)."""

    C_tracker_from_pads: tuple = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))
    half_field_rad: float = 10.0 * RAD_PER_DEG  # a 20 deg circular field
    mag_limit: float = 6.0
    min_stars: int = 3
    max_stars: int = 10
    update_rate_hz: float = 5.0
    star_nea_rad: float = 4.0 * RAD_PER_ARCSEC  # one star's centroid error at nea_magnitude
    nea_magnitude: float = 5.0
    bias_rad: tuple = (0.0, 0.0, 0.0)  # constant, tracker axes (x, boresight, z)
    low_frequency_rad: tuple = (0.0, 0.0, 0.0)  # sigma per tracker axis
    low_frequency_time_s: float = 1000.0
    sun_exclusion_rad: float = 45.0 * RAD_PER_DEG  # boresight to the Sun
    earth_exclusion_rad: float = 25.0 * RAD_PER_DEG  # boresight to the Earth's limb
    moon_exclusion_rad: float = 10.0 * RAD_PER_DEG  # boresight to the Moon

    def __post_init__(self):
        C = np.asarray(self.C_tracker_from_pads, dtype=float)
        if C.shape != (3, 3) or not np.allclose(C @ C.T, np.eye(3), atol=1e-9):
            raise ValueError("C_tracker_from_pads: expected a 3 x 3 rotation matrix")
        checks.between("half_field_rad", self.half_field_rad, 1e-6, math.pi / 2)
        checks.number("mag_limit", self.mag_limit)
        checks.number("nea_magnitude", self.nea_magnitude)
        checks.whole("min_stars", self.min_stars, 2, 100)
        checks.whole("max_stars", self.max_stars, self.min_stars, 100)
        checks.fields(self, checks.positive, "update_rate_hz", "star_nea_rad")
        checks.fields(self, checks.positive, "low_frequency_time_s")
        checks.fields(
            self,
            checks.non_negative,
            "sun_exclusion_rad",
            "earth_exclusion_rad",
            "moon_exclusion_rad",
        )
        for name in ("bias_rad", "low_frequency_rad"):
            checks.vector(name, getattr(self, name))
        for i, s in enumerate(self.low_frequency_rad):
            checks.non_negative(f"low_frequency_rad[{i}]", s)

    @property
    def frame_interval_s(self) -> float:
        return 1.0 / self.update_rate_hz


def star_nea_rad(magnitude, config: StrapdownConfig) -> np.ndarray:
    """One star's centroid error (rad, 1 sigma per focal-plane axis) at ``magnitude``:
    photon-limited, x 10^(0.2 dm) from the reference."""
    m = np.asarray(magnitude, dtype=float)
    return config.star_nea_rad * 10.0 ** (0.2 * (m - config.nea_magnitude))


def stars_in_field(
    b_tracker: np.ndarray, magnitudes: np.ndarray, config: StrapdownConfig
) -> np.ndarray:
    """Which stars a frame uses, (..., n_stars) bool, from their tracker-axis directions
    (..., n_stars, 3): inside the field (within half_field_rad of the boresight, the second
    axis) and no fainter than mag_limit, the brightest max_stars of them."""
    b = np.asarray(b_tracker, dtype=float)
    m = np.broadcast_to(np.asarray(magnitudes, dtype=float), b.shape[:-1])
    seen = (b[..., 1] >= math.cos(config.half_field_rad)) & (m <= config.mag_limit)
    if not seen.any():
        return seen
    rank = np.argsort(np.where(seen, m, np.inf), axis=-1, kind="stable")
    order = np.empty_like(rank)
    np.put_along_axis(order, rank, np.arange(rank.shape[-1]), axis=-1)
    return seen & (order < config.max_stars)


def q_method(b: np.ndarray, r: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Davenport's q-method: the attitude p (..., 4) whose A(p) minimises
    sum_i w_i |b_i - A r_i|^2 for observed frame directions b (..., k, 3), reference (ECI)
    directions r (..., k, 3) and weights w (..., k) (0: unused).  The eigenvector of the
    largest eigenvalue of K = [[S - sigma I, z], [z^T, sigma]], B = sum w b r^T,
    S = B + B^T, sigma = tr B, z = (B23 - B32, B31 - B13, B12 - B21)."""
    B = np.einsum("...k,...ki,...kj->...ij", w, b, r)
    sigma = np.trace(B, axis1=-2, axis2=-1)
    z = np.stack(
        [B[..., 1, 2] - B[..., 2, 1], B[..., 2, 0] - B[..., 0, 2], B[..., 0, 1] - B[..., 1, 0]],
        -1,
    )
    K = np.zeros(B.shape[:-2] + (4, 4))
    K[..., :3, :3] = B + np.swapaxes(B, -1, -2) - sigma[..., None, None] * np.eye(3)
    K[..., :3, 3] = z
    K[..., 3, :3] = z
    K[..., 3, 3] = sigma
    _, vectors = np.linalg.eigh(K)
    p = vectors[..., :, -1]
    return np.where(p[..., 3:4] < 0, -p, p)


def solution_covariance(b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The covariance (rad^2, frame axes) of the q-method attitude's small-angle error,
    (sum_i w_i (I - b_i b_i^T))^-1 for the frame directions b (..., k, 3) and weights
    w = 1 / sigma_i^2 (..., k) (Shuster and Oh 1981)."""
    b = np.asarray(b, dtype=float)
    w = np.asarray(w, dtype=float)
    F = np.einsum("...k,ij->...ij", w, np.eye(3)) - np.einsum("...k,...ki,...kj->...ij", w, b, b)
    return np.linalg.inv(F)


def perturbed_directions(b: np.ndarray, sigma_rad: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Directions b (..., k, 3) with an isotropic centroid error of sigma_rad (..., k) per
    focal-plane axis, from two standard normals per star (..., k, 2), renormalised."""
    b = np.asarray(b, dtype=float)
    helper = np.where(np.abs(b[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    e1 = np.cross(b, helper)
    e1 /= np.linalg.norm(e1, axis=-1, keepdims=True)
    e2 = np.cross(b, e1)
    s = np.asarray(sigma_rad, dtype=float)[..., None]
    out = b + s * (normals[..., :1] * e1 + normals[..., 1:2] * e2)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def frame_sigmas_rad(covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cross-boresight and about-boresight 1-sigma errors of a solution covariance (rad):
    the RMS of the two axes across the boresight, and the boresight axis' (the second)."""
    c = np.asarray(covariance, dtype=float)
    cross = np.sqrt(0.5 * (c[..., 0, 0] + c[..., 2, 2]))
    return cross, np.sqrt(c[..., 1, 1])
