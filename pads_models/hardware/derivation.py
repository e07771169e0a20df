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

from pads_models.units import parse_quantity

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


def physical(default, kind: str, doc: str):
    """A dataclass field of one physical input: ``default`` in SI (a number) or as a
    quantity with its unit ("0.07 in"); ``kind`` a units kind of ``SUFFIX`` (or "number",
    "count" for a whole number); ``doc`` its meaning, beginning with its report section or
    "assumption:"."""
    if kind not in SUFFIX:
        raise ValueError(f"unknown kind {kind!r} of a physical input")
    value = parse_quantity(default, kind) if isinstance(default, str) else default
    return dataclasses.field(default=value, metadata={"kind": kind, "doc": doc})


def yaml_key(field: dataclasses.Field) -> str:
    """The key of a physical-input field in a system file: its name without the unit suffix."""
    suffix = SUFFIX[field.metadata["kind"]]
    if suffix and not field.name.endswith(suffix):
        raise ValueError(f"{field.name}: a {field.metadata['kind']} field ends in {suffix!r}")
    return field.name[: len(field.name) - len(suffix)] if suffix else field.name


def inputs_of(design) -> list[dataclasses.Field]:
    """The physical-input fields of a design dataclass."""
    return [f for f in dataclasses.fields(design) if "kind" in f.metadata]


@dataclass(frozen=True)
class Derivation:
    """One leaf as a hardware model gives it: ``sigma_rad`` its 1 sigma per axis,
    ``equation`` in symbols (one line), ``basis`` the equation with the inputs' numbers in
    the units the report uses (one line)."""

    sigma_rad: float
    equation: str
    basis: str

    def __post_init__(self):
        if not (math.isfinite(self.sigma_rad) and self.sigma_rad >= 0):
            raise ValueError(f"a derived sigma must be finite and non-negative: {self.sigma_rad}")


@dataclass(frozen=True)
class Thermal:
    """The thermal environment of the equipment (Sec. 2.4)."""

    operating_low_C: float = physical(10.0, "temperature", "Sec. 2.4: +10 to +40 degC range")
    operating_high_C: float = physical(40.0, "temperature", "Sec. 2.4: +10 to +40 degC range")
    steady_band_K: float = physical(
        5.0, "temperature_difference", "Sec. 2.4: steady state maintained within 5 degC"
    )

    @property
    def range_K(self) -> float:
        """The operating range's span (30 K)."""
        return self.operating_high_C - self.operating_low_C
