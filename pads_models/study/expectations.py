"""Regression of studies: a study file's ``expectations:`` section names results and the
values they must keep.

    expectations:
      set: [run.runs=20]                 # overrides for the regression run (CI-sized)
      options: {as_reported: false}      # the command's options
      metrics:
        - {path: total.sigma_arcsec, value: 2.3225, tolerance: 5.0e-4,
           source: "Table 3-1 rows; report-reading.md Sec. 7.6"}
        - {path: metrics.steady_state_rss_arcsec, baseline: true, rel_tolerance: 0.15}
        - {path: metrics.steady_state_rss_arcsec, ratio_to: ../geo_baseline.yaml,
           value: 1.25, tolerance: 0.15, source: "Sec. 3.2: about +25 %"}

``path`` is a dotted path into the command's JSON result (list items by index, budget nodes
by id: ``gra.sigma_arcsec``).  A reference is the report's value (``value``), an accepted
baseline (``baseline: true``: ``studies/baselines/<study>.json``, written by ``pads regress
--update-baselines``), or a ratio to another study's same result (``ratio_to``).  The
tolerance is absolute (``tolerance``) or relative (``rel_tolerance``).  The section is not part
of the resolved study, so it does not change the study's sha256.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field, ValidationError, model_validator

from pads_models.errors import StudyError
from pads_models.results import lookup
from pads_models.study.schemas.common import StrictModel

BASELINES = "baselines"


class MetricSpec(StrictModel):
    """One expected result: ``path`` and exactly one reference: ``value`` (a number with a
    tolerance, or a label such as ``none`` or ``unstable``), ``baseline: true`` (with a
    tolerance), or bounds ``at_most`` / ``at_least``.  ``ratio_to`` divides the result by the
    same result of another study first."""

    path: str
    value: float | str | None = None
    baseline: bool = False
    at_most: float | None = None
    at_least: float | None = None
    ratio_to: str | None = None
    tolerance: Annotated[float, Field(ge=0)] | None = None
    rel_tolerance: Annotated[float, Field(ge=0)] | None = None
    source: str = ""

    @model_validator(mode="after")
    def _reference(self):
        forms = [
            self.value is not None,
            self.baseline,
            self.at_most is not None or self.at_least is not None,
        ]
        if sum(forms) != 1:
            raise ValueError(
                "a metric needs exactly one reference: 'value', 'baseline: true', "
                "or 'at_most' / 'at_least'"
            )
        numeric = self.baseline or isinstance(self.value, (int, float))
        if numeric and (self.tolerance is None) == (self.rel_tolerance is None):
            raise ValueError(
                "a numeric reference needs exactly one of 'tolerance' or 'rel_tolerance'"
            )
        if not numeric and (self.tolerance is not None or self.rel_tolerance is not None):
            raise ValueError("bounds and labels take no tolerance")
        if self.baseline and self.ratio_to:
            raise ValueError("'ratio_to' takes a 'value' or bounds, not a baseline")
        return self


class ExpectationSpec(StrictModel):
    set: list[str] = Field(default_factory=list)
    options: dict[str, Any] = Field(default_factory=dict)
    metrics: Annotated[list[MetricSpec], Field(min_length=1)]


class _File(StrictModel):
    expectations: ExpectationSpec


def parse_expectations(file: str, lines: dict, raw) -> ExpectationSpec:
    from pads_models.study.loader import validation_study_error

    try:
        return _File.model_validate({"expectations": raw}).expectations
    except ValidationError as exc:
        raise validation_study_error(exc, {"expectations": raw}, file, lines, _File, {}) from None


@dataclass
class Check:
    """One metric of one study checked against its reference."""

    study: str
    path: str
    value: float | str | None
    reference: float | str | None
    tolerance: float | None
    source: str
    passed: bool
    message: str

    def line(self) -> str:
        status = "PASS" if self.passed else "FAIL"
        source = f"; {self.source}" if self.source else ""
        note = f": {self.message}" if self.message else ""
        ref = (
            _g(self.reference)
            if self.tolerance is None
            else f"{_g(self.reference)} +/- {_g(self.tolerance)}"
        )
        return (
            f"{status}  {self.study}  {self.path} = {_g(self.value)}  "
            f"(expected {ref}{source}){note}"
        )


def _g(x) -> str:
    return "-" if x is None else f"{x:.6g}" if isinstance(x, float) else str(x)


def baseline_file(study_path: Path, studies_root: Path) -> Path:
    name = study_path.resolve().relative_to(studies_root.resolve()).with_suffix(".json")
    return studies_root / BASELINES / name


def check_metric(
    study_label: str, spec: MetricSpec, doc: dict, baseline: dict | None, other_doc: dict | None
) -> Check:
    label = spec.path + (f" / same in {spec.ratio_to}" if spec.ratio_to else "")
    value = lookup(doc, spec.path)
    if isinstance(spec.value, str):  # a label: equal or not
        return Check(
            study_label,
            label,
            value,
            spec.value,
            None,
            spec.source,
            value == spec.value,
            "" if value == spec.value else "label differs",
        )
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return Check(
            study_label,
            label,
            value,
            spec.value,
            None,
            spec.source,
            False,
            "no such numeric result" if value is None else f"not a number: {value!r}",
        )
    value = float(value)
    if spec.ratio_to:
        other = lookup(other_doc or {}, spec.path)
        if not isinstance(other, (int, float)) or not other:
            return Check(
                study_label,
                label,
                value,
                spec.value,
                None,
                spec.source,
                False,
                f"no {spec.path} in {spec.ratio_to} to divide by",
            )
        value = value / float(other)
    if spec.at_most is not None or spec.at_least is not None:
        ok = (
            math.isfinite(value)
            and (spec.at_most is None or value <= spec.at_most)
            and (spec.at_least is None or value >= spec.at_least)
        )
        bound = " and ".join(
            b
            for b in (
                f">= {spec.at_least:g}" if spec.at_least is not None else "",
                f"<= {spec.at_most:g}" if spec.at_most is not None else "",
            )
            if b
        )
        return Check(study_label, label, value, bound, None, spec.source, ok, "")
    if spec.baseline:
        reference = (baseline or {}).get("values", {}).get(spec.path)
        if reference is None:
            return Check(
                study_label,
                label,
                value,
                None,
                None,
                spec.source,
                False,
                "no accepted baseline (review, then pads regress --update-baselines)",
            )
    else:
        reference = float(spec.value)
    tol = spec.tolerance if spec.tolerance is not None else spec.rel_tolerance * abs(reference)
    passed = math.isfinite(value) and abs(value - reference) <= tol * (1 + 1e-12)
    return Check(study_label, label, value, reference, tol, spec.source, passed, "")


def junit_xml(checks: list[Check], elapsed_s: float) -> str:
    """A JUnit XML report: one test suite per study, one test case per metric."""
    from xml.sax.saxutils import quoteattr

    by_study: dict[str, list[Check]] = {}
    for c in checks:
        by_study.setdefault(c.study, []).append(c)
    failures = sum(not c.passed for c in checks)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<testsuites name="pads regress" tests="{len(checks)}" failures="{failures}" '
        f'time="{elapsed_s:.3f}">',
    ]
    for study, items in by_study.items():
        fails = sum(not c.passed for c in items)
        out.append(f'  <testsuite name={quoteattr(study)} tests="{len(items)}" failures="{fails}">')
        for c in items:
            out.append(f"    <testcase classname={quoteattr(study)} name={quoteattr(c.path)}>")
            if not c.passed:
                out.append(f"      <failure message={quoteattr(c.line())}/>")
            out.append("    </testcase>")
        out.append("  </testsuite>")
    out.append("</testsuites>")
    return "\n".join(out) + "\n"


def write_baseline(
    path: Path, study_label: str, values: dict, sha256: str, version: str, when: str
) -> None:
    from pads_models.db.store import atomic_write_text

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(
        path,
        json.dumps(
            {
                "study": study_label,
                "study_sha256": sha256,
                "pads_version": version,
                "accepted": when,
                "values": values,
            },
            indent=2,
            sort_keys=True,
        )
        + "\n",
    )


def read_baseline(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        raise StudyError(str(path), f"unreadable baseline: {exc}") from None
