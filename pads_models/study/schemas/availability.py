"""The ``pads-availability/1`` study schema (Sec. 3.2 star availability, Figure 3-1) and its
conversion to the library's parameters.

Every rule of ``pads_models.analyses.availability.Rules`` is a key here with the library's default,
which is the report's value where the report gives one (gimbal stops, sun shade, structure
clearance, separation) and a documented assumption otherwise (Moon, atmosphere margin).
``studies/availability/baseline.yaml`` writes every default out.
"""

from __future__ import annotations

import re
from typing import Annotated, Literal, Union

from pydantic import BeforeValidator, Discriminator, Field, Tag, model_validator
from pydantic_core import PydanticCustomError

from pads_models.analyses.availability import MOUNTING_HALF_SPACE, Rules, StructureZone
from pads_models.ground import astro
from pads_models.ground.catalog import INSTRUMENT_COLOR_COEFFICIENT
from pads_models.units import UnitError, parse_quantity

from .common import Quantity, StrictModel, StudyHeader
from .tracker import ConeAngle, TrackerSpec, Vector3, ranged

DEFAULT_RULES = Rules()
ORBIT_TYPES = ("geo", "leo-sso", "equatorial", "kepler", "tle")
DEFAULT_START = "2000-01-01T12:00:00Z"  # J2000.0; the report gives no date
DEFAULT_ALTITUDE_M = 800e3  # [L] a low orbit's altitude when none is given


def _utc(value):
    """A UTC date, normalised to ISO text with a Z."""
    if not isinstance(value, str):
        raise ValueError(f"expected a UTC date such as 2026-03-20T00:00:00Z, got {value!r}")
    return astro.parse_utc(value).utc  # its ValueError is the message


UtcDate = Annotated[str, BeforeValidator(_utc)]


def _at_least(kind: str, low: float, what: str, unit: str, factor: float):
    def parse(value):
        try:
            si = parse_quantity(value, kind)
        except UnitError as exc:
            raise ValueError(str(exc)) from None
        if not si >= low:
            raise ValueError(f"expected {what} of at least {low / factor:g} {unit}, got {value!r}")
        return si

    return Annotated[float, BeforeValidator(parse)]


Altitude = _at_least("length", astro.MIN_ALTITUDE_M, "an altitude", "km", 1e3)
Angle = Quantity("angle")
_CLOCK = re.compile(r"^\s*(\d{1,2}):(\d{2})(?::(\d{2}(?:\.\d*)?))?\s*$")


def _clock(value):
    """A local time as a clock (``10:30``, ``22:15:30``), or a quantity (``10.5 hr``)."""
    match = _CLOCK.match(value) if isinstance(value, str) else None
    if not match:
        return value
    h, m, s = int(match.group(1)), int(match.group(2)), float(match.group(3) or 0)
    if h > 23 or m > 59 or s >= 60:
        raise ValueError(f"expected a clock time from 00:00 to 23:59:59, got {value!r}")
    return f"{h * 3600 + m * 60 + s} s"


LocalTime = Annotated[
    ranged("time", 0.0, 86400.0, "a local time", "hr", 3600.0, high_open=True),
    BeforeValidator(_clock),
]


def _eccentricity(value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < 1:
        raise ValueError(f"expected an eccentricity in [0, 1), got {value!r}")
    return float(value)


Eccentricity = Annotated[float, BeforeValidator(_eccentricity)]


# --------------------------------------------------------------------------- orbits


class GeoOrbit(StrictModel):
    """Geosynchronous equatorial (Sec. 3.2): fixed over a longitude."""

    type: Literal["geo"]
    longitude: Angle = 0.0


class SunSynchronousOrbit(StrictModel):
    """Circular sun-synchronous orbit (Sec. 2.2 envelope: 200 to 2500 nmi)."""

    type: Literal["leo-sso"]
    altitude: Altitude = DEFAULT_ALTITUDE_M
    ltan: LocalTime = 10.5 * 3600.0  # local time of the ascending node
    arg_latitude: Angle = 0.0  # position past the node at the start
    j2: bool = True

    @model_validator(mode="after")
    def _reachable(self):
        astro.sun_synchronous_inclination_rad(self.altitude)  # its ValueError is the message
        return self


class EquatorialOrbit(StrictModel):
    """Circular orbit in the Earth's equator."""

    type: Literal["equatorial"]
    altitude: Altitude = DEFAULT_ALTITUDE_M
    arg_latitude: Angle = 0.0
    j2: bool = True


class KeplerOrbitSpec(StrictModel):
    """Mean Keplerian elements in GCRS (J2000) axes, with J2 secular drift."""

    type: Literal["kepler"]
    a: Quantity("length", positive=True)
    e: Eccentricity = 0.0
    i: Angle
    raan: Angle = 0.0
    argp: Angle = 0.0
    mean_anomaly: Angle = 0.0
    epoch: UtcDate | None = None  # of the elements; default: the span start
    j2: bool = True

    @model_validator(mode="after")
    def _perigee(self):
        perigee_m = self.a * (1 - self.e) - astro.R_EARTH_M
        if perigee_m < astro.MIN_ALTITUDE_M:
            raise ValueError(
                f"perigee altitude a (1 - e) - R_E = {perigee_m / 1e3:.1f} km is "
                f"below {astro.MIN_ALTITUDE_M / 1e3:g} km"
            )
        return self


class TleOrbitSpec(StrictModel):
    """A two-line element set propagated with SGP4."""

    type: Literal["tle"]
    file: str  # relative to the study file
    max_age: Quantity("time", positive=True) = 30 * 86400.0  # span within this of the TLE epoch


def _orbit_tag(value):
    return value.get("type") if isinstance(value, dict) else getattr(value, "type", None)


def _check_orbit(value):
    if not isinstance(value, dict) or "type" not in value:
        raise PydanticCustomError(
            "orbit", "expected a mapping with 'type: " + " | ".join(ORBIT_TYPES) + "'"
        )
    if value["type"] not in ORBIT_TYPES:
        raise PydanticCustomError(
            "orbit", f"unknown orbit type {value['type']!r} (expected {', '.join(ORBIT_TYPES)})"
        )
    return value


Orbit = Annotated[
    Union[
        Annotated[GeoOrbit, Tag("geo")],
        Annotated[SunSynchronousOrbit, Tag("leo-sso")],
        Annotated[EquatorialOrbit, Tag("equatorial")],
        Annotated[KeplerOrbitSpec, Tag("kepler")],
        Annotated[TleOrbitSpec, Tag("tle")],
    ],
    Discriminator(_orbit_tag),
    BeforeValidator(_check_orbit),
]


# --------------------------------------------------------------------------- the rest


class Span(StrictModel):
    start: UtcDate | None = None  # default: DEFAULT_START, or a TLE's own epoch
    duration: Quantity("time", positive=True) = 86400.0
    step: Quantity("time", positive=True) = 60.0


class CatalogSpec(StrictModel):
    source: str = "bright"  # bright | table-3-5 | a catalog file
    magnitude: Literal["instrument", "V"] = "instrument"
    mag_limit: Quantity("magnitude") = 3.5
    color_coefficient: float = INSTRUMENT_COLOR_COEFFICIENT
    instrument_offset: Quantity("magnitude") = 0.0


class SkySpec(StrictModel):
    """The stars that can share the search field (Sec. 2.3.1 wrong-star lock), whether or
    not in the catalogue: ``source`` bright | table-3-5 | a catalog file | none (no test),
    cut at the instrument magnitude ``mag_limit``."""

    source: str = "bright"
    mag_limit: Quantity("magnitude", minimum=0) = 6.0


class StructureZoneSpec(StrictModel):
    name: str
    direction: Vector3  # tracker-base axes
    radius: ConeAngle

    @model_validator(mode="after")
    def _direction(self):
        if not any(self.direction):
            raise ValueError("expected a non-zero direction")
        return self


_DEFAULT_ZONE = StructureZoneSpec.model_construct(
    name=MOUNTING_HALF_SPACE.name,
    direction=MOUNTING_HALF_SPACE.direction_tracker,
    radius=MOUNTING_HALF_SPACE.radius_rad,
)


class Exclusions(StrictModel):
    sun: ConeAngle = DEFAULT_RULES.sun_exclusion_rad
    moon: ConeAngle = DEFAULT_RULES.moon_exclusion_rad
    earth_limb_height: Quantity("length", minimum=0) = DEFAULT_RULES.earth_limb_height_m
    structure_margin: ConeAngle = DEFAULT_RULES.structure_margin_rad
    structure: list[StructureZoneSpec] = Field(default_factory=lambda: [_DEFAULT_ZONE])


class Requirement(StrictModel):
    """Sec. 2.2: three stars mutually separated by more than ``separation``; and what a
    mission may require of the result (``pads availability --strict`` exits 1 when one is
    not met): at least ``min_available`` stars at every epoch, three separated stars at
    least ``min_separated_fraction`` of the span, no gap without them longer than
    ``max_gap``."""

    separation: ConeAngle = DEFAULT_RULES.separation_rad
    min_available: Annotated[int, Field(ge=0, le=100_000)] | None = None
    min_separated_fraction: Annotated[float, Field(ge=0, le=1)] | None = None
    max_gap: Quantity("time", minimum=0) | None = None


class SelectionSpec(StrictModel):
    """``max_wrong_lock``: stars whose mean chance of a wrong-star lock over their available
    epochs exceeds this fraction are not chosen."""

    max_stars: Annotated[int, Field(ge=3)] = 50
    target_available: Annotated[int, Field(ge=1)] = 6
    max_wrong_lock: Annotated[float, Field(ge=0, le=1)] = 0.01


class AvailabilityStudy(StudyHeader):
    """A ``pads-availability/1`` study file."""

    orbit: Orbit = GeoOrbit(type="geo")
    span: Span = Span()
    catalog: CatalogSpec = CatalogSpec()
    sky: SkySpec = SkySpec()
    tracker: TrackerSpec = TrackerSpec()
    exclusions: Exclusions = Exclusions()
    requirement: Requirement = Requirement()
    selection: SelectionSpec = SelectionSpec()


# --------------------------------------------------------------------------- conversion


def make_rules(
    tracker: TrackerSpec,
    exclusions: Exclusions,
    separation_rad: float = DEFAULT_RULES.separation_rad,
) -> Rules:
    """The library rules of a study's tracker field and exclusions."""
    return Rules(
        outer_limit_rad=tracker.outer_limit,
        inner_limit_rad=tracker.inner_limit,
        sun_exclusion_rad=exclusions.sun,
        moon_exclusion_rad=exclusions.moon,
        earth_limb_height_m=exclusions.earth_limb_height,
        structure_margin_rad=exclusions.structure_margin,
        structure=tuple(StructureZone(z.name, z.direction, z.radius) for z in exclusions.structure),
        separation_rad=separation_rad,
    )


def make_orbit(spec, epoch: astro.Epoch, tle_text: str | None = None):
    """The library orbit of an orbit spec (``tle_text``: the TLE file's text)."""
    if isinstance(spec, GeoOrbit):
        return astro.geo(epoch, spec.longitude)
    if isinstance(spec, SunSynchronousOrbit):
        return astro.sun_synchronous(
            epoch, spec.altitude, spec.ltan / 3600.0, spec.arg_latitude, spec.j2
        )
    if isinstance(spec, EquatorialOrbit):
        return astro.equatorial(epoch, spec.altitude, spec.arg_latitude, spec.j2)
    if isinstance(spec, KeplerOrbitSpec):
        return astro.kepler(
            epoch,
            spec.a,
            spec.e,
            spec.i,
            spec.raan,
            spec.argp,
            spec.mean_anomaly,
            astro.parse_utc(spec.epoch) if spec.epoch else None,
            spec.j2,
        )
    return astro.tle(epoch, tle_text)
