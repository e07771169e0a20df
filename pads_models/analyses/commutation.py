"""Commutation error of the Level-1 attitude algorithm (report Sec. 5.1, Figure 5-5).

The closed-form transition p_{k+1} = R(theta_k) p_k holds the rate constant over the Level-1
interval: it rotates by theta_k = the integral of the body rate over the interval (what the
gyros' pulses measure) about a fixed axis.  When the rate vector changes direction within
the interval, the true rotation differs from that (the rotations do not commute: the
noncommutativity term of Bortz's equation, (1/2) int alpha x omega dt), and the error
accumulates.  Per motion and Level-1 period T this module runs the algorithm, in float64
(``gyro_reference.propagate``: the simulation's kernel) on the exact integrated rates of
each interval, against the true attitude, and gives the error and its drift rate.

The true attitude is the same closed form over ``substeps`` equal sub-intervals of each
interval (its own commutation error is that of T / substeps: (1/substeps)^2 of the
algorithm's, e.g. 1/4096 at 64).  Motions are given by the integral of the body rate,
Theta(t), so every increment Theta(t1) - Theta(t0) is exact:

* ``limit_cycle``: the earth-pointing vehicle of the round-off analysis (``roundoff.Motion``):
  the orbit rate about -y plus, on each axis, a +/-amplitude triangle wave of slope
  +/-rate (phases 0, 1/3, 2/3), the body rates a square wave;
* ``coning``: classical coning of amplitude a and frequency f (w = 2 pi f), the rate
  a w (cos wt, sin wt, 0), Theta = a (sin wt, 1 - cos wt, 0).  To first order in a the
  rate-held-constant update drifts about z at

      (a^2 w / 2) (1 - sin(w T) / (w T))   rad/s

  (from Bortz's term over one interval, (1/2) int_0^T alpha x omega dt with
  alpha = Theta(t) - Theta(0): a^2 w (T - sin(w T) / w) / 2 per interval; the classical
  coning drift of a single-sample algorithm, Miller 1983, Savage's Strapdown Analytics,
  Sec. 7.1).  ``coning_drift_rad_per_s``; tests/test_flight_commutation.py checks the
  simulated drift against it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pads_models.analyses.roundoff import PHASES, Motion

MOTIONS = ("limit_cycle", "coning")


@dataclass(frozen=True)
class Coning:
    """Classical coning: rate a w (cos wt, sin wt, 0), w = 2 pi f."""

    amplitude_rad: float = 10.0 * math.pi / 648000.0
    frequency_hz: float = 1.0


@dataclass(frozen=True)
class CommutationConfig:
    motions: tuple[str, ...] = MOTIONS
    level1_periods_s: tuple[float, ...] = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0)
    duration_s: float = 600.0
    substeps: int = 64
    limit_cycle: Motion = Motion()
    coning: Coning = Coning()


@dataclass(frozen=True)
class CommutationCase:
    motion: str
    level1_period_s: float
    t_s: object  # (n + 1,) Level-1 times
    error_rad: object  # (n + 1,) against the true attitude
    error_max_arcsec: float
    error_final_arcsec: float
    drift_arcsec_per_hr: float  # final error / duration
    closed_form_drift_arcsec_per_hr: float | None  # coning only


@dataclass(frozen=True)
class CommutationResult:
    config: CommutationConfig
    cases: tuple[CommutationCase, ...] = field(default_factory=tuple)


def coning_drift_rad_per_s(amplitude_rad: float, frequency_hz: float, period_s: float) -> float:
    """First-order coning drift of the rate-held-constant update, (a^2 w/2)(1 - sin wT/wT)."""
    w = 2.0 * math.pi * frequency_hz
    x = w * period_s
    sinc = 1.0 - x * x / 6.0 + x**4 / 120.0 if x < 1e-3 else math.sin(x) / x
    return 0.5 * amplitude_rad**2 * w * (1.0 - sinc)


def integrated_rate(motion: str, config: CommutationConfig, t_s):
    """Theta(t) (n, 3), the integral of the body rate from 0 to each t."""
    import numpy as np

    t = np.asarray(t_s, dtype=float)
    if motion == "coning":
        c = config.coning
        w = 2.0 * math.pi * c.frequency_hz
        return c.amplitude_rad * np.stack(
            [np.sin(w * t), 1.0 - np.cos(w * t), np.zeros_like(t)], -1
        )
    m = config.limit_cycle
    out = np.zeros((len(t), 3))
    out[:, 1] = -m.orbit_rate_rad_per_s * t
    if m.limit_cycle_rate_rad_per_s > 0 and m.limit_cycle_amplitude_rad > 0:
        period = 4.0 * m.limit_cycle_amplitude_rad / m.limit_cycle_rate_rad_per_s
        for i, phase in enumerate(PHASES):
            x0 = phase - math.floor(phase)
            tri0 = m.limit_cycle_amplitude_rad * (4.0 * abs(x0 - 0.5) - 1.0)
            x = t / period + phase
            x -= np.floor(x)
            out[:, i] += m.limit_cycle_amplitude_rad * (4.0 * np.abs(x - 0.5) - 1.0) - tri0
    return out


def _propagate(p0, increments, dt_s):
    from pads_models.flight.gyro_reference import propagate

    p, _ = propagate(p0[None], increments[None] / dt_s, dt_s)
    return p[0]


def histories(motion: str, period_s: float, config: CommutationConfig):
    """(algorithm, truth) attitudes (n + 1, 4) at the Level-1 times of ``period_s``."""
    import numpy as np

    n, m = int(round(config.duration_s / period_s)), config.substeps
    theta = integrated_rate(motion, config, np.arange(n * m + 1) * (period_s / m))
    fine = np.diff(theta, axis=0)  # exact sub-interval increments
    coarse = theta[m::m] - theta[:-m:m]  # exact Level-1 increments
    p0 = np.array([0.0, 0.0, 0.0, 1.0])
    return _propagate(p0, coarse, period_s), _propagate(p0, fine, period_s / m)[::m]


def run_case(motion: str, period_s: float, config: CommutationConfig) -> CommutationCase:
    import numpy as np

    from pads_models.flight.arithmetic import rotation_error_rad
    from pads_models.units import RAD_PER_ARCSEC

    n = int(round(config.duration_s / period_s))
    if n < 1:
        raise ValueError(
            f"level1_periods: a period of {period_s:g} s is longer than the "
            f"duration ({config.duration_s:g} s)"
        )
    m = config.substeps
    algorithm, truth = histories(motion, period_s, config)
    err = rotation_error_rad(algorithm, truth)
    arcsec = err / RAD_PER_ARCSEC
    duration = n * period_s
    closed = None
    if motion == "coning":
        c = config.coning
        closed = (
            (
                coning_drift_rad_per_s(c.amplitude_rad, c.frequency_hz, period_s)
                - coning_drift_rad_per_s(c.amplitude_rad, c.frequency_hz, period_s / m)
            )
            / RAD_PER_ARCSEC
            * 3600.0
        )
    t_s = (np.arange(n * m + 1) * (period_s / m))[::m]
    return CommutationCase(
        motion,
        period_s,
        t_s,
        err,
        float(arcsec.max()),
        float(arcsec[-1]),
        float(arcsec[-1] / duration * 3600.0),
        closed,
    )


def analyse(config: CommutationConfig) -> CommutationResult:
    """Every motion at every Level-1 period."""
    return CommutationResult(
        config,
        tuple(
            run_case(motion, period, config)
            for motion in config.motions
            for period in config.level1_periods_s
        ),
    )
