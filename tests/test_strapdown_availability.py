"""`pads availability` for a strapdown tracker (tracker.type: strapdown): the stars in the
field against a brute-force count, the exclusions, the solution's sigma against
``strapdown.solution_covariance``, the JSON, the stored run and the refusals."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pads_models.ground import astro, catalog
from pads_models.ground.tracker_geometry import tracker_mount
from pads_models.hardware import strapdown
from pads_models.kinds import availability as kind
from pads_models.study.loader import load_study

from .conftest import one_line_error, tree_digest

STUDY = Path(__file__).resolve().parents[1] / "studies/availability/strapdown_sso_600km.yaml"
SHORT = ["span.duration=2 hr", "span.step=120 s"]


def run(*overrides: str):
    study = load_study(str(STUDY), overrides=[*SHORT, *overrides])
    return study, kind.run(study)


def frames_eci(study, t_s):
    """Independently: the tracker axes in ECI (n, 3, 3) of the earth-pointing attitude, and
    the spacecraft's position, at t_s."""
    m = study.model
    s = study.sky(m.orbit, m.span.start, m.span.duration, m.catalog, m.tracker, m.exclusions)
    r, v = s.orbit.state_eci(np.asarray(t_s, float))
    z = -r / np.linalg.norm(r, axis=1, keepdims=True)
    h = np.cross(r, v)
    y = -h / np.linalg.norm(h, axis=1, keepdims=True)
    x = np.cross(y, z)
    b = np.asarray(m.tracker.boresight, float) / np.linalg.norm(m.tracker.boresight)
    o = np.asarray(m.tracker.outer_axis, float) / np.linalg.norm(m.tracker.outer_axis)
    axes_pads = [o, b, np.cross(o, b)]  # tracker axes in PADS axes (x, y, z = rows)
    tracker = np.stack(
        [a[0] * x + a[1] * y + a[2] * z for a in axes_pads], axis=1
    )  # (n, 3 tracker axes, 3 ECI)
    stars = catalog.directions_eci(s.catalog, s.epoch.jd_tt_at(0.5 * m.span.duration))
    return s, tracker, r, stars


@pytest.mark.parametrize(
    "overrides",
    [
        (),
        # boresight 45 deg from the orbit normal toward nadir: the Earth's disk covers part
        # of the field, whose stars are not seen
        (
            "tracker.boresight=[0, -0.70710678, 0.70710678]",
            "tracker.strapdown.earth_exclusion=0 deg",
        ),
    ],
)
def test_the_stars_in_the_field_are_a_brute_force_count(overrides):
    study, result = run(*overrides)
    a = result.analysis
    index = np.array([0, 7, 23, len(a.t_s) - 1])
    s, tracker, r, stars = frames_eci(study, a.t_s[index])
    sd = study.model.tracker.strapdown
    mags = np.asarray(s.magnitudes, float)
    bright = (mags <= study.model.catalog.mag_limit) & (mags <= sd.mag_limit)
    for n, i in enumerate(index):
        off_boresight = np.degrees(np.arccos(np.clip(stars @ tracker[n, 1], -1, 1)))
        nadir = -r[n] / np.linalg.norm(r[n])
        from_nadir = np.arccos(np.clip(stars @ nadir, -1, 1))
        disk = math.asin(astro.R_EARTH_M / np.linalg.norm(r[n]))
        inside = bright & (off_boresight <= math.degrees(sd.half_field))
        seen = inside & (from_nadir > disk)
        assert a.n_field[i] == seen.sum()
        assert a.occulted[i] == (inside & ~seen).sum()
        assert a.n_used[i] == min(seen.sum(), sd.max_stars)
    if overrides:
        assert a.occulted.max() > 0 and result.exclusions[1].min_angle_deg < 0


def test_the_sun_near_the_boresight_excludes_the_epoch():
    """A zenith boresight passes within 45 deg of the Sun once an orbit: those epochs have no
    solution, the outage's cause is the Sun, and the angle is the Sun's from the spacecraft."""
    study, result = run("tracker.boresight=[0, 0, -1]")
    a = result.analysis
    s, tracker, r, _ = frames_eci(study, a.t_s)
    sun = astro.sun_position_eci_m(s.epoch.jd_tt_at(a.t_s)) - r
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    angle = np.arccos(np.clip(np.einsum("nc,nc->n", sun, tracker[:, 1]), -1, 1))
    near = angle < study.model.tracker.strapdown.sun_exclusion - 1e-3
    assert near.any() and (~near).any()
    assert a.excluded["sun"][near].all() and not a.solution[near].any()
    np.testing.assert_allclose(a.sun_angle_rad, angle, atol=2e-5)  # the 3-hour ephemeris
    first = int(np.flatnonzero(near)[0])
    outage = next(o for o in result.outages if o.start_s <= a.t_s[first] < o.start_s + o.duration_s)
    assert outage.cause == "sun"
    assert result.outage_count == len(result.outages) > 0
    assert result.longest_outage_s == max(o.duration_s for o in result.outages)
    assert result.solution_fraction == pytest.approx(1 - result.total_outage_s / 7200)


def test_the_sigma_is_the_solution_covariance_of_the_stars_used():
    study, result = run()
    a = result.analysis
    i = 11
    s, tracker, _, stars = frames_eci(study, a.t_s[[i]])
    used = a.used[i][a.used[i] >= 0]
    assert len(used) == study.model.tracker.strapdown.max_stars
    mags = np.asarray(s.magnitudes, float)
    assert np.all(np.diff(mags[used]) >= 0)  # the brightest first
    b = stars[used] @ tracker[0].T  # tracker axes
    config = study.model.tracker.strapdown.config(
        tracker_mount(study.model.tracker.boresight, study.model.tracker.outer_axis)
    )
    w = 1.0 / strapdown.star_nea_rad(mags[used], config) ** 2
    cross, about = strapdown.frame_sigmas_rad(strapdown.solution_covariance(b, w))
    assert a.cross_sigma_rad[i] == pytest.approx(float(cross), rel=1e-9)
    assert a.about_sigma_rad[i] == pytest.approx(float(about), rel=1e-9)
    assert about > 3 * cross  # the about-boresight error is the larger


def test_json_stored_run_and_compare(pads, tmp_path):
    doc = pads.json("availability", str(STUDY), *sum((["--set", o] for o in SHORT), []))
    assert doc["tracker_type"] == "strapdown"
    assert doc["format"] == "pads-availability-strapdown-result/1"
    assert doc["solution_fraction"] == 1.0 and doc["outage_count"] == 0
    assert doc["min_stars_in_field"] >= 3 and doc["mean_stars_in_field"] > 10
    assert sum(doc["histogram"].values()) == pytest.approx(1.0)
    assert 0 < doc["cross_boresight_median_arcsec"] < doc["about_boresight_median_arcsec"]
    assert doc["cross_boresight_median_arcsec"] <= doc["cross_boresight_p95_arcsec"]
    assert doc["cross_boresight_p95_arcsec"] <= doc["cross_boresight_max_arcsec"]
    assert [e["rule"] for e in doc["exclusions"]] == ["sun", "earth", "moon"]
    run_dir = pads.runs()[0]
    assert {"frames.parquet", "outages.parquet", "histogram.parquet", "availability.png"} <= {
        p.name for p in run_dir.iterdir()
    }
    verify = pads("runs", "list", "--verify")
    assert verify.exit_code == 0 and "complete" in verify.stdout, verify.stdout
    other = pads.json(
        "availability",
        str(STUDY),
        *sum((["--set", o] for o in SHORT), []),
        "--set",
        "tracker.boresight=[0, 0, -1]",
    )
    compared = pads("compare", doc["run_id"], other["run_id"], "--format", "json", "--no-plot")
    assert compared.exit_code == 0, compared.stderr
    assert "solution_fraction" in compared.stdout and "longest_outage_s" in compared.stdout


@pytest.mark.parametrize(
    "line, key",
    [
        ("    min_stars: 1\n", "tracker.strapdown.min_stars"),
        ("    min_stars: 3\n    bogus: 3\n", "tracker.strapdown.bogus"),
    ],
)
def test_bad_strapdown_input_is_one_line_and_writes_nothing(pads, tmp_path, line, key):
    text = STUDY.read_text()
    assert "\n    min_stars: 3\n" in text
    text = text.replace("\n    min_stars: 3\n", "\n" + line)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    before = tree_digest(tmp_path)
    err = one_line_error(pads("availability", str(bad)), 2, key)
    assert "bad.yaml" in err
    assert tree_digest(tmp_path) == before and not pads.runs()


def test_select_catalog_is_refused_for_a_strapdown_tracker(pads, tmp_path):
    before = tree_digest(tmp_path)
    err = one_line_error(pads("availability", str(STUDY), "--select-catalog", "20"), 2)
    assert "--select-catalog" in err and "strapdown" in err
    assert tree_digest(tmp_path) == before and not pads.runs()


def test_the_text_names_the_sampling_and_the_outages():
    _, result = run("tracker.boresight=[0, 0, -1]")
    text = result.text()
    assert "5 Hz frames sampled at the step" in text
    assert "Outages: " in text and "sun" in text
    assert json.loads(json.dumps(result.to_dict()))["outages"][0]["cause"] == "sun"
