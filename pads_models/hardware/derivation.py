"""What a hardware model gives the error budget: a ``Derivation`` (the 1-sigma per-axis
contribution of one Table 3-1 leaf, its equation and the equation with its numbers), and
the physical inputs it is derived from, declared once as fields of a frozen dataclass with
``physical(default, kind, doc)``: SI inside, the field's name carrying its SI unit
(``wall_thickness_m``), and its key in a system file that name without the unit suffix
(``wall_thickness: 0.07 in``).  ``doc`` starts with the report section the value comes
from, or with "assumption:" where the report leaves it open.

``Thermal`` is the environment every thermal model reads (Sec. 2.4): the +10 to +40 degC
operating range and the 5 degC the equipment's steady state is held within.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from pads_models.units import parse_quantity, split_quantity

# the SI unit suffix a field of each kind carries in its name (none: a dimensionless number)
SUFFIX = {
    "angle": "_rad",
    "length": "_m",
    "area": "_m2",
    "time": "_s",
    "frequency": "_hz",
    "temperature": "_C",
    "temperature_difference": "_K",
    "expansion": "_per_K",
    "voltage": "_V",
    "voltage_drift": "_V_per_K",
    "current": "_A",
    "current_drift": "_A_per_K",
    "resistance": "_ohm",
    "time_drift": "_s_per_K",
    "pressure": "_Pa",
    "force": "_N",
    "irradiance": "_W_per_m2",
    "responsivity": "_A_per_W",
    "voltage_per_angle": "_V_per_rad",
    "magnitude": "",
    "ratio": "",
    "voltage_gain": "",
    "number": "",
    "count": "",
}


# the unit a physical input is shown in (its kind's SI unit where none is listed)
DISPLAY = {
    "angle": "arcsec",
    "length": "mm",
    "area": "cm^2",
    "voltage": "mV",
    "voltage_drift": "uV/K",
    "current": "nA",
    "current_drift": "nA/K",
    "resistance": "kohm",
    "time": "s",
    "time_drift": "ns/K",
    "expansion": "ppm/K",
    "pressure": "MPa",
    "irradiance": "W/m^2",
    "frequency": "Hz",
    "temperature": "degC",
    "temperature_difference": "K",
}


def shown(value, kind: str, unit: str | None = None) -> str:
    """A physical input as a system file would write it ("5 K"), in ``unit`` (the unit its
    default is written in) or its kind's ``DISPLAY`` unit."""
    from pads_models.units import UNITS

    unit = unit or DISPLAY.get(kind)
    if not unit or isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"{value:.6g}" if isinstance(value, float) else str(value)
    return f"{value / UNITS[kind][unit]:.6g} {unit}".rstrip()


def shown_field(design, f: dataclasses.Field) -> str:
    """A design's physical input ``f`` as a system file would write it."""
    return shown(getattr(design, f.name), f.metadata["kind"], f.metadata.get("unit"))


def physical(default, kind: str, doc: str):
    """A dataclass field of one physical input: ``default`` in SI (a number) or as a
    quantity with its unit ("0.07 in"); ``kind`` a units kind of ``SUFFIX`` (or "number",
    "count" for a whole number); ``doc`` its meaning, beginning with its report section or
    "assumption:"."""
    if kind not in SUFFIX:
        raise ValueError(f"unknown kind {kind!r} of a physical input")
    value = parse_quantity(default, kind) if isinstance(default, str) else default
    unit = split_quantity(default)[1] if isinstance(default, str) else DISPLAY.get(kind)
    return dataclasses.field(default=value, metadata={"kind": kind, "doc": doc, "unit": unit})


def yaml_key(field: dataclasses.Field) -> str:
    """The key of a physical-input field in a system file: its name without the unit suffix."""
    suffix = SUFFIX[field.metadata["kind"]]
    if suffix and not field.name.endswith(suffix):
        raise ValueError(f"{field.name}: a {field.metadata['kind']} field ends in {suffix!r}")
    return field.name[: len(field.name) - len(suffix)] if suffix else field.name


def inputs_of(design) -> list[dataclasses.Field]:
    """The physical-input fields of a design dataclass."""
    return [f for f in dataclasses.fields(design) if "kind" in f.metadata]


def arcsec(angle_rad: float) -> str:
    """An angle for a derivation's basis: "0.072 arcsec"."""
    from pads_models.units import ARCSEC_PER_RAD

    return f"{angle_rad * ARCSEC_PER_RAD:.3g} arcsec"


@dataclass(frozen=True)
class Derivation:
    """One leaf as a hardware model gives it: ``sigma_rad`` its 1 sigma per axis,
    ``equation`` in symbols (one line), ``basis`` the equation with the inputs' numbers in
    the units the report uses (one line)."""

    sigma_rad: float
    equation: str
    basis: str

    def __post_init__(self):
        if not (math.isfinite(self.sigma_rad) and 0 <= self.sigma_rad <= math.pi):
            raise ValueError(
                f"the derived sigma, {self.sigma_rad:.6g} rad, is not an angle from 0 to 180 "
                "deg, where a small-angle budget means something"
            )


@dataclass(frozen=True)
class Thermal:
    """The thermal environment of the equipment (Sec. 2.4)."""

    operating_low_C: float = physical(10.0, "temperature", "Sec. 2.4: +10 to +40 degC range")
    operating_high_C: float = physical(40.0, "temperature", "Sec. 2.4: +10 to +40 degC range")
    steady_band_K: float = physical(
        5.0, "temperature_difference", "Sec. 2.4: steady state maintained within 5 degC"
    )

    def __post_init__(self):
        from pads_models import checks

        checks.non_negative("steady_band_K", self.steady_band_K)
        checks.number("operating_low_C", self.operating_low_C)
        if not checks.number("operating_high_C", self.operating_high_C) > self.operating_low_C:
            raise ValueError(
                f"operating_high_C: expected above operating_low_C ({self.operating_low_C:g} "
                f"degC), got {self.operating_high_C:g}"
            )
        if self.operating_low_C < -273.15:
            raise ValueError(
                f"operating_low_C: expected above absolute zero, got {self.operating_low_C:g}"
            )

    @property
    def range_K(self) -> float:
        """The operating range's span (30 K)."""
        return self.operating_high_C - self.operating_low_C
