"""SQL over the study database with DuckDB, read-only.

Tables (views):

* ``runs``: one row per usable run: ``run_id, kind, study, title, status, started,
  finished, study_sha256, seed, package_version, overrides, sweep_id, sweep_case`` and every
  scalar of the run's summary as a column of its own (``total_sigma_arcsec``,
  ``steady_state_rss_arcsec``, ``mean_available``, ...; a name already taken gets a
  ``summary_`` prefix);
* ``<kind>_<table>``: every Parquet table of every run of that kind, with a ``run_id``
  column: ``budget_tree``, ``budget_sweep``, ``availability_...``, ``servo_...``,
  ``simulation_updates``, ``simulation_runs``, ``flight_software_sizing`` (a kind's name
  with '-' as '_', ``Kind.identifier``), ...  (``pads query --tables`` lists them).

Damaged and unsupported runs are left out (``connect`` says which).  Read-only is the
engine's guarantee, in two layers: its parser admits exactly one SELECT statement, and the
connection is sandboxed before the user's SQL runs (no file outside the database's runs
folder, no extension installed or loaded, no spill to disk, the configuration locked).
View names come from the registry of kinds (``Kind.tables``), never from a manifest; the
files of a view come from validated manifests and reach DuckDB as a parameter, never as SQL
text.

Limits, so that no query can take the machine: the engine's ``memory_limit`` (1 GiB unless
raised; an in-memory database with no temporary directory has nowhere to spill, so a query
that needs more fails instead of writing to disk), at most ``max_rows`` rows fetched (lazily:
the rows beyond are never made), and a timeout (and Ctrl-C) that covers running, fetching and
formatting the answer.
"""

from __future__ import annotations

import math
import re
from collections import defaultdict
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from pads_models.db.store import list_runs
from pads_models.errors import PadsError

BASE_COLUMNS = (
    "run_id",
    "kind",
    "study",
    "title",
    "status",
    "started",
    "finished",
    "study_sha256",
    "seed",
    "package_version",
    "overrides",
    "sweep_id",
    "sweep_case",
)
DEFAULT_TIMEOUT_S = 60.0
DEFAULT_MAX_ROWS = 10_000
DEFAULT_MEMORY_LIMIT = "1GiB"
MIN_MEMORY_BYTES = 64 << 20
SIZE = re.compile(r"(\d+(?:\.\d+)?)\s*([KMGT]i?B)", re.IGNORECASE)
SIZE_UNITS = {
    "k": 10**3,
    "m": 10**6,
    "g": 10**9,
    "t": 10**12,
    "ki": 1 << 10,
    "mi": 1 << 20,
    "gi": 1 << 30,
    "ti": 1 << 40,
}


@dataclass(frozen=True)
class QueryResult:
    """A query's answer: its column names, its first ``max_rows`` rows, whether it had more
    (``truncated``), and what the caller's ``render`` made of them (else None)."""

    columns: list[str]
    rows: list[tuple]
    truncated: bool
    rendered: object = None


def checked_timeout(value, name: str = "timeout_s") -> float:
    """Seconds (a number or its text) above 0 and finite: NaN or infinity would never time
    out."""
    try:
        seconds = float(value)
    except (TypeError, ValueError):
        seconds = math.nan
    if isinstance(value, bool) or not math.isfinite(seconds) or seconds <= 0:
        raise PadsError(f"{name} {value}: expected a finite number of seconds above 0")
    return seconds


def checked_max_rows(value, name: str = "max_rows") -> int:
    """A whole number of rows from 1."""
    try:
        rows = int(value) if not isinstance(value, (bool, float)) else 0
    except (TypeError, ValueError):
        rows = 0
    if rows < 1:
        raise PadsError(f"{name} {value}: expected a whole number of rows from 1")
    return rows


def checked_memory_limit(value, name: str = "memory_limit") -> str:
    """DuckDB's memory limit as a size with its unit (``512MiB``, ``2GiB``, ``4GB``), at
    least 64 MiB (the engine cannot start below a few)."""
    found = SIZE.fullmatch(str(value).strip())
    if found is None or float(found[1]) * SIZE_UNITS[found[2][:-1].lower()] < MIN_MEMORY_BYTES:
        raise PadsError(
            f"{name} {value}: expected a size such as 512MiB, 2GiB or 4GB, at least 64MiB"
        )
    return f"{found[1]}{found[2]}"


def runs_rows(entries) -> list[dict]:
    rows = []
    for e in entries:
        m = e.manifest
        sweep = m.get("sweep") or {}
        row = {
            "run_id": e.run_id,
            "kind": m.get("kind"),
            "study": m.get("study"),
            "title": m.get("title"),
            "status": e.status,
            "started": m.get("started"),
            "finished": m.get("finished"),
            "study_sha256": m.get("study_sha256"),
            "seed": m.get("seed"),
            "package_version": m.get("package_version"),
            "overrides": " ".join(m.get("overrides", [])),
            "sweep_id": sweep.get("id"),
            "sweep_case": sweep.get("case"),
        }
        for key, value in (m.get("summary") or {}).items():
            if isinstance(value, (bool, int, float, str)) or value is None:
                row[key if key not in BASE_COLUMNS else f"summary_{key}"] = value
        rows.append(row)
    return rows


def connect(db: Path, memory_limit: str = DEFAULT_MEMORY_LIMIT):
    """A sandboxed DuckDB connection with the database's tables registered as views; returns
    (connection, view names, runs left out as (run id, why)).  The engine may use
    ``memory_limit`` and never spills to disk (no temporary directory, and none of its
    size allowed)."""
    import duckdb
    import pyarrow as pa

    from pads_models.kinds import KINDS

    entries = list_runs(db)
    usable, skipped = [], []
    for e in entries:
        if e.usable and e.manifest.get("kind") in KINDS:
            usable.append(e)
        else:
            skipped.append((e.run_id, e.problem or f"{e.status} run"))
    con = duckdb.connect(
        ":memory:",
        config={
            "autoinstall_known_extensions": False,
            "autoload_known_extensions": False,
            "temp_directory": "",
            "max_temp_directory_size": "0 bytes",
            "memory_limit": checked_memory_limit(memory_limit),
        },
    )
    rows = runs_rows(usable)
    columns = list(dict.fromkeys(k for r in rows for k in r)) or list(BASE_COLUMNS)
    table = pa.table({c: _column([r.get(c) for r in rows]) for c in columns})
    con.from_arrow(table).create_view("runs")
    files = defaultdict(list)  # view name (from the registry) -> paths
    for e in usable:
        kind = KINDS[e.manifest["kind"]]
        listed = {f["name"] for f in e.manifest["files"]}
        for table in kind.tables:
            if f"{table}.parquet" in listed:
                path = (e.path / f"{table}.parquet").resolve()
                files[f"{kind.identifier}_{table}"].append(str(path))
    try:
        for i, (name, paths) in enumerate(sorted(files.items())):
            # the paths reach the engine as a parameter; the name is one of the registry's
            con.execute(f"SET VARIABLE pads_files_{i} = $1", [paths])
            con.execute(
                f'CREATE VIEW "{name}" AS SELECT regexp_extract(filename, '
                f"'([^/]+)/[^/]+\\.parquet$', 1) AS run_id, * EXCLUDE (filename) FROM "
                f"read_parquet(getvariable('pads_files_{i}'), filename = true, "
                f"union_by_name = true)"
            )
    except duckdb.Error as exc:
        gone = [e.run_id for e in usable if not e.path.is_dir()]
        if gone:
            raise PadsError(
                f"query: {_removed(gone)} while the query started (pads runs rm?); run it again"
            ) from None
        raise PadsError(f"{db}: cannot open the tables: {str(exc).splitlines()[0]}") from None
    runs_folder = str((Path(db) / "runs").resolve()) + "/"
    con.execute("SET allowed_directories = $1", [[runs_folder]])
    con.execute("SET enable_external_access = false")
    con.execute("SET lock_configuration = true")
    return con, sorted(["runs", *files]), skipped


def _column(values: list):
    """One column of the ``runs`` view from manifest values of possibly several kinds: its
    own Arrow type when the values share one (booleans, integers, numbers, text), else text
    (the values as JSON), so that one kind's summary, or a hostile manifest's, can never
    break another's query."""
    import json

    import pyarrow as pa

    present = [v for v in values if v is not None]
    kinds = {
        bool
        if isinstance(v, bool)
        else int
        if isinstance(v, int)
        else float
        if isinstance(v, float)
        else str
        if isinstance(v, str)
        else object
        for v in present
    }
    arrow = {
        frozenset({bool}): pa.bool_(),
        frozenset({int}): pa.int64(),
        frozenset({float}): pa.float64(),
        frozenset({int, float}): pa.float64(),
        frozenset({str}): pa.string(),
        frozenset(): pa.string(),
    }.get(frozenset(kinds))
    if arrow is not None:
        try:
            return pa.array(values, type=arrow)
        except (pa.ArrowInvalid, pa.ArrowTypeError, OverflowError):
            pass  # e.g. an integer beyond 64 bits
    return pa.array(
        [None if v is None else v if isinstance(v, str) else json.dumps(v) for v in values],
        type=pa.string(),
    )


def check_statement(con, sql: str):
    """The one SELECT statement of ``sql`` (the engine's parser decides), or a one-line
    refusal."""
    import duckdb

    try:
        statements = con.extract_statements(sql)
    except duckdb.Error as exc:
        raise PadsError(f"query: {str(exc).splitlines()[0]}") from None
    if not statements:
        raise PadsError("query: no SQL statement given")
    if len(statements) > 1:
        raise PadsError(f"query: one statement at a time, got {len(statements)}")
    kind = str(statements[0].type).rsplit(".", 1)[-1]
    if kind != "SELECT":
        raise PadsError(
            f"query: pads query is read-only; only a SELECT statement runs (got {kind})"
        )
    return statements[0]


def run_query(
    db: Path,
    sql: str,
    timeout_s: float = DEFAULT_TIMEOUT_S,
    connection=None,
    *,
    max_rows: int = DEFAULT_MAX_ROWS,
    memory_limit: str = DEFAULT_MEMORY_LIMIT,
    render: Callable[[QueryResult], object] | None = None,
) -> QueryResult:
    """The answer of a read-only query: at most ``max_rows`` rows, fetched lazily (the engine
    stops producing the rest), and ``render(answer)`` (the caller's formatting, in
    ``rendered``), all within ``timeout_s``; Ctrl-C interrupts it too.  ``connection`` is
    one ``connect`` made (else a new one, with ``memory_limit``)."""
    import signal
    import threading
    import time

    import duckdb

    timeout_s, max_rows = checked_timeout(timeout_s), checked_max_rows(max_rows)
    con = connection if connection is not None else connect(db, memory_limit)[0]
    statement = check_statement(con, sql)
    outcome: dict = {}
    in_python = threading.Event()  # the engine is done: fetched or failed

    def work():
        try:
            result = con.execute(statement.query)
            columns = [d[0] for d in result.description]
            rows = result.fetchmany(max_rows + 1)
        except duckdb.Error as exc:
            outcome["error"] = exc
            return
        finally:
            in_python.set()
        answer = QueryResult(columns, rows[:max_rows], len(rows) > max_rows)
        try:
            outcome["answer"] = replace(answer, rendered=render(answer)) if render else answer
        except Exception as exc:  # a defect of the caller's render: raised below
            outcome["failure"] = exc

    stop: list[str] = []

    def on_interrupt(signum, frame):  # Ctrl-C: stop the engine, not this thread
        stop.append("interrupted")

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, on_interrupt)
    worker = threading.Thread(target=work, daemon=True)
    deadline = time.monotonic() + timeout_s
    try:
        worker.start()
        while worker.is_alive():
            worker.join(0.05)
            if not stop and time.monotonic() > deadline:
                stop.append(f"timed out after {timeout_s:g} s (--timeout)")
            if stop and worker.is_alive():
                if in_python.is_set():
                    break  # formatting: the thread is left to finish
                # again at every turn until the engine stops: DuckDB forgets an interrupt
                # that comes before its query starts
                con.interrupt()
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    if stop:
        raise PadsError(f"query: {stop[0]}")
    if "failure" in outcome:
        raise outcome["failure"]
    if "error" in outcome:
        raise _query_error(con, db, outcome["error"])
    return outcome["answer"]


def _query_error(con, db: Path, exc) -> PadsError:
    """The engine's error in one line: a run removed while the query read it, the memory
    limit reached, or the engine's own first line."""
    import duckdb

    first = str(exc).splitlines()[0]
    if isinstance(exc, duckdb.IOException):
        ids = [r for (r,) in con.execute("SELECT run_id FROM runs").fetchall()]
        gone = [r for r in ids if not (Path(db) / "runs" / r).is_dir()]
        if gone:
            return PadsError(
                f"query: {_removed(gone)} while the query ran (pads runs rm?); run it again"
            )
    if isinstance(exc, duckdb.OutOfMemoryException):
        limit = con.execute("SELECT current_setting('memory_limit')").fetchone()[0]
        return PadsError(
            f"query: needs more than the memory limit of {limit} ({first}); "
            "--memory-limit raises it"
        )
    return PadsError(f"query: {first}")


def _removed(run_ids: list[str]) -> str:
    return (
        f"run {run_ids[0]} was removed"
        if len(run_ids) == 1
        else f"{len(run_ids)} runs ({run_ids[0]}, ...) were removed"
    )
