"""Quantities with units (pads_models.units)."""

import math

import pytest

from pads_models.units import (
    ARCSEC_PER_RAD,
    UnitError,
    convert,
    kind_description,
    parse_quantity,
    split_quantity,
)


@pytest.mark.parametrize(
    "text, kind, si",
    [
        ("1 arcsec", "angle", math.pi / 180 / 3600),
        ("0.001 deg", "angle", math.radians(0.001)),
        ("2 arcmin", "angle", math.radians(2 / 60)),
        ("5 mrad", "angle", 5e-3),
        ("7 urad", "angle", 7e-6),
        ("5 min", "time", 300.0),
        ("2 hr", "time", 7200.0),
        ("1 day", "time", 86400.0),
        ("0.005 deg/s", "rate", math.radians(0.005)),
        ("18 arcsec/s", "rate", 18 / ARCSEC_PER_RAD),
        ("1 rad/s", "rate", 1.0),
        ("100 ppm", "ratio", 1e-4),
        ("0.7", "ratio", 0.7),
        ("1/1200 s", "time", 1 / 1200),
        ("54 cm^2", "area", 54e-4),
        ("25 Hz", "frequency", 25.0),
    ],
)
def test_parse_to_si(text, kind, si):
    assert parse_quantity(text, kind) == pytest.approx(si, rel=1e-12)


def test_deg_per_hr_is_arcsec_per_s():
    """The report's identity: 1 deg/hr = 1 arcsec/s, so 0.002 deg/hr x 300 s = 0.6 arcsec."""
    assert parse_quantity("1 deg/hr", "rate") == pytest.approx(parse_quantity("1 arcsec/s", "rate"))
    assert parse_quantity("0.002 deg/hr", "rate") * 300 * ARCSEC_PER_RAD == pytest.approx(0.6)


def test_arw_units():
    assert parse_quantity("1 deg/sqrt(hr)", "arw") == pytest.approx(math.radians(1) / 60)


@pytest.mark.parametrize(
    "text, kind, fragment",
    [
        ("5 deg", "time", "'deg' is an angle unit"),
        ("5 min", "rate", "expected a rate"),
        ("5 furlongs", "angle", "unknown unit 'furlongs'"),
        ("fast", "rate", "expected a rate"),
        ("1/0 s", "time", "expected a time"),
    ],
)
def test_wrong_units_are_refused(text, kind, fragment):
    with pytest.raises(UnitError, match=fragment):
        parse_quantity(text, kind)


def test_bare_numbers_need_a_unit_unless_the_kind_is_dimensionless():
    with pytest.raises(UnitError, match="add a unit"):
        parse_quantity(5, "time")
    assert parse_quantity(3, "ratio") == 3.0
    with pytest.raises(UnitError):
        parse_quantity(True, "ratio")


def test_round_trip_and_description():
    assert convert(parse_quantity("3.6 arcsec", "angle"), "angle", "deg") == pytest.approx(0.001)
    assert split_quantity("  -2.5e-3   deg/hr ") == (-2.5e-3, "deg/hr")
    assert kind_description("time").startswith("a time (s,")
