"""The study database: complete-or-nothing runs, kills, concurrency, listing."""

import json
import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from pads_models.db.store import list_runs

from .conftest import ROOT, run_process

KILL_IN_COMMIT = """
import os, signal, sys
from pads_models.db import store
def commit(self, status="complete"):
    (self.tmp / "manifest.json").write_text('{"run_id": "half')
    os.kill(os.getpid(), signal.SIGKILL)
store.RunWriter.commit = commit
sys.argv = ["pads", "budget", "--db", sys.argv[1]]
from pads_cli.main import main
main()
"""


def assert_intact(db):
    for entry in list_runs(db):
        assert entry.manifest is not None, entry.problem
        assert entry.status == "complete"
        for f in entry.manifest["files"]:
            path = entry.path / f["name"]
            assert path.stat().st_size == f["bytes"]
            if path.suffix == ".parquet":
                pq.read_table(path)


def test_kill_inside_commit_leaves_no_visible_entry(tmp_path):
    db = tmp_path / "db"
    proc = subprocess.run([sys.executable, "-c", KILL_IN_COMMIT, str(db)], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    assert list_runs(db) == []
    assert list((db / ".tmp").iterdir()), "the temporary folder stays behind, invisible"
    listed = run_process("runs", "list", "--db", str(db), "--format", "json")
    assert listed.returncode == 0 and json.loads(listed.stdout)["runs"] == []


def wait_for(condition, what: str, deadline_s: float = 600.0) -> None:
    """Poll until ``condition()`` holds: an event (a file, a process), never a fixed time;
    the deadline only turns a hang into a failure."""
    end = time.monotonic() + deadline_s
    while not condition():
        assert time.monotonic() < end, f"waited {deadline_s:g} s for {what}"
        time.sleep(0.005)


def writing_stage(db, proc, stages: tuple[str, ...]) -> int:
    """How far a run being written in ``db`` has got: the index of the last of ``stages``
    (file names in its temporary folder, or 'committed' once it is in runs/) reached, and
    len(stages) once the process has exited."""
    if proc.poll() is not None:
        return len(stages)
    if (db / "runs").is_dir() and any((db / "runs").iterdir()):
        return stages.index("committed")
    try:
        written = {f.name for d in (db / ".tmp").iterdir() for f in d.iterdir()}
    except (FileNotFoundError, NotADirectoryError):  # not made yet, or just renamed
        written = set()
    return max((i for i, name in enumerate(stages) if name in written), default=-1)


BUDGET_STAGES = ("tree.parquet", "sweep.png", "committed")


@pytest.mark.parametrize("stage", [None, *BUDGET_STAGES])
def test_sigkill_at_any_point(tmp_path, stage):
    """Killed before it has written anything, once a table is written, once its figure is,
    and once the run is committed."""
    db = tmp_path / "db"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pads_cli",
            "budget",
            "--db",
            str(db),
            "--sweep",
            "update_interval=1 min:30 min:60",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    if stage is not None:
        wait_for(
            lambda: writing_stage(db, proc, BUDGET_STAGES) >= BUDGET_STAGES.index(stage), stage
        )
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert_intact(db)
    assert len(list_runs(db)) <= 1


def test_four_concurrent_runs_land_intact(tmp_path):
    db = tmp_path / "db"
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "pads_cli",
                "budget",
                "--db",
                str(db),
                "--set",
                f"update_interval={i + 2} min",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        for i in range(4)
    ]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    entries = list_runs(db)
    assert len(entries) == 4
    assert len({e.run_id for e in entries}) == 4
    assert sorted(e.manifest["overrides"][0] for e in entries) == [
        f"update_interval={i + 2} min" for i in range(4)
    ]
    assert_intact(db)


def test_runs_list_and_show(pads):
    pads("budget")
    pads("budget", "--set", "update_interval=2 min")
    listing = pads.json("runs", "list")
    assert [r["kind"] for r in listing["runs"]] == ["budget", "budget"]
    newest = listing["runs"][0]
    assert {"run_id", "study", "kind", "status", "started"} <= set(newest)
    assert newest["overrides"] == ["update_interval=2 min"]
    assert listing["runs"][0]["started"] >= listing["runs"][1]["started"]
    shown = pads.json("runs", "show", newest["run_id"][:-3])  # a unique prefix
    assert shown["manifest"]["run_id"] == newest["run_id"]
    text = pads("runs", "show", newest["run_id"]).stdout
    assert "study_sha256" in text and "tree.parquet" in text
    assert "budget" in pads("runs", "list").stdout


def test_damaged_manifest_is_listed_not_fatal(pads):
    pads("budget")
    [run] = pads.runs()
    (run / "manifest.json").write_text("{ truncated")
    listing = pads.json("runs", "list")
    assert listing["runs"][0]["status"] == "damaged"
    assert "unreadable manifest" in listing["runs"][0]["problem"]


def test_unknown_run_is_a_user_error(pads):
    result = pads("runs", "show", "nope")
    assert result.exit_code == 2 and "no run 'nope'" in result.stderr


def test_same_study_same_sha(pads):
    a = pads.json("budget")
    b = pads.json("budget")
    ma, mb = (
        json.loads((pads.db / "runs" / d["run_id"] / "manifest.json").read_text()) for d in (a, b)
    )
    assert ma["study_sha256"] == mb["study_sha256"]
    c = pads.json("budget", "--set", "update_interval=6 min")
    mc = json.loads((pads.db / "runs" / c["run_id"] / "manifest.json").read_text())
    assert mc["study_sha256"] != ma["study_sha256"]


def test_pads_db_environment_variable(tmp_path, monkeypatch):
    monkeypatch.setenv("PADS_DB", str(tmp_path / "envdb"))
    proc = run_process("budget")
    assert proc.returncode == 0
    assert len(list((tmp_path / "envdb" / "runs").iterdir())) == 1


@pytest.mark.parametrize(
    "values",
    [
        [1.5, None, 3.0],
        [1, 2, 3],
        [True, False, None],
        ["a", None, "ccc", ""],
        [None, None],
        [],
        [0.1] * 17,
    ],
)
def test_arrow_columns_match_pyarrow(values):
    import pyarrow as pa

    from pads_models.db.store import arrow_column

    got = arrow_column(values)
    assert got.to_pylist() == values
    if any(v is not None for v in values):
        assert got.cast(pa.array(values).type).equals(pa.array(values))


def test_arrow_columns_from_numpy():
    import numpy as np

    from pads_models.db.store import arrow_column

    for arr in (np.arange(5.0), np.arange(5, dtype=np.int32), np.array([True, False, True])):
        assert arrow_column(arr).to_pylist() == arr.tolist()
    with pytest.raises(TypeError):
        arrow_column(np.zeros((2, 2)))
    with pytest.raises(TypeError):
        arrow_column([1, "a"])


def test_list_filters(pads):
    pads("budget")
    pads("budget", str(ROOT / "studies" / "budget" / "pads_photon_nea.yaml"))
    pads("availability", "--catalog", "table-3-5", "--duration", "1 hr")
    assert {r["kind"] for r in pads.json("runs", "list", "--kind", "budget")["runs"]} == {"budget"}
    assert len(pads.json("runs", "list", "--study", "pads_photon_nea")["runs"]) == 1
    assert len(pads.json("runs", "list", "--since", "2000-01-01")["runs"]) == 3
    assert pads.json("runs", "list", "--until", "2000-01-01")["runs"] == []
    assert len(pads.json("runs", "list", "--status", "complete")["runs"]) == 3
    result = pads("runs", "list", "--since", "yesterday")
    assert result.exit_code == 2 and "expected a date" in result.stderr


def test_rm_and_gc(pads):
    pads("budget")
    pads("budget")
    first, second = (r["run_id"] for r in pads.json("runs", "list")["runs"])
    result = pads("runs", "rm", first, "--yes")
    assert result.exit_code == 0
    assert [r["run_id"] for r in pads.json("runs", "list")["runs"]] == [second]
    assert pads("runs", "rm", "nope", "--yes").exit_code == 2
    gone = subprocess.Popen(["true"])
    gone.wait()  # a writer that died: its pid is free
    leftover = pads.db / ".tmp" / f"20260101T000000-budget-0000dead.{gone.pid}"
    leftover.mkdir(parents=True)
    alive = pads.db / ".tmp" / f"20260101T000000-budget-0000beef.{os.getpid()}"
    alive.mkdir()
    assert pads("runs", "gc").exit_code == 0
    assert leftover.exists()  # too recent: could still be writing
    assert pads("runs", "gc", "--older-than", "0").exit_code == 0
    assert not leftover.exists()
    assert alive.exists()  # its writer is alive: never removed


def test_truncated_and_corrupted_files_are_listed_as_damaged(pads):
    pads("budget")
    pads("budget")
    pads("budget")
    a, b, c = (pads.db / "runs" / r["run_id"] for r in pads.json("runs", "list")["runs"])
    tree = a / "tree.parquet"
    tree.write_bytes(tree.read_bytes()[:-20])  # truncated
    data = bytearray((b / "tree.parquet").read_bytes())
    data[-3] ^= 0xFF  # footer magic broken
    (b / "tree.parquet").write_bytes(bytes(data))
    data = bytearray((c / "tree.parquet").read_bytes())
    data[len(data) // 2] ^= 0xFF  # same size, inner byte
    (c / "tree.parquet").write_bytes(bytes(data))
    listing = {r["run_id"]: r for r in pads.json("runs", "list")["runs"]}
    assert listing[a.name]["status"] == "damaged" and "bytes" in listing[a.name]["problem"]
    assert (
        listing[b.name]["status"] == "damaged"
        and "not a valid Parquet" in listing[b.name]["problem"]
    )
    assert listing[c.name]["status"] == "complete"  # only sha256 sees this one
    verified = {r["run_id"]: r for r in pads.json("runs", "list", "--verify")["runs"]}
    assert verified[c.name]["status"] == "damaged" and "sha256" in verified[c.name]["problem"]


def test_a_database_from_a_newer_pads_is_refused(pads):
    pads("budget")
    (pads.db / "pads-db.json").write_text('{"format": "pads-db/9"}')
    result = pads("runs", "list")
    assert result.exit_code == 2 and "newer pads (pads-db/9)" in result.stderr
    result = pads("budget")
    assert result.exit_code == 2 and "newer pads" in result.stderr


def test_a_run_from_a_newer_pads_is_unsupported_and_an_older_one_migrated(pads):
    pads("budget")
    pads("budget")
    new, old = pads.runs()
    m = json.loads((new / "manifest.json").read_text())
    (new / "manifest.json").write_text(json.dumps({**m, "format": "pads-run/7"}))
    m = json.loads((old / "manifest.json").read_text())
    resolved = json.loads((old / "study.json").read_text())
    legacy = {k: v for k, v in m.items() if k not in ("format", "db_format")}
    legacy["resolved_study"] = resolved  # format 0 kept it inline
    legacy["files"] = [f for f in legacy["files"] if f["name"] != "study.json"]
    (old / "study.json").unlink()
    (old / "manifest.json").write_text(json.dumps(legacy))
    rows = {r["run_id"]: r for r in pads.json("runs", "list")["runs"]}
    assert rows[new.name]["status"] == "unsupported"
    assert "newer pads (pads-run/7)" in rows[new.name]["problem"]
    assert rows[old.name]["status"] == "complete"
    from pads_models.db.store import read_manifest

    entry = read_manifest(old)
    assert entry.manifest["format"] == "pads-run/1"
    assert entry.study_document()["parameters"]["update_interval"] == "5 min"


SIMULATION_STAGES = ("timeseries.mcap", "updates.parquet", "figure_3_2.png", "committed")


@pytest.mark.parametrize("stage", [None, *SIMULATION_STAGES])
def test_sigkill_during_a_simulation_leaves_nothing_visible(tmp_path, stage):
    """Killed at any point (loading, writing the MCAP series, the Parquet tables, the
    figure, committed): no visible entry, or a complete one whose MCAP the mcap library
    reads."""
    from mcap.reader import make_reader

    db = tmp_path / "db"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pads_cli",
            "simulate",
            "--db",
            str(db),
            "--runs",
            "100",
            "--set",
            "run.timeseries_runs=20",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    if stage is not None:
        wait_for(
            lambda: writing_stage(db, proc, SIMULATION_STAGES) >= SIMULATION_STAGES.index(stage),
            stage,
        )
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert_intact(db)
    for entry in list_runs(db):
        with open(entry.path / "timeseries.mcap", "rb") as fh:
            assert make_reader(fh).get_summary().statistics.message_count > 0
    listed = run_process("runs", "list", "--db", str(db))
    assert listed.returncode == 0
