"""The quantities and sections a system shares with the studies of other kinds, kept apart
from those kinds' schemas so that reading a system imports none of them: the gimbal servo's
quantities (Sec. 3.3; a system's ``gimbal`` section, a ``pads-servo/1`` study), the flight
processor (Sec. 2.3.5; a system's ``processor``, a ``pads-flight-software/1`` study) and the
vehicle, gyro, star tracker and flight arithmetic (Table 3-6; a system's ``vehicle``,
``gyro``, ``tracker`` and ``flight``, a ``pads-simulation/1`` study's), the tracker on the
field and mount of ``schemas.tracker`` (a ``pads-availability/1`` study's tracker)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Literal

from pydantic import AfterValidator, Field, field_validator, model_validator

from pads_models.units import ARCSEC_PER_RAD, KIND_NAMES, UNITS, convert, parse_quantity

from . import tracker
from .common import Between, IntBetween, Quantity, StrictModel, article

if TYPE_CHECKING:
    from pads_models.analyses import simulation as sim
    from pads_models.analyses.flight_sizing import Processor

# --------------------------------------------------------------------------- the gimbal servo

FREQUENCY = (1e-3, 1e7, "rad/s")  # every loop, filter and resonance frequency
FREQUENCY_WHY = "the loops, filters and resonances of a gimbal servo"


def Ranged(kind: str, low: float, high: float, unit: str, why: str = ""):
    """A positive quantity of ``kind`` between ``low`` and ``high`` (in ``unit``, which is
    what the message shows; stored in SI).  Zero and negative values keep the common
    'expected a positive ...' message."""
    factor = UNITS[kind][unit]
    name = KIND_NAMES.get(kind, kind.replace("_", " "))
    note = f" ({why})" if why else ""

    def check(value: float) -> float:
        if not low * factor * (1 - 1e-12) <= value <= high * factor * (1 + 1e-12):
            raise ValueError(
                f"expected {article(name)} {name} between {low:g} and {high:g} "
                f"{unit}{note}, got {convert(value, kind, unit):.3g} {unit}"
            )
        return value

    return Annotated[Quantity(kind, positive=True), AfterValidator(check)]


Frequency = Ranged("angular_frequency", *FREQUENCY, why=FREQUENCY_WHY)
Inertia = Ranged("inertia", 1e-6, 1e4, "ft-lb-s^2", "the report's gimbals: 0.039 to 0.16")
Torque = Ranged("torque", 1e-6, 1e4, "ft-lb", "the report's friction: 0.2")
Rate = Ranged("rate", 1e-6, 1e3, "deg/s", "the report's rates: 0.04 to 4")

# --------------------------------------------------------------------------- the flight processor

# Generous ranges: what lies outside is a typing slip or an absurd machine.
INSTRUCTION_TIME = (1e-11, 1e-3)  # s: 0.01 ns to 1 ms per short instruction
MIPS = (1e-3, 1e5)  # the same, as million instructions per second
WEIGHT = (1e-3, 1e4)  # a multiply or divide, in short instructions


def TimeBetween(low_s: float, high_s: float, unit: str, why: str = ""):
    """A positive time from ``low_s`` to ``high_s`` (shown in ``unit``), stored in s."""
    note = f" ({why})" if why else ""

    def check(value: float) -> float:
        if not low_s * (1 - 1e-12) <= value <= high_s * (1 + 1e-12):
            raise ValueError(
                f"expected a time between {convert(low_s, 'time', unit):g} and "
                f"{convert(high_s, 'time', unit):g} {unit}{note}, got "
                f"{convert(value, 'time', unit):.3g} {unit}"
            )
        return value

    assert unit in UNITS["time"]
    return Annotated[Quantity("time", positive=True), AfterValidator(check)]


WordBits = IntBetween(8, 64, "word length in bits")
Weight = Between(*WEIGHT, "cost in short instructions")


class ProcessorSpec(StrictModel):
    """A flight processor (``Processor``): its average short-instruction time
    (``instruction_time``) or its speed (``mips``), one of the two."""

    name: Annotated[str, Field(min_length=1, max_length=120)]
    instruction_time: TimeBetween(*INSTRUCTION_TIME, "us") | None = None
    mips: Between(*MIPS, "speed in MIPS") | None = None
    word_bits: WordBits = 16
    arithmetic_bits: IntBetween(
        8, 64, "arithmetic precision in bits", "the precision the software needs: the report's 32"
    ) = 32
    float_unit: bool = False
    multiply_adds: Weight | None = None
    divide_adds: Weight | None = None
    memory_words: IntBetween(1, 2**40, "memory size in words") | None = None

    @model_validator(mode="after")
    def _speed(self):
        if self.instruction_time is None and self.mips is None:
            raise ValueError(
                "expected the processor's instruction time (instruction_time, "
                "e.g. 10 us) or its speed (mips)"
            )
        if self.instruction_time is not None and self.mips is not None:
            raise ValueError("expected instruction_time or mips, not both (give one of them)")
        return self

    def processor(self) -> Processor:
        from pads_models.analyses.flight_sizing import Processor

        return Processor(
            self.name,
            self.instruction_time,
            self.mips,
            self.word_bits,
            self.float_unit,
            self.multiply_adds,
            self.divide_adds,
            self.arithmetic_bits,
            self.memory_words,
        )


# --------------------------------------------------------------------------- the vehicle and gyro


def AtMost(
    kind: str, maximum: str, *, positive: bool = False, signed: bool = False, what: str = ""
):
    """A quantity of ``kind`` (non-negative, positive, or ``signed``) up to ``maximum``
    ("1 deg"; either way when signed): the physically meaningful range, so that no value
    squares past a float (filter.r = 1e300 arcsec) or turns a run into NaN."""
    top, unit = parse_quantity(maximum, kind), maximum.split(" ", 1)[1]

    def check(value: float) -> float:
        if abs(value) > top * (1 + 1e-12):
            raise ValueError(
                f"expected at most {maximum}{' either way' if signed else ''}"
                f"{what}, got {convert(value, kind, unit):.3g} {unit}"
            )
        return value

    low = None if signed or positive else 0
    return Annotated[Quantity(kind, minimum=low, positive=positive), AfterValidator(check)]


ErrorAngle = AtMost("angle", "1 deg", what=" (an error angle)")
ErrorRate = AtMost("rate", "1 deg/s", what=" (a gyro error rate)")
GyroAxis = Annotated[list[float], Field(min_length=3, max_length=3)]


class VehicleSpec(StrictModel):
    """Earth-pointing vehicle with a limit cycle (Table 3-4 note; Sec. 2.2 envelope)."""

    limit_cycle_rate: Quantity("rate", minimum=0, maximum=math.radians(0.03)) = math.radians(0.005)
    limit_cycle_amplitude: Quantity("angle", minimum=0, maximum=math.radians(0.5)) = math.radians(
        0.1
    )
    initial_attitude_error: Annotated[
        list[AtMost("angle", "180 deg")], Field(min_length=3, max_length=3)
    ] = [math.radians(0.057), math.radians(0.059), math.radians(0.062)]


class GyroSpec(StrictModel):
    """Gyro Reference Assembly truth in datasheet terms (Sec. 2.3.3, Table 3-6)."""

    axes: Annotated[list[GyroAxis], Field(min_length=3, max_length=16)] = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ]
    pulse_weight: AtMost("angle", "1 deg", positive=True) = 0.1 / ARCSEC_PER_RAD
    noise: ErrorRate = math.radians(0.02) / 3600
    smoothing: Quantity("time", positive=True) = 1.0
    arw: AtMost("arw", "60 deg/sqrt(hr)", what=" (an angle random walk)") | None = None
    bias: ErrorRate = math.radians(0.05) / 3600
    ramp: AtMost("drift_ramp", "100 deg/hr^2", what=" (a drift ramp)") = 0.0
    rate_random_walk: AtMost("rrw", "100 deg/hr/sqrt(hr)", what=" (a rate random walk)") = 0.0
    scale_factor: AtMost("ratio", "10 %", what=" (a scale-factor error)") = 0.0
    misalignment: ErrorAngle = 0.0

    @model_validator(mode="after")
    def _noise(self):
        if self.arw is not None and {"noise", "smoothing"} & self.model_fields_set:
            raise ValueError(
                "give the gyro white noise as arw, or as noise with smoothing, not both"
            )
        return self

    @property
    def arw_rad_per_sqrt_s(self) -> float:
        from pads_models.hardware.gyro import arw_from_smoothed_noise

        return (
            self.arw
            if self.arw is not None
            else arw_from_smoothed_noise(self.noise, self.smoothing)
        )

    @field_validator("axes")
    @classmethod
    def _axes(cls, axes):
        import numpy as np

        a = np.asarray(axes, dtype=float)
        if np.any(np.linalg.norm(a, axis=1) == 0):
            raise ValueError("every gyro input axis needs a non-zero direction")
        a = a / np.linalg.norm(a, axis=1, keepdims=True)
        if np.linalg.matrix_rank(a, tol=1e-6) < 3:
            raise ValueError("the gyro input axes must span three dimensions")
        return a.tolist()


# --------------------------------------------------------------------------- the star tracker


class InductosynSpec(StrictModel):
    """Inductosyn readout errors (Table 3-6): harmonic terms, noise, encoder word.  The table
    does not say whether the harmonic values are amplitudes or 1 sigma over the angle
    (amplitude = sqrt(2) sigma); ``harmonics_are`` names the reading (report-reading.md 3.8)."""

    one_speed: ErrorAngle = 0.7 / ARCSEC_PER_RAD
    speed_256: ErrorAngle = 0.64 / ARCSEC_PER_RAD
    speed_512: ErrorAngle = 0.48 / ARCSEC_PER_RAD
    harmonics_are: Literal["amplitude", "sigma"] = "amplitude"
    noise: ErrorAngle = 0.15 / ARCSEC_PER_RAD
    encoder_bits: Annotated[int, Field(ge=0, le=40)] = 22

    def amplitudes_rad(self) -> tuple[float, float, float]:
        k = 1.0 if self.harmonics_are == "amplitude" else math.sqrt(2.0)
        return (k * self.one_speed, k * self.speed_256, k * self.speed_512)


class SearchSpec(StrictModel):
    """The SSU search mode and the gimbal search pattern (Sec. 2.1, 2.3.1, 4.1.1;
    ``hardware.star_search``): the acquisition time follows from the raster."""

    field_half_width: Quantity("angle", positive=True) = math.radians(0.25)
    raster_steps: IntBetween(1, 1024, "number of raster steps") = 32
    dwell: Quantity("time", positive=True, maximum=1.0) = 1.0 / 1200.0
    settle: Quantity("time", minimum=0) = 0.5
    threshold_magnitude: Between(-2.0, 12.0, "magnitude") = 4.5
    retries: IntBetween(0, 10, "number of retries") = 1
    gimbal_search: Literal["auto", "always", "never"] = "auto"
    pattern_overlap: Between(0.0, 0.5, "overlap", "a fraction of the field") = 0.1
    pattern_sigmas: Between(0.1, 10.0, "number of sigmas") = 3.0

    @field_validator("field_half_width")
    @classmethod
    def _half_width(cls, v):
        if v > math.radians(5.0):
            raise ValueError(
                f"expected a half-width of at most 5 deg, got {math.degrees(v):.3g} deg"
            )
        return v

    def config(self):
        from pads_models.hardware.star_search import SearchConfig

        return SearchConfig(
            field_half_width_rad=self.field_half_width,
            raster_steps=self.raster_steps,
            dwell_s=self.dwell,
            settle_s=self.settle,
            threshold_magnitude=self.threshold_magnitude,
            retries=self.retries,
            pattern_overlap=self.pattern_overlap,
            pattern_sigmas=self.pattern_sigmas,
            gimbal_search=self.gimbal_search,
        )


class TrackerSpec(tracker.TrackerSpec):
    """Star Tracker Assembly truth and operation (Sec. 2.3.1, Table 3-6), on the gimbal
    field and mount of the availability study."""

    slew_rate: Quantity("rate", positive=True) = math.radians(4.0)
    search: SearchSpec = SearchSpec()
    selection_lead: Quantity("time", positive=True) = 30.0
    selection_margin: Quantity("angle", minimum=0) = math.radians(0.25)
    sensor_bias: ErrorAngle = 1.4 / ARCSEC_PER_RAD
    sensor_noise: ErrorAngle = 1.3 / ARCSEC_PER_RAD
    noise_model: Literal["fixed", "photon"] = "fixed"
    perpendicularity: ErrorAngle = 0.5 / ARCSEC_PER_RAD
    runout: ErrorAngle = 0.35 / ARCSEC_PER_RAD
    track_error: ErrorAngle = 2.0 / ARCSEC_PER_RAD  # servo tracking error, 1 sigma per axis
    linear_range: Quantity("angle", positive=True) = math.radians(0.25)  # SSU +/-0.25 deg
    adc_bits: Annotated[int, Field(ge=0, le=24)] = 12  # Sec. 2.3.2: A/D of the SSU signals
    misalignment: Annotated[
        list[AtMost("angle", "1 deg", signed=True)], Field(min_length=3, max_length=3)
    ] = [0.0, 0.0, 0.0]
    inductosyn: InductosynSpec = InductosynSpec()

    @model_validator(mode="before")
    @classmethod
    def _replaced(cls, data):
        if isinstance(data, dict) and "acquisition_time" in data:
            raise ValueError(
                "acquisition_time is no longer a key: the acquisition time follows "
                "from tracker.search (raster_steps^2 x dwell + settle; "
                "docs/simulation.md)"
            )
        return data

    @model_validator(mode="after")
    def _margin(self):
        if self.selection_margin >= self.inner_limit:
            raise ValueError("selection_margin must be smaller than inner_limit")
        return self


# --------------------------------------------------------------------------- the flight arithmetic


class GyroReferenceArithmeticSpec(StrictModel):
    """The gyro reference's arithmetic (``flight.word.Arithmetic``): float64 with
    renormalisation every cycle is the simulation's exact closed form."""

    arithmetic: Literal["float64", "float32", "fixed"] = "float64"
    word_bits: IntBetween(8, 64, "word length in bits") | None = None
    rounding: Literal["round", "truncate"] = "round"
    renormalize_every: IntBetween(
        0, 1_000_000, "renormalisation period in Level-1 cycles", "0: never"
    ) = 1

    @model_validator(mode="after")
    def _consistent(self):
        self.value()
        return self

    def value(self):
        from pads_models.flight.word import Arithmetic

        if (
            self.arithmetic == "float64"
            and self.renormalize_every == 1
            and self.word_bits in (None, 64)
            and self.rounding == "round"
        ):
            return None
        return Arithmetic.of(self.arithmetic, self.word_bits, self.rounding, self.renormalize_every)


class FilterArithmeticSpec(StrictModel):
    """The Kalman filter's arithmetic (``flight.filter_arithmetic``): every stored quantity
    rounded into float32 or fixed-point words of up to 53 bits."""

    arithmetic: Literal["float64", "float32", "fixed"] = "float64"
    word_bits: (
        IntBetween(
            8,
            53,
            "word length in bits",
            "the filter's words are emulated in float64, exact to 53 bits",
        )
        | None
    ) = None
    rounding: Literal["round", "truncate"] = "round"

    @model_validator(mode="after")
    def _consistent(self):
        self.value()
        return self

    def value(self):
        from pads_models.flight.word import Arithmetic

        if (
            self.arithmetic == "float64"
            and self.word_bits in (None, 64)
            and self.rounding == "round"
        ):
            return None
        return Arithmetic.of(self.arithmetic, self.word_bits, self.rounding)


class FlightSpec(StrictModel):
    """The arithmetic of the flight algorithms (Sec. 2.3.5, 5.0: the DPA's double precision
    on 16-bit words is 32-bit fixed point); float64 by default."""

    gyro_reference: GyroReferenceArithmeticSpec = GyroReferenceArithmeticSpec()
    filter: FilterArithmeticSpec = FilterArithmeticSpec()

    def config(self) -> sim.FlightComputerConfig:
        from pads_models.analyses import simulation as sim

        return sim.FlightComputerConfig(self.gyro_reference.value(), self.filter.value())
