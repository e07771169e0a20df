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

from pydantic import (
    AfterValidator,
    Field,
    PlainValidator,
    field_validator,
    model_validator,
)

from pads_models.analyses.servo.bending import BendingCase, BendingModel, FilterSection
from pads_models.analyses.servo.loop import LoopModel, Simulation
from pads_models.analyses.servo.synthesis import OBJECTIVES, Constants, Limits, Scenarios

from .common import (
    Between,
    Identifier,
    IntBetween,
    Quantity,
    StrictModel,
    StudyHeader,
    located_error,
)
from .hardware import FREQUENCY, Frequency, Inertia, Ranged, Rate, Torque

PositiveInt = Annotated[int, Field(ge=1)]

# --------------------------------------------------------------------------- ranges
#
# Physically motivated, deliberately generous ranges (many orders of magnitude around the
# report's values): what lies outside is a typing slip or an absurd machine, and would only
# crash or hang the numerics (singular filters, overflowing polynomials, endless runs).

MAX_FILTER_ORDER = 8  # per filter section (a Butterworth, a ripple roll-off)
MAX_FILTER_POLES = 16  # in all, over one list of rate-loop filters
MAX_DURATION_S = 3600.0  # simulated time of one friction run
MAX_NATURAL_FREQUENCIES = 20  # one simulated case per table and frequency
MAX_TABLE_CASES = 10
MAX_LEAKAGES = 10
MAX_BENDING_CASES = 20
MIN_WINDOW_SAMPLES = 10  # a limit-cycle window holds at least this many


RateGain = Ranged("torque_per_rate", 1e-4, 1e6, "ft-lb/(rad/s)", "the report's KT: 10 and 50")
Voltage = Ranged("voltage", 1e-6, 1e3, "V", "op-amp circuits: 10 mV to 10 V")
DampingRatio = Between(0.01, 2.0, "damping ratio")
FilterOrder = IntBetween(1, MAX_FILTER_ORDER, "filter order")


def _lead_ratio(value):
    """'ideal' (an ideal lead, ratio infinite) or a number above 1, at most 1000."""
    if value == "ideal":
        return math.inf
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not (value > 1 and math.isfinite(value))
    ):
        raise ValueError(f"expected 'ideal' or a lead ratio above 1, got {value!r}")
    if value > 1000:
        raise ValueError(
            f"expected 'ideal' or a lead ratio of at most 1000 (a lead network "
            f"of ratio 1000 is already ideal over the loop's band), got {value!r}"
        )
    return float(value)


# a plain validator: 'ideal' is infinite, which the models' finite-number check would refuse
LeadRatio = Annotated[float, PlainValidator(_lead_ratio)]


def NonEmpty(item, what: str, most: int | None = None, why: str = ""):
    """A list of ``item`` with at least one entry (and at most ``most``)."""

    def check(items):
        if not items:
            raise ValueError(f"expected at least one {what}, got an empty list")
        if most is not None and len(items) > most:
            raise ValueError(
                f"expected at most {most} entries{f' ({why})' if why else ''}, got {len(items)}"
            )
        return items

    return Annotated[list[item], AfterValidator(check)]


class Loop(StrictModel):
    sensor_bandwidth: Frequency = LoopModel.sensor_bandwidth_rad_per_s
    sensor_lags: Annotated[int, Field(ge=0, le=4)] = 2
    lead_ratio: LeadRatio = 1.5
    rate_filter: Frequency = 3000.0
    breakaway_ratio: Between(
        1.0, 10.0, "breakaway ratio Ts/Tc", "static friction up to ten times the Coulomb level"
    ) = 1.0

    def model(self, lead_ratio: float | None = None) -> LoopModel:
        return LoopModel(
            self.sensor_bandwidth,
            self.sensor_lags,
            self.lead_ratio if lead_ratio is None else lead_ratio,
            self.rate_filter,
            self.breakaway_ratio,
        )


class SimulationSettings(StrictModel):
    time_step: Quantity("time", minimum=1e-6, maximum=1e-3) = 2e-5
    sample: Ranged("time", 1e-6, 1.0, "s", "the recorded histories") = 1e-3
    min_duration: Ranged("time", 1e-3, MAX_DURATION_S, "s") = 8.0
    window: Quantity("time", positive=True) = 3.0
    limit_cycle_threshold: Ranged("angle", 1e-6, 3600.0, "arcsec") = (
        Simulation.limit_cycle_threshold_rad
    )
    divergence: Ranged("angle", 1e-3, 180.0 * 3600.0, "arcsec", "up to 180 deg") = (
        Simulation.divergence_rad
    )
    max_duration: Ranged("time", 1e-3, MAX_DURATION_S, "s", "the loops settle in seconds") = (
        Simulation.max_duration_s
    )

    def settings(self) -> Simulation:
        return Simulation(
            self.time_step,
            self.sample,
            self.min_duration,
            self.window,
            self.limit_cycle_threshold,
            self.divergence,
            self.max_duration,
        )

    @field_validator("window")
    @classmethod
    def _window_fits(cls, window, info):
        minimum = info.data.get("min_duration")
        if minimum is not None and window >= minimum:
            raise ValueError("expected a window shorter than min_duration")
        sample = info.data.get("sample")
        if sample is not None and window < MIN_WINDOW_SAMPLES * sample:
            raise ValueError(
                f"expected a window of at least {MIN_WINDOW_SAMPLES} samples "
                f"({MIN_WINDOW_SAMPLES} x simulation.sample = "
                f"{MIN_WINDOW_SAMPLES * sample:g} s), got {window:g} s"
            )
        return window

    @model_validator(mode="after")
    def _ordered(self):
        if self.min_duration > self.max_duration:
            raise located_error(
                "simulation",
                ("min_duration",),
                f"expected at most simulation.max_duration "
                f"({self.max_duration:g} s), got {self.min_duration:g} s",
                self.min_duration,
            )
        if self.limit_cycle_threshold >= self.divergence:
            raise located_error(
                "simulation",
                ("limit_cycle_threshold",),
                "expected a threshold below simulation.divergence",
                self.limit_cycle_threshold,
            )
        return self


LimitCycleLabel = Literal["none", "unstable"] | Annotated[float, Field(gt=0)]


class Reported(StrictModel):
    """The report's printed columns, shown beside the computed ones."""

    transient_arcsec: list[Annotated[float, Field(gt=0)]] = Field(default_factory=list)
    limit_cycle: list[LimitCycleLabel] = Field(default_factory=list)


class TableCase(StrictModel):
    id: str
    rate_gain: RateGain
    lead_time_constant: (
        Ranged("time", 1e-7, 1e3, "s", "a lead zero between 1e-3 and 1e7 rad/s") | None
    ) = None
    #                                                             None: KR = I/KT
    reported: Reported = Reported()


class Tables(StrictModel):
    inertia: Inertia
    coulomb_friction: Torque
    limit_cycle_rate: Rate
    damping_ratio: Annotated[DampingRatio, Field(lt=2)] = 0.5
    natural_frequencies: NonEmpty(
        Frequency,
        "natural frequency",
        MAX_NATURAL_FREQUENCIES,
        "each is a simulated case of every table",
    )
    cases: NonEmpty(TableCase, "table case", MAX_TABLE_CASES)

    @field_validator("cases")
    @classmethod
    def _unique(cls, cases):
        ids = [c.id for c in cases]
        if len(set(ids)) != len(ids):
            raise ValueError("expected unique table ids")
        return cases


class Leakage(StrictModel):
    rate_gain: RateGain
    natural_frequency: Frequency
    leakages: NonEmpty(
        Ranged("torque_per_angle", 1e-6, 1e6, "ft-lb/rad", "the report's: 0.01 to 1"),
        "leakage gain",
        MAX_LEAKAGES,
    )
    duration: Ranged("time", 1e-3, MAX_DURATION_S, "s") = 4.0


class RippleSettings(StrictModel):
    quadrant: Ranged("angle", 1e-3, 90.0 * 3600.0, "arcsec", "up to 90 deg")
    frequency: Frequency
    loop_gain: Frequency = 50.0
    filter: Frequency = 3000.0
    filter_order: FilterOrder = 3
    reported: str = ""  # what the report prints, shown beside the result


class SpikeSettings(StrictModel):
    slew_rate: Rate
    steady_rate: Rate
    rate_gain: RateGain
    inertia: Inertia
    net_torque: Torque
    filter: Frequency = 3000.0
    filter_poles: IntBetween(1, MAX_FILTER_ORDER, "number of filter poles") = 2
    reported: str = ""


class Anomalies(StrictModel):
    leakage: Leakage
    ripple: RippleSettings
    spikes: SpikeSettings


class Filter(StrictModel):
    kind: Literal["butterworth", "second_order", "first_order"]
    frequency: Frequency
    order: FilterOrder = 1
    damping: Between(1e-3, 10.0, "damping ratio") = 0.5
    count: IntBetween(1, MAX_FILTER_ORDER, "count", "repeated sections") = 1

    @property
    def poles(self) -> int:
        per = {"butterworth": self.order, "second_order": 2, "first_order": 1}[self.kind]
        return per * self.count

    def section(self) -> FilterSection:
        return FilterSection(self.kind, self.frequency, self.order, self.damping, self.count)


def _few_poles(filters):
    poles = sum(f.poles for f in filters)
    if poles > MAX_FILTER_POLES:
        raise ValueError(
            f"expected at most {MAX_FILTER_POLES} filter poles in all (order x "
            f"count summed over the list; the report's sharpest set has 8), "
            f"got {poles}"
        )
    return filters


Filters = Annotated[list[Filter], AfterValidator(_few_poles)]
Gimbal = Literal["inner", "outer"]


class BendingOption(StrictModel):
    id: Identifier
    gimbal: Gimbal = "inner"
    bandwidth: Frequency
    filters: Filters = Field(default_factory=list)
    note: str = ""

    def case(self) -> BendingCase:
        return BendingCase(
            self.id, self.gimbal, self.bandwidth, tuple(f.section() for f in self.filters)
        )


class Bending(StrictModel):
    housing_inertia: Inertia
    telescope_inertia: Inertia
    stiffness: Ranged("torque_per_angle", 1.0, 1e10, "ft-lb/rad", "the report's: 45000")
    damping_ratio: Between(1e-5, 0.99, "damping ratio", "structural damping") = 0.003
    marginal_db: Between(0.01, 40.0, "marginal band in dB") = 3.0
    cases: NonEmpty(BendingOption, "rate-loop configuration", MAX_BENDING_CASES)
    reported: str = ""

    def model(self) -> BendingModel:
        return BendingModel(
            self.housing_inertia, self.telescope_inertia, self.stiffness, self.damping_ratio
        )

    @model_validator(mode="after")
    def _resonances_in_range(self):
        model = self.model()
        low, high, unit = FREQUENCY
        for name, w in (
            ("zero", model.zero_rad_per_s),
            ("inner pole", model.inner_pole_rad_per_s),
            ("outer pole", model.outer_pole_rad_per_s),
        ):
            if not low <= w <= high:
                raise located_error(
                    "bending",
                    ("stiffness",),
                    f"the bending {name} sqrt(stiffness/inertia) is {w:.3g} "
                    f"{unit}, expected between {low:g} and {high:g} {unit} "
                    f"(with bending.housing_inertia and telescope_inertia)",
                    self.stiffness,
                )
        return self


class SynthesisGimbal(StrictModel):
    inertia: Inertia


GainLimit = Between(1e-9, 1e9, "gain limit", "the report's range: 0.01 to 1000")


class SynthesisLimits(StrictModel):
    limiter_min: Voltage = Limits.limiter_min_V
    limiter_max: Voltage = Limits.limiter_max_V
    tach_max: Voltage = Limits.tach_max_V
    tach_min: Voltage = Limits.tach_min_V
    amplifier_input_max: Voltage = Limits.amplifier_input_max_V
    gain_min: Annotated[GainLimit, Field(gt=0)] = Limits.gain_min
    gain_max: Annotated[GainLimit, Field(gt=0)] = Limits.gain_max
    bandwidth_max: Frequency = Limits.bandwidth_max_rad_per_s
    natural_frequency_min: Frequency = Limits.natural_frequency_min_rad_per_s
    natural_frequency_max: Frequency = Limits.natural_frequency_max_rad_per_s
    phase_margin_min: Quantity("angle", positive=True, maximum=math.pi / 2) = math.radians(
        Limits.phase_margin_min_deg
    )
    transient_max: Ranged("angle", 1e-3, 180.0 * 3600.0, "arcsec", "up to 180 deg") = (
        Limits.transient_max_rad
    )

    def limits(self) -> Limits:
        return Limits(
            self.limiter_min,
            self.limiter_max,
            self.tach_max,
            self.tach_min,
            self.amplifier_input_max,
            self.gain_min,
            self.gain_max,
            self.bandwidth_max,
            self.natural_frequency_min,
            self.natural_frequency_max,
            math.degrees(self.phase_margin_min),
            self.transient_max,
        )


class Verification(StrictModel):
    slew_angle: Ranged("angle", 1e-3, 180.0 * 3600.0, "arcsec", "up to 180 deg") = (
        Scenarios.slew_angle_rad
    )
    track_step: Ranged("angle", 1e-3, 90.0 * 3600.0, "arcsec", "up to 90 deg") = (
        Scenarios.track_step_rad
    )


class Synthesis(StrictModel):
    objective: Literal[tuple(OBJECTIVES)] = "dynamic_range"  # type: ignore[valid-type]
    lead_ratio: LeadRatio = math.inf
    rate_limit_reading: Literal["proportional_path", "pi_output"] = "proportional_path"
    amplifier_gain: Ranged("voltage_gain", 1e-6, 1e6, "V/V", "the report's KA: 4")
    motor_constant: Ranged("torque_per_voltage", 1e-6, 1e4, "ft-lb/V", "the report's Km: 0.0312")
    rate_loop_bandwidth: Frequency
    track_rate_limit: Rate
    slew_rate_limit: Rate
    sensor_scale: Ranged("voltage_per_angle", 1e-3, 1e9, "V/rad", "the report's Ks: 1375")
    natural_frequency: Frequency
    coulomb_friction: Torque
    limit_cycle_rate: Rate
    rate_filters: Filters = Field(default_factory=list)
    gimbals: dict[Gimbal, SynthesisGimbal]
    limits: SynthesisLimits = SynthesisLimits()
    verification: Verification = Verification()

    def constants(self, gimbal: str) -> Constants:
        return Constants(
            self.gimbals[gimbal].inertia,
            self.amplifier_gain,
            self.motor_constant,
            self.rate_loop_bandwidth,
            self.track_rate_limit,
            self.slew_rate_limit,
            self.sensor_scale,
            self.natural_frequency,
            self.coulomb_friction,
            self.limit_cycle_rate,
            self.rate_limit_reading,
        )

    def filters(self) -> tuple[FilterSection, ...]:
        return tuple(f.section() for f in self.rate_filters)


class Requirements(StrictModel):
    """What each synthesised gimbal must achieve (``pads servo-design --strict`` exits 1
    when one is not): a linear phase margin of at least ``phase_margin_min``, a simulated
    friction-reversal peak of at most ``transient_max``, and, with ``no_limit_cycle``, no
    limit cycle after it.  Unstated keys are not checked."""

    phase_margin_min: Quantity("angle", positive=True, maximum=math.pi / 2) | None = None
    transient_max: Ranged("angle", 1e-3, 180.0 * 3600.0, "arcsec", "up to 180 deg") | None = None
    no_limit_cycle: bool = False


class ServoStudy(StudyHeader):
    """A ``pads-servo/1`` study file."""

    requirements: Requirements = Requirements()
    loop: Loop = Loop()
    simulation: SimulationSettings = SimulationSettings()
    tables: Tables
    anomalies: Anomalies
    bending: Bending
    synthesis: Synthesis

    @model_validator(mode="after")
    def _lead_is_proper(self):
        if self.loop.sensor_lags == 0 and (
            math.isinf(self.loop.lead_ratio) or math.isinf(self.synthesis.lead_ratio)
        ):
            raise ValueError(
                "an ideal lead needs at least one sensor lag (loop.sensor_lags) "
                "to be realisable; give a lead ratio"
            )
        return self

    @model_validator(mode="after")
    def _leakage_run_fits(self):
        duration, most = self.anomalies.leakage.duration, self.simulation.max_duration
        if duration > most:
            raise located_error(
                "servo",
                ("anomalies", "leakage", "duration"),
                f"expected at most simulation.max_duration ({most:g} s), got {duration:g} s",
                duration,
            )
        return self
