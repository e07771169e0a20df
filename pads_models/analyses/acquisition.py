"""Star acquisition in the closed-loop simulation: what the SSU locks on when the tracker
reaches the selected star (report Sec. 2.1, 2.3.1, 4.1.1 "Video Processor", 5.2.1
"Acquisition"; the physics is ``hardware.star_search``).

The gimbals are commanded to the predicted direction of the selected star (the flight
software's attitude estimate, aberrated, Sec. 5.2.2) and the field is centred there.  The
true target and the sky stars near it fall at their true offsets; each star in the field
gives a Poisson count per dwell and the largest count at or above the threshold is locked.
Outcomes (``OUTCOMES``):

* ``target``: the tracker tracks the selected star;
* ``wrong_star``: another star's pulse was the larger; the tracker tracks that star while the
  flight software predicts the target (the residual test of the filter has to catch it);
* ``missed``: no pulse above the threshold; the raster is repeated (``retries``) while a
  raster and the pull-in still fit before the update, then the update is skipped;
* ``none``: no star was selected (or the run had already failed).

Initial acquisition (Sec. 2.1: "For spacecraft attitude uncertainty less than the 0.5 x 0.5
deg tracker optical FOV ... star acquisition will occur without a search procedure"): when
``pattern_sigmas`` times the filter's 1-sigma of the star's position in the field
(``field_sigma_rad``) exceeds the field half-width (``gimbal_search: auto``), a miss of the
first field goes on as the gimbal search pattern (``star_search.spiral_offsets`` out to that
radius, nearest fields first): a slew to each field at the slew rate and a raster there,
until a star is detected, the target or not, or the time to the update runs out; a field
centred beyond a gimbal stop is passed over.  The first
field is the plain acquisition, so a search costs nothing when the star is where predicted.

Computation: the first field of every run is vectorised over the runs with the padded
neighbour lists of the environment (the sky stars within the field's half-diagonal plus
``field_half_width`` of each catalogue star: exact while the pointing error is below the
half-width).  A run pointing farther off, and the gimbal search, look at the whole sky, run
by run (rare).  Counts come from each run's own acquisition generator, so a run's draws
depend on that run alone; a lone star in the field whose mean count is more than
``SURE_SIGMAS`` (8) standard deviations above the threshold (every Table 3-5 star) is locked
without a draw: it would be missed with a probability below 1e-15.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models.flight.tracker_reference import (
    INNER_LIMIT_RAD,
    OUTER_LIMIT_RAD,
    gimbal_angles,
    sensor_axes,
    within_gimbal_limits,
)
from pads_models.ground.rotations import skew
from pads_models.hardware import star_search
from pads_models.hardware.star_search import SearchConfig

OUTCOMES = ("none", "target", "wrong_star", "missed")
NONE, TARGET, WRONG_STAR, MISSED = range(4)
SURE_SIGMAS = 8.0  # a lone star this far above the threshold is locked without a draw


@dataclass(frozen=True)
class Scene:
    """One update's acquisition, per run (n,); directions in tracker axes."""

    star: np.ndarray  # selected catalogue star, -1: none
    boresight: np.ndarray  # (n, 3) commanded field centre: the predicted direction
    target: np.ndarray  # (n, 3) the target's true direction
    tracker_from_eci: np.ndarray  # (n, 3, 3) true C_tracker_from_pads A(p) at the search
    sky_eci: np.ndarray  # (n_sky, 3) sky directions, aberrated
    sigma_rad: np.ndarray  # (n,) the filter's 1 sigma of the target's field position
    available_s: np.ndarray  # (n,) from the end of the slew to the update


@dataclass(frozen=True)
class Acquisition:
    """What each run's acquisition gave (n,)."""

    outcome: np.ndarray  # index into OUTCOMES
    locked_sky: np.ndarray  # sky index of the star of a wrong-star lock, else -1
    time_s: np.ndarray  # rasters, gimbal-search slews and pull-in (NaN: none)
    fields: np.ndarray  # field positions searched
    rasters: np.ndarray  # rasters made (retries included)
    gimbal_search: np.ndarray  # bool: the gimbal search pattern was in force


def field_sigma_rad(
    boresight: np.ndarray, C_tracker_from_pads: np.ndarray, P_attitude: np.ndarray
) -> np.ndarray:
    """The filter's 1 sigma (rad) of a star's position in the field, along the worse SSU
    axis: sqrt of the larger eigenvalue of J P_att J^T, J = [x1'; n] [u x] C (2 x 3) at the
    predicted direction u (n, 3); P_att (n, 3, 3)."""
    axes = sensor_axes(*gimbal_angles(boresight))[..., [0, 2], :]
    J = axes @ skew(boresight) @ C_tracker_from_pads
    S = J @ P_attitude @ np.swapaxes(J, -1, -2)
    a, b, d = S[..., 0, 0], S[..., 0, 1], S[..., 1, 1]
    return np.sqrt(np.maximum(0.5 * (a + d) + np.sqrt((0.5 * (a - d)) ** 2 + b**2), 0.0))


def searching(sigma_rad: np.ndarray, search: SearchConfig) -> np.ndarray:
    """Where the gimbal search pattern is in force (``gimbal_search``: auto when
    pattern_sigmas x sigma exceeds the field half-width)."""
    if search.gimbal_search == "always":
        return np.ones(np.shape(sigma_rad), bool)
    if search.gimbal_search == "never":
        return np.zeros(np.shape(sigma_rad), bool)
    return search.pattern_sigmas * sigma_rad > search.field_half_width_rad


def acquire(
    scene: Scene,
    env,
    search: SearchConfig,
    slew_rate_rad_per_s: float,
    rngs: list,
    limits_rad: tuple[float, float] = (OUTER_LIMIT_RAD, INNER_LIMIT_RAD),
) -> Acquisition:
    """Every run's acquisition; ``env`` gives the magnitudes, the neighbour lists and each
    catalogue star's own sky entry (``simulation.Environment``); ``limits_rad`` the gimbal
    stops (outer, inner) that the gimbal search pattern cannot pass."""
    n = len(scene.star)
    valid = scene.star >= 0
    s = np.maximum(scene.star, 0)
    nb = env.neighbour_index[s]  # (n, k)
    u = np.concatenate(
        [
            scene.target[:, None],
            np.einsum("rij,rkj->rki", scene.tracker_from_eci, scene.sky_eci[np.maximum(nb, 0)]),
        ],
        1,
    )
    d1, d3 = star_search.field_offsets(scene.boresight, u)
    listed = np.concatenate([valid[:, None], (nb >= 0) & valid[:, None]], 1)
    present = star_search.in_field(d1, d3, search) & listed
    mu = np.where(
        present,
        star_search.mean_counts(
            np.concatenate(
                [env.star_magnitude[s][:, None], env.sky_magnitude[np.maximum(nb, 0)]], 1
            ),
            search,
        ),
        0.0,
    )
    far = np.sum(scene.boresight * scene.target, -1) < math.cos(search.field_half_width_rad)
    search_on = searching(scene.sigma_rad, search) & valid
    vector = valid & ~far
    attempts = 1 + search.retries
    threshold = star_search.threshold_counts(search)
    counts = np.broadcast_to(mu[:, None, :], (n, attempts, mu.shape[1])).copy()
    sure = (present.sum(1) == 1) & (mu[:, 0] - SURE_SIGMAS * np.sqrt(mu[:, 0]) > threshold)
    for r in np.flatnonzero(vector & ~sure):
        counts[r] = rngs[r].poisson(mu[r], (attempts, mu.shape[1]))
    locks = star_search.lock(counts, present[:, None, :], threshold)
    raster, settle = search.raster_s, search.settle_s
    allowed = (np.arange(attempts) + 1) * raster + settle <= scene.available_s[:, None]
    allowed[:, 0] = True  # the selection allowed for one raster
    allowed &= ~search_on[:, None] | (np.arange(attempts) == 0)
    hit = (locks >= 0) & allowed
    first = np.argmax(hit, 1)
    found = hit.any(1)
    which = locks[np.arange(n), first]
    outcome = np.where(
        ~valid, NONE, np.where(~found, MISSED, np.where(which == 0, TARGET, WRONG_STAR))
    )
    locked = np.full(n, -1)
    if nb.shape[1]:
        locked = np.where(outcome == WRONG_STAR, nb[np.arange(n), np.maximum(which - 1, 0)], -1)
    rasters = np.where(found, first + 1, allowed.sum(1))
    time_s = np.where(valid, rasters * raster + np.where(found, settle, 0.0), np.nan)
    fields = valid.astype(int)
    for r in np.flatnonzero(valid & (far | (search_on & ~found))):
        start = 0 if far[r] else 1
        o, k, t_r, f_r, n_r = _whole_sky(
            r,
            scene,
            env,
            search,
            slew_rate_rad_per_s,
            rngs[r],
            bool(search_on[r]),
            start,
            raster * start,
            limits_rad,
        )
        outcome[r], locked[r], time_s[r], fields[r] = o, k, t_r, f_r
        rasters[r] = n_r + start
    return Acquisition(outcome, locked, time_s, fields, np.where(valid, rasters, 0), search_on)


def _whole_sky(
    r: int,
    scene: Scene,
    env,
    search: SearchConfig,
    slew_rate_rad_per_s: float,
    rng,
    pattern: bool,
    start: int,
    t0_s: float,
    limits_rad: tuple[float, float],
):
    """One run's acquisition against the whole sky, from field ``start`` of the gimbal
    search pattern (or of the repeated first field), ``t0_s`` already spent: (outcome,
    locked sky index, time, fields searched, rasters made here).  A field whose centre is
    beyond a gimbal stop is passed over (the slew goes on to the next one)."""
    c, target = scene.boresight[r], scene.target[r]
    sigma = min(scene.sigma_rad[r], 0.1)  # beyond ~6 deg the small-angle pattern fails
    offsets = (
        star_search.spiral_offsets(search.pattern_sigmas * sigma, search)
        if pattern
        else np.zeros((1 + search.retries, 2))
    )
    reach = math.sqrt(2.0) * float(np.abs(offsets).max()) + search.field_half_diagonal_rad
    u_sky = scene.sky_eci @ scene.tracker_from_eci[r].T
    cand = np.flatnonzero(u_sky @ c >= math.cos(reach))
    own = env.sky_self[scene.star[r]] if env.sky_self is not None else -1
    cand = cand[(cand != own) & (u_sky[cand] @ target < math.cos(search.raster_step_rad))]
    u = np.vstack([target[None], u_sky[cand]])
    mu = star_search.mean_counts(
        np.concatenate([[env.star_magnitude[scene.star[r]]], env.sky_magnitude[cand]]), search
    )
    threshold = star_search.threshold_counts(search)
    centres = star_search.field_centre(c, offsets) if pattern else np.tile(c, (len(offsets), 1))
    reachable = (
        within_gimbal_limits(centres, *limits_rad) if pattern else np.ones(len(offsets), bool)
    )
    t, made, last = t0_s, 0, start - 1
    for i in range(start, len(offsets)):
        if not reachable[i]:
            continue
        move = (
            float(np.abs(offsets[i] - offsets[last]).max()) / slew_rate_rad_per_s
            if last >= 0
            else 0.0
        )
        if i and t + move + search.raster_s + search.settle_s > scene.available_s[r]:
            break
        t += move + search.raster_s
        made, last = made + 1, i
        d1, d3 = star_search.field_offsets(centres[i], u)
        present = star_search.in_field(d1, d3, search) & (u @ centres[i] > 0)
        w = int(star_search.lock(rng.poisson(mu), present, threshold))
        if w >= 0:
            return (
                TARGET if w == 0 else WRONG_STAR,
                -1 if w == 0 else int(cand[w - 1]),
                t + search.settle_s,
                start + made if pattern else 1,
                made,
            )
    return MISSED, -1, t, start + made if pattern else 1, made


def run_counts(updates: dict) -> dict:
    """Per run (n_runs,), from a batch's update arrays (``simulation.UPDATE_FIELDS``): the
    acquisitions by outcome, the residual test's rejections (of wrong-star locks and of the
    target), the wrong-star locks the filter used, the updates a run alive went without a
    measurement (missed, rejected, out of the SSU's linear range, or no star selected), the
    gimbal searches, the filter's resets after rejections and the acquisition times."""
    o, gated, used = updates["acquisition"], updates["gated"], updates["measured"]
    attempted = o != NONE
    wrong, target = o == WRONG_STAR, o == TARGET
    alive = np.isfinite(updates["error_post_rad"][..., 0])
    time_s = np.where(attempted, updates["acquisition_time_s"], np.nan)
    with np.errstate(invalid="ignore"):
        return {
            "n_acquisitions": attempted.sum(1),
            "n_target_locks": target.sum(1),
            "n_wrong_star_locks": wrong.sum(1),
            "n_wrong_star_rejected": (wrong & gated).sum(1),
            "n_wrong_star_accepted": (wrong & used).sum(1),
            "n_target_rejected": (target & gated).sum(1),
            "n_missed": (o == MISSED).sum(1),
            "n_skipped": (alive & ~used).sum(1),
            "n_gimbal_searches": (updates["gimbal_search"] & attempted).sum(1),
            "n_filter_resets": updates["filter_reset"].sum(1),
            "fields_searched_max": updates["fields_searched"].max(1),
            "acquisition_time_sum_s": np.nansum(time_s, 1),
            "acquisition_time_max_s": np.where(
                attempted.any(1), np.max(np.where(attempted, time_s, -np.inf), 1), np.nan
            ),
        }
