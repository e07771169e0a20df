"""Word length and round-off of the Level-1 attitude algorithm (report Sec. 5.1, Figure 5-4,
"Effects of Roundoff Error"; the 16-bit DPA computing in double precision, Sec. 2.3.5, 5.0).

The attitude error that arithmetic alone adds: the gyro reference algorithm
(``pads_models.flight.arithmetic``) run on the same pulse counts in each arithmetic of the
study (fixed point of N-bit words with rounding or truncation, float32, float64; with
renormalisation every K cycles or never) against the same algorithm in float64, over hours.

The pulses come from the simulation's truth models: the earth-pointing vehicle of
``hardware.vehicle`` (the body turning at the orbit rate about the pitch axis, y, with a
+/-amplitude triangle-wave limit cycle of slope +/-rate on each axis, phases 0, 1/3 and
2/3 of its period) sensed by three ideal orthogonal gyros (``hardware.gyro``: 0.1 arcsec
pulses, the remainder carried; no bias, noise or scale-factor error, which would only
change the inputs that both arithmetics share).  The rates are w = q dN / dT.

Per case: the rotation angle between the case's attitude and the float64 one at every
Level-1 step; its RMS over the run (``error_rss_arcsec``: the RSS of the three axes'
errors, RMS over time), maximum and final value; ``error_per_update_arcsec``, the RMS over
the run of the error added within one update interval (the angle between the error
rotations at successive updates: the filter resets the attitude at each update, so this is
what the arithmetic adds to the Computation row of Table 3-1); and the largest norm error
|p| - 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from pads_models import checks
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG

if TYPE_CHECKING:  # numpy and the compiled kernels are imported when a case runs, so that
    import numpy as np  # loading a study (the schema imports Motion) stays light

    from pads_models.flight.arithmetic import Arithmetic

GEO_RATE_RAD_PER_S = 7.2921159e-5  # Earth's sidereal rate: the GEO orbit rate
PHASES = (0.0, 1.0 / 3.0, 2.0 / 3.0)  # limit-cycle phase per axis (cycles)


@dataclass(frozen=True)
class Motion:
    """The vehicle's motion: earth-pointing at ``orbit_rate`` (pitch, about -y) with a
    limit cycle of ``limit_cycle_rate`` and ``limit_cycle_amplitude`` on each axis
    (Table 3-4's 0.005 deg/s; the simulation's 0.1 deg dead band)."""

    orbit_rate_rad_per_s: float = GEO_RATE_RAD_PER_S
    limit_cycle_rate_rad_per_s: float = 0.005 * RAD_PER_DEG
    limit_cycle_amplitude_rad: float = 0.1 * RAD_PER_DEG

    def __post_init__(self):
        checks.fields(
            self, checks.non_negative, "limit_cycle_rate_rad_per_s", "limit_cycle_amplitude_rad"
        )


@dataclass(frozen=True)
class RoundoffConfig:
    """A round-off analysis: the cases' arithmetics, the run's duration and Level-1 period,
    the update interval (for ``error_per_update``) and the spacing of the stored history."""

    cases: tuple[Arithmetic, ...]
    duration_s: float = 7200.0
    level1_s: float = 0.2
    update_interval_s: float = 300.0
    history_interval_s: float = 10.0
    motion: Motion = Motion()

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "duration_s",
            "level1_s",
            "update_interval_s",
            "history_interval_s",
        )
        if not self.level1_s <= self.update_interval_s <= self.duration_s:
            raise ValueError(
                f"update_interval_s: expected from one Level-1 period "
                f"({self.level1_s:g} s) to the duration ({self.duration_s:g} s), "
                f"got {self.update_interval_s:g} s (no full update interval)"
            )

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s / self.level1_s))


@dataclass(frozen=True)
class Inputs:
    """What every case shares: times (n + 1,), the true attitude (n + 1, 4), the pulse
    counts (n, 3) and the rates w = q dN / dT (n, 3)."""

    t_s: np.ndarray
    p_true: np.ndarray
    pulses: np.ndarray
    omega_rad_per_s: np.ndarray


@dataclass(frozen=True)
class CaseResult:
    arithmetic: Arithmetic
    error_rad: np.ndarray  # (n + 1,) against float64
    norm_error: np.ndarray  # (n + 1,) |p| - 1 before renormalisation
    error_rss_arcsec: float
    error_max_arcsec: float
    error_final_arcsec: float
    error_per_update_arcsec: float
    norm_error_max: float


@dataclass(frozen=True)
class RoundoffResult:
    config: RoundoffConfig
    inputs: Inputs
    cases: tuple[CaseResult, ...]


def inputs(config: RoundoffConfig) -> Inputs:
    """The shared pulse inputs from the vehicle and gyro truth models."""
    import numpy as np

    from pads_models.flight.gyro_reference import rate_estimate
    from pads_models.ground.rotations import esp_from_rotation_vector
    from pads_models.hardware import gyro, vehicle

    m, dt, n = config.motion, config.level1_s, config.n_steps
    t = np.arange(n + 1) * dt
    body_rate = np.array([0.0, -m.orbit_rate_rad_per_s, 0.0])
    p_lvlh = esp_from_rotation_vector(t[:, None] * body_rate)  # A = exp(-[w t x])
    p_true, dtheta = vehicle.truth(
        t, p_lvlh, m.limit_cycle_rate_rad_per_s, m.limit_cycle_amplitude_rad, np.array([PHASES])
    )
    errors = gyro.GyroErrors(
        np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), np.eye(3)[None], 0.0
    )
    counter = gyro.PulseCounter(errors)
    pulses = counter.pulses(dtheta, t[:-1], dt, np.zeros((1, n, 3)))
    omega = rate_estimate(pulses, np.eye(3), np.zeros((1, 3)), counter.q, dt)
    return Inputs(t, p_true[0], pulses[0], omega[0])


def per_update_arcsec(p: np.ndarray, p_ref: np.ndarray, steps: int) -> float:
    """RMS over the run of the error added within each update interval of ``steps``: the
    angle between the case's rotation over the interval, conj(p_k) (x) p_{k+1}, and the
    reference's (the angle of delta_{k+1} delta_k^-1 for the error delta = p (x) conj(ref));
    exactly zero for equal inputs."""
    import numpy as np

    from pads_models.flight.arithmetic import rotation_error_rad
    from pads_models.ground.rotations import esp_conjugate, esp_multiply

    if steps <= 0 or steps >= len(p):
        return float("nan")
    k = np.arange(0, len(p), steps)

    def relative(q):
        norm = np.linalg.norm(q[k], axis=-1, keepdims=True)
        unit = q[k] / np.where(norm > 0, norm, 1.0)
        return esp_multiply(esp_conjugate(unit[:-1]), unit[1:])

    added = rotation_error_rad(relative(p), relative(p_ref))
    return float(np.sqrt(np.mean(added**2)) / RAD_PER_ARCSEC)


def analyse(config: RoundoffConfig) -> RoundoffResult:
    """Every case of ``config`` against float64 on the same inputs."""
    import numpy as np

    from pads_models.flight.arithmetic import Arithmetic, propagate, rotation_error_rad

    shared = inputs(config)
    p0 = shared.p_true[0]
    dt = config.level1_s
    references: dict[int, np.ndarray] = {}
    steps = int(round(config.update_interval_s / dt))
    out = []
    for case in config.cases:
        every = case.renormalize_every
        if every not in references:
            references[every] = propagate(
                p0, shared.omega_rad_per_s, dt, Arithmetic("float64", 64, "round", every)
            ).p
        ref = references[every]
        run = propagate(p0, shared.omega_rad_per_s, dt, case)
        err = rotation_error_rad(run.p, ref)
        arcsec = err / RAD_PER_ARCSEC
        norm_error = np.sqrt(run.norm2) - 1.0
        out.append(
            CaseResult(
                case,
                err,
                norm_error,
                float(np.sqrt(np.mean(arcsec**2))),
                float(arcsec.max()),
                float(arcsec[-1]),
                per_update_arcsec(run.p, ref, steps),
                float(np.abs(norm_error).max()),
            )
        )
    return RoundoffResult(config, shared, tuple(out))
