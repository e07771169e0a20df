"""``pads runs``: list, show, remove and clean up the runs of the study database."""

from __future__ import annotations

import sys
from datetime import datetime, timezone

import click

from pads_models.db.store import (
    collect_garbage,
    find_run,
    list_runs,
    remove_run,
    require_database,
    resolve_db,
)
from pads_models.errors import PadsError
from pads_models.kinds import KINDS
from pads_models.render.tables import text_table
from pads_models.study.builtin import shown, shown_in

from .. import completion
from ..options import db_option
from ..output import echo, emit_json

DB_OPTION = db_option()
FORMAT_OPTION = click.option(
    "--format", "fmt", type=click.Choice(("table", "json")), default="table", show_default=True
)
STATUSES = ("complete", "damaged", "unsupported")
EXIT_DAMAGED = 1


@click.group(
    epilog="\b\nExamples:\n  pads runs list\n  pads runs list --kind simulation "
    "--since 2026-12-01\n  pads runs show 20261214T0301\n  pads runs rm "
    "20261214T030150-budget-1a2b3c4d\n  pads runs gc"
)
def runs():
    """The study database: every saved run, newest first."""


def _date(value: str | None, option: str) -> str | None:
    """An ISO date or time, normalised to the manifests' UTC text for comparison."""
    if value is None:
        return None
    try:
        stamp = datetime.fromisoformat(value.replace("Z", "+00:00"))
    except ValueError:
        raise PadsError(
            f"{option} {value}: expected a date such as 2026-12-01 or 2026-12-01T12:00:00Z"
        ) from None
    if stamp.tzinfo is None:
        stamp = stamp.replace(tzinfo=timezone.utc)
    return stamp.astimezone(timezone.utc).isoformat(timespec="milliseconds").replace("+00:00", "Z")


@runs.command(
    "list",
    epilog="\b\nExamples:\n  pads runs list\n  pads runs list --kind budget"
    " --format json\n  pads runs list --study geo_baseline --status "
    "complete\n  pads runs list --since 2026-12-01 --until 2026-12-15"
    "\n  pads runs list --verify",
)
@click.option("--kind", type=click.Choice(tuple(KINDS)), help="Only runs of this kind.")
@click.option("--study", help="Only runs of this study (its file name without .yaml).")
@click.option("--status", type=click.Choice(STATUSES), help="Only runs in this state.")
@click.option("--since", metavar="DATE", help="Only runs started at or after DATE (UTC).")
@click.option("--until", metavar="DATE", help="Only runs started before DATE (UTC).")
@click.option("--sweep", "sweep_id", metavar="ID", help="Only the runs of this sweep.")
@click.option("--verify", is_flag=True, help="Check every file against its sha256 (slower).")
@DB_OPTION
@FORMAT_OPTION
def list_command(kind, study, status, since, until, sweep_id, verify, db, fmt):
    """List runs, newest first.  A run whose manifest or files are unreadable, truncated or
    not valid Parquet is listed as damaged; one written by a newer pads as unsupported."""
    since, until = _date(since, "--since"), _date(until, "--until")
    rows = []
    for entry in list_runs(resolve_db(db), verify):
        row = entry.row()
        if (
            (kind and row["kind"] != kind)
            or (study and row["study"] != study)
            or (status and row["status"] != status)
            or (since and (row["started"] or "") < since)
            or (until and (row["started"] or "") >= until)
            or (sweep_id and (row["sweep"] or {}).get("id") != sweep_id)
        ):
            continue
        rows.append(row)
    if fmt == "json":
        emit_json({"db": str(resolve_db(db)), "runs": rows})
        return
    if not rows:
        echo(f"no runs in {resolve_db(db)}")
        return
    table = [
        [
            r["run_id"],
            r["kind"] or "",
            r["study"] or "",
            r["status"],
            r["started"] or "",
            r["problem"] or " ".join(shown_in(o) for o in r["overrides"]),
        ]
        for r in rows
    ]
    echo(
        text_table(
            ["run_id", "kind", "study", "status", "started", "overrides / problem"], table, "llllll"
        )
    )


@runs.command(
    "show",
    epilog="\b\nExamples:\n  pads runs show 20261214T030150-budget-1a2b3c4d\n"
    "  pads runs show 20261214T0301 --format json",
)
@click.argument("run_id", shell_complete=completion.run_id)
@DB_OPTION
@FORMAT_OPTION
def show_command(run_id, db, fmt):
    """Show one run's manifest (RUN_ID may be a unique prefix); every file is checked
    against its sha256."""
    entry = find_run(resolve_db(db), run_id, verify=True)
    if fmt == "json":
        emit_json(
            {
                "run_id": entry.run_id,
                "status": entry.status,
                "problem": entry.problem,
                "manifest": entry.manifest,
            }
        )
        if not entry.usable:
            sys.exit(EXIT_DAMAGED)
        return
    m = entry.manifest
    if m is None:
        echo(f"{entry.run_id}: {entry.status} ({entry.problem})")
        sys.exit(EXIT_DAMAGED)
    for key in ("run_id", "kind", "study", "title"):
        echo(f"{key:16} {m.get(key)}")
    echo(f"{'status':16} {entry.status}" + (f": {entry.problem}" if entry.problem else ""))
    for key in (
        "started",
        "finished",
        "study_file",
        "schema",
        "study_sha256",
        "package_version",
        "seed",
    ):
        value = m.get(key)
        echo(f"{key:16} {shown(value) if key == 'study_file' and value else value}")
    echo(f"{'overrides':16} {' '.join(shown_in(o) for o in m.get('overrides', [])) or '-'}")
    if isinstance(m.get("system"), dict):  # the hardware it ran on (docs/systems.md)
        source, sha = (str(m["system"].get(k, "")) for k in ("source", "sha256"))
        echo(f"{'system':16} {shown(source) if source else '-'} (sha256 {sha[:16]})")
    if m.get("sweep"):
        echo(f"{'sweep':16} {m['sweep'].get('id')} case {m['sweep'].get('case')}")
    echo(f"{'command':16} {' '.join(m.get('command', []))}")
    for key, value in (m.get("summary") or {}).items():
        echo(f"  {key:30} {value}")
    echo("files:")
    for f in m.get("files", []):
        echo(f"  {f['name']:30} {f['bytes']:>10} bytes  sha256 {f['sha256'][:16]}")
    if not entry.usable:
        sys.exit(EXIT_DAMAGED)


@runs.command(
    "rm",
    epilog="\b\nExamples:\n  pads runs rm 20261214T030150-budget-1a2b3c4d\n"
    "  pads runs rm 20261214T0301 20261214T0302 --yes",
)
@click.argument(
    "run_ids", nargs=-1, required=True, metavar="RUN_ID...", shell_complete=completion.run_id
)
@click.option("--yes", is_flag=True, help="Do not ask for confirmation.")
@DB_OPTION
def rm_command(run_ids, yes, db):
    """Remove runs (each RUN_ID may be a unique prefix; damaged runs too).  A run is first
    renamed out of sight, then deleted, so a half-removed run is never listed.  Only a
    folder holding a pads study database is touched."""
    database = require_database(resolve_db(db))
    entries = [find_run(database, r) for r in run_ids]
    if not yes and not click.confirm(f"remove {len(entries)} run(s) from {database}?", err=True):
        raise PadsError("nothing removed")
    for entry in entries:
        remove_run(database, entry)
        click.echo(f"removed {entry.run_id}", err=True)


@runs.command("gc", epilog="\b\nExamples:\n  pads runs gc\n  pads runs gc --older-than 0")
@click.option(
    "--older-than",
    "older_s",
    type=click.FloatRange(0),
    default=3600.0,
    show_default=True,
    help="Only folders untouched for this many seconds.",
)
@DB_OPTION
def gc_command(older_s, db):
    """Remove the temporary folders (and sweep-case lock files) that killed or interrupted
    runs left behind in the database's .tmp: only what pads makes there, never a folder
    whose run is still being written, never through a symbolic link, and only in a folder
    holding a pads database."""
    database = resolve_db(db)
    removed = collect_garbage(database, older_s)
    click.echo(
        f"removed {removed} temporary folder(s) and lock file(s) from {database / '.tmp'}", err=True
    )


command = runs
