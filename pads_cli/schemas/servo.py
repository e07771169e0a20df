"""The ``pads-servo/1`` study schema (report Section 3.3, the gimbal servo) and its
conversion to the library's parameter objects.

Sections: ``loop`` (the Sec. 3.3.1 loop elements the report leaves open), ``simulation``
(time step and limit-cycle detection), ``tables`` (Tables 3-8/3-9: inertia, friction,
limit-cycle rate, the wn list and one case per KT with its KR), ``anomalies`` (Sec. 3.3.2
leakage, ripple and spikes), ``bending`` (the two-inertia model and the rate-loop filter
options) and ``synthesis`` (Sec. 3.3.3: constants per gimbal, circuit limits, objective).
Quantities carry units; the report's ft-lb, ft-lb-s^2 and V are accepted.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, BeforeValidator, Field, field_validator, model_validator

from pads_models.servo import LoopModel, Simulation
from pads_models.servo_bending import BendingCase, BendingModel, FilterSection
from pads_models.servo_synthesis import OBJECTIVES, Constants, Limits, Scenarios

from .common import Identifier, Quantity, StrictModel, StudyHeader

PositiveInt = Annotated[int, Field(ge=1)]
Ratio = Annotated[float, Field(gt=0)]


def _lead_ratio(value):
    """'ideal' (an ideal lead, ratio infinite) or a number above 1."""
    if value == "ideal":
        return math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 1:
        raise ValueError(f"expected 'ideal' or a lead ratio above 1, got {value!r}")
    return float(value)


LeadRatio = Annotated[float, BeforeValidator(_lead_ratio)]


def NonEmpty(item, what: str):
    """A list of ``item`` with at least one entry."""
    def check(items):
        if not items:
            raise ValueError(f"expected at least one {what}, got an empty list")
        return items
    return Annotated[list[item], AfterValidator(check)]


class Loop(StrictModel):
    sensor_bandwidth: Quantity("angular_frequency", positive=True) = \
        LoopModel.sensor_bandwidth_rad_s
    sensor_lags: Annotated[int, Field(ge=0, le=4)] = 2
    lead_ratio: LeadRatio = 1.5
    rate_filter: Quantity("angular_frequency", positive=True) = 3000.0
    breakaway_ratio: Annotated[float, Field(ge=1)] = 1.0

    def model(self, lead_ratio: float | None = None) -> LoopModel:
        return LoopModel(self.sensor_bandwidth, self.sensor_lags,
                         self.lead_ratio if lead_ratio is None else lead_ratio,
                         self.rate_filter, self.breakaway_ratio)


class SimulationSettings(StrictModel):
    time_step: Quantity("time", minimum=1e-6, maximum=1e-3) = 2e-5
    sample: Quantity("time", positive=True) = 1e-3
    min_duration: Quantity("time", positive=True) = 8.0
    window: Quantity("time", positive=True) = 3.0
    limit_cycle_threshold: Quantity("angle", positive=True) = Simulation.limit_cycle_threshold_rad
    divergence: Quantity("angle", positive=True) = Simulation.divergence_rad
    max_duration: Quantity("time", positive=True) = Simulation.max_duration_s

    def settings(self) -> Simulation:
        return Simulation(self.time_step, self.sample, self.min_duration, self.window,
                          self.limit_cycle_threshold, self.divergence, self.max_duration)

    @field_validator("window")
    @classmethod
    def _window_fits(cls, window, info):
        minimum = info.data.get("min_duration")
        if minimum is not None and window >= minimum:
            raise ValueError("expected a window shorter than min_duration")
        return window


LimitCycleLabel = Literal["none", "unstable"] | Annotated[float, Field(gt=0)]


class Reported(StrictModel):
    """The report's printed columns, shown beside the computed ones."""

    transient_arcsec: list[Annotated[float, Field(gt=0)]] = Field(default_factory=list)
    limit_cycle: list[LimitCycleLabel] = Field(default_factory=list)


class TableCase(StrictModel):
    id: str
    rate_gain: Quantity("torque_per_rate", positive=True)
    lead_time_constant: Quantity("time", positive=True) | None = None   # None: KR = I/KT
    reported: Reported = Reported()


class Tables(StrictModel):
    inertia: Quantity("inertia", positive=True)
    coulomb_friction: Quantity("torque", positive=True)
    limit_cycle_rate: Quantity("rate", positive=True)
    damping_ratio: Annotated[float, Field(gt=0, lt=2)] = 0.5
    natural_frequencies: NonEmpty(Quantity("angular_frequency", positive=True),
                                  "natural frequency")
    cases: NonEmpty(TableCase, "table case")

    @field_validator("cases")
    @classmethod
    def _unique(cls, cases):
        ids = [c.id for c in cases]
        if len(set(ids)) != len(ids):
            raise ValueError("expected unique table ids")
        return cases


class Leakage(StrictModel):
    rate_gain: Quantity("torque_per_rate", positive=True)
    natural_frequency: Quantity("angular_frequency", positive=True)
    leakages: NonEmpty(Quantity("torque_per_angle", positive=True), "leakage gain")
    duration: Quantity("time", positive=True) = 4.0


class RippleSettings(StrictModel):
    quadrant: Quantity("angle", positive=True)
    frequency: Quantity("angular_frequency", positive=True)
    loop_gain: Quantity("angular_frequency", positive=True) = 50.0
    filter: Quantity("angular_frequency", positive=True) = 3000.0
    filter_order: PositiveInt = 3
    reported: str = ""            # what the report prints, shown beside the result


class SpikeSettings(StrictModel):
    slew_rate: Quantity("rate", positive=True)
    steady_rate: Quantity("rate", positive=True)
    rate_gain: Quantity("torque_per_rate", positive=True)
    inertia: Quantity("inertia", positive=True)
    net_torque: Quantity("torque", positive=True)
    filter: Quantity("angular_frequency", positive=True) = 3000.0
    filter_poles: PositiveInt = 2
    reported: str = ""


class Anomalies(StrictModel):
    leakage: Leakage
    ripple: RippleSettings
    spikes: SpikeSettings


class Filter(StrictModel):
    kind: Literal["butterworth", "second_order", "first_order"]
    frequency: Quantity("angular_frequency", positive=True)
    order: Annotated[int, Field(ge=1, le=8)] = 1
    damping: Annotated[float, Field(gt=0)] = 0.5
    count: PositiveInt = 1

    def section(self) -> FilterSection:
        return FilterSection(self.kind, self.frequency, self.order, self.damping, self.count)


Gimbal = Literal["inner", "outer"]


class BendingOption(StrictModel):
    id: Identifier
    gimbal: Gimbal = "inner"
    bandwidth: Quantity("angular_frequency", positive=True)
    filters: list[Filter] = Field(default_factory=list)
    note: str = ""

    def case(self) -> BendingCase:
        return BendingCase(self.id, self.gimbal, self.bandwidth,
                           tuple(f.section() for f in self.filters))


class Bending(StrictModel):
    housing_inertia: Quantity("inertia", positive=True)
    telescope_inertia: Quantity("inertia", positive=True)
    stiffness: Quantity("torque_per_angle", positive=True)
    damping_ratio: Annotated[float, Field(gt=0, lt=1)] = 0.003
    marginal_db: Annotated[float, Field(gt=0)] = 3.0
    cases: NonEmpty(BendingOption, "rate-loop configuration")
    reported: str = ""

    def model(self) -> BendingModel:
        return BendingModel(self.housing_inertia, self.telescope_inertia, self.stiffness,
                            self.damping_ratio)


class SynthesisGimbal(StrictModel):
    inertia: Quantity("inertia", positive=True)


class SynthesisLimits(StrictModel):
    limiter_min: Quantity("voltage", positive=True) = Limits.limiter_min_V
    limiter_max: Quantity("voltage", positive=True) = Limits.limiter_max_V
    tach_max: Quantity("voltage", positive=True) = Limits.tach_max_V
    tach_min: Quantity("voltage", positive=True) = Limits.tach_min_V
    amplifier_input_max: Quantity("voltage", positive=True) = Limits.amplifier_input_max_V
    gain_min: Ratio = Limits.gain_min
    gain_max: Ratio = Limits.gain_max
    bandwidth_max: Quantity("angular_frequency", positive=True) = Limits.bandwidth_max_rad_s
    natural_frequency_min: Quantity("angular_frequency", positive=True) = \
        Limits.natural_frequency_min_rad_s
    natural_frequency_max: Quantity("angular_frequency", positive=True) = \
        Limits.natural_frequency_max_rad_s
    phase_margin_min: Quantity("angle", positive=True, maximum=math.pi / 2) = \
        math.radians(Limits.phase_margin_min_deg)
    transient_max: Quantity("angle", positive=True) = Limits.transient_max_rad

    def limits(self) -> Limits:
        return Limits(self.limiter_min, self.limiter_max, self.tach_max, self.tach_min,
                      self.amplifier_input_max, self.gain_min, self.gain_max,
                      self.bandwidth_max, self.natural_frequency_min,
                      self.natural_frequency_max, math.degrees(self.phase_margin_min),
                      self.transient_max)


class Verification(StrictModel):
    slew_angle: Quantity("angle", positive=True) = Scenarios.slew_angle_rad
    track_step: Quantity("angle", positive=True) = Scenarios.track_step_rad


class Synthesis(StrictModel):
    objective: Literal[tuple(OBJECTIVES)] = "dynamic_range"  # type: ignore[valid-type]
    lead_ratio: LeadRatio = math.inf
    rate_limit_reading: Literal["proportional_path", "pi_output"] = "proportional_path"
    amplifier_gain: Quantity("voltage_gain", positive=True)
    motor_constant: Quantity("torque_per_voltage", positive=True)
    rate_loop_bandwidth: Quantity("angular_frequency", positive=True)
    track_rate_limit: Quantity("rate", positive=True)
    slew_rate_limit: Quantity("rate", positive=True)
    sensor_scale: Quantity("voltage_per_angle", positive=True)
    natural_frequency: Quantity("angular_frequency", positive=True)
    coulomb_friction: Quantity("torque", positive=True)
    limit_cycle_rate: Quantity("rate", positive=True)
    rate_filters: list[Filter] = Field(default_factory=list)
    gimbals: dict[Gimbal, SynthesisGimbal]
    limits: SynthesisLimits = SynthesisLimits()
    verification: Verification = Verification()

    def constants(self, gimbal: str) -> Constants:
        return Constants(self.gimbals[gimbal].inertia, self.amplifier_gain,
                         self.motor_constant, self.rate_loop_bandwidth, self.track_rate_limit,
                         self.slew_rate_limit, self.sensor_scale, self.natural_frequency,
                         self.coulomb_friction, self.limit_cycle_rate,
                         self.rate_limit_reading)

    def filters(self) -> tuple[FilterSection, ...]:
        return tuple(f.section() for f in self.rate_filters)


class ServoStudy(StudyHeader):
    """A ``pads-servo/1`` study file."""

    loop: Loop = Loop()
    simulation: SimulationSettings = SimulationSettings()
    tables: Tables
    anomalies: Anomalies
    bending: Bending
    synthesis: Synthesis

    @model_validator(mode="after")
    def _lead_is_proper(self):
        if self.loop.sensor_lags == 0 and (math.isinf(self.loop.lead_ratio)
                                           or math.isinf(self.synthesis.lead_ratio)):
            raise ValueError("an ideal lead needs at least one sensor lag (loop.sensor_lags) "
                             "to be realisable; give a lead ratio")
        return self
