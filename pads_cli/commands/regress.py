"""``pads regress``: run the studies that carry expectations and check their results."""

from __future__ import annotations

import sys

import click

from pads_models.db.store import resolve_db
from pads_models.outputs import check_output, write_output
from pads_models.regression import regress
from pads_models.study.expectations import junit_xml

from .. import completion
from ..options import db_option
from ..output import echo, emit_json, progress_bar

EPILOG = """\b
Examples:
  pads regress                                   # every study under studies/ with expectations
  pads regress studies/budget studies/simulate/table_3_7
  pads regress --junit regress.xml               # for CI
  pads regress --update-baselines                # accept the current values, after review
"""
EXIT_REGRESSION = 1


@click.command(epilog=EPILOG)
@click.argument("paths", nargs=-1, metavar="[PATH ...]", shell_complete=completion.study)
@click.option(
    "--junit",
    "junit_path",
    metavar="FILE",
    help="Also write a JUnit XML report (replaced if it is a regular file; never "
    "inside the study database).",
)
@click.option(
    "--update-baselines",
    is_flag=True,
    help="Accept the current values as the baselines (studies/baselines/).",
)
@click.option("--save", is_flag=True, help="Save the regression runs in the study database.")
@db_option("Study database folder, with --save [default: ./pads-results].")
@click.option(
    "--format", "fmt", type=click.Choice(("table", "json")), default="table", show_default=True
)
def command(paths, junit_path, update_baselines, save, db, fmt):
    """Run every study that has an expectations: section and check each named result
    against its reference: the report's value, an accepted baseline (studies/baselines/) or
    a ratio to another study, within an absolute or relative tolerance.  Prints one line
    per result and exits 1 on any regression."""
    if junit_path:  # refused before the studies run, not after
        check_output(junit_path, force=True, db=resolve_db(db))
    with progress_bar("regress") as bar:
        outcome = regress(
            paths,
            update_baselines=update_baselines,
            db=resolve_db(db) if save else None,
            progress=None if fmt == "json" else bar,
        )
    if junit_path:
        write_output(
            junit_path, junit_xml(outcome.checks, outcome.elapsed_s), force=True, db=resolve_db(db)
        )
    failed = outcome.failed
    if fmt == "json":
        emit_json(
            {
                "checks": [c.__dict__ for c in outcome.checks],
                "failed": len(failed),
                "passed": len(outcome.checks) - len(failed),
                "studies": outcome.studies,
                "elapsed_s": outcome.elapsed_s,
            }
        )
    else:
        for c in outcome.checks:
            echo(c.line())
        click.echo(
            f"\n{len(outcome.checks) - len(failed)} passed, {len(failed)} failed "
            f"({outcome.studies} studies, {outcome.elapsed_s:.1f} s)"
        )
    if failed:
        sys.exit(EXIT_REGRESSION)
