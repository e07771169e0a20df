"""GRA truth model (Sec. 2.3.3) and the Level-1 gyro reference (Sec. 5.1)."""

import numpy as np
import pytest

from pads_models.flight import gyro_reference
from pads_models.ground.rotations import dcm_from_esp, esp_normalize, esp_transition, skew
from pads_models.hardware import gyro
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_S_PER_DEG_PER_HR

RNG = np.random.default_rng(5)


def static_errors(n_runs=1, bias=0.0, ramp=0.0, arw=0.0):
    return gyro.GyroErrors(
        np.full((n_runs, 3), bias),
        np.full((n_runs, 3), ramp),
        np.zeros((n_runs, 3)),
        np.tile(np.eye(3), (n_runs, 1, 1)),
        arw,
    )


def test_allan_deviation_matches_the_specified_white_noise_and_ramp():
    """A long static run: the pulse-rate Allan deviation follows N / sqrt(tau) for the
    Table 3-6 white noise (0.02 deg/hr with 1 s smoothing) and R tau / sqrt(2) for a ramp."""
    dt, n = 0.2, 5 * 3600 * 5  # five hours of 200 ms cycles
    arw = gyro.arw_from_smoothed_noise(0.02 * RAD_PER_S_PER_DEG_PER_HR, 1.0)
    # large enough to see within five hours
    ramp = 3e-5 * RAD_PER_S_PER_DEG_PER_HR / 3600 * 1e3
    counter = gyro.PulseCounter(static_errors(arw=arw, ramp=ramp))
    pulses = counter.pulses(
        np.zeros((1, n, 3)), np.arange(n) * dt, dt, RNG.standard_normal((1, n, 3))
    )
    rate = pulses[0, :, 0] * gyro.PULSE_WEIGHT_RAD / dt
    taus = np.array([20.0, 50.0, 100.0])
    adev = gyro.allan_deviation(rate, dt, taus)
    quantization = np.sqrt(3) * (gyro.PULSE_WEIGHT_RAD / np.sqrt(12)) / taus  # sqrt(3) Q / tau
    expected_white = np.sqrt((arw / np.sqrt(taus)) ** 2 + quantization**2)
    assert adev == pytest.approx(expected_white, rel=0.08)
    long_taus = np.array([3000.0, 5000.0])
    assert gyro.allan_deviation(rate, dt, long_taus) == pytest.approx(
        np.sqrt((ramp * long_taus / np.sqrt(2)) ** 2 + arw**2 / long_taus), rel=0.2
    )


def test_white_noise_gives_the_notes_figure_over_five_minutes():
    """0.02 deg/hr (1 s) -> N = 9.70e-8 rad/sqrt(s) -> 0.35 arcsec in 5 min
    (report-reading.md Sec. 2.5)."""
    arw = gyro.arw_from_smoothed_noise(0.02 * RAD_PER_S_PER_DEG_PER_HR, 1.0)
    assert arw == pytest.approx(9.70e-8, rel=1e-3)
    assert arw * np.sqrt(300) / RAD_PER_ARCSEC == pytest.approx(0.35, abs=0.005)


def test_pulse_rebalance_carries_the_remainder():
    """Quantization never accumulates: total pulses x q stays within one pulse of the angle,
    across update intervals; scale factor and misalignment act on the sensed angle."""
    axes = gyro.misaligned_axes(np.eye(3), np.full(3, 1e-3), np.zeros(3))
    errors = gyro.GyroErrors(
        np.zeros((2, 3)), np.zeros((2, 3)), np.full((2, 3), 1e-4), np.tile(axes, (2, 1, 1)), 0.0
    )
    counter = gyro.PulseCounter(errors)
    total = np.zeros((2, 3))
    count = np.zeros((2, 3))
    for _ in range(20):
        dtheta = RNG.uniform(0, 3e-6, (2, 300, 3))
        total += (1 + 1e-4) * np.einsum("gj,rkj->rg", axes, dtheta)
        count += counter.pulses(dtheta, np.zeros(300), 0.2, np.zeros((2, 300, 3))).sum(axis=1)
        assert np.all(np.abs(total - count * gyro.PULSE_WEIGHT_RAD) < gyro.PULSE_WEIGHT_RAD)


def test_misaligned_axes():
    axes = gyro.misaligned_axes(np.eye(3), np.full(3, 1e-3), np.zeros(3))
    assert np.allclose(np.linalg.norm(axes, axis=-1), 1.0)
    assert np.allclose(np.arccos(np.sum(axes * np.eye(3), -1)), 1e-3)


def test_geometry_matrix_inverts_known_axes_and_scale_factors():
    axes = gyro.misaligned_axes(np.eye(3), np.full(3, 2e-3), np.array([0.1, 1.0, 2.0]))
    kappa = np.array([1e-4, -2e-4, 3e-4])
    G = gyro_reference.geometry_matrix(axes, kappa)
    w = np.array([0.01, -0.02, 0.03])
    assert G @ ((1 + kappa) * (axes @ w)) == pytest.approx(w)
    four = np.vstack([np.eye(3), np.ones(3) / np.sqrt(3)])  # N_G = 4 (least squares)
    assert gyro_reference.geometry_matrix(four) @ (four @ w) == pytest.approx(w)


def test_propagation_equals_the_closed_form_transition_step_by_step():
    n_runs, n = 3, 1500
    omega = RNG.normal(size=(n_runs, n, 3)) * 1e-3 + [0, -7.29e-5, 0]
    omega[0, 10] = [0.3, -0.2, 0.1]  # one large step takes the sin/cos branch
    p0 = esp_normalize(RNG.normal(size=(n_runs, 4)))
    p, _ = gyro_reference.propagate(p0, omega, 0.2)
    seq = [p0]
    for k in range(n):
        seq.append(
            esp_normalize(np.einsum("rij,rj->ri", esp_transition(omega[:, k] * 0.2), seq[-1]))
        )
    assert np.abs(p - np.stack(seq, 1)).max() < 1e-13


def test_transition_matrix_equals_the_step_by_step_accumulation():
    n_runs, n = 2, 1500
    omega = RNG.normal(size=(n_runs, n, 3)) * 1e-4 + [0, -7.29e-5, 0]
    p0 = esp_normalize(RNG.normal(size=(n_runs, 4)))
    q = gyro.PULSE_WEIGHT_RAD
    pulses = omega * 0.2 / q  # so that the rate estimate equals omega
    interval = gyro_reference.propagate_interval(
        p0, np.zeros((n_runs, 3)), pulses, np.eye(3), q, 0.2
    )
    A = dcm_from_esp(interval.p)
    phi_tt, phi_tb = np.tile(np.eye(3), (n_runs, 1, 1)), np.zeros((n_runs, 3, 3))
    for k in range(n):
        step = A[:, k + 1] @ np.swapaxes(A[:, k], -1, -2)
        phi_tb = step @ phi_tb - 0.2 * (np.eye(3) - 0.1 * skew(omega[:, k]))
        phi_tt = step @ phi_tt
    assert np.abs(interval.phi_tt - phi_tt).max() < 1e-12
    assert np.abs(interval.phi_tb - phi_tb).max() < 1e-12 * 300


def test_allan_deviation_of_a_rate_random_walk():
    """Bias instability as a rate random walk K: sigma_A(tau) = K sqrt(tau / 3)."""
    dt, n = 0.2, 6 * 3600 * 5
    # 0.001 deg/hr/sqrt(hr) x 60: visible
    rrw = 1e-3 * RAD_PER_S_PER_DEG_PER_HR / 60
    errors = gyro.GyroErrors(
        np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), np.eye(3)[None], 0.0, rrw
    )
    counter = gyro.PulseCounter(errors)
    pulses = counter.pulses(
        np.zeros((1, n, 3)),
        np.arange(n) * dt,
        dt,
        np.zeros((1, n, 3)),
        RNG.standard_normal((1, n, 3)),
    )
    rate = pulses[0, :, :] * gyro.PULSE_WEIGHT_RAD / dt
    taus = np.array([1000.0, 2000.0])
    adev = np.mean([gyro.allan_deviation(rate[:, i], dt, taus) for i in range(3)], axis=0)
    assert adev == pytest.approx(rrw * np.sqrt(taus / 3), rel=0.35)
    with pytest.raises(ValueError, match="normal draws"):
        counter.pulses(np.zeros((1, 5, 3)), np.arange(5) * dt, dt, np.zeros((1, 5, 3)))


def test_the_simulated_gyro_meets_its_datasheet(tmp_path):
    """The gyro a simulation study builds (Table 3-6: 0.02 deg/hr with 1 s smoothing, plus a
    drift-rate ramp), run static for six hours through the simulation's own dispersion and
    pulse code: the Allan deviation shows the specified white noise and ramp."""
    from dataclasses import replace

    from pads_models.analyses import simulation
    from pads_models.study.loader import load_study

    from .conftest import ROOT

    study = load_study(
        ROOT / "studies" / "simulate" / "geo_baseline.yaml",
        "simulation",
        ["gyro.ramp=0.03 deg/hr^2", "gyro.bias=0 deg/hr"],
    )
    config = study.model.simulation_config()
    errors = simulation.draw_dispersions(config, [np.random.SeedSequence(1)]).gyro
    arw = 9.70e-8  # 0.02 deg/hr x sqrt(1 s)
    ramp = 0.03 * RAD_PER_S_PER_DEG_PER_HR / 3600
    assert errors.arw_rad_per_sqrt_s == pytest.approx(arw, rel=1e-3)
    assert np.abs(errors.ramp_rad_per_s2) == pytest.approx(np.full((1, 3), ramp))
    dt, n = 0.2, 6 * 3600 * 5
    counter = gyro.PulseCounter(replace(errors, ramp_rad_per_s2=np.abs(errors.ramp_rad_per_s2)))
    pulses = counter.pulses(
        np.zeros((1, n, 3)), np.arange(n) * dt, dt, RNG.standard_normal((1, n, 3))
    )
    rate = pulses[0] * gyro.PULSE_WEIGHT_RAD / dt
    q = gyro.PULSE_WEIGHT_RAD / np.sqrt(12)
    short = np.array([20.0, 60.0])
    adev = np.mean([gyro.allan_deviation(rate[:, i], dt, short) for i in range(3)], axis=0)
    assert adev == pytest.approx(
        np.sqrt(arw**2 / short + 3 * q**2 / short**2 + (ramp * short) ** 2 / 2), rel=0.06
    )
    long = np.array([4000.0])
    adev = np.mean([gyro.allan_deviation(rate[:, i], dt, long) for i in range(3)], axis=0)
    assert adev == pytest.approx(np.sqrt(arw**2 / long + (ramp * long) ** 2 / 2), rel=0.25)
