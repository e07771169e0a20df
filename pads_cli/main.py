"""The ``pads`` command: a click group whose subcommands are imported only when used, so
``pads --help`` and ``pads budget`` start fast."""

from __future__ import annotations

import importlib
import signal

import click

from pads_models import __version__
from pads_models.errors import PadsError

from . import startup
from .errors import CommandError

# the tools over the study database: name -> (module, one-line help); a study kind's command
# is pads_cli.commands.<kind identifier> (its `command`), listed from the registry of kinds
TOOLS = {
    "runs": (
        "pads_cli.commands.runs",
        "List, show, remove and clean up runs in the study database.",
    ),
    "compare": (
        "pads_cli.commands.compare",
        "Runs side by side: results, study differences, overlay plot.",
    ),
    "plot": ("pads_cli.commands.plot", "Regenerate a run's figures."),
    "report": ("pads_cli.commands.report", "A study report of runs: one self-contained HTML page."),
    "regress": (
        "pads_cli.commands.regress",
        "Check the studies' expected results (report values, baselines); CI gate.",
    ),
    "query": (
        "pads_cli.commands.query",
        "SQL over the study database's runs and tables (DuckDB, read-only).",
    ),
    "export": (
        "pads_cli.commands.export",
        "A run for other tools: attitude as a CCSDS AEM, tables as CSV or Parquet.",
    ),
    "studies": (
        "pads_cli.commands.studies",
        "The built-in studies (builtin:NAME): list them, show one, copy one to edit.",
    ),
}


def commands() -> dict[str, tuple[str, str]]:
    """Every subcommand: name -> (module, one-line help)."""
    from pads_models.kinds import KINDS

    return {
        **{k.command: (f"pads_cli.commands.{k.identifier}", k.help) for k in KINDS.values()},
        **TOOLS,
    }


class LazyGroup(click.Group):
    def list_commands(self, ctx):
        return list(commands())

    def get_command(self, ctx, name):
        found = commands().get(name)
        if name in TOOLS:  # reads no study: its start-up is over here
            startup.ready()
        return importlib.import_module(found[0]).command if found else None

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except PadsError as exc:
            raise CommandError(exc) from None

    def format_commands(self, ctx, formatter):
        with formatter.section("Commands"):
            formatter.write_dl([(name, text) for name, (_, text) in commands().items()])


@click.group(
    cls=LazyGroup,
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
)
@click.version_option(__version__, prog_name="pads")
def cli():
    """pads: mission analysis for precision spacecraft attitude determination.

    Reproduces and extends the NASA/TRW Precision Attitude Determination System (PADS)
    report: error budgets, star availability, gimbal servo design, closed-loop simulation,
    linear covariance analysis and the flight computer's sizing and arithmetic, driven by
    declarative YAML study files.  Every run is saved in the study database (./pads-results,
    --db PATH or $PADS_DB); export, report and query read it.

    \b
    Examples:
      pads budget                              # Tables 3-1 to 3-4 from the built-in baseline
      pads budget --set update_interval="10 min"
      pads studies list                        # the built-in studies, run as builtin:NAME
      pads runs list
    """


def _terminate(signum, frame):
    """SIGTERM unwinds like Ctrl-C, so a run being written is removed, not left half done."""
    raise SystemExit(128 + signum)


def _notice(message: str) -> None:
    from pads_models.render.tables import printable

    click.echo(f"pads: {printable(message)}", err=True)


def main():
    from pads_models import notices

    startup.pause()  # until the study is read (pads_cli.startup)
    signal.signal(signal.SIGTERM, _terminate)
    notices.handler = _notice
    cli(prog_name="pads")
