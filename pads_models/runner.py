"""Running a study: one path from a validated study to its typed result, in memory or saved
in the study database, shared by the API, the commands, sweeps, ``pads regress`` and
``pads plot``.

``run_study`` computes a study of any kind (``Kind.run``) into a sink: a ``MemorySink`` (the
result keeps its tables) or a run of the database being written, which becomes visible only
when complete.  ``run_sweep`` runs a sweep's cases on an executor, saving each case as it
completes, so an interrupted sweep keeps its finished cases and a re-run resumes.
"""

from __future__ import annotations

import json
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from pads_models import __version__, notices
from pads_models.errors import EnvironmentRefused, PadsError
from pads_models.execution import IN_PROCESS, Execution, imap_chunks
from pads_models.kinds import KINDS
from pads_models.results import Result, to_jsonable

if TYPE_CHECKING:
    from pads_models.study.loader import Study


def check_options(kind: str, options: dict) -> None:
    allowed = KINDS[kind].options
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise PadsError(
            f"unknown option '{unknown[0]}' for a {kind} study (options: "
            f"{', '.join(allowed) or 'none'})"
        )


def recorded_options(options: dict) -> dict:
    """The run options as the manifest records them (plain JSON)."""
    return json.loads(json.dumps(to_jsonable(options)))


def recorded_system(study: Study) -> dict:
    """The study's system as the manifest records it: ``{"system": {"source", "title",
    "sha256", "values"}}`` (``values`` the resolved system document, as written), or {}."""
    system = study.system
    if system is None:
        return {}
    title = system.document.get("title", "")
    values = {k: v for k, v in system.document.items() if k not in ("schema", "title")}
    source = system.source
    if not source.startswith("builtin:") and source != "(recorded)":
        source = str(Path(source).resolve())  # as the manifest records the study's file
    return {
        "system": {
            "source": source,
            "title": title,
            "sha256": system.sha256,
            "values": json.loads(json.dumps(values, default=str)),
        }
    }


def run_study(
    study: Study,
    *,
    db: Path | str | None = None,
    execution: Execution = IN_PROCESS,
    progress: Callable[[int, int], None] | None = None,
    command: list[str] | None = None,
    extra: dict | None = None,
    **options,
) -> Result:
    """Compute one study (no sweep) and, with ``db``, save it as a run (``result.run_id``).
    The database folder is checked before anything is computed."""
    from pads_models.db.store import MemorySink, RunWriter, resolve_db

    kind = KINDS[study.kind]
    check_options(study.kind, options)
    if db is None:
        sink = MemorySink(study.kind)
        result = kind.run(study, sink, execution=execution, progress=progress, **options)
        result.sink = sink
        return result
    with (
        refused_writes(db),
        RunWriter(resolve_db(db), study.kind, study, command or ["pads-api"]) as writer,
    ):
        result = kind.run(study, writer, execution=execution, progress=progress, **options)
        writer.seed = getattr(result, "seed", None)
        writer.summary = result.summary()
        writer.extra = {
            "options": recorded_options(options),
            **recorded_system(study),
            **(extra or {}),
        }
        writer.write_json("result.json", result.to_dict())
        final = writer.commit()
    result.run_id = writer.run_id
    result.sink = final
    return result


@contextmanager
def refused_writes(db):
    """A disk that refuses the run's files (full, a file too large, read-only, another
    filesystem) is one line naming the path and the cause; the run writer has already
    thrown the partial run away."""
    try:
        yield
    except OSError as exc:
        where = exc.filename or db
        raise EnvironmentRefused(f"{where}: cannot write the run: {exc.strerror or exc}") from None


# --------------------------------------------------------------------------- sweeps


@dataclass
class SweepCaseResult:
    case: str
    overrides: list[str]
    run_id: str | None
    status: str  # "ran" or "skipped" (complete already)
    summary: dict
    result: Result | None = field(default=None, repr=False)


@dataclass
class SweepResult(Result):
    """The cases of a sweep, one run each."""

    kind = "sweep"

    sweep_id: str
    study: str
    study_kind: str
    cases: list[SweepCaseResult]

    @property
    def ran(self) -> int:
        return sum(c.status == "ran" for c in self.cases)

    @property
    def skipped(self) -> int:
        return sum(c.status == "skipped" for c in self.cases)

    def to_dict(self) -> dict:
        return {
            "sweep_id": self.sweep_id,
            "study": self.study,
            "kind": self.study_kind,
            "cases": [
                {
                    "case": c.case,
                    "overrides": c.overrides,
                    "run_id": c.run_id,
                    "status": c.status,
                    "summary": to_jsonable(c.summary),
                }
                for c in self.cases
            ],
            "ran": self.ran,
            "skipped": self.skipped,
        }

    def summary(self) -> dict:
        return {"cases": len(self.cases), "ran": self.ran, "skipped": self.skipped}

    def text(self, fmt: str = "table") -> str:
        from pads_models.render.tables import text_table

        keys = list(
            dict.fromkeys(
                k
                for c in self.cases
                for k, v in c.summary.items()
                if isinstance(v, (int, float, str, bool)) or v is None
            )
        )

        def cell(v):
            return "" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v)

        rows = [
            [c.case, c.status, c.run_id or "(not saved)"] + [cell(c.summary.get(k)) for k in keys]
            for c in self.cases
        ]
        head = (
            f"sweep {self.sweep_id} of {self.study}: {len(self.cases)} cases, "
            f"{self.ran} run, {self.skipped} skipped (already complete)"
        )
        return (
            head
            + "\n\n"
            + text_table(["case", "status", "run_id"] + keys, rows, "lll" + "r" * len(keys))
        )


def compute_case(task: tuple) -> dict:
    """One sweep case, where an executor puts it: the case's validated study (it pickles)
    computed; with ``save`` its files come back as bytes (the client writes the run, so
    workers need no access to the study database), otherwise the result."""
    from pads_models.db.store import RunFiles

    study, options, save = task
    if not save:
        result = run_study(study, **options)
        return {"result": result, "summary": result.summary()}
    with tempfile.TemporaryDirectory() as scratch:
        files = RunFiles(Path(scratch), study.kind)
        result = KINDS[study.kind].run(study, files, **options)
        contents = files.contents()
    return {
        "doc": result.to_dict(),
        "summary": result.summary(),
        "files": contents,
        "seed": getattr(result, "seed", None),
    }


class CompleteRuns:
    """The complete runs of this version of pads with these options, by study sha256: those
    of the database (none with ``rerun``), then those that other processes save while this
    one runs (``refresh`` reads only the run folders it has not seen)."""

    def __init__(self, db: Path, kind: str, options: dict, rerun: bool):
        from pads_models.db.store import list_runs

        self.db, self.kind, self.options = db, kind, recorded_options(options)
        self.by_sha: dict = {}
        entries = list_runs(db)
        self.seen = {e.run_id for e in entries}
        for e in [] if rerun else reversed(entries):  # the newest wins
            self._add(e)

    def _add(self, e) -> None:
        m = e.manifest or {}
        if (
            e.usable
            and m.get("status") == "complete"
            and m.get("kind") == self.kind
            and m.get("package_version") == __version__
            and (m.get("options") or {}) == self.options
        ):
            self.by_sha[m["study_sha256"]] = e

    def refresh(self) -> None:
        from pads_models.db.store import read_manifest

        runs = self.db / "runs"
        names = (
            sorted({d.name for d in runs.iterdir() if d.is_dir()} - self.seen)
            if runs.is_dir()
            else []
        )
        for name in names:
            self._add(read_manifest(runs / name))
        self.seen.update(names)

    def lock_key(self, study: Study) -> str:
        """The sha256 naming the lock of a case: the run it would be, whatever the sweep."""
        import hashlib

        text = json.dumps([self.kind, study.sha256, __version__, self.options], sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()


def run_sweep(
    study: Study,
    *,
    db=None,
    rerun: bool = False,
    execution: Execution = IN_PROCESS,
    progress: Callable[[int, int], None] | None = None,
    command: list[str] | None = None,
    extra: dict | None = None,
    **options,
) -> SweepResult:
    """Run (or skip) every case of a sweep study, one case per executor task (each runs
    its own Monte Carlo in its worker).  With ``db`` each case is saved as soon as it
    completes, and a case whose resolved study already has a complete run with the same
    options is skipped unless ``rerun``.  Each case is computed under its lock
    (``CaseLock``), so the same sweep started twice at once saves every case once: a case
    another process is computing is waited for after this one's own cases, then skipped
    if that process saved it, or computed if it died first."""
    from pads_models.db.store import CaseLock, resolve_db

    check_options(study.kind, options)
    cases = list(enumerate(study.sweep.cases))
    if db is None:
        work = _SweepWork(study, None, execution, options, command, extra, progress, len(cases))
        work.compute(cases)
        return work.result({})
    db = resolve_db(db)
    complete = CompleteRuns(db, study.kind, options, rerun)
    locks = {i: CaseLock(db, complete.lock_key(c.study)) for i, c in cases}
    try:
        mine, theirs = [], []
        for i, case in cases:
            if case.study.sha256 not in complete.by_sha:
                (mine if locks[i].acquire(wait=False) else theirs).append((i, case))
        complete.refresh()  # saved by a process that released its lock just now
        work = _SweepWork(
            study, db, execution, options, command, extra, progress, len(mine) + len(theirs), locks
        )
        work.skip([(i, c) for i, c in mine if c.study.sha256 in complete.by_sha])
        work.compute([(i, c) for i, c in mine if c.study.sha256 not in complete.by_sha])
        waiting = [i for i, c in theirs if c.study.sha256 not in complete.by_sha]
        if waiting:
            pids = ", ".join(sorted({locks[i].holder() for i in waiting} - {""}))
            notices.notify(
                f"{len(waiting)} case(s) of sweep {study.sweep.id} are being "
                f"computed by another pads{f' (pid {pids})' if pids else ''}; "
                "waiting for them"
            )
        for i, case in theirs:
            if case.study.sha256 not in complete.by_sha:
                locks[i].acquire(wait=True)
                complete.refresh()
            if case.study.sha256 in complete.by_sha:
                work.skip([(i, case)])
            else:  # its holder died before saving it
                work.compute([(i, case)])
    finally:
        for lock in locks.values():
            lock.release()
    return work.result(complete.by_sha)


@dataclass
class _SweepWork:
    """The cases of one sweep being computed (and, with ``db``, saved under their
    ``locks``), counted for ``progress``."""

    study: Study
    db: Path | None
    execution: Execution
    options: dict
    command: list[str] | None
    extra: dict | None
    progress: Callable[[int, int], None] | None
    total: int
    locks: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    finished: int = 0

    def compute(self, cases: list) -> None:
        """Compute ``cases`` on the executor, saving each as it arrives (then releasing
        its lock)."""
        from pads_models.db.store import RunWriter

        sweep, save = self.study.sweep, self.db is not None
        tasks = [(c.study, self.options, save) for _, c in cases]
        for (index, case), r in zip(
            cases, imap_chunks(compute_case, tasks, self.execution), strict=True
        ):
            run_id = None
            if save:
                with (
                    refused_writes(self.db),
                    RunWriter(
                        self.db, self.study.kind, case.study, self.command or ["pads-api"]
                    ) as writer,
                ):
                    writer.seed = r["seed"]
                    writer.summary = dict(r["summary"])
                    writer.extra = {
                        "options": recorded_options(self.options),
                        **recorded_system(case.study),
                        "sweep": {
                            "id": sweep.id,
                            "case": case.name,
                            "index": index,
                            "of": len(sweep.cases),
                        },
                        **(self.extra or {}),
                    }
                    for name, data in r["files"].items():
                        writer.path(name).write_bytes(data)
                    writer.write_json("result.json", r["doc"])
                    writer.commit()
                run_id = writer.run_id
                self.locks[index].release()
            self.results[index] = SweepCaseResult(
                case.name, list(case.overrides), run_id, "ran", r["summary"], r.get("result")
            )
            self._tick()

    def skip(self, cases: list) -> None:
        """Cases another process saved meanwhile (their locks released)."""
        for index, _ in cases:
            self.locks[index].release()
            self._tick()

    def _tick(self) -> None:
        self.finished += 1
        if self.progress:
            self.progress(self.finished, self.total)

    def result(self, complete: dict) -> SweepResult:
        """Every case: computed here, or skipped as the complete run of its study."""
        cases = []
        for index, case in enumerate(self.study.sweep.cases):
            if index not in self.results:
                previous = complete[case.study.sha256]
                self.results[index] = SweepCaseResult(
                    case.name,
                    list(case.overrides),
                    previous.run_id,
                    "skipped",
                    previous.manifest.get("summary", {}),
                )
            cases.append(self.results[index])
        return SweepResult(self.study.sweep.id, self.study.name, self.study.kind, cases)
