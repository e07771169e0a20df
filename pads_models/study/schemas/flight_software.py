"""The ``pads-flight-software/1`` study schema (report Sec. 5: the flight computer) and its
conversion to the library's parameter objects (``pads_models.analyses.flight_sizing``).

Sections: ``sizing`` (the flight software's configuration, ``SizingConfig``: gyros, filter
states, the Level-1/2/3 periods, the on-board catalogue, the covariance update's form),
``processor`` (the flight processor the study names, ``Processor``: its short-instruction
time or its speed in MIPS, word length, float unit; without it, only the report's DPA) and
``subroutines`` (how a square root, a sin/cos or an arctangent is counted, as Table 5-1's
"10 A per subroutine call included"; ``SubroutineCosts``) and ``roundoff`` (the cases of
``--analysis roundoff``, Figure 5-4: arithmetics, word lengths, rounding, renormalisation,
duration and the vehicle's motion; ``RoundoffConfig``, with the Level-1 period of
``sizing``) and ``commutation`` (``--analysis commutation``, Figure 5-5: Level-1 periods,
motions, the coning's amplitude and frequency; ``CommutationConfig``).  Every default is Table 5-1's
condition or the library's documented assumption; times carry units.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, model_validator

from pads_models.analyses import roundoff as ro
from pads_models.analyses.flight_sizing import Operations, SizingConfig, SubroutineCosts

from .common import IntBetween, Quantity, StrictModel, StudyHeader
from .hardware import ProcessorSpec, TimeBetween, WordBits

DEFAULTS = SizingConfig()
SUBROUTINES = SubroutineCosts()

# Generous ranges: what lies outside is a typing slip or an absurd machine.
PERIOD = (1e-3, 86400.0)  # s: a level runs between 1000/s and once a day
MOST_OPERATIONS = 1e6  # operations of one subroutine


Period = TimeBetween(*PERIOD, "s", "a level's period: 1 ms to 1 day")
Count = Annotated[float, Field(ge=0, le=MOST_OPERATIONS)]


class Sizing(StrictModel):
    """The flight software's configuration (``SizingConfig``); the defaults are Table 5-1's
    conditions."""

    n_gyros: IntBetween(3, 16, "number of gyros") = DEFAULTS.n_gyros
    n_states: IntBetween(
        6, 64, "filter state size", "attitude and gyro bias, and any calibration states"
    ) = DEFAULTS.n_states
    level1_period: Period = DEFAULTS.level1_s
    level2_period: Period = DEFAULTS.level2_s
    level3_period: Period = DEFAULTS.level3_s
    n_catalog_stars: IntBetween(1, 100_000, "number of catalogue stars") = DEFAULTS.n_catalog_stars
    joseph: bool = DEFAULTS.joseph
    small_angle_series: bool = DEFAULTS.small_angle_series
    tracker: Literal["gimballed", "strapdown"] = DEFAULTS.tracker  # a system's tracker.type

    def config(self) -> SizingConfig:
        return SizingConfig(
            self.n_gyros,
            self.n_states,
            self.level1_period,
            self.level2_period,
            self.level3_period,
            self.n_catalog_stars,
            self.joseph,
            self.small_angle_series,
            self.tracker,
        )


class Routine(StrictModel):
    """A subroutine's adds, multiplies and divides (32-bit fixed point)."""

    adds: Count
    multiplies: Count
    divides: Count

    def operations(self) -> Operations:
        return Operations(adds=self.adds, multiplies=self.multiplies, divides=self.divides)


def _routine(ops: Operations) -> Routine:
    return Routine(adds=ops.adds, multiplies=ops.multiplies, divides=ops.divides)


class Subroutines(StrictModel):
    """How a subroutine call is counted (``SubroutineCosts``): its routine plus
    ``call_adds`` per call; a comparison ``comparison_adds``."""

    square_root: Routine = _routine(SUBROUTINES.square_root)
    sin_cos: Routine = _routine(SUBROUTINES.sin_cos)
    arctangent: Routine = _routine(SUBROUTINES.arctangent)
    call_adds: Count = SUBROUTINES.call_adds
    comparison_adds: Count = SUBROUTINES.comparison_adds

    def costs(self) -> SubroutineCosts:
        return SubroutineCosts(
            self.square_root.operations(),
            self.sin_cos.operations(),
            self.arctangent.operations(),
            self.call_adds,
            self.comparison_adds,
        )


def _listed(value):
    """A single value where a list is expected is that list of one
    (``--set roundoff.word_bits=24``)."""
    return value if isinstance(value, (list, tuple)) else [value]


def ListOf(item):
    """A non-empty list of ``item`` (a single value taken as a list of one)."""
    return Annotated[list[item], BeforeValidator(_listed), Field(min_length=1, max_length=64)]


MOTION = ro.Motion()


class RoundoffMotion(StrictModel):
    """The vehicle's motion (``Motion``): earth-pointing at the orbit rate, about the pitch
    axis, with a triangle-wave limit cycle on each axis."""

    orbit_rate: Quantity("rate", minimum=0, maximum=0.01) = MOTION.orbit_rate_rad_per_s
    limit_cycle_rate: Quantity("rate", minimum=0, maximum=0.01) = MOTION.limit_cycle_rate_rad_per_s
    limit_cycle_amplitude: Quantity("angle", minimum=0, maximum=0.01) = (
        MOTION.limit_cycle_amplitude_rad
    )

    def motion(self) -> ro.Motion:
        return ro.Motion(self.orbit_rate, self.limit_cycle_rate, self.limit_cycle_amplitude)


RenormalizeEvery = IntBetween(0, 1_000_000, "renormalisation period in Level-1 cycles", "0: never")


class Roundoff(StrictModel):
    """``--analysis roundoff`` (Figure 5-4): every fixed-point case is a word length, a
    rounding and a renormalisation period of the lists; float32 and float64 cases one per
    renormalisation period.  Each runs ``duration`` against float64 on the same pulses."""

    duration: TimeBetween(1.0, 2 * 86400.0, "h", "1 s to 2 days") = 7200.0
    update_interval: TimeBetween(1.0, 86400.0, "s", "1 s to a day") = 300.0
    history_interval: TimeBetween(0.001, 86400.0, "s", "of the stored error history") = 10.0
    arithmetic: ListOf(Literal["fixed", "float32", "float64"]) = ["fixed", "float32"]
    word_bits: ListOf(WordBits) = [16, 24, 32]
    rounding: ListOf(Literal["round", "truncate"]) = ["round", "truncate"]
    renormalize_every: ListOf(RenormalizeEvery) = [1, 100, 0]
    motion: RoundoffMotion = RoundoffMotion()

    @model_validator(mode="after")
    def _a_full_interval(self):
        if self.update_interval > self.duration:
            raise ValueError(
                f"update_interval ({self.update_interval:g} s) is longer than "
                f"duration ({self.duration:g} s): no full update interval to "
                "measure what the arithmetic adds within one (expected an "
                "interval of at most the duration)"
            )
        return self

    def cases(self) -> tuple:
        """The ``Arithmetic`` of every case, in the order of the lists, each once."""
        from pads_models.flight.arithmetic import Arithmetic

        out = []
        for kind in self.arithmetic:
            if kind == "fixed":
                out += [
                    Arithmetic(kind, bits, rounding, every)
                    for bits in self.word_bits
                    for rounding in self.rounding
                    for every in self.renormalize_every
                ]
            else:
                out += [
                    Arithmetic.of(kind, renormalize_every=every) for every in self.renormalize_every
                ]
        return tuple(dict.fromkeys(out))

    def config(self, level1_s: float) -> ro.RoundoffConfig:
        return ro.RoundoffConfig(
            self.cases(),
            self.duration,
            level1_s,
            self.update_interval,
            self.history_interval,
            self.motion.motion(),
        )


class ConingSpec(StrictModel):
    """Classical coning (``commutation.Coning``): the rate a w (cos wt, sin wt, 0)."""

    amplitude: Quantity("angle", positive=True, maximum=0.01) = 10.0 * 4.84813681109536e-06
    frequency: Quantity("frequency", positive=True, maximum=1000.0) = 1.0


class Commutation(StrictModel):
    """``--analysis commutation`` (Figure 5-5): the rate-held-constant update against the
    true rotation, per motion and Level-1 period."""

    duration: TimeBetween(1.0, 86400.0, "min", "1 s to a day") = 600.0
    level1_periods: ListOf(TimeBetween(1e-3, 60.0, "s", "a Level-1 period: 1 ms to 1 min")) = [
        0.05,
        0.1,
        0.2,
        0.5,
        1.0,
        2.0,
    ]
    substeps: IntBetween(4, 4096, "number of sub-steps of the true attitude") = 64
    motions: ListOf(Literal["limit_cycle", "coning"]) = ["limit_cycle", "coning"]
    limit_cycle: RoundoffMotion = RoundoffMotion()
    coning: ConingSpec = ConingSpec()

    def config(self):
        from pads_models.analyses import commutation as cm

        return cm.CommutationConfig(
            tuple(dict.fromkeys(self.motions)),
            tuple(self.level1_periods),
            self.duration,
            self.substeps,
            self.limit_cycle.motion(),
            cm.Coning(self.coning.amplitude, self.coning.frequency),
        )


class FlightSoftwareStudy(StudyHeader):
    """A ``pads-flight-software/1`` study file."""

    sizing: Sizing = Sizing()
    processor: ProcessorSpec | None = None
    subroutines: Subroutines = Subroutines()
    roundoff: Roundoff = Roundoff()
    commutation: Commutation = Commutation()
