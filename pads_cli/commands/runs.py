"""``pads runs``: list and show the runs of the study database."""

from __future__ import annotations

import click

from ..output import emit_json, text_table
from ..store import find_run, list_runs, resolve_db

DB_OPTION = click.option("--db", metavar="PATH", envvar="PADS_DB", show_envvar=True,
                         help="Study database folder [default: ./pads-results].")
FORMAT_OPTION = click.option("--format", "fmt", type=click.Choice(("table", "json")),
                             default="table", show_default=True)


@click.group(epilog="\b\nExamples:\n  pads runs list\n  pads runs list --format json\n"
                    "  pads runs show 20261214T0301")
def runs():
    """The study database: every saved run, newest first."""


@runs.command("list", epilog="\b\nExamples:\n  pads runs list\n  pads runs list --kind budget"
                             " --format json")
@click.option("--kind", help="Only runs of this kind (budget, availability, servo, simulation).")
@DB_OPTION
@FORMAT_OPTION
def list_command(kind, db, fmt):
    """List runs, newest first (damaged entries are listed as such)."""
    entries = [e for e in list_runs(resolve_db(db))
               if kind is None or (e.manifest or {}).get("kind") == kind]
    if fmt == "json":
        emit_json({"db": str(resolve_db(db)), "runs": [e.row() for e in entries]})
        return
    if not entries:
        click.echo(f"no runs in {resolve_db(db)}")
        return
    rows = [[r["run_id"], r["kind"] or "", r["study"] or "", r["status"], r["started"] or "",
             " ".join(r["overrides"]) or r["problem"]] for r in (e.row() for e in entries)]
    click.echo(text_table(["run_id", "kind", "study", "status", "started", "overrides"], rows,
                          "llllll"))


@runs.command("show", epilog="\b\nExamples:\n  pads runs show 20261214T030150-budget-1a2b3c4d\n"
                             "  pads runs show 20261214T0301 --format json")
@click.argument("run_id")
@DB_OPTION
@FORMAT_OPTION
def show_command(run_id, db, fmt):
    """Show one run's manifest (RUN_ID may be a unique prefix)."""
    entry = find_run(resolve_db(db), run_id)
    if fmt == "json":
        emit_json({"run_id": entry.run_id, "status": entry.status, "problem": entry.problem,
                   "manifest": entry.manifest})
        return
    m = entry.manifest
    if m is None:
        click.echo(f"{entry.run_id}: damaged ({entry.problem})")
        return
    for key in ("run_id", "kind", "study", "title", "status", "started", "finished",
                "study_file", "schema", "study_sha256", "package_version", "seed"):
        click.echo(f"{key:16} {m.get(key)}")
    click.echo(f"{'overrides':16} {' '.join(m.get('overrides', [])) or '-'}")
    click.echo(f"{'command':16} {' '.join(m.get('command', []))}")
    for key, value in (m.get("summary") or {}).items():
        click.echo(f"  {key:30} {value}")
    click.echo("files:")
    for f in m.get("files", []):
        click.echo(f"  {f['name']:30} {f['bytes']:>10} bytes  sha256 {f['sha256'][:16]}")
