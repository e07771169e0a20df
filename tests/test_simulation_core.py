"""The closed-loop simulation core (Sec. 3.2) on a synthetic geosynchronous environment."""

from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from pads_models.analyses import simulation as sim
from pads_models.analyses import steps
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_S_PER_DEG_PER_HR

from .sim_env import geo_environment


def matched(config: sim.SimulationConfig) -> sim.SimulationConfig:
    """Truth errors exactly those the filter models: gyro white noise equal to Q (0.0291
    deg/hr with 1 s smoothing for 6e-12 rad^2 per 300 s), SSU noise equal to R, no bias or
    readout errors, constant gyro bias (Q_b = 0) and the geometric R."""
    t = replace(
        config.tracker,
        sensor_bias_rad=0.0,
        sensor_noise_rad=1 * RAD_PER_ARCSEC,
        perpendicularity_rad=0.0,
        runout_rad=0.0,
        harmonics_rad=(0.0, 0.0, 0.0),
        readout_noise_rad=0.0,
        encoder_bits=0,
        adc_bits=0,
        track_error_rad=0.0,
    )
    g = replace(config.gyro, arw_rad_per_sqrt_s=np.sqrt(6e-12 / 300))
    f = replace(config.filter, r_geometric=True, q_bias_rad2_per_s2=0.0)
    return replace(config, tracker=t, gyro=g, filter=f)


def test_filter_is_consistent_when_the_models_match():
    """NEES (3 dof) and NIS (2 dof) averaged over runs after convergence sit at their
    chi-square means; bounds are the 99 % interval of the mean of n_runs samples (one per run,
    each the run's own time average, which is why the runs count, not the updates)."""
    config = matched(sim.SimulationConfig(duration_s=3 * 3600))
    res = sim.simulate_batch(config, geo_environment(config), np.random.SeedSequence(3).spawn(60))
    nees = res.updates["nees"][:, 6:].mean(axis=1)
    nis = np.nanmean(res.updates["nis"][:, 6:], axis=1)
    for per_run, dof in ((nees, 3), (nis, 2)):
        n_samples = res.updates["nees"][:, 6:].shape[1]
        lo, hi = stats.chi2.ppf([0.005, 0.995], dof * n_samples * len(per_run)) / (
            n_samples * len(per_run)
        )
        slack = 0.15 * dof  # samples within a run are correlated
        assert lo - slack < per_run.mean() < hi + slack, (dof, per_run.mean())


@pytest.fixture(scope="module")
def baseline():
    config = sim.SimulationConfig()
    return config, sim.simulate_batch(
        config, geo_environment(config), np.random.SeedSequence(11).spawn(96)
    )


def test_baseline_reproduces_the_section_3_2_behaviour(baseline):
    config, res = baseline
    rss = np.linalg.norm(res.updates["error_post_rad"], axis=-1) / RAD_PER_ARCSEC
    t = res.updates["t_s"][0]
    assert t[0] == 300 and t[1] == 600  # sightings at 5 and 10 minutes
    # C1: to the ~10 arcsec region with the first two sightings (ensemble median; the
    # band of report-reading.md Sec. 6.6 is 5-20 arcsec), over 200 runs of 20 minutes: the
    # early errors are bimodal (the first star), and 20-40 % of 24-run medians pass 20
    early_config = replace(config, duration_s=1200.0)
    early = sim.simulate_batch(
        early_config, geo_environment(early_config), np.random.SeedSequence(11).spawn(200)
    )
    rss_early = np.linalg.norm(early.updates["error_post_rad"], axis=-1) / RAD_PER_ARCSEC
    assert 5 < np.median(rss_early[:, 1]) < 20
    # C3: the error grows again over 10-20 min while the bias estimate converges
    pre = np.linalg.norm(early.updates["error_pre_rad"], axis=-1) / RAD_PER_ARCSEC
    assert np.median(pre[:, 2]) > 1.3 * np.median(rss_early[:, 1])
    # C13 and the accuracy goal: below 0.001 deg per axis within 30-60 min
    late = rss[:, t >= 3600]
    assert np.median(late) < np.sqrt(3) * 3.6
    # bias estimated to the 0.002 deg/hr goal per axis (1 sigma; 10 % for 96 runs' sampling)
    bias = res.updates["bias_error_rad_per_s"][:, -1] / RAD_PER_S_PER_DEG_PER_HR
    assert np.sqrt(np.mean(bias**2)) < 1.1 * 0.002
    assert not any(res.failure)


def test_the_report_tuning_is_optimistic_by_the_documented_factor(baseline):
    """C2 ("covariance consistent with the true performance") is not reproduced with the
    report's own tuning: its filter omits the 1.4 arcsec SSU bias and the Inductosyn errors,
    and its R is "slightly optimistic".  The model gives sigma / error about 0.7 and NEES about
    12 (docs/simulation.md); with the truth matched to the filter model the same code is
    consistent (test_filter_is_consistent_when_the_models_match)."""
    config, res = baseline
    t = res.updates["t_s"][0]
    late = t >= 3600
    error = np.sqrt(np.mean(res.updates["error_post_rad"][:, late] ** 2, axis=(0, 1)))
    sigma = np.sqrt(np.mean(res.updates["sigma_rad"][:, late] ** 2, axis=(0, 1)))
    ratio = sigma / error
    assert np.all((0.35 < ratio) & (ratio < 1.0)), ratio
    nees = np.nanmean(res.updates["nees"][:, late])
    assert 6 < nees < 20


def test_bias_uncertainty_of_0_05_deg_per_hr_gives_15_arcsec_in_5_min():
    """C4 of Sec. 3.2: with no initial attitude error, the 0.05 deg/hr bias the filter does not
    know yet grows the error by 0.05 arcsec/s x 300 s = 15 arcsec per axis before the first
    sighting (less the gyro noise: 0.35 arcsec of angle random walk over 300 s)."""
    config = replace(sim.SimulationConfig(duration_s=600), initial_attitude_error_rad=(0, 0, 0))
    res = sim.simulate_batch(config, geo_environment(config), np.random.SeedSequence(3).spawn(6))
    pre = np.abs(res.updates["error_pre_rad"][:, 0]) / RAD_PER_ARCSEC
    np.testing.assert_allclose(pre, 15.0, atol=1.0)


def test_same_runs_same_bits_whatever_the_batch():
    config = sim.SimulationConfig(duration_s=1800)
    env = geo_environment(config)
    seeds = np.random.SeedSequence(5).spawn(4)
    whole = sim.simulate_batch(config, env, seeds)
    halves = [
        sim.simulate_batch(config, env, seeds[:2]),
        sim.simulate_batch(config, env, seeds[2:]),
    ]
    for key, value in whole.updates.items():
        split = np.concatenate([h.updates[key] for h in halves])
        assert np.array_equal(value, split, equal_nan=True), key
    assert np.array_equal(
        whole.steps["error_rad"], np.concatenate([h.steps["error_rad"] for h in halves])
    )


def test_a_run_without_stars_records_no_measurement():
    config = sim.SimulationConfig(duration_s=900)
    env = geo_environment(config)
    env = replace(env, usable=np.zeros_like(env.usable))
    res = sim.simulate_batch(config, env, np.random.SeedSequence(1).spawn(2))
    assert not res.updates["measured"].any()
    assert (res.updates["star"] == -1).all()


def test_four_gyros_and_the_bias_error_with_a_ramp():
    """N_G = 4 (a skewed fourth gyro) runs; with a drift-rate ramp the reported bias error is
    the filter's error against the drifting truth, not the ramp itself."""
    config = sim.SimulationConfig(duration_s=3600)
    axes = ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0), tuple(np.ones(3) / np.sqrt(3)))
    four = replace(config, gyro=replace(config.gyro, axes=axes))
    res = sim.simulate_batch(four, geo_environment(four), np.random.SeedSequence(2).spawn(3))
    assert not any(res.failure)
    assert res.dispersions.gyro.bias_rad_per_s.shape == (3, 4)
    ramp = replace(
        config, gyro=replace(config.gyro, ramp_rad_per_s2=0.01 * RAD_PER_S_PER_DEG_PER_HR / 3600)
    )
    r = sim.simulate_batch(ramp, geo_environment(ramp), np.random.SeedSequence(2).spawn(3))
    final = (
        np.sqrt(np.mean(r.updates["bias_error_rad_per_s"][:, -1] ** 2)) / RAD_PER_S_PER_DEG_PER_HR
    )
    assert final < 0.01  # the ramp alone would be 0.01 deg/hr after an hour


def test_effective_bias_adds_scale_factor_and_misalignment_at_the_body_rate():
    """Closed forms: a scale factor s on every gyro gives s omega; an input axis tilted by a
    small angle theta toward a direction d gives theta (d . omega) on that gyro."""
    from pads_models.flight.gyro_reference import geometry_matrix
    from pads_models.hardware import gyro as gyro_model

    axes = np.eye(3)
    omega = np.array([[0.0, -7.29e-5, 0.0]])  # orbit rate about -y
    theta = 100 * RAD_PER_ARCSEC
    tilted = gyro_model.misaligned_axes(
        axes, np.array([[theta, 0, 0]]), np.full((1, 3), np.pi / 2)
    )  # gyro 1 toward -y
    np.testing.assert_allclose(tilted[0, 0], [np.cos(theta), -np.sin(theta), 0], atol=1e-15)
    e = gyro_model.GyroErrors(
        np.zeros((1, 3)), np.zeros((1, 3)), np.full((1, 3), 1e-3), tilted, 0.0
    )
    got = steps.effective_bias(e, axes, np.zeros((1, 3)), 0.0, omega, geometry_matrix(axes))
    assert got[0, 0] == pytest.approx((1 + 1e-3) * np.sin(theta) * 7.29e-5, rel=1e-12)
    assert got[0, 1] == pytest.approx(1e-3 * omega[0, 1], rel=1e-12)
    assert got[0, 2] == 0.0


def test_the_dispersion_table_records_every_draw():
    """Signs, misalignment directions and phases are all in the per-run table."""
    config = sim.SimulationConfig()
    config = replace(
        config,
        gyro=replace(
            config.gyro,
            ramp_rad_per_s2=0.01 * RAD_PER_S_PER_DEG_PER_HR / 3600,
            misalignment_rad=5 * RAD_PER_ARCSEC,
        ),
    )
    d = sim.draw_dispersions(config, np.random.SeedSequence(0).spawn(40))
    t = d.table()
    ramp = np.stack([t[f"gyro{i}_ramp_deg_per_hr2"] for i in (1, 2, 3)])
    np.testing.assert_allclose(np.abs(ramp), 0.01)
    assert (ramp > 0).any() and (ramp < 0).any()  # random signs
    axes = np.stack([t[f"gyro1_true_axis_{a}"] for a in "xyz"])  # (3, n_runs)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=0), 1.0)
    np.testing.assert_allclose(np.arccos(axes[0]), 5 * RAD_PER_ARCSEC, rtol=1e-6)  # tilt of gyro 1
    assert np.ptp(np.arctan2(axes[2], axes[1])) > 1.0  # random directions
    np.testing.assert_array_equal(t["limit_cycle_phase_y_cycles"], d.limit_cycle_phase[:, 1])
    np.testing.assert_allclose(
        np.radians(t["harmonic_256x_phase_inner_deg"]), d.tracker.harmonic_phase_rad[:, 1, 1]
    )


def test_update_count_is_not_floored_by_rounding():
    assert sim.SimulationConfig(duration_s=4.1 * 3600, update_interval_s=0.1 * 3600).n_updates == 41
    assert sim.SimulationConfig(duration_s=7200, update_interval_s=700).n_updates == 10


def test_aberration_against_erfa():
    """The stellar aberration truth and the flight software share (Sec. 5.2.2) agrees with
    ERFA's relativistic eraAb to 0.005 arcsec (the first-order form differs by ~beta^2), and
    moves a star by |beta| sin(theta) toward the apex."""
    import erfa

    rng = np.random.default_rng(4)
    stars = rng.standard_normal((200, 3))
    stars /= np.linalg.norm(stars, axis=1, keepdims=True)
    v = np.array([29.8e3, 3.07e3, -1.2e3])  # Earth + a GEO orbit, m/s
    beta = v / steps.SPEED_OF_LIGHT_M_PER_S
    ours = steps.aberrate(stars, v)
    ref = erfa.ab(stars, beta, 1.0, np.sqrt(1 - beta @ beta))
    angle = np.arccos(np.clip(np.sum(ours * ref, axis=1), -1, 1)) / RAD_PER_ARCSEC
    assert angle.max() < 0.005
    shift = np.arccos(np.clip(np.sum(ours * stars, axis=1), -1, 1)) / RAD_PER_ARCSEC
    sin_theta = np.linalg.norm(np.cross(stars, beta / np.linalg.norm(beta)), axis=1)
    np.testing.assert_allclose(
        shift, np.linalg.norm(beta) / RAD_PER_ARCSEC * sin_theta, rtol=2e-4, atol=1e-3
    )  # 20.6 arcsec x sin(theta)


@pytest.mark.parametrize("shape", [(50, 1500, 3), (1, 1500, 3), (7, 3001, 3), (3, 1, 3)])
def test_the_step_sum_has_numpys_bits(shape):
    """``_step_sum`` (einsum, faster) adds the steps in the order ``sum(axis=1)`` does."""
    dtheta = np.random.default_rng(5).normal(size=shape) * 1e-5
    assert np.array_equal(sim._step_sum(dtheta), dtheta.sum(axis=1))
