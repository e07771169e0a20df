"""The contract every kind of study is held to (issue 19), in the manner of scikit-learn's
``check_estimator``: parametrised over the registry (``pads_models.kinds.KINDS``, and the
flight-software kind's ``ANALYSES``), so that a new kind or analysis is checked without
anyone adding a test.  Each runs its command's default study (``DEFAULT`` of
``pads_cli.commands.<identifier>``), made small by ``SMALL``, once, saved in one database.

For each: the result's ``to_dict()`` is strict JSON (no NaN, nothing but JSON types) and
comes back from ``result.json`` as it was; its ``tables()`` and the saved run's Parquet
files are tables the kind declares; every ``summary()`` key is a key of the result with the
same value, or the manifest's alone (``MANIFEST_ONLY``); the kind's declared options are
its runner's keywords; its stored run is drawn (``Kind.overlay_figure``) and its
requirements are rows of four (``Kind.requirements``)."""

from __future__ import annotations

import importlib
import inspect
import json
import math

import pytest

from pads_models.kinds import KINDS

# overrides and run options that make a kind's default study small (a kind without an
# entry runs its default study as it is)
SMALL = {
    "availability": ({"span.duration": "2 hr"}, {}),
    "simulation": ({"run.runs": 2, "run.duration": "20 min"}, {}),
    "covariance": ({"run.duration": "20 min"}, {}),
}
RUNNER_ONLY = {"execution", "progress"}  # keywords every runner takes, not run options
# summary keys that are not a value of the result under their name: the manifest's alone
# (docs/design.md, Data safety: a budget's JSON is the same whether a row was read from the
# cache or computed), or a headline derived from several values (a count, the worst case,
# the verdict over every requirement) or a part of one (the orbit's type).  Held exact: a
# key listed here that the result comes to hold, or that the summary drops, fails.
NOT_RESULT_KEYS = {
    "budget": {"read_from_cache", "report_diffs", "known_report_diffs"},
    "availability": {"orbit", "catalog", "requirements_met"},
    "servo": {
        "table_3-8_limit_cycle",
        "table_3-9_limit_cycle",
        "inner_transient_arcsec",  # gimbals.inner.transient_error_arcsec
        "inner_residuals_max",
        "outer_transient_arcsec",
        "outer_residuals_max",
        "requirements_met",
    },
    "simulation": {"requirements_met"},
    "covariance": {"largest_source", "failed", "mc_agrees"},
    "flight-software": {
        "processor",
        "n_cases",
        "worst_case",
        "worst_error_max_arcsec",
        "worst_motion",
        "worst_level1_period_s",
        "worst_drift_arcsec_per_hr",
    },
}


def _analyses(kind) -> list[str | None]:
    """A kind that runs one of several analyses per run (``--analysis``: its module's
    ``ANALYSES`` maps each to an ``Analysis``) is checked on each."""
    analyses = getattr(kind.module(), "ANALYSES", None)
    return list(analyses) if isinstance(analyses, dict) else [None]


CASES = [(k.name, a) for k in KINDS.values() for a in _analyses(k)]
IDS = [name if a is None else f"{name}-{a}" for name, a in CASES]


def _default_study(kind, analysis: str | None) -> str:
    """The study the kind's command runs without one (per analysis if it says so)."""
    command = importlib.import_module(f"pads_cli.commands.{kind.identifier}")
    return getattr(command, "DEFAULTS", {}).get(analysis, command.DEFAULT)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """{(kind, analysis): (result, stored run)}, each computed on first use."""
    import pads_models as pads
    from pads_models.db.store import find_run

    db = tmp_path_factory.mktemp("contract") / "db"
    done = {}

    def get(name: str, analysis: str | None):
        if (name, analysis) not in done:
            kind = KINDS[name]
            overrides, options = SMALL.get(name, ({}, {}))
            if analysis is not None:
                options = {**options, "analysis": analysis}
            study = pads.load_study(_default_study(kind, analysis), overrides, kind=name)
            result = pads.run(study, db=db, **options)
            done[name, analysis] = (result, find_run(db, result.run_id))
        return done[name, analysis]

    return get


def _named(doc: dict) -> dict:
    """{name: [values]} of a result: every key at any depth with its value, and every leaf
    (``flatten``) by its path and by the path with '_' for '.' (a summary's
    ``total_sigma_arcsec`` is the result's ``total.sigma_arcsec``)."""
    from pads_models.results import flatten

    out: dict = {}

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                out.setdefault(k, []).append(v)
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc)
    for path, value in flatten(doc).items():
        for name in {path, path.replace(".", "_")}:
            out.setdefault(name, []).append(value)
    return out


@pytest.mark.parametrize(("name", "analysis"), CASES, ids=IDS)
def test_to_dict_is_strict_json_and_is_what_the_run_stores(runs, name, analysis):
    result, entry = runs(name, analysis)
    doc = result.to_dict()
    text = json.dumps(doc, allow_nan=False)  # no default=: only JSON types pass
    assert json.loads(text) == doc
    assert entry.read_json("result.json") == doc
    assert doc.get("format", "").startswith(f"pads-{name}-result/")


@pytest.mark.parametrize(("name", "analysis"), CASES, ids=IDS)
def test_tables_are_the_kinds_declared_tables(runs, name, analysis):
    result, entry = runs(name, analysis)
    declared = set(KINDS[name].tables)
    assert set(result.tables()) <= declared
    assert set(result.tables()) == {
        f["name"].removesuffix(".parquet")
        for f in entry.manifest["files"]
        if f["name"].endswith(".parquet")
    }


@pytest.mark.parametrize(("name", "analysis"), CASES, ids=IDS)
def test_summary_keys_are_result_keys(runs, name, analysis):
    """Each headline value is a value of the result under the same key (the manifest's
    ``summary`` is what `pads query` and `pads compare` lead with), unless the kind lists it
    in ``NOT_RESULT_KEYS``."""
    result, entry = runs(name, analysis)
    named = _named(result.to_dict())
    summary = json.loads(json.dumps(result.summary(), default=str))
    assert summary == entry.manifest["summary"]
    found = {k for k, v in summary.items() if any(_same(v, x) for x in named.get(k, []))}
    listed = NOT_RESULT_KEYS.get(name, set())
    assert set(summary) - found - listed == set(), "summary keys not in the result"
    assert found & listed == set(), "listed in NOT_RESULT_KEYS, but in the result"


def test_not_result_keys_are_summary_keys(runs):
    for name, keys in NOT_RESULT_KEYS.items():
        summaries = [runs(n, a)[0].summary() for n, a in CASES if n == name]
        assert keys <= {k for s in summaries for k in s}, name


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)
    return a == b


@pytest.mark.parametrize("name", list(KINDS))
def test_declared_options_are_the_runners_keywords(name):
    kind = KINDS[name]
    params = inspect.signature(kind.run).parameters.values()
    keywords = {p.name for p in params if p.kind is p.KEYWORD_ONLY} - RUNNER_ONLY
    assert keywords == set(kind.options)
    assert RUNNER_ONLY <= {p.name for p in params}


@pytest.mark.parametrize("name", list(KINDS))
def test_the_result_class_is_the_kinds(runs, name):
    kind = KINDS[name]
    result, _ = runs(name, _analyses(kind)[0])
    assert isinstance(result, kind.result)
    assert kind.result.kind == name


@pytest.mark.parametrize(("name", "analysis"), CASES, ids=IDS)
def test_a_stored_run_is_drawn_and_states_its_requirements(runs, name, analysis):
    import matplotlib.pyplot as plt

    result, entry = runs(name, analysis)
    kind = KINDS[name]
    fig = kind.overlay_figure([entry, entry])
    ax = fig.axes[0]
    assert ax.get_title().endswith(": 2 runs")
    assert ax.get_lines() or ax.patches
    plt.close(fig)
    rows = kind.requirements(entry.read_json("result.json"))
    assert all(len(r) == 4 for r in rows)
    if analysis is not None:
        assert isinstance(result, kind.module().ANALYSES[analysis].result)


def test_the_sizing_overlay_names_each_function(runs):
    """The bars of the Table 5-1 overlay are labelled with their functions (a linear scale
    set after the labels once reset them to 0, 2, 4, ...)."""
    import matplotlib.pyplot as plt

    _, entry = runs("flight-software", "sizing")
    fig = KINDS["flight-software"].overlay_figure([entry])
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    plt.close(fig)
    assert "Gyro processing" in labels and "Gain matrix" in labels


def test_every_kind_is_checked():
    assert {name for name, _ in CASES} == set(KINDS)
    assert ("flight-software", "commutation") in CASES


@pytest.mark.parametrize("name", list(KINDS))
def test_the_named_schema_is_a_study_schema(name):
    """``Kind.schema`` names a pydantic class (the loader imports it by that name)."""
    from pydantic import BaseModel

    module, _, cls = KINDS[name].schema.partition(":")
    schema = getattr(importlib.import_module(module), cls)
    assert issubclass(schema, BaseModel) and schema.model_fields["schema_"].alias == "schema"
