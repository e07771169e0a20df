"""Running a study from a command and showing its result: the one path every study command
takes (the library computes and saves; this prints)."""

from __future__ import annotations

import sys

from pads_models import cache
from pads_models.db.store import resolve_db
from pads_models.execution import IN_PROCESS

from .options import command_line
from .output import echo, emit_json, progress_bar, saved_note


def run(
    study,
    *,
    db,
    no_save: bool,
    execution=IN_PROCESS,
    rerun: bool = False,
    label: str = "pads",
    **options,
):
    """The study computed (a sweep: every case), saved unless ``no_save``, with a progress
    bar on stderr when it is a terminal."""
    from pads_models import runner

    target = None if no_save else resolve_db(db)
    extra = {"execution": execution.record(), "cache": cache.record()}
    with progress_bar(f"sweep {study.sweep.id}" if study.sweep is not None else label) as bar:
        if study.sweep is not None:
            return runner.run_sweep(
                study,
                db=target,
                rerun=rerun,
                execution=execution,
                progress=bar,
                command=command_line(),
                extra=extra,
                **options,
            )
        return runner.run_study(
            study,
            db=target,
            execution=execution,
            progress=bar,
            command=command_line(),
            extra=extra,
            **options,
        )


def show(result, fmt: str, **text_options) -> None:
    """JSON (one object, with the run id) or the result's text (``printable``), then where
    it was saved."""
    from pads_models.runner import SweepResult

    if fmt == "json":
        doc = result.to_dict()
        emit_json(doc if isinstance(result, SweepResult) else {**doc, "run_id": result.run_id})
    else:
        echo(result.text() if isinstance(result, SweepResult) else result.text(fmt, **text_options))
    if not isinstance(result, SweepResult):
        saved_note(result.run_id)


EXIT_NOT_MET = 1


def exit_if_not_met(result, strict: bool) -> None:
    """With --strict: exit 1 when a requirement the study states is not met (in any case
    of a sweep)."""
    from pads_models.runner import SweepResult

    if not strict:
        return
    summaries = (
        [c.summary for c in result.cases] if isinstance(result, SweepResult) else [result.summary()]
    )
    if any(s.get("requirements_met") is False for s in summaries):
        sys.exit(EXIT_NOT_MET)
