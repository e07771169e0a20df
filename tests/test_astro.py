"""pads_models.ground.astro: epochs, ephemerides, orbits and the LVLH attitude against closed forms,
published values and ERFA's own routines."""

import math

import erfa
import numpy as np
import pytest

from pads_models.flight.tracker_reference import boresight
from pads_models.ground import astro
from pads_models.ground.tracker_geometry import tracker_mount

ISS_TLE = """ISS (ZARYA)
1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927
2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537
"""
DEG = math.pi / 180


def ra_dec_deg(u):
    return math.degrees(math.atan2(u[1], u[0])) % 360, math.degrees(math.asin(u[2]))


# --------------------------------------------------------------------------- time


def test_utc_to_tt():
    e = astro.parse_utc("2026-03-20T00:00:00Z")
    assert (e.jd_tt - e.jd_utc) * 86400 == pytest.approx(37 + 32.184, abs=1e-4)
    assert e.jd_utc == 2461119.5
    assert astro.parse_utc("2026-03-20").jd_utc == e.jd_utc  # a date alone: midnight
    assert astro.parse_utc("2026-03-20T02:00:00+02:00").jd_utc == e.jd_utc
    assert e.ut_hours == 0.0 and astro.parse_utc("2026-03-20T10:30:00").ut_hours == 10.5
    # 1966: TAI - UTC of the rubber-second era (ERFA's table), 4.5153 s on 20 March
    e66 = astro.parse_utc("1966-03-20T00:00:00")
    assert (e66.jd_tt - e66.jd_utc) * 86400 == pytest.approx(4.515346 + 32.184, abs=1e-4)


@pytest.mark.parametrize("text", ["2026-13-45", "yesterday", "", "1850-01-01", "2026/03/20"])
def test_bad_dates(text):
    with pytest.raises(ValueError, match="expected a"):
        astro.parse_utc(text)


def test_epochs():
    assert astro.epoch_jd("J2000.0") == erfa.DJ00
    assert astro.epoch_jd("J1991.25") == pytest.approx(2448349.0625, abs=1e-9)
    assert astro.epoch_jd("B1950.0") == pytest.approx(2433282.4235, abs=1e-4)
    with pytest.raises(ValueError):
        astro.epoch_jd("1966")


# --------------------------------------------------------------------------- ephemerides


def test_sun_at_equinox_and_j2000():
    # March equinox 2026: 20 March 14:46 UTC; the apparent Sun crosses RA 0, Dec 0
    jd = astro.parse_utc("2026-03-20T14:46:00Z").jd_tt
    ra, dec = ra_dec_deg(astro.precession_nutation_matrix(jd) @ astro.sun_direction_eci(jd))
    assert min(ra, 360 - ra) < 0.02 and abs(dec) < 0.01
    # J2000.0: apparent RA 281.28 deg, Dec -23.03 deg (Astronomical Almanac 2000)
    jd = erfa.DJ00
    ra, dec = ra_dec_deg(astro.precession_nutation_matrix(jd) @ astro.sun_direction_eci(jd))
    assert ra == pytest.approx(281.28, abs=0.01) and dec == pytest.approx(-23.03, abs=0.01)


def test_sun_distance_perihelion_aphelion():
    jd = astro.parse_utc("2026-01-01").jd_tt + np.arange(366.0)
    dist_au = np.linalg.norm(astro.sun_position_eci_m(jd), axis=1) / astro.AU_M
    assert dist_au.min() == pytest.approx(0.98330, abs=3e-5)  # 3 January 2026
    assert dist_au.max() == pytest.approx(1.01664, abs=3e-5)  # 6 July 2026
    assert np.argmin(dist_au) in (1, 2, 3) and 182 <= np.argmax(dist_au) <= 187


def test_moon_at_eclipses():
    # total lunar eclipse 2022-11-08 10:59 UTC: the Moon within the umbra (0.7 deg) of the
    # antisolar point; total solar eclipse 2024-04-08 18:17 UTC: geocentric conjunction
    # within the Moon's horizontal parallax (0.95 deg) plus the two radii (0.5 deg)
    for date, expected, tol in (
        ("2022-11-08T10:59:00Z", 180.0, 0.7),
        ("2024-04-08T18:17:00Z", 0.0, 1.5),
    ):
        jd = astro.parse_utc(date).jd_tt
        elongation = math.degrees(
            math.acos(astro.sun_direction_eci(jd) @ astro.moon_direction_eci(jd))
        )
        assert abs(elongation - expected) < tol
    jd = astro.parse_utc("2026-01-01").jd_tt + np.arange(0, 365, 0.25)
    dist_km = np.linalg.norm(astro.moon_position_eci_m(jd), axis=1) / 1e3
    assert 356_000 < dist_km.min() < 360_000 and 404_000 < dist_km.max() < 407_000


def test_earth_barycentric_velocity():
    jd = astro.parse_utc("2026-01-01").jd_tt + np.arange(0, 366, 5.0)
    v = astro.earth_velocity_bary_m_per_s(jd)
    speed = np.linalg.norm(v, axis=1)
    assert 29.25e3 < speed.min() < 29.32e3 and 30.25e3 < speed.max() < 30.32e3
    # nearly perpendicular to the Sun (orbital eccentricity: < 1 deg; barycentre: 13 m/s)
    cos = np.sum(v / speed[:, None] * astro.sun_direction_eci(jd), axis=1)
    assert np.abs(cos).max() < 0.02


# --------------------------------------------------------------------------- orbits


def test_geo_radius_speed_period_and_longitude():
    epoch = astro.parse_utc("2026-03-20T00:00:00Z")
    orbit = astro.geo(epoch, 75 * DEG)
    t = np.linspace(0, 86400, 97)
    r, v = orbit.state_eci(t)
    assert np.linalg.norm(r, axis=1) == pytest.approx(42_164_170, abs=10)  # report-reading.md 6.1
    assert np.linalg.norm(v, axis=1) == pytest.approx(3074.66, abs=0.01)
    assert orbit.period_s == pytest.approx(86164.0905, abs=1e-3)  # sidereal day
    # in the true equator of date, fixed over 75 deg E: RA - GAST = longitude (1 arcsec)
    jd_tt, jd_ut1 = epoch.jd_tt_at(t), epoch.jd_ut1 + t / 86400
    r_tod = np.einsum("ij,nj->ni", astro.precession_nutation_matrix(epoch.jd_tt), r)
    assert np.abs(r_tod[:, 2]).max() < 1e-3
    lon = np.arctan2(r_tod[:, 1], r_tod[:, 0]) - astro.gast_rad(jd_ut1, jd_tt)
    assert np.abs(np.angle(np.exp(1j * (lon - 75 * DEG)))).max() < 5e-6


@pytest.mark.parametrize(
    "altitude_km, inclination_deg",
    [
        (705, 98.2),  # Landsat 8 (NASA)
        (800, 98.6),  # Wertz & Larson, Space Mission Analysis and Design
        (500, 97.4),
    ],
)
def test_sun_synchronous_inclination(altitude_km, inclination_deg):
    i = astro.sun_synchronous_inclination_rad(altitude_km * 1e3)
    assert math.degrees(i) == pytest.approx(inclination_deg, abs=0.03)


def test_sun_synchronous_limits():
    # the report's envelope tops out at 2500 nmi = 4630 km: still sun-synchronous
    assert math.degrees(astro.sun_synchronous_inclination_rad(4630e3)) == pytest.approx(
        131.9, abs=0.2
    )
    with pytest.raises(ValueError, match="no sun-synchronous orbit"):
        astro.sun_synchronous_inclination_rad(6500e3)
    with pytest.raises(ValueError, match="at least 100 km"):
        astro.sun_synchronous_inclination_rad(90e3)


def test_sun_synchronous_node_follows_the_sun():
    """The node's local solar time stays at the LTAN, within the equation of time (16 min)
    and the J2 model, over half a year."""
    epoch = astro.parse_utc("2026-03-20T00:00:00Z")
    orbit = astro.sun_synchronous(epoch, 800e3, 10.5)
    assert math.degrees(orbit.rates_rad_per_s[0]) * 86400 == pytest.approx(0.98565, abs=1e-4)
    for days in (0.0, 30.0, 91.0, 182.0):
        t = np.array([days * 86400])
        r, v = orbit.state_eci(t)
        h = np.cross(r[0], v[0])
        node = np.cross([0, 0, 1.0], astro.precession_nutation_matrix(epoch.jd_tt) @ h)
        sun = (
            astro.precession_nutation_matrix(epoch.jd_tt)
            @ astro.sun_direction_eci(epoch.jd_tt_at(t))[0]
        )
        hours = 12 + math.degrees(math.atan2(node[1], node[0]) - math.atan2(sun[1], sun[0])) / 15
        assert (hours - 10.5 + 12) % 24 - 12 == pytest.approx(0, abs=0.3)


def test_kepler_two_body_closed_forms():
    epoch = astro.parse_utc("2026-01-01")
    a, e = 7_000e3 / 0.9, 0.1  # perigee 7000 km
    orbit = astro.kepler(epoch, a, e, 30 * DEG, 40 * DEG, 50 * DEG, 0.0, j2=False)
    period = 2 * math.pi * math.sqrt(a**3 / astro.GM_EARTH_M3_PER_S2)
    assert orbit.period_s == pytest.approx(period, rel=1e-12)
    t = np.linspace(0, period, 721)
    r, v = orbit.state_eci(t)
    dist = np.linalg.norm(r, axis=1)
    assert dist[0] == pytest.approx(a * (1 - e), abs=1e-3)  # starts at perigee
    assert dist.max() == pytest.approx(a * (1 + e), rel=1e-6)
    energy = 0.5 * np.sum(v * v, axis=1) - astro.GM_EARTH_M3_PER_S2 / dist
    assert energy == pytest.approx(-astro.GM_EARTH_M3_PER_S2 / (2 * a), rel=1e-10)
    assert r[-1] == pytest.approx(r[0], abs=1e-3)
    h = np.cross(r, v)
    assert math.degrees(math.acos(h[0, 2] / np.linalg.norm(h[0]))) == pytest.approx(30)


def test_kepler_j2_drift_and_element_epoch():
    start = astro.parse_utc("2026-01-01")
    later = astro.parse_utc("2026-01-02")
    a, i = astro.R_EARTH_M + 800e3, 60 * DEG
    raan_dot, argp_dot, m_dot = astro.j2_rates(a, 0.0, i)
    n = math.sqrt(astro.GM_EARTH_M3_PER_S2 / a**3)
    k = 1.5 * n * astro.J2_EARTH * (astro.R_EARTH_M / a) ** 2
    assert raan_dot == pytest.approx(-k * 0.5) and argp_dot == pytest.approx(0.5 * k * 0.25)
    assert m_dot == pytest.approx(n + 0.5 * k * (3 * 0.25 - 1))
    # elements given a day earlier: the same trajectory
    direct = astro.kepler(start, a, 0.0, i, 0.1, 0.2, 0.3)
    shifted = astro.kepler(later, a, 0.0, i, 0.1, 0.2, 0.3, elements_epoch=start)
    assert shifted.state_eci([0.0])[0] == pytest.approx(direct.state_eci([86400.0])[0], abs=1e-3)


def test_kepler_refuses_bad_elements():
    epoch = astro.parse_utc("2026-01-01")
    with pytest.raises(ValueError, match="eccentricity"):
        astro.kepler(epoch, 8e6, 1.2, 0, 0, 0, 0)
    with pytest.raises(ValueError, match="perigee altitude"):
        astro.kepler(epoch, 6.45e6, 0.0, 0, 0, 0, 0)


def test_teme_to_gcrs_against_erfa_earth_rotation():
    """A point fixed on the Earth: TEME is the frame GMST rotates into the terrestrial frame;
    the same point through ERFA's celestial-to-terrestrial matrix (CIO based, IAU 2006/2000A,
    no polar motion) must agree with teme_to_gcrs_matrix to 1 mas."""
    epoch = astro.parse_utc("2008-09-20T12:25:40Z")
    r_itrs = np.array([0.6, -0.5, 0.62449979983984])
    c2t = erfa.c2t06a(epoch.jd_tt, 0.0, epoch.jd_ut1, 0.0, 0.0, 0.0)
    gmst = astro.gmst_rad(epoch.jd_ut1, epoch.jd_tt)
    r_teme = astro.rot_z(-gmst) @ r_itrs
    mine = astro.teme_to_gcrs_matrix(epoch) @ r_teme
    assert math.acos(min(1.0, mine @ (c2t.T @ r_itrs))) < 5e-9


def test_tle_orbit():
    epoch = astro.parse_utc("2008-09-20T12:25:40Z")
    orbit = astro.tle(epoch, ISS_TLE)
    assert orbit.title == "ISS (ZARYA)"
    assert orbit.period_s / 60 == pytest.approx(1440 / 15.72125391, rel=1e-3)
    t = np.arange(0, 3 * 5500, 60.0)
    r, v = orbit.state_eci(t)
    alt_km = np.linalg.norm(r, axis=1) / 1e3 - 6378.137
    assert 300 < alt_km.min() and alt_km.max() < 370  # the 2008 ISS orbit
    # the orbit pole in the true equator of date: inclination 51.64 deg
    h = astro.precession_nutation_matrix(epoch.jd_tt) @ np.cross(r[0], v[0])
    assert math.degrees(math.acos(h[2] / np.linalg.norm(h))) == pytest.approx(51.64, abs=0.05)
    # the same TLE's mean elements on a J2 ellipse stay within the SGP4 periodic terms
    sat = orbit._sat
    a = (astro.GM_EARTH_M3_PER_S2 / (sat.no_kozai / 60) ** 2) ** (1 / 3)
    dt = (epoch.jd_utc - orbit.tle_epoch_jd_utc) * 86400
    mean = astro.KeplerOrbit(
        epoch,
        a,
        sat.ecco,
        sat.inclo,
        sat.nodeo,
        sat.argpo,
        sat.mo,
        True,
        astro.teme_to_gcrs_matrix(epoch).T,
    )
    r_mean, _ = mean.state_eci(t[:11] + dt)
    assert np.linalg.norm(r_mean - r[:11], axis=1).max() < 30e3


def with_checksum(line: str) -> str:
    """A TLE line with its last digit recomputed (digits, and 1 for each minus sign)."""
    return line[:68] + str(sum(int(c) if c.isdigit() else c == "-" for c in line[:68]) % 10)


def mangled(line_no: int, old: str, new: str, fix: bool = True) -> str:
    lines = ISS_TLE.splitlines()
    lines[line_no] = lines[line_no].replace(old, new)
    if fix:
        lines[line_no] = with_checksum(lines[line_no])
    return "\n".join(lines)


@pytest.mark.parametrize(
    "text, fragment",
    [
        (mangled(1, "2927", "2928", fix=False), "line 2: checksum '8' does not match"),
        (mangled(1, "1 25544U", "X 25544U"), "line 2: expected a TLE line starting with '1 '"),
        (
            mangled(2, "15.72125391563537", "15.7212539156353", fix=False),
            "line 3: expected 69 characters, got 68",
        ),
        (mangled(2, "2 25544", "2 25545"), "lines 2 and 3 are of different satellites"),
        (mangled(2, "51.6416", "5x.6416"), "lines 2-3: not a valid element set"),
        (ISS_TLE.splitlines()[1], "expected two TLE lines"),
        ("", "expected two TLE lines"),
    ],
)
def test_malformed_tle(text, fragment):
    assert with_checksum(ISS_TLE.splitlines()[1]) == ISS_TLE.splitlines()[1]
    with pytest.raises(ValueError, match=fragment):
        astro.parse_tle(text)


# --------------------------------------------------------------------------- attitude


def test_lvlh_in_geo_is_east_south_nadir():
    epoch = astro.parse_utc("2026-03-20T00:00:00Z")
    r, v = astro.geo(epoch).state_eci(np.linspace(0, 86400, 13))
    c = astro.lvlh_from_eci(r, v)
    assert np.einsum("nij,nkj->nik", c, c) == pytest.approx(np.broadcast_to(np.eye(3), c.shape))
    assert np.linalg.det(c) == pytest.approx(1.0)
    pole = astro.precession_nutation_matrix(epoch.jd_tt).T @ [0, 0, 1.0]  # true pole
    assert c[:, 1, :] @ pole == pytest.approx(-1.0)  # y = south
    assert np.einsum(
        "nk,nk->n", c[:, 2, :], r / np.linalg.norm(r, axis=1, keepdims=True)
    ) == pytest.approx(-1.0)  # z = nadir
    assert np.einsum(
        "nk,nk->n", c[:, 0, :], v / np.linalg.norm(v, axis=1, keepdims=True)
    ) == pytest.approx(1.0)  # x = east
    # report mount: the zero-gimbal boresight points north, the outer axis east
    c_t = astro.A_TB_GEO_NORTH @ c
    assert np.einsum(
        "nij,j->ni", np.transpose(c_t, (0, 2, 1)), boresight(0.0, 0.0)
    ) @ pole == pytest.approx(1.0)


def test_tracker_mount():
    assert tracker_mount([0, -1, 0], [1, 0, 0]) == pytest.approx(astro.A_TB_GEO_NORTH)
    a = tracker_mount([0, 0, -1], [0, 2, 0])  # zenith boresight
    assert a @ a.T == pytest.approx(np.eye(3)) and np.linalg.det(a) == pytest.approx(1)
    with pytest.raises(ValueError, match="perpendicular"):
        tracker_mount([0, -1, 0], [1, 1, 0])


def test_earth_angular_radius():
    assert math.degrees(
        astro.earth_angular_radius_rad([astro.GEO_RADIUS_M, 0, 0])
    ) == pytest.approx(8.70, abs=0.01)
    r = astro.R_EARTH_M + 800e3
    assert math.degrees(astro.earth_angular_radius_rad([0, r, 0], 100e3)) == pytest.approx(
        math.degrees(math.asin((astro.R_EARTH_M + 100e3) / r))
    )
