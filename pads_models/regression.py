"""Regression of studies (``pads regress``): every study with an ``expectations:`` section
is computed (with its ``set:`` overrides and ``options:``) and each named result checked
against the report's value, an accepted baseline or a ratio to another study
(``pads_models.study.expectations``).  Each (study, overrides, options) is computed once."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from pads_models import __version__
from pads_models.errors import PadsError, StudyError
from pads_models.results import lookup
from pads_models.study.builtin import BUILTIN_PREFIX, STUDIES, builtin_study, missing_hint, shown
from pads_models.study.expectations import (
    Check,
    baseline_file,
    check_metric,
    read_baseline,
    write_baseline,
)


def study_files(paths=()) -> list[Path]:
    """The .yaml files under the given paths (default: the built-in studies; ``builtin:NAME``
    a built-in study or folder) that have expectations (a file named explicitly is always
    taken)."""
    roots = [_root(str(p)) for p in paths] or [STUDIES]
    files = []
    for root in roots:
        if not root.exists():
            raise PadsError(f"{root}: no such file or folder{missing_hint(root)}")
        candidates = [root] if root.is_file() else sorted(root.rglob("*.yaml"))
        for f in candidates:
            if root.is_file() or "expectations:" in f.read_text(errors="replace"):
                files.append(f)
    return files


def _root(path: str) -> Path:
    """A path of ``pads regress``: ``builtin:`` names a built-in study or folder of them."""
    if not path.startswith(BUILTIN_PREFIX):
        return Path(path)
    name = path[len(BUILTIN_PREFIX) :].strip().strip("/")
    if name and ".." not in Path(name).parts and (STUDIES / name).is_dir():
        return STUDIES / name
    return builtin_study(name)


def _ratio_file(path: Path, ratio_to: str) -> Path:
    """The study a ``ratio_to:`` names: beside ``path``, or ``builtin:NAME``."""
    if not ratio_to.startswith(BUILTIN_PREFIX):
        return path.parent / ratio_to
    try:
        return builtin_study(ratio_to)
    except PadsError as exc:
        raise StudyError(ratio_to, exc.message.partition(": ")[2]) from None


class Runs:
    """Computes each (study file, overrides, options) once per regression run; with ``db``
    the runs are saved there."""

    def __init__(self, db=None):
        self.db, self.cache = db, {}

    def result(self, path: Path, overrides: list[str], options: dict) -> dict:
        from pads_models import api, runner
        from pads_models.study.loader import load_study

        key = (str(path.resolve()), tuple(overrides), repr(sorted(options.items())))
        if key not in self.cache:
            study = api.with_sections(
                load_study(shown(path), overrides=overrides, origin="expectations.set")
            )
            try:
                runner.check_options(study.kind, options)
            except PadsError as exc:
                raise StudyError(shown(path), str(exc), "expectations.options") from None
            result = runner.run_study(study, db=self.db, extra={"regress": True}, **options)
            self.cache[key] = result.to_dict()
        return self.cache[key]


def check_study(runs: Runs, path: Path, update_baselines: bool = False) -> list[Check]:
    """Every expectation of one study file, checked (baselines accepted first with
    ``update_baselines``)."""
    from pads_models import api

    label = shown(path)
    study = api.load_study(label)
    spec = study.expectations
    if spec is None:
        raise StudyError(label, "no expectations: section to check", "expectations")
    if study.sweep is not None:
        raise StudyError(
            label, "expectations apply to a single study, not to a sweep", "expectations"
        )
    doc = runs.result(path, spec.set, spec.options)
    base_path = (
        baseline_file(path, STUDIES)
        if path.resolve().is_relative_to(STUDIES.resolve())
        else path.with_suffix(".baseline.json")
    )
    baseline = read_baseline(base_path)
    sha = study.with_overrides(spec.set).sha256
    if update_baselines and any(m.baseline for m in spec.metrics):
        from pads_models.db.store import utc_now

        values = {m.path: lookup(doc, m.path) for m in spec.metrics if m.baseline}
        write_baseline(base_path, label, values, sha, __version__, utc_now())
        baseline = read_baseline(base_path)
    stale = (
        baseline is not None
        and baseline.get("study_sha256") != sha
        and any(m.baseline for m in spec.metrics)
    )
    checks = []
    for m in spec.metrics:
        if stale and m.baseline:
            checks.append(
                Check(
                    label,
                    m.path,
                    lookup(doc, m.path),
                    None,
                    None,
                    m.source,
                    False,
                    "the baseline was accepted for another version of this study "
                    "(review, then pads regress --update-baselines)",
                )
            )
            continue
        other = None
        if m.ratio_to:
            try:
                other = runs.result(_ratio_file(path, m.ratio_to), spec.set, spec.options)
            except StudyError as exc:
                raise StudyError(label, f"ratio_to: {exc}", "expectations.metrics") from None
        checks.append(check_metric(label, m, doc, baseline, other))
    return checks


@dataclass
class Regression:
    checks: list[Check]
    studies: int
    elapsed_s: float

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]


def regress(paths=(), *, update_baselines: bool = False, db=None, progress=None) -> Regression:
    """Check every study with expectations under ``paths`` (default: the built-in ones)."""
    started = time.perf_counter()
    files = study_files(paths)
    if not files:
        raise PadsError(
            "no study with expectations under "
            + ", ".join(str(p) for p in paths or [shown(STUDIES)])
        )
    runs = Runs(db)
    checks: list[Check] = []
    for i, path in enumerate(files):
        checks += check_study(runs, path, update_baselines)
        if progress:
            progress(i + 1, len(files))
    return Regression(checks, len(files), time.perf_counter() - started)
