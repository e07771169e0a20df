"""Sec. 4.1.1 photometry and null shift; Sec. 4.2.1 Inductosyn encoding."""

import math

import pytest

from pads_models.hardware import inductosyn, star_sensor
from pads_models.units import ARCSEC_PER_RAD


def test_nea_chain_reproduces_section_4_1_1():
    c = star_sensor.nea_chain(3.5)
    assert c.photocurrent_A == pytest.approx(1.64e-13, rel=0.005)  # 1.633e-13 (D8)
    assert c.electron_rate_per_s == pytest.approx(1.02e6, rel=0.005)
    assert c.electrons_per_sample == pytest.approx(850, abs=1)  # "850"
    assert c.scan_error_rad * ARCSEC_PER_RAD == pytest.approx(3.04, abs=0.005)  # "3.04 arc-seconds"
    assert c.samples_per_measurement == 6  # n = fs / 2B
    assert c.nea_rad * ARCSEC_PER_RAD == pytest.approx(1.24, abs=0.005)  # "1.24 arc seconds"


@pytest.mark.parametrize(
    "m, nea",
    [
        (0.658, 0.335),
        (2.0, 0.622),
        (2.5, 0.783),
        (3.0, 0.985),
        (3.439, 1.206),
        (4.0, 1.561),
        (5.0, 2.475),
    ],
)
def test_nea_scales_as_10_to_the_0_2_dm(m, nea):
    assert star_sensor.nea_rad(m) * ARCSEC_PER_RAD == pytest.approx(nea, abs=1e-3)
    ratio = star_sensor.nea_rad(m) / star_sensor.nea_rad(3.5)
    assert ratio == pytest.approx(10 ** (0.2 * (m - 3.5)))


def test_background_and_excess_noise_only_add_noise():
    base = star_sensor.nea_rad(3.5)
    noisy = star_sensor.Photometry(background_e_per_s=1e5, excess_noise_factor=1.3)
    assert star_sensor.nea_rad(3.5, noisy) > base
    # 84 arcsec IFOV (Sec. 2) instead of 88.6 (Sec. 4.1.1): 1.18 (report-reading.md D7)
    narrow = star_sensor.Photometry(ifov_rad=84 / ARCSEC_PER_RAD)
    assert star_sensor.nea_rad(3.5, narrow) * ARCSEC_PER_RAD == pytest.approx(1.18, abs=0.005)


def test_null_shift_electronic_bias():
    """dV0 = sqrt((3.7 x 0.117)^2 + (0.67 x 0.31)^2) = 0.48 mV -> 0.072 arcsec at 6.67 mV/arcsec."""
    dvd3 = star_sensor.opamp_drift_V(15e-6, 0.2e-9, 90e3, 5.0)
    assert dvd3 == pytest.approx(0.117e-3, abs=0.0005e-3)
    dv0 = star_sensor.null_shift_output_V(math.hypot(0.076e-3, 0.3e-3), 0.0, dvd3)
    assert dv0 == pytest.approx(0.48e-3, abs=0.005e-3)
    per_arcsec = star_sensor.scale_factor_V_per_rad() / ARCSEC_PER_RAD
    assert dv0 / per_arcsec == pytest.approx(0.072, abs=0.0005)


def test_ssu_scale_factor_is_the_servo_sensor_gain():
    """6.66 / 6.67 mV/arcsec (Sec. 2.3.1.2) from the loop constants with the 84 arcsec IFOV,
    and the same as Ks = 1375 V/rad of the Sec. 3.3.3 synthesis (report-reading.md 8.4: 0.2 %)."""
    from pads_models.study.loader import load_study

    from .conftest import ROOT

    servo = load_study(ROOT / "studies" / "servo" / "pads_sta.yaml", "servo").model
    k = star_sensor.scale_factor_V_per_rad()
    assert k / ARCSEC_PER_RAD * 1e3 == pytest.approx(6.67, abs=0.01)
    assert servo.synthesis.sensor_scale == pytest.approx(k, rel=2e-3)
    assert star_sensor.scale_factor_V_per_rad(
        88.6 / ARCSEC_PER_RAD
    ) / ARCSEC_PER_RAD * 1e3 == pytest.approx(6.33, abs=0.01)  # D7: not 88.6


def test_inductosyn_numbers():
    assert inductosyn.excitation_frequency_hz() == pytest.approx(10327.15, abs=0.01)
    assert inductosyn.word_lsb_rad(22) * ARCSEC_PER_RAD == pytest.approx(0.309, abs=5e-4)
    assert inductosyn.word_lsb_rad(21) * ARCSEC_PER_RAD == pytest.approx(0.618, abs=5e-4)
    assert inductosyn.preamp_gain_match() == pytest.approx(3.65e-4, rel=0.005)
    # the exact peak of atan((1+d) tan phi) - phi, against a dense numeric search
    d = 3.65e-4
    phis = [i * math.pi / 2 / 20000 for i in range(1, 20000)]
    peak = max(abs(math.atan((1 + d) * math.tan(p)) - p) for p in phis)
    assert inductosyn.gain_imbalance_peak_rad(d, 1) == pytest.approx(peak, rel=1e-6)
    assert inductosyn.gain_imbalance_peak_rad(d) * ARCSEC_PER_RAD == pytest.approx(0.147, abs=5e-4)
    error = inductosyn.phase_error_rad(math.radians(0.03))
    assert error * ARCSEC_PER_RAD == pytest.approx(0.42, abs=0.005)
