"""``pads plot``: regenerate a run's figures from its recorded study."""

from __future__ import annotations

import json

import click

from pads_models import __version__
from pads_models.database import StoredRun
from pads_models.db.store import find_run, resolve_db
from pads_models.outputs import check_output_folder, write_figures

from .. import completion
from ..options import db_option

EPILOG = """\b
Examples:
  pads plot 20261214T040935-simulation-21e28dcd
  pads plot 20261214T0409 --out figures/
  pads plot 20261214T0409 --format svg --out figures-svg/
"""


@click.command(epilog=EPILOG)
@click.argument("run_id", shell_complete=completion.run_id)
@click.option(
    "--out",
    "out_dir",
    metavar="DIR",
    help="Folder for the figure files, made if "
    "missing; never inside the study database [default: ./plots-<run id>].",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(("png", "svg", "pdf")),
    default="png",
    show_default=True,
    help="File format of the figures.",
)
@db_option()
def command(run_id, out_dir, fmt, db):
    """Regenerate the figures of a run: its recorded study (with its overrides and options)
    is computed again, which gives the same results bit for bit with the same pads
    version, and the figures are written to DIR (PNG, SVG or PDF).  Says whether the
    results still match."""
    database = resolve_db(db)
    run = StoredRun(find_run(database, run_id).require_usable())
    m = run.manifest
    stored = run.result()  # checked before anything is computed or written
    out = check_output_folder(out_dir or f"plots-{run.run_id}", db=database)
    result = run.recompute()
    written = write_figures(result.figures(), out, fmt, db=database)
    same = stored == json.loads(json.dumps(result.to_dict(), default=str))
    for path in written:
        click.echo(str(path))
    if not written:
        click.echo(f"{run.run_id}: this run has no figures", err=True)
    note = (
        "results identical to the stored run"
        if same
        else (
            "the recomputed results differ from the stored run"
            + (
                f" (it was written by pads {m.get('package_version')}, this is {__version__})"
                if m.get("package_version") != __version__
                else ""
            )
        )
    )
    click.echo(f"{run.run_id}: {note}", err=True)
