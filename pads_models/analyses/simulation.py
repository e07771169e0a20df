"""Closed-loop PADS simulation (report Sec. 3.2, Figure 3-2, Tables 3-6 and 3-7).

Truth (vehicle attitude, gyros, tracker) and flight software (gyro reference, tracker reference,
Kalman filter) run together, vectorised over a batch of Monte Carlo runs and, inside each update
interval, over the 200 ms Level-1 steps:

* Level 1 (every step): gyro pulses -> rates -> attitude, transition matrix (gyro_reference).
* Level 2 (once per update, ``selection_lead`` before it): availability sort inside the gimbal
  limits with the estimated attitude and the environment's exclusion rules; the star farthest
  from the previous one (the brightest for the first sighting, [L]); a star is a candidate
  only if the slew at the slew rate and one raster of the search mode with its pull-in
  (``SearchConfig.acquisition_s``) end in time.  The tracker then slews and searches
  (``acquisition``): it may lock on the target, on a brighter star of the truth sky in the
  field (wrong-star lock: it tracks that star), or on nothing (missed: the update is
  skipped); with a coarse attitude it runs the gimbal search pattern (Sec. 2.1).
* Level 3 (every update interval, 5 min nominal, the first at one interval): measurement of the
  tracked star, residual, covariance propagation, gain, Joseph update, state correction; a
  residual beyond ``iterate_above`` (a coarse start) is re-linearised (iterated update).  The
  residual test (``FilterConfig.residual_gate``) rejects a measurement whose NIS exceeds the
  2-dof chi-square quantile of the false-alarm probability; it is not used, is recorded
  (``gated``) and does not become the previous star; after ``reset_after`` rejections in a
  row the filter's covariance returns to P0 (the estimate is kept), so that it can accept
  stars again after an early wrong-star lock has corrupted it.  The star of a missed
  acquisition or of a rejected (or out-of-range) measurement is not selected at the next
  update ([L]).

The residual test against a wrong-star lock: the residual of a lock on a star at separation
s from the target is about s on top of the attitude error, so NIS ~ s^2 / S with S the
innovation variance (H P H^T + R).  After convergence (sqrt(S) ~ 4 arcsec) the test rejects
any s beyond sqrt(27.6 S) ~ 20 arcsec, so every neighbour the SSU resolves from the target
(s > one raster step, 56 arcsec) is caught.  At the first sighting, with the Table 3-6 P0 of
0.114 deg per axis, sqrt(S) ~ 400 arcsec: only s > 0.6 deg would be rejected, and every star
in the field is closer (half-diagonal 0.354 deg), so an early wrong lock passes the test and
corrupts the estimate (tests/test_acquisition.py measures both).

Every error source draws from its own child of the run's seed (``pads_models.sources``), and
the acquisition's Poisson counts from the child (0,) (``acquisition_seed``), so neither the sky
model nor adding or enabling a source shifts any other draw.  A run whose filter diverges
(covariance not positive definite, NaN, or an applied innovation far outside its covariance,
``nis_limit``) is marked failed with its reason; the others go on.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from pads_models import checks, sources
from pads_models.analyses import acquisition, filter_states, steps
from pads_models.flight import gyro_reference, kalman, tracker_reference
from pads_models.flight.filter_arithmetic import MAX_FILTER_WORD_BITS, FilterArithmetic
from pads_models.flight.word import Arithmetic
from pads_models.ground.rotations import (
    dcm_from_esp,
    esp_from_dcm,
    esp_from_rotation_vector,
    esp_multiply,
    skew,
)
from pads_models.hardware import gyro as gyro_model
from pads_models.hardware import star_search, star_sensor, star_tracker, strapdown, vehicle
from pads_models.hardware.star_search import SearchConfig
from pads_models.hardware.strapdown import StrapdownConfig
from pads_models.sources.tracker import encoder_lsb_rad
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG, RAD_PER_S_PER_DEG_PER_HR

ITERATIONS = 3  # of an iterated update (1 deg -> 60 -> 1 -> 0.02 arcsec)


@dataclass(frozen=True)
class GyroConfig:
    """Gyro Reference Assembly truth, in datasheet terms (Sec. 2.3.3, Table 3-6): white rate
    noise as angle random walk (0.02 deg/hr with 1 s smoothing), bias, ramp, rate random walk,
    scale factor, misalignment, pulse weight."""

    axes: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    pulse_weight_rad: float = gyro_model.PULSE_WEIGHT_RAD
    arw_rad_per_sqrt_s: float = gyro_model.arw_from_smoothed_noise(
        0.02 * RAD_PER_S_PER_DEG_PER_HR, 1.0
    )
    bias_rad_per_s: float = 0.05 * RAD_PER_S_PER_DEG_PER_HR  # truth bias (the filter starts at 0)
    ramp_rad_per_s2: float = 0.0  # drift-rate ramp
    rrw_rad_per_s_per_sqrt_s: float = 0.0  # rate random walk (bias instability)
    scale_factor: float = 0.0  # uncompensated, constant (Table 3-7)
    misalignment_rad: float = 0.0  # uncompensated, constant (Table 3-7)

    def __post_init__(self):
        axes = np.asarray(self.axes, dtype=float)
        if (
            axes.ndim != 2
            or axes.shape[1] != 3
            or not 3 <= len(axes) <= 16
            or not np.all(np.isfinite(axes))
        ):
            raise ValueError("axes: expected 3 to 16 input axes of 3 numbers each")
        if np.linalg.matrix_rank(axes, tol=1e-6) < 3:
            raise ValueError("axes: the gyro input axes must span three dimensions")
        checks.positive("pulse_weight_rad", self.pulse_weight_rad)
        checks.fields(
            self,
            checks.non_negative,
            "arw_rad_per_sqrt_s",
            "bias_rad_per_s",
            "ramp_rad_per_s2",
            "rrw_rad_per_s_per_sqrt_s",
            "scale_factor",
            "misalignment_rad",
        )


@dataclass(frozen=True)
class TrackerConfig:
    """Star Tracker / Sensor Electronics truth and tracker operation (Sec. 2.3.1, Table 3-6).
    ``type`` "strapdown": a strapdown tracker (``strapdown``, on the same mount) instead of
    the gimballed one, whose fields (and error sources) then do not apply."""

    type: str = "gimballed"
    strapdown: StrapdownConfig = field(default_factory=StrapdownConfig)
    C_tracker_from_pads: tuple = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))
    outer_limit_rad: float = tracker_reference.OUTER_LIMIT_RAD
    inner_limit_rad: float = tracker_reference.INNER_LIMIT_RAD
    slew_rate_rad_per_s: float = 4.0 * RAD_PER_DEG
    search: SearchConfig = field(default_factory=SearchConfig)  # search mode, acquisition
    selection_lead_s: float = 30.0
    selection_margin_rad: float = 0.25 * RAD_PER_DEG
    sensor_bias_rad: float = 1.4 * RAD_PER_ARCSEC
    sensor_noise_rad: float = 1.3 * RAD_PER_ARCSEC
    sensor_noise_model: str = "fixed"  # or "photon" (Sec. 4.1.1 NEA(m))
    perpendicularity_rad: float = 0.5 * RAD_PER_ARCSEC
    runout_rad: float = 0.35 * RAD_PER_ARCSEC
    harmonics_rad: tuple = (0.7 * RAD_PER_ARCSEC, 0.64 * RAD_PER_ARCSEC, 0.48 * RAD_PER_ARCSEC)
    readout_noise_rad: float = 0.15 * RAD_PER_ARCSEC
    encoder_bits: int = 22
    track_error_rad: float = 2.0 * RAD_PER_ARCSEC  # servo tracking error ([L])
    linear_range_rad: float = 0.25 * RAD_PER_DEG  # SSU linear region (Sec. 2.3.1.2)
    misalignment_rad: tuple = (0.0, 0.0, 0.0)  # truth tracker misalignment (uncalibrated)
    adc_bits: int = 12  # A/D of the SSU error signals over the linear range (0: none)

    def __post_init__(self):
        C = np.asarray(self.C_tracker_from_pads, dtype=float)
        if C.shape != (3, 3) or not np.allclose(C @ C.T, np.eye(3), atol=1e-9):
            raise ValueError("C_tracker_from_pads: expected a 3 x 3 rotation matrix")
        for name in ("outer_limit_rad", "inner_limit_rad"):
            checks.between(name, getattr(self, name), 1e-9, np.pi / 2)
        checks.fields(
            self, checks.positive, "slew_rate_rad_per_s", "selection_lead_s", "linear_range_rad"
        )
        if not isinstance(self.search, SearchConfig):
            raise ValueError("search: expected a star_search.SearchConfig")
        checks.fields(
            self,
            checks.non_negative,
            "selection_margin_rad",
            "sensor_bias_rad",
            "sensor_noise_rad",
            "perpendicularity_rad",
            "runout_rad",
            "readout_noise_rad",
            "track_error_rad",
        )
        if self.selection_margin_rad >= self.inner_limit_rad:
            raise ValueError("selection_margin_rad: expected it smaller than inner_limit_rad")
        checks.choice("sensor_noise_model", self.sensor_noise_model, ("fixed", "photon"))
        for i, h in enumerate(checks.vector("harmonics_rad", self.harmonics_rad)):
            checks.non_negative(f"harmonics_rad[{i}]", h)
        checks.whole("encoder_bits", self.encoder_bits, 0, 40)
        checks.whole("adc_bits", self.adc_bits, 0, 24)
        checks.vector("misalignment_rad", self.misalignment_rad)
        checks.choice("type", self.type, ("gimballed", "strapdown"))
        if not isinstance(self.strapdown, StrapdownConfig):
            raise ValueError("strapdown: expected a strapdown.StrapdownConfig")

    @property
    def is_strapdown(self) -> bool:
        return self.type == "strapdown"


@dataclass(frozen=True)
class FilterConfig:
    """Kalman filter tuning (Table 3-6, with the unit readings of report-reading.md Sec. 4.5)."""

    q_attitude_rad2: float = 4 * 1.5e-12  # 1.5e-12 in half-angle units, per 300 s
    q_bias_rad2_per_s2: float = 1e-16  # per 300 s ([L])
    q_reference_interval_s: float = 300.0
    q_scale_with_interval: bool = True
    r_rad: float = 1.0 * RAD_PER_ARCSEC
    r_geometric: bool = False  # tracker_reference.sensor_noise_covariance
    p0_attitude_rad: float = 0.114 * RAD_PER_DEG
    p0_bias_rad_per_s: float = 0.05 * RAD_PER_S_PER_DEG_PER_HR
    joseph: bool = True
    nis_limit: float = 1e4  # an innovation this far out = diverged
    residual_gate: float | None = 1e-6  # [L] P(false alarm) of the residual
    # test; None: every measurement used
    iterate_above_rad: float = 0.1 * RAD_PER_DEG  # [L] iterated update beyond this
    reset_after: int = 3  # [L] P back to P0 after this many
    # rejections in a row (0: never)
    # extra states (analyses.filter_states): estimated calibration states and considered
    # sources, with (name, sigma) P0s and (name, random-walk density per sqrt(s)) Qs
    estimate: tuple = ()
    consider: tuple = ()
    state_p0: tuple = ()
    state_q: tuple = ()

    def __post_init__(self):
        checks.fields(self, checks.non_negative, "q_attitude_rad2", "q_bias_rad2_per_s2")
        checks.fields(
            self,
            checks.positive,
            "q_reference_interval_s",
            "r_rad",
            "p0_attitude_rad",
            "p0_bias_rad_per_s",
            "nis_limit",
            "iterate_above_rad",
        )
        filter_states.check_names(
            self.estimate, self.consider, dict(self.state_p0), dict(self.state_q)
        )
        checks.whole("reset_after", self.reset_after, 0, 1000)
        if (
            self.residual_gate is not None
            and not 0 < checks.number("residual_gate", self.residual_gate) < 1
        ):
            raise ValueError(
                f"residual_gate: expected a probability between 0 and 1 (or "
                f"None), got {self.residual_gate!r}"
            )

    @property
    def residual_gate_nis(self) -> float | None:
        """The NIS above which a measurement is rejected: the 2-dof chi-square quantile of
        the false-alarm probability, -2 ln(residual_gate) (27.6 at 1e-6); None: off."""
        return None if self.residual_gate is None else -2.0 * math.log(self.residual_gate)

    def gate_nis(self, dof: int) -> float | None:
        """The residual test's NIS limit of a ``dof``-row measurement (3: a strapdown
        tracker's attitude): the chi-square quantile of the false-alarm probability."""
        if dof == 2 or self.residual_gate is None:
            return self.residual_gate_nis
        return _chi2_isf(self.residual_gate, dof)


@functools.lru_cache(maxsize=8)
def _chi2_isf(probability: float, dof: int) -> float:
    """The chi-square quantile a gate of ``dof`` rows rejects above (once per gate, not per
    update)."""
    from scipy.stats import chi2

    return float(chi2.isf(probability, dof))


def check_schedule(duration_s: float, level1_s: float, update_interval_s: float) -> None:
    """Raise ValueError unless the update interval is a whole number of Level-1 cycles and
    the duration holds at least one update (Sec. 2.3.6: 200 ms Level 1, 5 min Level 3)."""
    for name, value in (
        ("duration_s", duration_s),
        ("level1_s", level1_s),
        ("update_interval_s", update_interval_s),
    ):
        checks.positive(name, value)
    ratio = update_interval_s / level1_s
    if update_interval_s < level1_s:
        raise ValueError(
            f"update_interval ({update_interval_s:g} s) is shorter than the "
            f"Level-1 cycle ({level1_s:g} s)"
        )
    if abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(
            f"update_interval ({update_interval_s:g} s) must be a whole number "
            f"of Level-1 cycles ({level1_s:g} s)"
        )
    if duration_s < update_interval_s:
        raise ValueError(
            f"duration ({duration_s:g} s) is shorter than one update interval "
            f"({update_interval_s:g} s)"
        )


def check_frames(update_interval_s: float, config: StrapdownConfig) -> None:
    """Raise ValueError unless a strapdown tracker's update interval is a whole number of its
    frames (1 / update_rate)."""
    ratio = update_interval_s * config.update_rate_hz
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(
            f"update_interval ({update_interval_s:g} s) must be a whole number of the "
            f"strapdown tracker's frames ({config.frame_interval_s:g} s)"
        )


@dataclass(frozen=True)
class FlightComputerConfig:
    """The arithmetic of the flight algorithms (report Sec. 2.3.5, 5.0: the DPA's double
    precision on 16-bit words): ``gyro_reference`` (``flight.word.Arithmetic``; None: the
    exact float64 closed form, normalised every cycle) recomputes each interval's attitude
    in its words (``gyro_reference.in_arithmetic``); ``filter`` (None: float64) rounds every
    stored quantity of the Kalman filter into its words (``flight.filter_arithmetic``).  The
    transition matrix and any extra calibration states stay float64."""

    gyro_reference: Arithmetic | None = None
    filter: Arithmetic | None = None

    def __post_init__(self):
        for name in ("gyro_reference", "filter"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, Arithmetic):
                raise ValueError(f"flight.{name}: expected an Arithmetic or None")
        if (
            self.filter is not None
            and self.filter.kind == "fixed"
            and self.filter.word_bits > MAX_FILTER_WORD_BITS
        ):
            raise ValueError(
                f"flight.filter.word_bits: the filter's fixed-point words are "
                f"emulated exactly up to {MAX_FILTER_WORD_BITS} bits, got "
                f"{self.filter.word_bits}"
            )


@dataclass(frozen=True)
class SimulationConfig:
    duration_s: float = 7200.0
    level1_s: float = gyro_model.LEVEL1_CYCLE_S
    update_interval_s: float = 300.0
    initial_attitude_error_rad: tuple = (
        0.057 * RAD_PER_DEG,
        0.059 * RAD_PER_DEG,
        0.062 * RAD_PER_DEG,
    )
    signs: str = "random"  # or "positive" (report-reading.md Sec. 6.4)
    limit_cycle_rate_rad_per_s: float = 0.005 * RAD_PER_DEG
    limit_cycle_amplitude_rad: float = 0.1 * RAD_PER_DEG
    decimation_s: float = 10.0
    gyro: GyroConfig = field(default_factory=GyroConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    filter: FilterConfig = field(default_factory=FilterConfig)
    flight: FlightComputerConfig = field(default_factory=FlightComputerConfig)

    def __post_init__(self):
        check_schedule(self.duration_s, self.level1_s, self.update_interval_s)
        checks.positive("decimation_s", self.decimation_s)
        for i, e in enumerate(
            checks.vector("initial_attitude_error_rad", self.initial_attitude_error_rad)
        ):
            checks.non_negative(f"initial_attitude_error_rad[{i}]", e)
        checks.choice("signs", self.signs, ("random", "positive"))
        checks.fields(
            self, checks.non_negative, "limit_cycle_rate_rad_per_s", "limit_cycle_amplitude_rad"
        )
        for name, kind in (
            ("gyro", GyroConfig),
            ("tracker", TrackerConfig),
            ("filter", FilterConfig),
            ("flight", FlightComputerConfig),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"{name}: expected a {kind.__name__}")
        filter_states.filter_states(self)  # a considered source needs a magnitude
        if self.tracker.is_strapdown:
            check_frames(self.update_interval_s, self.tracker.strapdown)

    @property
    def steps_per_update(self) -> int:
        return int(round(self.update_interval_s / self.level1_s))

    @property
    def n_updates(self) -> int:
        ratio = self.duration_s / self.update_interval_s
        return int(round(ratio)) if abs(ratio - round(ratio)) < 1e-9 else int(ratio)

    @property
    def update_steps(self) -> np.ndarray:
        """The Level-1 step index of each update."""
        return (np.arange(self.n_updates) + 1) * self.steps_per_update

    @property
    def decimation_steps(self) -> int:
        return max(1, int(round(self.decimation_s / self.level1_s)))


@dataclass(frozen=True)
class Environment:
    """What every run shares: the orbit, the catalog, the exclusion rules and the sky.

    t_s (n_steps + 1,) Level-1 times and p_lvlh (n_steps + 1, 4) the earth-pointing
    attitude, or None for both: computed a segment at a time (``attitude``) from ``orbit``
    at ``level1_s`` steps, so that a long run never holds them whole;
    velocity_m_per_s (n_updates, 3) observer velocity w.r.t. the barycentre at each update
    (aberration); star_eci (n_stars, 3) catalogue directions; star_magnitude (n_stars,)
    instrument magnitudes; usable (n_updates, n_stars): star passes the non-gimbal rules
    (Sun, Earth, Moon, magnitude) at each selection time.  The truth sky the tracker searches
    (``with_sky``; none by default): sky_eci (n_sky, 3), sky_magnitude (n_sky,) instrument
    magnitudes; sky_self (n_stars,) each catalogue star's own sky entry (-1: none);
    neighbours (n_stars, k) the sky stars that can share its field, padded with -1."""

    t_s: np.ndarray
    p_lvlh: np.ndarray
    velocity_m_per_s: np.ndarray
    star_eci: np.ndarray
    star_magnitude: np.ndarray
    usable: np.ndarray
    star_ids: tuple = ()
    sky_eci: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    sky_magnitude: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sky_ids: tuple = ()
    sky_self: np.ndarray | None = None
    neighbours: np.ndarray | None = None
    sky_label: str = "none"
    orbit: object = None
    level1_s: float = 0.0
    frame_stars: np.ndarray | None = None  # strapdown: (n_updates, max_stars), -1 padded

    def frame(self, u: int) -> np.ndarray:
        """The catalogue stars of a strapdown frame at update u (empty: no solution)."""
        stars = self.frame_stars[u]
        return stars[stars >= 0]

    def attitude(self, k0: int, k1: int) -> tuple[np.ndarray, np.ndarray]:
        """The times and earth-pointing attitude of Level-1 steps k0 to k1 (both included):
        from ``t_s`` and ``p_lvlh``, or computed from the orbit (the same bits)."""
        if self.t_s is not None:
            return self.t_s[k0 : k1 + 1], self.p_lvlh[k0 : k1 + 1]
        return lvlh_attitude(self.orbit, np.arange(k0, k1 + 1) * self.level1_s)

    @property
    def neighbour_index(self) -> np.ndarray:
        """``neighbours``, or (n_stars, 0) without a sky."""
        return (
            self.neighbours
            if self.neighbours is not None
            else np.zeros((len(self.star_eci), 0), dtype=int)
        )


def with_sky(
    env: Environment,
    sky_eci: np.ndarray,
    sky_magnitude: np.ndarray,
    search: SearchConfig,
    sky_self: np.ndarray | None = None,
    sky_ids: tuple = (),
    label: str = "",
) -> Environment:
    """The environment with a truth sky, and each catalogue star's neighbours: the sky stars
    within the field's half-diagonal plus its half-width (the pointing error the vectorised
    acquisition allows), less its own entry and the stars within one raster step of it
    (they share its dwell)."""
    sky_eci = np.asarray(sky_eci, dtype=float).reshape(-1, 3)
    nb = (
        None
        if not len(sky_eci)
        else star_search.sky_neighbours(
            env.star_eci,
            sky_eci,
            search.field_half_diagonal_rad + search.field_half_width_rad,
            search.raster_step_rad,
            sky_self,
        )
    )
    return replace(
        env,
        sky_eci=sky_eci,
        sky_magnitude=np.asarray(sky_magnitude, dtype=float),
        sky_ids=tuple(sky_ids),
        sky_self=None if sky_self is None else np.asarray(sky_self, dtype=int),
        neighbours=nb,
        sky_label=label or "none",
    )


# --------------------------------------------------------------------------- dispersions


@dataclass(frozen=True)
class Dispersions:
    """Everything drawn once per run (recorded with the run)."""

    initial_attitude_error_rad: np.ndarray  # (n_runs, 3)
    gyro: gyro_model.GyroErrors
    tracker: star_tracker.TrackerErrors
    limit_cycle_phase: np.ndarray  # (n_runs, 3)
    strapdown_bias_rad: np.ndarray | None = None  # (n_runs, 3) tracker axes (strapdown)

    def table(self) -> dict[str, np.ndarray]:
        """Every draw, one column each (a run can be re-created from its row)."""
        g, t = self.gyro, self.tracker
        out = {}
        for i, axis in enumerate("xyz"):
            out[f"initial_attitude_error_{axis}_arcsec"] = (
                self.initial_attitude_error_rad[:, i] / RAD_PER_ARCSEC
            )
            out[f"limit_cycle_phase_{axis}_cycles"] = self.limit_cycle_phase[:, i]
        for i in range(g.bias_rad_per_s.shape[1]):
            out[f"gyro{i + 1}_bias_deg_per_hr"] = g.bias_rad_per_s[:, i] / RAD_PER_S_PER_DEG_PER_HR
            out[f"gyro{i + 1}_ramp_deg_per_hr2"] = (
                g.ramp_rad_per_s2[:, i] / RAD_PER_S_PER_DEG_PER_HR * 3600
            )
            out[f"gyro{i + 1}_scale_factor_ppm"] = g.scale_factor[:, i] * 1e6
            for j, axis in enumerate("xyz"):
                out[f"gyro{i + 1}_true_axis_{axis}"] = g.true_axes[:, i, j]
        for i, axis in enumerate(("x1", "n")):
            out[f"sensor_bias_{axis}_arcsec"] = t.sensor_bias_rad[:, i] / RAD_PER_ARCSEC
        out["perpendicularity_arcsec"] = t.perpendicularity_rad / RAD_PER_ARCSEC
        for i, gimbal in enumerate(("outer", "inner")):
            out[f"runout_phase_{gimbal}_deg"] = np.degrees(t.runout_phase_rad[:, i])
            for j, speed in enumerate(star_tracker.HARMONIC_SPEEDS):
                out[f"harmonic_{speed}x_phase_{gimbal}_deg"] = np.degrees(
                    t.harmonic_phase_rad[:, i, j]
                )
        if self.strapdown_bias_rad is not None:
            for i, axis in enumerate(("x", "boresight", "z")):
                out[f"strapdown_bias_{axis}_arcsec"] = (
                    self.strapdown_bias_rad[:, i] / RAD_PER_ARCSEC
                )
        return out


def draw_dispersions(config: SimulationConfig, seeds: list[np.random.SeedSequence]) -> Dispersions:
    """Per-run constant errors: each error source's draw (``sources.ErrorSource.draw``: the
    magnitudes of Table 3-6 with random signs and phases; ``signs="positive"`` is the single
    run of report-reading.md Sec. 6.4) from its own stream of each run's seed, zeros for a
    source that is off; the limit-cycle phases from a stream of their own."""
    g, t = config.gyro, config.tracker
    axes = np.asarray(g.axes, dtype=float)
    n = len(seeds)
    drawn = source_draws(config, seeds)
    phase = sources.stream_generators("limit_cycle_phase", seeds)
    harmonics = sorted((s for s in sources.SOURCES if s.harmonic is not None), key=_harmonic)
    gyro_errors = gyro_model.GyroErrors(
        bias_rad_per_s=np.einsum(
            "ij,rj->ri", np.linalg.pinv(gyro_reference.geometry_matrix(axes)), drawn["gyro_bias"]
        ),
        ramp_rad_per_s2=drawn["gyro_ramp"],
        scale_factor=drawn["gyro_scale_factor"],
        true_axes=gyro_model.misaligned_axes(
            axes, np.full((n, len(axes)), g.misalignment_rad), drawn["gyro_misalignment"]
        ),
        arw_rad_per_sqrt_s=g.arw_rad_per_sqrt_s,
        rrw_rad_per_s_per_sqrt_s=g.rrw_rad_per_s_per_sqrt_s,
    )
    tracker_errors = star_tracker.TrackerErrors(
        sensor_bias_rad=drawn["sensor_bias"],
        sensor_noise_rad=t.sensor_noise_rad,
        perpendicularity_rad=drawn["perpendicularity"],
        runout_rad=np.full((n, 2), t.runout_rad),
        runout_phase_rad=drawn["runout"],
        harmonic_rad=np.asarray(t.harmonics_rad),
        harmonic_phase_rad=np.stack([drawn[s.name] for s in harmonics], -1),
        readout_noise_rad=t.readout_noise_rad,
        encoder_lsb_rad=encoder_lsb_rad(t),
        track_error_rad=t.track_error_rad,
    )
    return Dispersions(
        drawn["initial_attitude_error"],
        gyro_errors,
        tracker_errors,
        np.array([rng.uniform(0, 1, 3) for rng in phase]).reshape(n, 3),
        drawn["strapdown_bias"] if t.is_strapdown else None,
    )


def source_draws(config: SimulationConfig, seeds: list[np.random.SeedSequence]) -> dict:
    """Each error source's per-run draw (n_runs, ...), from its own streams (zeros for a
    source that is off)."""
    n = len(seeds)
    return {
        s.name: np.array([s.draw(config, rng) for rng in s.generators(seeds)])
        if s.on(config)
        else np.zeros((n,) + s.shape(config))
        for s in sources.SOURCES
        if s.draw is not None
    }


def _harmonic(source) -> int:
    return source.harmonic


# --------------------------------------------------------------------------- results


UPDATE_FIELDS = (
    "t_s",
    "error_pre_rad",
    "error_post_rad",
    "sigma_rad",
    "bias_error_rad_per_s",
    "bias_hat_rad_per_s",
    "bias_sigma_rad_per_s",
    "residual_rad",
    "nis",
    "nees",
    "star",
    "eps_o_rad",
    "eps_i_rad",
    "measured",
    "selected_star",
    "acquisition",
    "acquisition_time_s",
    "fields_searched",
    "rasters",
    "gimbal_search",
    "locked_sky_star",
    "gated",
    "rejected_nis",
    "filter_reset",
)
STEP_FIELDS = (
    "t_s",
    "error_rad",
    "p_true",
    "p_hat",
    "omega_true_rad_per_s",
    "omega_hat_rad_per_s",
    "eps_o_rad",
    "eps_i_rad",
)


@dataclass
class BatchResult:
    """Arrays of a batch: per update (n_runs, n_updates, ...), decimated steps
    (n_runs, n_dec, ...), per run (n_runs,)."""

    updates: dict[str, np.ndarray]
    steps: dict[str, np.ndarray]
    failed_at_s: np.ndarray
    failure: list[str]
    dispersions: Dispersions
    calibration: dict = field(default_factory=dict)  # extra filter states (n_runs, n_upd, m)


def simulate_batch(
    config: SimulationConfig, env: Environment, seeds: list[np.random.SeedSequence], progress=None
) -> BatchResult:
    """Run a batch of Monte Carlo runs through the whole duration."""
    return joined(list(simulate_segments(config, env, seeds, progress=progress)))


def joined(segments: list[BatchResult]) -> BatchResult:
    """The BatchResult of the whole duration from its segments (``simulate_segments``)."""
    last = segments[-1]

    def join(parts, axis):
        return {k: np.concatenate([p[k] for p in parts], axis=axis) for k in parts[0]}

    calibration = (
        {}
        if not last.calibration
        else {
            "names": last.calibration["names"],
            **join([{k: v for k, v in s.calibration.items() if k != "names"} for s in segments], 1),
        }
    )
    return BatchResult(
        join([s.updates for s in segments], 1),
        join([s.steps for s in segments], 1),
        last.failed_at_s,
        last.failure,
        last.dispersions,
        calibration,
    )


def segment_updates(config: SimulationConfig, segment_s: float | None) -> int:
    """The update intervals of a segment of ``segment_s`` simulated seconds (at least one;
    None: the whole duration)."""
    if segment_s is None:
        return config.n_updates
    return max(1, min(config.n_updates, int(segment_s / config.update_interval_s + 1e-9)))


# --------------------------------------------------------------------------- the steps


@dataclass(frozen=True)
class Batch:
    """What every update of a batch shares, fixed before the first: the configuration and
    environment, the runs' dispersions, the filter's extra states, tuning and arithmetic, the
    tracker mounts (the filter's and the truth's), the nominal gyro geometry, the truth of the
    estimated calibration states (n_runs, n_est) and each catalogue star's photon NEA (or
    None)."""

    config: SimulationConfig
    env: Environment
    dispersions: Dispersions
    states: filter_states.FilterStates
    tuning: steps.Tuning
    arithmetic: FilterArithmetic | None
    selection: steps.SelectionTime
    C_tracker_from_pads: np.ndarray
    C_tracker_from_pads_true: np.ndarray
    axes_nominal: np.ndarray
    G: np.ndarray
    calibration_truth: np.ndarray
    nea_rad: np.ndarray | None
    noise: dict  # each noise source that is on: its per-run generators
    signals: tuple  # the sources on the SSU error signals that are on

    @property
    def n_runs(self) -> int:
        return len(self.calibration_truth)

    def normals(self, name: str, shape: tuple) -> np.ndarray:
        """Standard normals (n_runs, *shape) of noise source ``name`` from its own streams
        (zeros when it is off)."""
        rngs = self.noise.get(name)
        out = np.zeros((self.n_runs,) + shape)
        if rngs is not None:
            for rng, row in zip(rngs, out, strict=True):
                rng.standard_normal(out=row)  # in place: the same numbers, no copy
        return out

    @property
    def P0(self) -> np.ndarray:
        """The filter's P0, in its words."""
        P0 = self.tuning.P0
        return P0 if self.arithmetic is None else self.arithmetic.covariance(P0[None])[0]

    @property
    def gyro_calibrated(self) -> bool:
        """Whether the flight software's gyro geometry follows estimated states."""
        return bool(set(self.states.estimate) & set(filter_states.GYRO_ESTIMATES))

    @property
    def lost_in(self) -> str:
        """Where a lost covariance was held, for the failure message."""
        fl = self.config.flight.filter
        if fl is None:
            return ""
        return f" in the filter's {fl.word_bits}-bit " + (
            "fixed-point words" if fl.kind == "fixed" else "floats"
        )


@dataclass(frozen=True)
class FilterState:
    """The flight filter after an update: attitude p_hat (n, 4), bias b_hat (n, 3), the
    covariance P (n, 6 + m, 6 + m) and the estimated calibration states cal_hat (n, n_est)."""

    p_hat: np.ndarray
    b_hat: np.ndarray
    P: np.ndarray
    cal_hat: np.ndarray


@dataclass(frozen=True)
class Tracking:
    """Level 2's memory between updates: the previous star (-1: none), where the gimbals are
    (n, 2), the star of the last update if it gave nothing (not selected again), and the
    residual test's rejections in a row."""

    prev_star: np.ndarray
    prev_eps: np.ndarray
    failed_star: np.ndarray
    rejections: np.ndarray
    low_frequency_rad: np.ndarray | None = None  # strapdown: the solution's (n, 3) truth


@dataclass(frozen=True)
class Health:
    """Which runs go on; when and why the others failed."""

    alive: np.ndarray
    failed_at_s: np.ndarray
    failure: tuple


@dataclass(frozen=True)
class Propagated:
    """Level 1 over an interval: the flight software's interval (attitude, rates, transition),
    the pulses, the gyro geometry in use (3, n_g) or per run, the prediction p_minus and the
    propagated covariance P_minus."""

    interval: gyro_reference.Interval
    pulses: np.ndarray
    G: np.ndarray
    p_minus: np.ndarray
    P_minus: np.ndarray


@dataclass(frozen=True)
class Measured:
    """Level 3's measurement: the selected star (-1: none), its aberrated direction a (n, 3),
    the acquisition and the commanded gimbal angles, the tracker's observation, whether it
    was measured (target or wrong-star lock) and tracked (inside the SSU linear range), and
    the residual, H and R of the filter."""

    star: np.ndarray
    a: np.ndarray
    acquisition: acquisition.Acquisition
    eps_commanded: np.ndarray
    observation: star_tracker.Observation
    measured: np.ndarray
    tracked: np.ndarray
    residual: np.ndarray
    H: np.ndarray
    R: np.ndarray


@dataclass(frozen=True)
class Updated:
    """Level 3's update: the filter after it, the Kalman update computed (its NIS), which
    runs applied it (``do``), which the residual test rejected (``gated``) and which had
    their covariance reset to P0."""

    state: FilterState
    update: kalman.Update
    do: np.ndarray
    gated: np.ndarray
    reset: np.ndarray
    rejections: np.ndarray


def prepare(config: SimulationConfig, env: Environment, disp: Dispersions, seeds: list) -> Batch:
    """The batch's shared pieces from its configuration, environment, dispersions and the
    runs' seeds (each noise source's streams)."""
    g, t = config.gyro, config.tracker
    C = np.asarray(t.C_tracker_from_pads, dtype=float)
    axes = np.asarray(g.axes, dtype=float)
    xs = filter_states.filter_states(config)
    tuning = steps.tuning(config, xs)
    # the filter's arithmetic: its fixed-point scales from P0 and R (flight.filter_arithmetic)
    fa = (
        None
        if config.flight.filter is None
        else FilterArithmetic.of(
            config.flight.filter, np.sqrt(np.diagonal(tuning.P0)), config.filter.r_rad
        )
    )
    return Batch(
        config,
        env,
        disp,
        xs,
        tuning,
        fa,
        steps.selection_time(config),
        C,
        (np.eye(3) - skew(np.asarray(t.misalignment_rad, dtype=float))) @ C,
        axes,
        gyro_reference.geometry_matrix(axes),
        filter_states.calibration_truth(xs, disp, config),
        np.array([star_sensor.nea_rad(m) for m in env.star_magnitude])
        if t.sensor_noise_model == "photon"
        else None,
        {
            s.name: s.generators(seeds)
            for s in sources.SOURCES
            if s.noise_shape is not None and s.on(config)
        },
        tuple(s for s in sources.SOURCES if s.signal is not None and s.on(config)),
    )


def initial_state(b: Batch, p_true0: np.ndarray) -> FilterState:
    """The filter at t = 0: the truth less the drawn initial error, no bias, P0 (in the
    filter's words)."""
    n_runs = len(p_true0)
    p_hat = esp_multiply(
        esp_from_rotation_vector(-b.dispersions.initial_attitude_error_rad), p_true0
    )
    if b.arithmetic is not None:
        p_hat = b.arithmetic.attitude(p_hat)
    P = np.tile(b.P0, (n_runs, 1, 1))
    return FilterState(p_hat, np.zeros((n_runs, 3)), P, np.zeros((n_runs, b.states.n_est)))


def propagate(b: Batch, x: FilterState, dtheta: np.ndarray, times: np.ndarray, counter):
    """Level 1 over one interval: the gyros' white and walk draws (each from its source's
    streams), the pulses of the true rotation dtheta, the flight software's attitude and transition
    (in its arithmetic) with the calibrated gyro geometry, and the filter's P-."""
    config, g, xs = b.config, b.config.gyro, b.states
    n_per, n_g, dt = config.steps_per_update, len(b.axes_nominal), config.level1_s
    normals = b.normals("gyro_arw", (n_per, n_g))
    walk = b.normals("gyro_rrw", (n_per, n_g)) if g.rrw_rad_per_s_per_sqrt_s > 0 else None
    pulses = counter.pulses(dtheta, times[:-1], dt, normals, walk)
    G_run = b.G
    if b.gyro_calibrated:
        G_run = calibrated_gyros(xs, x.cal_hat, b.axes_nominal)[1]
    interval = gyro_reference.propagate_interval(
        x.p_hat, x.b_hat, pulses, G_run, g.pulse_weight_rad, dt
    )
    if config.flight.gyro_reference is not None:
        interval = gyro_reference.in_arithmetic(interval, config.flight.gyro_reference, dt)
    gyro_cols = [xs.entries[i] for i in xs.gyro_index]  # estimated or considered
    psi = (
        None
        if not gyro_cols
        else filter_states.gyro_psi(
            interval.p,
            interval.omega_rad_per_s,
            G_run,
            pulses * g.pulse_weight_rad,
            b.axes_nominal,
            dt,
            gyro_cols,
        )
    )
    phi = xs.transition(kalman.transition(interval.phi_tt, interval.phi_tb), psi)
    P = kalman.propagate_covariance(x.P, phi, b.tuning.Q, b.arithmetic)
    return Propagated(interval, pulses, G_run, interval.p[:, -1], P)


def select(b: Batch, u: int, p_select: np.ndarray, tracking: Tracking) -> np.ndarray:
    """Level 2 (``steps.select_star``) at the estimated attitudes p_select (n, 4) of the
    selection step; a run whose choice is the star that gave nothing last time chooses
    again without it."""
    env, t, lead_s = b.env, b.config.tracker, b.selection.lead_s
    C = b.C_tracker_from_pads
    star = steps.select_star(
        p_select, env, u, C, t, tracking.prev_star, tracking.prev_eps, lead_s=lead_s
    )
    failed_star = tracking.failed_star
    for r in np.flatnonzero((star >= 0) & (star == failed_star)):  # select again
        usable = env.usable.copy()
        usable[u, failed_star[r]] = False
        star[r] = steps.select_star(
            p_select[r : r + 1],
            replace(env, usable=usable),
            u,
            C,
            t,
            tracking.prev_star[r : r + 1],
            tracking.prev_eps[r : r + 1],
            lead_s=lead_s,
        )[0]
    return star


def no_acquisition(n: int) -> acquisition.Acquisition:
    """The acquisition record of an update without a search (a strapdown tracker)."""
    return acquisition.Acquisition(
        np.full(n, acquisition.NONE),
        np.full(n, -1),
        np.full(n, np.nan),
        np.zeros(n, int),
        np.zeros(n, int),
        np.zeros(n, bool),
    )


def frame_attitude(b: Batch, u: int, p_true: np.ndarray, normals: np.ndarray):
    """A strapdown frame at update u from the true attitudes p_true (n, 4): the frame's
    stars, their aberrated ECI directions a (k, 3), per-star NEA sigma (k,) and the q-method
    attitude (n, 4; ECI -> tracker) of the true frame directions C A(p_true) a with each
    star's centroid error (``normals`` (n, max_stars, 2) standard normals)."""
    env, sd = b.env, b.config.tracker.strapdown
    stars = env.frame(u)
    k = len(stars)
    a = steps.aberrate(env.star_eci[stars], env.velocity_m_per_s[u])
    sigma = strapdown.star_nea_rad(env.star_magnitude[stars], sd)
    frame_true = b.C_tracker_from_pads @ dcm_from_esp(p_true)
    b_true = np.einsum("rij,kj->rki", frame_true, a)
    b_meas = strapdown.perturbed_directions(b_true, sigma, normals[:, :k])
    w = np.broadcast_to(1.0 / sigma**2, b_meas.shape[:-1])
    return stars, a, sigma, strapdown.q_method(b_meas, np.broadcast_to(a, b_meas.shape), w)


def measure_strapdown(
    b: Batch, u: int, x: FilterState, prop: Propagated, p_true, health: Health, tracking
) -> tuple[Measured, Tracking]:
    """Level 3's measurement of a strapdown tracker at the end of interval u: the frame's
    q-method attitude from its stars (``frame_attitude``, each star's NEA from the
    ``strapdown_nea`` streams), rotated by the solution's bias and low-frequency error (a
    first-order Gauss-Markov process per axis, propagated exactly over the interval from
    its own streams, started stationary); the residual r = the small-angle rotation from the
    predicted frame attitude C A(p-) to the measured one, tracker axes (A_m = (I - [r x])
    C A(p-)), so that r = C dtheta + errors and H = [C, 0] (the identity, tracker axes, for
    a considered bias or low-frequency error); R the Shuster-Oh covariance of
    the predicted directions with the NEA weights.  A frame without a solution is not
    measured.  Returns the measurement and Level 2's memory with the new low-frequency
    error."""
    n, sd, config = len(p_true), b.config.tracker.strapdown, b.config
    C = b.C_tracker_from_pads
    normals = b.normals("strapdown_nea", (sd.max_stars, 2))
    walk = b.normals(sources.strapdown.LOW_FREQUENCY, (3,))
    sigma_lf = np.asarray(sd.low_frequency_rad, dtype=float)
    if tracking.low_frequency_rad is None:  # stationary start
        lf = sigma_lf * walk
    else:
        phi = sources.strapdown.markov_decay(config)
        lf = phi * tracking.low_frequency_rad + np.sqrt(1.0 - phi**2) * sigma_lf * walk
    stars, a, sigma, p_frame = frame_attitude(b, u, p_true[:, -1], normals)
    valid = len(stars) >= sd.min_stars
    bias = b.dispersions.strapdown_bias_rad
    p_meas = esp_multiply(esp_from_rotation_vector(bias + lf), p_frame)
    p_pred = esp_multiply(np.broadcast_to(esp_from_dcm(C), (n, 4)), prop.p_minus)
    residual = steps.rotation_error(p_meas, p_pred) if valid else np.zeros((n, 3))
    H = np.zeros((n, 3, b.states.n))
    H[:, :, :3] = C
    for j in b.states.tracker_index:  # the considered strapdown sources, per tracker axis
        entry = b.states.entries[j]
        if sources.by_name(entry[0]).tracker_type == "strapdown":
            H[:, entry[2], 6 + j] = 1.0
    if valid:
        b_hat = np.einsum("rij,kj->rki", C @ dcm_from_esp(prop.p_minus), a)
        R = strapdown.solution_covariance(b_hat, np.broadcast_to(1.0 / sigma**2, b_hat.shape[:-1]))
    else:
        R = np.tile(np.eye(3), (n, 1, 1))
    measured = np.full(n, valid) & health.alive
    nan = np.full(n, np.nan)
    m = Measured(
        np.full(n, -1),  # no catalogue star tracked
        np.zeros((n, 3)),
        no_acquisition(n),
        np.zeros((n, 2)),
        star_tracker.Observation(nan, nan, nan, nan, nan, nan),
        measured,
        np.ones(n, bool),
        residual,
        H,
        R,
    )
    return m, replace(tracking, low_frequency_rad=lf)


def measure(
    b: Batch,
    u: int,
    star: np.ndarray,
    x: FilterState,
    prop: Propagated,
    p_true: np.ndarray,
    health: Health,
    tracking: Tracking,
    acq_rngs,
) -> Measured:
    """Level 3's measurement at the end of interval u: the tracker's noise draws (each
    source's from its own streams), the aberration, the slew and search (``acquire``), the
    true line of sight of what it locked on through the true mount, the observation (with the
    photon NEA of the star tracked, the A/D of its SSU signals), and the filter's residual,
    H and R at the prediction."""
    env, t = b.env, b.config.tracker
    meas_normals = np.concatenate(
        [b.normals(name, (2,)) for name in ("track_error", "sensor_noise", "readout_noise")], -1
    )
    v = env.velocity_m_per_s[u]
    a = steps.aberrate(env.star_eci[np.maximum(star, 0)], v)
    sky = steps.aberrate(env.sky_eci, v)
    acq, eps_commanded = acquire(
        b,
        np.where(health.alive, star, -1),
        prop.interval.p,
        p_true,
        tracking.prev_eps,
        a,
        sky,
        prop.P_minus[:, :3, :3],
        acq_rngs,
    )
    measured = (acq.outcome == acquisition.TARGET) | (acq.outcome == acquisition.WRONG_STAR)
    wrong = acq.outcome == acquisition.WRONG_STAR
    a_tracked = (
        np.where(wrong[:, None], sky[np.maximum(acq.locked_sky, 0)], a) if wrong.any() else a
    )
    u_true = np.einsum(
        "ij,rjk,rk->ri", b.C_tracker_from_pads_true, dcm_from_esp(p_true[:, -1]), a_tracked
    )
    errors = b.dispersions.tracker
    if b.nea_rad is not None:
        noise = b.nea_rad[np.maximum(star, 0)]
        for r in np.flatnonzero(wrong):
            noise[r] = star_sensor.nea_rad(env.sky_magnitude[acq.locked_sky[r]])
        errors = replace(errors, sensor_noise_rad=noise)
    obs = star_tracker.observe(u_true, errors, meas_normals)
    for source in b.signals:  # the SSU error signals' path (the A/D)
        d1, d3 = source.signal(b.config, obs.d1, obs.d3)
        obs = replace(obs, d1=d1, d3=d3)
    tracked = (np.abs(obs.d1) <= t.linear_range_rad) & (np.abs(obs.d3) <= t.linear_range_rad)
    residual, H, u_hat = measurement(
        b.states, x.cal_hat, obs, prop.p_minus, a, b.C_tracker_from_pads
    )
    R = steps.measurement_noise(b.config.filter, u_hat)
    return Measured(star, a, acq, eps_commanded, obs, measured, tracked, residual, H, R)


def update(b: Batch, x: FilterState, prop: Propagated, m: Measured, health: Health, tracking):
    """Level 3's update: the Kalman update of the live runs (iterated where the residual is
    large), the residual test, P0 again after ``reset_after`` rejections in a row, and the
    state correction.  Returns an ``Updated``."""
    f, xs, fa, alive = b.config.filter, b.states, b.arithmetic, health.alive
    n_runs = len(alive)
    P = prop.P_minus
    P_safe = np.where(alive[:, None, None], P, np.eye(xs.n))
    r_alive = np.where(alive[:, None], m.residual, 0.0)
    upd = kalman.update(P_safe, m.H, m.R, r_alive, f.joseph, xs.n_update, arithmetic=fa)
    applied = m.measured & m.tracked & alive
    # a strapdown residual is the rotation between two attitudes: no iteration
    far = applied & (np.abs(m.residual).max(-1) > f.iterate_above_rad)
    if far.any() and not b.config.tracker.is_strapdown:
        upd = iterated_update(b, upd, far, x, prop, m, P_safe)
    # the residual test: a measurement whose NIS passes the gate is rejected, unused
    gated = (
        applied & (upd.nis > f.gate_nis(m.residual.shape[-1]))
        if f.residual_gate is not None
        else np.zeros(n_runs, bool)
    )
    do = applied & ~gated
    P = np.where(do[:, None, None], upd.P, P)
    # after reset_after rejections in a row the estimate, not the stars, is suspect
    rejections = np.where(gated, tracking.rejections + 1, np.where(do, 0, tracking.rejections))
    reset = (rejections >= f.reset_after) if f.reset_after else np.zeros(n_runs, bool)
    P = np.where(reset[:, None, None], b.P0, P)
    rejections = np.where(reset, 0, rejections)
    dx = np.where(do[:, None], upd.dx, 0.0)
    p_hat, b_hat = kalman.correct(prop.p_minus, x.b_hat, dx[:, :6], fa)
    cal_hat = x.cal_hat + dx[:, 6 : xs.n_update]
    return Updated(FilterState(p_hat, b_hat, P, cal_hat), upd, do, gated, reset, rejections)


def iterated_update(
    b: Batch,
    upd: kalman.Update,
    rows: np.ndarray,
    x: FilterState,
    prop: Propagated,
    m: Measured,
    P: np.ndarray,
) -> kalman.Update:
    """The update of the runs ``rows`` iterated (Gauss-Newton, the iterated extended Kalman
    filter): H and the residual taken again at the corrected state x_i, dx_{i+1} =
    K_i (r(x_i) + H_i dx_i), ``ITERATIONS`` times.  Linearised about the prediction, a
    residual r leaves an error of about |r|^2 (60 arcsec at 1 deg, the coarse start), which
    the covariance does not hold; each pass squares the relative error.  The NIS stays the
    prediction's (the residual test's)."""
    xs, fa, f = b.states, b.arithmetic, b.config.filter
    for _ in range(ITERATIONS):
        p_i = kalman.correct(prop.p_minus, x.b_hat, upd.dx[:, :6], fa)[0]
        cal_i = x.cal_hat + upd.dx[:, 6 : xs.n_update]
        r_i, H_i, _ = measurement(xs, cal_i, m.observation, p_i, m.a, b.C_tracker_from_pads)
        nu = np.where(rows[:, None], r_i + np.einsum("rij,rj->ri", H_i, upd.dx), 0.0)
        again = kalman.update(P, H_i, m.R, nu, f.joseph, xs.n_update, arithmetic=fa)
        upd = kalman.Update(
            np.where(rows[:, None, None], again.P, upd.P),
            np.where(rows[:, None], again.dx, upd.dx),
            upd.innovation_cov,
            upd.nis,
        )
    return upd


def measurement(xs, cal_hat, obs, p, star_dir, C_tracker_from_pads):
    """Residual (n_runs, 2), H (n_runs, 2, 6 + m) and the predicted direction u^ of the
    measurement at the attitude p and the extra states' estimates cal_hat: the SSU offsets
    less the estimated bias, the prediction through the estimated mount (I - [m^ x]) C, and
    the partials of the extra states (filter_states.partials) at the prediction."""
    d1, d3 = obs.d1, obs.d3
    if "tracker_bias" in xs.estimate:
        sb = cal_hat[:, xs.extra_columns("tracker_bias")]
        d1, d3 = d1 - sb[:, 0], d3 - sb[:, 1]
    C = C_tracker_from_pads
    if "tracker_misalignment" in xs.estimate:
        C = (np.eye(3) - skew(cal_hat[:, xs.extra_columns("tracker_misalignment")])) @ C
    C = np.broadcast_to(C, (len(p), 3, 3))
    u_hat = np.einsum("rij,rjk,rk->ri", C, dcm_from_esp(p), star_dir)
    y_obs = tracker_reference.measurement(
        tracker_reference.observed_direction(obs.eps_o_read_rad, obs.eps_i_read_rad, d1, d3)
    )
    residual = y_obs - tracker_reference.measurement(u_hat)
    H = np.zeros((len(p), 2, xs.n))
    H[..., :6] = kalman.measurement_matrix(u_hat, C)
    ti = xs.tracker_index
    if ti:
        H[..., 6 + np.array(ti)] = filter_states.partials(
            p, star_dir, C, [xs.entries[i] for i in ti], xs.steps[ti]
        )
    return residual, H, u_hat


def gyro_estimates(xs, cal_hat, n_g):
    """The estimated scale factors (n_runs, n_g) and misalignment components (n_runs, n_g, 2)
    (zeros for what is not estimated)."""
    n = len(cal_hat)
    k_hat = (
        cal_hat[:, xs.extra_columns("gyro_scale_factor")]
        if "gyro_scale_factor" in xs.estimate
        else np.zeros((n, n_g))
    )
    m_hat = (
        cal_hat[:, xs.extra_columns("gyro_misalignment")].reshape(n, n_g, 2)
        if "gyro_misalignment" in xs.estimate
        else np.zeros((n, n_g, 2))
    )
    return k_hat, m_hat


def calibrated_gyros(xs, cal_hat, axes_nominal):
    """The flight software's gyro axes and geometry matrix from the current estimates."""
    k_hat, m_hat = gyro_estimates(xs, cal_hat, len(axes_nominal))
    return filter_states.compensated_geometry(axes_nominal, k_hat, m_hat)


def bias_error(
    b: Batch, x: FilterState, counter, t_s: float, omega_rad_per_s: np.ndarray
) -> np.ndarray:
    """The effective bias error after an update (``steps.effective_bias`` less the estimate),
    against the gyro calibration in use at this update."""
    axes, G = b.axes_nominal, b.G
    if b.gyro_calibrated:
        k_hat, _ = gyro_estimates(b.states, x.cal_hat, len(axes))
        axes_hat, G = calibrated_gyros(b.states, x.cal_hat, axes)
        axes = (1.0 + k_hat)[..., None] * axes_hat
    gyro = b.dispersions.gyro
    return steps.effective_bias(gyro, axes, counter.walk_rad_per_s, t_s, omega_rad_per_s, G) - (
        x.b_hat
    )


def acquisition_seed(seed: np.random.SeedSequence) -> np.random.SeedSequence:
    """The seed of a run's acquisition draws (Poisson counts): the child (0,) of the run's
    seed, so the sky model never shifts the run's other draws."""
    return sources.child_seed(seed, 0)


def acquire(b: Batch, star, p_hat, p_true, prev_eps, a, sky, P_attitude, rngs):
    """The slew from the previous gimbal angles to the selected star's predicted direction
    a (aberrated, (n, 3)) at the slew rate, then the search (``acquisition.acquire``) with
    the estimated and true attitudes of the step the slew ends on; also the commanded gimbal
    angles (n, 2)."""
    t, dt, C = b.config.tracker, b.config.level1_s, b.C_tracker_from_pads
    j_sel, lead_s = b.selection.step, b.selection.lead_s
    rows = np.arange(len(star))
    c_sel = np.einsum("ij,rjk,rk->ri", C, dcm_from_esp(p_hat[:, j_sel]), a)
    eps = np.stack(tracker_reference.gimbal_angles(c_sel), -1)
    slew_s = np.abs(eps - prev_eps).max(-1) / t.slew_rate_rad_per_s
    j = np.minimum(j_sel + np.ceil(slew_s / dt).astype(int), p_hat.shape[1] - 1)
    boresight = np.einsum("ij,rjk,rk->ri", C, dcm_from_esp(p_hat[rows, j]), a)
    truth = b.C_tracker_from_pads_true @ dcm_from_esp(p_true[rows, j])
    scene = acquisition.Scene(
        star,
        boresight,
        np.einsum("rij,rj->ri", truth, a),
        truth,
        sky,
        acquisition.field_sigma_rad(boresight, C, P_attitude),
        lead_s - slew_s,
    )
    return acquisition.acquire(
        scene, b.env, t.search, t.slew_rate_rad_per_s, rngs, (t.outer_limit_rad, t.inner_limit_rad)
    ), np.stack(tracker_reference.gimbal_angles(boresight), -1)


def check_health(b: Batch, health: Health, up: Updated, t_s: float) -> Health:
    """The runs whose filter diverged at this update (covariance not positive definite, a NaN
    state, or an applied innovation beyond ``nis_limit``) marked failed, with the reason."""
    f, P, nis, do = b.config.filter, up.state.P, up.update.nis, up.do
    alive = health.alive
    bad = alive & ~(
        kalman.positive_definite(P)
        & np.all(np.isfinite(up.state.p_hat), -1)
        & (~do | (nis < f.nis_limit))
    )
    if not bad.any():
        return health
    failed_at, failure = health.failed_at_s.copy(), list(health.failure)
    for r in np.flatnonzero(bad):
        failed_at[r] = t_s
        failure[r] = (
            "covariance not positive definite" + b.lost_in
            if not kalman.positive_definite(P[r : r + 1])[0]
            else f"innovation far outside its covariance (NIS {nis[r]:.3g})"
            if do[r] and nis[r] >= f.nis_limit
            else "NaN state"
        )
    return Health(alive & ~bad, failed_at, tuple(failure))


def update_row(
    b: Batch,
    t_s: float,
    m: Measured,
    up: Updated,
    errors: Errors,
    before: Health,
    after: Health,
) -> dict:
    """One update's values of every UPDATE_FIELDS array (NaN for the runs that failed)."""
    n_runs, acq, obs = len(up.do), m.acquisition, m.observation
    P, nis, do, gated = up.state.P, up.update.nis, up.do, up.gated
    sigma = np.sqrt(np.abs(np.diagonal(P, 0, -2, -1)))
    row = {
        "t_s": np.full(n_runs, t_s),
        "error_pre_rad": errors.pre_rad,
        "error_post_rad": errors.post_rad,
        "sigma_rad": sigma[:, :3],
        "bias_error_rad_per_s": errors.bias_rad_per_s,
        "bias_hat_rad_per_s": up.state.b_hat,
        "bias_sigma_rad_per_s": sigma[:, 3:6],
        "residual_rad": np.where(do[:, None], m.residual, np.nan),
        "nis": np.where(do, nis, np.nan),
        "nees": errors.nees,
        "star": np.where(do, m.star, -1),
        "eps_o_rad": obs.eps_o_rad,
        "eps_i_rad": obs.eps_i_rad,
        "measured": do,
        "selected_star": np.where(before.alive, m.star, -1),
        "acquisition": acq.outcome,
        "acquisition_time_s": acq.time_s,
        "fields_searched": acq.fields,
        "rasters": acq.rasters,
        "gimbal_search": acq.gimbal_search,
        "locked_sky_star": acq.locked_sky,
        "gated": gated,
        "rejected_nis": np.where(gated, nis, np.nan),
        "filter_reset": up.reset,
    }
    nan = ~after.alive
    for key, value in row.items():
        if value.dtype.kind == "f" and key != "t_s":
            row[key] = np.where(nan.reshape((-1,) + (1,) * (value.ndim - 1)), np.nan, value)
    return row


def step_rows(b: Batch, times, p_true, dtheta, prop: Propagated, star, prev_star) -> dict:
    """The decimated Level-1 values of an interval (the propagated states, before the
    update): the gimbals on the previous star until the selection step, then on the new."""
    env, dt, n_runs = b.env, b.config.level1_s, len(star)
    sel = np.arange(0, b.config.steps_per_update, b.config.decimation_steps)
    p_hat_steps = prop.interval.p[:, sel]
    tracked = np.where(sel[None, :] < b.selection.step, prev_star[:, None], star[:, None])
    u_tracked = np.einsum(
        "ij,rtjk,rtk->rti",
        b.C_tracker_from_pads_true,
        dcm_from_esp(p_true[:, sel]),
        env.star_eci[np.maximum(tracked, 0)],
    )
    eps_o_t, eps_i_t = tracker_reference.gimbal_angles(u_tracked)
    return {
        "t_s": np.broadcast_to(times[sel], (n_runs, len(sel))),
        "error_rad": steps.rotation_error(p_true[:, sel], p_hat_steps),
        "p_true": p_true[:, sel],
        "p_hat": p_hat_steps,
        "omega_true_rad_per_s": dtheta[:, sel] / dt,
        "omega_hat_rad_per_s": prop.interval.omega_rad_per_s[:, sel],
        "eps_o_rad": np.where(tracked >= 0, eps_o_t, np.nan),
        "eps_i_rad": np.where(tracked >= 0, eps_i_t, np.nan),
    }


@dataclass(frozen=True)
class Errors:
    """The truth's view of an update: the attitude error before and after (n, 3), the
    effective bias error (n, 3) and the NEES."""

    pre_rad: np.ndarray
    post_rad: np.ndarray
    bias_rad_per_s: np.ndarray
    nees: np.ndarray


def next_tracking(m: Measured, up: Updated, tracking: Tracking) -> Tracking:
    """Level 2's memory after an update: a measurement used becomes the previous star; the
    star of an acquisition that gave nothing usable is not selected next; the gimbals stay on
    the star locked, or where the search was commanded."""
    do, outcome, obs = up.do, m.acquisition.outcome, m.observation
    return Tracking(
        np.where(do, m.star, tracking.prev_star),
        prev_eps=np.where(
            m.measured[:, None],
            np.stack([obs.eps_o_rad, obs.eps_i_rad], -1),
            np.where((outcome == acquisition.MISSED)[:, None], m.eps_commanded, tracking.prev_eps),
        ),
        failed_star=np.where((outcome != acquisition.NONE) & ~do, m.star, -1),
        rejections=up.rejections,
        low_frequency_rad=tracking.low_frequency_rad,
    )


def _step_sum(dtheta: np.ndarray) -> np.ndarray:
    """The sum over the steps (axis 1) of (runs, steps, 3): ``dtheta.sum(axis=1)``'s bits (both
    add the steps one after another), four times faster than numpy's reduction over a middle
    axis (benchmarks/RESULTS-kernel.md)."""
    return np.einsum("rkc->rc", dtheta)


def simulate_segments(
    config: SimulationConfig,
    env: Environment,
    seeds: list[np.random.SeedSequence],
    segment_s: float | None = None,
    progress=None,
) -> Iterator[BatchResult]:
    """Run a batch of Monte Carlo runs through the whole duration, ``segment_s`` of
    simulated time at a time (whole update intervals; None: all at once), the state carried
    from one segment to the next: yields each segment's BatchResult (its updates, decimated
    steps and calibration history; the failures as at its end), so that memory holds one
    segment's Level-1 arrays and history, whatever the duration.  The segments joined
    (``joined``) are the bits of the whole duration computed at once.  Each update is the
    steps truth, ``propagate`` (Level 1), ``select`` (Level 2), ``measure`` and ``update``
    (Level 3)."""
    acq_rngs = [np.random.Generator(np.random.PCG64(acquisition_seed(s))) for s in seeds]
    n_runs = len(seeds)
    disp = draw_dispersions(config, seeds)
    b = prepare(config, env, disp, seeds)
    xs = b.states
    n_per, n_upd = config.steps_per_update, config.n_updates
    lc = (
        config.limit_cycle_rate_rad_per_s,
        config.limit_cycle_amplitude_rad,
        disp.limit_cycle_phase,
    )
    x = initial_state(b, vehicle.truth(*env.attitude(0, 0), *lc)[0][:, 0])
    counter = gyro_model.PulseCounter(disp.gyro, config.gyro.pulse_weight_rad)
    tracking = Tracking(
        np.full(n_runs, -1), np.zeros((n_runs, 2)), np.full(n_runs, -1), np.zeros(n_runs, int)
    )
    health = Health(np.ones(n_runs, bool), np.full(n_runs, np.nan), ("",) * n_runs)
    per_segment = segment_updates(config, segment_s)
    for u in range(n_upd):
        if u % per_segment == 0:  # a segment starts: its Level-1 times and attitude
            U = {k: [] for k in UPDATE_FIELDS}
            S = {k: [] for k in STEP_FIELDS}
            C_hist = {"error": [], "sigma": []}
            k_seg = u * n_per
            t_seg, p_lvlh_seg = env.attitude(k_seg, min(u + per_segment, n_upd) * n_per)
        k0 = u * n_per - k_seg
        times = t_seg[k0 : k0 + n_per + 1]
        p_true, dtheta = vehicle.truth(times, p_lvlh_seg[k0 : k0 + n_per + 1], *lc)
        prop = propagate(b, x, dtheta, times, counter)
        if config.tracker.is_strapdown:
            star = np.full(n_runs, -1)
            m, tracking = measure_strapdown(b, u, x, prop, p_true, health, tracking)
        else:
            star = select(b, u, prop.interval.p[:, b.selection.step], tracking)
            m = measure(b, u, star, x, prop, p_true, health, tracking, acq_rngs)
        up = update(b, x, prop, m, health, tracking)
        x, alive = up.state, health.alive
        dead = ~alive[:, None]
        C_hist["error"].append(np.where(dead, np.nan, b.calibration_truth - x.cal_hat))
        C_hist["sigma"].append(
            np.where(dead, np.nan, np.sqrt(np.abs(np.diagonal(x.P, 0, -2, -1)[:, 6 : xs.n_update])))
        )
        err_post = steps.rotation_error(p_true[:, -1], x.p_hat)
        errors = Errors(
            steps.rotation_error(p_true[:, -1], prop.p_minus),
            err_post,
            bias_error(b, x, counter, times[-1], _step_sum(dtheta) / (n_per * config.level1_s)),
            kalman.nees(err_post, np.where(alive[:, None, None], x.P, np.eye(xs.n))[:, :3, :3]),
        )
        after = check_health(b, health, up, times[-1])
        for key, value in update_row(b, times[-1], m, up, errors, health, after).items():
            U[key].append(value)
        steps_row = step_rows(b, times, p_true, dtheta, prop, star, tracking.prev_star)
        for key, value in steps_row.items():
            S[key].append(value)
        tracking = next_tracking(m, up, tracking)
        health = after
        # reset dead runs to a harmless state so the batch stays finite
        alive = health.alive
        x = FilterState(
            np.where(alive[:, None], x.p_hat, p_true[:, -1]),
            np.where(alive[:, None], x.b_hat, 0.0),
            np.where(alive[:, None, None], x.P, np.eye(xs.n)),
            np.where(alive[:, None], x.cal_hat, 0.0),
        )
        if progress is not None:
            progress(1)
        if (u + 1) % per_segment == 0 or u + 1 == n_upd:  # the segment ends
            calibration = (
                {}
                if not xs.m
                else {
                    "names": xs.entries[: xs.n_est],
                    **{f"{k}": np.stack(v, axis=1) for k, v in C_hist.items()},
                }
            )
            # each list dropped as it is joined: the segment's history is held about once
            yield BatchResult(
                {k: np.stack(U.pop(k), axis=1) for k in UPDATE_FIELDS},
                {k: np.concatenate(S.pop(k), axis=1) for k in STEP_FIELDS},
                health.failed_at_s.copy(),
                list(health.failure),
                disp,
                calibration,
            )


# --------------------------------------------------------------------------- environment


def selection_times_s(config: SimulationConfig) -> np.ndarray:
    """When Level 2 selects the star of each update: selection_lead before it (not before 0)."""
    t_updates = config.update_steps * config.level1_s
    return np.maximum(t_updates - config.tracker.selection_lead_s, 0.0)


def orbit_state(orbit, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``orbit.state_eci(t_s)``, each time's the same bits whatever other times are computed
    with it: the orbits' matrix products (n, 3) @ (3, 3) round alike for every n but 1
    (numpy's matmul turns to gemv for one row), so one time goes with a second."""
    if len(t_s) == 1:
        r, v = orbit.state_eci(np.append(t_s, 0.0))
        return r[:1], v[:1]
    return orbit.state_eci(t_s)


ATTITUDE_BLOCK = 2**16  # Level-1 steps whose attitude is computed at once


def lvlh_attitude(orbit, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The times ``t_s`` and the earth-pointing attitude (ESPs, (n, 4)) of ``orbit`` at them,
    ATTITUDE_BLOCK times at a time (the intermediate matrices are 20 times the result);
    each time's attitude is the same bits whatever other times are computed with it."""
    from pads_models.ground import astro
    from pads_models.ground.rotations import esp_from_dcm

    p = np.empty((len(t_s), 4))
    for i in range(0, len(t_s), ATTITUDE_BLOCK):
        block = t_s[i : i + ATTITUDE_BLOCK]
        p[i : i + len(block)] = esp_from_dcm(astro.lvlh_from_eci(*orbit_state(orbit, block)))
    return t_s, p


def build_environment(
    orbit,
    stars_eci: np.ndarray,
    magnitudes: np.ndarray,
    mag_limit: float,
    rules,
    config: SimulationConfig,
    aberration: str = "earth_and_orbit",
    star_ids: tuple = (),
    sky: dict | None = None,
) -> tuple[Environment, object]:
    """The shared environment of a study: the orbit (each segment's earth-pointing attitude
    at its Level-1 steps is computed from it, ``Environment.attitude``), the observer's
    velocity at each update (Earth about the barycentre, from pyerfa, plus the orbital
    velocity; ``aberration`` may drop either), which stars pass the availability rules
    (magnitude, field of regard with the nominal attitude, Sun, Earth, Moon, structure) at
    each selection time, and the truth sky (``sky``: the keyword arguments of ``with_sky``
    but the search; None: no sky).  Also returns the availability result at those times.
    Raises the orbit's ValueError (SGP4 failing) at an update time of the span."""
    from pads_models.analyses.availability import analyse
    from pads_models.ground import astro

    t_updates = config.update_steps * config.level1_s
    orbital = orbit_state(orbit, t_updates)[1]  # the span checked at every update
    velocity = np.zeros((config.n_updates, 3))
    if aberration in ("earth_and_orbit", "orbit"):
        velocity += orbital
    if aberration == "earth_and_orbit":
        velocity += astro.earth_velocity_bary_m_per_s(orbit.epoch.jd_tt_at(t_updates))
    C_tracker_from_pads = np.asarray(config.tracker.C_tracker_from_pads, dtype=float)

    def environment(usable, **extra) -> Environment:
        return Environment(
            None,
            None,
            velocity,
            np.asarray(stars_eci, dtype=float),
            np.asarray(magnitudes, dtype=float),
            usable,
            tuple(star_ids),
            orbit=orbit,
            level1_s=config.level1_s,
            **extra,
        )

    if config.tracker.is_strapdown:
        frames = strapdown_frames(orbit, stars_eci, magnitudes, config, t_updates)
        return environment(np.zeros((config.n_updates, 0), bool), frame_stars=frames), None
    t_sel = selection_times_s(config)
    result = analyse(
        orbit, C_tracker_from_pads, stars_eci, magnitudes, mag_limit, rules, t_sel, keep_pairs=True
    )
    usable = np.zeros((config.n_updates, len(stars_eci)), bool)
    epoch_index, kept_index = result.pairs
    usable[epoch_index, result.kept[kept_index]] = True
    env = environment(usable)
    if sky is not None:
        env = with_sky(env, search=config.tracker.search, **sky)
    return env, result


FRAME_BLOCK = 64  # updates whose star fields are computed at once


def strapdown_frames(orbit, stars_eci, magnitudes, config: SimulationConfig, t_s) -> np.ndarray:
    """The catalogue stars of each strapdown frame at the times t_s (n, max_stars; -1
    padded, every entry -1 for a frame without a solution), at the nominal (earth-pointing)
    attitude: the stars in the field (``strapdown.stars_in_field``), the frame valid only
    with the boresight outside the Sun, Earth-limb and Moon exclusion angles (the ephemerides
    of the availability analysis) and at least min_stars in the field.  Every run uses the
    nominal set: their attitude errors are arcseconds against a field of degrees."""
    from pads_models.analyses.availability import Ephemeris, _unit
    from pads_models.ground import astro

    sd = config.tracker.strapdown
    C = np.asarray(config.tracker.C_tracker_from_pads, dtype=float)
    kept = np.flatnonzero(np.asarray(magnitudes) <= sd.mag_limit)
    stars, mags = np.asarray(stars_eci, dtype=float)[kept], np.asarray(magnitudes)[kept]
    ephem = Ephemeris(orbit.epoch, float(t_s[-1]), sd.moon_exclusion_rad > 0)
    out = np.full((len(t_s), sd.max_stars), -1)
    for i in range(0, len(t_s), FRAME_BLOCK):
        t = t_s[i : i + FRAME_BLOCK]
        r, v = orbit_state(orbit, t)
        frame = C @ astro.lvlh_from_eci(r, v)  # (n, 3, 3) ECI -> tracker
        boresight = frame[:, 1]
        limb = astro.earth_angular_radius_rad(r, 0.0)
        nadir = np.arccos(np.clip(np.einsum("ni,ni->n", boresight, -_unit(r)), -1, 1))
        ok = nadir > limb + sd.earth_exclusion_rad
        sun = np.einsum("ni,ni->n", boresight, _unit(ephem.sun_at(t) - r))
        ok &= sun < math.cos(sd.sun_exclusion_rad)
        if sd.moon_exclusion_rad > 0:
            moon = np.einsum("ni,ni->n", boresight, _unit(ephem.moon_at(t) - r))
            ok &= moon < math.cos(sd.moon_exclusion_rad)
        seen = strapdown.stars_in_field(np.einsum("nij,sj->nsi", frame, stars), mags, sd)
        for j in np.flatnonzero(ok & (seen.sum(-1) >= sd.min_stars)):
            chosen = kept[seen[j]]
            out[i + j, : len(chosen)] = chosen[np.argsort(mags[seen[j]], kind="stable")]
    return out
