"""Vehicle truth attitude for the closed-loop simulation (report Sec. 3.2, Sec. 2.2 envelope).

The vehicle is earth-pointing (local vertical / local horizontal) with a limit cycle about each
axis.  The report gives no limit-cycle profile for the simulation; Table 3-4 assumes a rate of
0.005 deg/s and Sec. 2.2 bounds the envelope at +/-3 deg and +/-0.03 deg/s (3 sigma).  The
default profile is a thruster limit cycle: on each axis the rate is +/-rate, reversing at a
+/-amplitude dead band (a triangle wave in angle, period 4 amplitude / rate), with a phase per
axis and run (report-reading.md Sec. 6.1, [L]).

The body (PADS) attitude is A_true(t) = A(dq(theta_lc(t))) C_lvlh_from_eci(t), with the LVLH
frame of ``astro.lvlh_from_eci``: the limit-cycle angles are small rotations of the body.  The
gyros sense the body rotation vector of each 200 ms step (coning terms within a step, below
1e-10 rad here, are neglected).
"""

from __future__ import annotations

import numpy as np

from pads_models.jit import across_runs, njit


@njit(inline="always")
def _triangle(x, amplitude):
    """The limit cycle's triangle wave at phase x (cycles): +/- amplitude."""
    x -= np.floor(x)
    return amplitude * (4.0 * abs(x - 0.5) - 1.0)


@njit(signature="f8[:], f8[:,:], f8, f8, f8[:,:], out f8[:,:,:], out f8[:,:,:]")
def _truth_kernel(t_s, p_lvlh, rate, amplitude, phase, p_out, dtheta_out):
    n_runs, n_t = phase.shape[0], t_s.shape[0]
    period = 4.0 * amplitude / rate if rate > 0.0 and amplitude > 0.0 else 0.0
    for r in range(n_runs):
        for k in range(n_t):
            th0, th1, th2 = 0.0, 0.0, 0.0  # scalars: no allocation per step
            if period > 0.0:
                th0 = _triangle(t_s[k] / period + phase[r, 0], amplitude)
                th1 = _triangle(t_s[k] / period + phase[r, 1], amplitude)
                th2 = _triangle(t_s[k] / period + phase[r, 2], amplitude)
            a2 = th0 * th0 + th1 * th1 + th2 * th2
            s0 = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0  # dq(theta), |theta| << 1e-2 rad
            c0 = 1.0 - a2 / 8.0 + a2 * a2 / 384.0
            qx, qy, qz, qw = s0 * th0, s0 * th1, s0 * th2, c0
            x1, y1, z1, w1 = p_lvlh[k, 0], p_lvlh[k, 1], p_lvlh[k, 2], p_lvlh[k, 3]
            p_out[r, k, 0] = qw * x1 + qz * y1 - qy * z1 + qx * w1
            p_out[r, k, 1] = -qz * x1 + qw * y1 + qx * z1 + qy * w1
            p_out[r, k, 2] = qy * x1 - qx * y1 + qw * z1 + qz * w1
            p_out[r, k, 3] = -qx * x1 - qy * y1 - qz * z1 + qw * w1
            if k > 0:
                # increment p_k (x) conj(p_{k-1}) and its rotation vector
                bx, by, bz = -p_out[r, k - 1, 0], -p_out[r, k - 1, 1], -p_out[r, k - 1, 2]
                bw = p_out[r, k - 1, 3]
                ax, ay, az, aw = p_out[r, k, 0], p_out[r, k, 1], p_out[r, k, 2], p_out[r, k, 3]
                ix = aw * bx + az * by - ay * bz + ax * bw
                iy = -az * bx + aw * by + ax * bz + ay * bw
                iz = ay * bx - ax * by + aw * bz + az * bw
                iw = -ax * bx - ay * by - az * bz + aw * bw
                sgn = 1.0 if iw >= 0.0 else -1.0
                sv = np.sqrt(ix * ix + iy * iy + iz * iz)
                scale = 2.0 / abs(iw) if sv < 1e-12 else 2.0 * np.arctan2(sv, abs(iw)) / sv
                dtheta_out[r, k - 1, 0] = sgn * ix * scale
                dtheta_out[r, k - 1, 1] = sgn * iy * scale
                dtheta_out[r, k - 1, 2] = sgn * iz * scale


def truth(
    t_s: np.ndarray,
    p_lvlh: np.ndarray,
    rate_rad_per_s: float,
    amplitude_rad: float,
    phase: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """True attitude p (n_runs, n_t, 4) at the times t_s (n_t,), from the LVLH attitude
    p_lvlh (n_t, 4) and the limit cycle: on each axis a +/-amplitude triangle wave of slope
    +/-rate, ``phase`` (n_runs, 3) the fraction of its period at t = 0.  Also the body rotation
    vector of each step, dtheta (n_runs, n_t - 1, 3), with A(p_{k+1}) = exp(-[dtheta x]) A(p_k)."""
    t_s = np.ascontiguousarray(t_s, dtype=float)
    phase = np.ascontiguousarray(phase, dtype=float)
    if amplitude_rad > 1e-2:
        raise ValueError("the limit-cycle model assumes amplitudes below 0.01 rad (0.57 deg)")
    p = np.empty((phase.shape[0], len(t_s), 4))
    dtheta = np.empty((phase.shape[0], max(len(t_s) - 1, 0), 3))
    across_runs(
        _truth_kernel,
        (4, 5, 6),  # phase, p, dtheta
        t_s,
        np.ascontiguousarray(p_lvlh, dtype=float),
        rate_rad_per_s,
        amplitude_rad,
        phase,
        p,
        dtheta,
    )
    return p, dtheta
