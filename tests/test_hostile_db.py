"""Hostile and careless use of the study database (issue 18): `pads query` limits that were
no limits (a NaN timeout, a billion rows, unbounded memory) and a run removed while a query
reads it; the same sweep started twice at once, or its writer killed; `pads runs gc` and a
pid that was reused; the developer script's stages.  Tests that start processes wait for
events (a file, a line on stderr), never for a fixed time."""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path
from types import SimpleNamespace

import pytest

from pads_models.errors import PadsError

from .conftest import ROOT, Pads, one_line_error, tree_digest
from .test_hostile import SWEEP_WITH_A_FAILING_CASE
from .test_store import wait_for

# --------------------------------------------------------------------------- pads query

NOT_SECONDS = "expected a finite number of seconds above 0"


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--timeout", "nan"], f"--timeout nan: {NOT_SECONDS}"),
        (["--timeout", "inf"], f"--timeout inf: {NOT_SECONDS}"),
        (["--timeout", "-inf"], f"--timeout -inf: {NOT_SECONDS}"),
        (["--timeout", "0"], f"--timeout 0: {NOT_SECONDS}"),
        (["--timeout", "-5"], f"--timeout -5: {NOT_SECONDS}"),
        (["--timeout", "soon"], f"--timeout soon: {NOT_SECONDS}"),
        (["--limit", "0"], "--limit 0: expected a whole number of rows from 1"),
        (["--limit", "-3"], "--limit -3: expected a whole number of rows from 1"),
        (["--limit", "1.5"], "--limit 1.5: expected a whole number of rows from 1"),
        (["--memory-limit", "1MB"], "--memory-limit 1MB: expected a size such as 512MiB"),
        (["--memory-limit", "lots"], "--memory-limit lots: expected a size"),
        (["--memory-limit", "-2GiB"], "--memory-limit -2GiB: expected a size"),
        (["--memory-limit", "8"], "at least 64MiB"),
    ],
)
def test_query_limits_that_are_no_limits_are_refused(world, args, fragment):
    before = tree_digest(world.root)
    one_line_error(world("query", *args, "SELECT 1"), 2, fragment)
    assert tree_digest(world.root) == before


@pytest.mark.parametrize("value", [float("nan"), float("inf"), 0, -1.0, True])
def test_the_library_refuses_them_too(world, value):
    from pads_models.database import Database

    with pytest.raises(PadsError, match=f"timeout_s {value}: {NOT_SECONDS}"):
        Database(world.db).query("SELECT 1", timeout_s=value)


def test_a_billion_rows_are_cut_at_the_limit_and_the_rest_never_made(world):
    result = world("query", "--limit", "5", "SELECT * FROM range(1000000000)")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.split() == ["range", "0", "1", "2", "3", "4"]
    assert result.stderr.strip() == (
        "pads: note: the answer has more than 5 rows; the first 5 "
        "are shown (--limit ROWS shows more)"
    )
    doc = world.json("query", "--limit", "2", "SELECT * FROM range(1000000000)")
    assert doc == {"columns": ["range"], "rows": [[0], [1]], "truncated": True}
    exact = world("query", "--limit", "3", "SELECT * FROM range(3)", "--format", "csv")
    assert exact.stdout.split() == ["range", "0", "1", "2"] and exact.stderr == ""
    # fetched lazily: a row far beyond the default 10,000, if it were ever made, fails
    lazy = world(
        "query",
        "SELECT CASE WHEN range < 100000000 THEN range ELSE "
        "error('row ' || range || ' was made') END AS n "
        "FROM range(1000000000)",
    )
    assert lazy.exit_code == 0 and "was made" not in lazy.stderr, lazy.stderr
    assert len(lazy.stdout.splitlines()) == 1 + 10_000


def test_the_library_says_an_answer_is_larger_than_it_takes(world):
    from pads_models.database import Database

    db = Database(world.db)
    assert len(db.query("SELECT * FROM range(10)", max_rows=10)) == 10
    with pytest.raises(PadsError, match="more than 9 rows"):
        db.query("SELECT * FROM range(10)", max_rows=9)


def test_the_engine_has_a_memory_limit_and_spills_nothing(world, monkeypatch):
    monkeypatch.chdir(world.outside)  # where DuckDB's default spill folder .tmp goes
    setting = "SELECT current_setting('memory_limit') AS m"
    assert world.json("query", setting)["rows"] == [["1.0 GiB"]]
    assert world.json("query", "--memory-limit", "2GiB", setting)["rows"] == [["2.0 GiB"]]
    spill = "SELECT current_setting('temp_directory'), current_setting('max_temp_directory_size')"
    assert world.json("query", spill)["rows"] == [["", "0 bytes"]]
    before = tree_digest(world.root)
    one_line_error(
        world("query", "--memory-limit", "64MiB", "SELECT * FROM range(100000000) ORDER BY -range"),
        2,
        "needs more than the memory limit of 64.0 MiB",
        "--memory-limit raises it",
    )
    assert tree_digest(world.root) == before
    assert not (world.outside / ".tmp").exists()


def test_the_timeout_covers_formatting_the_answer(world):
    from pads_models.db.query import run_query

    never = threading.Event()
    with pytest.raises(PadsError, match=r"query: timed out after 0\.5 s"):
        run_query(world.db, "SELECT 1", 0.5, render=lambda answer: never.wait())
    never.set()  # the formatting thread that was left finishes


class Interrupts:
    """A DuckDB connection that says when it was first interrupted."""

    def __init__(self, con):
        self.con, self.interrupted = con, threading.Event()

    def interrupt(self):
        self.interrupted.set()
        self.con.interrupt()

    def __getattr__(self, name):
        return getattr(self.con, name)


def test_an_interrupt_that_comes_before_the_engine_starts_is_not_lost(world, monkeypatch):
    """Ctrl-C as the query is handed to the engine: DuckDB forgets an interrupt made before
    a query starts, so pads repeats it until the engine stops."""
    import pads_models.db.query as query

    connect, checked = query.connect, query.check_statement
    proxy: list[Interrupts] = []

    def watched(*args, **kwargs):
        con, names, skipped = connect(*args, **kwargs)
        proxy.append(Interrupts(con))
        return proxy[0], names, skipped

    class Early:
        """The statement; reading its text (in the worker, just before the engine gets it)
        sends Ctrl-C and waits until pads has interrupted the engine once."""

        def __init__(self, statement):
            self.statement = statement

        @property
        def query(self):
            os.kill(os.getpid(), signal.SIGINT)
            assert proxy[0].interrupted.wait(600)
            return self.statement.query

    monkeypatch.setattr(query, "connect", watched)
    monkeypatch.setattr(query, "check_statement", lambda con, sql: Early(checked(con, sql)))
    rescued = threading.Event()  # turns a lost interrupt (a hang) into a failure
    watchdog = threading.Timer(600, lambda: (rescued.set(), proxy[0].con.interrupt()))
    watchdog.start()
    try:
        one_line_error(
            world("query", "SELECT count(*) FROM range(100000000000000) a, range(10) b"),
            2,
            "query: interrupted",
        )
    finally:
        watchdog.cancel()
    assert not rescued.is_set()


def test_ctrl_c_before_the_query_reaches_the_engine_is_one_line(world, monkeypatch):
    import pads_models.db.query as query

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(query, "connect", interrupted)
    one_line_error(world("query", "SELECT 1"), 2, "query: interrupted")


@pytest.mark.parametrize("when", ["started", "ran"])
def test_a_run_removed_while_a_query_reads_it_is_one_line(world, monkeypatch, when):
    """`pads runs rm` of a simulation run just after the query listed the runs (its views
    are made from the list) or just before the engine reads its tables."""
    import pads_models.db.query as query
    from pads_models.db.store import find_run, remove_run

    run_id = next(p.name for p in world.runs() if "-simulation-" in p.name)

    def rm():
        remove_run(world.db, find_run(world.db, run_id))

    listed, checked = query.list_runs, query.check_statement
    if when == "started":
        monkeypatch.setattr(query, "list_runs", lambda db: (listed(db), rm())[0])
    else:
        monkeypatch.setattr(query, "check_statement", lambda con, sql: (rm(), checked(con, sql))[1])
    before = tree_digest(world.outside)
    one_line_error(
        world("query", "SELECT count(*) FROM simulation_updates"),
        2,
        f"query: run {run_id} was removed while the query {when} (pads runs rm?); run it again",
    )
    assert tree_digest(world.outside) == before


# --------------------------------------------------------------------------- sweeps


SWEEP = SWEEP_WITH_A_FAILING_CASE.replace("1000000 deg/hr", "0.003 deg/hr")

# pads budget STUDY --db DB --format json, holding the Nth case it computes (having written
# held-<pid> beside the database) until the file 'go' appears there
HELD_CASE = """
import os, sys, time
from pathlib import Path
from pads_models import runner
db, study, nth = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
compute, calls = runner.compute_case, []
def held(task):
    calls.append(task)
    if len(calls) == nth:
        (db.parent / f"held-{os.getpid()}").touch()
        while not (db.parent / "go").exists():
            time.sleep(0.01)
    return compute(task)
runner.compute_case = held
sys.argv = ["pads", "budget", study, "--db", str(db), "--format", "json"]
from pads_cli.main import main
main()
"""


def _sweeps(tmp_path, nth: int):
    """A sweep of three cases started, held at its ``nth`` case; then the same sweep
    started again, once it says it waits for the first: (first, second, study)."""
    study, db = tmp_path / "sweep.yaml", tmp_path / "db"
    study.write_text(SWEEP)
    first = subprocess.Popen(
        [sys.executable, "-c", HELD_CASE, str(db), str(study), str(nth)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_for(
        lambda: (tmp_path / f"held-{first.pid}").exists() or first.poll() is not None,
        "the first sweep to hold its case",
    )
    assert first.poll() is None, first.communicate()
    second = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pads_cli",
            "budget",
            str(study),
            "--db",
            str(db),
            "--format",
            "json",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    waiting = f"{4 - nth} case(s) of sweep "
    line = second.stderr.readline()
    while line and waiting not in line:
        line = second.stderr.readline()
    assert waiting in line and f"by another pads (pid {first.pid}); waiting for them" in line
    return first, second, db


def _saved_cases(db: Path) -> list[str]:
    runs = [json.loads((d / "manifest.json").read_text()) for d in (db / "runs").iterdir()]
    return sorted(m["sweep"]["case"] for m in runs)


def test_the_same_sweep_twice_at_once_saves_each_case_once(tmp_path):
    first, second, db = _sweeps(tmp_path, nth=1)  # the first holds all three cases
    (tmp_path / "go").touch()
    one, two = (json.loads(p.communicate(timeout=600)[0]) for p in (first, second))
    assert first.returncode == 0 and second.returncode == 0
    assert [c["status"] for c in one["cases"]] == ["ran"] * 3
    assert [c["status"] for c in two["cases"]] == ["skipped"] * 3
    assert [c["run_id"] for c in two["cases"]] == [c["run_id"] for c in one["cases"]]
    assert _saved_cases(db) == ["absurd", "nominal", "slow"]
    assert not list((db / ".tmp").glob("case-*.lock"))


def test_a_case_whose_holder_is_killed_is_computed_by_the_other(tmp_path):
    first, second, db = _sweeps(tmp_path, nth=2)  # 'slow' saved, two cases held
    first.kill()
    first.communicate(timeout=600)
    out, err = second.communicate(timeout=600)
    assert second.returncode == 0 and "Traceback" not in err, err
    assert [c["status"] for c in json.loads(out)["cases"]] == ["skipped", "ran", "ran"]
    assert _saved_cases(db) == ["absurd", "nominal", "slow"]
    assert not list((db / ".tmp").glob("case-*.lock"))


def test_two_sweeps_started_together_save_each_case_once(tmp_path):
    """No synchronisation at all: however they interleave, six cases, six runs."""
    study = ROOT / "studies" / "budget" / "update_interval_sweep.yaml"
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "pads_cli",
                "budget",
                str(study),
                "--db",
                str(tmp_path / "db"),
                "--format",
                "json",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(2)
    ]
    docs = [json.loads(p.communicate(timeout=600)[0]) for p in procs]
    assert [p.returncode for p in procs] == [0, 0]
    assert sum(d["ran"] for d in docs) == 6
    assert [c["run_id"] for c in docs[0]["cases"]] == [c["run_id"] for c in docs[1]["cases"]]
    assert len(list((tmp_path / "db" / "runs").iterdir())) == 6


def test_a_lock_file_left_by_a_killed_sweep_blocks_nothing_and_gc_removes_it(tmp_path):
    from pads_models.db.store import CaseLock

    study = tmp_path / "sweep.yaml"
    study.write_text(SWEEP)
    pads = Pads(tmp_path / "db")
    stale = tmp_path / "db" / ".tmp" / f"case-{'0' * 64}.lock"
    stale.parent.mkdir(parents=True)
    stale.write_text("12345\n")  # its holder is gone: nobody locks it
    held = CaseLock(tmp_path / "db", "1" * 64)
    assert held.acquire(wait=False) and held.path.exists()
    assert pads.json("budget", str(study))["ran"] == 3
    os.utime(stale, (0, 0))
    os.utime(held.path, (0, 0))
    assert pads("runs", "gc", "--older-than", "0").exit_code == 0
    assert not stale.exists() and held.path.exists()  # held by this process: kept
    held.release()
    assert not held.path.exists()


def test_a_lock_is_never_taken_through_a_symbolic_link(world):
    from pads_models.db.store import CaseLock

    victim = world.outside / "precious.txt"
    lock = CaseLock(world.db, "2" * 64)
    lock.path.parent.mkdir(exist_ok=True)
    lock.path.symlink_to(victim)
    before = tree_digest(world.outside)
    with pytest.raises(PadsError, match="cannot lock the sweep case"):
        lock.acquire(wait=False)
    assert tree_digest(world.outside) == before


# --------------------------------------------------------------------------- runs gc


def test_a_run_is_written_in_a_folder_naming_its_writer_and_its_start(tmp_path):
    from pads_models.db.store import TMP_RUN, RunWriter, process_start

    writer = RunWriter(tmp_path / "db", "budget", None, [])
    found = TMP_RUN.match(writer.tmp.name)
    assert found and found["pid"] == str(os.getpid())
    assert found["start"] == process_start(os.getpid()) and found["start"].isdigit()


def test_a_process_start_names_one_process():
    from pads_models.db.store import process_start

    child = subprocess.Popen(
        [sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE
    )
    start = process_start(child.pid)
    assert start is not None and start == process_start(child.pid)
    assert start != process_start(os.getpid())
    child.communicate(b"")
    assert process_start(child.pid) is None


def test_gc_knows_a_reused_pid_by_its_start(world):
    """A writer that died, its pid now this test's: collected.  This process's own folder
    and one written before start times were recorded (the pid decides): kept."""
    from pads_models.db.store import process_start

    tmp = world.db / ".tmp"
    tmp.mkdir(exist_ok=True)
    pid, start = os.getpid(), process_start(os.getpid())
    alive = tmp / f"20260101T000000-budget-0000beef.{pid}.{start}"
    reused = tmp / f"20260101T000000-budget-0000dead.{pid}.{int(start) + 1}"
    legacy = tmp / f"20260101T000000-budget-0000cafe.{pid}"
    for folder in (alive, reused, legacy):
        folder.mkdir()
        (folder / "tree.parquet").write_bytes(b"PAR1")
    before = tree_digest(world.outside)
    assert world("runs", "gc", "--older-than", "0").exit_code == 0
    assert alive.exists() and legacy.exists() and not reused.exists()
    assert tree_digest(world.outside) == before


# --------------------------------------------------------------------------- scripts/dev.py


def _dev_script():
    spec = importlib.util.spec_from_file_location("pads_dev", ROOT / "scripts" / "dev.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_dev_test_runs_every_stage_and_sums_them_up(capsys):
    dev = _dev_script()
    ran = []

    def crash():
        raise RuntimeError("no wheel built")

    stages = [
        ("tests", lambda: ran.append("tests") or 1),
        ("pads regress", lambda: ran.append("regress") or 0),
        ("wheel check", crash),
    ]
    assert dev.run_stages(stages) == 1
    assert ran == ["tests", "regress"]
    summary = capsys.readouterr().err.split("summary:\n", 1)[1].splitlines()
    assert [line.split("  (")[0].split() for line in summary] == [
        ["tests", "FAILED", "(exit", "status", "1)"],
        ["pads", "regress", "passed"],
        ["wheel", "check", "FAILED", "(exit", "status", "1)"],
    ]
    assert dev.run_stages([("tests", lambda: 0)]) == 0


def test_dev_test_shows_what_pytest_skipped(monkeypatch):
    dev = _dev_script()
    commands = []
    monkeypatch.setattr(dev, "ensure_venv", lambda: None)
    monkeypatch.setattr(dev, "ensure_kernels", lambda: None)
    monkeypatch.setattr(dev, "wheel_check", lambda: commands.append(["wheel check"]) or 0)
    monkeypatch.setattr(
        dev,
        "subprocess",
        SimpleNamespace(
            run=lambda command, **kwargs: (
                commands.append(command),
                SimpleNamespace(returncode=int("pytest" in command)),
            )[1]
        ),
    )
    assert dev.main(["test"]) == 1  # the tests failed: regress still ran
    assert [c[1:] for c in commands[:2]] == [
        ["-m", "pytest", "-rs"],
        ["regress", "--junit", "regress-junit.xml"],
    ]
    assert commands[2] == ["wheel check"]
