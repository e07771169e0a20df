"""``pads studies``: the built-in studies (``builtin:NAME``): list them, show one, copy one to
edit or to build on (``pads_models.study.builtin``)."""

from __future__ import annotations

import click

from pads_models.db.store import resolve_db
from pads_models.kinds import KINDS
from pads_models.render.tables import text_table
from pads_models.study import builtin

from .. import completion
from ..output import emit_json

FORMAT = click.option(
    "--format",
    "fmt",
    type=click.Choice(("table", "json")),
    default="table",
    show_default=True,
    help="Output format (json: one object on stdout).",
)


@click.group(
    epilog="\b\nExamples:\n  pads studies list\n  pads studies list --kind budget\n"
    "  pads studies show budget/pads_photon_nea\n"
    "  pads studies copy simulate/geo_baseline my_geo.yaml\n"
    "  pads simulate my_geo.yaml --runs 20"
)
def studies():
    """The studies shipped with pads, each run by its name from any folder (pads budget
    builtin:budget/pads_photon_nea) or built on (base: builtin:simulate/geo_baseline in a
    study file of yours)."""


@studies.command(
    "list",
    epilog="\b\nExamples:\n  pads studies list\n"
    "  pads studies list --kind simulation --format json\n"
    "  pads studies list --kind system",
)
@click.option(
    "--kind",
    type=click.Choice((*KINDS, "system")),
    help="Only studies of this kind (system: only the built-in systems).",
)
@FORMAT
def list_command(kind, fmt):
    """List the built-in studies and, after them, the built-in systems they read (kind
    system; give one as --system builtin:NAME): name (builtin:NAME), kind and title."""
    found = [s for s in builtin.builtin_studies() if kind in (None, s.kind)]
    systems = [] if kind not in (None, "system") else builtin.builtin_systems()
    if fmt == "json":
        emit_json({"studies": [_entry(s) for s in found], "systems": [_entry(s) for s in systems]})
        return
    rows = [[s.name, s.kind, s.title] for s in (*found, *systems)]
    click.echo(text_table(["name", "kind", "title"], rows, "lll"))


def _entry(study: builtin.BuiltinStudy) -> dict:
    return {
        "name": study.name,
        "builtin": builtin.BUILTIN_PREFIX + study.name,
        "kind": study.kind,
        "title": study.title,
    }


@studies.command(
    "show",
    epilog="\b\nExamples:\n  pads studies show budget/pads_baseline\n"
    "  pads studies show builtin:simulate/table_3_7/update_2min\n"
    "  pads studies show servo/pads_sta --format json",
)
@click.argument("name", shell_complete=completion.builtin_name)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(("yaml", "json")),
    default="yaml",
    show_default=True,
    help="Output format (json: name, kind, title and the YAML).",
)
def show_command(name, fmt):
    """Print a built-in study's YAML as pads studies copy writes it: a study it builds on
    (base:, ratio_to:) named builtin:NAME, every other line as shipped, so the line numbers
    of a message about builtin:NAME are the lines shown.  NAME may also be a data file
    shipped beside the studies (availability/iss_2008.tle)."""
    text = builtin.builtin_text(name)
    if fmt == "json":
        path = builtin.builtin_file(name)
        info = builtin.describe(name) if path.suffix == ".yaml" else None
        emit_json(
            {
                "name": builtin.builtin_name(path),
                "kind": info and info.kind,
                "title": info and info.title,
                "yaml": text,
            }
        )
        return
    click.echo(text, nl=not text.endswith("\n"))


@studies.command(
    "copy",
    epilog="\b\nExamples:\n"
    "  pads studies copy budget/pads_photon_nea\n"
    "  pads studies copy simulate/table_3_7/update_2min my_case.yaml\n"
    "  pads studies copy availability/tle_iss tle_study.yaml --force",
)
@click.argument("name", shell_complete=completion.builtin_name)
@click.argument("dest", required=False, metavar="[DEST]", type=click.Path())
@click.option("--force", is_flag=True, help="Replace DEST if it is an existing file.")
def copy_command(name, dest, force):
    """Write a built-in study to DEST (a file, or a folder to put it in; default: its own
    file name here), to edit and run as your own: the studies it builds on are named
    builtin:NAME, so it runs from any folder.  An existing file is replaced only with
    --force; a folder, a link or a device never.  Prints the path written; a data file the
    study reads beside it (a TLE) is named on stderr, to copy too."""
    written = builtin.copy_builtin(name, dest, force=force, db=resolve_db(None))
    click.echo(str(written))
    for other in builtin.companions(name):
        click.echo(
            f"pads: it reads {other.rsplit('/', 1)[-1]} beside it: pads studies copy {other}",
            err=True,
        )


command = studies
