"""The model-level API (docs/api.md "Without a study file"): a simulation or a covariance
analysis from the library's configuration and an environment built from the sections of a
study's ``environment:``, the bits of the study's own run, and one-line errors."""

import numpy as np
import pytest

import pads_models as pads
from pads_models.analyses import covariance as cov
from pads_models.analyses import simulation as sim

from .conftest import ROOT

BASELINE = ROOT / "studies" / "simulate" / "geo_baseline.yaml"


@pytest.fixture(scope="module")
def setup():
    return pads.simulation_setup(pads.load_study(BASELINE, overrides={"run.duration": "30 min"}))


def test_the_study_set_up_and_the_environment_built_from_names_agree(setup):
    """The environment from the baseline's sections, given by name, is the study's own, and
    the runs are the seeds of run.seed: the bits of simulate_batch on the study's set-up."""
    env = pads.environment(
        setup.config,
        orbit={"type": "geo", "longitude": "0 deg"},
        start="2000-03-20T00:00:00Z",
        catalog={"source": "table-3-5", "magnitude": "instrument", "mag_limit": 3.5},
        sky={"source": "bright", "magnitude": "instrument", "mag_limit": 6.0},
    )
    for name in ("velocity_m_per_s", "star_eci", "usable", "sky_eci", "neighbours"):
        assert np.array_equal(getattr(env, name), getattr(setup.environment, name)), name
    batch = pads.simulation(setup.config, env, runs=3, seed=setup.seed)
    assert isinstance(batch, pads.BatchResult)
    seeds = np.random.SeedSequence(setup.seed).spawn(setup.runs)[:3]
    direct = sim.simulate_batch(setup.config, setup.environment, seeds)
    for key, value in direct.updates.items():
        assert value.tobytes() == batch.updates[key].tobytes(), key
    segmented = pads.simulation(setup.config, env, runs=3, seed=setup.seed, segment_s=600.0)
    assert segmented.updates["nees"].tobytes() == batch.updates["nees"].tobytes()


def test_a_covariance_analysis_without_a_study(setup):
    config = pads.SimulationConfig(duration_s=1800.0)
    a = pads.covariance(config, pads.environment(config), limit_cycle_phases=2)
    assert isinstance(a, pads.CovarianceAnalysis) and a.limit_cycle_phases == 2
    b = cov.analyse(setup.config, setup.environment, limit_cycle_phases=2)
    assert a.true_rss_rad.shape == b.true_rss_rad.shape == (6,)
    assert 1.0 < a.true_rss_rad[-1] / 4.848e-6 < 10.0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda c, e: pads.simulation(42, e), "config: expected a SimulationConfig, got 42"),
        (lambda c, e: pads.simulation(c, "geo"), "environment: expected an Environment"),
        (lambda c, e: pads.simulation(c, e, runs=0), "runs: expected a whole number >= 1"),
        (lambda c, e: pads.simulation(c, e, seed=-1), "seed: expected a whole number >= 0"),
        (lambda c, e: pads.simulation(c, e, runs=True), "runs: expected a whole number"),
        (lambda c, e: pads.simulation(c, e, segment_s=-1.0), "segment_s: expected a positive"),
        (
            lambda c, e: pads.covariance(c, e, limit_cycle_phases=0),
            "limit_cycle_phases: expected a whole number >= 1",
        ),
        (
            lambda c, e: pads.covariance(pads.SimulationConfig(duration_s=3600.0), e),
            "environment: built for 6 updates, the config has 12",
        ),
        (
            lambda c, e: pads.environment(c, orbit={"type": "moon"}),
            "environment.orbit: unknown orbit type 'moon'",
        ),
        (
            lambda c, e: pads.environment(c, catalog={"source": "table-3-5", "mag_limit": -5}),
            "no star is available to select",
        ),
        (lambda c, e: pads.simulation_setup("builtin:budget/pads_baseline"), "a budget study"),
    ],
)
def test_bad_arguments_are_one_line_errors(call, message):
    config = pads.SimulationConfig(duration_s=1800.0)
    env = pads.environment(config)
    with pytest.raises(pads.PadsError) as info:
        call(config, env)
    text = str(info.value)
    assert message in text and "\n" not in text
