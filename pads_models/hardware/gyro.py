"""Gyro Reference Assembly truth model (report Sec. 2.3.3; simulation values of Table 3-6).

Single-degree-of-freedom, pulse-rebalanced rate-integrating gyros: each senses the rotation about
its true input axis, with scale-factor error, a drift bias, a drift-rate ramp and white rate noise,
and puts out whole pulses of 0.1 arcsec; the remainder is carried (pulse rebalance), so
quantization does not accumulate.  Pulses are accumulated over the 200 ms Level-1 cycle.

Sensed angle over step k of gyro i (report-reading.md Sec. 2.5):

    dTheta_i = (1 + kappa_i) g_true_i . dtheta_true + (beta_i + betadot_i t) dT + N w_k sqrt(dT)

with dtheta_true the body rotation vector of the step (coning terms, below 1e-10 rad per step at
these rates, are neglected) and w_k standard normal.  "0.02 deg/hr with 1 second smoothing" means
the 1-s average of the rate noise has that sigma: the angle random walk is N = sigma sqrt(1 s).
Arrays: (n_runs, n_steps, n_gyros); angles in rad, rates in rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pads_models.jit import across_runs, njit
from pads_models.units import RAD_PER_ARCSEC

PULSE_WEIGHT_RAD = 0.1 * RAD_PER_ARCSEC  # Sec. 2.3.3.2: 0.1 arcsec per pulse
LEVEL1_CYCLE_S = 0.2  # Sec. 2.3.6: pulses read every 200 ms


def arw_from_smoothed_noise(sigma_rad_per_s: float, smoothing_s: float) -> float:
    """Angle random walk (rad/sqrt(s)) of white rate noise whose average over ``smoothing_s``
    has standard deviation ``sigma_rad_per_s``: N = sigma sqrt(tau)."""
    return sigma_rad_per_s * np.sqrt(smoothing_s)


@dataclass(frozen=True)
class GyroErrors:
    """Realised (per-run) gyro errors.  Shapes: (n_runs, n_gyros), axes (n_runs, n_gyros, 3)."""

    bias_rad_per_s: np.ndarray
    ramp_rad_per_s2: np.ndarray
    scale_factor: np.ndarray
    true_axes: np.ndarray
    arw_rad_per_sqrt_s: float
    rrw_rad_per_s_per_sqrt_s: float = 0.0  # rate random walk of the bias


def perpendiculars(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """e1, e2 (n_gyros, 3) of each nominal input axis (``misaligned_axes``' directions 0 and
    pi/2)."""
    g = np.asarray(axes, dtype=float)
    helper = np.where(np.abs(g[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(g, helper)
    e1 /= np.linalg.norm(e1, axis=-1, keepdims=True)
    return e1, np.cross(g, e1)


def misaligned_axes(
    nominal_axes: np.ndarray, angle_rad: np.ndarray, direction_rad: np.ndarray
) -> np.ndarray:
    """Tilt each nominal input axis by ``angle`` toward a perpendicular direction at
    ``direction`` (rad) around it.  nominal (n_gyros, 3); angle, direction (..., n_gyros)."""
    g = np.asarray(nominal_axes, dtype=float)
    e1, e2 = perpendiculars(g)
    perp = np.cos(direction_rad)[..., None] * e1 + np.sin(direction_rad)[..., None] * e2
    return np.cos(angle_rad)[..., None] * g + np.sin(angle_rad)[..., None] * perp


@njit(
    signature=(
        "f8[:,:,:], f8[:], f8, f8, f8[:,:,:], f8[:,:], f8[:,:], f8[:,:], f8, f8[:,:,:], f8, "
        "f8[:,:,:], out f8[:,:], out f8[:,:], out f8[:,:,:]"
    )
)
def _pulse_kernel(
    dtheta,
    t_s,
    dt,
    q,
    axes,
    scale_factor,
    bias,
    ramp,
    noise_step,
    normals,
    walk_step,
    walk_normals,
    walk,
    residual,
    pulses,
):
    """Sensed angle of every gyro and step; whole pulses out, the remainder carried.  The
    bias random walk ``walk`` advances by walk_step x walk_normals each step.  The gyros of a
    run go step by step together: each one's carry is a chain of dependent operations (a
    divide and a floor a step) that the others' overlap; each gyro's arithmetic is the same,
    in the same order, as alone (benchmarks/RESULTS-kernel.md)."""
    n_runs, n, n_g = normals.shape[0], normals.shape[1], normals.shape[2]
    for r in range(n_runs):
        for k in range(n):
            for g in range(n_g):
                along = (
                    axes[r, g, 0] * dtheta[r, k, 0]
                    + axes[r, g, 1] * dtheta[r, k, 1]
                    + axes[r, g, 2] * dtheta[r, k, 2]
                )
                acc = residual[r, g] + (
                    (1.0 + scale_factor[r, g]) * along
                    + (bias[r, g] + walk[r, g] + ramp[r, g] * (t_s[k] + 0.5 * dt)) * dt
                    + noise_step * normals[r, k, g]
                )
                if walk_step > 0.0:
                    walk[r, g] += walk_step * walk_normals[r, k, g]
                count = np.floor(acc / q)
                residual[r, g] = acc - count * q
                pulses[r, k, g] = count


class PulseCounter:
    """The gyros of a batch of runs: sensed angles to pulse counts, remainders carried from
    one update interval to the next."""

    def __init__(self, errors: GyroErrors, pulse_weight_rad: float = PULSE_WEIGHT_RAD):
        self.errors = errors
        self.q = pulse_weight_rad
        self.residual_rad = np.zeros(errors.bias_rad_per_s.shape)
        self.walk_rad_per_s = np.zeros(errors.bias_rad_per_s.shape)

    def pulses(
        self,
        dtheta_true_rad: np.ndarray,
        t_s: np.ndarray,
        dt_s: float,
        normals: np.ndarray,
        walk_normals: np.ndarray | None = None,
    ) -> np.ndarray:
        """Pulse counts (n_runs, n_steps, n_gyros) for the body rotation vectors of the steps
        dtheta_true_rad (n_runs, n_steps, 3) starting at t_s (n_steps,) from the run start;
        ``normals`` are the standard normal draws of the rate noise, ``walk_normals`` those of
        the bias random walk (needed when it is not zero)."""
        e = self.errors
        walk_step = e.rrw_rad_per_s_per_sqrt_s * np.sqrt(dt_s)
        if walk_step > 0 and walk_normals is None:
            raise ValueError("a rate random walk needs its normal draws")
        out = np.empty(normals.shape)
        across_runs(
            _pulse_kernel,
            (0, 4, 5, 6, 7, 9, 11, 12, 13, 14),  # every argument but the times and scalars
            np.ascontiguousarray(dtheta_true_rad, dtype=float),
            np.ascontiguousarray(t_s, dtype=float),
            dt_s,
            self.q,
            np.ascontiguousarray(e.true_axes),
            np.ascontiguousarray(e.scale_factor, dtype=float),
            np.ascontiguousarray(e.bias_rad_per_s, dtype=float),
            np.ascontiguousarray(e.ramp_rad_per_s2, dtype=float),
            e.arw_rad_per_sqrt_s * np.sqrt(dt_s),
            np.ascontiguousarray(normals),
            walk_step,
            np.ascontiguousarray(normals if walk_normals is None else walk_normals),
            self.walk_rad_per_s,
            self.residual_rad,
            out,
        )
        return out


def allan_deviation(rate: np.ndarray, dt_s: float, taus_s: np.ndarray) -> np.ndarray:
    """Overlapping Allan deviation of a rate record sampled every ``dt_s`` (IEEE Std 952):
    white rate noise gives N / sqrt(tau), a rate random walk K gives K sqrt(tau / 3), a rate
    ramp R gives R tau / sqrt(2)."""
    angle = np.concatenate([[0.0], np.cumsum(rate) * dt_s])
    out = []
    for tau in taus_s:
        m = int(round(tau / dt_s))
        d = angle[2 * m :] - 2 * angle[m:-m] + angle[: -2 * m]
        out.append(np.sqrt(np.mean(d**2) / (2 * (m * dt_s) ** 2)))
    return np.array(out)
