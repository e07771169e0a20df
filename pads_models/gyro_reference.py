"""Gyro Reference Module, the Level-1 flight software (report Sec. 5.1, Figure 5-3).

Every 200 ms: scale the pulse counts to rates, w~ = q dN / dT; map them to PADS axes through the
geometry matrix and compensate the bias estimate, w^ = G w~ - b^; advance the Euler symmetric
parameters in closed form, p_{k+1} = R(w^ dT) p_k with R = C0 I + S0 Omega(theta); normalise;
and accumulate the state transition matrix for the Kalman filter (Sec. 5.3.2).

The steps of one update interval are computed at once, vectorised over runs and time: the
product R_{n-1} ... R_0 p_0 is an associative scan (``propagate``), and the transition matrix
accumulated step by step (Phi_tt <- Phi_tt,k Phi_tt; Phi_tb <- Phi_tt,k Phi_tb + Phi_tb,k with
Phi_tt,k = A(p_{k+1}) A(p_k)^T) telescopes to the closed sums of ``transition_matrix``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .rotations import dcm_from_esp, esp_multiply, esp_normalize, esp_right_matrix


def geometry_matrix(axes: np.ndarray, scale_factor: np.ndarray | None = None) -> np.ndarray:
    """G (3 x N_G) from the calibrated input axes (N_G x 3, PADS axes) and scale-factor
    errors: D = diag(1 + kappa) axes, G = (D^T D)^-1 D^T (= D^-1 for three gyros)."""
    axes = np.asarray(axes, dtype=float)
    kappa = np.zeros(len(axes)) if scale_factor is None else np.asarray(scale_factor)
    D = (1.0 + kappa)[:, None] * axes
    return np.linalg.solve(D.T @ D, D.T)


def rate_estimate(pulses: np.ndarray, G: np.ndarray, bias_rad_per_s: np.ndarray,
                  pulse_weight_rad: float, dt_s: float) -> np.ndarray:
    """w^ = G (q dN / dT) - b^, shape (n_runs, n_steps, 3)."""
    measured = pulses * (pulse_weight_rad / dt_s)
    return np.einsum("ij,rkj->rki", G, measured) - bias_rad_per_s[:, None, :]


def step_quaternions(theta_rad: np.ndarray) -> np.ndarray:
    """dq with R(theta) p = dq (x) p: (S0 theta, C0), S0 = sin(|theta|/2)/|theta| (series for
    small angles), C0 = cos(|theta|/2)."""
    angle = np.linalg.norm(theta_rad, axis=-1, keepdims=True)
    small = angle < 1e-6
    s0 = np.where(small, 0.5 - angle**2 / 48.0, np.sin(0.5 * angle) / np.where(small, 1, angle))
    return np.concatenate([s0 * theta_rad, np.cos(0.5 * angle)], -1)


def propagate(p0: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """p_k = dq_{k-1} (x) ... (x) dq_0 (x) p_0 for k = 0..n, shape (n_runs, n + 1, 4), each
    normalised.  A two-level scan: cumulative products inside blocks of ~sqrt(n) steps, then
    across blocks, so the Python loop runs ~2 sqrt(n) times whatever the number of runs."""
    n_runs, n, _ = dq.shape
    block = max(1, int(np.ceil(np.sqrt(n))))
    n_blocks = -(-n // block)
    x = np.zeros((n_runs, n_blocks * block, 4))
    x[..., 3] = 1.0
    x[:, :n] = dq
    x = x.reshape(n_runs, n_blocks, block, 4)
    for j in range(1, block):
        x[:, :, j] = esp_multiply(x[:, :, j], x[:, :, j - 1])
    starts = np.empty((n_runs, n_blocks, 4))
    acc = np.asarray(p0, dtype=float)
    for b in range(n_blocks):
        starts[:, b] = acc
        acc = esp_multiply(x[:, b, -1], acc)
    p = x @ np.swapaxes(esp_right_matrix(starts), -1, -2)      # x (x) start, per block
    p = p.reshape(n_runs, n_blocks * block, 4)[:, :n]
    return esp_normalize(np.concatenate([np.asarray(p0, dtype=float)[:, None], p], axis=1))


@dataclass(frozen=True)
class Interval:
    """The Level-1 output of one update interval."""

    p: np.ndarray            # (n_runs, n + 1, 4) estimated attitude at every step
    omega_rad_per_s: np.ndarray   # (n_runs, n, 3) rate estimate of every step
    phi_tt: np.ndarray       # (n_runs, 3, 3) attitude block of the accumulated transition
    phi_tb: np.ndarray       # (n_runs, 3, 3) attitude-from-bias block


def dcm_sum(p: np.ndarray) -> np.ndarray:
    """sum_k A(p_k) over axis 1, from the second moments S = sum_k p_k p_k^T (A is quadratic in
    p): sum A = (S44 - S11 - S22 - S33) I + 2 S_ee - 2 [s x], s = sum_k chi_k e_k."""
    S = np.swapaxes(p, -1, -2) @ p                                   # (n_runs, 4, 4)
    trace_e = S[:, 0, 0] + S[:, 1, 1] + S[:, 2, 2]
    s = S[:, :3, 3]
    out = 2.0 * S[:, :3, :3] + (S[:, 3, 3] - trace_e)[:, None, None] * np.eye(3)
    out[:, 0, 1] += 2 * s[:, 2]
    out[:, 1, 0] -= 2 * s[:, 2]
    out[:, 0, 2] -= 2 * s[:, 1]
    out[:, 2, 0] += 2 * s[:, 1]
    out[:, 1, 2] += 2 * s[:, 0]
    out[:, 2, 1] -= 2 * s[:, 0]
    return out


def transition_matrix(p: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Accumulated transition of the attitude/bias error state (rotation-vector attitude
    error, A_true = (I - [dtheta x]) A^; dtheta' = -[w^ x] dtheta - db) over the steps of p:

        Phi_tt = A_n A_0^T,   Phi_tb = sum_k A_n A_{k+1}^T (-dT (I - dT/2 [w^_k x]))

    Per step, A_{k+1}^T (I - dT/2 [w^ x]) = A_{k+1/2}^T to second order in w^ dT (the half-step
    attitude is the normalised chord midpoint), so the sum is formed from second moments."""
    A_first, A_last = dcm_from_esp(p[:, 0]), dcm_from_esp(p[:, -1])
    mid = esp_normalize(p[:, 1:] + p[:, :-1])
    return (A_last @ np.swapaxes(A_first, -1, -2),
            -dt_s * A_last @ np.swapaxes(dcm_sum(mid), -1, -2))


def propagate_interval(p0: np.ndarray, bias_rad_per_s: np.ndarray, pulses: np.ndarray,
                       G: np.ndarray, pulse_weight_rad: float, dt_s: float) -> Interval:
    """All Level-1 steps of one update interval for a batch of runs."""
    omega = rate_estimate(pulses, G, bias_rad_per_s, pulse_weight_rad, dt_s)
    p = propagate(p0, step_quaternions(omega * dt_s))
    phi_tt, phi_tb = transition_matrix(p, dt_s)
    return Interval(p, omega, phi_tt, phi_tb)
