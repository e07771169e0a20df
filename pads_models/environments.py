"""A simulation study's environment (orbit, catalogue, rules, truth sky, availability) for a
library configuration, shared by the simulation kind's plan and the model-level API
(``pads_models.model``)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from pads_models.errors import PadsError, StudyError

if TYPE_CHECKING:
    from pads_models.analyses.simulation import Environment, SimulationConfig
    from pads_models.study.loader import Study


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
