"""The quantities and sections a system shares with the studies of other kinds, kept apart
from those kinds' schemas so that reading a system imports none of them: the gimbal servo's
quantities (Sec. 3.3; a system's ``gimbal`` section, a ``pads-servo/1`` study) and the flight
processor (Sec. 2.3.5; a system's ``processor``, a ``pads-flight-software/1`` study)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

from pydantic import AfterValidator, Field, model_validator

from pads_models.units import KIND_NAMES, UNITS, convert

from .common import Between, IntBetween, Quantity, StrictModel, article

if TYPE_CHECKING:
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
