"""The ``pads-simulation/1`` study schema (Sec. 3.2 closed-loop simulation; Tables 3-6, 3-7).

Every value of Table 3-6 is a key with the report's value as default, and every reading the
report leaves open [L] is a named key (signs of the constant errors, the limit-cycle profile, the
selection lead and margin, the Q unit reading and its scaling with the update interval, the
cumulative measure).  ``SimulationStudy.simulation_config()`` builds the library's
``SimulationConfig``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Literal, Union

from pydantic import Discriminator, Field, Tag, field_validator, model_validator

from pads_models.units import ARCSEC_PER_RAD, parse_quantity

from . import availability
from .common import IntBetween, Quantity, StrictModel, StudyHeader
from .hardware import AtMost, FlightSpec, GyroSpec, TrackerSpec, VehicleSpec

if TYPE_CHECKING:  # imported where used
    from pads_models.analyses import simulation as sim
    from pads_models.analyses.performance import MetricsConfig


MAX_RUNS = 10_000_000  # a Monte Carlo batch (the memory check judges the machine)


class RunSpec(StrictModel):
    """Monte Carlo set-up and scheduling (Sec. 2.3.6 levels; Sec. 3.2 update at 5 min)."""

    duration: Quantity("time", positive=True) = 7200.0
    runs: Annotated[int, Field(ge=1, le=MAX_RUNS)] = 20
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 1  # stored as a 64-bit integer
    chunk_runs: Annotated[int, Field(ge=1, le=10000)] = 50
    segment: Quantity("time", positive=True) = 86400.0  # simulated time a chunk holds at once
    level1_period: Quantity("time", positive=True) = 0.2
    update_interval: Quantity("time", positive=True) = 300.0
    decimation: Quantity("time", positive=True) = 10.0
    timeseries_runs: int | Literal["all"] = 5  # the first runs in timeseries.mcap
    signs: Literal["random", "positive"] = "random"

    @field_validator("timeseries_runs", mode="before")
    @classmethod
    def _timeseries_runs(cls, v):
        if v == "all":
            return v
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= MAX_RUNS:
            raise ValueError(f"expected a number of runs (0 to {MAX_RUNS}) or all")
        return v

    @model_validator(mode="after")
    def _schedule(self):
        from pads_models.analyses import simulation as sim

        sim.check_schedule(self.duration, self.level1_period, self.update_interval)
        return self


class StateSpec(StrictModel):
    """One extra filter state (``filter.states.NAME``): ``p0``, the initial sigma per component
    (an angle; a ratio, "100 ppm", for gyro_scale_factor; for a considered source a magnitude
    in the truth key's own terms, replacing the truth's); ``q``, an estimated state's
    random-walk density (angle / sqrt(time), e.g. "0.1 arcsec/sqrt(hr)"; for gyro_scale_factor
    a ratio read per sqrt(s)): Q = q^2 x the update interval, default 0."""

    p0: float | str | None = None
    q: float | str | None = None


def _state_value(name: str, key: str, value):
    from pads_models.units import UnitError

    kind = (
        ("ratio" if name == "gyro_scale_factor" else "angle")
        if key == "p0"
        else ("ratio" if name == "gyro_scale_factor" else "arw")
    )
    try:
        x = parse_quantity(value, kind)
    except UnitError as exc:
        raise ValueError(f"states.{name}.{key}: {exc}") from None
    if not x >= 0:
        raise ValueError(f"states.{name}.{key}: expected a non-negative value")
    return x


TUNED_KEYS = {  # filter keys a tuning sets: their FilterConfig fields
    "q_attitude": "q_attitude_rad2",
    "q_bias": "q_bias_rad2_per_s2",
    "r": "r_rad",
    "p0_attitude": "p0_attitude_rad",
    "p0_bias": "p0_bias_rad_per_s",
}


TREATMENT_WRITTEN = {  # filter keys of the treatment of the constants: their FilterConfig fields
    "estimate": "estimate",
    "consider": "consider",
    "states": "state_p0",
    "r_geometric": "r_geometric",
}


class FilterSpec(StrictModel):
    """Kalman filter tuning (Table 3-6 and the unit readings of report-reading.md Sec. 4.5).
    ``tuning``: ``derived`` (the default) sets Q, R and P0 from the hardware
    (``analyses.filter_tuning``), ``report`` keeps Table 3-6's; a value the study writes
    wins over both."""

    tuning: Literal["derived", "report"] = "derived"
    q_attitude: Annotated[float, Field(ge=0, le=1.0)] = 1.5e-12  # at most 1 rad^2
    q_attitude_units: Literal["half_angle", "rad2"] = "half_angle"
    q_bias: Annotated[float, Field(ge=0, le=1.0)] = 1e-16
    q_reference_interval: Quantity("time", positive=True) = 300.0
    q_scale_with_interval: bool = True
    r: AtMost(
        "angle",
        "1 deg",
        positive=True,
        what=" (a measurement noise: the SSU's field is 0.5 deg across)",
    ) = 1.0 / ARCSEC_PER_RAD
    r_geometric: bool = False
    p0_attitude: AtMost("angle", "180 deg", positive=True) = math.radians(0.114)
    p0_bias: AtMost("rate", "1 deg/s", positive=True, what=" (a gyro bias)") = (
        math.radians(0.05) / 3600
    )
    joseph: bool = True
    nis_limit: Annotated[float, Field(gt=0)] = 1e4
    residual_gate: float | Literal["none"] = 1e-6  # P(false alarm) of the NIS gate
    iterate_above: Quantity("angle", positive=True) = math.radians(0.1)
    reset_after: IntBetween(0, 1000, "number of rejections") = 3

    @field_validator("residual_gate", mode="before")
    @classmethod
    def _gate(cls, v):
        if isinstance(v, str) and v != "none":
            try:
                v = float(v)
            except ValueError:
                raise ValueError(f"expected a false-alarm probability or none, got {v!r}") from None
        if not isinstance(v, str) and not (isinstance(v, (int, float)) and 0 < v < 1):
            raise ValueError(
                f"expected a false-alarm probability between 0 and 1 (or none), got {v!r}"
            )
        return v

    estimate: list[str] = []  # filter_states.ESTIMATES: augmented calibration states
    consider: list[str] = []  # covariance.SOURCE_NAMES of constants (filter_states)
    states: dict[str, StateSpec] = {}

    @model_validator(mode="after")
    def _states(self):
        from pads_models.analyses import filter_states

        filter_states.check_names(self.estimate, self.consider, self.state_p0, self.state_q)
        return self

    @property
    def written(self) -> frozenset:
        """The FilterConfig fields of the tuning whose values the study writes (and those of
        its treatment of the constants, ``filter_tuning.TREATMENT_KEYS``)."""
        keys = {**TUNED_KEYS, **TREATMENT_WRITTEN}
        return frozenset(v for k, v in keys.items() if k in self.model_fields_set)

    @property
    def state_p0(self) -> dict:
        return {k: _state_value(k, "p0", v.p0) for k, v in self.states.items() if v.p0 is not None}

    @property
    def state_q(self) -> dict:
        return {k: _state_value(k, "q", v.q) for k, v in self.states.items() if v.q is not None}


class CumulativeSpec(StrictModel):
    power: Annotated[float, Field(ge=0)] = 1.0
    start: Quantity("time", minimum=0) = 0.0
    form: Literal["mean", "rms"] = "mean"


class MetricsSpec(StrictModel):
    """What the results are judged against: Sec. 2.2's 0.001 deg per axis (1 sigma) and
    0.002 deg/hr bias by default, and the threshold of the time-to-threshold metric."""

    attitude_requirement: Quantity("angle", positive=True) = math.radians(0.001)
    bias_requirement: Quantity("rate", positive=True) = math.radians(0.002) / 3600.0
    threshold: Quantity("angle", positive=True) = 10 / ARCSEC_PER_RAD
    steady_state_window: Quantity("time", positive=True) = 3600.0
    convergence_updates: Annotated[int, Field(ge=0, le=1_000_000)] = 6
    cumulative: CumulativeSpec = CumulativeSpec()

    def config(self) -> MetricsConfig:
        """The library's metrics configuration."""
        from pads_models.analyses.performance import MetricsConfig

        return MetricsConfig(
            threshold_rad=self.threshold,
            steady_state_window_s=self.steady_state_window,
            cumulative_power=self.cumulative.power,
            cumulative_start_s=self.cumulative.start,
            cumulative_form=self.cumulative.form,
            convergence_updates=self.convergence_updates,
        )


class SkySpec(availability.CatalogSpec):
    """The truth sky the tracker searches (acquisition): a catalogue (``source``: bright,
    table-3-5, a file, or none for no sky) to ``mag_limit``, in the magnitudes of
    ``magnitude``."""

    source: str = "bright"
    mag_limit: Quantity("magnitude") = 6.0


class SelectedCatalogSpec(availability.CatalogSpec):
    """``environment.catalog: {source: select}``: the on-board catalogue chosen for the
    study's own orbit, start and duration, tracker field, mount and exclusions by the
    availability analysis' selection (``pads availability --select-catalog``): from the
    stars of ``from`` (bright, table-3-5 or a file) brighter than ``mag_limit``, at most
    ``max_stars``, keeping three separated stars (and up to ``target_available``) available
    at the epochs every ``step`` of the run, leaving out the stars whose mean chance of a
    wrong-star lock against ``environment.sky`` exceeds ``max_wrong_lock``."""

    source: Literal["select"]
    from_: str = Field("bright", alias="from")
    max_stars: Annotated[int, Field(ge=3)] = availability.SelectionSpec().max_stars
    target_available: Annotated[int, Field(ge=1)] = availability.SelectionSpec().target_available
    max_wrong_lock: Annotated[float, Field(ge=0, le=1)] = (
        availability.SelectionSpec().max_wrong_lock
    )
    step: Quantity("time", positive=True) = 60.0

    @field_validator("from_")
    @classmethod
    def _from(cls, v):
        if v == "select":
            raise ValueError("expected the catalogue to select from (bright, table-3-5, a file)")
        return v

    def candidates(self) -> availability.CatalogSpec:
        """The catalogue the stars are chosen from, as a ``CatalogSpec``."""
        return availability.CatalogSpec(
            source=self.from_,
            magnitude=self.magnitude,
            mag_limit=self.mag_limit,
            color_coefficient=self.color_coefficient,
            instrument_offset=self.instrument_offset,
        )


def _catalog_tag(value):
    source = value.get("source") if isinstance(value, dict) else getattr(value, "source", None)
    return "select" if source == "select" else "catalog"


Catalog = Annotated[
    Union[
        Annotated[availability.CatalogSpec, Tag("catalog")],
        Annotated[SelectedCatalogSpec, Tag("select")],
    ],
    Discriminator(_catalog_tag),
]


class EnvironmentSpec(StrictModel):
    """Orbit, date, catalogue and exclusion rules, as in a ``pads-availability/1`` study,
    and the truth sky.  The report's simulation: geosynchronous, Table 3-5 as both truth and
    on-board catalogue; ``catalog: {source: select}`` chooses one for the orbit.  Updates
    without a star available (nominal attitude) are skipped, propagation only, when no run
    of them lasts longer than ``max_star_gap`` (three of Table 3-6's 5-min intervals);
    a longer one refuses the study."""

    orbit: availability.Orbit = availability.GeoOrbit(type="geo")
    start: availability.UtcDate | None = None  # default: J2000.0, or a TLE's own epoch
    catalog: Catalog = availability.CatalogSpec(source="table-3-5")
    sky: SkySpec = SkySpec()
    exclusions: availability.Exclusions = availability.Exclusions()
    aberration: Literal["earth_and_orbit", "orbit", "none"] = "earth_and_orbit"
    max_star_gap: Quantity("time", minimum=0) = 900.0

    @field_validator("sky", mode="before")
    @classmethod
    def _no_sky(cls, v):
        if isinstance(v, str) and v != "none":
            raise ValueError(
                f"expected a mapping ({{source: bright, mag_limit: 6.0}}) or none, got {v!r}"
            )
        return {"source": "none"} if v == "none" else v


class SimulationStudy(StudyHeader):
    """A ``pads-simulation/1`` study file."""

    run: RunSpec = Field(default_factory=RunSpec)
    environment: EnvironmentSpec = EnvironmentSpec()
    vehicle: VehicleSpec = VehicleSpec()
    gyro: GyroSpec = GyroSpec()
    tracker: TrackerSpec = TrackerSpec()
    filter: FilterSpec = FilterSpec()
    flight: FlightSpec = FlightSpec()
    metrics: MetricsSpec = MetricsSpec()

    def simulation_config(self) -> sim.SimulationConfig:
        """The library configuration of the validated sections, its filter tuned
        (``filter.tuning``; ``filter_tuning()`` says how)."""
        return self._tuned()[0]

    def filter_tuning(self):
        """How the filter's Q, R and P0 were set (``filter_tuning.FilterTuning``)."""
        return self._tuned()[1]

    def _tuned(self):
        from pads_models.analyses import filter_tuning

        filt = self.filter
        return filter_tuning.tuned(
            self._report_config(), filt.tuning, filt.written, "tuning" in filt.model_fields_set
        )

    def _report_config(self) -> sim.SimulationConfig:
        """The library configuration with the filter values as written (Table 3-6's where
        the study writes none)."""
        from pads_models.analyses import simulation as sim
        from pads_models.ground.tracker_geometry import tracker_mount

        run, vehicle, gyro = self.run, self.vehicle, self.gyro
        tracker, filt = self.tracker, self.filter
        ind = tracker.inductosyn
        q_att = filt.q_attitude * (4.0 if filt.q_attitude_units == "half_angle" else 1.0)
        C = tracker_mount(tracker.boresight, tracker.outer_axis)
        return sim.SimulationConfig(
            duration_s=run.duration,
            level1_s=run.level1_period,
            update_interval_s=run.update_interval,
            decimation_s=run.decimation,
            signs=run.signs,
            initial_attitude_error_rad=tuple(vehicle.initial_attitude_error),
            limit_cycle_rate_rad_per_s=vehicle.limit_cycle_rate,
            limit_cycle_amplitude_rad=vehicle.limit_cycle_amplitude,
            gyro=sim.GyroConfig(
                axes=tuple(map(tuple, gyro.axes)),
                pulse_weight_rad=gyro.pulse_weight,
                arw_rad_per_sqrt_s=gyro.arw_rad_per_sqrt_s,
                bias_rad_per_s=gyro.bias,
                ramp_rad_per_s2=gyro.ramp,
                rrw_rad_per_s_per_sqrt_s=gyro.rate_random_walk,
                scale_factor=gyro.scale_factor,
                misalignment_rad=gyro.misalignment,
            ),
            tracker=sim.TrackerConfig(
                type=tracker.type,
                strapdown=tracker.strapdown.config(C),
                C_tracker_from_pads=tuple(map(tuple, C)),
                outer_limit_rad=tracker.outer_limit,
                inner_limit_rad=tracker.inner_limit,
                slew_rate_rad_per_s=tracker.slew_rate,
                search=tracker.search.config(),
                selection_lead_s=tracker.selection_lead,
                selection_margin_rad=tracker.selection_margin,
                sensor_bias_rad=tracker.sensor_bias,
                sensor_noise_rad=tracker.sensor_noise,
                sensor_noise_model=tracker.noise_model,
                perpendicularity_rad=tracker.perpendicularity,
                runout_rad=tracker.runout,
                harmonics_rad=ind.amplitudes_rad(),
                readout_noise_rad=ind.noise,
                encoder_bits=ind.encoder_bits,
                track_error_rad=tracker.track_error,
                linear_range_rad=tracker.linear_range,
                adc_bits=tracker.adc_bits,
                misalignment_rad=tuple(tracker.misalignment),
            ),
            filter=sim.FilterConfig(
                q_attitude_rad2=q_att,
                q_bias_rad2_per_s2=filt.q_bias,
                q_reference_interval_s=filt.q_reference_interval,
                q_scale_with_interval=filt.q_scale_with_interval,
                r_rad=filt.r,
                r_geometric=filt.r_geometric,
                p0_attitude_rad=filt.p0_attitude,
                p0_bias_rad_per_s=filt.p0_bias,
                joseph=filt.joseph,
                nis_limit=filt.nis_limit,
                residual_gate=None if filt.residual_gate == "none" else float(filt.residual_gate),
                iterate_above_rad=filt.iterate_above,
                reset_after=filt.reset_after,
                estimate=tuple(filt.estimate),
                consider=tuple(filt.consider),
                state_p0=tuple(filt.state_p0.items()),
                state_q=tuple(filt.state_q.items()),
            ),
            flight=self.flight.config(),
        )

    @model_validator(mode="after")
    def _strapdown_frames(self):
        from pads_models.analyses import simulation as sim

        if self.tracker.type == "strapdown":
            sd = self.tracker.strapdown
            try:
                sim.check_frames(
                    self.run.update_interval, sd.config(((1, 0, 0), (0, 1, 0), (0, 0, 1)))
                )
            except ValueError as exc:
                raise ValueError(f"run.update_interval: {exc}") from None
        return self

    @model_validator(mode="after")
    def _considered_sources_are_on(self):
        from pads_models import sources

        for name in self.filter.consider:
            source = sources.BY_NAME.get(name)
            if source and source.study_magnitude(self) == 0 and name not in self.filter.state_p0:
                raise ValueError(
                    f"filter.consider: {name} is off in the truth (magnitude 0); "
                    f"give its magnitude as filter.states.{name}.p0"
                )
        return self
