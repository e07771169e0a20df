"""The public API (``import pads_models as pads``): load a study, run it, read the study
database.  The command line is a face over these functions.

    study = pads.load_study("builtin:simulate/geo_baseline", overrides={"run.runs": 50})
    result = pads.run(study, workers=2)
    result.to_dict()      # what `pads simulate --format json` prints, less run_id
    result.tables()       # {name: pandas.DataFrame}
    result.figure()       # the Figure 3-2 plot (matplotlib)
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from pads_models.errors import PadsError
from pads_models.execution import Execution
from pads_models.results import Result
from pads_models.study.loader import Study
from pads_models.units import clip

if TYPE_CHECKING:
    from pads_models.database import Database


def load_study(
    source, overrides=None, *, kind: str | None = None, folder=None, system=None
) -> Study:
    """A validated study.  ``source`` is a path to a study file, a built-in study
    (``"builtin:budget/pads_baseline"``; ``builtin_studies()`` lists them), a mapping, or
    YAML text.  ``overrides`` sets keys or parameters by name: ``{"run.runs": 50,
    "update_interval": "10 min"}`` (or ``NAME=VALUE`` texts, as ``--set`` takes); a message
    about one names it as ``overrides['run.runs']``.  ``kind`` refuses a study of another
    kind.  Relative paths inside a study (a catalogue, a TLE file) resolve against the study
    file's folder (``folder`` for a mapping or text).  The ``sweep:`` and ``expectations:``
    sections are parsed and checked too.  A mapping is held to the limits of a study file
    (depth, size, no cycles).  ``system`` (a ``pads-system/1`` file or ``builtin:NAME``)
    replaces the study's ``system:`` (docs/systems.md)."""
    from pads_models.study.loader import load_study as load

    return with_sections(load(source, kind, overrides, folder, system=system))


def override(study: Study, overrides) -> Study:
    """The study with more overrides (``{name: value}`` or ``NAME=VALUE`` texts)."""
    if not isinstance(study, Study):
        raise PadsError(f"study: expected a Study (from load_study), got {clip(repr(study))}")
    return with_sections(study.with_overrides(overrides, origin="overrides"))


def with_sections(study: Study) -> Study:
    """Parse a study's ``sweep:`` and ``expectations:`` sections (every sweep case validated)."""
    sections = study.sections
    expectations = sweep = None
    if "expectations" in sections:
        from pads_models.study.expectations import parse_expectations

        expectations = parse_expectations(study.file, study.lines, sections["expectations"])
    if "sweep" in sections:
        from pads_models.study.sweep import parse_sweep

        sweep = parse_sweep(study, sections["sweep"])
    return replace(study, sweep=sweep, expectations=expectations)


def run(
    study,
    *,
    db: str | Path | Database | None = None,
    executor: str = "local",
    workers: int = 1,
    scheduler: str | None = None,
    map: Callable | None = None,
    rerun: bool = False,
    progress: Callable[[int, int], None] | None = None,
    **options,
) -> Result:
    """Run a study of any kind (a ``Study``, or anything ``load_study`` takes) and return its
    typed result; a study with a ``sweep:`` returns a ``SweepResult`` of its cases.

    ``db`` saves the run in that study database (a folder, or ``open_database(...)``;
    ``result.run_id``); without it nothing is written.  ``executor`` / ``workers`` /
    ``scheduler`` say where Monte Carlo chunks and sweep cases run (``local``, ``dask``,
    ``dask-local``), or ``map(fn, chunks)`` any map that returns results in order.
    ``progress(done, total)`` is called as work completes.
    ``options`` are the kind's (``pads_models.kinds.KINDS[kind].options``): ``as_reported``,
    ``sweep_spec``, ``top`` for a budget, ``select`` for availability, ``analyses`` and
    ``gimbal`` for a servo study, ``check_mc`` for a covariance analysis, ``analysis`` for a
    flight-software study."""
    from pads_models import runner

    db = _database_path(db)
    for name, value in (("map", map), ("progress", progress)):
        if value is not None and not callable(value):
            raise PadsError(f"{name}: expected a function, got {clip(repr(value))}")
    if not isinstance(study, Study):
        study = load_study(study)
    execution = Execution(executor, workers, scheduler, map)
    if study.sweep is not None:
        return runner.run_sweep(
            study, db=db, rerun=rerun, execution=execution, progress=progress, **options
        )
    return runner.run_study(study, db=db, execution=execution, progress=progress, **options)


def open_database(path: str | Path | None = None) -> Database:
    """The study database at ``path`` (default: ``$PADS_DB`` or ``./pads-results``), for
    reading: ``runs()`` as a DataFrame, ``run(run_id)`` with its tables, ``query(sql)``."""
    from pads_models.database import Database

    if path is not None and not isinstance(path, (str, os.PathLike)):
        raise PadsError(f"path: expected the folder of a study database, got {clip(repr(path))}")
    return Database(path)


def _database_path(db) -> str | Path | None:
    """``run``'s ``db``: a folder, or an open ``Database``."""
    if db is None or isinstance(db, (str, os.PathLike)):
        return db
    from pads_models.database import Database

    if isinstance(db, Database):
        return db.path
    raise PadsError(
        f"db: expected the folder of a study database or open_database(...), got {clip(repr(db))}"
    )


__all__ = [
    "PadsError",
    "Result",
    "Study",
    "load_study",
    "open_database",
    "override",
    "run",
    "with_sections",
]
