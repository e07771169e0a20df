"""`pads covariance` (issue 12): the output contract, the study files it takes, the database,
bad input.  The analysis itself is tested in tests/test_covariance.py."""

from __future__ import annotations

import json
import math

import pytest

from tests.conftest import run_process

BASELINE = "studies/simulate/geo_baseline.yaml"


@pytest.fixture(scope="module")
def baseline_json(tmp_path_factory):
    db = tmp_path_factory.mktemp("cov") / "db"
    proc = run_process("covariance", "--format", "json", "--db", str(db))
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout), db


def test_json_contract(baseline_json):
    doc, _ = baseline_json
    for key in (
        "run_id",
        "study",
        "times_s",
        "true_rss_arcsec",
        "filter_rss_arcsec",
        "steady_state",
        "contributions",
    ):
        assert key in doc
    n = len(doc["times_s"])
    assert n == 24 and len(doc["true_rss_arcsec"]) == n and len(doc["filter_rss_arcsec"]) == n
    assert set(doc["steady_state"]) >= {"true_rss_arcsec", "filter_rss_arcsec", "window_s"}
    assert all({"source", "steady_state_rss_arcsec"} <= set(c) for c in doc["contributions"])


def test_contributions_add_in_variance_to_the_steady_state(baseline_json):
    doc, _ = baseline_json
    total = sum(c["steady_state_rss_arcsec"] ** 2 for c in doc["contributions"])
    assert math.sqrt(total) == pytest.approx(doc["steady_state"]["true_rss_arcsec"], rel=1e-9)
    assert sum(c["share_of_variance"] for c in doc["contributions"]) == pytest.approx(1.0)


def test_steady_state_is_the_rms_over_the_window(baseline_json):
    doc, _ = baseline_json
    t, rss = doc["times_s"], doc["true_rss_arcsec"]
    window = doc["steady_state"]["window_s"]
    inside = [r for ti, r in zip(t, rss, strict=True) if ti >= t[-1] - window]
    rms = math.sqrt(sum(r * r for r in inside) / len(inside))
    assert doc["steady_state"]["true_rss_arcsec"] == pytest.approx(rms, rel=1e-12)


def test_the_report_tuning_is_inconsistent_and_the_analysis_says_why(baseline_json):
    """The report's filter does not model the 1.4 arcsec sensor bias: the true error is
    larger than the filter believes (expected NEES about 10 against 3), and the bias is one
    of the two largest sources."""
    doc, _ = baseline_json
    s = doc["steady_state"]
    assert s["true_rss_arcsec"] > 1.3 * s["filter_rss_arcsec"]
    assert 8 < s["expected_nees"] < 14
    assert "sensor_bias" in [c["source"] for c in doc["contributions"][:2]]


def test_saved_as_a_covariance_run_with_its_tables(baseline_json, tmp_path):
    doc, db = baseline_json
    folder = db / "runs" / doc["run_id"]
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["kind"] == "covariance"
    assert json.loads((folder / "study.json").read_text())["schema"] == "pads-covariance/1"
    assert {"updates.parquet", "contributions.parquet"} <= {p.name for p in folder.iterdir()}
    proc = run_process(
        "query",
        "--db",
        str(db),
        "--format",
        "json",
        "SELECT count(DISTINCT source) AS n FROM covariance_contributions",
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["rows"] == [[len(doc["contributions"])]]
    proc = run_process("plot", doc["run_id"], "--db", str(db), "--out", str(tmp_path / "p"))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "p" / "covariance.png").stat().st_size > 10_000  # drawn on demand


def test_a_covariance_study_file_on_a_simulation_base(tmp_path):
    proc = run_process(
        "covariance",
        "studies/covariance/geo_baseline.yaml",
        "--no-save",
        "--set",
        "run.duration=30 min",
        "--format",
        "json",
    )
    assert proc.returncode == 0, proc.stderr
    assert len(json.loads(proc.stdout)["times_s"]) == 6
    proc = run_process("simulate", "studies/covariance/geo_baseline.yaml", "--no-save")
    assert proc.returncode == 2 and "run it with `pads covariance`" in proc.stderr


def test_check_mc_agrees_for_the_baseline(tmp_path):
    """--check-mc: a 100-run Monte Carlo of the same study beside the analysis, saved with
    the run (its per-update RMS in the updates table)."""
    proc = run_process(
        "covariance", "--check-mc", "100", "--format", "json", "--db", str(tmp_path / "db")
    )
    assert proc.returncode == 0, proc.stderr
    mc = json.loads(proc.stdout)["check_mc"]
    assert mc["runs"] == 100 and mc["agrees"] is True
    assert len(mc["mc_true_rss_arcsec"]) == 24
    assert mc["steady_state_mc_rss_arcsec"] == pytest.approx(3.5, rel=0.06)
    assert abs(mc["nees_mean"] - mc["expected_nees"]) < 4 * mc["nees_standard_error"] + 0.5


def test_overrides_are_named_in_the_header():
    proc = run_process(
        "covariance", "--no-save", "--set", "tracker.sensor_bias=0 arcsec", "--duration", "30 min"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0].endswith(
        "linear covariance analysis  [with run.duration=30 min tracker.sensor_bias=0 arcsec]"
    )


@pytest.mark.parametrize(
    "args, message",
    [
        (["--check-mc", "1"], "check_mc: expected 0 (none) or 2 to 100,000 runs"),
        (["--check-mc", "100000000"], "check_mc: expected 0 (none) or 2 to 100,000 runs"),
        (  # its six updates end before the NEES is averaged
            ["--check-mc", "12", "--duration", "30 min"],
            "run.duration: check_mc: the check averages the NEES over the updates after the "
            "first 6 (metrics.convergence_updates), and a run of 30 min has 6: expected a "
            "run.duration longer than 30 min",
        ),
        (["--set", "filter.nonsense=1"], "filter.nonsense"),
        (["--set", "tracker.sensor_bias=3 deg/hr"], "tracker.sensor_bias"),
        (["nothere.yaml"], "nothere.yaml"),
        (["studies/budget/pads_baseline.yaml"], "pads-budget/1"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, args, message):
    db = tmp_path / "db"
    proc = run_process("covariance", *args, "--db", str(db))
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert message in proc.stderr and proc.stdout == ""
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())


def test_compare_a_budget_with_a_covariance_run(baseline_json):
    """Table 3-1 beside each element's sources through the filter: the gyro rows are
    estimated away (bias), the star-sensor rows pass through; the total is the covariance's
    steady state per axis."""
    doc, db = baseline_json
    assert run_process("budget", "--db", str(db)).returncode == 0
    runs = json.loads(
        run_process("runs", "list", "--db", str(db), "--kind", "budget", "--format", "json").stdout
    )["runs"]
    proc = run_process(
        "compare", runs[0]["run_id"], doc["run_id"], "--db", str(db), "--format", "json"
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)["budget_against_covariance"]
    row = {r["id"]: r for r in out["rows"]}
    assert row["gra"]["through_filter_arcsec"] < 0.3 * row["gra"]["budget_sigma_arcsec"]
    assert row["ssu_nea"]["through_filter_arcsec"] > row["ssu_nea"]["budget_sigma_arcsec"]
    assert row["computation"]["through_filter_arcsec"] is None  # not modelled
    assert out["total"]["through_filter_arcsec"] == pytest.approx(
        doc["steady_state"]["true_rss_arcsec"] / math.sqrt(3), rel=1e-9
    )
    text = run_process("compare", runs[0]["run_id"], doc["run_id"], "--db", str(db))
    assert text.returncode == 0 and "through the filter" in text.stdout


def test_a_covariance_that_loses_positive_definiteness_is_a_failed_run(tmp_path):
    """The report's simple update with a huge P0 and a tiny R goes indefinite at the first
    update: the time and reason are printed, the run is saved as their record, exit 1."""
    db = tmp_path / "db"
    proc = run_process(
        "covariance",
        "--set",
        "filter.joseph=false",
        "--set",
        "filter.p0_attitude=0.5 rad",
        "--set",
        "filter.r=1e-12 rad",
        "--duration",
        "30 min",
        "--db",
        str(db),
    )
    assert proc.returncode == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert (
        "FAILED: the covariance analysis stopped at 5.0 min: filter covariance not "
        "positive definite" in proc.stdout
    )
    (run,) = (db / "runs").iterdir()
    result = json.loads((run / "result.json").read_text())
    assert result["failed_at_s"] == 300.0 and "positive definite" in result["failure"]
