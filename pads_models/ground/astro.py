"""Shared astrodynamics: epochs, Sun/Moon/Earth ephemerides, orbits and the earth-pointing
vehicle attitude of the Section 3.2 set-up (report Sec. 2.2 orbit envelope, Sec. 3.2,
report-reading.md Sec. 6.1).

Frame.  Every ``*_eci`` vector is in GCRS axes (the ICRS orientation, within 23 mas of the
mean equator and equinox of J2000), geocentric.  The report's ECI is the mean equator of its
star catalogue (about 1966 for Table 3-5); ``pads_models.ground.catalog`` carries each catalogue
into GCRS, so stars, orbits and ephemerides always share one frame.  Orbits defined by the
Earth (geo, equatorial, sun-synchronous) are built in the true equator and equinox of their
epoch and rotated into GCRS once, with the precession-nutation matrix of that epoch (the
equator then drifts by 20 arcsec a year, which is neglected over a span).

Time.  An ``Epoch`` is read from a UTC date; arrays of times are seconds of TT from it
(``t_s``).  ``jd_tt`` arguments are TT Julian dates; TDB is taken equal to TT (< 2 ms) and UT1
equal to UTC (|DUT1| < 0.9 s, 13 arcsec of Earth rotation).  Leap seconds inside a span are
ignored: ``t_s`` is uniform.

Units: SI (metres, seconds, radians); arrays are batch-first, ``(n, 3)`` vectors and
``(n, 3, 3)`` matrices.  pyerfa provides the IAU 2006/2000A precession-nutation, the Earth's
ephemeris (``epv00``, VSOP2000-fitted, about 5 km) and the Moon (``moon98``, about 10 arcsec).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field
from datetime import datetime, timezone

import erfa
import numpy as np

# --------------------------------------------------------------------------- constants

GM_EARTH_M3_PER_S2 = 3.986004418e14  # IERS 2010 / WGS 84
R_EARTH_M = 6378137.0  # WGS 84 equatorial radius
J2_EARTH = 1.08262668e-3  # EGM2008 zonal coefficient (unnormalised)
EARTH_ROTATION_RAD_PER_S = 7.2921158553e-5  # sidereal rate (IERS), relative to the equinox
SUN_MEAN_MOTION_RAD_PER_S = 2 * math.pi / (365.2421897 * 86400.0)  # tropical year
AU_M = erfa.DAU  # 149 597 870 700 m
DAY_S = erfa.DAYSEC
GEO_RADIUS_M = (GM_EARTH_M3_PER_S2 / EARTH_ROTATION_RAD_PER_S**2) ** (1 / 3)  # 42 164.17 km
MIN_ALTITUDE_M = 100e3  # below this an orbit decays within hours
FIRST_YEAR, LAST_YEAR = 1900, 2100  # the dates read (ERFA's leap seconds, ephemerides)
CATALOG_EPOCH_YEARS = (1800.0, 2200.0)  # a star catalogue's epoch or equinox


# --------------------------------------------------------------------------- time


@dataclass(frozen=True)
class Epoch:
    """An instant: the UTC text it was read from and its Julian dates (UT1 = UTC)."""

    utc: str
    jd_utc: float
    jd_tt: float

    @property
    def jd_ut1(self) -> float:
        return self.jd_utc

    @property
    def ut_hours(self) -> float:
        """UTC time of day in hours."""
        return ((self.jd_utc - 0.5) % 1.0) * 24.0

    def jd_tt_at(self, t_s: np.ndarray) -> np.ndarray:
        """TT Julian dates ``t_s`` seconds after this epoch."""
        return self.jd_tt + np.asarray(t_s, dtype=float) / DAY_S


def _quiet(func, *args):
    """Call an ERFA function; its 'dubious year' warning (dates before 1960 or past the
    leap-second table) is expected here: TAI - UTC simply stays at its last value."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", erfa.ErfaWarning)
        return func(*args)


def parse_utc(text: str) -> Epoch:
    """``"2026-03-20T12:00:00Z"`` (ISO 8601; a date alone is midnight; no zone means UTC)
    -> Epoch.  Raises ValueError for text that is not a date between 1900 and 2100."""
    if not isinstance(text, str):
        raise ValueError(f"expected a UTC date such as 2026-03-20T00:00:00Z, got {text!r}")
    try:
        when = datetime.fromisoformat(text.strip())
    except ValueError:
        raise ValueError(
            f"expected a UTC date such as 2026-03-20T00:00:00Z, got {text!r}"
        ) from None
    if when.tzinfo is not None:
        when = when.astimezone(timezone.utc).replace(tzinfo=None)
    if not FIRST_YEAR <= when.year <= LAST_YEAR:
        raise ValueError(
            f"expected a date between {FIRST_YEAR} and {LAST_YEAR} (the "
            f"ephemerides' range), got {text!r}"
        )
    seconds = when.second + when.microsecond * 1e-6
    u1, u2 = _quiet(
        erfa.dtf2d, "UTC", when.year, when.month, when.day, when.hour, when.minute, seconds
    )
    a1, a2 = _quiet(erfa.utctai, u1, u2)
    t1, t2 = erfa.taitt(a1, a2)
    return Epoch(when.isoformat() + "Z", float(u1 + u2), float(t1 + t2))


LAST_JD_UTC = float(sum(erfa.cal2jd(LAST_YEAR + 1, 1, 1)))
"""UTC Julian date of 2101-01-01T00:00:00: the end of the dates ``parse_utc`` reads."""


def date_text(jd_utc: float) -> str:
    """A UTC Julian date as ``YYYY-MM-DD``, or ``year 3.2e+292`` far outside the calendar."""
    if math.isfinite(jd_utc) and abs(jd_utc) < 1e9:
        y, m, d, _ = _quiet(erfa.jd2cal, jd_utc, 0.0)
        return f"{int(y):04d}-{int(m):02d}-{int(d):02d}"
    return f"year {2000.0 + (jd_utc - erfa.DJ00) / 365.25:.3g}"


def check_span(epoch: Epoch, duration_s: float) -> None:
    """Raise ValueError unless a span of ``duration_s`` from ``epoch`` ends by the end of
    2100, the last year of the dates and ephemerides (``parse_utc`` checks the start)."""
    end = epoch.jd_utc + duration_s / DAY_S
    if not end <= LAST_JD_UTC:
        raise ValueError(
            f"the span ends on {date_text(end)} ({epoch.utc} + "
            f"{duration_s / (365.25 * DAY_S):.4g} yr), after {LAST_YEAR}: the "
            f"ephemerides cover {FIRST_YEAR} to {LAST_YEAR}"
        )


def julian_epoch_jd(year: float) -> float:
    """TT Julian date of the Julian epoch J<year> (J1991.25 -> 2448349.0625)."""
    return float(sum(erfa.epj2jd(year)))


def besselian_epoch_jd(year: float) -> float:
    """TT Julian date of the Besselian epoch B<year> (catalogues before 1984)."""
    return float(sum(erfa.epb2jd(year)))


_EPOCH = re.compile(r"^([JB])([0-9]{1,4}(?:\.[0-9]*)?)$")


def epoch_jd(text: str) -> float:
    """``"J2000.0"``, ``"J1991.25"`` or ``"B1966.0"`` -> TT Julian date.  Raises ValueError
    for anything else, or a year outside ``CATALOG_EPOCH_YEARS`` (1800 to 2200)."""
    text = text.strip()
    match = _EPOCH.match(text)
    low, high = CATALOG_EPOCH_YEARS
    if not match:
        raise ValueError(f"expected an epoch such as J2000.0 or B1966.0, got {text!r}")
    year = float(match.group(2))
    if not low <= year <= high:
        raise ValueError(
            f"expected an epoch such as J2000.0 or B1966.0 between {low:g} and "
            f"{high:g}, got {text!r}"
        )
    return julian_epoch_jd(year) if match.group(1) == "J" else besselian_epoch_jd(year)


def julian_year(jd_tt: float) -> float:
    """Julian epoch (years) of a TT Julian date."""
    return float(erfa.epj(jd_tt, 0.0))


# --------------------------------------------------------------------------- frames


def rot_z(angle_rad: np.ndarray) -> np.ndarray:
    """Frame rotation about z (ERFA's R3): components in a frame turned by +angle."""
    a = np.asarray(angle_rad, dtype=float)
    c, s, z, o = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack(
        [np.stack([c, s, z], -1), np.stack([-s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


def precession_matrix(jd_tt: np.ndarray) -> np.ndarray:
    """GCRS -> mean equator and equinox of date (IAU 2006, with frame bias), (..., 3, 3)."""
    return erfa.pmat06(np.asarray(jd_tt, dtype=float), 0.0)


def precession_nutation_matrix(jd_tt: np.ndarray) -> np.ndarray:
    """GCRS -> true equator and equinox of date (IAU 2006/2000A), (..., 3, 3)."""
    return erfa.pnm06a(np.asarray(jd_tt, dtype=float), 0.0)


def gast_rad(jd_ut1: np.ndarray, jd_tt: np.ndarray) -> np.ndarray:
    """Greenwich apparent sidereal time (IAU 2006/2000A), radians."""
    return erfa.gst06a(np.asarray(jd_ut1, dtype=float), 0.0, np.asarray(jd_tt, dtype=float), 0.0)


def gmst_rad(jd_ut1: np.ndarray, jd_tt: np.ndarray) -> np.ndarray:
    """Greenwich mean sidereal time (IAU 2006), radians."""
    return erfa.gmst06(np.asarray(jd_ut1, dtype=float), 0.0, np.asarray(jd_tt, dtype=float), 0.0)


def teme_to_gcrs_matrix(epoch: Epoch) -> np.ndarray:
    """TEME (the frame of SGP4 and TLEs: true equator, mean equinox of date) -> GCRS at an
    epoch: r_tod = R3(-eqeq) r_teme, r_gcrs = NPB^T r_tod (Vallado et al. 2006, AIAA
    2006-6753, with the IAU 2006/2000A models in place of IAU 1976/1980: < 0.1 arcsec)."""
    eqeq = erfa.ee06a(epoch.jd_tt, 0.0)
    return precession_nutation_matrix(epoch.jd_tt).T @ rot_z(-eqeq)


# --------------------------------------------------------------------------- ephemerides


def earth_pv_bary(jd_tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Earth's barycentric position (au) and velocity (au/day), GCRS axes (erfa.epv00)."""
    _, pvb = _quiet(erfa.epv00, np.asarray(jd_tt, dtype=float), 0.0)
    return pvb["p"], pvb["v"]


def earth_velocity_bary_m_per_s(jd_tt: np.ndarray) -> np.ndarray:
    """Earth's velocity relative to the solar-system barycentre (m/s), (..., 3): the
    annual-aberration velocity of Sec. 5.2.2 (about 29.8 km/s)."""
    return earth_pv_bary(jd_tt)[1] * (AU_M / DAY_S)


def sun_position_eci_m(jd_tt: np.ndarray) -> np.ndarray:
    """Geocentric position of the Sun (m), (..., 3) (erfa.epv00)."""
    pvh, _ = _quiet(erfa.epv00, np.asarray(jd_tt, dtype=float), 0.0)
    return -pvh["p"] * AU_M


def sun_direction_eci(jd_tt: np.ndarray) -> np.ndarray:
    """Unit vector from the Earth's centre to the Sun, (..., 3)."""
    p = sun_position_eci_m(jd_tt)
    return p / np.linalg.norm(p, axis=-1, keepdims=True)


def moon_position_eci_m(jd_tt: np.ndarray) -> np.ndarray:
    """Geocentric position of the Moon (m), (..., 3) (erfa.moon98, Meeus' series)."""
    pv = _quiet(erfa.moon98, np.asarray(jd_tt, dtype=float), 0.0)
    return pv["p"] * AU_M


def moon_direction_eci(jd_tt: np.ndarray) -> np.ndarray:
    """Unit vector from the Earth's centre to the Moon, (..., 3)."""
    p = moon_position_eci_m(jd_tt)
    return p / np.linalg.norm(p, axis=-1, keepdims=True)


# --------------------------------------------------------------------------- orbits


@dataclass(frozen=True)
class GeostationaryOrbit:
    """A geostationary satellite: fixed over ``longitude_rad`` on the equator at the
    geostationary radius (a sidereal day period: 42 164.17 km, 3.0747 km/s)."""

    epoch: Epoch
    longitude_rad: float = 0.0
    name: str = "geo"
    _phase0: float = field(init=False, repr=False)
    _gcrs_from_tod: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        gast = float(gast_rad(self.epoch.jd_ut1, self.epoch.jd_tt))
        object.__setattr__(self, "_phase0", gast + self.longitude_rad)
        object.__setattr__(self, "_gcrs_from_tod", precession_nutation_matrix(self.epoch.jd_tt).T)

    @property
    def period_s(self) -> float:
        return 2 * math.pi / EARTH_ROTATION_RAD_PER_S

    def state_eci(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and velocity (m/s) at ``t_s`` seconds from the epoch, (n, 3) each."""
        theta = self._phase0 + EARTH_ROTATION_RAD_PER_S * np.atleast_1d(
            np.asarray(t_s, dtype=float)
        )
        c, s, z = np.cos(theta), np.sin(theta), np.zeros_like(theta)
        r = GEO_RADIUS_M * np.stack([c, s, z], -1)
        v = GEO_RADIUS_M * EARTH_ROTATION_RAD_PER_S * np.stack([-s, c, z], -1)
        return r @ self._gcrs_from_tod.T, v @ self._gcrs_from_tod.T


def j2_rates(a_m: float, e: float, i_rad: float) -> tuple[float, float, float]:
    """Secular J2 rates (rad/s) of the node, the argument of perigee and the mean anomaly
    (Vallado, *Fundamentals of Astrodynamics*, Sec. 9.6; first order in J2)."""
    n = math.sqrt(GM_EARTH_M3_PER_S2 / a_m**3)
    k = 1.5 * n * J2_EARTH * (R_EARTH_M / (a_m * (1 - e * e))) ** 2
    ci = math.cos(i_rad)
    return (
        -k * ci,
        0.5 * k * (5 * ci * ci - 1),
        n + 0.5 * k * math.sqrt(1 - e * e) * (3 * ci * ci - 1),
    )


def solve_kepler(mean_anomaly_rad: np.ndarray, e: float) -> np.ndarray:
    """Eccentric anomaly E with E - e sin E = M (Newton's method, converged to 1e-14)."""
    m = np.mod(np.asarray(mean_anomaly_rad, dtype=float), 2 * math.pi)
    big_e = m + e * np.sin(m) if e < 0.8 else np.full_like(m, math.pi)
    for _ in range(50):
        step = (big_e - e * np.sin(big_e) - m) / (1 - e * np.cos(big_e))
        big_e = big_e - step
        if np.all(np.abs(step) < 1e-14):
            break
    return big_e


@dataclass(frozen=True)
class KeplerOrbit:
    """Keplerian elements with optional J2 secular drift of the node, the argument of
    perigee and the mean anomaly, in a frame given by ``frame_from_gcrs`` (identity: the
    elements refer to GCRS / J2000 axes).  Angles in radians, ``a_m`` in metres; the
    elements are mean elements at ``epoch``.  The velocity is the two-body velocity of the
    drifting ellipse (the drift adds < 2 m/s)."""

    epoch: Epoch
    a_m: float
    e: float
    i_rad: float
    raan_rad: float
    argp_rad: float
    mean_anomaly_rad: float
    j2: bool = True
    frame_from_gcrs: np.ndarray = field(default_factory=lambda: np.eye(3))
    name: str = "kepler"

    def __post_init__(self):
        if not 0 <= self.e < 1:
            raise ValueError(f"expected an eccentricity in [0, 1), got {self.e:g}")
        if self.a_m * (1 - self.e) - R_EARTH_M < MIN_ALTITUDE_M:
            raise ValueError(
                f"perigee altitude {(self.a_m * (1 - self.e) - R_EARTH_M) / 1e3:.1f}"
                f" km is below {MIN_ALTITUDE_M / 1e3:g} km"
            )

    @property
    def rates_rad_per_s(self) -> tuple[float, float, float]:
        """(dRAAN/dt, dargp/dt, dM/dt)."""
        if self.j2:
            return j2_rates(self.a_m, self.e, self.i_rad)
        return 0.0, 0.0, math.sqrt(GM_EARTH_M3_PER_S2 / self.a_m**3)

    @property
    def period_s(self) -> float:
        """Anomalistic period (perigee to perigee)."""
        return 2 * math.pi / self.rates_rad_per_s[2]

    def state_eci(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and velocity (m/s) at ``t_s`` seconds from the epoch, (n, 3) each."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        raan_dot, argp_dot, m_dot = self.rates_rad_per_s
        raan = self.raan_rad + raan_dot * t
        argp = self.argp_rad + argp_dot * t
        big_e = solve_kepler(self.mean_anomaly_rad + m_dot * t, self.e)
        e, a = self.e, self.a_m
        b = a * math.sqrt(1 - e * e)
        cos_e, sin_e = np.cos(big_e), np.sin(big_e)
        x, y = a * (cos_e - e), b * sin_e
        rdot = math.sqrt(GM_EARTH_M3_PER_S2 * a) / (a * (1 - e * cos_e))
        vx, vy = -rdot * sin_e, rdot * cos_e * math.sqrt(1 - e * e)
        # perifocal -> element frame: R3(-raan) R1(-i) R3(-argp)
        co, so, ci, si = np.cos(raan), np.sin(raan), math.cos(self.i_rad), math.sin(self.i_rad)
        cw, sw = np.cos(argp), np.sin(argp)
        p_hat = np.stack([co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si], -1)
        q_hat = np.stack([-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si], -1)
        r = x[:, None] * p_hat + y[:, None] * q_hat
        v = vx[:, None] * p_hat + vy[:, None] * q_hat
        return r @ self.frame_from_gcrs, v @ self.frame_from_gcrs


def _check_altitude(altitude_m: float) -> None:
    if not altitude_m >= MIN_ALTITUDE_M:
        raise ValueError(
            f"expected an altitude of at least {MIN_ALTITUDE_M / 1e3:g} km, "
            f"got {altitude_m / 1e3:g} km"
        )


def sun_synchronous_inclination_rad(altitude_m: float, e: float = 0.0) -> float:
    """Inclination whose J2 nodal drift follows the mean Sun (0.9856 deg/day):
    cos i = -(2/3) dOmega/dt a^(7/2) (1 - e^2)^2 / (J2 R^2 sqrt(mu)).  Raises ValueError
    above the highest sun-synchronous altitude (about 5 970 km, where i = 180 deg)."""
    _check_altitude(altitude_m)
    a = R_EARTH_M + altitude_m
    cos_i = (
        -(2.0 / 3.0)
        * SUN_MEAN_MOTION_RAD_PER_S
        * a**3.5
        * (1 - e * e) ** 2
        / (J2_EARTH * R_EARTH_M**2 * math.sqrt(GM_EARTH_M3_PER_S2))
    )
    if cos_i < -1:
        top = (
            1.5
            * J2_EARTH
            * R_EARTH_M**2
            * math.sqrt(GM_EARTH_M3_PER_S2)
            / SUN_MEAN_MOTION_RAD_PER_S
        ) ** (2 / 7) - R_EARTH_M
        raise ValueError(
            f"no sun-synchronous orbit at {altitude_m / 1e3:g} km "
            f"(the highest is {top / 1e3:.0f} km)"
        )
    return math.acos(cos_i)


def geo(epoch: Epoch, longitude_rad: float = 0.0) -> GeostationaryOrbit:
    """The Section 3.2 orbit: geosynchronous equatorial, over ``longitude_rad``."""
    return GeostationaryOrbit(epoch, float(longitude_rad))


def sun_synchronous(
    epoch: Epoch,
    altitude_m: float,
    ltan_hours: float,
    arg_latitude_rad: float = 0.0,
    j2: bool = True,
) -> KeplerOrbit:
    """Circular sun-synchronous orbit: inclination from J2 for the altitude, ascending node
    at local mean solar time ``ltan_hours``, ``arg_latitude_rad`` past the node at the
    epoch.  The node's right ascension (true equator of the epoch) is
    GAST + 15 deg/h (LTAN - UT): the meridian whose mean solar time is the LTAN."""
    i = sun_synchronous_inclination_rad(altitude_m)
    raan = float(gast_rad(epoch.jd_ut1, epoch.jd_tt)) + (ltan_hours - epoch.ut_hours) * (
        math.pi / 12
    )
    return KeplerOrbit(
        epoch,
        R_EARTH_M + altitude_m,
        0.0,
        i,
        raan % (2 * math.pi),
        0.0,
        arg_latitude_rad,
        j2,
        precession_nutation_matrix(epoch.jd_tt),
        "leo-sso",
    )


def equatorial(
    epoch: Epoch, altitude_m: float, arg_latitude_rad: float = 0.0, j2: bool = True
) -> KeplerOrbit:
    """Circular prograde orbit in the Earth's true equator of the epoch; at the epoch the
    satellite is ``arg_latitude_rad`` east of the equinox."""
    _check_altitude(altitude_m)
    return KeplerOrbit(
        epoch,
        R_EARTH_M + altitude_m,
        0.0,
        0.0,
        0.0,
        0.0,
        arg_latitude_rad,
        j2,
        precession_nutation_matrix(epoch.jd_tt),
        "equatorial",
    )


def kepler(
    epoch: Epoch,
    a_m: float,
    e: float,
    i_rad: float,
    raan_rad: float,
    argp_rad: float,
    mean_anomaly_rad: float,
    elements_epoch: Epoch | None = None,
    j2: bool = True,
) -> KeplerOrbit:
    """An orbit from mean Keplerian elements in GCRS (J2000) axes, given at
    ``elements_epoch`` (default: the study epoch) and propagated with the J2 secular
    drift to the study epoch, from which ``state_eci`` counts time."""
    orbit = KeplerOrbit(
        elements_epoch or epoch, a_m, e, i_rad, raan_rad, argp_rad, mean_anomaly_rad, j2
    )
    dt = (epoch.jd_tt - orbit.epoch.jd_tt) * DAY_S
    raan_dot, argp_dot, m_dot = orbit.rates_rad_per_s
    return KeplerOrbit(
        epoch,
        a_m,
        e,
        i_rad,
        raan_rad + raan_dot * dt,
        argp_rad + argp_dot * dt,
        mean_anomaly_rad + m_dot * dt,
        j2,
    )


# --------------------------------------------------------------------------- TLE / SGP4


def _tle_checksum(line: str) -> int:
    return sum(int(c) if c.isdigit() else c == "-" for c in line[:68]) % 10


def parse_tle(text: str) -> tuple[str, str, str]:
    """(name, line1, line2) of the first element set in a TLE text (an optional title line
    first).  Raises ValueError naming the line for anything malformed: a wrong line number,
    length or checksum, a field that is not a number, or lines of different satellites."""
    from sgp4.earth_gravity import wgs72
    from sgp4.io import twoline2rv

    lines = [(n, ln.rstrip()) for n, ln in enumerate(text.splitlines(), 1) if ln.strip()]
    if len(lines) < 2:
        raise ValueError(
            "expected two TLE lines (an optional title line first), "
            f"found {len(lines)} non-empty line(s)"
        )
    name = ""
    if not lines[0][1].startswith("1 ") and len(lines) >= 3:
        name, lines = lines[0][1].strip(), lines[1:]
    (n1, line1), (n2, line2) = lines[0], lines[1]
    for n, line, first in ((n1, line1, "1 "), (n2, line2, "2 ")):
        if not line.startswith(first):
            raise ValueError(
                f"line {n}: expected a TLE line starting with '{first}', got {line[:20]!r}"
            )
        if len(line) != 69:
            raise ValueError(f"line {n}: expected 69 characters, got {len(line)}")
        if not line[68].isdigit() or int(line[68]) != _tle_checksum(line):
            raise ValueError(
                f"line {n}: checksum {line[68]!r} does not match the line "
                f"(expected {_tle_checksum(line)})"
            )
    if line1[2:7] != line2[2:7]:
        raise ValueError(
            f"lines {n1} and {n2} are of different satellites "
            f"({line1[2:7].strip()} and {line2[2:7].strip()})"
        )
    try:
        twoline2rv(line1, line2, wgs72)
    except ValueError as exc:
        detail = str(exc).strip().splitlines()[0]
        raise ValueError(f"lines {n1}-{n2}: not a valid element set ({detail})") from None
    return name, line1, line2


@dataclass(frozen=True)
class TleOrbit:
    """An orbit propagated with SGP4 (Vallado's sgp4 package, WGS 72 constants, as the
    element sets are fitted) from a two-line element set.  SGP4 gives TEME vectors; they
    are rotated into GCRS with the TEME -> GCRS matrix of the study epoch (the equinox
    moves by 0.14 arcsec a day, negligible over a span).  Accuracy is that of the TLE
    itself: about 1 km at its epoch, growing by a few km a day."""

    epoch: Epoch
    line1: str
    line2: str
    title: str = ""
    name: str = "tle"
    _sat: object = field(init=False, repr=False)
    _gcrs_from_teme: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        from sgp4.api import WGS72, Satrec

        object.__setattr__(self, "_sat", Satrec.twoline2rv(self.line1, self.line2, WGS72))
        object.__setattr__(self, "_gcrs_from_teme", teme_to_gcrs_matrix(self.epoch))

    def __reduce__(self):  # sgp4's Satrec is not picklable: made again from the TLE
        return (TleOrbit, (self.epoch, self.line1, self.line2, self.title, self.name))

    @property
    def tle_epoch_jd_utc(self) -> float:
        return self._sat.jdsatepoch + self._sat.jdsatepochF

    @property
    def period_s(self) -> float:
        return 2 * math.pi / (self._sat.no_kozai / 60.0)

    def state_eci(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and velocity (m/s) at ``t_s`` seconds from the epoch, (n, 3) each.
        Raises ValueError where SGP4 fails (decay, eccentricity out of range)."""
        from sgp4.api import SGP4_ERRORS

        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        jd = np.full(t.shape, math.floor(self.epoch.jd_utc - 0.5) + 0.5)
        fr = (self.epoch.jd_utc - jd) + t / DAY_S
        err, r_km, v_km_s = self._sat.sgp4_array(jd, fr)
        if np.any(err):
            k = int(np.flatnonzero(err)[0])
            raise ValueError(
                f"SGP4 failed {t[k] / DAY_S:.3f} days after the study epoch: "
                f"{SGP4_ERRORS.get(int(err[k]), err[k])}"
            )
        return (r_km * 1e3) @ self._gcrs_from_teme.T, (v_km_s * 1e3) @ self._gcrs_from_teme.T


def tle_epoch_utc(text: str) -> str:
    """The epoch of a TLE's element set as UTC text (``2008-09-20T12:25:40.104Z``), to the
    millisecond."""
    from sgp4.api import WGS72, Satrec

    _, line1, line2 = parse_tle(text)
    sat = Satrec.twoline2rv(line1, line2, WGS72)
    y, m, d, frac = _quiet(erfa.jd2cal, sat.jdsatepoch, sat.jdsatepochF)
    ms = round(frac * DAY_S * 1000)
    h, rest = divmod(ms, 3_600_000)
    mi, rest = divmod(rest, 60_000)
    return f"{int(y):04d}-{int(m):02d}-{int(d):02d}T{h:02d}:{mi:02d}:{rest / 1000:06.3f}Z"


def tle(epoch: Epoch, text: str) -> TleOrbit:
    """An SGP4 orbit from TLE text (see ``parse_tle``)."""
    title, line1, line2 = parse_tle(text)
    return TleOrbit(epoch, line1, line2, title)


# --------------------------------------------------------------------------- attitude


def lvlh_from_eci(r_m: np.ndarray, v_m_per_s: np.ndarray) -> np.ndarray:
    """C_pads_from_eci of the earth-pointing vehicle (report-reading.md Sec. 6.1): rows are the
    PADS axes in ECI, x = y cross z (along the velocity on a circular orbit: east in GEO,
    roll), y = -orbit normal (south in an equatorial orbit, pitch), z = nadir (yaw).
    Shapes (n, 3) -> (n, 3, 3)."""
    r = np.asarray(r_m, dtype=float)
    h = np.cross(r, np.asarray(v_m_per_s, dtype=float))
    z = -r / np.linalg.norm(r, axis=-1, keepdims=True)
    y = -h / np.linalg.norm(h, axis=-1, keepdims=True)
    return np.stack([np.cross(y, z), y, z], -2)


A_TB_GEO_NORTH = np.diag([1.0, -1.0, -1.0])
"""Report default tracker mount: x1_T (outer gimbal axis) = PADS x (east), x2_T (boresight
at zero gimbal angles) = -PADS y (the orbit normal: north in GEO), x3_T = -PADS z (zenith)."""


def earth_angular_radius_rad(r_m: np.ndarray, height_m: float = 0.0) -> np.ndarray:
    """Angular radius, seen from ``r_m`` (..., 3), of a sphere of radius R_E + height_m
    (the Earth's limb raised by an atmosphere margin).  Spherical Earth, equatorial radius."""
    dist = np.linalg.norm(np.asarray(r_m, dtype=float), axis=-1)
    return np.arcsin(np.minimum((R_EARTH_M + height_m) / dist, 1.0))
