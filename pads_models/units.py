"""Quantities with units: parse once at the edge, SI (radians, seconds) inside.

Study files write quantities as ``"<number> <unit>"`` (``"0.002 deg/hr"``, ``"5 min"``).
``parse_quantity(text, kind)`` converts one to the SI value of its kind and refuses a unit of
the wrong kind.  The report's own identity 1 deg/hr = 1 arcsec/s holds exactly here.
"""

from __future__ import annotations

import math
import re

ARCSEC_PER_RAD = 180.0 / math.pi * 3600.0
RAD_PER_ARCSEC = 1.0 / ARCSEC_PER_RAD
RAD_PER_DEG = math.pi / 180.0
RAD_PER_S_PER_DEG_PER_HR = RAD_PER_DEG / 3600.0  # 1 deg/hr in rad/s
FT_LB_IN_N_M = 1.3558179483314004  # 1 ft-lb in N m

_DEG = RAD_PER_DEG
_ARCSEC = RAD_PER_ARCSEC
_HR = 3600.0

# kind -> {unit spelling: factor to SI} (the spelling with factor 1 is the SI unit)
UNITS: dict[str, dict[str, float]] = {
    "angle": {
        "rad": 1.0,
        "mrad": 1e-3,
        "urad": 1e-6,
        "deg": _DEG,
        "arcmin": _DEG / 60,
        "arcsec": _ARCSEC,
        "mas": _ARCSEC / 1000,
    },
    "time": {
        "s": 1.0,
        "ms": 1e-3,
        "us": 1e-6,
        "min": 60.0,
        "hr": _HR,
        "h": _HR,
        "day": 86400.0,
        "d": 86400.0,
        "yr": 365.25 * 86400.0,
        "ns": 1e-9,
    },
    "rate": {
        "rad/s": 1.0,
        "deg/s": _DEG,
        "deg/hr": _DEG / _HR,
        "deg/h": _DEG / _HR,
        "arcsec/s": _ARCSEC,
        "arcsec/hr": _ARCSEC / _HR,
        "mrad/s": 1e-3,
        "urad/s": 1e-6,
        "rpm": 2 * math.pi / 60,
    },
    "angular_acceleration": {"rad/s^2": 1.0, "deg/s^2": _DEG, "arcsec/s^2": _ARCSEC},
    "drift_ramp": {
        "deg/hr^2": _DEG / _HR / _HR,
        "deg/hr/hr": _DEG / _HR / _HR,
        "arcsec/s^2": _ARCSEC,
        "rad/s^2": 1.0,
    },
    "arw": {
        "rad/sqrt(s)": 1.0,
        "deg/sqrt(hr)": _DEG / math.sqrt(_HR),
        "deg/sqrt(h)": _DEG / math.sqrt(_HR),
        "arcsec/sqrt(s)": _ARCSEC,
        "arcsec/sqrt(hr)": _ARCSEC / math.sqrt(_HR),
        "urad/sqrt(s)": 1e-6,
    },
    "rrw": {
        "rad/s/sqrt(s)": 1.0,
        "deg/hr/sqrt(hr)": _DEG / _HR / math.sqrt(_HR),
        "arcsec/s/sqrt(s)": _ARCSEC,
    },
    "ratio": {"": 1.0, "ppm": 1e-6, "%": 1e-2, "percent": 1e-2, "ppb": 1e-9},
    "frequency": {"Hz": 1.0, "kHz": 1e3, "MHz": 1e6},
    "length": {
        "m": 1.0,
        "km": 1e3,
        "cm": 1e-2,
        "mm": 1e-3,
        "nmi": 1852.0,
        "in": 0.0254,
        "ft": 0.3048,
    },
    "area": {"m^2": 1.0, "cm^2": 1e-4, "mm^2": 1e-6, "in^2": 0.0254**2},
    "irradiance": {"W/m^2": 1.0, "W/cm^2": 1e4},
    "responsivity": {"A/W": 1.0, "mA/W": 1e-3},
    "voltage": {"V": 1.0, "mV": 1e-3, "uV": 1e-6},
    "voltage_per_angle": {
        "V/rad": 1.0,
        "mV/arcsec": 1e-3 / _ARCSEC,
        "V/deg": 1 / _DEG,
        "V/arcsec": 1 / _ARCSEC,
    },
    "torque": {"N*m": 1.0, "N m": 1.0, "ft-lb": FT_LB_IN_N_M, "in-oz": 0.00706155},
    "inertia": {"kg*m^2": 1.0, "kg m^2": 1.0, "ft-lb-s^2": FT_LB_IN_N_M, "slug*ft^2": FT_LB_IN_N_M},
    "magnitude": {"mag": 1.0, "Mv": 1.0, "": 1.0},
    "angular_frequency": {"rad/s": 1.0, "1/s": 1.0, "Hz": 2 * math.pi, "kHz": 2e3 * math.pi},
    "torque_per_rate": {
        "N*m*s/rad": 1.0,
        "N*m/(rad/s)": 1.0,
        "ft-lb/(rad/s)": FT_LB_IN_N_M,
        "ft-lb-s/rad": FT_LB_IN_N_M,
        "ft-lb-s": FT_LB_IN_N_M,
    },
    "torque_per_angle": {"N*m/rad": 1.0, "ft-lb/rad": FT_LB_IN_N_M},
    "torque_per_voltage": {"N*m/V": 1.0, "ft-lb/V": FT_LB_IN_N_M, "in-oz/V": 0.00706155},
    "voltage_per_rate": {"V/(rad/s)": 1.0, "V-s/rad": 1.0, "V/(deg/s)": 1 / _DEG},
    "voltage_gain": {"V/V": 1.0, "": 1.0},
    # the hardware models' physical inputs (pads_models.hardware.derivation)
    "temperature": {"degC": 1.0},  # a Celsius temperature (not SI kelvin: no offset)
    "temperature_difference": {"K": 1.0, "degC": 1.0, "mK": 1e-3},
    "expansion": {"1/K": 1.0, "ppm/K": 1e-6, "ppm/degC": 1e-6},
    "voltage_drift": {"V/K": 1.0, "uV/K": 1e-6, "uV/degC": 1e-6, "mV/K": 1e-3},
    "current": {"A": 1.0, "mA": 1e-3, "uA": 1e-6, "nA": 1e-9},
    "current_drift": {"A/K": 1.0, "nA/K": 1e-9, "nA/degC": 1e-9, "pA/K": 1e-12},
    "resistance": {"ohm": 1.0, "kohm": 1e3, "Mohm": 1e6},
    "time_drift": {"s/K": 1.0, "ns/K": 1e-9, "ns/degC": 1e-9, "ps/K": 1e-12, "ps/degC": 1e-12},
    "pressure": {"Pa": 1.0, "MPa": 1e6, "GPa": 1e9, "psi": 6894.757293168361},
    "force": {"N": 1.0, "lbf": 4.4482216152605},
}

KIND_NAMES = {
    "arw": "angle random walk",
    "rrw": "rate random walk",
    "drift_ramp": "drift-rate ramp",
    "angular_acceleration": "angular acceleration",
    "voltage_per_angle": "voltage per angle",
    "magnitude": "stellar magnitude",
    "angular_frequency": "angular frequency",
    "torque_per_rate": "rate gain",
    "torque_per_angle": "torque per angle",
    "torque_per_voltage": "motor constant",
    "voltage_per_rate": "voltage per rate",
    "voltage_gain": "voltage gain",
    "temperature_difference": "temperature difference",
    "expansion": "thermal expansion coefficient",
    "voltage_drift": "voltage drift",
    "current_drift": "current drift",
    "time_drift": "time drift",
}

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})(?:\s*/\s*({_NUMBER})(?![\w(]))?\s*(.*?)\s*$")


class UnitError(ValueError):
    """A quantity that cannot be read as the kind a field expects."""


def clip(text: object, most: int = 60) -> str:
    """``text`` shortened for a one-line message (a value may be thousands of characters)."""
    text = str(text)
    return text if len(text) <= most else f"{text[: most - 15]}...{text[-12:]}"


def kind_description(kind: str) -> str:
    """'a time (s, min, hr, ...)': what a field of this kind accepts, for error messages."""
    spellings = [u for u in UNITS[kind] if u]
    shown = ", ".join(spellings[:6]) + (", ..." if len(spellings) > 6 else "")
    bare = " or a bare number" if "" in UNITS[kind] else ""
    name = KIND_NAMES.get(kind, kind)
    article = "an" if name[0] in "aeiou" else "a"
    return f"{article} {name} ({shown}){bare}"


def split_quantity(text: str) -> tuple[float, str]:
    """``"5 min"`` -> ``(5.0, "min")``, ``"1/1200 s"`` -> ``(0.000833.., "s")``; raises
    UnitError when there is no leading number."""
    match = _QUANTITY.match(text)
    if not match:
        raise UnitError(f"'{text}' is not a number followed by a unit")
    number = float(match.group(1))
    if match.group(2) is not None:
        if float(match.group(2)) == 0:
            raise UnitError(f"'{text}' divides by zero")
        number /= float(match.group(2))
    return number, match.group(3)


def unit_kind(unit: str) -> str | None:
    """The kind a unit spelling belongs to (the first kind listing it), or None."""
    return next((kind for kind, table in UNITS.items() if unit in table and unit), None)


def parse_quantity(value: object, kind: str) -> float:
    """Convert ``value`` (a string with a unit, or a bare number where the kind allows one)
    to the SI value of ``kind``."""
    table = UNITS[kind]
    if isinstance(value, bool):
        raise UnitError(f"expected {kind_description(kind)}, got {clip(repr(value))}")
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise UnitError(
                f"expected a finite {KIND_NAMES.get(kind, kind)}, got {clip(repr(value))}"
            )
        if "" in table:
            return float(value) * table[""]
        raise UnitError(
            f"expected {kind_description(kind)}, got the bare number {value!r} (add a unit)"
        )
    if not isinstance(value, str):
        raise UnitError(f"expected {kind_description(kind)}, got {type(value).__name__}")
    try:
        number, unit = split_quantity(value)
    except UnitError:
        raise UnitError(f"expected {kind_description(kind)}, got '{clip(value)}'") from None
    if unit == "" and "" not in table:
        raise UnitError(
            f"expected {kind_description(kind)}, got the bare number '{value}' (add a unit)"
        )
    if unit not in table:
        other = unit_kind(unit)
        what = (
            f"'{unit}' is {kind_description(other).split(' (')[0]} unit"
            if other
            else f"unknown unit '{unit}'"
        )
        raise UnitError(f"expected {kind_description(kind)}, got '{clip(value)}' ({what})")
    result = number * table[unit]
    if not math.isfinite(result):
        raise UnitError(f"expected a finite {KIND_NAMES.get(kind, kind)}, got '{clip(value)}'")
    return result


def convert(value_si: float, kind: str, unit: str) -> float:
    """SI value of ``kind`` expressed in ``unit``."""
    return value_si / UNITS[kind][unit]
