"""The Computation row of Table 3-1 derived (``model: computation``; report Sec. 3.1, 5.1,
Figures 5-4 and 5-5): round-off against float64 (+) commutation against the truth."""

import json
import math

import pytest

import pads_models as pads
from pads_models.analyses import computation, roundoff
from pads_models.analyses.budget import evaluate_source
from pads_models.analyses.commutation import Coning, coning_drift_rad_per_s
from pads_models.analyses.computation import computation_error
from pads_models.flight.arithmetic import Arithmetic
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG

from .conftest import BASELINE

DPA = Arithmetic("fixed", 32, "round", 1)


def arcsec(x):
    return x / RAD_PER_ARCSEC


def test_the_baseline_row_is_the_roundoff_analysis_per_update():
    """The row's round-off part is the Figure 5-4 analysis's error_per_update for the same
    case (``pads flight-software --analysis roundoff``, 32-bit rounded)."""
    r = pads.run(pads.load_study(BASELINE))
    row = next(e for e in r.elements if e.id == "computation")
    figure = roundoff.analyse(roundoff.RoundoffConfig(cases=(DPA,)))
    e = computation_error(DPA, 0.2, 300.0, 7200.0, cache=False)
    assert arcsec(e.roundoff_rad) == pytest.approx(
        figure.cases[0].error_per_update_arcsec, rel=1e-12
    )
    assert row.sigma_arcsec == pytest.approx(arcsec(e.sigma_rad), rel=1e-12)
    assert 0.03 < row.sigma_arcsec < 0.5  # Sec. 2.3.6: better than 0.5 arcsec
    assert row.report_diffs  # and the report check says it differs
    # the total is the baseline's: every other leaf derived from the hardware (docs/budget.md)
    assert r.total.sigma_arcsec == pytest.approx(2.2100, abs=5e-4)


def test_commutation_part_under_coning_is_the_closed_form_drift_over_an_interval():
    """Coning drift (a^2 w / 2)(1 - sin wT / wT) for 10 arcsec at 1 Hz, T = 0.2 s, over a
    5-minute update: 1.333 arcsec/hr x 300 s = 0.111 arcsec (a steady drift adds the same
    angle each interval)."""
    cone = Coning(10 * RAD_PER_ARCSEC, 1.0)
    e = computation_error(DPA, 0.2, 300.0, 3600.0, coning=cone)
    closed = coning_drift_rad_per_s(cone.amplitude_rad, cone.frequency_hz, 0.2) * 300.0
    assert e.commutation_coning_rad == pytest.approx(closed, rel=0.01)
    assert e.sigma_rad == pytest.approx(math.hypot(e.roundoff_rad, e.commutation_rad))
    assert arcsec(e.commutation_limit_cycle_rad) < 0.01  # the limit cycle hardly commutes


def test_truncation_and_short_words_exceed_the_row():
    trunc = computation_error(Arithmetic("fixed", 32, "truncate", 1), 0.2, 300.0, 7200.0)
    assert arcsec(trunc.sigma_rad) > 0.5  # as the Figure 5-4 study's regress claim
    f32 = computation_error(Arithmetic("float32", 32, "round", 1), 0.2, 300.0, 7200.0)
    assert arcsec(f32.sigma_rad) > 1.0


def test_an_interval_between_level1_cycles_is_interpolated_continuously():
    at = {
        t: arcsec(computation_error(DPA, 0.2, t, 7200.0).roundoff_rad)
        for t in (300.0, 300.1, 300.2)
    }
    assert min(at[300.0], at[300.2]) <= at[300.1] <= max(at[300.0], at[300.2])
    assert at[300.1] == pytest.approx(0.5 * (at[300.0] + at[300.2]), rel=1e-9)


def test_budget_leaf_parameters_in_study_units():
    sigma, basis = evaluate_source(
        "computation", {"interval": 600.0, "word_bits": 32, "limit_cycle_rate": 0.005 * RAD_PER_DEG}
    )
    assert sigma == pytest.approx(computation_error(DPA, 0.2, 600.0, 7200.0).sigma_rad)
    assert "32-bit fixed, round" in basis and "600 s update" in basis


@pytest.mark.parametrize(
    "line, fragment",
    [
        ("word_bits: 7", "word_bits"),
        ("word_bits: 65", "word_bits"),
        ("renormalize_every: -1", "renormalize_every"),
        ("arithmetic: decimal", "arithmetic"),
        ("rounding: nearest", "rounding"),
        ("duration: 5 min", "duration"),
        ("level1_period: 0 s", "level1_period"),
    ],
)
def test_bad_computation_leaf_is_a_one_line_error(pads, tmp_path, line, fragment):
    study = tmp_path / "bad.yaml"
    study.write_text(
        f"schema: pads-budget/1\nbase: {BASELINE}\nreplace:\n"
        "  - {id: computation, name: Computation, model: computation, "
        f"interval: 5 min, {line}}}\n"
    )
    result = pads("budget", str(study))
    assert result.exit_code == 2, result.stdout + result.stderr
    assert fragment in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert pads.runs() == []


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    return tmp_path / "pads" / "computation"


def test_the_cached_row_is_the_computed_row_bit_for_bit(empty_cache):
    fresh = computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
    first = computation_error(DPA, 0.2, 600.0, 7200.0)
    [entry] = list(empty_cache.iterdir())  # written whole, nothing left beside
    again = computation_error(DPA, 0.2, 600.0, 7200.0)
    assert fresh == first == again
    doc = json.loads(entry.read_text())
    assert doc["key"] == entry.stem and doc["roundoff_rad"] == fresh.roundoff_rad
    # another input is another entry
    computation_error(Arithmetic("fixed", 32, "truncate", 1), 0.2, 600.0, 7200.0)
    assert len(list(empty_cache.iterdir())) == 2


@pytest.mark.parametrize(
    "tamper",
    [
        lambda d: "not json {",
        lambda d: json.dumps({**d, "roundoff_rad": 1.0e-3}).replace(d["key"], "0" * 64),
        lambda d: json.dumps({**d, "roundoff_rad": float("nan")}),
        lambda d: json.dumps({**d, "roundoff_rad": -1.0}),
        lambda d: json.dumps({**d, "roundoff_rad": "1e-3"}),
        lambda d: json.dumps({**d, "extra": 1}),
        lambda d: json.dumps({**d, "format": "pads-computation-row/0"}),
        lambda d: json.dumps(d) + " " * computation.CACHE_MAX_BYTES,
        lambda d: json.dumps([d]),
    ],
)
def test_an_entry_that_is_not_exactly_what_was_written_is_recomputed(empty_cache, tamper):
    right = computation_error(DPA, 0.2, 600.0, 7200.0)
    [entry] = list(empty_cache.iterdir())
    entry.write_text(tamper(json.loads(entry.read_text())))
    assert computation_error(DPA, 0.2, 600.0, 7200.0) == right
    assert json.loads(entry.read_text())["roundoff_rad"] == right.roundoff_rad  # rewritten


def test_a_cache_that_cannot_be_written_is_no_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))  # a file where the folder would be
    assert computation_error(DPA, 0.2, 600.0, 7200.0) == computation_error(
        DPA, 0.2, 600.0, 7200.0, cache=False
    )
