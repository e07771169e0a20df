"""`pads flight-software --analysis commutation` (issue 13, section 2; Figure 5-5): the
rate-held-constant update against the true rotation, the classical coning drift as a
closed-form check, the limit cycle, the command's contract and bad input."""

from __future__ import annotations

import json
import math

import pytest

from pads_models.analyses import commutation as cm
from pads_models.analyses.roundoff import Motion
from pads_models.units import RAD_PER_ARCSEC
from tests.conftest import ROOT, run_process

STUDY = ROOT / "studies" / "flight_software" / "commutation.yaml"


@pytest.mark.parametrize("period_s", [0.05, 0.2, 0.5, 1.0, 1.7])
def test_the_coning_drift_is_the_classical_closed_form(period_s):
    """Coning of 1 mrad at 0.5 Hz for 20 min: the drift of the rate-held-constant update,
    against (a^2 w / 2)(1 - sin wT / wT) (less that of the truth's sub-steps), to 0.5 %
    (first order in a: the next term is a^2 smaller)."""
    config = cm.CommutationConfig(
        motions=("coning",),
        level1_periods_s=(period_s,),
        duration_s=1200.0,
        coning=cm.Coning(1e-3, 0.5),
    )
    case = cm.analyse(config).cases[0]
    w = math.pi
    x = w * period_s
    formula = 0.5 * 1e-6 * w * (1 - math.sin(x) / x) / RAD_PER_ARCSEC * 3600
    assert case.closed_form_drift_arcsec_per_hr == pytest.approx(formula, rel=3e-3)
    assert case.drift_arcsec_per_hr == pytest.approx(case.closed_form_drift_arcsec_per_hr, rel=5e-3)


def test_the_closed_form_helper():
    assert cm.coning_drift_rad_per_s(1e-3, 1.0, 1.0) == pytest.approx(0.5e-6 * 2 * math.pi)
    small = cm.coning_drift_rad_per_s(1e-3, 1.0, 1e-5)  # the series below wT = 1e-3
    x = 2 * math.pi * 1e-5
    assert small == pytest.approx(0.5e-6 * 2 * math.pi * x * x / 6, rel=1e-6)


def test_a_constant_rate_commutes():
    """A rate of fixed direction: the closed form is exact, whatever the period (to the
    rounding of float64 over 192,000 sub-steps)."""
    config = cm.CommutationConfig(
        motions=("limit_cycle",), level1_periods_s=(0.2, 2.0), limit_cycle=Motion(7.29e-5, 0.0, 0.0)
    )
    for case in cm.analyse(config).cases:
        assert case.error_max_arcsec < 1e-7  # float64 rounding


def test_the_limit_cycle_error_is_negligible_and_grows_as_t_squared():
    """At the report's 0.2 s the limit cycle's commutation error is a few thousandths of an
    arcsec per hour; it grows as T^2 (the rate reversals inside an interval)."""
    config = cm.CommutationConfig(motions=("limit_cycle",), level1_periods_s=(0.1, 0.2, 0.4))
    c = cm.analyse(config).cases
    assert c[1].drift_arcsec_per_hr < 0.01
    assert c[1].drift_arcsec_per_hr / c[0].drift_arcsec_per_hr == pytest.approx(4, rel=0.1)
    assert c[2].drift_arcsec_per_hr / c[1].drift_arcsec_per_hr == pytest.approx(4, rel=0.1)


def test_json_contract_saved_run_and_query(tmp_path):
    db = tmp_path / "db"
    proc = run_process(
        "flight-software", "--analysis", "commutation", "--format", "json", "--db", str(db)
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["analysis"] == "commutation" and doc["study"] == "commutation"
    assert len(doc["cases"]) == 12  # its time: benchmarks/RESULTS-flight-software.md
    for c in doc["cases"]:
        assert {
            "motion",
            "level1_period_s",
            "error_max_arcsec",
            "drift_arcsec_per_hr",
            "closed_form_drift_arcsec_per_hr",
        } <= set(c)
        assert (c["closed_form_drift_arcsec_per_hr"] is None) == (c["motion"] != "coning")
    coning = [c for c in doc["cases"] if c["motion"] == "coning"]
    for c in coning:
        assert c["drift_arcsec_per_hr"] == pytest.approx(
            c["closed_form_drift_arcsec_per_hr"], rel=0.01
        )
    folder = db / "runs" / doc["run_id"]
    assert {"commutation.parquet", "commutation.png"} <= {p.name for p in folder.iterdir()}
    proc = run_process(
        "query",
        "--db",
        str(db),
        "--format",
        "json",
        "SELECT count(*) FROM flight_software_commutation WHERE motion = 'coning'",
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["rows"] == [[6]]
    proc = run_process("regress", str(STUDY))
    assert proc.returncode == 0 and " 0 failed" in proc.stdout, proc.stdout[-2000:]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--set", "commutation.motions=[spin]"], "commutation.motions[0]:"),
        (
            ["--set", "commutation.level1_periods=[0.2 s, 0 s]"],
            "commutation.level1_periods[1]: expected a positive",
        ),
        (
            ["--set", "commutation.substeps=2"],
            "commutation.substeps: expected a number of "
            "sub-steps of the true attitude from 4 to 4096",
        ),
        (["--set", "commutation.coning.frequency=1 deg"], "'deg' is an angle unit"),
        (
            ["--set", "commutation.level1_periods=[30 s]", "--set", "commutation.duration=10 s"],
            "commutation.level1_periods: a period of 30 s is longer than the duration",
        ),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, args, message):
    db = tmp_path / "db"
    proc = run_process(
        "flight-software", "--analysis", "commutation", *args, "--db", str(db), cwd=ROOT
    )
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert message in proc.stderr and proc.stdout == "", proc.stderr
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())


def test_compare_overlays_two_commutation_runs(tmp_path):
    db = tmp_path / "db"
    ids = []
    for extra in ([], ["--set", "commutation.coning.frequency=2 Hz"]):
        proc = run_process(
            "flight-software",
            "--analysis",
            "commutation",
            "--set",
            "commutation.duration=1 min",
            *extra,
            "--format",
            "json",
            "--db",
            str(db),
        )
        assert proc.returncode == 0, proc.stderr
        ids.append(json.loads(proc.stdout)["run_id"])
    proc = run_process("compare", *ids, "--db", str(db), "--plot", str(tmp_path / "c.png"))
    assert proc.returncode == 0, proc.stderr
    assert "commutation.coning.frequency" in proc.stdout
    assert (tmp_path / "c.png").stat().st_size > 20_000
