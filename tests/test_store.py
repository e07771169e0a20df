"""The study database: complete-or-nothing runs, kills, concurrency, listing."""

import json
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from pads_cli.store import list_runs

from .conftest import run_process

KILL_IN_COMMIT = """
import os, signal, sys
from pads_cli import store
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


@pytest.mark.parametrize("delay_s", [0.05, 0.2, 0.35, 0.5, 0.7])
def test_sigkill_at_any_point(tmp_path, delay_s):
    db = tmp_path / "db"
    proc = subprocess.Popen([sys.executable, "-m", "pads_cli", "budget", "--db", str(db),
                             "--sweep", "update_interval=1 min:30 min:60"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(delay_s)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert_intact(db)
    assert len(list_runs(db)) <= 1


def test_four_concurrent_runs_land_intact(tmp_path):
    db = tmp_path / "db"
    procs = [subprocess.Popen([sys.executable, "-m", "pads_cli", "budget", "--db", str(db),
                               "--set", f"update_interval={i + 2} min"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
             for i in range(4)]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    entries = list_runs(db)
    assert len(entries) == 4
    assert len({e.run_id for e in entries}) == 4
    assert sorted(e.manifest["overrides"][0] for e in entries) == [
        f"update_interval={i + 2} min" for i in range(4)]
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
    shown = pads.json("runs", "show", newest["run_id"][:-3])       # a unique prefix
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
    ma, mb = (json.loads((pads.db / "runs" / d["run_id"] / "manifest.json").read_text())
              for d in (a, b))
    assert ma["study_sha256"] == mb["study_sha256"]
    c = pads.json("budget", "--set", "update_interval=6 min")
    mc = json.loads((pads.db / "runs" / c["run_id"] / "manifest.json").read_text())
    assert mc["study_sha256"] != ma["study_sha256"]


def test_pads_db_environment_variable(tmp_path, monkeypatch):
    monkeypatch.setenv("PADS_DB", str(tmp_path / "envdb"))
    proc = run_process("budget")
    assert proc.returncode == 0
    assert len(list((tmp_path / "envdb" / "runs").iterdir())) == 1


@pytest.mark.parametrize("values", [
    [1.5, None, 3.0], [1, 2, 3], [True, False, None], ["a", None, "ccc", ""], [None, None], [],
    [0.1] * 17,
])
def test_arrow_columns_match_pyarrow(values):
    import pyarrow as pa
    from pads_cli.store import arrow_column
    got = arrow_column(values)
    assert got.to_pylist() == values
    if any(v is not None for v in values):
        assert got.cast(pa.array(values).type).equals(pa.array(values))


def test_arrow_columns_from_numpy():
    import numpy as np
    from pads_cli.store import arrow_column
    for arr in (np.arange(5.0), np.arange(5, dtype=np.int32), np.array([True, False, True])):
        assert arrow_column(arr).to_pylist() == arr.tolist()
    with pytest.raises(TypeError):
        arrow_column(np.zeros((2, 2)))
    with pytest.raises(TypeError):
        arrow_column([1, "a"])
