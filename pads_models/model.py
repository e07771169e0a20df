"""The model-level API: build and run a simulation or a covariance analysis from the library's
configuration (``SimulationConfig``) and an environment, without a study file.

    import pads_models as pads
    config = pads.SimulationConfig(duration_s=1800.0)
    env = pads.environment(config, orbit={"type": "geo"}, catalog={"source": "table-3-5"})
    batch = pads.simulation(config, env, runs=10, seed=1)      # a BatchResult
    analysis = pads.covariance(config, env)                    # a CovarianceAnalysis
    setup = pads.simulation_setup("builtin:simulate/geo_baseline")  # a study's set-up

The environment's sections are those of a simulation study's ``environment:`` (orbit, start,
catalog, sky, exclusions, aberration), validated by the same schema with the same one-line
errors; a study's own environment is ``Study.simulation_setting``.  The same configuration,
seed and environment give the bits ``pads simulate`` gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pads_models.errors import PadsError
from pads_models.units import clip

if TYPE_CHECKING:
    from pads_models.analyses.covariance import CovarianceAnalysis
    from pads_models.analyses.simulation import BatchResult, Environment, SimulationConfig

ENVIRONMENT_SCHEMA = "pads-simulation/1"


@dataclass(frozen=True)
class SimulationSetup:
    """What a simulation or covariance study sets up: the library configuration, the
    environment, the runs and the seed, and the orbit, catalogue and rules the environment
    was built from (``study.environment.Sky``)."""

    config: SimulationConfig
    environment: Environment
    runs: int
    seed: int
    sky: object


def simulation_setup(study) -> SimulationSetup:
    """The set-up of a simulation or covariance study (a ``Study``, or anything
    ``load_study`` takes): ``simulation(setup.config, setup.environment, runs=setup.runs,
    seed=setup.seed)`` gives the runs ``pads simulate`` makes of it."""
    from pads_models.api import load_study
    from pads_models.study.loader import Study

    if not isinstance(study, Study):
        study = load_study(study)
    if study.kind not in ("simulation", "covariance"):
        raise PadsError(
            f"study: expected a simulation or covariance study, got a {study.kind} study"
        )
    m = study.model
    config = m.simulation_config()
    setting = study.simulation_setting(config)
    return SimulationSetup(config, setting.env, m.run.runs, m.run.seed, setting.sky)


def environment(
    config: SimulationConfig,
    *,
    orbit=None,
    start: str | None = None,
    catalog=None,
    sky=None,
    exclusions=None,
    aberration: str | None = None,
    folder=None,
) -> Environment:
    """The environment every run of ``config`` shares, from the sections of a simulation
    study's ``environment:`` (mappings or texts with units, as a study file writes them;
    None: the study's default): ``orbit`` (``{"type": "geo", "longitude": "0 deg"}``, a
    sun-synchronous, equatorial, Kepler or TLE orbit), ``start`` (UTC), ``catalog``
    (``{"source": "table-3-5", "mag_limit": 3.5}``, a built-in name or a file), ``sky`` (the
    truth sky searched, ``"none"`` for none), ``exclusions`` and ``aberration``.  Relative
    paths resolve against ``folder`` (the working folder by default)."""
    from pads_models.api import load_study

    _check_config(config)
    section = {
        key: value
        for key, value in (
            ("orbit", orbit),
            ("start", start),
            ("catalog", catalog),
            ("sky", sky),
            ("exclusions", exclusions),
            ("aberration", aberration),
        )
        if value is not None
    }
    study = load_study(
        {"schema": ENVIRONMENT_SCHEMA, "environment": section}, kind="simulation", folder=folder
    )
    return study.simulation_setting(config).env


def simulation(
    config: SimulationConfig,
    environment: Environment,
    *,
    runs: int = 20,
    seed: int = 1,
    segment_s: float | None = None,
) -> BatchResult:
    """The Monte Carlo batch of ``runs`` runs of ``config`` in ``environment``: run i draws
    from ``SeedSequence(seed).spawn(runs)[i]`` (the seeds of a study's ``run.seed``), the
    whole duration at once or ``segment_s`` of simulated time at a time (the same bits).
    Returns the arrays of every update, the decimated steps, the failures and the
    dispersions (``simulation.BatchResult``)."""
    import numpy as np

    from pads_models.analyses import simulation as sim

    _check_config(config)
    _check_environment(environment, config)
    _check_whole("runs", runs, 1)
    _check_whole("seed", seed, 0)
    if segment_s is not None and not (
        isinstance(segment_s, (int, float))
        and not isinstance(segment_s, bool)
        and math.isfinite(segment_s)
        and segment_s > 0
    ):
        raise PadsError(
            f"segment_s: expected a positive number of seconds or None, got {clip(repr(segment_s))}"
        )
    seeds = np.random.SeedSequence(seed).spawn(runs)
    return sim.joined(list(sim.simulate_segments(config, environment, seeds, segment_s)))


def covariance(
    config: SimulationConfig, environment: Environment, *, limit_cycle_phases: int = 4
) -> CovarianceAnalysis:
    """The linear covariance analysis of ``config`` in ``environment``
    (``covariance.analyse``): the true and filter covariances and each error source's
    share at every update."""
    from pads_models.analyses import covariance as cov

    _check_config(config)
    _check_environment(environment, config)
    _check_whole("limit_cycle_phases", limit_cycle_phases, 1)
    return cov.analyse(config, environment, limit_cycle_phases=limit_cycle_phases)


def error_sources() -> list[dict]:
    """Every error source of the truth (``pads_models.sources``): name, kind, assembly,
    description, parameters (the configuration ``key``, ``unit``, ``default``, ``study_key``,
    report ``reference``), the filter's ``treatment`` (and the ``state`` that estimates it)
    and the Table 3-1 ``budget_id``, as plain JSON values."""
    from pads_models import sources
    from pads_models.analyses.simulation import SimulationConfig

    return sources.error_sources(SimulationConfig())


def _check_config(config) -> None:
    from pads_models.analyses.simulation import SimulationConfig

    if not isinstance(config, SimulationConfig):
        raise PadsError(f"config: expected a SimulationConfig, got {clip(repr(config))}")


def _check_environment(environment, config) -> None:
    from pads_models.analyses.simulation import Environment

    if not isinstance(environment, Environment):
        raise PadsError(
            f"environment: expected an Environment (from pads.environment), got "
            f"{clip(repr(environment))}"
        )
    if environment.usable.shape[0] != config.n_updates:
        raise PadsError(
            f"environment: built for {environment.usable.shape[0]} updates, the config has "
            f"{config.n_updates} (build it with this config)"
        )


def _check_whole(name: str, value, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise PadsError(f"{name}: expected a whole number >= {low}, got {clip(repr(value))}")
