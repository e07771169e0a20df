"""The flight algorithms in the flight computer's arithmetic inside the closed-loop
simulation (report Sec. 2.3.5, 5.0: the DPA's double precision on 16-bit words; Sec. 5.1,
5.3): ``flight.gyro_reference`` and ``flight.filter``."""

from dataclasses import replace

import numpy as np
import pytest

from pads_models.analyses import simulation as sim
from pads_models.flight.word import Arithmetic
from pads_models.units import RAD_PER_ARCSEC

from .sim_env import geo_environment

SEEDS = np.random.SeedSequence(11).spawn(6)
CONFIG = sim.SimulationConfig(duration_s=5400.0)


def run(gyro_reference=None, filt=None):
    config = replace(CONFIG, flight=sim.FlightComputerConfig(gyro_reference, filt))
    return sim.simulate_batch(config, geo_environment(config), SEEDS)


@pytest.fixture(scope="module")
def exact():
    return run()


def steady_arcsec(res, last=6):
    """RSS over the runs and the last updates of the post-update error (arcsec)."""
    e = res.updates["error_post_rad"][:, -last:]
    return float(np.sqrt(np.nanmean(np.sum(e**2, -1)))) / RAD_PER_ARCSEC


def test_float64_given_explicitly_is_the_default_bit_for_bit(exact):
    again = run(None, None)
    for key in ("error_post_rad", "sigma_rad", "bias_hat_rad_per_s"):
        assert np.array_equal(again.updates[key], exact.updates[key], equal_nan=True)


def test_the_dpa_arithmetic_costs_nothing_measurable(exact):
    """32-bit fixed point in both algorithms (the DPA's double precision): the steady state
    within a few percent of float64 and the filter's sigma within 0.5 %."""
    dpa = Arithmetic("fixed", 32, "round", 1)
    res = run(dpa, dpa)
    assert not any(res.failure)
    assert steady_arcsec(res) == pytest.approx(steady_arcsec(exact), rel=0.05)
    assert np.nanmax(np.abs(res.updates["sigma_rad"] / exact.updates["sigma_rad"] - 1)) < 5e-3


def test_a_24_bit_gyro_reference_ruins_the_attitude(exact):
    """Figure 5-4's point: 24-bit words lose the attitude increments (tens of arcsec per
    update), far beyond the 6.24 arcsec requirement; the filter cannot remove it."""
    res = run(Arithmetic("fixed", 24, "round", 1), None)
    assert steady_arcsec(res) > 10 * steady_arcsec(exact)
    assert steady_arcsec(res) > 6.24


def test_a_24_bit_filter_loses_its_covariance_and_says_so():
    """The converged attitude variance, (3 arcsec)^2, is a few LSBs of a 24-bit word scaled
    for the initial 0.114 deg: the covariance rounds to a singular matrix and the run stops,
    with the reason, while the batch goes on."""
    res = run(None, Arithmetic.of("fixed", 24))
    lost = [r for r, f in enumerate(res.failure) if f]
    assert lost and all(
        "not positive definite in the filter's 24-bit fixed-point words" in res.failure[r]
        for r in lost
    )
    assert np.all(np.isnan(res.updates["error_post_rad"][lost, -1]))


def test_float32_filter_holds(exact):
    res = run(None, Arithmetic.of("float32"))
    assert not any(res.failure)
    assert steady_arcsec(res) == pytest.approx(steady_arcsec(exact), rel=0.02)


def test_the_library_refuses_a_filter_word_float64_cannot_hold():
    with pytest.raises(ValueError, match="flight.filter.word_bits.*53"):
        sim.FlightComputerConfig(None, Arithmetic("fixed", 60, "round", 1))


@pytest.mark.parametrize(
    "sets, fragment",
    [
        (["flight.filter.word_bits=60"], "flight.filter.word_bits"),
        (["flight.filter.arithmetic=float32", "flight.filter.word_bits=16"], "flight.filter"),
        (["flight.gyro_reference.renormalize_every=-1"], "flight.gyro_reference.renormalize_every"),
        (["flight.gyro_reference.arithmetic=decimal"], "flight.gyro_reference.arithmetic"),
        (["flight.filter.rounding=nearest"], "flight.filter.rounding"),
        (["flight.filter.renormalize_every=1"], "flight.filter.renormalize_every"),
    ],
)
def test_bad_arithmetic_keys_are_one_line_errors(pads, sets, fragment):
    args = [a for s in sets for a in ("--set", s)]
    result = pads("simulate", "--set", "run.runs=2", *args)
    assert result.exit_code == 2, result.stderr
    assert fragment in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert pads.runs() == []
