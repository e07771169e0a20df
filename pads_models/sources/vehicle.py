"""The vehicle's error source: the truth initial attitude error (Table 3-6)."""

from __future__ import annotations

import numpy as np

from pads_models.sources import base as registry


def _attitude(config) -> np.ndarray:
    return np.asarray(config.initial_attitude_error_rad, dtype=float)


def _initial_moment(config, layout, G) -> np.ndarray:
    P = np.zeros((layout.n, layout.n))
    P[:3, :3] = registry.second_moment(_attitude(config), config.signs)
    return P


SOURCES = (
    registry.ErrorSource(
        "initial_attitude_error",
        "initial",
        "vehicle",
        None,
        "truth initial attitude error (Table 3-6 roll/pitch/yaw, signs as drawn)",
        (
            registry.Parameter(
                "initial_attitude_error_rad", "rad", "Table 3-6", "vehicle.initial_attitude_error"
            ),
        ),
        magnitude=lambda c: float(_attitude(c).max()),
        shape=lambda c: (3,),
        draw=lambda c, rng: registry.signs(rng, 3, c.signs) * _attitude(c),
        initial_moment=_initial_moment,
    ),
)
