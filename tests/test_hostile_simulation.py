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


# --------------------------------------------------------------------------- physical ranges


@pytest.mark.parametrize("command", ["covariance", "simulate"])
@pytest.mark.parametrize("setting, fragment", [
    ("filter.r=1e300 arcsec", "filter.r: expected at most 1 deg (a measurement noise"),
    ("filter.p0_attitude=1e300 arcsec", "filter.p0_attitude: expected at most 180 deg"),
    ("filter.p0_bias=1e300 deg/hr", "filter.p0_bias: expected at most 1 deg/s (a gyro bias)"),
    ("filter.q_attitude=2", "filter.q_attitude: expected less than or equal to 1"),
    ("tracker.sensor_noise=1e300 arcsec", "tracker.sensor_noise: expected at most 1 deg"),
    ("tracker.track_error=2 deg", "tracker.track_error: expected at most 1 deg (an error angle)"),
    ("tracker.inductosyn.noise=1e300 arcsec", "tracker.inductosyn.noise: expected at most"),
    ("tracker.misalignment=[-2 deg, 0 deg, 0 deg]",
     "tracker.misalignment[0]: expected at most 1 deg either way, got -2 deg"),
    ("gyro.bias=1e300 deg/hr", "gyro.bias: expected at most 1 deg/s (a gyro error rate)"),
    ("gyro.scale_factor=1e300", "gyro.scale_factor: expected at most 10 %"),
    ("gyro.pulse_weight=1e300 arcsec", "gyro.pulse_weight: expected at most 1 deg"),
])
def test_values_past_their_physical_range_are_refused_at_load(tmp_path, command, setting,
                                                              fragment):
    """They overflowed (OverflowError from r**2) or turned every run into NaN (an
    IndexError from a NaN slew time)."""
    pads_ = Pads(tmp_path / "db")
    one_line_error(pads_(command, "--set", setting), 2, fragment)
    assert not pads_.runs()


def test_the_range_limits_themselves_run():
    limits = [*QUICK, "filter.r=1 deg", "filter.p0_attitude=180 deg",
              "tracker.sensor_noise=1 deg", "gyro.bias=1 deg/s", "gyro.scale_factor=10 %"]
    assert pads.run(pads.load_study("builtin:simulate/geo_baseline", overrides=limits)).runs == 4
    covariance = pads.load_study("builtin:simulate/geo_baseline", overrides=limits,
                                 kind="covariance")
    assert len(pads.run(covariance).times_s) == 4
