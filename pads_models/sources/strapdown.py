"""The strapdown star tracker's error sources (``tracker.type: strapdown``;
``hardware.strapdown``): each star's photon-limited centroid error (NEA), the solution's
constant bias and its low-frequency error.  All three are off with the gimballed tracker
(``base.for_tracker``); the gimballed tracker's sources are off with this one.

The measurement is the frame's attitude as a small-angle error in tracker axes (x,
boresight, z): r = C dtheta + e_nea + bias + lf (``analyses.simulation.measure_strapdown``).
What the covariance analysis does with each:

* ``strapdown_nea``: white, the Shuster-Oh covariance of the update's nominal star set
  (``hardware.strapdown.solution_covariance``), exact to first order;
* ``strapdown_bias``: three constants (random signs, or the one value of ``signs:
  positive``), H_c = I; the filter may consider it (it cannot be told from the attitude:
  only a second attitude sensor would calibrate it), P_c its second moment;
* ``strapdown_low_frequency``: a first-order Gauss-Markov state per axis in the augmented
  state, started stationary (sigma^2), decayed by exp(-T / tau) and refreshed by
  sigma^2 (1 - exp(-2 T / tau)) per update interval T, H_c = I: exact, as the simulation
  propagates it.  The filter may consider it as a Gauss-Markov consider state: P_c
  sigma^2, the same decay and refresh (``consider_decay``), H_c = I.

Their ``pads budget`` formulas (leaves of studies/budget/modern_smallsat.yaml): the tracker-axis
covariance of each, diag(cross^2, about^2, cross^2), in PADS axes through the mount C
(C^T diag C), and of that the largest diagonal: the worst body axis, the one a per-axis
requirement is held to (an RMS over the axes would hide the weak axis about the boresight).
The NEA's is that of a typical frame: ``max_stars`` stars of magnitude ``nea_magnitude``
spread uniformly over the field (``typical_frame_information``)."""

from __future__ import annotations

import math

import numpy as np

from pads_models.ground.tracker_geometry import tracker_mount
from pads_models.sources import base as registry
from pads_models.units import ARCSEC_PER_RAD, RAD_PER_ARCSEC

P = registry.Parameter
SD = "tracker.strapdown"
BIAS = "strapdown_bias"
LOW_FREQUENCY = "strapdown_low_frequency"


def markov_decay(config) -> float:
    """exp(-T / tau) of the low-frequency error over one update interval T."""
    return math.exp(-config.update_interval_s / config.tracker.strapdown.low_frequency_time_s)


def _bias_columns(config, signs, magnitude=None):
    if magnitude is not None:
        if not magnitude > 0:
            return [], [], None
        return [(BIAS, "sdb", i) for i in range(3)], [magnitude] * 3, np.eye(3) * magnitude**2
    bias = np.asarray(config.tracker.strapdown.bias_rad, dtype=float)
    if not np.any(bias != 0):
        return [], [], None
    steps = [float(np.linalg.norm(bias))] * 3
    return [(BIAS, "sdb", i) for i in range(3)], steps, registry.second_moment(bias, signs)


def _low_frequency_sigma(config) -> np.ndarray:
    return np.asarray(config.tracker.strapdown.low_frequency_rad, dtype=float)


def _low_frequency_columns(config, signs, magnitude=None):
    """Its three consider columns (one per tracker axis): sigma^2 each, or a magnitude given
    on every axis."""
    sigma = _low_frequency_sigma(config) if magnitude is None else np.full(3, magnitude)
    if not np.any(sigma > 0):
        return [], [], None
    return [(LOW_FREQUENCY, "sdlf", i) for i in range(3)], list(sigma), np.diag(sigma**2)


def _low_frequency_initial(config, layout, G) -> np.ndarray:
    P = np.zeros((layout.n, layout.n))
    i = np.arange(layout.m0, layout.m0 + 3)
    P[i, i] = _low_frequency_sigma(config) ** 2
    return P


def _low_frequency_process_noise(config, sums, layout, u, M) -> np.ndarray:
    Q = np.zeros((M, layout.n, layout.n))
    i = np.arange(layout.m0, layout.m0 + 3)
    Q[:, i, i] = _low_frequency_sigma(config) ** 2 * (1.0 - markov_decay(config) ** 2)
    return Q


MOUNT = ("tracker.boresight", "tracker.outer_axis")
AXES = ("x", "y", "z")


def typical_frame_information(n_stars: int, half_field_rad: float) -> np.ndarray:
    """E[sum_i (I - b_i b_i^T)] (tracker axes) of ``n_stars`` directions spread uniformly
    over the circular field of half-angle rho about the boresight (the second axis): with
    cos(theta) uniform on [cos rho, 1], E[sin^2 theta] = s = (1 - cos rho)(2 + cos rho) / 3
    and the azimuth uniform, n diag(1 - s/2, s, 1 - s/2).  Times 1/sigma^2 it is the
    expected Shuster-Oh information of a frame of equal stars; its inverse the covariance of
    that typical frame, the frame of mean geometry (the average of the frames' covariances
    is larger by Jensen's inequality: at ten stars by about 6 % across and 17 % about the
    boresight, in variance; tests/test_strapdown_budget.py)."""
    one_minus_c = 2.0 * math.sin(half_field_rad / 2.0) ** 2  # 1 - cos rho, exact when small
    s = one_minus_c * (3.0 - one_minus_c) / 3.0
    return n_stars * np.diag([1.0 - s / 2.0, s, 1.0 - s / 2.0])


def worst_pads_axis(variances_tracker, boresight, outer_axis) -> tuple[float, str]:
    """The 1 sigma (rad) on the worst PADS axis of a diagonal tracker-axis covariance
    diag(variances_tracker) through the mount: the largest diagonal of C^T diag C."""
    C = tracker_mount(boresight, outer_axis)
    pads = np.diag(C.T @ np.diag(np.asarray(variances_tracker, dtype=float)) @ C)
    i = int(np.argmax(pads))
    return math.sqrt(max(pads[i], 0.0)), f"worst PADS axis {AXES[i]}"


def _arcsec(x: float) -> str:
    return f"{x * ARCSEC_PER_RAD:.4g}"


def nea_budget(star_nea_rad, nea_magnitude, max_stars, half_field_rad, boresight, outer_axis):
    """A typical frame's 1 sigma on the worst PADS axis: ``max_stars`` stars of
    ``nea_magnitude`` (each ``star_nea_rad``) uniform over the field."""
    P = star_nea_rad**2 * np.diag(
        np.linalg.inv(typical_frame_information(max_stars, half_field_rad))
    )
    sigma, axis = worst_pads_axis(P, boresight, outer_axis)
    return sigma, (
        f"typical frame: {max_stars} stars of m {nea_magnitude:g} ({_arcsec(star_nea_rad)} "
        f"arcsec each) uniform over a {math.degrees(half_field_rad):.4g} deg half-field: "
        f"{_arcsec(math.sqrt(P[0]))} across, {_arcsec(math.sqrt(P[1]))} about the boresight; "
        f"{axis}"
    )


def _systematic_budget(what: str):
    def budget(sigma_rad, boresight, outer_axis):
        sigma, axis = worst_pads_axis(np.square(sigma_rad), boresight, outer_axis)
        shown = ", ".join(_arcsec(x) for x in sigma_rad)
        return sigma, f"{what} ({shown}) arcsec (x, boresight, z); {axis}"

    budget.__doc__ = f"The {what}'s 1 sigma on the worst PADS axis (random signs: diag sigma^2)."
    return budget


bias_budget = _systematic_budget("bias")
low_frequency_budget = _systematic_budget("low-frequency error")


SOURCES = tuple(
    registry.for_tracker("strapdown", s)
    for s in (
        registry.ErrorSource(
            "strapdown_nea",
            "measurement_noise",
            "tracker",
            "sta_nea",  # a leaf of studies/budget/modern_smallsat.yaml
            "strapdown tracker: each star's photon-limited centroid error (NEA), through the "
            "frame's q-method solution",
            (
                P(f"{SD}.star_nea_rad", "rad", "[L] datasheet NEA per star", f"{SD}.star_nea"),
                P(f"{SD}.nea_magnitude", "magnitude", "[L] datasheet", f"{SD}.nea_magnitude"),
            ),
            magnitude=lambda c: c.tracker.strapdown.star_nea_rad,
            noise_shape=("update", 2),  # two normals per star of the frame (max_stars)
            noise_variance=lambda c, lin: lin.R_nea,
            budget=nea_budget,
            budget_keys=(
                f"{SD}.star_nea",
                f"{SD}.nea_magnitude",
                f"{SD}.max_stars",
                f"{SD}.half_field",
                *MOUNT,
            ),
        ),
        registry.ErrorSource(
            BIAS,
            "constant",
            "tracker",
            "sta_bias",  # a leaf of studies/budget/modern_smallsat.yaml
            "strapdown tracker: the solution's constant bias (tracker axes)",
            (
                P(
                    f"{SD}.bias_rad",
                    "rad",
                    "[L] datasheet bias",
                    f"{SD}.bias",
                    typical=(2 * RAD_PER_ARCSEC, -1 * RAD_PER_ARCSEC, 3 * RAD_PER_ARCSEC),
                ),
            ),
            magnitude=lambda c: float(np.linalg.norm(c.tracker.strapdown.bias_rad)),
            shape=lambda c: (3,),
            draw=lambda c, rng: (
                registry.signs(rng, 3, c.signs) * np.asarray(c.tracker.strapdown.bias_rad)
            ),
            considerable=True,
            columns=_bias_columns,
            needs=("strapdown_nea",),  # the filter needs a measurement noise
            budget=bias_budget,
            budget_keys=(f"{SD}.bias", *MOUNT),
        ),
        registry.ErrorSource(
            LOW_FREQUENCY,
            "measurement_noise",
            "tracker",
            "sta_low_frequency",  # a leaf of studies/budget/modern_smallsat.yaml
            "strapdown tracker: the solution's low-frequency error, first-order Gauss-Markov "
            "per tracker axis",
            (
                P(
                    f"{SD}.low_frequency_rad",
                    "rad",
                    "[L] datasheet low-frequency error",
                    f"{SD}.low_frequency",
                    typical=(3 * RAD_PER_ARCSEC, 5 * RAD_PER_ARCSEC, 3 * RAD_PER_ARCSEC),
                ),
                P(
                    f"{SD}.low_frequency_time_s",
                    "s",
                    "[L] datasheet correlation time",
                    f"{SD}.low_frequency_time",
                ),
            ),
            magnitude=lambda c: float(np.max(_low_frequency_sigma(c))),
            noise_shape=("update", 3),
            considerable=True,
            columns=_low_frequency_columns,
            consider_decay=markov_decay,
            initial_moment=_low_frequency_initial,
            process_noise=_low_frequency_process_noise,
            needs=("strapdown_nea",),  # the filter needs a measurement noise
            budget=low_frequency_budget,
            budget_keys=(f"{SD}.low_frequency", *MOUNT),
        ),
    )
)
