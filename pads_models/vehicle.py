"""Vehicle truth attitude for the closed-loop simulation (report Sec. 3.2, Sec. 2.2 envelope).

The vehicle is earth-pointing (local vertical / local horizontal) with a limit cycle about each
axis.  The report gives no limit-cycle profile for the simulation; Table 3-4 assumes a rate of
0.005 deg/s and Sec. 2.2 bounds the envelope at +/-3 deg and +/-0.03 deg/s (3 sigma).  The
default profile is a thruster limit cycle: on each axis the rate is +/-rate, reversing at a
+/-amplitude dead band (a triangle wave in angle, period 4 amplitude / rate), with a phase per
axis and run (ad-spec.md Sec. 7.1, [L]).

The body (PADS) attitude is A_true(t) = A(dq(theta_lc(t))) C_lvlh_from_eci(t): the limit-cycle
angles are small rotations of the body from LVLH.
"""

from __future__ import annotations

import numpy as np

from .rotations import esp_from_dcm, esp_from_rotation_vector, esp_multiply


def triangle_wave(t_s: np.ndarray, rate_rad_per_s: float, amplitude_rad: float,
                  phase: np.ndarray) -> np.ndarray:
    """Limit-cycle angles (n_runs, n_t, 3): +/-amplitude triangle waves of slope +/-rate.
    ``phase`` (n_runs, 3) in [0, 1) is the fraction of the period at t = 0."""
    t, phase = np.asarray(t_s, dtype=float), np.asarray(phase, dtype=float)
    if rate_rad_per_s == 0 or amplitude_rad == 0:
        return np.zeros(phase.shape[:-1] + t.shape + (3,))
    period = 4.0 * amplitude_rad / rate_rad_per_s
    x = np.mod(t[None, :, None] / period + phase[:, None, :], 1.0)
    return amplitude_rad * (4.0 * np.abs(x - 0.5) - 1.0)


def attitude(C_lvlh_from_eci: np.ndarray, limit_cycle_rad: np.ndarray) -> np.ndarray:
    """True body attitude p (n_runs, n_t, 4) from the LVLH frame (n_t, 3, 3) and the
    limit-cycle rotation vectors (n_runs, n_t, 3)."""
    p_lvlh = esp_from_dcm(C_lvlh_from_eci)
    return esp_multiply(esp_from_rotation_vector(limit_cycle_rad), p_lvlh[None])


def lvlh_from_eci(r_m: np.ndarray, v_m_per_s: np.ndarray) -> np.ndarray:
    """C_lvlh_from_eci (n_t, 3, 3): rows x = completes the triad (along velocity for a circular
    orbit), y = -orbit normal, z = nadir (Sec. 3.2 earth pointing; ad-spec.md Sec. 7.1)."""
    z = -r_m / np.linalg.norm(r_m, axis=-1, keepdims=True)
    h = np.cross(r_m, v_m_per_s)
    y = -h / np.linalg.norm(h, axis=-1, keepdims=True)
    x = np.cross(y, z)
    return np.stack([x, y, z], -2)
