"""The wrong-star-lock test of availability (report Sec. 2.3.1: the search terminates on the
brightest star in the 0.5 x 0.5 deg field): planted neighbours inside, at the edge of and
outside the field against a brute-force field built from the gimbal angles, the Poisson
chances, the catalogue selection that leaves such stars out, Table 3-5 against the
Hipparcos sky, and bad input."""

import json
import math
import textwrap

import numpy as np
import pyarrow.parquet as pq
import pytest
from scipy.spatial.transform import Rotation

from pads_models.analyses import availability as av
from pads_models.ground import astro
from pads_models.ground.tracker_geometry import tracker_mount
from pads_models.hardware import star_search as ss

from .conftest import ROOT
from .test_study_errors import assert_user_error

DEG = math.pi / 180
SIDEREAL_DAY_S = 86164.0905
GEOMETRY_ONLY = av.Rules(sun_exclusion_rad=0.0, moon_exclusion_rad=0.0)
EPOCH = astro.parse_utc("2000-01-01T12:00:00Z")
STEP_S = 300.0


def unit(ra_deg, dec_deg):
    ra, dec = np.radians(ra_deg), np.radians(dec_deg)
    return np.stack([np.cos(dec) * np.cos(ra), np.cos(dec) * np.sin(ra), np.sin(dec)], -1)


def offset(u, separation_deg, position_angle_deg):
    """The direction ``separation_deg`` from u towards position angle (north through east)."""
    north = np.array([0.0, 0.0, 1.0]) - u[2] * u
    north /= np.linalg.norm(north)
    east = np.cross(north, u)
    s, pa = math.radians(separation_deg), math.radians(position_angle_deg)
    return math.cos(s) * u + math.sin(s) * (math.cos(pa) * north + math.sin(pa) * east)


def ra_dec_deg(u):
    return math.degrees(math.atan2(u[1], u[0])) % 360, math.degrees(math.asin(u[2]))


# id -> (RA, Dec, mag); the planted neighbours of P1..P5, as (separation deg, mag), below
TARGETS = {
    "P1": (0, 80, 2.0),
    "P2": (72, 80, 2.0),
    "P3": (144, 80, 2.0),
    "P4": (216, 80, 2.0),
    "P5": (288, 80, 2.0),
    "F1": (40, 62, 2.5),
    "F2": (160, 62, 2.5),
    "F3": (280, 62, 2.5),
}
PLANTED = {
    "P1": (0.2, 1.0),
    "P2": (0.2, 3.0),
    "P3": (0.3, 1.0),
    "P4": (0.5, 1.0),
    "P5": (0.2, 1.95),
}


@pytest.fixture(scope="module")
def synthetic():
    """Catalogue (targets, HIP 1..8) and sky (the targets again and the neighbours)."""
    ids = list(TARGETS)
    stars = unit(*np.array([TARGETS[i][:2] for i in ids], float).T)
    mags = np.array([TARGETS[i][2] for i in ids])
    hip = np.arange(1, len(ids) + 1)
    nb = np.array([offset(stars[ids.index(k)], sep, 30.0) for k, (sep, _) in PLANTED.items()])
    sky_eci = np.concatenate([stars, nb])
    sky_mags = np.concatenate([mags, [m for _, m in PLANTED.values()]])
    sky_hip = np.concatenate([hip, 100 + np.arange(len(PLANTED))])
    sky = av.SearchSky(sky_eci, sky_mags, sky_hip, mags, hip)
    result = av.analyse(
        astro.geo(EPOCH),
        astro.A_TB_GEO_NORTH,
        stars,
        mags,
        3.5,
        GEOMETRY_ONLY,
        av.span_times(SIDEREAL_DAY_S, STEP_S),
        keep_pairs=True,
        sky=sky,
    )
    return ids, stars, mags, sky, result


def brute_force_in_field(t_s, target, neighbour):
    """Per epoch: is the neighbour in the field pointed at the target?  Gimbal angles from
    the target's tracker-axis direction (eps_O about x1, then eps_I about the turned x3) and
    the SSU axes as rotations of the base axes, with scipy."""
    orbit, w = astro.geo(EPOCH), math.sin(0.25 * DEG)
    out = []
    for t in t_s:
        r, v = orbit.state_eci([t])
        c = astro.A_TB_GEO_NORTH @ astro.lvlh_from_eci(r, v)[0]
        u, n_t = c @ target, c @ neighbour
        eps_o, eps_i = math.atan2(u[2], u[1]), math.asin(-u[0])
        outer = Rotation.from_rotvec(eps_o * np.array([1.0, 0, 0]))
        gimbals = Rotation.from_rotvec(eps_i * outer.apply([0, 0, 1.0])) * outer
        assert np.allclose(gimbals.apply([0, 1.0, 0]), u, atol=1e-12)  # the boresight
        x1, n = gimbals.apply([1.0, 0, 0]), gimbals.apply([0, 0, 1.0])
        out.append(abs(n_t @ x1) <= w and abs(n_t @ n) <= w)
    return np.array(out)


def test_planted_neighbours(synthetic):
    ids, stars, mags, sky, result = synthetic
    w = result.wrong_lock
    row = {i: j for j, i in enumerate(ids)}
    n = result.available
    assert (n[[row[k] for k in PLANTED]] == result.n_epochs).all()  # always available
    fraction = w.epochs_in_field / n
    mean = result.mean_wrong_lock
    # 0.2 deg: always in the field; a magnitude brighter always wins, one fainter never
    assert fraction[row["P1"]] == 1.0 and mean[row["P1"]] == pytest.approx(1.0)
    assert fraction[row["P2"]] == 1.0 and mean[row["P2"]] < 1e-12
    # 0.5 deg: beyond the half-diagonal, no neighbour at all
    assert w.neighbours[row["P4"], 0] == -1 and fraction[row["P4"]] == 0 and mean[row["P4"]] == 0
    # 0.3 deg: inside for the orientations near the field's diagonals only
    f3 = fraction[row["P3"]]
    assert 0.15 < f3 < 0.35
    assert mean[row["P3"]] == pytest.approx(f3, abs=1e-9) and w.chance_max[row["P3"]] == 1.0
    brute = brute_force_in_field(result.t_s, stars[row["P3"]], sky.directions_eci[8 + 2])
    assert w.epochs_in_field[row["P3"]] == brute.sum()
    # fillers have no neighbour; separations and nearest-first order
    assert (w.neighbours[[row[f] for f in ("F1", "F2", "F3")]] == -1).all()
    assert np.degrees(w.separation_rad[row["P3"], 0]) == pytest.approx(0.3, abs=1e-9)


def test_poisson_chances_near_equal_brightness(synthetic):
    """A neighbour 0.05 mag brighter wins less than always, the chance that of star_search."""
    ids, _, mags, sky, result = synthetic
    j = ids.index("P5")
    mu_t, mu_n = ss.mean_counts(2.0), ss.mean_counts(1.95)
    expected = ss.wrong_lock_probability(mu_t, np.array([mu_n]), np.array([True]))
    assert 0.5 < expected < 0.99
    assert result.mean_wrong_lock[j] == pytest.approx(float(expected), rel=1e-12)
    assert result.wrong_lock.beats[j, 0] == pytest.approx(float(expected), rel=1e-12)
    faint = float(ss.beats_probability(ss.mean_counts(2.05), mu_t))
    assert 1e-3 < faint < 0.5
    competing = result.wrong_lock.competing
    assert competing[j, 0] and competing[ids.index("P1"), 0]
    assert not competing[ids.index("P2"), 0]


def test_the_star_itself_is_not_its_neighbour(synthetic):
    """Same HIP number (here 0.1 deg off: an error of the catalogue) or within 2 arcsec."""
    ids, stars, mags, sky, _ = synthetic
    moved = np.array([offset(stars[0], 0.1, 0.0), offset(stars[1], 1.5 / 3600, 90.0)])
    test_sky = av.SearchSky(moved, np.array([1.0, 1.0]), np.array([1, 0]), mags, np.zeros(8))
    index, _ = av.field_neighbours(stars[:2], np.array([1, 0]), test_sky)
    assert (index == -1).all()
    index, sep = av.field_neighbours(stars[:2], np.array([0, 0]), test_sky)  # HIP unknown
    assert index[0].tolist() == [0] and np.degrees(sep[0, 0]) == pytest.approx(0.1)
    assert index[1].tolist() == [-1]


def test_selection_leaves_out_the_planted_stars(synthetic):
    ids, stars, mags, _, result = synthetic
    excluded = result.mean_wrong_lock > 0.01
    assert sorted(np.array(ids)[excluded]) == ["P1", "P3", "P5"]
    free = av.select_catalog(result, stars, mags, 15 * DEG, 50, 6)
    sel = av.select_catalog(result, stars, mags, 15 * DEG, 50, 6, excluded)
    chosen = {ids[j] for j in sel.stars}
    assert not chosen & {"P1", "P3", "P5"} and chosen
    assert {ids[j] for j in free.stars} & {"P1", "P3", "P5"}
    everything = av.select_catalog(result, stars, mags, 15 * DEG, 50, 6, np.ones(8, bool))
    assert len(everything.stars) == 0 and everything.coverage == 0.0


def test_against_star_search_in_a_turning_field(monkeypatch):
    """Random stars with neighbours at 0.1 to 0.4 deg, a zenith mount in a low orbit (the
    field sweeps and rolls): every available star-epoch evaluated with star_search's own
    field_offsets, in_field and wrong_lock_probability, in small chunks."""
    rng = np.random.default_rng(11)
    stars = rng.normal(size=(400, 3))
    stars /= np.linalg.norm(stars, axis=1, keepdims=True)
    mags = rng.uniform(1.0, 3.5, len(stars))
    pick = rng.choice(len(stars), 120, replace=False)
    nb = np.array([offset(stars[i], rng.uniform(0.1, 0.4), rng.uniform(0, 360)) for i in pick])
    sky_mags = np.concatenate([mags, mags[pick] + rng.uniform(-0.1, 0.1, len(pick))])
    sky = av.SearchSky(
        np.concatenate([stars, nb]),
        sky_mags,
        np.arange(1, len(stars) + len(pick) + 1),
        mags,
        np.arange(1, len(stars) + 1),
    )
    orbit, t = astro.equatorial(EPOCH, 1500e3), np.arange(0, 7000, 50.0)
    mount = tracker_mount([0, 0, -1], [1, 0, 0])
    monkeypatch.setattr(av, "CHUNK_ELEMENTS", 4000)
    result = av.analyse(orbit, mount, stars, mags, 3.5, GEOMETRY_ONLY, t, keep_pairs=True, sky=sky)
    w = result.wrong_lock
    epochs, kept = result.pairs
    in_field, chance = np.zeros(len(stars), int), np.zeros(len(stars))
    for e, j in zip(epochs, kept, strict=True):
        if w.neighbours[j, 0] < 0:
            continue
        r, v = orbit.state_eci([t[e]])
        c = mount @ astro.lvlh_from_eci(r, v)[0]
        index = w.neighbours[j][w.neighbours[j] >= 0]
        d1, d3 = ss.field_offsets(c @ stars[j], (sky.directions_eci[index] @ c.T)[None])
        present = ss.in_field(d1, d3)[0]
        in_field[j] += present.any()
        chance[j] += ss.wrong_lock_probability(
            ss.mean_counts(mags[j]), ss.mean_counts(sky_mags[index]), present
        )
    fraction = w.epochs_in_field / np.maximum(result.available, 1)
    assert w.epochs_in_field.sum() > 100 and ((fraction > 0) & (fraction < 1)).any()
    assert np.array_equal(w.epochs_in_field, in_field)
    assert np.allclose(w.chance_sum, chance, rtol=1e-9, atol=1e-12)


def test_epoch_blocks_do_not_change_the_result(synthetic, monkeypatch):
    ids, stars, mags, sky, result = synthetic
    monkeypatch.setattr(av, "CHUNK_ELEMENTS", 50)
    again = av.analyse(
        astro.geo(EPOCH), astro.A_TB_GEO_NORTH, stars, mags, 3.5, GEOMETRY_ONLY, result.t_s, sky=sky
    )
    w, w0 = again.wrong_lock, result.wrong_lock
    assert np.array_equal(w.epochs_in_field, w0.epochs_in_field)
    assert np.array_equal(w.chance_max, w0.chance_max)
    assert np.allclose(w.chance_sum, w0.chance_sum, rtol=1e-12, atol=0)  # summation order


# --------------------------------------------------------------------------- the command


def write_catalogs(tmp_path):
    """The synthetic catalogue and sky as pads-catalog/1 files."""
    ids = list(TARGETS)
    stars = unit(*np.array([TARGETS[i][:2] for i in ids], float).T)
    rows = [
        f"{i},{h},{TARGETS[i][0]},{TARGETS[i][1]},{TARGETS[i][2]}" for h, i in enumerate(ids, 1)
    ]
    (tmp_path / "cat.csv").write_text("id,hip,ra_deg,dec_deg,mag_inst\n" + "\n".join(rows) + "\n")
    for k, (key, (sep, mag)) in enumerate(PLANTED.items()):
        ra, dec = ra_dec_deg(offset(stars[ids.index(key)], sep, 30.0))
        rows.append(f"N{key},{100 + k},{ra:.10f},{dec:.10f},{mag}")
    (tmp_path / "sky.csv").write_text("id,hip,ra_deg,dec_deg,mag_inst\n" + "\n".join(rows) + "\n")


STUDY = """\
schema: pads-availability/1
span:
  duration: 86164.0905 s
  step: 300 s
catalog:
  source: cat.csv
sky:
  source: sky.csv
"""


def study_file(tmp_path, text=STUDY):
    write_catalogs(tmp_path)
    path = tmp_path / "study.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_command_reports_and_excludes(pads, tmp_path):
    doc = pads.json("availability", str(study_file(tmp_path)), "--select-catalog")
    assert doc["format"] == "pads-availability-result/3"
    sky = doc["sky"]
    assert sky["source"] == "sky.csv" and sky["stars"] == sky["stars_kept"] == 13
    assert sky["field_half_diagonal_deg"] == pytest.approx(0.35355, abs=1e-5)
    assert sky["stars_with_neighbours"] == 4 and sky["stars_with_competitors"] == 3
    stars = {s["id"]: s for s in doc["stars"]}
    p1, p2, p3, p4 = (stars[k] for k in ("P1", "P2", "P3", "P4"))
    assert p1["neighbours"] == 1 and p1["competing_neighbours"] == 1
    assert p1["nearest_competitor"] == {
        "id": "NP1",
        "hip": 100,
        "magnitude": 1.0,
        "separation_deg": pytest.approx(0.2, abs=1e-6),
        "beats_fraction": 1.0,
    }
    assert p1["neighbour_in_field_fraction"] == 1.0
    assert p1["mean_wrong_lock_fraction"] == pytest.approx(1.0)
    assert p2["competing_neighbours"] == 0 and p2["nearest_competitor"] is None
    assert p2["neighbour_in_field_fraction"] == 1.0 and p2["mean_wrong_lock_fraction"] < 1e-12
    assert 0.15 < p3["neighbour_in_field_fraction"] < 0.35
    assert p3["max_wrong_lock_fraction"] == 1.0
    assert p4["neighbours"] == 0 and p4["mean_wrong_lock_fraction"] == 0.0
    sel = doc["selection"]
    assert sel["max_wrong_lock_fraction"] == 0.01
    assert [x["id"] for x in sel["excluded"]] == ["P1", "P5", "P3"]  # worst first
    assert "NP1 (1.00 mag, 0.200 deg away)" in sel["excluded"][0]["reason"]
    assert not {s["id"] for s in sel["stars"]} & {"P1", "P3", "P5"}
    (run,) = pads.runs()
    table = pq.read_table(run / "stars.parquet").to_pydict()
    k = table["id"].index("P3")
    assert table["nearest_competitor_id"][k] == "NP3"
    assert table["mean_wrong_lock_fraction"][k] == pytest.approx(p3["mean_wrong_lock_fraction"])
    pairs = pq.read_table(run / "neighbours.parquet").to_pydict()
    assert sorted(pairs["id"]) == ["P1", "P2", "P3", "P5"]
    assert json.loads((run / "result.json").read_text())["sky"]["stars"] == 13


def test_command_text_and_a_looser_maximum(pads, tmp_path):
    path = study_file(tmp_path)
    out = pads("availability", str(path), "--select-catalog", "--no-save")
    assert out.exit_code == 0, out.stderr
    assert "Wrong-star lock (Sec. 2.3.1" in out.stdout
    assert "left out for a mean wrong-lock chance over 0.01: 3 stars" in out.stdout
    assert "NP3 1.00 mag 0.300 deg (wins 100 %)" in out.stdout
    doc = pads.json(
        "availability",
        str(path),
        "--select-catalog",
        "--no-save",
        "--set",
        "selection.max_wrong_lock=1",
    )
    assert doc["selection"]["excluded"] == []


def test_without_a_sky(pads, tmp_path):
    doc = pads.json(
        "availability", str(study_file(tmp_path)), "--sky", "none", "--select-catalog", "--no-save"
    )
    assert doc["sky"] is None
    assert doc["overrides"] == ['sky.source="none"']
    assert all(
        s["neighbours"] is None and s["mean_wrong_lock_fraction"] is None for s in doc["stars"]
    )
    assert (
        doc["selection"]["excluded"] == [] and doc["selection"]["max_wrong_lock_fraction"] is None
    )


def test_table_3_5_against_the_hipparcos_sky(pads):
    """No Table 3-5 star has a brighter or competing sky star (to +6) in its field; two have
    a fainter one within the half-diagonal, in the field part of the time: Pherkad (HIP
    74793, +5.8, 0.30 deg) and zeta Cas (HIP 2854, +5.0, 0.30 deg)."""
    doc = pads.json(
        "availability",
        str(ROOT / "studies" / "availability" / "geo_table_3_5.yaml"),
        "--select-catalog",
    )
    assert doc["sky"]["stars_with_competitors"] == 0
    assert doc["sky"]["mean_wrong_lock_fraction"] < 1e-12
    near = {s["name"]: s for s in doc["stars"] if s["neighbours"]}
    assert sorted(near) == ["gamma UMi (Pherkad)", "zeta Cas"]
    assert all(
        s["competing_neighbours"] == 0
        and s["max_wrong_lock_fraction"] < 1e-12
        and 0.2 < s["neighbour_in_field_fraction"] < 0.5
        for s in near.values()
    )
    assert doc["selection"]["excluded"] == []
    (run,) = pads.runs()
    pairs = pq.read_table(run / "neighbours.parquet").to_pydict()
    found = sorted(
        zip(
            pairs["neighbour_hip"],
            np.round(pairs["neighbour_magnitude"], 1),
            np.round(pairs["separation_deg"], 2),
            strict=True,
        )
    )
    assert found == [(2854, 5.0, 0.3), (74793, 5.8, 0.3)]


@pytest.mark.parametrize(
    "extra, fragments",
    [
        ("sky:\n  colour: red\n", ["sky.colour", "unknown key 'colour'"]),
        ("sky:\n  mag_limit: -1 mag\n", ["sky.mag_limit", "expected a non-negative"]),
        (
            "selection:\n  max_wrong_lock: 1.5\n",
            ["selection.max_wrong_lock", "less than or equal to 1"],
        ),
        (
            "selection:\n  max_wrong_lock: -0.1\n",
            ["selection.max_wrong_lock", "greater than or equal to 0"],
        ),
        (
            "sky:\n  source: nowhere.csv\n",
            ["nowhere.csv: no such catalog file", "(sky.source = 'nowhere.csv')"],
        ),
    ],
)
def test_bad_input(pads, tmp_path, extra, fragments):
    text = "schema: pads-availability/1\nspan:\n  duration: 1 hr\n" + extra
    path = tmp_path / "study.yaml"
    path.write_text(text)
    assert_user_error(pads, pads("availability", str(path), "--select-catalog"), *fragments)


def test_bad_options(pads, tmp_path):
    assert_user_error(
        pads,
        pads("availability", "--sky", str(tmp_path / "gone.csv")),
        "gone.csv: no such catalog file",
        "sky.source",
    )
    assert_user_error(
        pads,
        pads("availability", "--set", "sky.mag_limit=-2"),
        "sky.mag_limit",
        "(from --set sky.mag_limit=-2)",
    )
    v_only = tmp_path / "v.csv"
    v_only.write_text("id,ra_deg,dec_deg,v_mag\nA,10,80,2\n")
    assert_user_error(
        pads, pads("availability", "--sky", str(v_only)), "no instrument magnitudes", "sky.source"
    )
