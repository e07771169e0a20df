"""pads_models.analyses.availability: the Figure 3-1 reconstruction, every rule against a direct
per-epoch evaluation, the separation test against brute force, and catalogue selection."""

import itertools
import math

import numpy as np
import pytest

from pads_models.analyses import availability as av
from pads_models.flight.tracker_reference import within_gimbal_limits
from pads_models.ground import astro, catalog
from pads_models.ground.tracker_geometry import tracker_mount

DEG = math.pi / 180
SIDEREAL_DAY_S = 86164.0905
# report-reading.md Sec. 6.2: P(N) of the 24 Table 3-5 stars over a sidereal day, nominal attitude
NOTES_P = {6: 0.184, 7: 0.072, 8: 0.062, 9: 0.175, 10: 0.186, 11: 0.292, 12: 0.029}
GEOMETRY_ONLY = av.Rules(sun_exclusion_rad=0.0, moon_exclusion_rad=0.0)


@pytest.fixture(scope="module")
def table():
    return catalog.builtin("table-3-5")


@pytest.fixture(scope="module")
def figure_3_1(table):
    """The Section 3.2 set-up: GEO at the table's epoch, boresight north, 60 s steps."""
    epoch = astro.parse_utc("1966-01-01T00:00:00Z")
    stars = catalog.directions_eci(table, epoch.jd_tt)
    result = av.analyse(
        astro.geo(epoch),
        astro.A_TB_GEO_NORTH,
        stars,
        table.mag_inst,
        3.5,
        GEOMETRY_ONLY,
        av.span_times(SIDEREAL_DAY_S, 60.0),
        keep_pairs=True,
    )
    return result, stars


def test_figure_3_1_reconstruction(figure_3_1):
    """6 to 12 stars, mean 9.1, three separated stars 100 % of the time (report-reading.md 6.2);
    each P(N) within 0.01 of the first reconstruction (which sampled differently)."""
    result, _ = figure_3_1
    assert result.n_epochs == 1437
    assert (result.min_available, result.max_available) == (6, 12)
    assert result.mean_available == pytest.approx(9.10, abs=0.02)
    assert result.fraction_separated == 1.0 and result.longest_gap_s == 0.0
    hist = result.histogram()
    assert set(hist) == set(NOTES_P)
    for n, p in NOTES_P.items():
        assert hist[n] == pytest.approx(p, abs=0.01)
    assert sum(hist.values()) == pytest.approx(1.0)


def test_figure_3_1_star_by_star(figure_3_1, table):
    """Polaris never leaves the field; the stars at 45 deg declination are in it a fifth of
    the day; nothing but geometry removes a star."""
    result, _ = figure_3_1
    fraction = dict(zip(table.names, result.available / result.n_epochs, strict=True))
    assert fraction["alpha UMi (Polaris)"] == 1.0
    assert 0.19 < fraction["beta Aur (Menkalinan)"] < 0.21
    assert fraction["beta UMi (Kochab)"] == pytest.approx(0.81, abs=0.01)
    assert (result.available == result.in_field).all()
    assert all(r.sum() == 0 for r in result.removed.values())


def test_availability_is_independent_of_the_geo_longitude(table):
    """Over a sidereal day the longitude only shifts the phase: P(N) changes by the sampling
    alone (each of the 48 field crossings a day moves by up to one 60 s step)."""
    epoch = astro.parse_utc("1966-01-01T00:00:00Z")
    stars = catalog.directions_eci(table, epoch.jd_tt)
    t = av.span_times(SIDEREAL_DAY_S, 60.0)
    hists = [
        av.analyse(
            astro.geo(epoch, lon * DEG),
            astro.A_TB_GEO_NORTH,
            stars,
            table.mag_inst,
            3.5,
            GEOMETRY_ONLY,
            t,
        ).histogram()
        for lon in (0, 137)
    ]
    for n in NOTES_P:
        assert hists[0][n] == pytest.approx(hists[1][n], abs=8 / 1437)


def direct_evaluation(orbit, C_tracker_from_pads, stars, rules, t):
    """Every rule evaluated plainly, epoch by epoch, with exact ephemerides."""
    in_field = np.zeros(len(stars), int)
    avail = np.zeros((len(t), len(stars)), bool)
    for k, tk in enumerate(t):
        r, v = orbit.state_eci([tk])
        c_t = C_tracker_from_pads @ astro.lvlh_from_eci(r, v)[0]
        u = stars @ c_t.T
        inside = within_gimbal_limits(u, rules.outer_limit_rad, rules.inner_limit_rad)
        in_field += inside
        jd = orbit.epoch.jd_tt_at(tk)
        sun = astro.sun_position_eci_m(jd) - r[0]
        moon = astro.moon_position_eci_m(jd) - r[0]
        nadir = -r[0] / np.linalg.norm(r[0])
        limb = astro.earth_angular_radius_rad(r[0], rules.earth_limb_height_m)
        ok = inside.copy()
        ok &= stars @ (sun / np.linalg.norm(sun)) <= math.cos(rules.sun_exclusion_rad)
        ok &= stars @ (moon / np.linalg.norm(moon)) <= math.cos(rules.moon_exclusion_rad)
        ok &= stars @ nadir <= math.cos(limb)
        for zone in rules.structure:
            d = np.asarray(zone.direction_tracker) / np.linalg.norm(zone.direction_tracker)
            ok &= u @ d <= math.cos(min(zone.radius_rad + rules.structure_margin_rad, math.pi))
        avail[k] = ok
    return in_field, avail


@pytest.mark.parametrize("case", ["sso", "zenith-mount", "geo-june"])
def test_rules_against_direct_evaluation(case, monkeypatch):
    """Random stars; the chunked, prefiltered analysis against the direct evaluation: the
    field of regard exactly, availability to the ephemeris interpolation (< 1e-3 of the
    star-epochs, at the rule boundaries)."""
    rng = np.random.default_rng(7)
    stars = rng.normal(size=(600, 3))
    stars /= np.linalg.norm(stars, axis=1, keepdims=True)
    epoch = astro.parse_utc("2026-06-21T00:00:00Z")
    rules = av.Rules(moon_exclusion_rad=20 * DEG)
    C_tracker_from_pads = astro.A_TB_GEO_NORTH
    if case == "sso":
        orbit, t = astro.sun_synchronous(epoch, 700e3, 18.0), np.arange(0, 6000, 40.0)
    elif case == "zenith-mount":  # the field sweeps the sky with the orbit
        orbit, t = astro.equatorial(epoch, 1500e3), np.arange(0, 7000, 50.0)
        C_tracker_from_pads = tracker_mount([0, 0, -1], [1, 0, 0])
        rules = av.Rules(structure=(av.StructureZone("boom", (0.0, 0.0, 1.0), 10 * DEG),))
    else:
        orbit, t = astro.geo(epoch), np.arange(0, 86400, 600.0)
    monkeypatch.setattr(av, "CHUNK_ELEMENTS", 4000)  # many chunks
    result = av.analyse(orbit, C_tracker_from_pads, stars, np.zeros(len(stars)), 3.5, rules, t)
    in_field, avail = direct_evaluation(orbit, C_tracker_from_pads, stars, rules, t)
    assert (result.in_field == in_field).all()
    assert in_field.sum() > 1000
    assert np.abs(result.n_available - avail.sum(1)).sum() <= 1e-3 * in_field.sum()
    assert result.available.sum() < in_field.sum()  # the rules remove something
    removed = sum(r.sum() for r in result.removed.values())
    assert removed >= in_field.sum() - result.available.sum()


def test_progress_reports_every_chunk(table, monkeypatch):
    monkeypatch.setattr(av, "CHUNK_ELEMENTS", 24 * 100)  # 100 epochs a chunk
    done = []
    stars = catalog.directions_eci(table, astro.parse_utc("2026-01-01").jd_tt)
    av.analyse(
        astro.geo(astro.parse_utc("2026-01-01")),
        astro.A_TB_GEO_NORTH,
        stars,
        table.mag_inst,
        3.5,
        av.Rules(),
        av.span_times(86400, 60),
        progress=done.append,
    )
    assert sum(done) == 1440 and len(done) == 15


def test_magnitude_rule_and_rule_accounting(table):
    epoch = astro.parse_utc("1966-01-01T00:00:00Z")
    stars = catalog.directions_eci(table, epoch.jd_tt)
    result = av.analyse(
        astro.geo(epoch),
        astro.A_TB_GEO_NORTH,
        stars,
        table.mag_inst,
        2.5,
        GEOMETRY_ONLY,
        av.span_times(3600, 60),
    )
    assert len(result.kept) == int((table.mag_inst <= 2.5).sum()) == 6
    assert result.n_catalog == 24


def test_sun_removes_the_northern_field_in_june(table):
    """The 45 deg sun shade: at the June solstice the Sun (Dec +23.4) reaches Dec 68 deg at
    its right ascension; at the December solstice it never comes near the northern field."""
    stars = catalog.directions_eci(table, astro.parse_utc("2026-01-01").jd_tt)
    out = {}
    for date in ("2026-06-21", "2026-12-21"):
        epoch = astro.parse_utc(date)
        out[date] = av.analyse(
            astro.geo(epoch),
            astro.A_TB_GEO_NORTH,
            stars,
            table.mag_inst,
            3.5,
            av.Rules(),
            av.span_times(SIDEREAL_DAY_S, 300.0),
        )
    june, december = out["2026-06-21"], out["2026-12-21"]
    assert june.removed["sun"].sum() > 0 and december.removed["sun"].sum() == 0
    capella = table.index_of("HR1708")  # RA 79 deg: near the June Sun
    assert june.removed["sun"][capella] == june.in_field[capella]
    assert june.mean_available < december.mean_available
    assert june.epochs_affected["sun"] > 0 and june.sole["sun"].sum() > 0


def test_earth_limb_in_low_orbit():
    """800 km: the Earth's disk (62.7 deg) plus the 100 km tangent height (another 2.4 deg)
    hides the stars that the outer gimbal reaches below about 25 deg under the horizon."""
    epoch = astro.parse_utc("2026-03-20T00:00:00Z")
    orbit = astro.equatorial(epoch, 800e3)
    r, v = orbit.state_eci([0.0])
    c_t = astro.A_TB_GEO_NORTH @ astro.lvlh_from_eci(r, v)[0]
    eps_o = np.radians([-40.0, -20.0, 20.0, 40.0])  # outer gimbal: + toward zenith
    u_t = np.stack([np.zeros(4), np.cos(eps_o), np.sin(eps_o)], -1)
    stars = u_t @ c_t  # tracker axes -> ECI
    result = av.analyse(
        orbit, astro.A_TB_GEO_NORTH, stars, np.zeros(4), 3.5, av.Rules(), np.array([0.0])
    )
    assert result.in_field.tolist() == [1, 1, 1, 1]
    assert result.removed["earth"].tolist() == [1, 0, 0, 0]


def test_structure_zone_and_margin():
    """A zone around the tracker's x3 (zenith) of radius 34 deg with the 15 deg clearance
    hides the directions within 49 deg of zenith: of stars at outer gimbal angles 20, 42,
    -40 and 44 deg (70, 48, 130 and 46 deg from zenith), the second and the fourth."""
    epoch = astro.parse_utc("2026-01-01")
    orbit = astro.geo(epoch)
    r, v = orbit.state_eci([0.0])
    c_t = astro.A_TB_GEO_NORTH @ astro.lvlh_from_eci(r, v)[0]
    eps_o = np.radians([20.0, 42.0, -40.0, 44.0])
    u_t = np.stack([np.zeros(4), np.cos(eps_o), np.sin(eps_o)], -1)
    rules = av.Rules(
        structure=(av.StructureZone("mast", (0.0, 0.0, 1.0), 34 * DEG),),
        structure_margin_rad=15 * DEG,
    )
    result = av.analyse(
        orbit, astro.A_TB_GEO_NORTH, u_t @ c_t, np.zeros(4), 3.5, rules, np.array([0.0])
    )
    assert result.in_field.tolist() == [1, 1, 1, 1]
    assert result.removed["structure"].tolist() == [0, 1, 0, 1]
    default = av.analyse(
        orbit, astro.A_TB_GEO_NORTH, u_t @ c_t, np.zeros(4), 3.5, av.Rules(), np.array([0.0])
    )
    assert default.removed["structure"].sum() == 0  # the mounting plane: 43 deg below


# --------------------------------------------------------------------------- separation


def brute_force_triple(row, sep):
    idx = np.flatnonzero(row)
    return any(sep[a, b] and sep[a, c] and sep[b, c] for a, b, c in itertools.combinations(idx, 3))


def test_separated_triple_against_brute_force():
    rng = np.random.default_rng(3)
    for density in (0.2, 0.5, 0.8):
        m = 14
        sep = np.triu(rng.random((m, m)) < density, 1)
        sep = sep | sep.T
        rows = rng.random((400, m)) < 0.35
        fast = av.separated_triple(rows, sep)
        slow = np.array([brute_force_triple(r, sep) for r in rows])
        assert (fast == slow).all()
        assert 0 < slow.sum() < len(rows) or density != 0.5


def test_separated_triple_where_greedy_fails():
    """Stars 0-1-2 form a chain of separations only, stars 3-4-5 a triangle: the greedy
    pass starting from star 0 misses it, the exact pass finds it."""
    sep = np.zeros((6, 6), bool)
    for a, b in [(0, 1), (0, 3), (3, 4), (3, 5), (4, 5), (1, 2)]:
        sep[a, b] = sep[b, a] = True
    rows = np.array([[1, 1, 1, 1, 1, 1], [1, 1, 1, 0, 0, 0], [0, 0, 0, 1, 1, 1]], bool)
    assert av.separated_triple(rows, sep).tolist() == [True, False, True]
    assert av.separated_triple(np.ones((2, 2), bool), np.ones((2, 2), bool)).tolist() == [
        False,
        False,
    ]


def test_longest_run():
    assert av.longest_run(np.array([0, 1, 1, 0, 1, 1, 1, 0], bool)) == 3
    assert av.longest_run(np.zeros(5, bool)) == 0 and av.longest_run(np.ones(4, bool)) == 4


def test_span_times():
    assert av.span_times(86400, 60).tolist()[-1] == 86340.0
    assert len(av.span_times(SIDEREAL_DAY_S, 60)) == 1437
    assert av.span_times(10, 60).tolist() == [0.0]
    with pytest.raises(ValueError, match="epochs"):
        av.span_times(1e9, 1)


# --------------------------------------------------------------------------- selection


def test_selection_from_table_3_5(figure_3_1, table):
    result, stars = figure_3_1
    sel = av.select_catalog(result, stars, table.mag_inst, 15 * DEG, 50, 6)
    assert sel.coverage == 1.0 and sel.n_available.min() >= 6
    assert 3 <= len(sel.stars) < 24
    assert table.ids[result.kept[sel.stars[0]]] == "HR424"  # Polaris: always there
    # a separated triple with only the chosen stars, checked from scratch
    chosen = np.zeros(len(table), bool)
    chosen[result.kept[sel.stars]] = True
    again = av.analyse(
        astro.geo(astro.parse_utc("1966-01-01T00:00:00Z")),
        astro.A_TB_GEO_NORTH,
        stars[chosen],
        table.mag_inst[chosen],
        3.5,
        GEOMETRY_ONLY,
        result.t_s,
    )
    assert (again.separated == sel.separated).all() and again.fraction_separated == 1.0
    assert (again.n_available == sel.n_available).all()


def test_selection_respects_the_size_limit(figure_3_1, table):
    result, stars = figure_3_1
    sel = av.select_catalog(result, stars, table.mag_inst, 15 * DEG, 3, 6)
    assert len(sel.stars) == 3 and sel.coverage < 1.0
    assert sel.longest_gap_s > 0
    with pytest.raises(ValueError, match="keep_pairs"):
        av.select_catalog(
            av.analyse(
                astro.geo(astro.parse_utc("1966-01-01")),
                astro.A_TB_GEO_NORTH,
                stars,
                table.mag_inst,
                3.5,
                GEOMETRY_ONLY,
                np.array([0.0]),
            ),
            stars,
            table.mag_inst,
            15 * DEG,
            3,
            6,
        )


def test_selection_from_bright_stars_resembles_table_3_5():
    """From all Hipparcos stars to instrument magnitude 3.5, the greedy choice for GEO north
    is mostly Table 3-5 stars (report-reading.md Sec. 6.3 calls the table a selected catalogue)."""
    bright, table = catalog.builtin("bright"), catalog.builtin("table-3-5")
    epoch = astro.parse_utc("1966-01-01T00:00:00Z")
    stars = catalog.directions_eci(bright, epoch.jd_tt)
    mags = bright.magnitudes("instrument")
    result = av.analyse(
        astro.geo(epoch),
        astro.A_TB_GEO_NORTH,
        stars,
        mags,
        3.5,
        GEOMETRY_ONLY,
        av.span_times(SIDEREAL_DAY_S, 120.0),
        keep_pairs=True,
    )
    sel = av.select_catalog(result, stars, mags, 15 * DEG, 50, 6)
    hips = set(bright.hip[result.kept[sel.stars]].tolist())
    assert sel.coverage == 1.0 and len(hips) <= 24
    assert len(hips & set(table.hip.tolist())) >= 0.7 * len(hips)
