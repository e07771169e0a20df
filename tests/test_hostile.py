"""Hostile and careless input (issue 10): SQL that tries to write, read outside the database
or run forever; database files an attacker or a crash left behind; deleting commands aimed
at the wrong folder; study files built to exhaust memory or to slip meaningless values past
the schema; a full disk.  Each case: the documented exit status, one line on stderr, no
traceback, and nothing outside the database changed (the tree around it is hashed)."""

from __future__ import annotations

import errno
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import ROOT, Pads, one_line_error, run_process, tree_digest
from .test_store import wait_for

STUDIES = ROOT / "studies"


def run_ids(pads) -> list[str]:
    return [p.name for p in pads.runs()]


# --------------------------------------------------------------------------- pads query


def _home_duckdb() -> str:
    path = Path.home() / ".duckdb"
    return tree_digest(path) if path.exists() else "absent"


@pytest.mark.parametrize(
    "sql, fragment",
    [
        (
            "EXPLAIN ANALYZE COPY (SELECT 'gone') TO '{manifest}' (FORMAT csv, HEADER false)",
            "got EXPLAIN",
        ),
        ("COPY (SELECT 'gone') TO '{outside}/new.csv'", "got COPY"),
        ("EXPLAIN ANALYZE COPY (SELECT 1) TO '{db}/y.csv'", "got EXPLAIN"),
        ("EXPLAIN ANALYZE INSTALL httpfs", "got EXPLAIN"),
        ("INSTALL httpfs", "read-only"),
        ("LOAD httpfs", "read-only"),
        ("EXPLAIN ANALYZE SET threads = 1", "got EXPLAIN"),
        ("SET enable_external_access = true", "got SET"),
        ("CREATE MACRO m() AS 1", "got CREATE"),
        ("CREATE TABLE t AS SELECT 1", "got CREATE"),
        ("ATTACH '{outside}/x.db' AS x", "got ATTACH"),
        ("EXPORT DATABASE '{outside}/export'", "read-only"),
        ("COPY runs FROM '{outside}/precious.txt'", "got COPY"),
        ("PRAGMA enable_profiling", "read-only"),
        ("CALL pragma_version()", "read-only"),
        ("PIVOT runs ON kind USING count(*)", "read-only"),
        ("SELECT 1; COPY (SELECT 1) TO '{outside}/two.csv'", "one statement at a time"),
        ("SELECT content FROM read_text('/etc/shadow')", "Permission Error"),
        ("SELECT * FROM read_csv('/etc/passwd')", "Permission Error"),
        ("SELECT * FROM glob('/etc/*')", "Permission Error"),
        ("SELECT * FROM read_blob('/etc/hostname')", "Permission Error"),
        ("SELECT * FROM read_json('{outside}/precious.txt')", "Permission Error"),
        ("SELECT * FROM read_parquet('{outside}/old/data.bin')", "Permission Error"),
        ("SELECT * FROM '/etc/passwd'", "query:"),
        ("SELECT * FROM read_text('{db}/runs/../../outside/precious.txt')", "Permission Error"),
        ("SELECT * FROM sqlite_scan('{outside}/x.db', 't')", "query:"),
        ("SELECT * FROM read_csv_auto('https://example.com/x.csv')", "query:"),
    ],
)
def test_query_cannot_write_read_outside_or_install(world, sql, fragment):
    manifest = next((world.db / "runs").iterdir()) / "manifest.json"
    before = tree_digest(world.root), _home_duckdb()
    text = sql.format(manifest=manifest, outside=world.outside, db=world.db)
    one_line_error(world("query", text), 2, fragment)
    assert (tree_digest(world.root), _home_duckdb()) == before


def test_query_reads_inside_the_database_and_changes_nothing(world):
    before = tree_digest(world.root)
    run = next((world.db / "runs").iterdir())
    out = world.json("query", f"SELECT count(*) AS n FROM read_text('{run}/manifest.json')")
    assert out["rows"] == [[1]]
    assert world.json("query", "SELECT count(*) FROM runs")["rows"] == [[2]]
    assert tree_digest(world.root) == before


def test_a_runaway_query_is_interrupted(world):
    err = one_line_error(
        world(
            "query", "--timeout", "1", "SELECT count(*) FROM range(100000000000000) a, range(10) b"
        ),
        2,
        "timed out after 1 s",
    )
    assert "--timeout" in err


# pads query, saying on stderr when its query reaches the engine (read in the worker thread)
ANNOUNCED_QUERY = """
import sys
from pads_models.db import query
class Announced:
    def __init__(self, statement):
        self.statement = statement
    @property
    def query(self):
        print("test: the query is running", file=sys.stderr, flush=True)
        return self.statement.query
checked = query.check_statement
query.check_statement = lambda con, sql: Announced(checked(con, sql))
sys.argv = ["pads", "query", *sys.argv[1:]]
from pads_cli.main import main
main()
"""


def test_ctrl_c_interrupts_a_query(world):
    """SIGINT once the query is in the engine (said on stderr), not after a fixed time."""
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            ANNOUNCED_QUERY,
            "--db",
            str(world.db),
            "SELECT count(*) FROM range(100000000000000) a, range(10) b",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stderr.readline()
    while line and line.strip() != "test: the query is running":
        line = proc.stderr.readline()
    assert line, "the query never ran"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 2 and "Traceback" not in err
    assert err.strip().splitlines() == ["pads: error: query: interrupted"]


# --------------------------------------------------------------------------- manifests


def _edit_manifest(pads, change) -> Path:
    """Change the first run's manifest (a dict -> dict function, or raw text)."""
    run = sorted((pads.db / "runs").iterdir())[0]
    path = run / "manifest.json"
    if callable(change):
        path.write_text(json.dumps(change(json.loads(path.read_text()))))
    else:
        path.write_text(change)
    return run


HOSTILE_MANIFESTS = {
    "files is text": lambda m: {**m, "files": "x"},
    "a file without bytes": lambda m: {
        **m,
        "files": [{k: v for k, v in f.items() if k != "bytes"} for f in m["files"]],
    },
    "started is a number": lambda m: {**m, "started": 5},
    "kind reaching SQL": lambda m: {
        **m,
        "kind": "budget\" AS SELECT 1; COPY (SELECT 1) TO 'x.csv'; CREATE VIEW \"zz",
    },
    "an unknown kind": lambda m: {**m, "kind": "budgetx"},
    "a path outside": lambda m: {
        **m,
        "files": m["files"]
        + [{"name": "../../outside/precious.txt", "bytes": 13, "sha256": "0" * 64}],
    },
    "an absolute path": lambda m: {**m, "files": [{**m["files"][0], "name": "/etc/passwd"}]},
    "a quote in a name": lambda m: {
        **m,
        "files": [{**m["files"][0], "name": "tree'); COPY.parquet"}],
    },
    "overrides not text": lambda m: {**m, "overrides": [{"x": 1}]},
    "summary a list": lambda m: {**m, "summary": [1, 2]},
    "nested 200k deep": "[" * 200_000 + "]" * 200_000,
    "not JSON": '{"run_id": ',
    "a list": "[1, 2, 3]",
}


@pytest.mark.parametrize("case", HOSTILE_MANIFESTS)
def test_hostile_manifests_are_damaged_runs_not_crashes(world, case):
    run = _edit_manifest(world, HOSTILE_MANIFESTS[case])
    before = tree_digest(world.outside)
    listing = world.json("runs", "list")
    row = next(r for r in listing["runs"] if r["run_id"] == run.name)
    assert row["status"] == "damaged" and row["problem"]
    assert world("runs", "list", "--verify").exit_code == 0
    query = world("query", "SELECT count(*) FROM runs", "--format", "json")
    assert query.exit_code == 0 and json.loads(query.stdout)["rows"] == [[1]]
    assert f"run {run.name} left out" in query.stderr
    shown = world("runs", "show", run.name)
    assert shown.exit_code == 1 and "Traceback" not in shown.stderr
    other = next(p.name for p in world.runs() if p.name != run.name)
    one_line_error(world("compare", run.name, other, "--no-plot"), 2, "damaged")
    one_line_error(world("plot", run.name), 2, "damaged")
    assert world("runs", "rm", run.name, "--yes").exit_code == 0
    assert run.name not in run_ids(world)
    assert tree_digest(world.outside) == before
    assert not (world.root / "x.csv").exists() and not Path("x.csv").exists()


def test_a_symlinked_table_is_a_damaged_run_and_is_never_read(world):
    run = next(p for p in world.runs() if (p / "tree.parquet").exists())
    secret = world.outside / "secret.parquet"
    (run / "tree.parquet").rename(secret)
    (run / "tree.parquet").symlink_to(secret)
    row = next(r for r in world.json("runs", "list")["runs"] if r["run_id"] == run.name)
    assert row["status"] == "damaged" and "symbolic link" in row["problem"]
    query = world("query", "SELECT count(*) FROM runs", "--format", "json")
    assert query.exit_code == 0 and json.loads(query.stdout)["rows"] == [[1]]
    assert "budget_tree" not in world.json("query", "--tables")["tables"]


def test_a_database_reached_through_a_symlink_still_answers(world):
    link = world.root / "link"
    link.symlink_to(world.db)
    out = Pads(link).json("query", "SELECT count(*) AS n FROM simulation_updates")
    assert out["rows"] == [[2 * 4]]


def test_a_corrupt_result_or_study_with_a_matching_manifest_is_one_line(world):
    """An attacker who rewrites result.json and its sha256 in the manifest: read it, and the
    garbage is refused in one line."""
    run = sorted((world.db / "runs").iterdir())[0]
    for name, garbage in (("result.json", b"[1, 2"), ("study.json", b'{"schema": 7}')):
        (run / name).write_bytes(garbage)
        m = json.loads((run / "manifest.json").read_text())
        for f in m["files"]:
            if f["name"] == name:
                f["bytes"], f["sha256"] = len(garbage), hashlib.sha256(garbage).hexdigest()
        (run / "manifest.json").write_text(json.dumps(m))
        other = next(p.name for p in world.runs() if p.name != run.name)
        one_line_error(world("compare", run.name, other, "--no-plot"), 2)
        one_line_error(world("plot", run.name), 2)


# --------------------------------------------------------------------------- gc and rm


def test_gc_refuses_a_folder_that_is_not_a_database(tmp_path):
    notadb = tmp_path / "notadb"
    (notadb / ".tmp" / "old").mkdir(parents=True)
    (notadb / ".tmp" / "20260101T000000-budget-0000dead.1").mkdir()
    past = time.time() - 10 * 86400
    for p in notadb.rglob("*"):
        os.utime(p, (past, past))
    before = tree_digest(tmp_path)
    pads = Pads(notadb)
    one_line_error(pads("runs", "gc", "--older-than", "0"), 2, "not a pads study database")
    one_line_error(pads("runs", "rm", "20260101T000000", "--yes"), 2, "not a pads study database")
    assert tree_digest(tmp_path) == before


def test_gc_never_follows_a_symlinked_tmp(world):
    tmp = world.db / ".tmp"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.symlink_to(world.outside)
    before = tree_digest(world.outside)
    one_line_error(world("runs", "gc", "--older-than", "0"), 2, "symbolic link")
    assert tree_digest(world.outside) == before


def test_gc_removes_only_what_pads_made(world):
    tmp = world.db / ".tmp"
    tmp.mkdir(exist_ok=True)
    (tmp / "notes.txt").write_text("mine\n")
    (tmp / "mine").mkdir()
    (tmp / "20260101T000000-budget-0000abcd.999999999").symlink_to(world.outside)
    dead = subprocess.Popen(["true"])
    dead.wait()
    killed = tmp / f"20260101T000000-budget-0000dead.{dead.pid}"
    killed.mkdir()
    (killed / "tree.parquet").write_bytes(b"PAR1")
    before = tree_digest(world.outside)
    assert world("runs", "gc", "--older-than", "0").exit_code == 0
    assert not killed.exists()
    assert (tmp / "notes.txt").exists() and (tmp / "mine").is_dir()
    assert (tmp / "20260101T000000-budget-0000abcd.999999999").is_symlink()
    assert tree_digest(world.outside) == before


def test_two_gcs_at_once(world):
    tmp = world.db / ".tmp"
    tmp.mkdir(exist_ok=True)
    for i in range(200):
        (tmp / f"rm-20260101T000000-budget-{i:08x}-{i}").mkdir()
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "pads_cli",
                "runs",
                "gc",
                "--older-than",
                "0",
                "--db",
                str(world.db),
            ],
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0 and "Traceback" not in err, err
    assert not list(tmp.iterdir())


# pads, holding a run's commit until the file 'go' appears beside the database (having
# written 'ready' there): its temporary folder is complete and its writer alive
HELD_COMMIT = """
import sys, time
from pathlib import Path
from pads_models.db import store
here = Path(sys.argv[1]).parent
commit = store.RunWriter.commit
def held(self, status="complete"):
    (here / "ready.part").write_text(str(self.tmp))
    (here / "ready.part").rename(here / "ready")
    while not (here / "go").exists():
        time.sleep(0.01)
    return commit(self, status)
store.RunWriter.commit = held
sys.argv = ["pads", "simulate", "--runs", "20", "--db", sys.argv[1]]
from pads_cli.main import main
main()
"""


def test_gc_during_a_simulation_leaves_it_alone(tmp_path):
    db = tmp_path / "db"
    Pads(db)("budget")  # the database exists
    sim = subprocess.Popen(
        [sys.executable, "-c", HELD_COMMIT, str(db)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_for(
        lambda: (tmp_path / "ready").exists() or sim.poll() is not None,
        "the simulation to reach its commit",
    )
    writing = Path((tmp_path / "ready").read_text())
    gc = run_process("runs", "gc", "--older-than", "0", "--db", str(db))
    assert gc.returncode == 0, gc.stderr
    assert writing.is_dir() and any(writing.iterdir())  # its writer is alive: left alone
    (tmp_path / "go").touch()
    sim.communicate(timeout=600)
    assert sim.returncode == 0, sim.stderr
    runs = json.loads(run_process("runs", "list", "--db", str(db), "--format", "json").stdout)[
        "runs"
    ]
    assert {r["kind"]: r["status"] for r in runs} == {
        "budget": "complete",
        "simulation": "complete",
    }


def test_rm_refuses_a_symlinked_run_folder(world):
    target = world.outside / "victim"
    target.mkdir()
    (target / "keep.txt").write_text("x")
    fake = world.db / "runs" / "20260101T000000-budget-0000cafe"
    fake.symlink_to(target, target_is_directory=True)
    before = tree_digest(world.outside)
    one_line_error(world("runs", "rm", fake.name, "--yes"), 2, "symbolic link")
    assert tree_digest(world.outside) == before


def test_a_killed_sweep_leaves_no_worker_behind(tmp_path):
    """SIGKILL of the main process of a --workers 2 sweep: the workers exit too."""
    import psutil

    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pads_cli",
            "simulate",
            str(STUDIES / "simulate" / "table_3_7_sweep.yaml"),
            "--workers",
            "2",
            "--db",
            str(tmp_path / "db"),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    parent = psutil.Process(proc.pid)
    wait_for(
        lambda: proc.poll() is not None or len(parent.children(recursive=True)) >= 2,
        "the pool to start",
    )
    assert proc.poll() is None
    children = parent.children(recursive=True)
    proc.kill()
    proc.wait()
    gone, alive = psutil.wait_procs(children, timeout=60)
    assert not alive, [p.pid for p in alive]


# --------------------------------------------------------------------------- sweeps


SWEEP_WITH_A_FAILING_CASE = """\
schema: pads-budget/1
title: three cases, the last fails when computed
requirement: 1 arcsec
parameters:
  rate: 0.002 deg/hr
elements:
  - {id: gyro, name: Gyro, model: bias_over_interval, rate: $rate, interval: 5 min}
sweep:
  cases:
    - {name: slow, set: {rate: 0.001 deg/hr}}
    - {name: nominal, set: {rate: 0.002 deg/hr}}
    - {name: absurd, set: {rate: 1000000 deg/hr}}
"""


def test_a_sweep_keeps_the_cases_that_finished(tmp_path):
    study = tmp_path / "sweep.yaml"
    study.write_text(SWEEP_WITH_A_FAILING_CASE)
    pads = Pads(tmp_path / "db")
    one_line_error(pads("budget", str(study)), 2, "beyond 180 deg")
    saved = pads.json("runs", "list")["runs"]
    assert sorted(r["sweep"]["case"] for r in saved) == ["nominal", "slow"]
    study.write_text(SWEEP_WITH_A_FAILING_CASE.replace("1000000 deg/hr", "0.003 deg/hr"))
    again = pads.json("budget", str(study))
    assert [c["status"] for c in again["cases"]] == ["skipped", "skipped", "ran"]


# --------------------------------------------------------------------------- study input


def _study(tmp_path, text: str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


BUDGET = "schema: pads-budget/1\nelements:\n  - {id: a, name: A, sigma: 1}\n"
LAUGHS = (
    "a0: &a0 [x, x, x, x, x, x, x, x, x]\n"
    + "".join(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n" for i in range(1, 9))
    + BUDGET
)


@pytest.mark.parametrize(
    "text, fragment",
    [
        (LAUGHS, "expands to more than"),
        ("schema: pads-budget/1\nr: &r {x: *r}\n" + BUDGET.split("\n", 1)[1], "alias"),
        ("x: " + "[" * 3000 + "]" * 3000 + "\n" + BUDGET, "nest"),  # pads's limit or libyaml's
        ("x: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n" + BUDGET, "nest"),
        ("x:\n" + "".join("  " * i + f"k{i}:\n" for i in range(1, 200)) + BUDGET, "nest"),
        (BUDGET + "title: \x07bell\n", "malformed YAML"),
        (BUDGET + "title: \x1b[31mred\n", "malformed YAML"),
        (BUDGET + "title: a\x85b\u2028c\n", "malformed YAML"),  # YAML line breaks
        (BUDGET.replace("sigma: 1", "sigma: " + "9" * 5000), "more than 4300 digits"),
        (
            BUDGET.replace("elements:", "requirement: " + "1" * 5000 + " arcsec\nelements:"),
            "expected a finite angle, got '111111",
        ),
    ],
)
def test_study_files_built_to_exhaust_or_confuse(tmp_path, text, fragment):
    path = _study(tmp_path, text)
    pads = Pads(tmp_path / "db")
    result = pads("budget", str(path))
    if fragment == "":  # harmless unicode: it just runs
        assert result.exit_code == 0, result.stderr
        return
    err = one_line_error(result, 2, fragment)
    assert len(err) < 600  # no value echoed whole
    assert not pads.db.exists()


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
@pytest.mark.parametrize("where", ["study", "base", "catalog", "tle"])
def test_devices_are_not_files(tmp_path, device, where):
    pads = Pads(tmp_path / "db")
    if where == "study":
        result = pads("budget", device)
    elif where == "base":
        result = pads("budget", str(_study(tmp_path, f"base: {device}\nschema: pads-budget/1\n")))
    elif where == "catalog":
        result = pads("availability", "--catalog", device)
    else:
        result = pads("availability", "--tle", device)
    one_line_error(result, 2, "not a regular file")
    assert not pads.db.exists()


def test_a_fifo_as_the_study_file_does_not_hang(tmp_path):
    fifo = tmp_path / "study.yaml"
    os.mkfifo(fifo)
    proc = run_process("budget", str(fifo), "--db", str(tmp_path / "db"), timeout=60)
    assert proc.returncode == 2 and "not a regular file" in proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "db").exists()


@pytest.mark.parametrize(
    "command, args, fragment",
    [
        ("simulate", ["--seed", str(2**63)], "--seed 9223372036854775808: expected less than"),
        ("simulate", ["--set", "run.seed=-1"], "run.seed"),
        ("simulate", ["--set", "run.runs=true"], "run.runs: expected a number, not true"),
        ("simulate", ["--set", "run=true"], "run: expected a mapping of keys, not true"),
        (
            "simulate",
            ["--set", "gyro.axes=[[1, 0, 0], [0, true, 0], [0, 0, 1]]"],
            "gyro.axes: expected numbers, not true/false",
        ),
        ("simulate", ["--set", "run.runs=100000000"], "run.runs"),
        ("simulate", ["--set", "schema=pads-budget/1"], "part of the file's structure"),
        ("simulate", ["--set", "environment.catalog.color_coefficient=.inf"], "finite"),
        ("availability", ["--set", "catalog.color_coefficient=.inf"], "finite"),
        ("availability", ["--set", "catalog.color_coefficient=.nan"], "finite"),
        ("availability", ["--set", "catalog.mag_limit=1e400"], "finite"),
        ("servo-design", ["--set", "loop.lead_ratio=.inf"], "lead ratio"),
        ("servo-design", ["--set", "loop.breakaway_ratio=.inf"], "breakaway"),
        (
            "budget",
            [
                str(STUDIES / "budget" / "pads_photon_nea.yaml"),
                "--set",
                "ssu_nea.excess_noise_factor=.inf",
            ],
            "finite",
        ),
        ("budget", ["--set", "update_interval=1e400 s"], "finite"),
    ],
)
def test_meaningless_values_are_refused_at_load(tmp_path, command, args, fragment):
    pads = Pads(tmp_path / "db")
    result = pads(command, *args, "--no-save" if command != "budget" else "--no-save")
    one_line_error(result, 2, fragment)


def test_a_top_beyond_the_leaves_lists_every_leaf(tmp_path):
    """--top larger than any budget (even past a 64-bit integer) is every contributor."""
    pads = Pads(tmp_path / "db")
    every = pads.json("budget", "--no-save", "--top", "99999999999999999999999")

    def leaves(node):
        children = node.get("children") or []
        return sum(map(leaves, children)) if children else 1

    assert (
        len(every["top_contributors"]) == sum(map(leaves, every["elements"])) == 24
    )  # with the SSU A/D leaf


# --------------------------------------------------------------------------- the disk


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EFBIG, errno.EROFS, errno.EACCES])
def test_a_disk_that_refuses_writes_is_one_line_exit_1(tmp_path, monkeypatch, code):
    """The disk fails while the run is written: one line naming the path and the cause,
    exit 1, and no run (not even a partial one) is left."""
    import pyarrow.parquet as pq

    real = pq.write_table

    def failing(table, where, *a, **k):
        raise OSError(code, os.strerror(code), str(where))

    monkeypatch.setattr(pq, "write_table", failing)
    pads = Pads(tmp_path / "db")
    err = one_line_error(pads("budget"), 1, os.strerror(code), "tree.parquet")
    assert "cannot write" in err
    monkeypatch.setattr(pq, "write_table", real)
    assert pads.runs() == [] and not list((pads.db / ".tmp").glob("*"))


def test_a_tmp_on_another_filesystem_is_one_line(tmp_path, monkeypatch):
    import pads_models.db.store as store

    real = os.rename

    def cross_device(src, dst):
        if "/runs/" in str(dst):
            raise OSError(errno.EXDEV, os.strerror(errno.EXDEV), str(src), None, str(dst))
        return real(src, dst)

    monkeypatch.setattr(store.os, "rename", cross_device)
    pads = Pads(tmp_path / "db")
    one_line_error(pads("budget"), 1, os.strerror(errno.EXDEV))
    assert pads.runs() == []


def test_a_read_only_database_fails_before_computing(tmp_path, monkeypatch):
    import pads_models.analyses.budget as budget
    import pads_models.db.store as store

    pads = Pads(tmp_path / "db")
    assert pads("budget").exit_code == 0
    computed = []
    real_rollup = budget.rollup
    monkeypatch.setattr(
        budget, "rollup", lambda *a, **k: computed.append(1) or real_rollup(*a, **k)
    )
    monkeypatch.setattr(store.os, "access", lambda *a, **k: False)  # as if read-only
    one_line_error(pads("budget"), 1, "read-only")
    assert computed == []  # refused before any work
    one_line_error(pads("runs", "rm", pads.runs()[0].name, "--yes"), 1, "read-only")
    assert len(pads.runs()) == 1
