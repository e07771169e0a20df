"""Two-axis gimballed tracker geometry in the flight software (report Sec. 5.2, Figures 5-7
and 5-8): its gimbal limits, measurement and measurement noise.  The geometry itself
(``gimbal_angles``, ``boresight``, ``sensor_axes``), which the hardware truth models share, is
``pads_models.ground.tracker_geometry``'s, imported here for the flight software's callers.

Tracker base axes T: x2 = boresight at zero gimbal angles, x1 = outer gimbal axis (fixed in the
base), x3 completes the right-handed set.  The outer gimbal (+/-45 deg) turns about x1; the
inner gimbal (+/-15 deg) about n = R1(eps_O) x3.  For a star direction u in tracker axes:

    eps_O = atan(u3 / u2)                                   (Figure 5-8)
    eps_I = atan(-u1 / (u2 cos eps_O + u3 sin eps_O))

and the boresight at (eps_O, eps_I) is b = (-sin eps_I, cos eps_I cos eps_O, cos eps_I sin eps_O).
The measurement is the pair of gimbal-angle sines, y = [sin eps_I, sin eps_O] =
[-u1, u3 / sqrt(1 - u1^2)] (report-reading.md Sec. 3.5).  Angles in radians, batch axes first.
"""

from __future__ import annotations

import numpy as np

from pads_models.ground.tracker_geometry import boresight as boresight  # re-exported
from pads_models.ground.tracker_geometry import gimbal_angles, sensor_axes

OUTER_LIMIT_RAD = np.radians(45.0)
INNER_LIMIT_RAD = np.radians(15.0)


def within_gimbal_limits(
    u: np.ndarray,
    outer_limit_rad: float = OUTER_LIMIT_RAD,
    inner_limit_rad: float = INNER_LIMIT_RAD,
) -> np.ndarray:
    """True where the direction is reachable: u2 > 0 and both gimbal angles within their
    stops (the availability test of Sec. 5.2.1)."""
    u = np.asarray(u, dtype=float)
    eps_o, eps_i = gimbal_angles(u)
    return (u[..., 1] > 0) & (np.abs(eps_o) <= outer_limit_rad) & (np.abs(eps_i) <= inner_limit_rad)


def measurement(u: np.ndarray) -> np.ndarray:
    """y = [sin eps_I, sin eps_O] = [-u1, u3 / sqrt(1 - u1^2)] for a unit vector u."""
    u = np.asarray(u, dtype=float)
    r = np.sqrt(1.0 - u[..., 0] ** 2)
    return np.stack([-u[..., 0], u[..., 2] / r], -1)


def observed_direction(
    eps_o: np.ndarray, eps_i: np.ndarray, d1: np.ndarray, d3: np.ndarray
) -> np.ndarray:
    """Line of sight from read gimbal angles and the SSU star offsets d1 (along x1') and d3
    (along n), taken as direction cosines (report-reading.md Sec. 3.6)."""
    axes = sensor_axes(eps_o, eps_i)
    d1, d3 = np.asarray(d1, dtype=float), np.asarray(d3, dtype=float)
    s2 = np.sqrt(1.0 - d1**2 - d3**2)
    return (
        d1[..., None] * axes[..., 0, :]
        + s2[..., None] * axes[..., 1, :]
        + d3[..., None] * axes[..., 2, :]
    )


def sensor_noise_covariance(sigma_rad: float, eps_o: np.ndarray, eps_i: np.ndarray) -> np.ndarray:
    """R (..., 2, 2) of y for independent SSU offsets d1, d3 of sigma each: d1 turns eps_I,
    so sin eps_I moves by cos eps_I d1; d3 turns eps_O by d3 / cos eps_I, so sin eps_O moves
    by cos eps_O d3 / cos eps_I."""
    eps_o, eps_i = np.broadcast_arrays(np.asarray(eps_o, float), np.asarray(eps_i, float))
    R = np.zeros(eps_o.shape + (2, 2))
    R[..., 0, 0] = (sigma_rad * np.cos(eps_i)) ** 2
    R[..., 1, 1] = (sigma_rad * np.cos(eps_o) / np.cos(eps_i)) ** 2
    return R


def measurement_jacobian(u: np.ndarray) -> np.ndarray:
    """dy/du at a unit vector u, shape (..., 2, 3)."""
    u = np.asarray(u, dtype=float)
    r = np.sqrt(1.0 - u[..., 0] ** 2)
    z = np.zeros(u.shape[:-1])
    return np.stack(
        [np.stack([-1.0 + z, z, z], -1), np.stack([u[..., 0] * u[..., 2] / r**3, z, 1.0 / r], -1)],
        -2,
    )
