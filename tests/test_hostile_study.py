"""Hostile studies, from a file, the command line or Python (issue 18, items 6, 9, 10, 14):
what is saved can be read back (titles, descriptions and overrides are limited at load, and
the writer never leaves a manifest the reader refuses); the Python API given wrong types,
deep, cyclic or huge mappings says what the command line says, as a PadsError; an error in
an override names where it came from."""

from __future__ import annotations

import json

import pytest

import pads_models as pads
from pads_models import runner
from pads_models.db import store
from pads_models.errors import PadsError, StudyError
from pads_models.study import loader

from .conftest import BASELINE, Pads, one_line_error, tree_digest

BUDGET = "schema: pads-budget/1\nbase: {base}\n"


def _study(tmp_path, text: str, name: str = "study.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _nothing_saved(db) -> None:
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())
    assert not (db / ".tmp").exists() or not any((db / ".tmp").iterdir())


# --------------------------------------------------------------------------- item 6


@pytest.mark.parametrize(
    "extra, args, fragments",
    [
        (
            "title: " + "\u00e9" * 2_000_000 + "\n",
            [],
            ["study.yaml:3: title: 2,000,000 characters; a title has at most 200"],
        ),
        (
            "description: " + "d" * 10_001 + "\n",
            [],
            ["description: 10,001 characters; a description has at most 10,000"],
        ),
        (
            "",
            ["--set", "title=" + "t" * 201],
            ["title: 201 characters; a title has at most 200 (from --set title=ttt"],
        ),
        (
            "",
            ["--set", "description=" + "\u00e9" * 60_000],
            ["--set description: 60,012 characters; an override is at most 10,000"],
        ),
        (
            "",
            [a for _ in range(11) for a in ("--set", "description=" + "y" * 9_988)],
            ["--set: 110,000 characters of overrides; at most 100,000 in all"],
        ),
    ],
)
def test_what_a_run_would_record_is_limited_at_load(tmp_path, extra, args, fragments):
    """Before: a 2 M-character title with large --set texts printed 'saved run' and left a
    22 MB manifest the reader refuses (a damaged run).  Now refused at load, nothing saved."""
    path = _study(tmp_path, BUDGET.format(base=BASELINE) + extra)
    cli = Pads(tmp_path / "db")
    err = one_line_error(cli("budget", str(path), *args), 2, *fragments)
    assert len(err) < 600
    assert not cli.db.exists()


def test_a_title_and_description_within_the_limits_are_kept(tmp_path):
    path = _study(
        tmp_path,
        BUDGET.format(base=BASELINE) + "title: " + "t" * 200 + "\n"
        "description: " + "d" * 10_000 + "\n",
    )
    study = pads.load_study(path)
    assert study.model.title == "t" * 200 and len(study.model.description) == 10_000


def test_too_many_overrides_from_python(tmp_path):
    overrides = {f"parameters.p{i}": i for i in range(loader.MAX_OVERRIDES + 1)}
    with pytest.raises(StudyError, match=r"overrides: 1,001 overrides; at most 1,000$"):
        pads.load_study(BASELINE, overrides)


def test_the_writer_never_leaves_a_manifest_the_reader_refuses(tmp_path):
    """The guarantee under the limits: a manifest over the reader's own MAX_MANIFEST_BYTES
    (here a command line of 17 MiB) is refused before the rename and the run thrown away."""
    study = pads.load_study(BASELINE)
    db = tmp_path / "db"
    with pytest.raises(
        PadsError,
        match=r"manifest would be 17 MiB, more than the 16 MiB pads "
        r"reads .*: nothing saved$",
    ):
        runner.run_study(study, db=db, command=["pads", "x" * (17 << 20)])
    _nothing_saved(db)


def test_the_writer_uses_the_readers_limit(tmp_path, monkeypatch):
    """One constant for both sides: lowered, the command refuses the run in one line."""
    monkeypatch.setattr(store, "MAX_MANIFEST_BYTES", 1000)
    cli = Pads(tmp_path / "db")
    one_line_error(cli("budget"), 2, "more than the 0 MiB pads reads", "nothing saved")
    _nothing_saved(cli.db)


# --------------------------------------------------------------------------- items 9 and 10


def _deep(levels: int) -> dict:
    doc = {"schema": "pads-budget/1"}
    node = doc
    for _ in range(levels):
        node["x"] = {}
        node = node["x"]
    return doc


def _cyclic() -> dict:
    doc = {"schema": "pads-budget/1", "elements": []}
    doc["elements"].append(doc)
    return doc


def _many_leaves() -> dict:
    doc = json.loads(json.dumps(pads.load_study(BASELINE).document))
    leaf = {"id": "x", "name": "X", "sigma": 0.1}
    doc["elements"] = doc["elements"] + [dict(leaf, id=f"x{i}") for i in range(10**5)]
    return doc


@pytest.mark.parametrize(
    "call, error, message",
    [
        (
            lambda: pads.load_study(42),
            PadsError,
            "study: expected the path of a study file, builtin:NAME, a mapping or YAML text, "
            "got 42",
        ),
        (lambda: pads.load_study(None), PadsError, "study: expected the path of a study file"),
        (lambda: pads.load_study(b"schema: pads-budget/1"), PadsError, "got b'schema"),
        (
            lambda: pads.load_study(BASELINE, kind="bogus"),
            PadsError,
            "kind: unknown kind 'bogus' (kinds: budget, availability, servo, simulation, "
            "covariance, flight-software)",
        ),
        (
            lambda: pads.load_study(BASELINE, overrides=42),
            StudyError,
            "overrides: expected a mapping of name: value, NAME=VALUE texts or (name, value) "
            "pairs, got 42",
        ),
        (
            lambda: pads.load_study(BASELINE, overrides={1: 2}),
            StudyError,
            "overrides: a name must be text, got 1",
        ),
        (
            lambda: pads.load_study(BASELINE, overrides=[42]),
            StudyError,
            "overrides[0]: expected NAME=VALUE text or a (name, value) pair, got 42",
        ),
        (
            lambda: pads.load_study(BASELINE, overrides=["nothing"]),
            StudyError,
            "overrides[0]: expected NAME=VALUE, got 'nothing'",
        ),
        (
            lambda: pads.load_study(BASELINE, overrides={"title": object()}),
            StudyError,
            "overrides['title']: expected text, a number, true/false, null, a list or a mapping",
        ),
        (
            lambda: pads.load_study({"schema": "pads-budget/1"}, folder=42),
            PadsError,
            "folder: expected the path of a folder, got 42",
        ),
        (
            lambda: pads.load_study({"schema": "pads-budget/1", 3: 4}),
            StudyError,
            "<study>: a key must be text, got 3",
        ),
        (
            lambda: pads.load_study(_deep(100_000)),
            StudyError,
            "<study>: nested more than 64 levels deep",
        ),
        (
            lambda: pads.load_study(_cyclic()),
            StudyError,
            "<study>: elements[0]: a mapping or list is used inside itself (a recursive document)",
        ),
        (
            lambda: pads.load_study(BASELINE, {"title": _cyclic()}),
            StudyError,
            "overrides['title']: a mapping or list is used inside itself",
        ),
        (
            lambda: pads.load_study(BASELINE, {"x.y": _deep(100)}),
            StudyError,
            "overrides['x.y']: nested more than 64 levels deep",
        ),
        (
            lambda: pads.load_study(_many_leaves()),
            StudyError,
            "<study>: expands to more than 200000 values (a mapping or list counts every time "
            "it is used)",
        ),
        (
            lambda: pads.load_study({"schema": "pads-budget/1", "x": [[list(range(1000))] * 1000]}),
            StudyError,
            "expands to more than 200000 values",
        ),
        (
            lambda: pads.override("builtin:budget/pads_baseline", {}),
            PadsError,
            "study: expected a Study (from load_study), got 'builtin:budget/pads_baseline'",
        ),
        (lambda: pads.run(42), PadsError, "study: expected the path of a study file"),
        (
            lambda: pads.run(BASELINE, db=42),
            PadsError,
            "db: expected the folder of a study database or open_database(...), got 42",
        ),
        (
            lambda: pads.run(BASELINE, progress="bar"),
            PadsError,
            "progress: expected a function, got 'bar'",
        ),
        (lambda: pads.run(BASELINE, map=3), PadsError, "map: expected a function, got 3"),
        (
            lambda: pads.open_database(42),
            PadsError,
            "path: expected the folder of a study database, got 42",
        ),
    ],
)
def test_the_api_refuses_like_the_command_line(call, error, message):
    """Before: raw TypeError, KeyError or RecursionError (and 53 s to validate a mapping of
    10^6 leaves on the 2-core sandbox); now one PadsError line at once."""
    with pytest.raises(error) as caught:
        call()
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_a_deep_mapping_has_the_words_of_a_deep_file(tmp_path):
    """The same limit and the same words for YAML text and a Python mapping."""
    text = "schema: pads-budget/1\nx: " + "{a: " * 100 + "1" + "}" * 100 + "\n"
    with pytest.raises(StudyError, match="nested more than 64 levels deep") as from_text:
        pads.load_study(text)
    with pytest.raises(StudyError, match="nested more than 64 levels deep") as from_mapping:
        pads.load_study(_deep(100))
    assert from_text.value.detail == from_mapping.value.detail


def test_a_mapping_used_twice_is_counted_twice_but_a_shared_small_value_loads():
    shared = {"id": "n", "name": "N", "sigma": 0.5}
    doc = {
        "schema": "pads-budget/1",
        "requirement": "3.6 arcsec",
        "elements": [dict(shared, id=f"n{i}") for i in range(3)],
        "parameters": {"a": shared, "b": shared},
    }
    assert pads.load_study(doc).kind == "budget"


# --------------------------------------------------------------------------- item 14


def test_run_takes_an_open_database(tmp_path):
    """Before: pads.run(study, db=pads.open_database(...)) ended in a raw TypeError."""
    db = pads.open_database(tmp_path / "db")
    result = pads.run(pads.load_study(BASELINE), db=db)
    assert list(db.runs()["run_id"]) == [result.run_id]


@pytest.mark.parametrize(
    "overrides, origin",
    [
        ({"update_interval": "5 deg"}, "(from overrides['update_interval'])"),
        (["update_interval=5 deg"], "(from overrides[0])"),
        ("update_interval=5 deg", "(from overrides)"),
    ],
)
def test_an_override_from_python_is_named_as_given(overrides, origin):
    """Before: '(from --set update_interval=5 deg)' though nothing was typed."""
    with pytest.raises(StudyError) as caught:
        pads.load_study("builtin:budget/pads_baseline", overrides)
    assert str(caught.value).endswith(f"got '5 deg' ('deg' is an angle unit) {origin}")
    assert "--set" not in str(caught.value)
    with pytest.raises(StudyError) as again:
        pads.override(pads.load_study("builtin:budget/pads_baseline"), overrides)
    assert str(again.value) == str(caught.value)


def test_an_unknown_key_from_python_is_named_as_given():
    with pytest.raises(
        StudyError,
        match=r"^builtin:budget/pads_baseline: overrides\['gra_bias"
        r"\.ratee\.x'\]: no key 'ratee' at",
    ):
        pads.load_study("builtin:budget/pads_baseline", {"gra_bias.ratee.x": 1})


def test_the_command_line_still_says_set(tmp_path):
    cli = Pads(tmp_path / "db")
    one_line_error(
        cli("budget", "--set", "update_interval=5 deg"),
        2,
        "builtin:budget/pads_baseline:113: elements[2].children[0].interval:",
        "(from --set update_interval=5 deg)",
    )
    one_line_error(
        cli("budget", "--set", "gra_bias.ratee.x=1"), 2, ": --set gra_bias.ratee.x: no key 'ratee'"
    )
    one_line_error(cli("simulate", "--runs", "0"), 2, "error: --runs 0: expected")
    assert not cli.db.exists()


def test_an_expectation_override_names_the_expectations(tmp_path):
    path = _study(
        tmp_path,
        BUDGET.format(base=BASELINE) + "expectations:\n"
        "  set: [update_interval=5 deg]\n"
        "  metrics:\n    - {path: total.sigma_arcsec, value: 2.27, tolerance: 0.01}\n",
    )
    before = tree_digest(tmp_path)
    cli = Pads(tmp_path / "db")
    one_line_error(cli("regress", str(path), db=False), 2, "(from expectations.set[0])")
    assert tree_digest(tmp_path) == before


def test_a_model_error_names_the_overrides_by_their_origin():
    """A leaf whose model fails after overrides names them as they were given: --set on the
    command line, overrides['key'] from Python."""
    study = pads.load_study(
        "builtin:budget/pads_baseline", overrides={"gra_bias.rate": "1000000 deg/hr"}
    )
    with pytest.raises(StudyError, match=r"beyond 180 deg.*\(with overrides\['gra_bias.rate'\]\)"):
        pads.run(study)
