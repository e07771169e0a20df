"""Hostile and careless input to the simulation, the covariance analysis and the flight
software (issue 18): a custom map that loses or repeats chunks, a round-off update interval
longer than the run, filter values past their physical range, and long runs, whose memory
and time are estimated up front and whose history is streamed in time segments, the same
bits as unsplit.  Each error: exit status 2 (or a PadsError from the library), one line,
no traceback, nothing written."""

from __future__ import annotations

import pytest

import pads_models as pads
from pads_models.errors import PadsError

from .conftest import Pads
from .test_hostile import one_line_error, tree_digest  # noqa: F401

QUICK = ["run.runs=4", "run.duration=20 min", "run.chunk_runs=2", "run.timeseries_runs=0"]


# --------------------------------------------------------------------------- a custom map


def _dropping(fn, chunks):
    return [fn(c) for c in chunks[:-1]]


def _repeating(fn, chunks):
    out = [fn(c) for c in chunks]
    return [out[0], out[0], *out[2:]]


def _reordering(fn, chunks):
    return [fn(c) for c in reversed(chunks)]


def _extra(fn, chunks):
    return [fn(c) for c in chunks] + [fn(chunks[0])]


def _not_results(fn, chunks):
    return [None for _ in chunks]


@pytest.mark.parametrize("bad_map, message", [
    (_dropping, "map: returned 1 results for 2 chunks"),
    (_repeating, "map: returned chunk 0's result again where chunk 1's was due, of 2"),
    (_reordering, "map: returned chunk 1's result where chunk 0's was due, of 2"),
    (_extra, "map: returned more results than the 2 chunks"),
    (_not_results, "map: returned something that is not fn(chunk) where chunk 0's was due"),
])
def test_a_map_that_loses_repeats_or_reorders_chunks_is_an_error(tmp_path, bad_map, message):
    study = pads.load_study("builtin:simulate/geo_baseline", overrides=QUICK)
    db = tmp_path / "db"
    with pytest.raises(PadsError) as caught:
        pads.run(study, db=db, map=bad_map)
    text = str(caught.value)
    assert text.startswith(message) and "once, in order" in text and "\n" not in text
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())


def test_a_map_that_returns_every_chunk_once_in_order_gives_the_same_bits():
    study = pads.load_study("builtin:simulate/geo_baseline", overrides=QUICK)
    here = pads.run(study)
    mapped = pads.run(study, map=map)
    assert mapped.to_dict() == here.to_dict()


# --------------------------------------------------------------------------- round-off


@pytest.mark.parametrize("args, fragment", [
    (["--set", "roundoff.duration=10 min", "--set", "roundoff.update_interval=20 min"],
     "roundoff: update_interval (1200 s) is longer than duration (600 s): no full update "
     "interval"),
    (["--set", "sizing.level1_period=10 s", "--set", "roundoff.update_interval=5 s",
      "--set", "roundoff.duration=1 min"],
     "roundoff.update_interval: 5 s is shorter than one Level-1 period (sizing.level1_period"),
])
def test_roundoff_without_a_full_update_interval_is_refused(tmp_path, args, fragment):
    pads_ = Pads(tmp_path / "db")
    one_line_error(pads_("flight-software", "--analysis", "roundoff", *args), 2, fragment)
    assert not pads_.runs()


def test_roundoff_with_one_interval_as_long_as_the_run_gives_its_value():
    """One interval: what it adds is about the final error (less the start's rounding)."""
    study = pads.load_study("builtin:flight_software/roundoff", overrides=[
        "roundoff.duration=10 min", "roundoff.update_interval=10 min", "roundoff.word_bits=32",
        "roundoff.arithmetic=fixed", "roundoff.renormalize_every=1", "roundoff.rounding=round"])
    result = pads.run(study, analysis="roundoff")
    (case,) = result.cases
    assert case.error_per_update_arcsec == pytest.approx(case.error_final_arcsec, rel=0.01)
