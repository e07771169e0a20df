"""The pieces the closed-loop simulation (``analyses.simulation``) and the linear covariance
analysis (``analyses.covariance``) share, written once: the filter's tuning (Q, R, P0), the
Level-2 selection time, the star selection, the aberration of a star direction, the attitude
error and the effective bias error the filter's bias state should hold."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pads_models.flight import tracker_reference
from pads_models.ground.rotations import (
    dcm_from_esp,
    esp_conjugate,
    esp_multiply,
    rotation_vector_from_esp,
)

SPEED_OF_LIGHT_M_PER_S = 299_792_458.0


@dataclass(frozen=True)
class Tuning:
    """The flight filter's tuning over one update interval (Table 3-6): Q (n, n) and P0 (n, n)
    of its 6 + m states, R (2, 2) of a measurement (before any geometric R)."""

    Q: np.ndarray
    R: np.ndarray
    P0: np.ndarray


def tuning(config, states) -> Tuning:
    """Q, R and P0 of the filter of ``config`` (a SimulationConfig) with its extra ``states``
    (``filter_states.filter_states``): Q scaled to the update interval unless told not to."""
    f = config.filter
    scale = config.update_interval_s / f.q_reference_interval_s if f.q_scale_with_interval else 1
    Q = np.diag([f.q_attitude_rad2 * scale] * 3 + [f.q_bias_rad2_per_s2 * scale] * 3)
    P0 = np.diag([f.p0_attitude_rad**2] * 3 + [f.p0_bias_rad_per_s**2] * 3)
    return Tuning(
        states.process_noise(Q, config.update_interval_s),
        np.eye(2) * f.r_rad**2,
        states.initial_covariance(P0),
    )


def measurement_noise(filter_config, u_hat: np.ndarray) -> np.ndarray:
    """R (..., 2, 2) of the measurements of predicted directions u_hat (..., 3): the tuning's,
    or with ``r_geometric`` the sensor noise through the gimbal geometry."""
    f = filter_config
    if f.r_geometric:
        return tracker_reference.sensor_noise_covariance(
            f.r_rad, *tracker_reference.gimbal_angles(u_hat)
        )
    return np.broadcast_to(np.eye(2) * f.r_rad**2, u_hat.shape[:-1] + (2, 2))


@dataclass(frozen=True)
class SelectionTime:
    """When Level 2 selects the star of an update: at Level-1 step ``step`` of the interval,
    ``lead_s`` before the update (``TrackerConfig.selection_lead_s`` in whole steps, not before
    the interval's start)."""

    step: int
    lead_s: float


def selection_time(config) -> SelectionTime:
    n_per, dt = config.steps_per_update, config.level1_s
    j_sel = max(0, n_per - int(round(config.tracker.selection_lead_s / dt)))
    return SelectionTime(j_sel, (n_per - j_sel) * dt)


def select_star(
    p_hat: np.ndarray,
    env,
    u: int,
    C_tracker_from_pads: np.ndarray,
    t,
    prev_star: np.ndarray,
    prev_eps: np.ndarray,
    lead_s: float,
) -> np.ndarray:
    """Level-2 selection (Sec. 5.2.1) at attitudes p_hat (n, 4) for update u of ``env`` (an
    ``Environment``) with the tracker ``t`` (a ``TrackerConfig``): among the stars inside the
    gimbal limits (less a margin for the field's drift until the update), passing the
    exclusion rules and reachable by a slew plus acquisition within ``lead_s``, the one
    farthest from the previous star (the brightest for the first).  Returns the star index
    per run (-1: none)."""
    u_all = np.einsum("ij,rjk,sk->rsi", C_tracker_from_pads, dcm_from_esp(p_hat), env.star_eci)
    eps_o, eps_i = tracker_reference.gimbal_angles(u_all)
    margin = t.selection_margin_rad
    ok = (
        (u_all[..., 1] > 0)
        & (np.abs(eps_o) <= t.outer_limit_rad - margin)
        & (np.abs(eps_i) <= t.inner_limit_rad - margin)
        & env.usable[u][None, :]
    )
    slew_s = (
        np.maximum(np.abs(eps_o - prev_eps[:, :1]), np.abs(eps_i - prev_eps[:, 1:]))
        / t.slew_rate_rad_per_s
    )
    ok &= slew_s + t.search.acquisition_s <= lead_s
    first = prev_star < 0
    prev_dir = env.star_eci[np.maximum(prev_star, 0)]
    closeness = np.einsum("rk,sk->rs", prev_dir, env.star_eci)
    score = np.where(first[:, None], env.star_magnitude[None, :], closeness)
    score = np.where(ok, score, np.inf)
    star = np.argmin(score, axis=1)
    return np.where(np.isfinite(score[np.arange(len(star)), star]), star, -1)


def aberrate(star_eci: np.ndarray, velocity_m_per_s: np.ndarray) -> np.ndarray:
    """a' = (a + beta) / |a + beta| (Sec. 5.2.2): toward the observer's velocity."""
    v = star_eci + velocity_m_per_s / SPEED_OF_LIGHT_M_PER_S
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def rotation_error(p_true: np.ndarray, p_hat: np.ndarray) -> np.ndarray:
    """dtheta with A_true = (I - [dtheta x]) A_hat, in PADS axes (rad)."""
    return rotation_vector_from_esp(esp_multiply(p_true, esp_conjugate(p_hat)))


def effective_bias(
    e,
    axes_nominal: np.ndarray,
    walk: np.ndarray,
    t_s: float,
    omega_rad_per_s: np.ndarray,
    G: np.ndarray,
) -> np.ndarray:
    """The rate error (PADS axes) the filter's bias state should hold at t_s, for the gyro
    errors ``e`` (``gyro.GyroErrors``): each gyro's drift (constant, ramp and random walk)
    plus its uncompensated scale-factor and input-axis errors at the mean body rate
    ``omega`` (n_runs, 3) of the last interval."""
    sensed = np.einsum(
        "rgj,rj->rg",
        (1.0 + e.scale_factor)[..., None] * e.true_axes - axes_nominal,
        omega_rad_per_s,
    )
    drift = e.bias_rad_per_s + e.ramp_rad_per_s2 * t_s + walk
    if G.ndim == 3:  # per run (calibrated gyros)
        return np.einsum("rij,rj->ri", G, drift + sensed)
    return np.einsum("ij,rj->ri", G, drift + sensed)
