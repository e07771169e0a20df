"""Gyro Reference Module, the Level-1 flight software (report Sec. 5.1, Figure 5-3).

Every 200 ms: scale the pulse counts to rates, w~ = q dN / dT; map them to PADS axes through the
geometry matrix and compensate the bias estimate, w^ = G w~ - b^; advance the Euler symmetric
parameters in closed form, p_{k+1} = R(w^ dT) p_k with R = C0 I + S0 Omega(theta); normalise;
and accumulate the state transition matrix for the Kalman filter (Sec. 5.3.2).

The attitude recursion is sequential, so it runs as a compiled loop over runs and steps
(numba); everything around it is vectorised over runs and the steps of an update interval.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from pads_models.ground.rotations import dcm_from_esp
from pads_models.jit import across_runs, njit

if TYPE_CHECKING:
    from pads_models.flight.word import Arithmetic


def geometry_matrix(axes: np.ndarray, scale_factor: np.ndarray | None = None) -> np.ndarray:
    """G (3 x N_G) from the calibrated input axes (N_G x 3, PADS axes) and scale-factor
    errors: D = diag(1 + kappa) axes, G = (D^T D)^-1 D^T (= D^-1 for three gyros)."""
    axes = np.asarray(axes, dtype=float)
    kappa = np.zeros(len(axes)) if scale_factor is None else np.asarray(scale_factor)
    D = (1.0 + kappa)[:, None] * axes
    return np.linalg.solve(D.T @ D, D.T)


def rate_estimate(
    pulses: np.ndarray,
    G: np.ndarray,
    bias_rad_per_s: np.ndarray,
    pulse_weight_rad: float,
    dt_s: float,
) -> np.ndarray:
    """w^ = G (q dN / dT) - b^, shape (n_runs, n_steps, 3)."""
    measured = pulses * (pulse_weight_rad / dt_s)
    if G.ndim == 3:  # one (calibrated) geometry matrix per run
        return measured @ np.swapaxes(G, -1, -2) - bias_rad_per_s[:, None, :]
    return measured @ G.T - bias_rad_per_s[:, None, :]


@njit(inline="always")
def _accumulate_row(sums, r, i, c1, c2, c3, w1, w2, w3, h):
    """sums[r, i] += c (I - h [w x]) for the row vector c."""
    sums[r, i, 0] += c1 - h * (c2 * w3 - c3 * w2)
    sums[r, i, 1] += c2 - h * (c3 * w1 - c1 * w3)
    sums[r, i, 2] += c3 - h * (c1 * w2 - c2 * w1)


@njit(signature="f8[:,:], f8[:,:,:], f8, out f8[:,:,:], out f8[:,:,:]")
def _propagate_kernel(p0, omega, dt, p_out, sums):
    """For each run and step: theta = w dT; p_{k+1} = normalise(R(theta) p_k) with the closed
    form R = C0 I + S0 Omega(theta) written as dq (x) p, dq = (S0 theta, C0); and
    sums[r] = sum_k A(p_{k+1})^T (I - dT/2 [w_k x])."""
    n_runs, n = omega.shape[0], omega.shape[1]
    h = 0.5 * dt
    for r in range(n_runs):
        x, y, z, w = p0[r, 0], p0[r, 1], p0[r, 2], p0[r, 3]
        p_out[r, 0, 0], p_out[r, 0, 1], p_out[r, 0, 2], p_out[r, 0, 3] = x, y, z, w
        for i in range(3):
            for j in range(3):
                sums[r, i, j] = 0.0
        for k in range(n):
            w1, w2, w3 = omega[r, k, 0], omega[r, k, 1], omega[r, k, 2]
            t1, t2, t3 = w1 * dt, w2 * dt, w3 * dt
            a2 = t1 * t1 + t2 * t2 + t3 * t3
            if a2 < 1e-6:  # series in |theta|^2, exact to rounding below 1e-3 rad
                s0 = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0
                c0 = 1.0 - a2 / 8.0 + a2 * a2 / 384.0
            else:
                a = np.sqrt(a2)
                s0, c0 = np.sin(0.5 * a) / a, np.cos(0.5 * a)
            qx, qy, qz = s0 * t1, s0 * t2, s0 * t3
            nx = c0 * x + qz * y - qy * z + qx * w
            ny = -qz * x + c0 * y + qx * z + qy * w
            nz = qy * x - qx * y + c0 * z + qz * w
            nw = -qx * x - qy * y - qz * z + c0 * w
            norm = 1.0 / np.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
            x, y, z, w = nx * norm, ny * norm, nz * norm, nw * norm
            p_out[r, k + 1, 0], p_out[r, k + 1, 1] = x, y
            p_out[r, k + 1, 2], p_out[r, k + 1, 3] = z, w
            # rows of A(p)^T (the columns of A) times (I - dT/2 [w x])
            a00 = x * x - y * y - z * z + w * w
            a11 = -x * x + y * y - z * z + w * w
            a22 = -x * x - y * y + z * z + w * w
            a01, a10 = 2.0 * (x * y + z * w), 2.0 * (x * y - z * w)
            a02, a20 = 2.0 * (x * z - y * w), 2.0 * (x * z + y * w)
            a12, a21 = 2.0 * (y * z + x * w), 2.0 * (y * z - x * w)
            _accumulate_row(sums, r, 0, a00, a10, a20, w1, w2, w3, h)
            _accumulate_row(sums, r, 1, a01, a11, a21, w1, w2, w3, h)
            _accumulate_row(sums, r, 2, a02, a12, a22, w1, w2, w3, h)


def propagate(
    p0: np.ndarray, omega_rad_per_s: np.ndarray, dt_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every Level-1 step: the attitude p (n_runs, n + 1, 4), starting at p0, and the step
    sums sum_k A(p_{k+1})^T (I - dT/2 [w_k x]) (n_runs, 3, 3)."""
    omega = np.ascontiguousarray(omega_rad_per_s, dtype=float)
    p = np.empty((omega.shape[0], omega.shape[1] + 1, 4))
    sums = np.empty((omega.shape[0], 3, 3))
    across_runs(
        _propagate_kernel, (0, 1, 3, 4), np.ascontiguousarray(p0, dtype=float), omega, dt_s, p, sums
    )
    return p, sums


@dataclass(frozen=True)
class Interval:
    """The Level-1 output of one update interval."""

    p: np.ndarray  # (n_runs, n + 1, 4) estimated attitude at every step
    omega_rad_per_s: np.ndarray  # (n_runs, n, 3) rate estimate of every step
    phi_tt: np.ndarray  # (n_runs, 3, 3) attitude block of the accumulated transition
    phi_tb: np.ndarray  # (n_runs, 3, 3) attitude-from-bias block


def propagate_interval(
    p0: np.ndarray,
    bias_rad_per_s: np.ndarray,
    pulses: np.ndarray,
    G: np.ndarray,
    pulse_weight_rad: float,
    dt_s: float,
) -> Interval:
    """All Level-1 steps of one update interval for a batch of runs.  The transition is the
    step-by-step recursion of Sec. 5.3.2 for the rotation-vector error state,
    Phi_tt <- Phi_tt,k Phi_tt and Phi_tb <- Phi_tt,k Phi_tb + Phi_tb,k with
    Phi_tt,k = A(p_{k+1}) A(p_k)^T and Phi_tb,k = -dT (I - dT/2 [w^_k x]), which telescopes to

        Phi_tt = A_n A_0^T,   Phi_tb = -dT A_n sum_k A_{k+1}^T (I - dT/2 [w^_k x])."""
    omega = rate_estimate(pulses, G, bias_rad_per_s, pulse_weight_rad, dt_s)
    p, sums = propagate(p0, omega, dt_s)
    A_first, A_last = dcm_from_esp(p[:, 0]), dcm_from_esp(p[:, -1])
    return Interval(p, omega, A_last @ np.swapaxes(A_first, -1, -2), -dt_s * A_last @ sums)


def in_arithmetic(interval: Interval, arithmetic: Arithmetic, dt_s: float) -> Interval:
    """The interval's attitude computed again in ``arithmetic`` (``flight.arithmetic``: the
    closed form in the flight computer's words, renormalised every K cycles) from the same
    start and rate estimates, run by run; the transition matrix stays the float64 one (its
    round-off is second order in the filter)."""
    from pads_models.flight.arithmetic import propagate

    p = np.stack(
        [
            propagate(interval.p[r, 0], interval.omega_rad_per_s[r], dt_s, arithmetic).p
            for r in range(interval.p.shape[0])
        ]
    )
    return replace(interval, p=p)
