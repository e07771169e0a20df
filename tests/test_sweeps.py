"""Sweeps: a study's ``sweep:`` section, one run per case under one sweep id."""

import json
import textwrap

import pytest

from .conftest import ROOT
from .test_study_errors import assert_user_error

BUDGET_SWEEP = ROOT / "studies" / "budget" / "update_interval_sweep.yaml"


def test_a_budget_grid_sweep_runs_each_case_and_skips_them_the_second_time(pads):
    doc = pads.json("budget", str(BUDGET_SWEEP))
    assert [c["case"] for c in doc["cases"]] == [
        "update_interval=30s",
        "update_interval=2min",
        "update_interval=5min",
        "update_interval=8min",
        "update_interval=10min",
        "update_interval=12min",
    ]
    assert doc["ran"] == 6 and doc["skipped"] == 0
    totals = [c["summary"]["total_sigma_arcsec"] for c in doc["cases"]]
    # Table 3-1's arithmetic gives 1.970, 2.027, 2.323, 2.789, 3.160, 3.561 with Computation at
    # 0.5 (table_3_1.yaml); the baseline derives the row (0.03 to 0.08 arcsec) and adds the
    # SSU A/D (0.127 arcsec)
    assert totals == pytest.approx([1.835, 1.897, 2.210, 2.697, 3.079, 3.489], abs=1e-3)
    runs = pads.json("runs", "list", "--sweep", doc["sweep_id"])["runs"]
    assert len(runs) == 6
    manifest = json.loads((pads.db / "runs" / runs[0]["run_id"] / "manifest.json").read_text())
    assert manifest["sweep"]["id"] == doc["sweep_id"] and manifest["sweep"]["of"] == 6
    again = pads.json("budget", str(BUDGET_SWEEP))
    assert again["sweep_id"] == doc["sweep_id"]
    assert again["ran"] == 0 and again["skipped"] == 6
    assert [c["run_id"] for c in again["cases"]] == [c["run_id"] for c in doc["cases"]]
    forced = pads.json("budget", str(BUDGET_SWEEP), "--rerun")
    assert forced["ran"] == 6
    assert len(pads.runs()) == 12


def test_options_are_part_of_what_a_skip_compares(pads):
    pads.json("budget", str(BUDGET_SWEEP))
    other = pads.json("budget", str(BUDGET_SWEEP), "--top", "3")
    assert other["ran"] == 6


def test_sweep_exit_codes_and_formats(pads):
    strict = pads("budget", str(BUDGET_SWEEP), "--strict", "--no-save")
    assert strict.exit_code == 1  # from 8 min the GRA exceeds 2 arcsec
    wide = BUDGET_SWEEP.parent / "update_interval_sweep.yaml"
    assert pads("budget", str(wide), "--format", "csv", "--no-save").exit_code == 2
    assert pads("budget", str(wide), "--as-reported", "--no-save").exit_code == 2


def test_the_table_3_7_sweep_has_every_case(pads):
    doc = pads.json(
        "simulate",
        str(ROOT / "studies" / "simulate" / "table_3_7_sweep.yaml"),
        "--runs",
        "2",
        "--duration",
        "15 min",
        "--no-save",
    )
    assert len(doc["cases"]) == 15 and doc["cases"][0]["case"] == "baseline"
    assert all(c["run_id"] is None for c in doc["cases"])
    assert pads.runs() == []


def test_sweep_table_output(pads):
    text = pads("budget", str(BUDGET_SWEEP), "--no-save").stdout
    assert "6 cases, 6 run, 0 skipped" in text and "update_interval=12min" in text


def write(tmp_path, body):
    path = tmp_path / "sweep.yaml"
    path.write_text(
        f"schema: pads-budget/1\nbase: {ROOT / 'studies/budget/pads_baseline.yaml'}\n"
        + textwrap.dedent(body)
    )
    return path


@pytest.mark.parametrize(
    "body, fragments",
    [
        ("sweep: {grid: {update_interval: [1 min]}, cases: [{name: a}]}", ["exactly one of"]),
        ("sweep: {grid: {}}", ["at least one key"]),
        (
            "sweep: {cases: [{name: a, set: {update_interval: 5 deg}}]}",
            ["case 'a'", "expected a time", "sweep.cases[0]"],
        ),
        (
            "sweep: {grid: {update_intervall: [1 min]}}",
            ["sweep.grid", "unknown key 'update_intervall'", "did you mean 'update_interval'"],
        ),
        ("sweep: {cases: [{name: a}, {name: a}]}", ["unique"]),
        ("sweep: {cases: [{name: a, sets: {}}]}", ["sweep.cases[0].sets", "unknown key"]),
        ("sweep: {grid: {update_interval: []}}", ["sweep.grid.update_interval"]),
    ],
)
def test_bad_sweeps(pads, tmp_path, body, fragments):
    assert_user_error(pads, pads("budget", str(write(tmp_path, body))), *fragments)


def test_sweep_cases_on_workers_and_dask_give_the_same_runs(pads):
    """Cases computed in worker processes (local pool, Dask) are written by this process;
    the tables are the same bits as in-process."""
    import pyarrow.parquet as pq

    local = pads.json("budget", str(BUDGET_SWEEP))
    pool = pads.json("budget", str(BUDGET_SWEEP), "--rerun", "--workers", "2")
    dask = pads.json(
        "budget", str(BUDGET_SWEEP), "--rerun", "--executor", "dask-local", "--workers", "2"
    )
    for a, b, c in zip(local["cases"], pool["cases"], dask["cases"], strict=True):
        tables = [pq.read_table(pads.db / "runs" / x["run_id"] / "tree.parquet") for x in (a, b, c)]
        assert tables[0].equals(tables[1]) and tables[0].equals(tables[2])
        manifests = [
            json.loads((pads.db / "runs" / x["run_id"] / "manifest.json").read_text())
            for x in (a, b, c)
        ]
        assert len({m["study_sha256"] for m in manifests}) == 1
        assert [m["execution"]["executor"] for m in manifests] == ["local", "local", "dask-local"]
