"""The Sensor Electronics rows of Table 3-3 derived from the Sec. 4.2.1 encoder
(pads_models.hardware.inductosyn_electronics): each checked a second way (zero crossings of
simulated waveforms, an FFT of the staircase, atan2 of coupled phasors), against the report's
numbers, in a what-if on a physical input, and refusing bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pads_models.hardware import inductosyn_electronics as ie
from pads_models.hardware.derivation import Thermal, inputs_of, yaml_key
from pads_models.hardware.inductosyn import Encoder, InductosynDisc
from pads_models.units import ARCSEC_PER_RAD

T = ie.EncoderTiming.of(Encoder(), InductosynDisc())  # the system's encoder and discs
TH = Thermal()
PHI = np.linspace(0.0, 2.0 * np.pi, 256, endpoint=False)


def arcsec(d) -> float:
    return d.sigma_rad * ARCSEC_PER_RAD


def crossing(x: np.ndarray, t: np.ndarray, sign: int) -> float:
    """The one crossing of x through zero going up (sign 1) or down (-1), interpolated."""
    nxt = np.roll(x, -1)
    (i,) = np.nonzero((sign * x <= 0) & (sign * nxt > 0))[0]
    return t[i] + (t[1] - t[0]) * x[i] / (x[i] - nxt[i])


def converter_input(exc: ie.Excitation, levels: np.ndarray, samples: int = 7680) -> np.ndarray:
    """One period of the staircase with these levels, through the tone filter and the rotor,
    by an FFT of the sampled staircase."""
    wave = np.repeat(levels, samples // len(levels))
    spectrum = np.fft.rfft(wave)
    orders = np.arange(len(spectrum), dtype=float)
    chain = np.zeros(len(spectrum), complex)
    chain[1:] = ie.chain_response(exc, T.excitation_hz, orders[1:])
    return np.fft.irfft(spectrum * chain, samples)


# --- the encoder's timing (Sec. 4.2.1.1, 4.2.1.4) ---------------------------------------------


def test_the_timing_of_the_report():
    assert T.excitation_hz == pytest.approx(10327.15, abs=0.01)  # 10.327 kHz
    assert T.rad_per_s * 1e-9 * ARCSEC_PER_RAD == pytest.approx(0.0261, abs=5e-5)  # per ns
    assert T.channel_period_s == pytest.approx(1.549e-3, rel=1e-3)  # 16 cycles
    assert T.frame_period_s == pytest.approx(6.197e-3, rel=1e-3)  # 4 channels


def test_a_delay_on_b_against_zero_crossings():
    """A = sin(w t - phi), B delayed by dt: half the crossings' difference is phi less
    w dt / 2, i.e. w dt / (2 n) mechanical."""
    dt, phi = 10e-9, 0.7
    w = 2 * math.pi * T.excitation_hz
    t = np.linspace(0, 2 * np.pi, 20001)[:-1]
    a = np.sin(t - phi)
    b = np.sin(t - w * dt + phi)
    measured = np.angle(np.exp(1j * (crossing(a, t, 1) - crossing(b, t, 1)))) / 2
    assert (phi - measured) / T.speed == pytest.approx(T.rad_per_s * dt, rel=1e-4)


# --- zero-crossing offset ---------------------------------------------------------------------


def test_full_wave_counting_cancels_an_offset():
    """An offset v moves the rising edge by +v/slope and the falling edge by -v/slope: each
    edge alone is shifted, their mean is not (the report's "immune" full-wave counting)."""
    t = np.linspace(0, 2 * np.pi, 40001)[:-1]
    v = 0.01
    x = np.sin(t) - v
    rising, falling = crossing(x, t, 1), crossing(x, t, -1) - np.pi
    assert rising == pytest.approx(math.asin(v), rel=1e-4)
    assert (rising + falling) / 2 == pytest.approx(0.0, abs=1e-7)


def test_zero_crossing_offset_against_an_offset_on_a_sinusoid():
    """No full-wave rejection and no delay spread: the edge shift is the offset drift over
    the band on the detector's sinusoid, asin(v / V) / w by brute force."""
    zcd = ie.ZeroCrossingDetectors(tempco_spread=0.0, offset_rejection=1.0)
    v = zcd.offset_drift_V_per_K * TH.steady_band_K
    shift_s = math.asin(v / zcd.signal_amplitude_V) / (2 * math.pi * T.excitation_hz)
    expected = math.sqrt(2) * shift_s * T.rad_per_s / math.sqrt(12)
    assert ie.zero_crossing_offset(zcd, T, TH).sigma_rad == pytest.approx(expected, rel=1e-6)


def test_zero_crossing_offset_what_ifs():
    zcd = ie.ZeroCrossingDetectors()
    base = ie.zero_crossing_offset(zcd, T, TH)
    assert 0.002 < arcsec(base) < 0.006  # the printed 0.13 is a 5 ns allocation
    wide = ie.zero_crossing_offset(zcd, T, Thermal(steady_band_K=10.0))
    assert wide.sigma_rad == pytest.approx(2 * base.sigma_rad)
    strong = dataclasses.replace(zcd, signal_amplitude_V=3.0)
    smaller = ie.zero_crossing_offset(strong, T, TH)
    assert smaller.sigma_rad < base.sigma_rad
    assert "0.0261 arcsec/ns" in base.basis and "arcsec" in base.equation + base.basis


# --- logic phase stability --------------------------------------------------------------------


def test_logic_phase_stability_and_the_reports_15_ns():
    logic = ie.LogicPaths()
    d = ie.logic_phase_stability(logic, T, TH)
    # equal paths: only the tempco spread, sqrt(8) x 0.2 x 0.2 ns/K x 5 K = 0.566 ns
    assert d.sigma_rad * math.sqrt(12) / T.rad_per_s == pytest.approx(0.566e-9, rel=1e-3)
    # the printed 0.4 arcsec (1 sigma as a whole span, divisor 1) is 15 ns of differential drift
    assert 0.4 / (T.rad_per_s * 1e-9 * ARCSEC_PER_RAD) == pytest.approx(15.3, abs=0.1)


def test_logic_phase_stability_what_ifs():
    logic = ie.LogicPaths()
    base = ie.logic_phase_stability(logic, T, TH).sigma_rad
    odd = ie.logic_phase_stability(dataclasses.replace(logic, gates_b=5), T, TH).sigma_rad
    # one gate more on B drifts 1 ns over the band, RSS with the spread of 9 gates
    assert odd / base == pytest.approx(math.sqrt(1 + 9 * 0.04) / math.sqrt(8 * 0.04), rel=1e-9)
    wide = ie.logic_phase_stability(logic, T, Thermal(steady_band_K=10.0)).sigma_rad
    assert wide == pytest.approx(2 * base)


def test_the_time_shared_reads_follow_the_rate():
    """At the 0.005 deg/s limit cycle the reads move by hundredths of an arcsec: rate noise,
    zero with the gimbal still, so not in the bias-drift row."""
    rate = math.radians(0.005)
    moved = {k: v * ARCSEC_PER_RAD for k, v in ie.read_latency_error(rate, T).items()}
    assert moved["window_rad"] == pytest.approx(18 * 15 / T.excitation_hz, rel=1e-6)
    assert moved["frame_rad"] == pytest.approx(0.1115, abs=1e-3)
    assert all(v == 0 for v in ie.read_latency_error(0.0, T).values())


# --- excitation harmonics ---------------------------------------------------------------------


def test_the_staircase_harmonics_by_fft():
    """The 30-step staircase (15 per half cycle, inverted) holds only h = 30 k +/- 1 beside
    the fundamental, each 1/h of it; the analytic step integrals agree with an FFT."""
    levels = ie.step_levels(30)
    wave = np.repeat(levels, 1024)
    spectrum = np.abs(np.fft.rfft(wave)) / (len(wave) / 2)
    for h in (29, 31, 59, 61):
        assert spectrum[h] / spectrum[1] == pytest.approx(1 / h, rel=1e-4)
    others = [h for h in range(2, 200) if h % 30 not in (1, 29)]
    assert spectrum[others].max() < 1e-12
    orders = np.arange(1, 62, 2)
    analytic = np.abs(ie.staircase_harmonics(levels, orders))
    assert analytic == pytest.approx(spectrum[orders], rel=1e-4)


def test_the_closed_form_against_the_simulated_converter():
    """The first-order closed form against zero crossings of the simulated A and B: the
    same rms within 2 %, the same leading periods (32 phi, 30 phi), no 1 phi (256 theta)."""
    exc = ie.Excitation()
    numeric = ie.converter_error_numeric(converter_input(exc, ie.step_levels(30)), PHI)
    orders, nominal, _ = ie._excitation_terms(exc, T)
    closed = ie.harmonic_error_closed_form(PHI, orders, nominal)
    assert np.sqrt(np.mean(numeric**2)) == pytest.approx(np.sqrt(np.mean(closed**2)), rel=0.02)
    spectrum = np.abs(np.fft.rfft(numeric))
    assert list(np.argsort(-spectrum)[:2]) == [32, 30]
    assert spectrum[1] < 1e-6 * spectrum[32]


def test_level_errors_give_low_harmonics_and_the_closed_form_follows():
    """One draw of 1 % level errors (quarter-wave symmetric, the same resistor in each
    quadrant): the error gains 2 phi and 4 phi (512 and 1024 theta) terms from the 3rd
    harmonic; closed form and simulation agree within 5 %."""
    exc = ie.Excitation(step_tolerance=0.01)
    rng = np.random.default_rng(3)
    half = ie.step_levels(30)[:15]
    eps = rng.normal(0.0, exc.step_tolerance, 8)
    quarter = np.concatenate([eps, eps[6::-1]])
    levels = np.concatenate([half * (1 + quarter), -half * (1 + quarter)])
    numeric = ie.converter_error_numeric(converter_input(exc, levels), PHI)
    orders = np.arange(1, exc.highest_harmonic + 1, 2)
    z = ie.normalized(
        orders,
        ie.staircase_harmonics(levels, orders) * ie.chain_response(exc, T.excitation_hz, orders),
    )
    closed = ie.harmonic_error_closed_form(PHI, orders, z)
    assert np.sqrt(np.mean(numeric**2)) == pytest.approx(np.sqrt(np.mean(closed**2)), rel=0.05)
    spectrum = np.abs(np.fft.rfft(numeric))
    assert spectrum[2] > 0.1 * spectrum.max() and spectrum[1] < 1e-3 * spectrum.max()


def test_an_even_harmonic_cancels_in_full_wave_counting():
    """A 1e-3 second harmonic leaves only a second-order (1e-6) error."""
    t = 2 * np.pi * np.arange(7680) / 7680
    wave = np.sin(t) + 1e-3 * np.sin(2 * t + 0.4)
    assert np.abs(ie.converter_error_numeric(wave, PHI)).max() < 2e-6


def test_excitation_harmonics_what_ifs():
    exc = ie.Excitation()
    base = ie.excitation_harmonics(exc, T)
    assert 0.004 < arcsec(base) < 0.015
    assert "32 phi" in base.basis
    narrow = ie.excitation_harmonics(dataclasses.replace(exc, filter_q=14.0), T)
    single = ie.excitation_harmonics(dataclasses.replace(exc, filter_sections=1), T)
    loose = ie.excitation_harmonics(dataclasses.replace(exc, step_tolerance=0.01), T)
    assert narrow.sigma_rad < base.sigma_rad / 3  # two sections: about 1/Q^2 at h = 29, 31
    assert single.sigma_rad > 50 * base.sigma_rad  # one section lets 1/(Q h) through
    assert loose.sigma_rad > base.sigma_rad


# --- cross-coupling ---------------------------------------------------------------------------


def test_cross_coupling_against_atan2_of_coupled_channels():
    xc = ie.CrossCoupling()
    c = xc.coupling
    numeric = ie.coupled_error_numeric(c, PHI)
    assert numeric == pytest.approx(c * np.cos(2 * PHI), abs=c**2)
    d = ie.cross_coupling(xc, T)
    assert d.sigma_rad == pytest.approx(np.sqrt(np.mean(numeric**2)) / T.speed, rel=1e-3)
    assert 0.17 < arcsec(d) < 0.19


def test_a_quadrature_coupling_cancels_to_first_order():
    """A stray capacitance into a resistive node couples j w C R: A and B move alike."""
    c = 1e-3
    assert np.abs(ie.coupled_error_numeric(1j * c, PHI)).max() < 2 * c**2


def test_cross_coupling_what_if():
    six_db_less = ie.cross_coupling(ie.CrossCoupling(isolation_db=64.0), T)
    assert six_db_less.sigma_rad / ie.cross_coupling(ie.CrossCoupling(), T).sigma_rad == (
        pytest.approx(10 ** (6 / 20))
    )
    coarse = ie.cross_coupling(ie.CrossCoupling(), dataclasses.replace(T, speed=1))
    assert coarse.sigma_rad == pytest.approx(
        256 * ie.cross_coupling(ie.CrossCoupling(), T).sigma_rad
    )


# --- inputs -----------------------------------------------------------------------------------


DESIGNS = (
    ie.ZeroCrossingDetectors,
    ie.LogicPaths,
    ie.Excitation,
    ie.CrossCoupling,
)


@pytest.mark.parametrize("design", DESIGNS)
def test_inputs_are_declared(design):
    for f in inputs_of(design()):
        yaml_key(f)
        assert f.metadata["doc"].startswith(("Sec. ", "assumption:")), f.name


@pytest.mark.parametrize(
    "design, field, value",
    [
        (Encoder, "clock_hz", 0.0),
        (Encoder, "channel_cycles", 14),
        (InductosynDisc, "speed", 0),
        (ie.ZeroCrossingDetectors, "signal_amplitude_V", -1.0),
        (ie.ZeroCrossingDetectors, "offset_drift_V_per_K", float("nan")),
        (ie.LogicPaths, "gates_a", 2.5),
        (ie.LogicPaths, "tempco_spread", -0.1),
        (ie.Excitation, "steps", 31),
        (ie.Excitation, "filter_q", 0.0),
        (ie.Excitation, "filter_sections", -1),
        (ie.CrossCoupling, "isolation_db", 0.0),
    ],
)
def test_bad_input_refused(design, field, value):
    with pytest.raises(ValueError, match=field):
        design(**{field: value})
