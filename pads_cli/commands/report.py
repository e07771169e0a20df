"""``pads report``: one self-contained HTML page of stored runs (the library's
``pads_models.report``)."""

from __future__ import annotations

import click

from pads_models.report import write_report

from .. import completion
from ..options import db_option

EPILOG = """\b
Examples:
  pads report 20261214T040935-budget-21e28dcd -o budget.html
  pads report RUN_A RUN_B -o compare.html      # two runs of one kind: also overlaid
  pads report RUN_A -o budget.html --force     # replace the page
"""


@click.command(epilog=EPILOG)
@click.argument(
    "run_ids",
    nargs=-1,
    required=True,
    metavar="RUN_ID [RUN_ID ...]",
    shell_complete=completion.run_id,
)
@click.option(
    "-o",
    "--output",
    "output",
    metavar="HTML",
    required=True,
    help="The page to write (its folder must exist; never inside the study database).",
)
@click.option(
    "--force",
    is_flag=True,
    help="Replace the page if it is a regular file (a link, a device or a FIFO is never replaced).",
)
@click.option(
    "--recompute",
    is_flag=True,
    help="Compute every study again (as pads plot does; slow for Monte Carlo "
    "runs) and show every figure of its result as SVG, instead of the figure "
    "drawn from the stored tables and the PNGs saved with the run (budget and "
    "flight-software runs are always computed again: it is cheap).",
)
@db_option()
def command(run_ids, output, force, recompute, db):
    """Write a study report: one HTML page that needs no network (figures as inline SVG,
    styles inline, no script).  Per run: the study's title, overrides and sha256, the
    headline results, the requirements with their verdicts, every table the run stores
    (long ones cut, Monte Carlo updates as per-update statistics), the figures, and every
    result value.  Runs of one kind are also compared side by side and overlaid, as pads
    compare does; runs of different kinds are each reported, and overlaid only with their
    own kind.  The page is written completely or not at all."""
    runs = write_report(list(run_ids), output, db, force=force, recompute=recompute)
    click.echo(output)
    click.echo(f"report of {len(runs)} run{'s' if len(runs) != 1 else ''} written", err=True)
