"""Star acquisition in the closed-loop simulation (report Sec. 2.1, 2.3.1, 5.2.1): raster
timing, the Poisson lock statistics, wrong-star locks and the residual test, missed
acquisitions, the gimbal search of a coarse start, and reproducibility."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from pads_models.analyses import acquisition as acq
from pads_models.analyses import simulation as sim
from pads_models.hardware import star_search as ss
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG

from .conftest import ROOT
from .sim_env import geo_environment

SEEDS = np.random.SeedSequence(7).spawn(4)
# On the synthetic environment (tests/sim_env.py) every run selects star 4 first, then 5, then
# 21 (at 15 min), then alternates between 5 and 21 (test_the_schedule_the_tests_rely_on).
FIRST, LATE = 4, 21


def near(u: np.ndarray, separation_rad: float, angle: float = 0.7) -> np.ndarray:
    """A direction ``separation_rad`` from u, toward ``angle`` about it."""
    a = np.cross(u, [0.0, 0.0, 1.0])
    a /= np.linalg.norm(a)
    return np.cos(separation_rad) * u + np.sin(separation_rad) * (
        np.cos(angle) * a + np.sin(angle) * np.cross(u, a)
    )


def planted(config, star: int, separation_deg: float = 0.2, brighter_mag: float = 1.0):
    """The synthetic environment with one sky star, brighter than ``star`` and next to it."""
    env = geo_environment(config)
    return sim.with_sky(
        env,
        [near(env.star_eci[star], separation_deg * RAD_PER_DEG)],
        [env.star_magnitude[star] - brighter_mag],
        config.tracker.search,
    )


def with_filter(config, **kw):
    return replace(config, filter=replace(config.filter, **kw))


def rss_arcsec(res) -> np.ndarray:
    return np.linalg.norm(res.updates["error_post_rad"], axis=-1) / RAD_PER_ARCSEC


def test_the_schedule_the_tests_rely_on():
    config = sim.SimulationConfig(duration_s=3600)
    res = sim.simulate_batch(config, geo_environment(config), SEEDS)
    assert (res.updates["selected_star"][:, :4] == [FIRST, 5, LATE, 5]).all()


# --------------------------------------------------------------------------- timing


def test_raster_timing_sets_the_acquisition_time():
    """32 x 32 dwells of 1/1200 s and a 0.5 s pull-in: 1.353 s; a 16-step raster of 1 ms
    dwells 0.756 s; a raster that cannot end before the update selects no star."""
    config = sim.SimulationConfig(duration_s=1800)
    env = geo_environment(config)
    res = sim.simulate_batch(config, env, SEEDS)
    np.testing.assert_allclose(res.updates["acquisition_time_s"], 1024 / 1200 + 0.5)
    assert (res.updates["acquisition"] == acq.TARGET).all()
    assert (res.updates["rasters"] == 1).all()
    fast = replace(
        config,
        tracker=replace(config.tracker, search=ss.SearchConfig(raster_steps=16, dwell_s=1e-3)),
    )
    res = sim.simulate_batch(fast, env, SEEDS)
    np.testing.assert_allclose(res.updates["acquisition_time_s"], 0.256 + 0.5)
    slow = replace(
        config, tracker=replace(config.tracker, search=ss.SearchConfig(dwell_s=0.03))
    )  # a 30.7 s raster, 30 s of lead
    res = sim.simulate_batch(slow, env, SEEDS)
    assert (res.updates["selected_star"] == -1).all() and not res.updates["measured"].any()
    assert (res.updates["acquisition"] == acq.NONE).all()


# --------------------------------------------------------------------------- lock statistics


def _scene(n, magnitudes, neighbour_mag=None, available_s=30.0):
    """n runs looking at one star (and one neighbour 0.1 deg away) straight down the
    boresight; tracker axes = ECI."""
    u = np.array([0.0, 1.0, 0.0])
    sky = np.array([near(u, 0.1 * RAD_PER_DEG)]) if neighbour_mag is not None else np.zeros((0, 3))
    env = SimpleNamespace(
        star_magnitude=np.array([magnitudes]),
        sky_magnitude=np.array([] if neighbour_mag is None else [neighbour_mag]),
        sky_self=None,
        neighbour_index=np.array([[0]]) if neighbour_mag is not None else np.zeros((1, 0), int),
    )
    scene = acq.Scene(
        np.zeros(n, int),
        np.tile(u, (n, 1)),
        np.tile(u, (n, 1)),
        np.tile(np.eye(3), (n, 1, 1)),
        sky,
        np.full(n, 1e-5),
        np.full(n, available_s),
    )
    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(3).spawn(n)]
    return scene, env, rngs


def test_a_slightly_brighter_neighbour_wins_as_often_as_poisson_says():
    n, search = 4000, ss.SearchConfig()
    scene, env, rngs = _scene(n, 3.5, neighbour_mag=3.45)
    out = acq.acquire(scene, env, search, 4 * RAD_PER_DEG, rngs)
    p = float(ss.beats_probability(ss.mean_counts(3.45), ss.mean_counts(3.5)))  # 0.83
    wrong = np.mean(out.outcome == acq.WRONG_STAR)
    assert wrong == pytest.approx(p, abs=4 * np.sqrt(p * (1 - p) / n))
    assert (out.locked_sky[out.outcome == acq.WRONG_STAR] == 0).all()
    assert ((out.outcome == acq.TARGET) | (out.outcome == acq.WRONG_STAR)).all()


def test_a_star_at_the_threshold_is_missed_twice_as_the_retry_allows():
    """A +4.5 star (the threshold) is detected in half the rasters: missed after the raster
    and its retry with probability (1 - p)^2; a miss costs both rasters, a lock its raster(s)
    and the pull-in; with no time for the retry, (1 - p)."""
    n, search = 4000, ss.SearchConfig()
    p = float(ss.detection_probability(4.5, search))
    scene, env, rngs = _scene(n, 4.5)
    out = acq.acquire(scene, env, search, 4 * RAD_PER_DEG, rngs)
    missed = out.outcome == acq.MISSED
    q = (1 - p) ** 2
    assert missed.mean() == pytest.approx(q, abs=4 * np.sqrt(q * (1 - q) / n))
    np.testing.assert_allclose(out.time_s[missed], 2 * search.raster_s)
    np.testing.assert_allclose(
        out.time_s[~missed], out.rasters[~missed] * search.raster_s + search.settle_s
    )
    scene, env, rngs = _scene(n, 4.5, available_s=1.5)  # one raster only
    out = acq.acquire(scene, env, search, 4 * RAD_PER_DEG, rngs)
    assert (out.outcome == acq.MISSED).mean() == pytest.approx(1 - p, abs=0.04)
    assert out.rasters.max() == 1


# --------------------------------------------------------------------------- wrong-star locks


def test_a_wrong_star_lock_after_convergence_is_rejected_and_the_update_skipped():
    """A star 1 mag brighter 0.2 deg from star 21 takes the lock at every sighting of 21
    (15 min on); its NIS (~4e4) is far past the gate (27.6): the measurement is rejected, the
    run goes on, 21 does not become the previous star and is not selected next time."""
    config = sim.SimulationConfig(duration_s=3600)
    res = sim.simulate_batch(config, planted(config, LATE), SEEDS)
    u = res.updates
    on_late = u["selected_star"] == LATE
    assert on_late[:, 2].all()
    assert (u["acquisition"][on_late] == acq.WRONG_STAR).all()
    assert (u["locked_sky_star"][on_late] == 0).all()
    assert u["gated"][on_late].all() and not u["measured"][on_late].any()
    assert (u["acquisition"][~on_late] == acq.TARGET).all() and not u["gated"][~on_late].any()
    assert np.nanmin(u["rejected_nis"]) > 1e4
    assert not any(res.failure)
    assert (u["selected_star"][:, 3] != LATE).all()  # 21 avoided at 20 min
    assert (rss_arcsec(res)[:, 6:] < 15).all()  # the estimate is unharmed
    # the smallest separation the gate rejects then: 0.2 deg x sqrt(27.6 / NIS), under one
    # raster step (56 arcsec): every neighbour the SSU resolves is caught once converged
    gate = config.filter.residual_gate_nis
    smallest = 0.2 * RAD_PER_DEG * np.sqrt(gate / np.nanmin(u["rejected_nis"]))
    assert smallest < config.tracker.search.raster_step_rad


def test_without_the_gate_the_wrong_star_corrupts_the_estimate():
    config = with_filter(sim.SimulationConfig(duration_s=3600), residual_gate=None)
    env = planted(config, LATE)
    res = sim.simulate_batch(config, env, SEEDS)
    assert all("innovation far outside its covariance" in f for f in res.failure)  # nis_limit
    assert (res.failed_at_s == 900).all()
    lax = with_filter(config, nis_limit=1e12)
    res = sim.simulate_batch(lax, env, SEEDS)
    assert not any(res.failure)
    assert res.updates["measured"][:, 2].all()  # the wrong star was used
    assert (rss_arcsec(res)[:, 2] > 300).all()  # ~700 arcsec off
    assert (rss_arcsec(res)[:, -1] > 300).all()  # and lost: later stars miss


def test_an_early_wrong_lock_passes_the_gate():
    """At the first sighting (P0 0.114 deg per axis) the same 0.2 deg neighbour gives NIS
    ~3: the gate would reject only separations beyond 0.2 deg x sqrt(27.6 / NIS) ~ 0.6 deg,
    outside the field (half-diagonal 0.354 deg), so no early wrong lock can be caught.  The
    filter then rejects the right stars that follow, until reset_after (3) rejections in a
    row return it to P0, and it converges again."""
    config = sim.SimulationConfig(duration_s=3600)
    res = sim.simulate_batch(config, planted(config, FIRST), SEEDS)
    u = res.updates
    assert (u["acquisition"][:, 0] == acq.WRONG_STAR).all() and u["measured"][:, 0].all()
    nis = u["nis"][:, 0]
    assert (nis < config.filter.residual_gate_nis).all()
    smallest = 0.2 * RAD_PER_DEG * np.sqrt(config.filter.residual_gate_nis / nis)
    assert (smallest > config.tracker.search.field_half_diagonal_rad).all()
    assert (rss_arcsec(res)[:, 0] > 500).all()
    assert u["gated"][:, 1:4].all() and u["filter_reset"][:, 3].all()
    assert (rss_arcsec(res)[:, -1] < 15).all()
    never = sim.simulate_batch(with_filter(config, reset_after=0), planted(config, FIRST), SEEDS)
    assert (rss_arcsec(never)[:, -1] > 500).all()  # without the reset: lost


def test_a_target_fainter_than_the_threshold_is_missed_and_the_update_skipped():
    """A threshold of +0.5 is brighter than every Table 3-5 star (Capella +0.66): every
    acquisition misses after its raster and retry, no update is made, no run fails.  With
    the gimbal search in force (P0's 3 sigma, 0.34 deg, beyond the half-field, and growing
    without updates) the miss goes on through the pattern's 9 fields instead."""
    config = sim.SimulationConfig(duration_s=1800)
    env = geo_environment(config)

    def blind(**kw):
        return replace(
            config,
            tracker=replace(config.tracker, search=ss.SearchConfig(threshold_magnitude=0.5, **kw)),
        )

    res = sim.simulate_batch(blind(gimbal_search="never"), env, SEEDS)
    u = res.updates
    assert (u["acquisition"] == acq.MISSED).all() and not u["measured"].any()
    assert (u["rasters"] == 2).all() and (u["fields_searched"] == 1).all()
    np.testing.assert_allclose(u["acquisition_time_s"], 2 * 1024 / 1200)
    assert not any(res.failure)
    counts = acq.run_counts(u)
    assert (counts["n_missed"] == 6).all() and (counts["n_skipped"] == 6).all()
    once = sim.simulate_batch(blind(gimbal_search="never", retries=0), env, SEEDS)
    assert (once.updates["rasters"] == 1).all()
    pattern = sim.simulate_batch(blind(), env, SEEDS).updates
    assert pattern["gimbal_search"].all() and (pattern["fields_searched"] == 9).all()
    assert (pattern["acquisition"] == acq.MISSED).all()
    assert (pattern["acquisition_time_s"] > 9 * 1024 / 1200).all()


# --------------------------------------------------------------------------- coarse start


def test_a_coarse_start_searches_and_converges(pads):
    """1 deg per axis and P0 1 deg (coarse_start.yaml): the first acquisition runs the
    gimbal search (13 to 49 fields here, up to 48 s of rasters and slews), the second
    searches the 1 deg left about the first line of sight, and every run converges as the
    baseline does (10 arcsec by ~14 min; Sec. 2.2's 6.24 arcsec RSS)."""
    doc = pads.json(
        "simulate",
        str(ROOT / "studies/simulate/coarse_start.yaml"),
        "--runs",
        "8",
        "--duration",
        "1h",
    )
    a, m = doc["acquisition"], doc["metrics"]
    assert doc["failed"] == 0 and m["runs_reaching_threshold"] == 8
    assert m["time_to_threshold_s"] < 1200
    assert m["rss_after_update_arcsec"][-1] < 6.24
    assert a["gimbal_searches"] >= 8 and a["fields_searched_max"] > 9
    assert a["missed"] == 0 and a["target_rejected"] == 0 and a["filter_resets"] == 0
    search = ss.SearchConfig()
    assert a["acquisition_time_max_s"] > 9 * search.raster_s
    # without the iterated update the first updates leave ~60 arcsec the covariance does not
    # hold: the residual test rejects the next stars until the filter resets
    linear = pads.json(
        "simulate",
        str(ROOT / "studies/simulate/coarse_start.yaml"),
        "--runs",
        "8",
        "--duration",
        "1h",
        "--set",
        "filter.iterate_above=180 deg",
    )
    assert linear["acquisition"]["target_rejected"] > 8
    assert linear["acquisition"]["filter_resets"] >= 1
    assert linear["metrics"]["time_to_threshold_s"] > 1.5 * m["time_to_threshold_s"]


def test_the_gimbal_search_time_is_rasters_and_slews():
    """Each field costs a raster; the spiral moves one field step (0.45 deg, 0.1125 s at
    4 deg/s) between fields, two at each new ring; the lock adds the pull-in."""
    config = sim.SimulationConfig(duration_s=600, initial_attitude_error_rad=(RAD_PER_DEG,) * 3)
    config = replace(
        with_filter(config, p0_attitude_rad=RAD_PER_DEG),
        tracker=replace(config.tracker, selection_lead_s=240.0),
    )
    res = sim.simulate_batch(config, geo_environment(config), np.random.SeedSequence(2).spawn(6))
    u, s = res.updates, config.tracker.search
    f = u["fields_searched"][:, 0]
    assert u["gimbal_search"][:, 0].all() and (f > 1).all()
    slews = u["acquisition_time_s"][:, 0] - f * s.raster_s - s.settle_s
    step_s = (
        2 * s.field_half_width_rad * (1 - s.pattern_overlap) / config.tracker.slew_rate_rad_per_s
    )
    assert ((slews > (f - 1) * step_s - 1e-9) & (slews < 2 * (f - 1) * step_s)).all()
    assert (u["acquisition"][:, 0] == acq.TARGET).all()


def test_the_gimbal_search_passes_over_fields_beyond_the_stops():
    """The boresight 0.2 deg inside the inner stop (15 deg), the star 0.8 deg beyond it: the
    only fields that hold it are centred past the stop, so the search cannot see it; with
    the stops out of the way it is found.  Fields passed over cost neither raster nor time."""
    from pads_models.flight.tracker_reference import boresight

    c = boresight(0.0, np.radians(14.8))
    target = boresight(0.0, np.radians(15.6))
    env = SimpleNamespace(
        star_magnitude=np.array([2.0]),
        sky_magnitude=np.zeros(0),
        sky_self=None,
        neighbour_index=np.zeros((1, 0), int),
    )
    scene = acq.Scene(
        np.zeros(1, int),
        c[None],
        target[None],
        np.eye(3)[None],
        np.zeros((0, 3)),
        np.array([0.3 * RAD_PER_DEG]),
        np.array([300.0]),
    )
    search, rngs = ss.SearchConfig(), [np.random.default_rng(1)]
    free = acq.acquire(scene, env, search, 4 * RAD_PER_DEG, rngs, (np.pi / 2, np.pi / 2))
    assert free.outcome[0] == acq.TARGET and free.gimbal_search[0]
    stopped = acq.acquire(scene, env, search, 4 * RAD_PER_DEG, rngs)
    n_pattern = len(ss.spiral_offsets(search.pattern_sigmas * 0.3 * RAD_PER_DEG, search))
    assert stopped.outcome[0] == acq.MISSED
    assert stopped.fields[0] == stopped.rasters[0] < n_pattern
    assert stopped.time_s[0] < n_pattern * search.raster_s


# --------------------------------------------------------------------------- reproducibility


def test_same_seed_same_bits_with_a_sky_and_a_coarse_start():
    config = sim.SimulationConfig(duration_s=1800, initial_attitude_error_rad=(RAD_PER_DEG,) * 3)
    config = replace(
        with_filter(config, p0_attitude_rad=RAD_PER_DEG),
        tracker=replace(config.tracker, selection_lead_s=240.0),
    )
    env = planted(config, 5, separation_deg=0.3, brighter_mag=0.0)
    seeds = np.random.SeedSequence(9).spawn(4)
    whole = sim.simulate_batch(config, env, seeds)
    halves = [
        sim.simulate_batch(config, env, seeds[:1]),
        sim.simulate_batch(config, env, seeds[1:]),
    ]
    for key, value in whole.updates.items():
        split = np.concatenate([h.updates[key] for h in halves])
        assert np.array_equal(value, split, equal_nan=True), key
    again = sim.simulate_batch(config, env, seeds)
    assert all(
        np.array_equal(v, again.updates[k], equal_nan=True) for k, v in whole.updates.items()
    )


def test_the_sky_does_not_shift_the_other_draws():
    """The acquisition draws come from a generator of their own: a sky that changes no
    acquisition leaves every number of the runs as they were without it."""
    config = sim.SimulationConfig(duration_s=1800)
    env = geo_environment(config)
    far_away = sim.with_sky(env, [[0.0, 0.0, -1.0]], [1.0], config.tracker.search)
    a, b = (sim.simulate_batch(config, e, SEEDS) for e in (env, far_away))
    for key in sim.UPDATE_FIELDS:
        assert np.array_equal(a.updates[key], b.updates[key], equal_nan=True), key


# --------------------------------------------------------------------------- the real sky


def test_table_3_5_stars_find_themselves_in_the_bright_catalogue():
    """Each Table 3-5 star is its own Hipparcos entry (by HIP number: Polaris' B1966 place
    is 132 arcsec from its Hipparcos one), never its own neighbour, and none has a neighbour
    bright enough to be detected (+4.5) within 0.6 deg: the geo baseline makes no wrong-star
    lock."""
    from pads_models.kinds.simulation import Plan
    from pads_models.study.loader import load_study

    plan = Plan(load_study(ROOT / "studies/simulate/geo_baseline.yaml", "simulation"))
    env = plan.env
    assert (env.sky_self >= 0).all()
    assert [env.sky_ids[i] for i in env.sky_self] == [f"HIP{h}" for h in plan.sky.catalog.hip]
    nb = env.neighbours
    for i, row in enumerate(nb):
        row = row[row >= 0]
        sep = np.arccos(np.clip(env.sky_eci[row] @ env.star_eci[i], -1, 1))
        assert (sep > 2 * 0.25 * RAD_PER_DEG / 32).all()
        assert (env.sky_magnitude[row] > 4.5).all()
    assert len(env.sky_eci) > 3000 and env.sky_magnitude.max() <= 6.0


def test_environment_sky_none_turns_the_sky_off(pads):
    doc = pads.json(
        "simulate",
        "--runs",
        "2",
        "--duration",
        "20 min",
        "--no-save",
        "--set",
        "environment.sky=none",
    )
    assert doc["acquisition"]["sky"] == "none"
    assert doc["acquisition"]["target_locks"] == 8


def test_field_sigma_is_the_attitude_covariance_seen_in_the_field():
    """An attitude error of sigma about an axis perpendicular to the line of sight moves the
    star by sigma in the field; about the line of sight, not at all."""
    C = np.eye(3)
    u = np.array([[0.0, 1.0, 0.0]])
    sigma = 10 * RAD_PER_ARCSEC
    about_x = np.diag([sigma**2, 0.0, 0.0])[None]
    about_los = np.diag([0.0, sigma**2, 0.0])[None]
    assert acq.field_sigma_rad(u, C, about_x)[0] == pytest.approx(sigma)
    assert acq.field_sigma_rad(u, C, about_los)[0] == pytest.approx(0.0, abs=1e-15)
