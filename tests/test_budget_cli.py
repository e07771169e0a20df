"""``pads budget`` as users run it: formats, modes, what-ifs, exit codes, saved runs."""

import csv
import io
import json

import pyarrow.parquet as pq
import pytest
import yaml

from .conftest import BASELINE

# the baseline's total: every Star Tracker, Sensor Electronics and Reference Block leaf derived
# from the hardware, the Computation row from the DPA's arithmetic, and the SSU A/D leaf
# (Table 3-1 adds 2.32 from the printed rows: table_3_1.yaml)
TOTAL_ARCSEC = 2.2100
KNOWN = yaml.safe_load(BASELINE.read_text())["known_differences"]


def test_default_runs_the_baseline_and_saves_it(pads):
    result = pads("budget")
    assert result.exit_code == 0, result.stderr
    out = result.stdout
    assert "PADS error summary" in out and "Total RSS" in out
    assert "2.21" in out and "3.57" in out  # Table 3-1 adds 2.32 from the printed rows
    assert "Requirement 3.60 arcsec (0.001 deg): met" in out
    assert "saved run" in result.stderr
    [run] = pads.runs()
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["kind"] == "budget" and manifest["status"] == "complete"
    assert manifest["study"] == "pads_baseline" and manifest["schema"] == "pads-budget/1"
    assert len(manifest["study_sha256"]) == 64
    resolved = json.loads((run / "study.json").read_text())
    assert resolved["parameters"]["update_interval"] == "5 min"
    tree = pq.read_table(run / "tree.parquet").to_pylist()
    assert {r["node_id"] for r in tree} >= {"total", "sta", "sea", "gra", "rba", "computation"}
    total = next(r for r in tree if r["node_id"] == "total")
    row = next(r for r in tree if r["node_id"] == "computation")
    assert row["sigma_arcsec"] == pytest.approx(0.0478, abs=5e-4)
    assert total["sigma_arcsec"] == pytest.approx(TOTAL_ARCSEC, abs=5e-4)
    names = {f["name"] for f in manifest["files"]}
    assert names == {"tree.parquet", "result.json", "study.json"}


def test_json_contract(pads):
    doc = pads.json("budget")
    assert {"title", "unit", "requirement_arcsec", "total", "elements"} <= set(doc)
    assert doc["unit"] == "arcsec"
    assert doc["requirement_arcsec"] == pytest.approx(3.6)
    assert doc["total"]["sigma_arcsec"] == pytest.approx(TOTAL_ARCSEC, abs=5e-4)
    assert doc["total"]["allocations_rss_arcsec"] == pytest.approx(3.5721, abs=5e-4)
    assert doc["total"]["allocation_arcsec"] == doc["requirement_arcsec"]  # margins use it
    assert [e["id"] for e in doc["elements"]] == ["sta", "sea", "gra", "rba", "computation"]
    sta = doc["elements"][0]
    assert {"id", "name", "sigma_arcsec", "allocation_arcsec", "children"} <= set(sta)
    assert sta["sigma_arcsec"] == pytest.approx(1.767, abs=0.005)  # Table 3-2 prints 1.73
    assert sta["children"][1]["id"] == "ssu_nea"
    assert doc["run_id"] == pads.runs()[0].name
    assert {d["id"] for d in doc["report_check"]["diffs"]} == set(KNOWN)


def test_as_reported(pads):
    doc = pads.json("budget", "--as-reported")
    assert doc["mode"] == "as-reported"
    assert round(doc["total"]["sigma_arcsec"], 2) == 2.33
    gra = next(e for e in doc["elements"] if e["id"] == "gra")
    assert gra["sigma_arcsec"] == pytest.approx(1.25)
    assert gra["computed_sigma_arcsec"] == pytest.approx(1.241, abs=5e-4)


def test_set_moves_the_gyro_rows_and_is_recorded(pads):
    doc = pads.json("budget", "--set", "update_interval=10 min")
    gra = next(e for e in doc["elements"] if e["id"] == "gra")
    assert gra["sigma_arcsec"] == pytest.approx(2.476, abs=1e-3)
    assert gra["over_allocation"] is True
    assert doc["total"]["sigma_arcsec"] == pytest.approx(3.0785, abs=1e-3)
    assert doc["report_check"] == {"enabled": False, "diffs": [], "unknown": 0, "stale_known": []}
    manifest = json.loads((pads.runs()[0] / "manifest.json").read_text())
    assert manifest["overrides"] == ["update_interval=10 min"]
    resolved = json.loads((pads.runs()[0] / "study.json").read_text())
    assert resolved["parameters"]["update_interval"] == "10 min"


def test_set_by_node_id_path(pads):
    doc = pads.json("budget", "--set", "gra_bias.rate=0.004 deg/hr")
    gra = next(e for e in doc["elements"] if e["id"] == "gra")
    assert gra["children"][0]["sigma_arcsec"] == pytest.approx(1.2)


def test_sweep_output_and_plot(pads):
    doc = pads.json("budget", "--sweep", "update_interval=1 min:20 min:20")
    sweep = doc["sweep"]
    assert sweep["values"][0] == 1 and sweep["values"][-1] == 20 and len(sweep["values"]) == 20
    assert {c["id"]: round(c["at"], 2) for c in sweep["crossings"]} == {"gra": 8.07, "total": 12.53}
    run = pads.runs()[0]
    assert (run / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pq.read_table(run / "sweep.parquet").num_rows == 20 * 6
    text = pads("budget", "--no-save", "--sweep", "update_interval=1 min:20 min:20").stdout
    assert "Gyro Reference rises above its allocation (2.00) at update_interval = 8.074 min" in text


def test_markdown_and_csv(pads):
    md = pads("budget", "--format", "markdown", "--no-save").stdout
    assert md.startswith("## PADS error summary")
    assert "| Star Tracker | 2.40 | 1.77 |" in md
    rows = list(csv.DictReader(io.StringIO(pads("budget", "--format", "csv", "--no-save").stdout)))
    by_id = {r["id"]: r for r in rows}
    assert float(by_id["total"]["sigma_arcsec"]) == pytest.approx(TOTAL_ARCSEC, abs=5e-4)
    assert by_id["gra_bias"]["parent"] == "gra"
    assert pads.runs() == []


def test_as_reported_takes_no_what_if(pads):
    result = pads("budget", "--as-reported", "--set", "update_interval=10 min", "--no-save")
    assert result.exit_code == 2 and "--as-reported" in result.stderr
    assert (
        pads(
            "budget", "--as-reported", "--sweep", "update_interval=1 min:9 min:3", "--no-save"
        ).exit_code
        == 2
    )


def test_check_and_strict_exit_codes(pads):
    assert pads("budget", "--check", "--no-save").exit_code == 0  # its 4 DIFFs are known
    assert pads("budget", "--strict", "--no-save").exit_code == 0
    assert pads("budget", "--strict", "--no-save", "--set", "update_interval=10 min").exit_code == 1
    assert pads("budget", "--strict", "--no-save", "--set", "update_interval=13 min").exit_code == 1


def test_top_contributors(pads):
    doc = pads.json("budget", "--top", "2", "--no-save")
    assert [c["id"] for c in doc["top_contributors"]] == ["ssu_nea", "gra_random_drift"]
    assert doc["top_contributors"][0]["total_without_arcsec"] == pytest.approx(1.83, abs=0.005)


def test_explicit_baseline_path_equals_default(pads):
    a = pads.json("budget", "--no-save")
    b = pads.json("budget", str(BASELINE), "--no-save")
    assert a["total"] == b["total"]


def test_help_has_examples(pads):
    for args in (
        ["--help"],
        ["budget", "--help"],
        ["runs", "--help"],
        ["runs", "list", "--help"],
        ["runs", "show", "--help"],
    ):
        result = pads(*args, db=False)
        assert result.exit_code == 0
        assert "Examples:" in result.stdout, args


def test_sweep_over_a_dotted_key_path(pads):
    doc = pads.json("budget", "--no-save", "--sweep", "gra_bias.rate=0.001 deg/hr:0.009 deg/hr:5")
    assert doc["sweep"]["values"] == pytest.approx([0.001, 0.003, 0.005, 0.007, 0.009])
    gra = doc["sweep"]["sigma_arcsec"]["gra"]
    assert gra == sorted(gra)
    assert [c["id"] for c in doc["sweep"]["crossings"]] == ["gra"]


def test_every_command_has_help_with_examples(pads):
    from pads_cli.main import commands

    names = [[n] for n in commands()] + [["runs", s] for s in ("list", "show", "rm", "gc")]
    for args in names:
        result = pads(*args, "--help", db=False)
        assert result.exit_code == 0, args
        assert "Examples:" in result.stdout, args


# --------------------------------------------------------------------------- known differences


def slip(tmp_path, body: str) -> str:
    """The baseline with ``body`` added (a study file with ``base:``)."""
    path = tmp_path / "slip.yaml"
    path.write_text(f"schema: pads-budget/1\nbase: {BASELINE}\n{body}")
    return str(path)


def test_check_passes_the_known_differences_and_shows_them(pads):
    """The baseline's DIFFs (three report slips, the rows derived from the hardware, the
    derived Computation row and the SEA with the SSU A/D) are marked known: shown as known
    with the study's reasons, and --check exits 0."""
    result = pads("budget", "--check", "--no-save")
    assert result.exit_code == 0, result.stdout
    out = result.stdout
    n = len(KNOWN)  # every marked node differs (Thermal Shifts derives 0.203: no mark)
    assert f"Report check: {n} node(s) differ from the printed values, all known" in out
    assert out.count(" known sigma ") + out.count(" known var ") == n
    assert "DIFF" not in out
    assert "  Gyro Reference: Table 3-1 rounds the GRA up to 1.25 (1.56)" in out
    assert "  Electronic Bias: Sec. 4.1.1's null-shift analysis gives 0.072" in out
    doc = pads.json("budget", "--no-save")
    check = doc["report_check"]
    assert check["unknown"] == 0 and check["stale_known"] == []
    assert all(d["known"] for d in check["diffs"])
    gra = next(e for e in doc["elements"] if e["id"] == "gra")
    assert gra["known_difference"].startswith("Table 3-1 rounds the GRA up")


@pytest.mark.parametrize(
    "study",
    ["pads_baseline", "pads_as_reported", "pads_photon_nea", "table_3_1", "update_interval_sweep"],
)
def test_every_built_in_budget_passes_check(pads, study):
    result = pads("budget", f"builtin:budget/{study}", "--check", "--no-save")
    assert result.exit_code == 0, result.stdout + result.stderr
    assert "DIFF" not in result.stdout


def test_a_new_unmarked_difference_still_fails_check(pads, tmp_path):
    study = slip(
        tmp_path,
        "replace:\n  - {id: gra_pulse_weight, name: Gyro Pulse Weight, "
        "sigma: 0.1, reported: {sigma: 0.2}}\n",
    )
    result = pads("budget", study, "--check")
    assert result.exit_code == 3
    assert "DIFF sigma 0.2 vs computed 0.1" in result.stdout
    n = len(KNOWN)  # the baseline's known differences
    assert f"{n + 1} node(s) differ from the printed values, 1 of them not known" in result.stdout
    [run] = pads.runs()
    summary = json.loads((run / "manifest.json").read_text())["summary"]
    assert (summary["report_diffs"], summary["known_report_diffs"]) == (1, n)


def test_null_unmarks_an_inherited_known_difference(pads, tmp_path):
    study = slip(tmp_path, "known_differences: {gra_ia_alignment: null}\n")
    result = pads("budget", study, "--check", "--no-save")
    assert result.exit_code == 3
    assert "DIFF sigma 0.27 vs computed 0.2618" in result.stdout


def test_a_mark_with_nothing_to_explain_is_said(pads, tmp_path):
    study = slip(tmp_path, "known_differences: {gra_pulse_weight: it was always fine}\n")
    result = pads("budget", study, "--check", "--no-save")
    assert result.exit_code == 0
    assert (
        "In known_differences but not differing (the mark can go): Gyro Pulse Weight."
        in result.stdout
    )


@pytest.mark.parametrize(
    "body, fragment",
    [
        (
            "known_differences: {gra_ia_alignmnet: typo}\n",
            "known_differences: 'gra_ia_alignmnet' is not a node of the budget",
        ),
        ("known_differences: {gra: 5}\n", "known_differences.gra: "),
        ("known_differences: {gra: '  '}\n", "known_differences.gra: "),
        ("known_differences: [gra]\n", "known_differences: "),
    ],
)
def test_a_bad_known_differences_is_a_one_line_error(pads, tmp_path, body, fragment):
    result = pads("budget", slip(tmp_path, body), "--check")
    assert result.exit_code == 2
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("pads: error: ") and fragment in err, err
    assert pads.runs() == []


def test_known_differences_are_not_checked_while_overrides_apply(pads):
    result = pads("budget", "--check", "--no-save", "--set", "update_interval=10 min")
    assert result.exit_code == 0 and "Report check off" in result.stdout


# --------------------------------------------------------------------------- compare


def test_compare_warns_when_a_budget_and_a_covariance_differ_in_a_parameter(pads):
    """`pads compare BUDGET COVARIANCE` showed a 10-minute budget beside a 5-minute
    covariance as if they were one set-up: the overrides are shown, and a parameter the
    two studies share but set differently is a warning (and a key of the JSON)."""
    assert pads("budget", "--set", "update_interval=10 min").exit_code == 0
    assert pads("covariance").exit_code == 0
    runs = {p.name.split("-")[1]: p.name for p in pads.runs()}
    result = pads("compare", runs["budget"], runs["covariance"])
    assert result.exit_code == 0, result.stderr
    assert f"budget:     {runs['budget']}  (pads_baseline; update_interval=10 min" in result.stdout
    assert (
        "pads: warning: the runs differ in update_interval: 10 min (budget) against "
        "5 min (covariance), so this compares two set-ups" in result.stderr
    )
    doc = pads.json("compare", runs["covariance"], runs["budget"])
    assert doc["parameter_differences"] == [
        {"name": "update_interval", "values": ["10 min", "5 min"]}
    ]
    assert doc["overrides"] == [["update_interval=10 min"], []]
    assert pads("budget").exit_code == 0
    same = next(
        p.name for p in pads.runs() if "-budget-" in p.name and p.name != runs["budget"]
    )  # ids of one second sort by their random end
    quiet = pads("compare", same, runs["covariance"])
    assert quiet.exit_code == 0 and "warning" not in quiet.stderr


def test_parameters_are_compared_as_quantities():
    from pads_models.db.compare import parameter_differences

    studies = [
        {"parameters": {"update_interval": "10 min", "star": 3.5, "rate": "1 deg/s"}},
        {"parameters": {"update_interval": "600 s", "star": "3.5", "other": 1}},
        {"parameters": {"update_interval": "10 min", "star": 3.5}},
    ]
    assert parameter_differences(studies) == []
    studies[1]["parameters"]["star"] = 2.5
    assert parameter_differences(studies) == [{"name": "star", "values": [3.5, 2.5, 3.5]}]
    assert parameter_differences([{"parameters": None}, {}]) == []
