"""``pads availability``: the JSON contract, the shipped studies, the saved run, catalogue
selection, and every bad input of the issue (one line on stderr, exit 2, nothing written)."""

import json
import textwrap

import pyarrow.parquet as pq
import pytest

from pads_models.ground import catalog
from pads_models.study.loader import load_study
from pads_models.study.schemas.availability import AvailabilityStudy

from .conftest import ROOT, run_process
from .test_study_errors import assert_user_error

STUDIES = ROOT / "studies" / "availability"
TLE = STUDIES / "iss_2008.tle"
SHORT = ("--duration", "2 hr", "--step", "120 s")


def test_json_contract(pads):
    doc = pads.json("availability", "--orbit", "geo", "--catalog", "table-3-5")
    for key, kind in [
        ("orbit", dict),
        ("n_epochs", int),
        ("histogram", dict),
        ("mean_available", float),
        ("min_available", int),
        ("fraction_ge3_separated", float),
        ("longest_gap_s", float),
        ("stars", list),
        ("rules", list),
    ]:
        assert isinstance(doc[key], kind), key
    assert doc["orbit"]["type"] == "geo" and doc["n_epochs"] == 1440
    assert sum(doc["histogram"].values()) == pytest.approx(1.0)
    assert all(int(n) >= 0 for n in doc["histogram"])
    assert 6 <= doc["min_available"] and doc["mean_available"] == pytest.approx(9.1, abs=0.1)
    assert {"id", "fraction"} <= set(doc["stars"][0])
    assert doc["stars"][0] == {**doc["stars"][0], "id": "HR424", "fraction": 1.0}  # Polaris
    assert [r["rule"] for r in doc["rules"]] == [
        "magnitude",
        "field_of_regard",
        "sun",
        "earth",
        "moon",
        "structure",
    ]
    assert doc["run_id"] and doc["selection"] is None


def test_figure_3_1_study(pads):
    doc = pads.json("availability", str(STUDIES / "geo_table_3_5.yaml"))
    assert (doc["min_available"], doc["max_available"]) == (6, 12)
    assert doc["mean_available"] == pytest.approx(9.10, abs=0.01)
    assert doc["fraction_ge3_separated"] == 1.0 and doc["longest_gap_s"] == 0
    assert doc["histogram"]["11"] == pytest.approx(0.292, abs=0.01)
    assert doc["n_epochs"] == 1437 and doc["start_utc"] == "1966-01-01T00:00:00Z"


def test_text_output_and_saved_run(pads):
    result = pads("availability", str(STUDIES / "geo_table_3_5.yaml"), "--select-catalog")
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    assert "Three stars mutually > 15 deg apart: 100.00 % of the time" in out
    assert "alpha UMi (Polaris)" in out and "On-board catalogue selection" in out
    assert result.stderr.startswith("saved run ")
    (run,) = pads.runs()
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["kind"] == "availability" and manifest["status"] == "complete"
    assert manifest["summary"]["mean_available"] == pytest.approx(9.10, abs=0.01)
    names = {f["name"] for f in manifest["files"]}
    assert {
        "epochs.parquet",
        "stars.parquet",
        "histogram.parquet",
        "rules.parquet",
        "selection.parquet",
        "availability.png",
        "selected_catalog.csv",
        "result.json",
    } <= names
    epochs = pq.read_table(run / "epochs.parquet")
    assert epochs.num_rows == 1437 and epochs.column("n_available").to_pylist()[0] >= 6
    assert pq.read_table(run / "stars.parquet").num_rows == 24
    assert (run / "availability.png").read_bytes()[:4] == b"\x89PNG"
    assert catalog.load_catalog(run / "selected_catalog.csv").frame == "mean"


def test_options_are_recorded_as_overrides(pads):
    doc = pads.json("availability", "--orbit", "leo-sso", "--altitude-km", "800", *SHORT)
    assert doc["orbit"]["inclination_deg"] == pytest.approx(98.60, abs=0.01)
    assert doc["n_epochs"] == 60
    assert doc["overrides"] == [
        "orbit={type: leo-sso}",
        "orbit.altitude=800.0 km",
        "span.duration=2 hr",
        "span.step=120 s",
    ]
    resolved = json.loads((pads.runs()[0] / "study.json").read_text())
    assert resolved["orbit"] == {"type": "leo-sso", "altitude": "800.0 km"}


def test_set_after_options_and_into_default_sections(pads, tmp_path):
    """--set applies after the options (so it can refine the orbit an option chose) and
    can set a key of a section the study leaves at its defaults."""
    doc = pads.json(
        "availability",
        "--orbit",
        "leo-sso",
        "--altitude-km",
        "800",
        "--set",
        "orbit.ltan=6 hr",
        *SHORT,
    )
    assert doc["orbit"]["ltan_hours"] == 6.0
    bare = write(tmp_path, "schema: pads-availability/1\n")
    doc = pads.json("availability", str(bare), "--set", "exclusions.moon=30 deg", *SHORT)
    assert doc["rules"][4]["limit"] == "30 deg"
    typo = pads("availability", str(bare), "--set", "exclusionz.sun=1", *SHORT)
    assert typo.exit_code == 2
    assert (
        "unknown key 'exclusionz' (did you mean 'exclusions'?) (from --set "
        "exclusionz.sun=1)" in typo.stderr
    )


def test_sso_and_equatorial_and_kepler(pads):
    sso = pads.json("availability", str(STUDIES / "sso_800km.yaml"), "--duration", "2 hr")
    assert sso["orbit"]["ltan_hours"] == 10.5 and sso["n_epochs"] == 720
    assert sso["rules"][3]["star_hours_removed"] > 0  # the Earth
    eq = pads.json("availability", "--orbit", "equatorial", "--altitude-km", "1000", *SHORT)
    assert eq["orbit"]["inclination_deg"] == 0.0
    kep = pads.json(
        "availability",
        "--set",
        "orbit={type: kepler, a: 26560 km, e: 0.01, i: 55 deg, raan: 10 deg}",
        *SHORT,
    )
    assert kep["orbit"]["period_min"] == pytest.approx(717.8, abs=1)  # GPS-like
    assert kep["orbit"]["perigee_altitude_km"] == pytest.approx(26560 * 0.99 - 6378.137)
    assert kep["orbit"]["apogee_altitude_km"] == pytest.approx(26560 * 1.01 - 6378.137)
    assert eq["orbit"]["perigee_altitude_km"] == pytest.approx(1000)


def test_tle_orbit(pads, tmp_path):
    doc = pads.json("availability", "--tle", str(TLE), "--start", "2008-09-20T12:25:40Z", *SHORT)
    assert doc["orbit"]["type"] == "tle" and doc["orbit"]["title"] == "ISS (ZARYA)"
    assert doc["orbit"]["period_min"] == pytest.approx(91.6, abs=0.1)
    study = pads.json("availability", str(STUDIES / "tle_iss.yaml"), "--duration", "1 hr")
    assert study["n_epochs"] == 360


def test_selection_and_catalog_out(pads, tmp_path):
    out = tmp_path / "onboard.csv"
    doc = pads.json(
        "availability",
        str(STUDIES / "geo_table_3_5.yaml"),
        "--select-catalog",
        "12",
        "--catalog-out",
        str(out),
    )
    sel = doc["selection"]
    assert sel["n_stars"] <= 12 and sel["coverage"] == 1.0
    assert sel["table_3_5_overlap"]["chosen_in_table"] == sel["n_stars"]
    assert sel["stars"][0]["name"] == "alpha UMi (Polaris)"
    again = pads.json("availability", str(STUDIES / "geo_table_3_5.yaml"), "--catalog", str(out))
    assert again["fraction_ge3_separated"] == 1.0
    assert again["catalog"]["stars"] == sel["n_stars"]


def test_magnitude_systems(pads):
    v = pads.json("availability", "--magnitude", "V", "--mag-limit", "3.5", *SHORT)
    inst = pads.json("availability", *SHORT)
    assert v["catalog"]["stars_kept"] > inst["catalog"]["stars_kept"]  # red stars count
    faint = pads.json("availability", "--mag-limit", "5", *SHORT)
    assert faint["mean_available"] > 3 * inst["mean_available"]


def test_a_low_orbit_without_an_altitude_is_800_km(pads):
    doc = pads.json("availability", "--orbit", "leo-sso", "--duration", "1d", "--no-save")
    assert doc["orbit"]["perigee_altitude_km"] == pytest.approx(800, abs=1)


def test_baseline_writes_every_default():
    """studies/availability/baseline.yaml states each default of the schema."""
    written = load_study(STUDIES / "baseline.yaml", "availability").model
    defaults = AvailabilityStudy.model_validate({"schema": "pads-availability/1"})
    header = {"title", "description", "system"}  # the tracker is the system's (docs/systems.md)
    assert written.model_dump(exclude=header) == defaults.model_dump(exclude=header)


def test_help():
    proc = run_process("--help")
    assert "availability" in proc.stdout
    proc = run_process("availability", "--help")
    assert proc.returncode == 0 and "--select-catalog" in proc.stdout
    assert "pads availability --orbit geo --catalog table-3-5" in proc.stdout


# --------------------------------------------------------------------------- bad input


def write(tmp_path, text, name="study.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


GOOD = """\
schema: pads-availability/1
orbit:
  type: leo-sso
  altitude: 800 km
span:
  duration: 1 hr
  step: 60 s
"""


def test_the_good_study_runs(pads, tmp_path):
    doc = pads.json("availability", str(write(tmp_path, GOOD)))
    assert doc["n_epochs"] == 60


@pytest.mark.parametrize(
    "old, new, fragments",
    [
        (
            "altitude: 800 km",
            "altitude: 50 km",
            [
                "study.yaml:4: orbit.altitude",
                "expected an altitude of at least 100 km, got '50 km'",
            ],
        ),
        (
            "altitude: 800 km",
            "altitude: 8000 km",
            ["orbit", "no sun-synchronous orbit at 8000 km (the highest is 59"],
        ),
        (
            "type: leo-sso\n  altitude: 800 km",
            "type: kepler\n  a: 7000 km\n  i: 10 deg\n  e: 1.2",
            ["orbit.e", "expected an eccentricity in [0, 1), got 1.2"],
        ),
        (
            "type: leo-sso\n  altitude: 800 km",
            "type: kepler\n  a: 6400 km\n  i: 10 deg",
            ["orbit", "perigee altitude", "below 100 km"],
        ),
        (
            "type: leo-sso",
            "type: molniya",
            ["orbit", "unknown orbit type 'molniya'", "geo, leo-sso, equatorial, kepler, tle"],
        ),
        ("  step: 60 s", "  step: 0 s", ["span.step", "expected a positive time"]),
        ("  duration: 1 hr", "  duration: -1 hr", ["span.duration", "expected a positive time"]),
        ("  step: 60 s", "  step: 60", ["span.step", "add a unit"]),
        ("span:", "span:\n  start: 2026-02-30", ["span.start", "expected a UTC date"]),
        ("span:", "span:\n  start: soon", ["span.start", "expected a UTC date", "'soon'"]),
        (
            "span:",
            "tracker:\n  outer_limit: 95 deg\nspan:",
            ["tracker.outer_limit", "expected a gimbal limit in [0, 90] deg, got '95 deg'"],
        ),
        (
            "span:",
            "tracker:\n  inner_limit: -1 deg\nspan:",
            ["tracker.inner_limit", "expected a gimbal limit in [0, 90] deg"],
        ),
        (
            "span:",
            "tracker:\n  boresight: [0, -1, 0]\n  outer_axis: [0, 1, 1]\nspan:",
            ["tracker", "perpendicular"],
        ),
        ("span:", "exclusions:\n  sun: 200 deg\nspan:", ["exclusions.sun", "in [0, 180] deg"]),
        ("span:", "catalog:\n  magnitude: R\nspan:", ["catalog.magnitude", "'instrument' or 'V'"]),
        ("span:", "catalog:\n  colour: red\nspan:", ["catalog.colour", "unknown key 'colour'"]),
        (
            "  altitude: 800 km",
            "  altitude: 800 km\n  longitude: 10 deg",
            ["orbit.longitude", "unknown key 'longitude'"],
        ),
    ],
)
def test_malformed_studies(pads, tmp_path, old, new, fragments):
    text = GOOD.replace(old, new, 1)
    assert text != GOOD
    path = write(tmp_path, text)
    assert_user_error(pads, pads("availability", str(path)), str(path), *fragments)


@pytest.mark.parametrize(
    "args, fragments",
    [
        (
            ["--orbit", "leo-sso", "--altitude-km", "50"],
            ["--altitude-km 50: expected an altitude of at least 100 km"],
        ),
        (["--orbit", "molniya"], ["--orbit: unknown orbit 'molniya' (expected geo, leo-sso"]),
        (["--altitude-km", "800"], ["--altitude-km: a geo orbit has no altitude option"]),
        (["--orbit", "equatorial", "--altitude-km", "low"], ["--altitude-km: expected a number"]),
        (["--orbit", "tle"], ["--orbit tle needs --tle FILE"]),
        (["--orbit", "geo", "--tle", "x.tle"], ["--tle goes with --orbit tle"]),
        (["--start", "2026-13-01"], ["--start 2026-13-01: expected a UTC date"]),
        (["--start", "1850-01-01"], ["--start 1850-01-01: expected a date between 1900 and 2100"]),
        (["--duration", "0 s"], ["--duration 0 s: expected a positive time"]),
        (["--step", "-60 s"], ["--step -60 s: expected a positive time"]),
        (["--step", "60"], ["--step 60: expected a time", "add a unit"]),
        (["--duration", "100 yr", "--step", "0.1 s"], ["span: the span has", "epochs"]),
        (["--mag-limit", "bright"], ["--mag-limit: expected a number, got 'bright'"]),
        (["--magnitude", "B"], ["--magnitude: expected instrument or V, got 'B'"]),
        (["--catalog", "table-3-5", "--magnitude", "V"], ["table_3_5_geo.csv: no V magnitudes"]),
        (["--select-catalog", "2"], ["--select-catalog: expected a whole number of at least 3"]),
        (["--catalog-out", "x.csv"], ["--catalog-out needs --select-catalog"]),
        (["--select-catalog", "--catalog-out", "/nonexistent/x.csv"], ["no such folder"]),
        (
            ["--set", "tracker.outer_limit=91 deg"],
            ["tracker.outer_limit", "in [0, 90] deg", "(from --set tracker.outer_limit=91 deg)"],
        ),
    ],
)
def test_bad_options(pads, args, fragments):
    assert_user_error(pads, pads("availability", *args), *fragments)


def test_catalog_files(pads, tmp_path):
    missing = tmp_path / "nope.csv"
    assert_user_error(
        pads,
        pads("availability", "--catalog", str(missing)),
        f"{missing}: no such catalog file",
        "catalog.source",
    )
    bad = write(tmp_path, "id,ra_deg,dec_deg,mag_inst\nA,10,twenty,1\n", "bad.csv")
    assert_user_error(
        pads,
        pads("availability", "--catalog", str(bad)),
        f"{bad}:2: dec_deg: expected a finite number, got 'twenty'",
    )
    nocol = write(tmp_path, "id,ra_deg,mag_inst\nA,10,1\n", "nocol.csv")
    assert_user_error(
        pads, pads("availability", "--catalog", str(nocol)), "missing column 'dec_deg'"
    )
    study = write(tmp_path, GOOD + "catalog:\n  source: stars/mine.csv\n")
    assert_user_error(
        pads,
        pads("availability", str(study)),
        f"{tmp_path / 'stars' / 'mine.csv'}: no such catalog file",
    )


@pytest.mark.parametrize(
    "text, fragment",
    [
        (TLE.read_text().replace("2927", "2928"), "line 2: checksum"),
        (TLE.read_text().replace("1 25544U", "1 25544U "), "line 2: expected 69 characters"),
        ("just one line\n", "expected two TLE lines"),
    ],
)
def test_malformed_tle_files(pads, tmp_path, text, fragment):
    path = write(tmp_path, text, "bad.tle")
    assert_user_error(
        pads,
        pads("availability", "--tle", str(path), "--start", "2008-09-20"),
        f"{path}: {fragment}",
    )


def test_tle_too_far_from_its_epoch(pads):
    assert_user_error(
        pads,
        pads("availability", "--tle", str(TLE), "--start", "2009-01-01"),
        "the span reaches 103.5 days from the element set's epoch (2008-09-20)",
        "orbit.max_age is 30 days",
    )


def test_missing_tle_file(pads, tmp_path):
    assert_user_error(
        pads,
        pads("availability", "--tle", str(tmp_path / "gone.tle")),
        "gone.tle: no such TLE file",
    )


def test_wrong_kind_of_study(pads):
    assert_user_error(
        pads,
        pads("availability", str(ROOT / "studies" / "budget" / "pads_baseline.yaml")),
        "this is a pads-budget/1 study",
        "pads availability",
    )


def test_real_process_error_is_one_line(tmp_path):
    proc = run_process(
        "availability", "--orbit", "leo-sso", "--altitude-km", "50", "--db", str(tmp_path / "db")
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "db").exists()


def test_text_shows_the_ltan_and_hipparcos_numbers_for_unnamed_stars(pads):
    """A sun-synchronous orbit says its LTAN; a bright-catalogue star without a name shows
    its HIP number in the name column (the column was blank)."""
    result = pads(
        "availability", "--no-save", "--orbit", "leo-sso", "--set", "orbit.ltan=06:15", *SHORT
    )
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[1].startswith("orbit leo-sso (800 km, i = 98.60 deg, LTAN 06:15, period ")
    header = next(i for i, ln in enumerate(lines) if ln.startswith("id ") and "avail" in ln)
    first = lines[header + 1].split()
    assert first[0].startswith("HIP") and first[1:3] == ["HIP", first[0][3:]]
    geo = pads("availability", "--no-save", "--orbit", "geo", *SHORT).stdout
    assert "LTAN" not in geo
