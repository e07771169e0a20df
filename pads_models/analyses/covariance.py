"""Linear covariance ("consider", general-model) error analysis of the PADS filter (report
Sec. 3.2 and 5.3; the method of Markley, Seidewitz and Nicholson, "A general model for attitude
determination error analysis", NASA CP-3011, 1988, and Markley and Carpenter, "Generalized
linear covariance analysis", J. Astronaut. Sci. 57, 2009; report-reading.md Sec. 11).

Along the nominal trajectory and the star schedule of the closed-loop simulation
(``analyses.simulation``, which stays the truth), the covariance of the augmented error state

    y = [e (6): the filter's own error state, dtheta (A_true = (I - [dtheta x]) A^, PADS axes)
                and db = G beta - b^ (kalman.py);
         c: every error the flight filter does not estimate]

is propagated with the flight filter's own gains:

    P_y- = A P_y+ A^T + Q_true,  A = [[Phi, Psi], [0, Phi_c]]
    P_y+ = U P_y- U^T + K R_true K^T,  U = [[I - K H, -K H_c], [0, I]]
    K = Pf- H^T (H Pf- H^T + R_f)^-1, with the filter's Pf, Q_f, R_f, P0 (Joseph or simple form
    as the filter is configured).

Phi is the filter's transition from ``gyro_reference.propagate_interval`` along the nominal path,
H its measurement matrix.  Psi (gyro scale factor, input-axis misalignment, drift ramp), H_c
(SSU bias, perpendicularity, runout, Inductosyn harmonics, tracker misalignment) and the
measurement-noise maps are central differences of the simulation's own functions
(``gyro.PulseCounter`` + ``propagate_interval``; ``star_tracker.observe`` +
``tracker_reference``), every perturbation a row of one batch, stepped by the source's own
magnitude.  The white gyro sources use the per-step terms of the filter's Phi_tb
(M_k = -A_n A_{k+1}^T (I - dT/2 [w_k x]) G, whose sum is Phi_tb G exactly).

What ``draw_dispersions`` draws becomes second moments: a random-sign constant x has variance
x^2; a periodic error a sin(k theta + phi) with uniform phase is a cos(phi) sin(k theta) +
a sin(phi) cos(k theta), two constants of variance a^2/2; an input-axis misalignment m in a
uniform direction, two components of m^2/2; the truth initial attitude and bias errors (not the
filter's P0) start the e block.  Sources are independent, so the recursion is linear in their
second moments: each source is run alone (a batch axis of sources, the gains from the full
filter, which does not depend on the truth) and the shares add up exactly to the total; so
do their shares of the expected NEES, trace(Pf_att^-1 P_true_att).  The bias error reported is
the simulation's (``steps.effective_bias``: drift, ramp, walk, scale factor and misalignment at the
interval's mean body rate, minus the estimate), linearised the same way.

Approximated (first order unless stated):

* One nominal trajectory: the Monte Carlo runs linearise about their own estimates (the
  0.1 deg initial error makes the first update or two nonlinear by a few per cent), and may
  select a different star when their estimate is far off; the star schedule here is the
  simulation's Level-2 rule (``steps.select_star``) with the true attitude.
* The vehicle limit-cycle phase is random per run: the analysis averages the covariance over
  ``limit_cycle_phases`` (4) stratified phase triples (the second moment of a mixture is the
  mean of the second moments), each with its own Phi, gyro Psi, gimbal angles and gains.
* Pulse quantization: the gyro carries its remainder r in [0, q), so the pulse angle lags the
  sensed angle by r(t) and the error does not accumulate: per interval e gains
  M_0 r_start - M_{n-1} r_end, with r a white state refreshed at each update, variance q^2/12
  (its mean q/2, at most 0.09 arcsec RSS, and the middle terms (M_k - M_k-1) r_k, below
  1e-5 arcsec, are dropped).
* Encoder quantization: white, lsb^2/12 on each read angle, mapped like the readout noise.
* Servo tracking error: its first-order effect cancels (the SSU offset and the readout see it
  with opposite signs); products with the harmonic slopes are second order.
* Rate random walk: a walk state per gyro (Q from the per-step maps, with the T^2/2 and T^3/3
  terms); bias ramp, scale factor, misalignment: constants (misalignment's cos m - 1 dropped).
* signs = "positive": each source keeps its within-source correlation (x x^T) but sources are
  treated as independent (as if each had one random overall sign); cross terms between
  sources are dropped.  The truth tracker misalignment (one value for every run) enters as its
  second moment a a^T.
* Not modelled: the SSU linear-range check (always tracked), the NIS divergence test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pads_models import sources
from pads_models.analyses import filter_states as fs
from pads_models.analyses import simulation as sim
from pads_models.analyses import steps
from pads_models.flight import gyro_reference, kalman, tracker_reference
from pads_models.ground.rotations import dcm_from_esp
from pads_models.hardware import gyro as gyro_model
from pads_models.hardware import star_sensor, vehicle
from pads_models.jit import njit

LINEARISATION_PULSE_WEIGHT_RAD = 1e-15  # the pulse counter's quantum in the linearisation


# the error sources analysed: the registry (pads_models.sources), in its order
SOURCES = sources.SOURCES
SOURCE_NAMES = sources.NAMES


@dataclass(frozen=True)
class CovarianceAnalysis:
    """Per update (first axis n_updates): true and filter covariances, and each source's
    share.  Angles in rad, rates in rad/s; attitude blocks are PADS axes."""

    times_s: np.ndarray  # (n_updates,) update times
    true_cov_pre_rad2: np.ndarray  # (n_updates, 3, 3) before the update
    true_cov_post_rad2: np.ndarray  # (n_updates, 3, 3) after it
    true_bias_cov_post_rad2_per_s2: np.ndarray  # (n_updates, 3, 3) effective bias error
    filter_cov_pre: np.ndarray  # (n_updates, 6 + m, 6 + m) the filter's P-
    filter_cov_post: np.ndarray  # (n_updates, 6 + m, 6 + m), m extra states
    sources: tuple[sources.ErrorSource, ...]
    contributions_post_rad2: np.ndarray  # (n_sources, n_updates, 3) per-axis variance
    contributions_pre_rad2: np.ndarray  # (n_sources, n_updates, 3)
    expected_nees: np.ndarray  # (n_updates,) trace(Pf_att^-1 P_true_att)
    expected_nees_contributions: np.ndarray  # (n_sources, n_updates): each source's share
    star: np.ndarray  # (n_updates,) catalogue index (-1: none)
    failed_at_s: float | None = None
    failure: str | None = None
    limit_cycle_phases: int = 1
    filter_states: tuple = ()  # the filter's extra columns (source, field, index), from 6
    expected_nis: np.ndarray | None = None  # (n_updates,) trace(S_f^-1 S_true), NaN: no star

    def filter_state_sigma(self, name: str) -> np.ndarray:
        """(n_updates, k) the filter's own sigma of an extra state's columns after each update
        (a name of filter_states.ESTIMATES or a considered source)."""
        source = fs.ESTIMATES.get(name, name)
        idx = [6 + i for i, e in enumerate(self.filter_states) if e[0] == source]
        return np.sqrt(np.diagonal(self.filter_cov_post, 0, -2, -1)[:, idx])

    @property
    def true_rss_rad(self) -> np.ndarray:
        """RMS three-axis error just after each update, sqrt(trace P_true)."""
        return np.sqrt(np.trace(self.true_cov_post_rad2, axis1=-2, axis2=-1))

    @property
    def true_pre_rss_rad(self) -> np.ndarray:
        return np.sqrt(np.trace(self.true_cov_pre_rad2, axis1=-2, axis2=-1))

    @property
    def filter_rss_rad(self) -> np.ndarray:
        """sqrt(trace) of the filter's attitude covariance after each update."""
        return np.sqrt(np.trace(self.filter_cov_post[:, :3, :3], axis1=-2, axis2=-1))

    @property
    def true_bias_rss_rad_per_s(self) -> np.ndarray:
        return np.sqrt(np.trace(self.true_bias_cov_post_rad2_per_s2, axis1=-2, axis2=-1))

    @property
    def contribution_rss_rad(self) -> np.ndarray:
        """(n_sources, n_updates) each source's three-axis RMS after each update; the squares
        add up to true_rss_rad squared."""
        return np.sqrt(self.contributions_post_rad2.sum(axis=-1))

    def steady_state(self, window_s: float) -> dict:
        """Steady-state RMS (over the updates of the final ``window_s``): true, filter and
        each source's (whose squares add up to the true one's), rad."""
        return {
            "true_rss_rad": steady_state_rss_rad(self.true_rss_rad, self.times_s, window_s),
            "filter_rss_rad": steady_state_rss_rad(self.filter_rss_rad, self.times_s, window_s),
            "contributions_rss_rad": {
                s.name: steady_state_rss_rad(c, self.times_s, window_s)
                for s, c in zip(self.sources, self.contribution_rss_rad, strict=True)
            },
        }


def steady_state_rss_rad(values_rss_rad: np.ndarray, times_s: np.ndarray, window_s: float) -> float:
    """Root mean square of ``values`` over the updates with t >= t_last - window_s (the
    simulation's steady-state window, ``performance.run_metrics``); NaN values (after a
    failure) are left out."""
    values = np.asarray(values_rss_rad, dtype=float)
    times = np.asarray(times_s, dtype=float)
    window = (times >= times[-1] - window_s) & np.isfinite(values)
    return float(np.sqrt(np.mean(values[window] ** 2))) if window.any() else math.nan


class FarrenkopfSteadyState(NamedTuple):
    """Single-axis steady-state sigmas, before and after the update."""

    attitude_pre_rad: float
    attitude_post_rad: float
    bias_pre_rad_per_s: float
    bias_post_rad_per_s: float


def farrenkopf_steady_state(
    arw_rad_per_sqrt_s: float,
    rrw_rad_per_s_per_sqrt_s: float,
    sensor_sigma_rad: float,
    interval_s: float,
) -> FarrenkopfSteadyState:
    """Steady-state sigmas of the single-axis gyro + angle-sensor Kalman filter (Farrenkopf,
    J. Spacecraft and Rockets 15(5), 1978; Markley and Crassidis, Fundamentals of Spacecraft
    Attitude Determination and Control, 2014, Sec. 6.4; Crassidis and Junkins, Optimal
    Estimation of Dynamic Systems).  With S_v = sigma_v T^1/2 / sigma_n and
    S_u = sigma_u T^3/2 / sigma_n, the steady state of the discrete Riccati equation for
    Phi = [[1, T], [0, 1]], Q = [[sv^2 T + su^2 T^3/3, su^2 T^2/2], [., su^2 T]], H = [1, 0]:

        gamma = (S_u + sqrt(16 + 4 S_v^2 + S_u^2 / 3)) / 4,  xi = gamma + sqrt(gamma^2 - 1)
        P_att+ = sigma_n^2 (1 - 1/xi^2),   P_att- = sigma_n^2 (xi^2 - 1)
        P_bias+ = (sigma_n / T)^2 (S_u (xi - 1/xi) - S_u^2 / 2),  P_bias- = P_bias+ + sigma_u^2 T

    (xi^2 = P_att- / sigma_n^2 + 1; the quartic of the steady state is a quadratic in
    xi + 1/xi = 2 gamma)."""
    for name, value in (
        ("arw_rad_per_sqrt_s", arw_rad_per_sqrt_s),
        ("rrw_rad_per_s_per_sqrt_s", rrw_rad_per_s_per_sqrt_s),
    ):
        if not value >= 0:
            raise ValueError(f"{name}: expected a non-negative number, got {value!r}")
    if not (sensor_sigma_rad > 0 and interval_s > 0):
        raise ValueError("sensor_sigma_rad and interval_s must be positive")
    sn, T = sensor_sigma_rad, interval_s
    su = rrw_rad_per_s_per_sqrt_s * T**1.5 / sn
    sv = arw_rad_per_sqrt_s * T**0.5 / sn
    gamma = 0.25 * (su + math.sqrt(16.0 + 4.0 * sv**2 + su**2 / 3.0))
    xi = gamma + math.sqrt(gamma**2 - 1.0)
    att_post = sn**2 * (1.0 - 1.0 / xi**2)
    att_pre = sn**2 * (xi**2 - 1.0)
    bias_post = (sn / T) ** 2 * max(su * (xi - 1.0 / xi) - su**2 / 2.0, 0.0)
    bias_pre = bias_post + rrw_rad_per_s_per_sqrt_s**2 * T
    return FarrenkopfSteadyState(
        math.sqrt(att_pre), math.sqrt(att_post), math.sqrt(bias_pre), math.sqrt(bias_post)
    )


# --------------------------------------------------------------------------- Monte Carlo


MC_SIGMAS = 3.5  # sampling standard errors allowed per update
MC_LINEARISATION_ALLOWANCE = 0.05


@dataclass(frozen=True)
class MonteCarloCheck:
    """An analysis against a Monte Carlo of the same study (``simulate_batch`` updates).
    Per update (n_updates,): the runs' RMS three-axis error after and before the update,
    the relative standard error of each (sd(|e|^2) / (2 sqrt(N) mean |e|^2)) and its
    relative deviation from the analysis' sqrt(trace); the mean NEES over the runs and
    the updates after ``convergence_updates``, its standard error (from the per-run means)
    and the analysis' expected NEES over the same updates."""

    runs: int
    rms_post_rad: np.ndarray
    rel_se_post: np.ndarray
    deviation_post: np.ndarray
    rms_pre_rad: np.ndarray
    rel_se_pre: np.ndarray
    deviation_pre: np.ndarray
    nees_mean: float
    nees_se: float
    expected_nees: float
    skip: int
    sigmas: float
    allowance: float

    @property
    def passed(self) -> bool:
        """Every update after ``skip``, before and after, within ``sigmas`` standard errors
        plus the linearisation allowance; the NEES likewise."""
        late = slice(self.skip, None)
        ok = all(
            np.all(np.abs(d[late]) <= self.sigmas * se[late] + self.allowance)
            for d, se in (
                (self.deviation_post, self.rel_se_post),
                (self.deviation_pre, self.rel_se_pre),
            )
        )
        return bool(
            ok
            and abs(self.nees_mean - self.expected_nees)
            <= self.sigmas * self.nees_se + self.allowance * self.expected_nees
        )


def check_monte_carlo(
    analysis: CovarianceAnalysis,
    updates: dict,
    *,
    skip: int = 3,
    convergence_updates: int = 6,
    sigmas: float = MC_SIGMAS,
    allowance: float = MC_LINEARISATION_ALLOWANCE,
) -> MonteCarloCheck:
    """Compare ``analysis`` with the ``updates`` of a Monte Carlo batch of the same study
    (arrays (n_runs, n_updates, ...); runs that failed, NaN, are left out)."""
    ok = np.all(np.isfinite(updates["error_post_rad"]), axis=(1, 2))
    n = int(ok.sum())
    stats = []
    for key, rss in (
        ("error_post_rad", analysis.true_rss_rad),
        ("error_pre_rad", analysis.true_pre_rss_rad),
    ):
        e2 = np.sum(updates[key][ok] ** 2, axis=-1)
        rms = np.sqrt(e2.mean(axis=0))
        stats += [rms, e2.std(axis=0) / (2 * np.sqrt(n) * e2.mean(axis=0)), rms / rss - 1]
    late = slice(convergence_updates, None)
    per_run = np.nanmean(updates["nees"][ok][:, late], axis=1)
    return MonteCarloCheck(
        n,
        *stats,
        float(per_run.mean()),
        float(per_run.std() / np.sqrt(n)),
        float(np.mean(analysis.expected_nees[late])),
        skip,
        sigmas,
        allowance,
    )


# --------------------------------------------------------------------------- the state


@dataclass
class _Layout:
    """Where each block of the augmented state y sits, and what starts it."""

    gyro: list  # (source, column kind, gyro index, component) of the gyro constants
    tracker: list  # (source, field, index) of the tracker constants
    n_gyros: int
    walk: bool
    markov: int = 0  # the strapdown tracker's low-frequency error states (0 or 3)
    markov_decay: float = 0.0  # their exp(-T / tau) per update interval

    @property
    def g0(self):
        return 6

    @property
    def t0(self):
        return 6 + len(self.gyro)

    @property
    def w0(self):
        return self.t0 + len(self.tracker)

    @property
    def q0(self):
        return self.w0 + (self.n_gyros if self.walk else 0)

    @property
    def m0(self):
        return self.q0 + self.n_gyros

    @property
    def n(self):
        return self.m0 + self.markov


def _layout(config: sim.SimulationConfig):
    """The constants with a non-zero magnitude (columns of c; ``ErrorSource.columns``), the
    central-difference step of each (the source's own magnitude) and each source's second
    moment block; a constant that is off in the truth but a state of the filter keeps the
    filter's columns and steps (zero moment).  The gyro's calibration columns (those a filter
    can estimate) come before its ramp."""
    states = fs.filter_states(config)
    cols = {"gyro": ([], []), "tracker": ([], [])}
    moments = []
    gyro_constants = sorted(sources.of("constant", "gyro"), key=lambda s: s.state is None)
    for source in gyro_constants + list(sources.of("constant", "tracker")):
        entries, steps, moment = source.columns(config, config.signs)
        if entries:
            moments.append((source.name, moment))
        elif source.name in states.sources:
            i = states.sources.index(source.name)
            entries = [e for e in states.entries if e[0] == source.name]
            steps = list(states.steps[i : i + len(entries)])
        cols[source.assembly][0].extend(entries)
        cols[source.assembly][1].extend(steps)
    (gyro, g_steps), (tracker, t_steps) = cols["gyro"], cols["tracker"]
    low_frequency = sources.by_name(sources.strapdown.LOW_FREQUENCY)
    layout = _Layout(
        gyro,
        tracker,
        len(config.gyro.axes),
        config.gyro.rrw_rad_per_s_per_sqrt_s > 0,
        3 if low_frequency.on(config) or low_frequency.name in states.consider else 0,
        sources.strapdown.markov_decay(config) if config.tracker.is_strapdown else 0.0,
    )
    return layout, np.array(g_steps), np.array(t_steps), moments


# --------------------------------------------------------------------------- linearisation


@dataclass
class _GyroRows:
    """Rows of gyro errors a central difference perturbs: scale factor, ramp, and the
    misalignment's angle and direction (n_rows, n_gyros)."""

    sf: np.ndarray
    ramp: np.ndarray
    angle: np.ndarray
    direction: np.ndarray


def _gyro_rows(layout: _Layout, steps: np.ndarray, axes: np.ndarray):
    """Gyro error rows: the nominal (no error) first, then + and - each constant's step (the
    source's ``perturb``).  Returns scale factor, true axes and ramp arrays
    (n_rows, n_gyros[, 3])."""
    n_g, m = layout.n_gyros, len(layout.gyro)
    rows = _GyroRows(*(np.zeros((1 + 2 * m, n_g)) for _ in range(4)))
    for j, (entry, h) in enumerate(zip(layout.gyro, steps, strict=True)):
        perturb = sources.by_name(entry[0]).perturb
        for sign, row in ((1.0, 1 + 2 * j), (-1.0, 2 + 2 * j)):
            perturb(rows, row, entry, h, sign)
    true_axes = gyro_model.misaligned_axes(axes, rows.angle, rows.direction)
    return rows.sf, true_axes, rows.ramp


def _phases(config: sim.SimulationConfig, n: int) -> np.ndarray:
    """Stratified limit-cycle phases (fractions of the period) for n nominal trajectories:
    axis i of trajectory j at (j + (i + 1)/4) / n."""
    if config.limit_cycle_rate_rad_per_s == 0 or config.limit_cycle_amplitude_rad == 0:
        n = 1
    j = np.arange(n)[:, None]
    return ((j + (np.arange(3)[None, :] + 1) / 4.0) / n) % 1.0


@njit(
    signature=(
        "f8[:,:,:], f8[:,:,:], f8[:,:], f8, out f8[:,:,:], out f8[:,:,:], out f8[:,:,:], "
        "out f8[:,:,:], out f8[:,:,:]"
    )
)
def _step_sums_kernel(p, omega, G, dt, SBB, STT, ST, B0, BL):
    """For each trajectory, with B_k = A(p_{k+1})^T (I - dT/2 [w_k x]) G (so that the
    per-step map of the filter's Phi_tb is M_k = -A_n B_k): sum_k B_k B_k^T, and with the
    tails T_j = dT sum_{k > j} B_k, sum_j T_j T_j^T and sum_j T_j; also B_0 and B_{n-1}."""
    n_traj, n = omega.shape[0], omega.shape[1]
    n_g = G.shape[1]
    h = 0.5 * dt
    A = np.empty((3, 3))
    W = np.empty((3, 3))
    B = np.empty((3, n_g))
    T = np.empty((3, n_g))
    for m in range(n_traj):
        SBB[m] = 0.0
        STT[m] = 0.0
        ST[m] = 0.0
        T[:] = 0.0
        for k in range(n - 1, -1, -1):
            x, y, z, w = p[m, k + 1, 0], p[m, k + 1, 1], p[m, k + 1, 2], p[m, k + 1, 3]
            A[0, 0], A[0, 1], A[0, 2] = (
                x * x - y * y - z * z + w * w,
                2 * (x * y + z * w),
                2 * (x * z - y * w),
            )
            A[1, 0], A[1, 1], A[1, 2] = (
                2 * (x * y - z * w),
                -x * x + y * y - z * z + w * w,
                2 * (y * z + x * w),
            )
            A[2, 0], A[2, 1], A[2, 2] = (
                2 * (x * z + y * w),
                2 * (y * z - x * w),
                -x * x - y * y + z * z + w * w,
            )
            w1, w2, w3 = h * omega[m, k, 0], h * omega[m, k, 1], h * omega[m, k, 2]
            # W = A^T (I - h [w x])
            for i in range(3):
                a0, a1, a2 = A[0, i], A[1, i], A[2, i]
                W[i, 0] = a0 - a1 * w3 + a2 * w2
                W[i, 1] = a1 + a0 * w3 - a2 * w1
                W[i, 2] = a2 - a0 * w2 + a1 * w1
            for i in range(3):
                for g in range(n_g):
                    B[i, g] = W[i, 0] * G[0, g] + W[i, 1] * G[1, g] + W[i, 2] * G[2, g]
            for i in range(3):
                for j in range(3):
                    sbb = 0.0
                    stt = 0.0
                    for g in range(n_g):
                        sbb += B[i, g] * B[j, g]
                        stt += T[i, g] * T[j, g]
                    SBB[m, i, j] += sbb
                    STT[m, i, j] += stt
            for i in range(3):
                for g in range(n_g):
                    ST[m, i, g] += T[i, g]
                    T[i, g] += dt * B[i, g]
            if k == n - 1:
                BL[m] = B
        B0[m] = B


@dataclass(frozen=True)
class _StepSums:
    """The white gyro sources' maps over one interval (M trajectories)."""

    M_first: np.ndarray  # (M, 3, n_g) M_0
    M_last: np.ndarray  # (M, 3, n_g) M_{n-1}
    gram: np.ndarray  # (M, 3, 3) sum_k M_k M_k^T
    tail_gram: np.ndarray  # (M, 3, 3) sum_j L_j L_j^T, L_j = dT sum_{k > j} M_k
    tail_sum: np.ndarray  # (M, 3, n_g) sum_j L_j


def _step_sums(interval: gyro_reference.Interval, G: np.ndarray, dt: float) -> _StepSums:
    """The per-step maps M_k = -A_n A_{k+1}^T (I - dT/2 [w_k x]) G of a sensed-angle
    perturbation of each gyro at step k to the end-of-interval attitude error (the per-step
    terms of the filter's Phi_tb, whose sum is Phi_tb G / dT), summed as the white sources
    need them."""
    p = np.ascontiguousarray(interval.p)
    omega = np.ascontiguousarray(interval.omega_rad_per_s)
    n_traj, n_g = p.shape[0], G.shape[1]
    SBB, STT = np.empty((n_traj, 3, 3)), np.empty((n_traj, 3, 3))
    ST, B0, BL = (np.empty((n_traj, 3, n_g)) for _ in range(3))
    _step_sums_kernel(p, omega, np.ascontiguousarray(G, dtype=float), dt, SBB, STT, ST, B0, BL)
    An = dcm_from_esp(p[:, -1])
    AnT = np.swapaxes(An, -1, -2)
    return _StepSums(-An @ B0, -An @ BL, An @ SBB @ AnT, An @ STT @ AnT, -An @ ST)


# --------------------------------------------------------------------------- the passes

STEP_ROWS_PER_CHUNK = 400_000  # gyro linearisation: Level-1 steps x rows per kernel call


@dataclass(frozen=True)
class _GyroPass:
    """Every interval's gyro linearisation, arrays (M, n_updates, ...)."""

    phi_tt: np.ndarray  # (..., 3, 3) the filter's transition along the nominal path
    phi_tb: np.ndarray
    psi: np.ndarray  # (..., 3, m_g) attitude error per gyro constant
    p_select: np.ndarray  # (..., 4) attitude at the Level-2 selection step
    sums: _StepSums  # fields (..., 3, .)


def _gyro_pass(
    config: sim.SimulationConfig, p_true, dtheta, layout: _Layout, g_steps, axes, G
) -> _GyroPass:
    """Each interval from the true attitude at its start, through the simulation's gyros
    (PulseCounter, a negligible pulse weight) and Level 1 (propagate_interval): the nominal
    (error-free) row gives the filter's Phi and the path, the +/- rows of each gyro
    constant its Psi by central differences.  Intervals are independent, so they go in
    batches; a ramp over interval u is the same ramp over the interval's own time plus the
    bias ramp x t_u."""
    n_per, dt, n_upd = config.steps_per_update, config.level1_s, config.n_updates
    M, n_g = p_true.shape[0], len(axes)
    sf, true_axes, ramp = _gyro_rows(layout, g_steps, axes)
    n_gr = len(sf)
    j_sel = steps.selection_time(config).step
    per_chunk = max(1, STEP_ROWS_PER_CHUNK // (n_per * M * n_gr))
    dth_all = dtheta.reshape(M, n_upd, n_per, 3)
    tau = np.arange(n_per) * dt
    parts = []
    for u0 in range(0, n_upd, per_chunk):
        us = np.arange(u0, min(n_upd, u0 + per_chunk))
        nu = len(us)
        shape = (nu, M, n_gr)
        t0 = us * n_per * dt
        errors = gyro_model.GyroErrors(
            bias_rad_per_s=(
                t0[:, None, None, None] * ramp[None, None] * np.ones((1, M, 1, 1))
            ).reshape(-1, n_g),
            ramp_rad_per_s2=np.broadcast_to(ramp, shape + (n_g,)).reshape(-1, n_g),
            scale_factor=np.broadcast_to(sf, shape + (n_g,)).reshape(-1, n_g),
            true_axes=np.broadcast_to(true_axes, shape + (n_g, 3)).reshape(-1, n_g, 3),
            arw_rad_per_sqrt_s=0.0,
        )
        dth = np.broadcast_to(
            dth_all[:, us].transpose(1, 0, 2, 3)[:, :, None], shape + (n_per, 3)
        ).reshape(-1, n_per, 3)
        counter = gyro_model.PulseCounter(errors, LINEARISATION_PULSE_WEIGHT_RAD)
        pulses = counter.pulses(dth, tau, dt, np.zeros(dth.shape[:2] + (n_g,)))
        p0 = np.broadcast_to(
            p_true[:, us * n_per].transpose(1, 0, 2)[:, :, None], shape + (4,)
        ).reshape(-1, 4)
        interval = gyro_reference.propagate_interval(
            p0, np.zeros((len(p0), 3)), pulses, G, LINEARISATION_PULSE_WEIGHT_RAD, dt
        )
        p_end = np.broadcast_to(
            p_true[:, (us + 1) * n_per].transpose(1, 0, 2)[:, :, None], shape + (4,)
        ).reshape(-1, 4)
        e_end = steps.rotation_error(p_end, interval.p[:, -1]).reshape(shape + (3,))
        psi = ((e_end[..., 1::2, :] - e_end[..., 2::2, :]) / (2 * g_steps[:, None])).swapaxes(
            -1, -2
        )  # (nu, M, 3, m_g)
        nominal = gyro_reference.Interval(
            interval.p[::n_gr],
            interval.omega_rad_per_s[::n_gr],
            interval.phi_tt[::n_gr],
            interval.phi_tb[::n_gr],
        )
        sums = _step_sums(nominal, G, dt)
        parts.append(
            (
                nominal.phi_tt,
                nominal.phi_tb,
                psi.reshape(nu * M, 3, psi.shape[-1]),
                nominal.p[:, j_sel],
                sums,
            )
        )

    def cat(arrays):  # (u, m) rows -> (M, n_updates, ...)
        a = np.concatenate(arrays)
        return a.reshape((n_upd, M) + a.shape[1:]).swapaxes(0, 1)

    return _GyroPass(
        cat([x[0] for x in parts]),
        cat([x[1] for x in parts]),
        cat([x[2] for x in parts]),
        cat([x[3] for x in parts]),
        _StepSums(
            *(cat([getattr(x[4], f) for x in parts]) for f in _StepSums.__dataclass_fields__)
        ),
    )


def _schedule(config: sim.SimulationConfig, env: sim.Environment, p_select, p_end, C):
    """The simulation's Level-2 selection (steps.select_star) along the nominal
    attitudes, update by update: the star (M, n_updates) and its aberrated direction
    (M, n_updates, 3)."""
    t, lead_s = config.tracker, steps.selection_time(config).lead_s
    M, n_upd = p_end.shape[:2]
    stars = np.full((M, n_upd), -1)
    a = np.zeros((M, n_upd, 3))
    prev_star, prev_eps = np.full(M, -1), np.zeros((M, 2))
    for u in range(n_upd):
        star = steps.select_star(p_select[:, u], env, u, C, t, prev_star, prev_eps, lead_s)
        a[:, u] = steps.aberrate(env.star_eci[np.maximum(star, 0)], env.velocity_m_per_s[u])
        u_true = np.einsum("ij,mjk,mk->mi", C, dcm_from_esp(p_end[:, u]), a[:, u])
        eps_o, eps_i = tracker_reference.gimbal_angles(u_true)
        measured = star >= 0
        stars[:, u] = star
        prev_star = np.where(measured, star, prev_star)
        prev_eps = np.where(measured[:, None], np.stack([eps_o, eps_i], -1), prev_eps)
    return stars, a


def _measurement_pass(p_end, a, C, layout: _Layout, t_steps, noise_steps):
    """The measurement's sensitivities at every update, by central differences of the
    simulation's measurement chain (filter_states.observed) about the nominal: H_c
    (..., 2, m_t) of the tracker constants and L (..., 2, 6) of the six noises per unit sigma
    (tracking outer, inner; sensor x1', n; readout outer, inner); also the filter's H
    (..., 2, 6) and the predicted direction u^ (..., 3)."""
    M, n_upd = p_end.shape[:2]
    errors, mis, normals = fs.tracker_rows(layout.tracker, t_steps, noise_steps)
    n_tr = len(mis)
    n = M * n_upd
    y = fs.observed(
        np.repeat(p_end.reshape(n, 4), n_tr, axis=0),
        np.repeat(a.reshape(n, 3), n_tr, axis=0),
        C,
        np.tile(mis, (n, 1)),
        fs.tile_errors(errors, n),
        np.tile(normals, (n, 1)),
    ).reshape(M, n_upd, n_tr, 2)
    d = (y[:, :, 0::2] - y[:, :, 1::2]).swapaxes(-1, -2)  # (M, n_upd, 2, m_t + 6)
    m_t = len(layout.tracker)
    Hc = d[..., :m_t] / (2 * t_steps) if m_t else np.zeros((M, n_upd, 2, 0))
    L = d[..., m_t:] / (2 * noise_steps)
    u_hat = np.einsum("ij,mujk,muk->mui", C, dcm_from_esp(p_end), a)
    return Hc, L, kalman.measurement_matrix(u_hat.reshape(n, 3), C).reshape(M, n_upd, 2, 6), u_hat


# --------------------------------------------------------------------------- the analysis


@dataclass(frozen=True)
class Linearisation:
    """The nominal trajectories (limit-cycle phases) and everything linearised about them,
    arrays (M, n_updates, ...): the state layout, the gyro pass (the filter's Phi and the
    gyro Psi), the star schedule, the filter's H, the tracker constants' H_c, the noises'
    maps L (per unit sigma), the predicted directions u^, the effective bias maps Tb, the
    nominal geometry matrix G and each catalogue star's photon NEA (or None)."""

    layout: _Layout
    gyro: _GyroPass
    stars: np.ndarray  # (M, n_updates) catalogue index, -1: none
    H: np.ndarray  # (..., 2, 6)
    Hc: np.ndarray  # (..., 2, m_t)
    L: np.ndarray  # (..., 2, 6)
    u_hat: np.ndarray  # (..., 3)
    Tb: np.ndarray  # (..., 3, ny)
    G: np.ndarray
    nea_rad: np.ndarray | None
    R_nea: np.ndarray | None = None  # strapdown: (M, n_updates, 3, 3) solution covariance

    @property
    def phases(self) -> int:
        return self.stars.shape[0]


def linearise(config: sim.SimulationConfig, env: sim.Environment, phases: int) -> Linearisation:
    """Propagate the nominal trajectories of ``phases`` stratified limit-cycle phases and
    linearise the simulation about them: the gyro pass, the Level-2 schedule along them and
    the measurement pass at each update."""
    g, t = config.gyro, config.tracker
    n_per, n_upd = config.steps_per_update, config.n_updates
    axes = np.asarray(g.axes, dtype=float)
    G = gyro_reference.geometry_matrix(axes)
    C = np.asarray(t.C_tracker_from_pads, dtype=float)
    layout, g_steps, t_steps, _ = _layout(config)
    p_true, dtheta = vehicle.truth(
        *env.attitude(0, n_upd * n_per),
        config.limit_cycle_rate_rad_per_s,
        config.limit_cycle_amplitude_rad,
        _phases(config, phases),
    )
    gp = _gyro_pass(config, p_true, dtheta, layout, g_steps, axes, G)
    p_end = p_true[:, config.update_steps]  # (M, n_upd, 4)
    Tb = _effective_bias_maps(config, layout, g_steps, axes, G, dtheta)
    if t.is_strapdown:
        return _strapdown_linearisation(config, env, layout, gp, p_end, C, Tb, G)
    stars, a = _schedule(config, env, gp.p_select, p_end, C)
    nea = (
        np.array([star_sensor.nea_rad(m) for m in env.star_magnitude])
        if t.sensor_noise_model == "photon"
        else None
    )
    noise_steps = np.array(
        [t.track_error_rad] * 2
        + [t.sensor_noise_rad if nea is None else float(nea.min())] * 2
        + [t.readout_noise_rad] * 2
    )
    noise_steps = np.where(noise_steps > 0, noise_steps, 1e-6)
    Hc, L, H, u_hat = _measurement_pass(p_end, a, C, layout, t_steps, noise_steps)
    return Linearisation(layout, gp, stars, H, Hc, L, u_hat, Tb, G, nea)


def _strapdown_linearisation(config, env, layout, gp, p_end, C, Tb, G) -> Linearisation:
    """A strapdown tracker's measurement along the nominal trajectories: r = C dtheta +
    e_nea + bias + lf (tracker axes; ``simulation.measure_strapdown``), so H = [C, 0], H_c = I
    for the bias columns, and R the Shuster-Oh covariance of each update's star set at the
    nominal attitude (the simulation's R at its prediction); a frame without a solution is
    no measurement (stars -1; else 0)."""
    from pads_models.hardware import strapdown

    M, n_upd = p_end.shape[:2]
    sd = config.tracker.strapdown
    stars = np.full((M, n_upd), -1)
    R = np.tile(np.eye(3), (M, n_upd, 1, 1))
    for u in range(n_upd):
        frame = env.frame(u)
        if len(frame) < sd.min_stars:
            continue
        stars[:, u] = 0
        a = steps.aberrate(env.star_eci[frame], env.velocity_m_per_s[u])
        b = np.einsum("ij,mjk,sk->msi", C, dcm_from_esp(p_end[:, u]), a)
        w = np.broadcast_to(
            strapdown.star_nea_rad(env.star_magnitude[frame], sd) ** -2.0, b.shape[:-1]
        )
        R[:, u] = strapdown.solution_covariance(b, w)
    H = np.zeros((M, n_upd, 3, 6))
    H[..., :3] = C
    Hc = np.zeros((M, n_upd, 3, len(layout.tracker)))
    for j, entry in enumerate(layout.tracker):
        if entry[0] == sources.strapdown.BIAS:
            Hc[..., entry[2], j] = 1.0
    u_hat = np.zeros((M, n_upd, 3))
    return Linearisation(layout, gp, stars, H, Hc, None, u_hat, Tb, G, None, R)


@dataclass(frozen=True)
class FilterModel:
    """The flight filter as the analysis runs it: its extra states, Q (nf, nf), R per update
    (M, n_updates, 2, 2) and P0 (M, nf, nf) (``steps.tuning``), and where its states sit in
    y (``index``, nf) and in Psi (``gyro_columns``)."""

    states: fs.FilterStates
    Q: np.ndarray
    R: np.ndarray
    P0: np.ndarray
    index: np.ndarray
    gyro_columns: list


def filter_model(config: sim.SimulationConfig, lin: Linearisation) -> FilterModel:
    """The filter's tuning and its extra states: estimated (their columns of y are the error
    c - c^, updated by the gain) and considered (the columns of c, never updated)."""
    xs, layout, M = fs.filter_states(config), lin.layout, lin.phases
    tuning = steps.tuning(config, xs)
    t_cols = [_tracker_column(layout, xs.entries[i]) for i in xs.tracker_index]
    g_cols = [layout.gyro.index(xs.entries[i]) for i in xs.gyro_index]
    index = np.zeros(xs.n, dtype=int)
    index[:6] = np.arange(6)
    index[6 + np.array(xs.tracker_index, dtype=int)] = np.array(t_cols, dtype=int)
    index[6 + np.array(xs.gyro_index, dtype=int)] = layout.g0 + np.array(g_cols, dtype=int)
    R = (
        lin.R_nea
        if lin.R_nea is not None
        else steps.measurement_noise(config.filter, lin.u_hat)  # (M, n_upd, 2, 2)
    )
    return FilterModel(xs, tuning.Q, R, np.tile(tuning.P0, (M, 1, 1)), index, g_cols)


def _tracker_column(layout: _Layout, entry) -> int:
    """The column of y of a filter's tracker column: a constant's, or the strapdown
    low-frequency error's state on its axis."""
    if entry[0] == sources.strapdown.LOW_FREQUENCY:
        return layout.m0 + entry[2]
    return layout.t0 + layout.tracker.index(entry)


@dataclass(frozen=True)
class TrueModel:
    """The truth's sources that are on (``active``, S of them) and, for each and for their
    total (the last), the initial second moment of y (M, S + 1, ny, ny) and the measurement
    noise at each update (M, n_updates, S + 1, 2, 2)."""

    active: list
    P0: np.ndarray
    R: np.ndarray

    @property
    def S(self) -> int:
        return len(self.active)


def true_model(config: sim.SimulationConfig, lin: Linearisation) -> TrueModel:
    """The sources that are on, their initial second moments and their measurement noise
    through the maps L of the measurement pass."""
    layout, M = lin.layout, lin.phases
    _, _, _, moments = _layout(config)
    active, P0 = _initial_moments(config, layout, moments, lin.G)
    S, ny = len(active), layout.n
    P = np.zeros((M, S + 1, ny, ny))
    P[:, :S] = P0
    P[:, S] = P0.sum(axis=0)
    d = lin.H.shape[-2]  # rows of a measurement
    Rs = np.zeros((M, config.n_updates, S + 1, d, d))
    for i, name in enumerate(active):
        source = sources.by_name(name)
        if source.noise_columns is not None:  # through the maps L, per unit sigma
            Lc = lin.L[..., list(source.noise_columns)]
            Rs[:, :, i] = source.noise_variance(config, lin) * (Lc @ np.swapaxes(Lc, -1, -2))
        elif source.noise_variance is not None:  # its own covariance of the measurement
            Rs[:, :, i] = source.noise_variance(config, lin)
    Rs[:, :, S] = Rs[:, :, :S].sum(axis=2)
    return TrueModel(active, P, Rs)


def transition(lin: Linearisation, u: int) -> np.ndarray:
    """A of y over interval u (M, ny, ny)."""
    layout, gp, M, ny = lin.layout, lin.gyro, lin.phases, lin.layout.n
    A = np.zeros((M, ny, ny))
    A[:, :3, :3] = gp.phi_tt[:, u]
    A[:, :3, 3:6] = gp.phi_tb[:, u]
    A[:, 3:6, 3:6] = np.eye(3)
    A[:, :3, layout.g0 : layout.t0] = gp.psi[:, u]
    idx = np.arange(layout.g0, layout.q0)
    A[:, idx, idx] = 1.0  # constants and the walk
    if layout.walk:
        A[:, :3, layout.w0 : layout.q0] = gp.phi_tb[:, u] @ lin.G  # = dT sum_k M_k
    A[:, :3, layout.q0 : layout.m0] = gp.sums.M_first[:, u]  # the remainder released
    m = np.arange(layout.m0, layout.n)
    A[:, m, m] = layout.markov_decay  # the strapdown low-frequency error
    return A


def process_noise(config: sim.SimulationConfig, lin: Linearisation, truth: TrueModel, u: int):
    """Each source's and the total's Q_true over interval u (M, S + 1, ny, ny)
    (``ErrorSource.process_noise``)."""
    M, S, ny = lin.phases, truth.S, lin.layout.n
    Q = np.zeros((M, S + 1, ny, ny))
    for i, name in enumerate(truth.active):
        source = sources.by_name(name)
        if source.process_noise is not None:
            Q[:, i] = source.process_noise(config, lin.gyro.sums, lin.layout, u, M)
    Q[:, S] = Q[:, :S].sum(axis=1)
    return Q


@dataclass(frozen=True)
class Covariances:
    """The truth's y covariance per source and in total (M, S + 1, ny, ny) and the filter's
    own (M, nf, nf), at one point of the recursion."""

    P: np.ndarray
    Pf: np.ndarray


@dataclass(frozen=True)
class Gain:
    """The filter's gain at an update (M, nf, 2; zero where no star is measured), its
    updated covariance, H_y (the residual's sensitivity to all of y, (M, 2, ny)) and the
    expected NIS trace(S_f^-1 S_true) (M,)."""

    K: np.ndarray
    Pf: np.ndarray
    H_y: np.ndarray
    nis: np.ndarray


def propagate(
    config, lin: Linearisation, fm: FilterModel, truth: TrueModel, c: Covariances, u: int
) -> Covariances:
    """Propagation over interval u: the truth's y and the filter's own P."""
    A = transition(lin, u)
    P = A[:, None] @ c.P @ np.swapaxes(A, -1, -2)[:, None] + process_noise(config, lin, truth, u)
    P = 0.5 * (P + np.swapaxes(P, -1, -2))
    psi_f = lin.gyro.psi[:, u][..., fm.gyro_columns] if fm.gyro_columns else None
    Pf = kalman.propagate_covariance(c.Pf, fm.states.transition(A[:, :6, :6], psi_f), fm.Q)
    return Covariances(P, Pf)


def gain(config, lin: Linearisation, fm: FilterModel, truth: TrueModel, c: Covariances, u):
    """The filter's gain at update u (``kalman.update`` of unit residuals gives K's columns)
    and the expected NIS: S_true from the truth's P- and R."""
    xs, layout, M, S = fm.states, lin.layout, lin.phases, truth.S
    d = lin.H.shape[-2]  # rows of a measurement
    H_y = np.zeros((M, d, layout.n))
    H_y[..., :6] = lin.H[:, u]
    H_y[..., layout.t0 : layout.w0] = lin.Hc[:, u]
    H_y[..., layout.m0 : layout.n] = np.eye(d)[:, : layout.markov]  # the low-frequency error
    H_f = H_y[..., fm.index]  # the filter's own columns of y (the gyro's enter no measurement)
    upd = kalman.update(
        np.repeat(c.Pf, d, axis=0),
        np.repeat(H_f, d, axis=0),
        np.repeat(fm.R[:, u], d, axis=0),
        np.tile(np.eye(d), (M, 1)),
        config.filter.joseph,
        xs.n_update,
    )
    S_true = H_y @ c.P[:, S] @ np.swapaxes(H_y, -1, -2) + truth.R[:, u, S]
    nis = np.trace(np.linalg.solve(upd.innovation_cov[::d], S_true), axis1=-2, axis2=-1)
    do = lin.stars[:, u] >= 0
    K = np.where(do[:, None, None], upd.dx.reshape(M, d, xs.n).swapaxes(1, 2), 0.0)
    return Gain(K, np.where(do[:, None, None], upd.P[::d], c.Pf), H_y, nis)


def update(lin: Linearisation, fm: FilterModel, truth: TrueModel, c: Covariances, k: Gain, u):
    """The true error's update with the filter's gain: U = I - E K H_y (E puts the filter's
    rows at their columns of y), P_y+ = U P_y- U^T + K R_true K^T."""
    M, ny, idx = lin.phases, lin.layout.n, fm.index
    U = np.tile(np.eye(ny), (M, 1, 1))
    U[:, idx, :] -= k.K @ k.H_y
    P = U[:, None] @ c.P @ np.swapaxes(U, -1, -2)[:, None]
    P[..., idx[:, None], idx[None, :]] += (
        k.K[:, None] @ truth.R[:, u] @ np.swapaxes(k.K, -1, -2)[:, None]
    )
    P = 0.5 * (P + np.swapaxes(P, -1, -2))
    return Covariances(P, k.Pf)


def analyse(
    config: sim.SimulationConfig, env: sim.Environment, *, limit_cycle_phases: int = 4
) -> CovarianceAnalysis:
    """Linear covariance analysis of the simulation ``config`` in ``env`` (see the module
    docstring): the true error covariance, the filter's own, and each source's share, at
    every update.  A filter covariance that stops being positive definite, or a true one
    that stops being finite and positive semi-definite, ends the analysis there: the rest is
    NaN and ``failed_at_s``/``failure`` say when and why.  The steps: ``linearise``,
    ``filter_model``, ``true_model``, then per update ``propagate``, ``gain``, ``update``."""
    if (
        isinstance(limit_cycle_phases, bool)
        or int(limit_cycle_phases) != limit_cycle_phases
        or limit_cycle_phases < 1
    ):
        raise ValueError("limit_cycle_phases: expected a whole number >= 1")
    n_upd = config.n_updates
    lin = linearise(config, env, limit_cycle_phases)
    fm = filter_model(config, lin)
    truth = true_model(config, lin)
    S, nf = truth.S, fm.states.n
    out = {
        k: np.full(shape, np.nan)
        for k, shape in (
            ("pre", (n_upd, 3, 3)),
            ("post", (n_upd, 3, 3)),
            ("bias", (n_upd, 3, 3)),
            ("f_pre", (n_upd, nf, nf)),
            ("f_post", (n_upd, nf, nf)),
            ("c_pre", (S, n_upd, 3)),
            ("c_post", (S, n_upd, 3)),
            ("nees", (n_upd,)),
            ("c_nees", (S, n_upd)),
            ("nis", (n_upd,)),
        )
    }
    failed_at = failure = None
    c = Covariances(truth.P0, fm.P0)
    for u in range(n_upd):
        pre = propagate(config, lin, fm, truth, c, u)
        k = gain(config, lin, fm, truth, pre, u)
        do = lin.stars[:, u] >= 0
        if do.any():
            out["nis"][u] = k.nis[do].mean()
        c = update(lin, fm, truth, pre, k, u)
        P, Pf = c.P, c.Pf
        # ---- record: the mean over the limit-cycle phases
        out["pre"][u] = pre.P[:, S, :3, :3].mean(axis=0)
        out["post"][u] = P[:, S, :3, :3].mean(axis=0)
        out["c_pre"][:, u] = np.diagonal(pre.P[:, :S, :3, :3], 0, -2, -1).mean(axis=0)
        out["c_post"][:, u] = np.diagonal(P[:, :S, :3, :3], 0, -2, -1).mean(axis=0)
        out["f_pre"][u] = pre.Pf.mean(axis=0)
        out["f_post"][u] = Pf.mean(axis=0)
        out["bias"][u] = (lin.Tb[:, u] @ P[:, S] @ np.swapaxes(lin.Tb[:, u], -1, -2)).mean(axis=0)
        # ---- divergence
        failure = _failure(Pf, P[:, S, :6, :6])
        if failure is not None:
            failed_at = float((u + 1) * config.update_interval_s)
            for key in out:
                if key.startswith("c_"):
                    out[key][:, u:] = np.nan
                else:
                    out[key][u:] = np.nan
            break
        nees = np.trace(
            np.linalg.solve(Pf[:, None, :3, :3], P[:, :, :3, :3]), axis1=-2, axis2=-1
        ).mean(axis=0)  # (S + 1,)
        out["nees"][u], out["c_nees"][:, u] = nees[S], nees[:S]
    active = truth.active
    return CovarianceAnalysis(
        times_s=(np.arange(n_upd) + 1) * config.update_interval_s,
        true_cov_pre_rad2=out["pre"],
        true_cov_post_rad2=out["post"],
        true_bias_cov_post_rad2_per_s2=out["bias"],
        filter_cov_pre=out["f_pre"],
        filter_cov_post=out["f_post"],
        sources=SOURCES,
        contributions_post_rad2=_full(out["c_post"], active),
        contributions_pre_rad2=_full(out["c_pre"], active),
        expected_nees=out["nees"],
        expected_nees_contributions=_full(out["c_nees"][..., None], active)[..., 0],
        star=lin.stars[0],
        failed_at_s=failed_at,
        failure=failure,
        limit_cycle_phases=lin.phases,
        filter_states=fm.states.entries,
        expected_nis=out["nis"],
    )


def _full(per_active: np.ndarray, active: list) -> np.ndarray:
    """Every source's rows (zeros for the sources that are off)."""
    full = np.zeros((len(SOURCES),) + per_active.shape[1:])
    for i, name in enumerate(active):
        full[SOURCE_NAMES.index(name)] = per_active[i]
    if np.isnan(per_active).any():
        full[:, np.isnan(per_active).any(axis=(0, 2))] = np.nan
    return full


def _initial_moments(
    config: sim.SimulationConfig, layout: _Layout, moments: list, G: np.ndarray
) -> tuple[list, np.ndarray]:
    """The active sources (those with a non-zero magnitude) and, for each, the initial second
    moment of y (n_active, ny, ny): the truth initial errors start e
    (``ErrorSource.initial_moment``), the constants their own blocks; noise sources start at
    zero."""
    ny = layout.n
    # the constants' blocks, in the order of the layout
    starts = {}
    offset = layout.g0
    for name, _, *_ in layout.gyro + layout.tracker:
        starts.setdefault(name, offset)
        offset += 1
    constants = dict(moments)
    active, blocks = [], []
    for source in SOURCES:
        if source.kind == "constant":
            if source.name not in constants:
                continue
            moment, i = constants[source.name], starts[source.name]
            P = np.zeros((ny, ny))
            P[i : i + len(moment), i : i + len(moment)] = moment
        elif not source.on(config):
            continue
        elif source.initial_moment is not None:  # an initial error, or a Markov state's
            P = source.initial_moment(config, layout, G)
        else:
            P = np.zeros((ny, ny))
        active.append(source.name)
        blocks.append(P)
    if not active:
        return [], np.zeros((0, ny, ny))
    return active, np.stack(blocks)


def _effective_bias_maps(config, layout: _Layout, g_steps, axes, G, dtheta) -> np.ndarray:
    """Tb (M, n_updates, 3, ny): the effective bias error after each update
    (steps.effective_bias, the rate error the bias state should hold, minus the
    estimate) as a linear map of y, by central differences of effective_bias over the gyro
    constants and the walk at the mean body rate of the interval."""
    n_per, n_upd, dt = config.steps_per_update, config.n_updates, config.level1_s
    M, n_g = dtheta.shape[0], layout.n_gyros
    Tb = np.zeros((M, n_upd, 3, layout.n))
    Tb[..., 3:6] = np.eye(3)
    if not layout.gyro and not layout.walk:
        return Tb
    omega = dtheta.reshape(M, n_upd, n_per, 3).sum(axis=2) / (n_per * dt)  # (M, n_upd, 3)
    sf, true_axes, ramp = _gyro_rows(layout, g_steps, axes)
    n_rows = len(sf)
    walk_step = 1e-9
    walk = np.zeros((n_rows + (2 * n_g if layout.walk else 0), n_g))
    if layout.walk:
        for i in range(n_g):
            walk[n_rows + 2 * i, i], walk[n_rows + 2 * i + 1, i] = walk_step, -walk_step
        pad = np.zeros((2 * n_g, n_g))
        sf, ramp = np.concatenate([sf, pad]), np.concatenate([ramp, pad])
        true_axes = np.concatenate([true_axes, np.broadcast_to(axes, (2 * n_g,) + axes.shape)])
    n_all = len(sf)
    n = M * n_upd * n_all
    t_upd = np.broadcast_to(
        (np.arange(n_upd) + 1.0)[None, :, None] * config.update_interval_s, (M, n_upd, n_all)
    ).reshape(n, 1)
    e = gyro_model.GyroErrors(
        np.zeros((n, n_g)),
        np.tile(ramp, (M * n_upd, 1)),
        np.tile(sf, (M * n_upd, 1)),
        np.tile(true_axes, (M * n_upd, 1, 1)),
        0.0,
    )
    # effective_bias takes one time; the ramp's t enters linearly, so pass it in the ramp
    e = gyro_model.GyroErrors(
        e.bias_rad_per_s, e.ramp_rad_per_s2 * t_upd, e.scale_factor, e.true_axes, 0.0
    )
    eff = steps.effective_bias(
        e,
        axes,
        np.tile(walk, (M * n_upd, 1)),
        1.0,
        np.repeat(omega.reshape(-1, 3), n_all, axis=0),
        G,
    ).reshape(M, n_upd, n_all, 3)
    m = len(layout.gyro)
    if m:
        Tb[..., layout.g0 : layout.t0] = (
            (eff[:, :, 1 : 1 + 2 * m : 2] - eff[:, :, 2 : 2 + 2 * m : 2]) / (2 * g_steps[:, None])
        ).swapaxes(-1, -2)
    if layout.walk:
        w = eff[:, :, n_rows:]
        Tb[..., layout.w0 : layout.q0] = (
            (w[:, :, 0::2] - w[:, :, 1::2]) / (2 * walk_step)
        ).swapaxes(-1, -2)
    return Tb


def _failure(Pf: np.ndarray, P_true: np.ndarray) -> str | None:
    """Why the analysis cannot go on, or None: the filter's covariance not positive
    definite, or the true one not finite and positive semi-definite (to rounding)."""
    if not np.all(kalman.positive_definite(Pf)):
        return "filter covariance not positive definite"
    if not np.all(np.isfinite(P_true)):
        return "true covariance not finite"
    eig = np.linalg.eigvalsh(P_true)
    scale = np.maximum(np.abs(eig).max(axis=-1), np.finfo(float).tiny)
    if np.any(eig.min(axis=-1) < -1e-9 * scale):
        return "true covariance not positive semi-definite"
    return None
