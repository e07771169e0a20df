"""A synthetic geosynchronous environment for unit tests of the simulation core: circular
equatorial orbit in closed form, Earth velocity fixed, the Table 3-5 positions as printed."""

import numpy as np

from pads_models.analyses import simulation as sim
from pads_models.ground.astro import lvlh_from_eci
from pads_models.ground.rotations import esp_from_dcm, unit_vector

TABLE_3_5 = np.array(
    [
        (78.54330, 45.96600, 0.658),
        (310.06800, 45.14770, 1.349),
        (89.26005, 44.94430, 1.931),
        (50.47560, 49.73100, 2.192),
        (13.66217, 60.53530, 2.404),
        (165.40950, 61.93130, 2.432),
        (31.96755, 89.08570, 2.508),
        (1.83834, 58.96300, 2.561),
        (319.44300, 62.44170, 2.626),
        (222.79650, 74.29170, 2.72),
        (20.89740, 60.05770, 2.807),
        (55.12425, 47.67570, 2.838),
        (295.97700, 45.04830, 2.849),
        (268.95300, 51.48900, 2.861),
        (322.05300, 70.40270, 2.897),
        (9.64608, 56.34630, 2.898),
        (257.17500, 65.75630, 3.052),
        (230.24550, 71.95230, 3.1),
        (27.98805, 63.51330, 3.216),
        (134.22195, 48.16930, 3.312),
        (245.88150, 61.57930, 3.346),
        (8.76851, 53.71300, 3.388),
        (262.41600, 52.33930, 3.41),
        (45.58380, 53.36970, 3.439),
    ]
)
GEO_RADIUS_M = 42_164_170.0
EARTH_RATE_RAD_PER_S = 7.2921159e-5


def geo_environment(config: sim.SimulationConfig, longitude_rad: float = 0.0) -> sim.Environment:
    n_steps = config.n_updates * config.steps_per_update
    t = np.arange(n_steps + 1) * config.level1_s

    def state(times):
        ang = longitude_rad + EARTH_RATE_RAD_PER_S * times
        r = GEO_RADIUS_M * np.stack([np.cos(ang), np.sin(ang), 0 * ang], -1)
        v = GEO_RADIUS_M * EARTH_RATE_RAD_PER_S * np.stack([-np.sin(ang), np.cos(ang), 0 * ang], -1)
        return r, v

    r, v = state(t)
    t_updates = (np.arange(config.n_updates) + 1) * config.update_interval_s
    velocity = np.array([0.0, 29.78e3, 0.0]) + state(t_updates)[1]
    ra, dec, mag = TABLE_3_5.T
    return sim.Environment(
        t,
        esp_from_dcm(lvlh_from_eci(r, v)),
        velocity,
        unit_vector(np.radians(ra), np.radians(dec)),
        mag,
        np.ones((config.n_updates, len(mag)), bool),
    )
