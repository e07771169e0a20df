"""``pads servo-design`` as users run it: the JSON contract, saved tables and figures,
--analysis, --gimbal, --set, and every bad-input path (one line, exit 2, nothing written)."""

import json
import re
import subprocess
import sys
import textwrap

import pyarrow.parquet as pq
import pytest

from .conftest import ROOT, run_process
from .test_study_errors import assert_user_error

STUDY = ROOT / "studies" / "servo" / "pads_sta.yaml"


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """One default run (every analysis, both gimbals), shared by the contract tests."""
    from click.testing import CliRunner

    from pads_cli.main import cli

    db = tmp_path_factory.mktemp("servo") / "db"
    result = CliRunner().invoke(
        cli, ["servo-design", "--db", str(db), "--format", "json"], catch_exceptions=False
    )
    assert result.exit_code == 0, result.stderr
    [run] = sorted((db / "runs").iterdir())
    return json.loads(result.stdout), run


def test_json_contract(full):
    doc, run = full
    assert doc["analyses"] == ["tables", "anomalies", "bending", "synthesis"]
    assert set(doc["gimbals"]) == {"inner", "outer"}
    for g in doc["gimbals"].values():
        assert {
            "gains",
            "residuals_max",
            "phase_margin_deg",
            "gain_margin_db",
            "transient_error_arcsec",
        } <= set(g)
        assert set(g["gains"]) == {"Kp", "KIp", "KpA1", "KpA2", "KT", "KR", "L1", "L2", "L3", "Kp2"}
        assert g["residuals_max"] < 1e-8
        assert g["verification"]["reversal_steady"] == "none"
    assert doc["gimbals"]["inner"]["transient_error_arcsec"] == pytest.approx(159.3, abs=0.05)
    assert doc["gimbals"]["outer"]["transient_error_arcsec"] == pytest.approx(100.5, abs=0.05)
    assert doc["format"] == "pads-servo-result/2"
    tables = {t["id"]: t for t in doc["friction_tables"]}
    assert set(tables) == {"3-8", "3-9"}
    for table in tables.values():
        rows = table["rows"]
        assert [r["wn_rad_per_s"] for r in rows] == [1, 10, 20, 40, 80]
        for r in rows:
            assert {
                "wn_rad_per_s",
                "K_ft_lb_per_rad",
                "K_KI_ft_lb_per_rad_per_s",
                "transient_formula_arcsec",
                "transient_sim_arcsec",
                "limit_cycle",
                "limit_cycle_arcsec",
            } <= set(r)
            assert r["limit_cycle"] in ("none", "limit_cycle", "unstable")
            assert (r["limit_cycle_arcsec"] is None) == (r["limit_cycle"] != "limit_cycle")
            assert r["transient_formula_arcsec"] == pytest.approx(
                r["reported_transient_arcsec"], rel=0.05
            )
    assert [r["limit_cycle"] for r in tables["3-9"]["rows"]] == ["none"] * 4 + ["unstable"]
    row = tables["3-8"]["rows"][3]
    assert row["limit_cycle"] == "limit_cycle" and 10 < row["limit_cycle_arcsec"] < 60
    assert "lead ratio" in tables["3-8"]["note"]
    assert doc["run_id"] == run.name


def test_saved_run_has_tables_and_figures(full):
    doc, run = full
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["kind"] == "servo" and manifest["schema"] == "pads-servo/1"
    names = {f["name"] for f in manifest["files"]}
    assert names == {
        "tables.parquet",
        "transients.parquet",
        "figure_3_9.png",
        "leakage.parquet",
        "figure_3_11.png",
        "bending.parquet",
        "figure_3_13.png",
        "synthesis.parquet",
        "result.json",
        "study.json",
    }
    for png in ("figure_3_9.png", "figure_3_11.png", "figure_3_13.png"):
        assert (run / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tables = pq.read_table(run / "tables.parquet").to_pylist()
    assert len(tables) == 10
    assert {r["limit_cycle"] for r in tables} == {"none", "limit_cycle", "unstable"}
    syn = pq.read_table(run / "synthesis.parquet").to_pylist()
    assert {(r["gimbal"], r["name"]) for r in syn} >= {("inner", "KT"), ("outer", "L3")}
    assert json.loads((run / "result.json").read_text())["gimbals"] == doc["gimbals"]


def test_table_output_names_the_assumption(pads):
    result = pads("servo-design", "--analysis", "tables")
    assert result.exit_code == 0, result.stderr
    assert "Table 3-8" in result.stdout and "Table 3-9" in result.stdout
    assert "lead ratio 1.5" in result.stdout
    assert "unstable" in result.stdout
    assert "saved run" in result.stderr


def test_one_analysis_and_one_gimbal(pads):
    doc = pads.json("servo-design", "--analysis", "synthesis", "--gimbal", "outer")
    assert doc["analyses"] == ["synthesis"] and list(doc["gimbals"]) == ["outer"]
    assert "tables" not in doc and "bending" not in doc
    doc = pads.json("servo-design", "--analysis", "bending", "--analysis", "anomalies", "--no-save")
    assert doc["analyses"] == ["anomalies", "bending"]
    verdicts = {c["id"]: c["verdict"] for c in doc["bending"]["cases"]}
    assert verdicts["unfiltered"] == "phase-stabilised"
    assert verdicts["filters_3000"] == "marginal (unstable)"  # report: "only marginally stable"
    assert verdicts["bw60_cutoff_400"] == "gain-stabilised"
    assert doc["anomalies"]["ripple"]["jitter_arcsec"] < 1e-5


def test_set_moves_the_design_and_is_recorded(pads):
    doc = pads.json(
        "servo-design",
        "--analysis",
        "synthesis",
        "--gimbal",
        "inner",
        "--set",
        "objective=friction_transient",
    )
    inner = doc["gimbals"]["inner"]
    assert doc["objective"] == "friction_transient"
    assert inner["phase_margin_deg"] == pytest.approx(40.0, abs=0.01)
    assert inner["transient_error_arcsec"] < 159.3
    manifest = json.loads((pads.runs()[0] / "manifest.json").read_text())
    assert manifest["overrides"] == ["objective=friction_transient"]


def test_user_tables(pads, tmp_path):
    """A study of one's own: another KT, KR from the rule (omitted), other frequencies."""
    text = STUDY.read_text()
    start = text.index('  cases:\n    - id: "3-8"')
    end = text.index("anomalies:")
    mine = (
        text[:start] + ("  cases:\n    - {id: mine, rate_gain: 25 ft-lb/(rad/s)}\n\n") + text[end:]
    )
    mine = mine.replace(
        "natural_frequencies: [1 rad/s, 10 rad/s, 20 rad/s, 40 rad/s, 80 rad/s]",
        "natural_frequencies: [5 rad/s, 15 rad/s]",
    )
    path = tmp_path / "mine.yaml"
    path.write_text(mine)
    doc = pads.json("servo-design", str(path), "--analysis", "tables", "--no-save")
    table = doc["friction_tables"][0]
    rows = table["rows"]
    assert table["id"] == "mine" and [r["wn_rad_per_s"] for r in rows] == [5, 15]
    assert rows[0]["K_ft_lb_per_rad"] == pytest.approx(125.0)
    assert rows[1]["K_KI_ft_lb_per_rad_per_s"] == pytest.approx(5625.0)
    assert table["KR_s"] == pytest.approx(0.16 / 25)


@pytest.mark.parametrize(
    "override, fragments",
    [
        ("tables.inertia=-0.16 ft-lb-s^2", ["tables.inertia", "expected a positive inertia"]),
        (
            "synthesis.gimbals.inner.inertia=0 ft-lb-s^2",
            ["synthesis.gimbals.inner.inertia", "positive inertia"],
        ),
        ("bending.housing_inertia=0 ft-lb-s^2", ["bending.housing_inertia", "positive inertia"]),
        ("tables.cases.3-8.rate_gain=-10 ft-lb/(rad/s)", ["tables.cases[0].rate_gain", "positive"]),
        ("synthesis.amplifier_gain=0", ["synthesis.amplifier_gain", "positive voltage gain"]),
        ("synthesis.motor_constant=-0.0312 ft-lb/V", ["synthesis.motor_constant", "positive"]),
        ("synthesis.sensor_scale=0 V/rad", ["synthesis.sensor_scale", "positive"]),
        (
            "tables.natural_frequencies=[]",
            ["tables.natural_frequencies", "expected at least one natural frequency"],
        ),
        (
            "tables.natural_frequencies=[0 rad/s]",
            ["tables.natural_frequencies[0]", "positive angular frequency"],
        ),
        ("tables.natural_frequencies=[-20 rad/s]", ["natural_frequencies[0]", "positive"]),
        ("synthesis.natural_frequency=0 rad/s", ["synthesis.natural_frequency", "positive"]),
        ("synthesis.rate_loop_bandwidth=-60 rad/s", ["synthesis.rate_loop_bandwidth", "positive"]),
        ("bending.cases.unfiltered.bandwidth=0 rad/s", ["bending.cases[0].bandwidth", "positive"]),
        ("loop.sensor_bandwidth=0 Hz", ["loop.sensor_bandwidth", "positive"]),
        (
            "objective=fastest",
            [
                "synthesis.objective",
                "'dynamic_range', 'friction_transient' or 'phase_margin'",
                "'fastest'",
                "--set objective=fastest",
            ],
        ),
        ("lead_ratio=0.5", ["loop.lead_ratio", "expected 'ideal' or a lead ratio above 1"]),
        (
            "synthesis.natural_frequency=20 deg",
            ["expected an angular frequency", "'deg' is an angle"],
        ),
        ("tables.inertia=0.16", ["tables.inertia", "add a unit"]),
        ("anomalies.leakage.leakages=[]", ["anomalies.leakage.leakages", "at least one leakage"]),
        ("bending.cases=[]", ["bending.cases", "at least one rate-loop configuration"]),
        ("tables.cases=[]", ["tables.cases", "at least one table case"]),
        ("simulation.window=10 s", ["simulation.window", "shorter than min_duration"]),
        ("synthesis.limits.colour=red", ["synthesis.limits.colour", "unknown key"]),
        ("synthesis.rate_filters.0.kind=chebyshev", ["synthesis.rate_filters[0].kind"]),
        ("simulation.time_step=1e-9 s", ["simulation.time_step", "at least 1e-06"]),
        ("loop.sensor_lags=0", ["an ideal lead needs at least one sensor lag"]),
        (
            "tables.natural_frequencies=[0.01 rad/s]",
            ["simulation.max_duration", "more than the 120 s allowed"],
        ),
    ],
)
def test_bad_overrides(pads, override, fragments):
    assert_user_error(
        pads, pads("servo-design", "--set", override), "builtin:servo/pads_sta", *fragments
    )


def test_infeasible_design_names_the_conflict(pads):
    result = pads(
        "servo-design", "--analysis", "synthesis", "--set", "synthesis.limits.tach_min=0.1 V"
    )
    assert_user_error(
        pads,
        result,
        "synthesis.limits",
        "infeasible design for the inner gimbal",
        "KT*wD >= tach_min (synthesis.limits.tach_min)",
        "L3 <= limiter_max (synthesis.limits.limiter_max)",
    )


def test_infeasible_as_a_real_process_has_no_traceback(tmp_path):
    proc = run_process(
        "servo-design",
        "--analysis",
        "synthesis",
        "--db",
        str(tmp_path / "db"),
        "--set",
        "synthesis.limits.limiter_max=0.5 V",
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "infeasible design" in proc.stderr and proc.stdout == ""
    assert not (tmp_path / "db").exists()


@pytest.mark.parametrize(
    "edit, fragments",
    [
        (
            ("  inertia: $system.gimbal.inertia", "  inertia: 0 ft-lb-s^2"),
            ["tables.inertia", "positive"],
        ),
        (("  objective: $objective", "  objective: widest"), ["synthesis.objective", "'widest'"]),
        (("tables:", "tables:\n  colour: red"), ["tables.colour", "unknown key"]),
        (("schema: pads-servo/1", "schema: pads-servo/2"), ["unsupported version"]),
        (("synthesis:", "synthesis_x:"), ["missing required key 'synthesis'"]),
    ],
)
def test_malformed_study_files(pads, tmp_path, edit, fragments):
    text = STUDY.read_text()
    assert edit[0] in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    assert_user_error(pads, pads("servo-design", str(path)), str(path), *fragments)


def test_budget_study_is_refused(pads):
    budget = ROOT / "studies" / "budget" / "pads_baseline.yaml"
    assert_user_error(pads, pads("servo-design", str(budget)), "pads-budget/1 study", "pads budget")


def test_missing_gimbal(pads, tmp_path):
    path = tmp_path / "one.yaml"
    text = STUDY.read_text()
    path.write_text(re.sub(r"    outer: \{inertia: .*\n", "", text))
    assert_user_error(
        pads,
        pads("servo-design", str(path), "--analysis", "synthesis", "--gimbal", "outer"),
        "synthesis.gimbals",
        "no outer gimbal",
    )


def test_help_stays_light():
    """`pads --help` lists servo-design without importing casadi, control, scipy, numba or
    matplotlib."""
    code = textwrap.dedent("""
        import sys
        from click.testing import CliRunner
        from pads_cli.main import cli
        out = CliRunner().invoke(cli, ["--help"]).output
        assert "servo-design" in out, out
        heavy = {"casadi", "control", "scipy", "numba", "matplotlib"} & set(sys.modules)
        print(sorted(heavy))
    """)
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_requirements_one_a_line(pads):
    """The verdicts of the synthesis requirements, a line each (on one line they ran to
    330 characters)."""
    result = pads("servo-design", "--no-save", "--analysis", "synthesis", "--gimbal", "inner")
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    start = lines.index("Requirements:")
    assert lines[start + 1 :] == [
        "  inner phase_margin_min 43.9 (limit 40.0): met",
        "  inner transient_max 152.9 (limit 160.0): met",
        "  inner no_limit_cycle none (limit none): met",
    ]


def test_an_old_servo_run_is_overlaid(pads, tmp_path, monkeypatch):
    """A servo run saved before result format 2 names its natural frequency ``wn_rad_s``:
    the overlay reads it (it once read the new name twice and drew nothing)."""
    from types import SimpleNamespace

    from pads_models.kinds import KINDS
    from pads_models.render import overlay

    old = {
        "KT_ft_lb_s_per_rad": [0.1, 0.1, 0.4],
        "wn_rad_s": [2.0, 4.0, 2.0],
        "transient_sim_arcsec": [30.0, 10.0, 50.0],
    }
    monkeypatch.setattr(overlay, "table", lambda entry, name, columns=None: old)
    entry = SimpleNamespace(
        run_id="20261201T000000-servo-00000000", manifest={"study": "old", "overrides": []}
    )
    fig = KINDS["servo"].overlay_figure([entry])
    lines = fig.axes[0].get_lines()
    assert [list(line.get_xdata()) for line in lines] == [[2.0, 4.0], [2.0]]


class _InOrder:
    """A ThreadPoolExecutor that runs each call at once, in this thread."""

    def __init__(self, *args):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def submit(self, fn, *args):
        from concurrent.futures import Future

        future = Future()
        try:
            future.set_result(fn(*args))
        except Exception as exc:
            future.set_exception(exc)
        return future


def test_the_analyses_in_two_threads_give_what_they_give_in_order(full, monkeypatch):
    """servo-design runs its syntheses beside its other analyses (kinds.servo.run_analyses):
    the output is the bytes of running every step in order in one thread."""
    import concurrent.futures

    from click.testing import CliRunner

    from pads_cli.main import cli

    monkeypatch.setattr(concurrent.futures, "ThreadPoolExecutor", _InOrder)
    result = CliRunner().invoke(
        cli, ["servo-design", "--no-save", "--format", "json"], catch_exceptions=False
    )
    assert result.exit_code == 0, result.stderr
    in_order, (threaded, _) = json.loads(result.stdout), full
    assert in_order.pop("run_id") is None  # not saved; the threaded run was
    assert in_order == {k: v for k, v in threaded.items() if k != "run_id"}


def test_of_two_failing_analyses_the_first_is_reported(pads):
    """The friction tables (first) run too long and the synthesis (last, in the other thread)
    is infeasible: the error is the tables', as when they ran one after the other."""
    result = pads(
        *("servo-design", "--set", "tables.natural_frequencies=[0.01 rad/s]"),
        *("--set", "synthesis.limits.tach_min=0.1 V"),
    )
    assert_user_error(pads, result, "simulation.max_duration", "more than the 120 s allowed")
    assert "infeasible" not in result.stderr
