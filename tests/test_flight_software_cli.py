"""`pads flight-software --analysis sizing` (issue 13, item 1): the output contract, the
report's total and load, re-sizing with --set, the built-in studies, the database, bad input.
The operation counts themselves are tested in tests/test_flight_sizing.py."""

from __future__ import annotations

import json

import pytest

from tests.conftest import ROOT, run_process

STUDIES = ROOT / "studies" / "flight_software"
FILTER_ROWS = ("covariance_propagation", "gain", "covariance_update", "state_update")


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """The default study, saved, as a real process: (JSON document, database)."""
    db = tmp_path_factory.mktemp("fsw") / "db"
    proc = run_process(
        "flight-software", "--analysis", "sizing", "--format", "json", "--db", str(db)
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout), db


def rows(doc) -> dict:
    return {r["function"]: r for r in doc["rows"]}


def test_json_contract(saved):
    doc, _ = saved
    assert doc["analysis"] == "sizing" and doc["run_id"]
    for key in (
        "rows",
        "total_adds_per_s",
        "report_total_adds_per_s",
        "processor",
        "load_fraction",
    ):
        assert key in doc
    assert len(doc["rows"]) == 14
    for r in doc["rows"]:
        assert {"function", "operations", "rate_hz", "adds_per_s", "report", "reason"} <= set(r)
        assert set(r["operations"]) == {"A", "M", "D"}
        ops = r["operations"]
        assert r["adds_per_s"] == pytest.approx(
            (ops["A"] + 8 * ops["M"] + 16 * ops["D"]) * r["rate_hz"], rel=1e-12
        )
        if r["report"] is not None:
            assert {"operations", "rate_hz", "adds_per_s"} <= set(r["report"])
            rep = r["report"]["operations"]
            assert r["report"]["adds_per_s"] == pytest.approx(
                (rep["A"] + 8 * rep["M"] + 16 * rep["D"]) * r["report"]["rate_hz"], rel=1e-12
            )
    assert [r["function"] for r in doc["rows"] if r["report"] is None] == [
        "transition_closure",
        "innovation_test",
    ]
    assert doc["total_adds_per_s"] == pytest.approx(sum(r["adds_per_s"] for r in doc["rows"]))
    assert doc["processor"]["name"].startswith("PADS DPA")
    assert {
        "instruction_time_s",
        "mips",
        "word_bits",
        "float_unit",
        "load_fraction",
        "margin_fraction",
    } <= set(doc["processor"])


def test_the_reports_total_and_load(saved):
    """53,871 adds/s as printed and from (A + 8M + 16D) x rate; 0.539 of the 10 us DPA.
    pads' own count at the same rates does not fit it: star selection every second."""
    doc, _ = saved
    assert doc["report_total_adds_per_s"] == 53871
    assert round(doc["report_arithmetic_total_adds_per_s"]) == 53871
    assert doc["report_load_fraction"] == pytest.approx(0.53871)
    assert doc["report_processor"]["instruction_time_s"] == pytest.approx(10e-6)
    assert doc["load_fraction"] == pytest.approx(doc["total_adds_per_s"] * 10e-6)
    assert doc["load_fraction"] > 1 and doc["report_processor"]["fits"] is False
    assert doc["largest_function"] == "star_selection"
    assert doc["configuration"]["table_5_1_conditions"] is True


def test_the_text_shows_the_table_side_by_side(pads):
    result = pads("flight-software", "--no-save")
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    lines = out.splitlines()
    assert lines[0] == "PADS flight software at Table 5-1's conditions"
    assert lines[1].startswith("[sizing (Sec. 5, Table 5-1): 3 gyros, 6 states; Level 1 ")
    table = next(i for i, ln in enumerate(lines) if ln.startswith("function"))
    assert lines[table + 1].split()[:5] == ["Gyro", "processing", "5/s", "535A+36M", "4,115"]
    total = next(ln for ln in lines if ln.startswith("Total"))
    assert total.split()[1:3] == ["53,871", "138,976"]
    assert "0.539" in out and "does not fit" in out
    words = " ".join(out.split())  # across the wrapped lines
    assert (
        "pads computes the gimbal angles of every catalogue star (50) at each selection, "
        "every 1 s" in words
    )
    assert "Why pads' counts differ from the 1974 coding:" in out


@pytest.mark.parametrize(
    "analysis, label",
    [
        ("roundoff", "[round-off (Sec. 5.1, Figure 5-4): 10 min, 3,000 Level-1 steps"),
        ("commutation", "[commutation (Sec. 5.1, Figure 5-5): 10 min; the closed form"),
    ],
)
def test_the_heading_says_the_title_once(pads, analysis, label):
    """The title on its own line, then the analysis in a word (the title often names it:
    'Round-off of the Level-1 attitude algorithm ...: word length and round-off of the
    Level-1 attitude algorithm' said it twice)."""
    result = pads(
        "flight-software",
        "--analysis",
        analysis,
        "--no-save",
        "--set",
        f"{analysis}.duration=10 min",
        "--set",
        "title=My study",
    )
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == f"My study  [with {analysis}.duration=10 min title=My study]"
    assert lines[1].startswith(label)
    assert "Level-1 attitude algorithm" not in lines[1]


def test_more_states_grow_the_filter_rows_only(pads):
    base = rows(pads.json("flight-software", "--no-save"))
    nine = pads.json("flight-software", "--no-save", "--set", "sizing.n_states=9")
    grown = rows(nine)
    assert nine["configuration"]["n_states"] == 9
    assert nine["configuration"]["table_5_1_conditions"] is False
    for f in FILTER_ROWS:
        assert grown[f]["adds_per_s"] > base[f]["adds_per_s"]
        assert grown[f]["resized_report_adds_per_s"] > base[f]["report"]["adds_per_s"]
    for f in ("gyro_processing", "star_selection", "transition_matrix", "measurement_matrix"):
        assert grown[f]["adds_per_s"] == base[f]["adds_per_s"]
    assert nine["report_total_adds_per_s"] == 53871  # the printed table stays


def test_the_studys_processor_speed_changes_its_load(pads):
    base = pads.json("flight-software", "--no-save")
    fast = pads.json("flight-software", "--no-save", "--set", "processor.mips=1")
    p = fast["processor"]
    assert p["instruction_time_s"] == pytest.approx(1e-6) and p["mips"] == pytest.approx(1)
    assert p["load_fraction"] == pytest.approx(base["processor"]["load_fraction"] / 10)
    assert fast["processor_load_fraction"] == p["load_fraction"] and p["fits"] is True
    assert fast["load_fraction"] == base["load_fraction"]  # the report's DPA is the DPA
    text = pads("flight-software", "--no-save", "--set", "processor.mips=1").stdout
    assert "report  PADS DPA" in text and "study   PADS DPA" in text


def test_a_float_unit_makes_a_value_one_word():
    """The same operations on a 32-bit machine with a float unit: an add, a multiply and a
    divide each one instruction (per row: adds + multiplies + divides, rate, subroutines
    expanded)."""
    import pads_models as pads

    r = pads.run(pads.load_study(STUDIES / "modern_processor.yaml")).to_dict()
    p = r["processor"]
    assert p["float_unit"] and p["words_per_value"] == 1 and p["multiply_adds"] == 1
    assert p["load_fraction"] == pytest.approx(
        sum(row["processor_adds_per_s"] for row in r["rows"]) * 20e-9
    )
    assert p["load_fraction"] < 0.01 < r["load_fraction"]


def test_the_builtin_studies(pads):
    """Reachable by name; at pads' own schedule (one selection per 5-minute update, 24
    stars, the Joseph form) the software fits the report's processor."""
    simulated = pads.json(
        "flight-software", "builtin:flight_software/pads_as_simulated", "--no-save"
    )
    c = simulated["configuration"]
    assert (c["level2_period_s"], c["level3_period_s"], c["n_catalog_stars"], c["joseph"]) == (
        300.0,
        300.0,
        24,
        True,
    )
    assert simulated["load_fraction"] < 0.5 and simulated["report_processor"]["fits"]
    assert simulated["largest_function"] != "star_selection"
    from pads_models.study.builtin import builtin_names

    assert {
        "flight_software/pads_table_5_1",
        "flight_software/pads_as_simulated",
        "flight_software/modern_processor",
    } <= set(builtin_names())


def test_a_sizing_sweep(pads, tmp_path):
    path = tmp_path / "states.yaml"
    path.write_text(
        f"schema: pads-flight-software/1\nbase: {STUDIES / 'pads_table_5_1.yaml'}\n"
        "sweep:\n  grid:\n    sizing.n_states: [6, 9, 12]\n"
    )
    doc = pads.json("flight-software", str(path))
    assert [c["status"] for c in doc["cases"]] == ["ran"] * 3
    totals = [c["summary"]["total_adds_per_s"] for c in doc["cases"]]
    assert totals == sorted(totals) and len(set(totals)) == 3


def test_saved_run_its_table_query_list_plot_and_compare(saved, tmp_path):
    doc, db = saved
    run_id = doc["run_id"]
    assert "-flight-software-" in run_id
    from pads_models.db.store import TMP_RUN

    assert TMP_RUN.match(f"{run_id}.4242")  # `pads runs gc` knows its folders
    folder = db / "runs" / run_id
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["kind"] == "flight-software"
    assert manifest["options"] == {"analysis": "sizing"}
    assert json.loads((folder / "study.json").read_text())["schema"] == "pads-flight-software/1"
    names = {p.name for p in folder.iterdir()}
    assert "sizing.parquet" in names and not any(n.endswith(".png") for n in names)
    proc = run_process(
        "query",
        "--db",
        str(db),
        "--format",
        "json",
        "SELECT count(*), sum(adds_per_s), count(report_adds_per_s) FROM flight_software_sizing",
    )
    assert proc.returncode == 0, proc.stderr
    ((n, total, with_report),) = json.loads(proc.stdout)["rows"]
    assert (n, with_report) == (14, 12) and total == pytest.approx(doc["total_adds_per_s"])
    proc = run_process("runs", "list", "--db", str(db), "--kind", "flight-software")
    assert proc.returncode == 0 and run_id in proc.stdout, proc.stderr
    proc = run_process("plot", run_id, "--db", str(db), "--out", str(tmp_path / "p"))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "p" / "sizing.png").stat().st_size > 10_000
    assert "results identical" in proc.stderr + proc.stdout
    second = run_process(
        "flight-software", "--set", "sizing.n_states=9", "--format", "json", "--db", str(db)
    )
    other = json.loads(second.stdout)["run_id"]
    proc = run_process("compare", run_id, other, "--db", str(db), "--plot", str(tmp_path / "c.png"))
    assert proc.returncode == 0, proc.stderr
    assert "sizing.n_states" in proc.stdout and (tmp_path / "c.png").exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["--set", "processor.word_bits=4"],
            "processor.word_bits: expected a word length in bits from 8 to 64, got 4",
        ),
        (["--set", "sizing.n_stars=24"], "unknown key 'n_stars'"),
        (
            ["--set", "processor.instruction_time=null"],
            "processor: expected the processor's instruction time",
        ),
        (["--set", "processor={name: mine, word_bits: 32}"], "instruction time"),
        (["--set", "sizing.level3_period=-30 s"], "sizing.level3_period: expected a positive"),
        (["--set", "sizing.level1_period=5 deg"], "'deg' is an angle unit"),
        (["--set", "sizing.n_states=5"], "from 6 to 64"),
        (["--set", "processor.mips=1", "--set", "processor.instruction_time=1 us"], "not both"),
        (["studies/budget/pads_baseline.yaml"], "pads-budget/1"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, args, message):
    db = tmp_path / "db"
    proc = run_process("flight-software", *args, "--db", str(db), cwd=ROOT)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert message in proc.stderr and proc.stdout == ""
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())


def test_analysis_is_a_choice_of_the_registry(tmp_path):
    """--analysis lists the registry's analyses in --help and refuses another as click does
    for every choice option (its usage error, exit 2), writing nothing."""
    from pads_models.kinds.flight_software import ANALYSES

    proc = run_process("flight-software", "--help")
    assert f"--analysis [{'|'.join(ANALYSES)}]" in proc.stdout
    db = tmp_path / "db"
    proc = run_process("flight-software", "--analysis", "roundof", "--db", str(db), cwd=ROOT)
    assert proc.returncode == 2 and proc.stdout == "" and "Traceback" not in proc.stderr
    assert "'roundof' is not one of 'sizing', 'roundoff', 'commutation'" in proc.stderr
    assert not db.exists()


def test_a_library_error_is_a_located_study_error():
    """What only the library would refuse still comes out as a one-line error at its key."""
    import pads_models as pads
    from pads_models.errors import StudyError
    from pads_models.kinds.flight_software import _library

    study = pads.load_study(STUDIES / "pads_table_5_1.yaml")

    def refuse():
        raise ValueError("word_bits: expected a whole number from 8 to 64, got 4")

    with pytest.raises(StudyError, match=r"processor\.word_bits: expected a whole number"):
        _library(study, "processor", refuse)
