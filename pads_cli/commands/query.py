"""``pads query``: SQL over the study database (DuckDB, read-only)."""

from __future__ import annotations

import math

import click

from pads_models.db.query import DEFAULT_MAX_ROWS, DEFAULT_MEMORY_LIMIT, DEFAULT_TIMEOUT_S
from pads_models.db.store import resolve_db
from pads_models.render.tables import csv_text, text_table

from ..options import db_option
from ..output import json_text

EPILOG = """\b
Examples:
  # runs per kind
  pads query "SELECT kind, count(*) FROM runs GROUP BY kind"
  # every simulation run, with what it changed and its steady-state error
  pads query "SELECT study, overrides, steady_state_rss_arcsec FROM runs
              WHERE kind = 'simulation' ORDER BY study, started"
  # the top rows of the newest budget run
  pads query "SELECT node_id, sigma_arcsec FROM budget_tree WHERE depth = 0 AND run_id =
              (SELECT arg_max(run_id, started) FROM runs WHERE kind = 'budget')"
  # the largest error of each Monte Carlo run of the newest simulation
  pads query "SELECT run, max(error_rss_arcsec) FROM simulation_updates WHERE run_id =
              (SELECT arg_max(run_id, started) FROM runs WHERE kind = 'simulation')
              GROUP BY run ORDER BY run"
  pads query --tables
"""


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def _renderer(fmt: str):
    """The answer as the text to print (run inside the query's timeout)."""

    def render(answer) -> str:
        if fmt == "json":
            return json_text(
                {
                    "columns": answer.columns,
                    "rows": [list(r) for r in answer.rows],
                    "truncated": answer.truncated,
                }
            )
        cells = [[_cell(v) for v in r] for r in answer.rows]
        if fmt == "csv":
            return csv_text(answer.columns, cells)
        return text_table(answer.columns, cells, "l" * len(answer.columns))

    return render


@click.command(epilog=EPILOG)
@click.argument("sql", required=False)
@click.option("--tables", is_flag=True, help="List the tables (views) and their columns.")
@click.option(
    "--timeout",
    "timeout_text",
    default=f"{DEFAULT_TIMEOUT_S:g}",
    show_default=True,
    metavar="SECONDS",
    help="Interrupt the query after this long, formatting the "
    "answer included (Ctrl-C interrupts it too).",
)
@click.option(
    "--limit",
    "limit_text",
    default=str(DEFAULT_MAX_ROWS),
    show_default=True,
    metavar="ROWS",
    help="Print at most this many rows (a note says when there "
    "were more); the rest are never fetched.",
)
@click.option(
    "--memory-limit",
    "memory_text",
    default=DEFAULT_MEMORY_LIMIT,
    show_default=True,
    metavar="SIZE",
    help="Memory the engine may use (512MiB, 4GiB, ...); a query that needs more "
    "fails (nothing spills to disk).",
)
@db_option()
@click.option(
    "--format",
    "fmt",
    type=click.Choice(("table", "json", "csv")),
    default="table",
    show_default=True,
)
def command(sql, tables, timeout_text, limit_text, memory_text, db, fmt):
    """Run a read-only SQL query over the study database.

    \b
    Tables: runs (one row per run: run_id, kind, study, status, started, study_sha256,
    seed, overrides, sweep_id, sweep_case, and each summary value as a column) and
    <kind>_<table> for every Parquet table of the runs (budget_tree, simulation_updates,
    simulation_runs, ...), each with a run_id column: filter on run_id (or on kind and
    started) to read one run rather than pool them all.  One SELECT statement runs, in a
    sandbox: it reads nothing outside the database's runs, writes nothing anywhere and
    reaches no network.  Damaged runs are left out (and listed on stderr).
    """
    from pads_models.db.query import (
        checked_max_rows,
        checked_memory_limit,
        checked_timeout,
        connect,
        run_query,
    )
    from pads_models.errors import PadsError

    timeout_s = checked_timeout(timeout_text, "--timeout")
    limit = checked_max_rows(limit_text, "--limit")
    memory_limit = checked_memory_limit(memory_text, "--memory-limit")
    database = resolve_db(db)
    if not tables and not sql:
        raise PadsError("query: give an SQL statement (or --tables)")
    try:
        con, names, skipped = connect(database, memory_limit)
        for run_id, why in skipped:
            click.echo(f"pads: note: run {run_id} left out ({why})", err=True)
        if tables:
            listing = {n: con.table(n).columns for n in names}
            click.echo(
                json_text({"tables": listing})
                if fmt == "json"
                else "\n".join(f"{name}: {', '.join(cols)}" for name, cols in listing.items())
            )
            return
        answer = run_query(database, sql, timeout_s, con, max_rows=limit, render=_renderer(fmt))
    except KeyboardInterrupt:  # Ctrl-C before the query started
        raise PadsError("query: interrupted") from None
    click.echo(answer.rendered)
    if answer.truncated:
        click.echo(
            f"pads: note: the answer has more than {limit} rows; the first {limit} "
            "are shown (--limit ROWS shows more)",
            err=True,
        )
