"""`pads flight-software --analysis roundoff` (issue 13, section 2; Figure 5-4): the JSON
contract, what the cases show, the saved run (tables, figure, query, regress), bad input.
The arithmetic itself is tested in tests/test_flight_arithmetic.py."""

from __future__ import annotations

import json

import pytest

from tests.conftest import ROOT, run_process

STUDY = ROOT / "studies" / "flight_software" / "roundoff.yaml"
CASE_KEYS = {
    "arithmetic",
    "word_bits",
    "rounding",
    "renormalize",
    "error_rss_arcsec",
    "error_max_arcsec",
}


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """The built-in round-off study (2 h, 21 cases), saved, as a real process."""
    db = tmp_path_factory.mktemp("roundoff") / "db"
    proc = run_process(
        "flight-software", str(STUDY), "--analysis", "roundoff", "--format", "json", "--db", str(db)
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout), db


def case(doc, arithmetic="fixed", word_bits=32, rounding="round", renormalize=1) -> dict:
    return next(
        c
        for c in doc["cases"]
        if (c["arithmetic"], c["word_bits"], c["rounding"], c["renormalize"])
        == (arithmetic, word_bits, rounding, renormalize)
    )


def test_json_contract(saved):
    doc, _ = saved
    assert doc["analysis"] == "roundoff" and doc["run_id"]
    assert doc["duration_s"] == 7200.0 and doc["n_steps"] == 36_000
    assert len(doc["cases"]) == 3 * 2 * 3 + 3
    for c in doc["cases"]:
        assert CASE_KEYS <= set(c)
        assert c["error_max_arcsec"] >= c["error_rss_arcsec"] >= 0
    assert {(c["arithmetic"], c["word_bits"]) for c in doc["cases"]} == {
        ("fixed", 16),
        ("fixed", 24),
        ("fixed", 32),
        ("float32", 32),
    }
    assert {c["renormalize"] for c in doc["cases"]} == {0, 1, 100}
    assert doc["computation_budget_arcsec"] == 0.5


def test_what_the_word_length_does_over_two_hours(saved):
    """32-bit fixed point, rounded, adds well under Table 3-1's 0.5 arcsec per update
    and under 1 arcsec in 2 h; truncated it drifts to tens of arcsec; 24 bits is tens to
    thousands; 16 bits loses the attitude increments altogether (the vehicle turns 30 deg
    in 2 h, 108,000 arcsec)."""
    doc, _ = saved
    r32 = case(doc)
    assert r32["error_per_update_arcsec"] < 0.1 and r32["error_max_arcsec"] < 1.0
    t32 = case(doc, rounding="truncate")
    assert t32["error_max_arcsec"] > 20 * r32["error_max_arcsec"]
    assert t32["error_per_update_arcsec"] > 0.5
    for renorm in (0, 1, 100):
        errors = [
            case(doc, word_bits=b, renormalize=renorm)["error_max_arcsec"] for b in (16, 24, 32)
        ]
        assert errors == sorted(errors, reverse=True)
        for rounding_wins in (16, 24, 32):
            assert (
                case(doc, word_bits=rounding_wins, renormalize=renorm)["error_rss_arcsec"]
                < case(doc, word_bits=rounding_wins, rounding="truncate", renormalize=renorm)[
                    "error_rss_arcsec"
                ]
            )
    assert case(doc, word_bits=16)["error_max_arcsec"] > 1e5
    f32 = case(doc, "float32", 32)
    assert 1 < f32["error_max_arcsec"] < 100


def test_float64_against_itself_is_zero_and_the_text(pads):
    doc = pads.json(
        "flight-software",
        "--analysis",
        "roundoff",
        "--no-save",
        "--set",
        "roundoff.arithmetic=[float64]",
        "--set",
        "roundoff.duration=10 min",
    )
    assert [c["renormalize"] for c in doc["cases"]] == [1, 100, 0]
    for c in doc["cases"]:
        assert c["word_bits"] == 64 and c["error_rss_arcsec"] == 0
        assert c["error_max_arcsec"] == 0 and c["error_final_arcsec"] == 0
        assert c["error_per_update_arcsec"] == 0
    text = pads(
        "flight-software",
        "--analysis",
        "roundoff",
        "--no-save",
        "--set",
        "roundoff.word_bits=32",
        "--set",
        "roundoff.arithmetic=fixed",
        "--set",
        "roundoff.duration=10 min",
    ).stdout
    assert "(Sec. 5.1, Figure 5-4)" in " ".join(text.split())
    assert "3,000 Level-1 steps of 0.2 s" in " ".join(text.split())
    assert "Table 3-1's Computation row is 0.5 arcsec" in text


def test_saved_run_tables_figure_query_and_regress(saved, tmp_path):
    doc, db = saved
    folder = db / "runs" / doc["run_id"]
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["options"] == {"analysis": "roundoff"}
    assert {"roundoff.parquet", "roundoff_history.parquet", "roundoff.png"} <= {
        p.name for p in folder.iterdir()
    }
    assert (folder / "roundoff.png").stat().st_size > 30_000
    proc = run_process(
        "query",
        "--db",
        str(db),
        "--format",
        "json",
        "SELECT count(*), count(DISTINCT t_s), max(t_s) FROM flight_software_roundoff_history",
    )
    assert proc.returncode == 0, proc.stderr
    ((n, times, last),) = json.loads(proc.stdout)["rows"]
    assert (n, times, last) == (21 * 721, 721, 7200.0)
    proc = run_process(
        "query",
        "--db",
        str(db),
        "--format",
        "json",
        "SELECT max(error_max_arcsec) FROM flight_software_roundoff WHERE "
        "word_bits = 32 AND rounding = 'round' AND arithmetic = 'fixed'",
    )
    ((worst,),) = json.loads(proc.stdout)["rows"]
    assert worst == pytest.approx(
        max(
            c["error_max_arcsec"]
            for c in doc["cases"]
            if (c["arithmetic"], c["word_bits"], c["rounding"]) == ("fixed", 32, "round")
        )
    )
    proc = run_process("regress", str(STUDY))
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert " 0 failed" in proc.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["--set", "roundoff.word_bits=[16, 4]"],
            "roundoff.word_bits[1]: expected a word length in bits from 8 to 64, got 4",
        ),
        (["--set", "roundoff.word_bits=65"], "from 8 to 64, got 65"),
        (["--set", "roundoff.arithmetic=[fixd]"], "roundoff.arithmetic[0]:"),
        (["--set", "roundoff.rounding=nearest"], "roundoff.rounding[0]:"),
        (["--set", "roundoff.renormalize_every=-1"], "roundoff.renormalize_every[0]: expected"),
        (["--set", "roundoff.duration=0 s"], "roundoff.duration: expected a positive"),
        (["--set", "roundoff.duration=3 day"], "roundoff.duration: expected a time between"),
        (["--set", "roundoff.motion.limit_cycle_rate=1 deg"], "'deg' is an angle unit"),
        (["--set", "roundoff.precision=32"], "unknown key 'precision'"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, args, message):
    db = tmp_path / "db"
    proc = run_process(
        "flight-software", "--analysis", "roundoff", *args, "--db", str(db), cwd=ROOT
    )
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert message in proc.stderr and proc.stdout == ""
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())


def test_a_motion_too_fast_for_the_scale_is_a_located_error(tmp_path):
    """A step beyond the fixed-point scale of the angle increment (2^-7 rad per axis)."""
    db = tmp_path / "db"
    proc = run_process(
        "flight-software",
        "--analysis",
        "roundoff",
        "--set",
        "roundoff.motion.orbit_rate=0.5 deg/s",
        "--set",
        "sizing.level1_period=1 s",
        "--db",
        str(db),
        cwd=ROOT,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "roundoff.motion: a Level-1 step of" in proc.stderr
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())


def test_plot_recomputes_and_compare_overlays(saved, tmp_path):
    """`pads plot` recomputes the run (identical results) and writes its figure; `pads
    compare` overlays two round-off runs (each case's largest error)."""
    doc, db = saved
    proc = run_process("plot", doc["run_id"], "--db", str(db), "--out", str(tmp_path / "p"))
    assert proc.returncode == 0, proc.stderr
    assert "results identical" in proc.stderr + proc.stdout
    assert (tmp_path / "p" / "roundoff.png").stat().st_size > 30_000
    short = run_process(
        "flight-software",
        "--analysis",
        "roundoff",
        "--set",
        "roundoff.duration=10 min",
        "--format",
        "json",
        "--db",
        str(db),
    )
    other = json.loads(short.stdout)["run_id"]
    proc = run_process(
        "compare", doc["run_id"], other, "--db", str(db), "--plot", str(tmp_path / "c.png")
    )
    assert proc.returncode == 0, proc.stderr
    assert "roundoff.duration" in proc.stdout and (tmp_path / "c.png").stat().st_size > 20_000


def test_the_python_of_the_docs_runs(tmp_path, monkeypatch):
    """docs/flight_software.md's Python example, as written."""
    import re

    blocks = re.findall(
        r"```python\n(.*?)```", (ROOT / "docs" / "flight_software.md").read_text(), flags=re.S
    )
    assert blocks
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "flight_software.md example", "exec"), namespace)
    worst = namespace["history"].groupby("rounding").error_arcsec.max()
    assert worst["round"] < 1.0 < 20 < worst["truncate"]
