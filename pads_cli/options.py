"""Options shared by the study commands: ``--set``, ``--system``, ``--format``, ``--db``,
``--no-save``, and, where work can be spread, ``--executor``, ``--workers``,
``--scheduler``, ``--rerun``."""

from __future__ import annotations

import functools
import sys
from typing import TYPE_CHECKING

import click

from pads_models.errors import PadsError, StudyError
from pads_models.execution import EXECUTORS, Execution

from . import startup

if TYPE_CHECKING:
    from pads_models.study.loader import Study

DB_HELP = "Study database folder [default: ./pads-results]."


def db_option(help_text: str = DB_HELP):
    """--db PATH (or $PADS_DB)."""
    return click.option("--db", metavar="PATH", envvar="PADS_DB", show_envvar=True, help=help_text)


def load(
    study_file: str | None, default: str, kind: str, pairs=(), overrides=(), system=None
) -> Study:
    """The study a command runs (``default``, a built-in study, without a file), on the
    --system ``system`` if given, with the command-line options as overrides (``pairs``:
    (option as typed, NAME=VALUE)) and then the --set overrides, recorded with the run; an
    error in a value that came from an option names the option."""
    from pathlib import Path

    from pads_models.api import with_sections
    from pads_models.study.loader import load_study

    source = (
        default
        if not study_file
        else study_file
        if study_file.startswith("builtin:")
        else Path(study_file)
    )  # a path as typed, never YAML text
    try:
        study = load_study(source, kind, system=system, system_origin="--system")
        return apply(with_sections(study), pairs, overrides)
    finally:
        startup.ready()


def apply(study: Study, pairs=(), overrides=()) -> Study:
    """``study`` with command-line options (``pairs``) and --set overrides (see ``load``)."""
    from pads_models.api import with_sections

    if not pairs and not overrides:
        return study
    for option, text in pairs:
        if text.partition("=")[2].strip() in ("", "null", "Null", "NULL", "~"):
            raise PadsError(f"{option}: expected a value")
    try:
        texts = [text for _, text in pairs] + list(overrides)
        return with_sections(study.with_overrides(texts, origin="--set"))
    except StudyError as exc:
        for option, text in pairs:
            suffix = f" (from --set {text})"
            if exc.detail.endswith(suffix):
                raise PadsError(f"{option}: {exc.detail[: -len(suffix)]}") from None
        detail = exc.detail
        for option, text in pairs:  # one of several origins
            detail = detail.replace(f"--set {text}", option)
        raise StudyError(exc.file, detail, exc.path, exc.line) from None


def study_options(formats: tuple[str, ...]):
    """--set, --system, --format, --db and --no-save, in that order in --help."""

    def decorate(f):
        f = click.option(
            "--no-save", is_flag=True, help="Do not save the run in the study database."
        )(f)
        f = db_option()(f)
        f = click.option(
            "--format",
            "fmt",
            type=click.Choice(formats),
            default=formats[0],
            show_default=True,
            help="Output format (json: one object on stdout).",
        )(f)
        f = click.option(
            "--system",
            metavar="FILE|builtin:NAME",
            help="The hardware: a pads-system/1 file (docs/systems.md) in place of the "
            "study's system:; recorded with the run.",
        )(f)
        f = click.option(
            "--set",
            "overrides",
            multiple=True,
            metavar="NAME=VALUE",
            help="Override a parameter or a dotted key path of the study "
            "(repeatable); recorded with the run.",
        )(f)
        return f

    return decorate


def execution_options(f=None, *, sweeps_only: bool = False):
    """--executor, --workers, --scheduler (how to run, never what) and --rerun (sweeps).
    The command receives the first three as one checked ``execution`` argument.  With
    ``sweeps_only`` (a kind whose single run is one computation) the help says they spread
    the cases of a sweep."""
    if f is None:
        return lambda g: execution_options(g, sweeps_only=sweeps_only)
    what = "sweep cases" if sweeps_only else "Monte Carlo chunks and sweep cases"
    note = " (a study with a sweep: section)" if sweeps_only else ""

    @functools.wraps(f)
    def command(*args, executor, workers, scheduler, **kwargs):
        return f(*args, execution=Execution.from_options(executor, workers, scheduler), **kwargs)

    command = click.option(
        "--rerun", is_flag=True, help="With a sweep: run again the cases already complete."
    )(command)
    command = click.option(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler of --executor dask, e.g. tcp://10.0.0.5:8786.",
    )(command)
    command = click.option(
        "--workers",
        type=click.IntRange(1, 256),
        default=1,
        show_default=True,
        help=f"Worker processes of local and dask-local, for {what}{note} (results are "
        "identical for any number).",
    )(command)
    command = click.option(
        "--executor",
        type=click.Choice(EXECUTORS),
        default="local",
        show_default=True,
        help=f"Where {what} run{note}: local (this process or a process pool), dask (the "
        "cluster at --scheduler) or dask-local (a Dask cluster started on this "
        "machine; docs/cluster.md).",
    )(command)
    return command


def cache_option(f):
    """--no-cache: the command reads nothing from the user's cache folder and writes nothing
    to it (``pads_models.cache.disabled``, as PADS_NO_CACHE=1; the run records it)."""

    @functools.wraps(f)
    def command(*args, no_cache, **kwargs):
        from pads_models import cache

        if not no_cache:
            return f(*args, **kwargs)
        with cache.disabled():
            return f(*args, **kwargs)

    return click.option(
        "--no-cache",
        is_flag=True,
        help="Use nothing from pads' cache folder and store nothing there: a cached result "
        "(the budget's Computation row) is computed again, numba's kernels are compiled "
        "in memory (also: PADS_NO_CACHE=1).",
    )(command)


def command_line() -> list[str]:
    """The command as typed, recorded in a run's manifest."""
    return ["pads", *sys.argv[1:]]
