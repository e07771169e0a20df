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
errors; a study's own environment is ``study_environment``.  The same configuration, seed and
environment give the bits ``pads simulate`` gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from pads_models.errors import PadsError, StudyError
from pads_models.units import clip

if TYPE_CHECKING:
    from pads_models.analyses.covariance import CovarianceAnalysis
    from pads_models.analyses.simulation import BatchResult, Environment, SimulationConfig
    from pads_models.study.loader import Study

ENVIRONMENT_SCHEMA = "pads-simulation/1"


@dataclass(frozen=True)
class Setting:
    """A simulation's environment with what it was built from: the orbit, catalogue and rules
    (``study.environment.Sky``), the availability of the stars at the selection times, and
    the catalogue's directions at the epoch (n_stars, 3)."""

    sky: object
    env: Environment
    availability: object
    stars_eci: object


def study_environment(study: Study, config: SimulationConfig, check=None) -> Setting:
    """The environment of a simulation (or covariance) study's ``environment:`` section for
    ``config``: the orbit, catalogue and rules (the gimbal limits are the config tracker's),
    the truth sky and the availability at the selection times.  ``check()`` is called before
    the truth sky is read (a memory check).  Refuses a set-up in which some update finds no
    star."""
    from pads_models.analyses import simulation as sim
    from pads_models.ground import catalog
    from pads_models.study import environment

    e = study.model.environment
    s = environment.sky(
        study,
        e.orbit,
        e.start,
        config.duration_s,
        e.catalog,
        study.model.tracker,
        e.exclusions,
        where="environment.orbit",
    )
    t = config.tracker
    s = replace(
        s,
        rules=replace(
            s.rules, outer_limit_rad=t.outer_limit_rad, inner_limit_rad=t.inner_limit_rad
        ),
    )
    stars = catalog.directions_eci(s.catalog, s.epoch.jd_tt)
    if check is not None:
        check()
    sky = environment.truth_sky(study, e.sky, s.epoch, s.catalog, stars, t.search.raster_step_rad)
    try:
        env, availability = sim.build_environment(
            s.orbit,
            stars,
            s.magnitudes,
            s.mag_limit,
            s.rules,
            config,
            e.aberration,
            tuple(s.catalog.ids),
            sky,
        )
    except ValueError as exc:  # SGP4 failing during the span
        raise StudyError(study.file, str(exc), "environment.orbit") from None
    setting = Setting(s, env, availability, stars)
    check_stars(setting, config)
    return setting


def check_stars(setting: Setting, config: SimulationConfig) -> None:
    """Refuse a set-up in which some update finds no star (nominal attitude), saying when
    and which rules removed the stars."""
    import erfa
    import numpy as np

    from pads_models.analyses import availability as av

    usable = setting.env.usable.any(axis=1)
    if usable.all():
        return
    s = setting.sky
    u = int(np.argmin(usable))
    t = float(setting.availability.t_s[u])
    at = av.analyse(
        s.orbit,
        np.asarray(config.tracker.C_tracker_from_pads),
        setting.stars_eci,
        s.magnitudes,
        s.mag_limit,
        s.rules,
        np.array([t]),
    )
    why = ", ".join(f"{rule} removes {int(v.sum())}" for rule, v in at.removed.items())
    y, mo, d, frac = erfa.jd2cal(s.epoch.jd_utc + t / 86400.0, 0.0)
    h = frac * 24
    raise PadsError(
        f"{s.catalog_label}: no star is available to select at t = {t / 60:.1f} min "
        f"({y:04d}-{mo:02d}-{d:02d}T{int(h):02d}:{int(h * 60) % 60:02d}Z, for the update at "
        f"{(u + 1) * config.update_interval_s / 60:g} min): of {len(at.kept)} stars "
        f"brighter than {s.mag_limit:g}, {int(at.in_field.sum())} are inside the gimbal "
        f"field of regard; {why} (check the catalog, tracker limits and exclusions)"
    )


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
    from pads_models.study.schemas.simulation import simulation_config

    if not isinstance(study, Study):
        study = load_study(study)
    if study.kind not in ("simulation", "covariance"):
        raise PadsError(
            f"study: expected a simulation or covariance study, got a {study.kind} study"
        )
    m = study.model
    config = simulation_config(m.run, m.vehicle, m.gyro, m.tracker, m.filter, m.flight)
    setting = study_environment(study, config)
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
    return study_environment(study, config).env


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
    from pads_models.analyses import simulation as sim
    from pads_models.kinds.simulation import run_seeds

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
    seeds = run_seeds(seed, 0, runs)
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
