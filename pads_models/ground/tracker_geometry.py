"""The two-axis gimballed tracker's geometry (report Sec. 5.2, Figures 5-7 and 5-8), which
the hardware truth models and the flight software share.

Tracker base axes T: x2 = boresight at zero gimbal angles, x1 = outer gimbal axis (fixed in the
base), x3 completes the right-handed set (``tracker_mount``: the base's mount on the vehicle,
from x2 and x1 in PADS axes).  The outer gimbal (+/-45 deg) turns about x1; the inner gimbal
(+/-15 deg) about n = R1(eps_O) x3.  For a star direction u in tracker axes:

    eps_O = atan(u3 / u2)                                   (Figure 5-8)
    eps_I = atan(-u1 / (u2 cos eps_O + u3 sin eps_O))

and the boresight at (eps_O, eps_I) is b = (-sin eps_I, cos eps_I cos eps_O, cos eps_I sin eps_O).
Angles in radians, batch axes first.
"""

from __future__ import annotations

import math

import numpy as np


def gimbal_angles(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(eps_O, eps_I) that put the tracker-axis direction u on the boresight."""
    u = np.asarray(u, dtype=float)
    eps_o = np.arctan2(u[..., 2], u[..., 1])
    eps_i = np.arctan2(-u[..., 0], u[..., 1] * np.cos(eps_o) + u[..., 2] * np.sin(eps_o))
    return eps_o, eps_i


def boresight(eps_o: np.ndarray, eps_i: np.ndarray) -> np.ndarray:
    """Boresight b in tracker axes at the given gimbal angles."""
    eps_o, eps_i = np.asarray(eps_o, dtype=float), np.asarray(eps_i, dtype=float)
    ci = np.cos(eps_i)
    return np.stack([-np.sin(eps_i), ci * np.cos(eps_o), ci * np.sin(eps_o)], -1)


def sensor_axes(eps_o: np.ndarray, eps_i: np.ndarray) -> np.ndarray:
    """SSU axes (x1', b, n) as rows, in tracker axes, shape (..., 3, 3)."""
    eps_o, eps_i = np.asarray(eps_o, dtype=float), np.asarray(eps_i, dtype=float)
    so, co, si, ci = np.sin(eps_o), np.cos(eps_o), np.sin(eps_i), np.cos(eps_i)
    z = np.zeros(np.broadcast(eps_o, eps_i).shape)
    x1 = np.stack([ci + z, si * co, si * so], -1)
    b = np.stack([-si + z, ci * co, ci * so], -1)
    n = np.stack([z, -so + z, co + z], -1)
    return np.stack([x1, b, n], -2)


def tracker_mount(boresight_body: np.ndarray, outer_axis_body: np.ndarray) -> np.ndarray:
    """C_tracker_from_pads (PADS -> tracker base) from the zero-gimbal boresight x2_T and the
    outer gimbal axis x1_T, both in PADS axes; x3_T = x1_T x x2_T.  Raises ValueError unless
    both are unit-normalisable and perpendicular (to 1e-6)."""
    b = np.asarray(boresight_body, dtype=float)
    o = np.asarray(outer_axis_body, dtype=float)
    if b.shape != (3,) or o.shape != (3,) or not (np.linalg.norm(b) > 0 and np.linalg.norm(o) > 0):
        raise ValueError("expected two non-zero 3-vectors")
    b, o = b / np.linalg.norm(b), o / np.linalg.norm(o)
    if abs(b @ o) > 1e-6:
        raise ValueError(
            f"the boresight and the outer gimbal axis must be perpendicular "
            f"(they are {math.degrees(math.acos(np.clip(b @ o, -1, 1))):.3f} deg "
            "apart)"
        )
    return np.stack([o, b, np.cross(o, b)])
