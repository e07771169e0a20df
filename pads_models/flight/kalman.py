"""Kalman filter module (report Sec. 5.3): the 6-state extended Kalman filter of PADS.

State: x = [dtheta (3, rad, PADS axes), db (3, rad/s)] with A_true = (I - [dtheta x]) A^ and
db = b_true - b^ (the multiplicative form of report-reading.md Sec. 4.1; identical to first
order with the report's Euler-parameter variations).  The error state is zero after every
update: Phi is accumulated from the last update (Level 1), then at the update (Level 3)

    P-  = Phi P+ Phi^T + Q
    K   = P- H^T (H P- H^T + R)^-1
    P+  = (I - K H) P- (I - K H)^T + K R K^T      (Joseph form, then symmetrised)
    dx  = K dy;   p+ = dq(dtheta) (x) p-;   b+ = b- + db

H = [H_theta, 0]: a star measurement does not see the bias directly.  Vectorised over runs:
P (n_runs, 6, 6), H (n_runs, 2, 6), residuals (n_runs, 2).  A filter with extra states
(``analyses.filter_states``: estimated calibration states and considered sources) has the
same functions over 6 + m states; ``update(..., n_update=)`` leaves the considered ones
unchanged (Schmidt-Kalman).  ``arithmetic`` (``flight.filter_arithmetic.FilterArithmetic``,
None for float64) rounds each stored quantity into the flight computer's word.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pads_models.flight.tracker_reference import measurement_jacobian
from pads_models.ground.rotations import esp_from_rotation_vector, esp_multiply, esp_normalize, skew

if TYPE_CHECKING:
    from pads_models.flight.filter_arithmetic import FilterArithmetic


def transition(phi_tt: np.ndarray, phi_tb: np.ndarray) -> np.ndarray:
    """Phi = [[Phi_tt, Phi_tb], [0, I]], shape (n_runs, 6, 6)."""
    n = phi_tt.shape[0]
    phi = np.zeros((n, 6, 6))
    phi[:, :3, :3], phi[:, :3, 3:], phi[:, 3:, 3:] = phi_tt, phi_tb, np.eye(3)
    return phi


def propagate_covariance(
    P: np.ndarray, phi: np.ndarray, Q: np.ndarray, arithmetic: FilterArithmetic | None = None
) -> np.ndarray:
    """P- = Phi P Phi^T + Q, symmetrised."""
    P = phi @ P @ np.swapaxes(phi, -1, -2) + Q
    P = 0.5 * (P + np.swapaxes(P, -1, -2))
    return P if arithmetic is None else arithmetic.covariance(P)


def measurement_matrix(u_hat: np.ndarray, C_tracker_from_pads: np.ndarray) -> np.ndarray:
    """H = [J_y(u^) [u^ x] C_tracker_from_pads, 0] (2 x 6) for the predicted tracker-axis star
    direction u^."""
    h_theta = measurement_jacobian(u_hat) @ skew(u_hat) @ C_tracker_from_pads
    return np.concatenate([h_theta, np.zeros(h_theta.shape[:-1] + (3,))], -1)


@dataclass(frozen=True)
class Update:
    """One measurement update for a batch of runs (NIS: normalised innovation squared)."""

    P: np.ndarray  # (n_runs, 6, 6) updated covariance
    dx: np.ndarray  # (n_runs, 6) state correction
    innovation_cov: np.ndarray  # (n_runs, 2, 2)
    nis: np.ndarray  # (n_runs,)


def update(
    P: np.ndarray,
    H: np.ndarray,
    R: np.ndarray,
    residual: np.ndarray,
    joseph: bool = True,
    n_update: int | None = None,
    arithmetic: FilterArithmetic | None = None,
) -> Update:
    """Gain and covariance update; ``joseph=False`` is the report's simple (I - K H) P-.
    ``n_update`` < the state size: the states after the first ``n_update`` are considered
    (Schmidt-Kalman): their gain rows are zero, so P_cc stays and P_xc follows the gain;
    that gain is not the optimal one, so the update is then always the Joseph form."""
    PHt = P @ np.swapaxes(H, -1, -2)
    S = H @ PHt + R
    S = 0.5 * (S + np.swapaxes(S, -1, -2))
    lost = None
    if arithmetic is not None:  # a word too short can round S to a singular matrix: that
        S = arithmetic.innovation(S)  # run's filter is lost (NaN covariance), the batch goes on
        lost = ~positive_definite(S)
        S = np.where(lost[:, None, None], np.eye(S.shape[-1]), S)
    K = np.swapaxes(np.linalg.solve(S, np.swapaxes(PHt, -1, -2)), -1, -2)
    if arithmetic is not None:
        K = arithmetic.gain(K)
    if n_update is not None and n_update < P.shape[-1]:
        K = K.copy()
        K[..., n_update:, :] = 0.0
        joseph = True
    dx = np.einsum("rij,rj->ri", K, residual)
    if arithmetic is not None:
        dx = arithmetic.correction(dx)
    IKH = np.eye(P.shape[-1]) - K @ H
    if joseph:
        P_new = IKH @ P @ np.swapaxes(IKH, -1, -2) + K @ R @ np.swapaxes(K, -1, -2)
    else:
        P_new = IKH @ P
    P_new = 0.5 * (P_new + np.swapaxes(P_new, -1, -2))
    if arithmetic is not None:
        P_new = np.where(lost[:, None, None], np.nan, arithmetic.covariance(P_new))
    nis = np.einsum("ri,ri->r", residual, np.linalg.solve(S, residual[..., None])[..., 0])
    return Update(P_new, dx, S, nis)


def correct(
    p: np.ndarray,
    bias_rad_per_s: np.ndarray,
    dx: np.ndarray,
    arithmetic: FilterArithmetic | None = None,
):
    """Multiplicative attitude correction and additive bias correction."""
    p_new = esp_normalize(esp_multiply(esp_from_rotation_vector(dx[:, :3]), p))
    b_new = bias_rad_per_s + dx[:, 3:]
    if arithmetic is None:
        return p_new, b_new
    return arithmetic.attitude(p_new), arithmetic.correction(
        np.concatenate([np.zeros_like(b_new), b_new], -1)
    )[:, 3:]


def positive_definite(P: np.ndarray) -> np.ndarray:
    """True where every eigenvalue of the symmetric P is positive and finite."""
    finite = np.all(np.isfinite(P), axis=(-2, -1))
    eig = np.linalg.eigvalsh(np.where(finite[:, None, None], P, np.eye(P.shape[-1])))
    return finite & (eig.min(axis=-1) > 0)


def nees(error: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Normalised estimation error squared e^T P^-1 e over the trailing dimension; NaN where
    P is not positive definite (a covariance lost to a short word)."""
    ok = positive_definite(P)
    if ok.all():
        return np.einsum("ri,ri->r", error, np.linalg.solve(P, error[..., None])[..., 0])
    safe = np.where(ok[:, None, None], P, np.eye(P.shape[-1]))
    out = np.einsum("ri,ri->r", error, np.linalg.solve(safe, error[..., None])[..., 0])
    return np.where(ok, out, np.nan)
