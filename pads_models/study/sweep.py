"""Sweeps: a study file's ``sweep:`` section runs the study once per case, each case its own
run in the study database under one sweep id.

    sweep:
      id: table_3_7                       # optional; the sweep's name (default: the study's)
      grid:                               # every combination of the values ...
        update_interval: [2 min, 5 min, 10 min]
        tracker.sensor_noise: [1.3 arcsec, 5 arcsec]
      cases:                              # ... or a list of named cases of --set overrides
        - {name: r_matched, set: {tracker.sensor_noise: 5 arcsec, filter.r: 5 arcsec}}

A case is the study with its overrides, validated before any case runs.  The sweep id is
derived from the sweep file's content, so re-running it adds to the same sweep, and a case
whose resolved study (its sha256) already has a complete run with the same options, written
by this version of pads, is skipped unless ``--rerun`` (``pads_models.runner.run_sweep``).
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass, replace
from typing import Annotated, Any

from pydantic import Field, ValidationError, model_validator

from pads_models.errors import StudyError
from pads_models.study.loader import (
    Study,
    canonical_json,
    override_text,
    sha256_of,
    validation_study_error,
)
from pads_models.study.schemas.common import StrictModel

MAX_CASES = 10000


class CaseSpec(StrictModel):
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.=+,-]+$")]
    set: dict[str, Any] = Field(default_factory=dict)


class SweepSpec(StrictModel):
    id: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$")] | None = None
    grid: dict[str, Annotated[list[Any], Field(min_length=1)]] | None = None
    cases: Annotated[list[CaseSpec], Field(min_length=1)] | None = None

    @model_validator(mode="after")
    def _one_form(self):
        if (self.grid is None) == (self.cases is None):
            raise ValueError("a sweep needs exactly one of 'grid' or 'cases'")
        if self.grid is not None and not self.grid:
            raise ValueError("the grid needs at least one key")
        return self


class _SweepFile(StrictModel):
    sweep: SweepSpec


@dataclass(frozen=True)
class Case:
    name: str
    overrides: tuple[str, ...]
    study: Study


@dataclass(frozen=True)
class Sweep:
    id: str
    cases: tuple[Case, ...]


def parse_sweep(study: Study, raw) -> Sweep:
    """Validate the sweep section and every case study (nothing runs if one is wrong)."""
    try:
        spec = _SweepFile.model_validate({"sweep": raw}).sweep
    except ValidationError as exc:
        raise validation_study_error(
            exc, {"sweep": raw}, study.file, study.lines, _SweepFile, {}
        ) from None
    if spec.grid is not None:
        keys = list(spec.grid)
        n_cases = math.prod(len(v) for v in spec.grid.values())
        if n_cases > MAX_CASES:
            raise StudyError(study.file, f"{n_cases} cases; at most {MAX_CASES}", "sweep.grid")
        named = [
            (
                ",".join(f"{k}={_short(v)}" for k, v in zip(keys, c, strict=True)),
                dict(zip(keys, c, strict=True)),
            )
            for c in itertools.product(*spec.grid.values())
        ]
    else:
        named = [(c.name, c.set) for c in spec.cases]
    if len({n for n, _ in named}) != len(named):
        seen = [n for i, (n, _) in enumerate(named) if n in {m for m, _ in named[:i]}]
        raise StudyError(
            study.file,
            f"case names must be unique ('{seen[0]}' twice: a value repeated in the grid?)",
            "sweep.cases" if spec.cases is not None else "sweep.grid",
        )
    cases = []
    plain = replace(study, sweep=None, expectations=None, sections={})
    for i, (name, sets) in enumerate(named):
        overrides = tuple(override_text(k, v) for k, v in sets.items())
        try:
            case_study = plain.with_overrides(list(sets.items()))
        except StudyError as exc:
            where = f"sweep.cases[{i}]" if spec.cases is not None else "sweep.grid"
            detail = exc.detail.split(" (from --set ")[0]
            at = f"{exc.path}: " if exc.path and not exc.path.startswith("--set") else ""
            raise StudyError(study.file, f"case {name!r}: {at}{detail}", where) from None
        cases.append(Case(name, overrides, case_study))
    digest = sha256_of({"study": study.document, "sweep": json.loads(canonical_json(raw))})
    return Sweep(f"{spec.id or study.name}-{digest[:10]}", tuple(cases))


def _short(value) -> str:
    return (value if isinstance(value, str) else json.dumps(value)).replace(" ", "")
