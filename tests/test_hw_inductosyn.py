"""The Inductosyn's mechanical rows (Table 3-2) and encoding rows (Table 3-3) from the
hardware of Secs. 4.1.2 and 4.2.1, each checked against a computation of its own: the
poles of an eccentric, tilted disc summed one by one, the phase counter's clock pulses
counted, the sine/cosine ratio's angle evaluated, a passive Kronacher network simulated."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pads_models.hardware import inductosyn as ind
from pads_models.hardware.derivation import inputs_of, yaml_key
from pads_models.units import ARCSEC_PER_RAD, RAD_PER_ARCSEC, RAD_PER_DEG

DESIGNS = (ind.InductosynDisc, ind.Encoder, ind.Preamp, ind.PhaseConverter)


def arcsec(derivation) -> float:
    return derivation.sigma_rad * ARCSEC_PER_RAD


def pole_sum_error(disc, poles=512, samples=2048, tilt_at=0.3, beta=1.1, only=None):
    """The reading's error over a turn, the poles' signals summed: the rotor's centre is
    ``e`` off the stator's and turns with it (angle theta + beta), the gap varies as
    dg cos(psi - tilt_at) (fixed to the stator) and weights each pole by exp(-k g);
    ``only`` reads a single pole (one reading head)."""
    theta = np.arange(samples) * 2 * np.pi / samples
    psi = np.arange(poles) * 2 * np.pi / poles if only is None else np.array([only])
    r, n = disc.radius_m, disc.speed
    centre = disc.eccentricity_m * np.exp(1j * (theta + beta))[:, None]
    point = r * np.exp(1j * psi)[None, :]
    phi = np.angle(point - centre) - theta[:, None]  # the rotor's pattern under the stator
    k = 2 * np.pi / disc.cycle_pitch_m
    weight = np.exp(-k * disc.gap_variation_m * np.cos(psi - tilt_at))[None, :]
    z = np.sum(weight * np.exp(1j * n * (psi[None, :] - phi)), axis=1)
    return np.angle(z * np.exp(-1j * n * theta)) / n


def harmonic(error, h) -> float:
    return 2 * abs(np.fft.rfft(error)[h]) / len(error)


# (a) independent checks


def test_the_full_circle_average_leaves_the_tilt_weighted_eccentricity():
    disc = ind.InductosynDisc()
    one_head = pole_sum_error(disc, only=0.0)
    assert harmonic(one_head, 1) == pytest.approx(disc.single_head_error_rad, rel=1e-3)
    error = pole_sum_error(disc)
    amplitude = ind.theta_mechanical(disc).sigma_rad * math.sqrt(2)
    assert harmonic(error, 1) == pytest.approx(amplitude, rel=0.01)
    # the average takes away all but (k dg / 2) of e/R: 41 arcsec at one head, 1.06 over all
    assert harmonic(error, 1) / harmonic(one_head, 1) == pytest.approx(0.0256, abs=5e-4)
    flat = pole_sum_error(dataclasses.replace(disc, gap_variation_m=0.0))
    assert np.max(np.abs(flat)) < 1e-6 * RAD_PER_ARCSEC  # a parallel gap: nothing left


def test_eccentricity_and_tilt_leave_nothing_at_256_theta():
    disc = ind.InductosynDisc()
    error = pole_sum_error(disc)
    at_speed = harmonic(error, disc.speed) * ARCSEC_PER_RAD
    assert at_speed < 1e-3 * arcsec(ind.multispeed_mechanical(disc))
    # and a periodic error's rms over the angle is its amplitude / sqrt 2
    theta = np.linspace(0, 2 * np.pi, 10000, endpoint=False)
    pattern = disc.pattern_accuracy_rad * np.sin(disc.speed * theta + 0.4)
    assert np.sqrt(np.mean(pattern**2)) == pytest.approx(
        ind.multispeed_mechanical(disc).sigma_rad, rel=1e-9
    )


def phase_counts(encoder, phases, start=0.37):
    """Clock pulses counted over ``cycles`` carrier cycles between the carrier's zero and a
    phase mark ``phase`` later: the counter of Sec. 4.2.1, pulse by pulse (in clock periods)."""
    period = encoder.quantization / encoder.cycles  # clock periods per carrier cycle
    k = np.arange(encoder.cycles)[:, None]
    begin = k * period + start
    end = begin + phases[None, :] / (2 * np.pi) * period
    return (np.ceil(end) - np.ceil(begin)).sum(axis=0)


def test_the_phase_counter_resolves_one_part_in_N_per_electrical_cycle():
    encoder = ind.Encoder()
    phases = np.linspace(0, 2 * np.pi, 200001)
    counts = phase_counts(encoder, phases)
    assert counts[-1] - counts[0] == encoder.quantization  # 4096 per cycle
    assert set(np.diff(counts)) <= {0.0, 1.0}  # one pulse at a time
    assert len(set(counts)) == encoder.quantization + 1
    # a clock integral to the carrier gains nothing from 15 cycles: steps of 15
    integral = dataclasses.replace(encoder, quantization=4095, cycles=1)
    steps = np.diff(phase_counts(integral, phases) * 15)
    assert set(steps) <= {0.0, 15.0}
    # the 2^21 parts of Sec. 4.2.1.1 and the word's 2^22 (full wave)
    assert encoder.counts_per_turn(256) == 2**22
    assert 2 * 256 * encoder.quantization == 2**21


def test_rounding_to_the_lsb_has_the_uniform_sigma():
    encoder = ind.Encoder()
    lsb = encoder.lsb_rad
    angles = np.random.default_rng(1).uniform(0, 1000 * lsb, 200000)
    error = np.round(angles / lsb) * lsb - angles
    assert np.std(error) == pytest.approx(ind.resolution(encoder).sigma_rad, rel=0.01)


def test_gain_unbalance_against_the_unbalanced_sine_and_cosine():
    disc, preamp = ind.InductosynDisc(), ind.Preamp()
    d = preamp.gain_match
    phi = np.linspace(0, 2 * np.pi, 100000, endpoint=False)
    error = np.angle(np.exp(1j * (np.arctan2((1 + d) * np.sin(phi), np.cos(phi)) - phi)))
    rms = np.sqrt(np.mean(error**2)) / disc.speed
    assert ind.gain_unbalance(preamp, disc).sigma_rad == pytest.approx(rms, rel=1e-6)
    assert ind.gain_imbalance_peak_rad(d) == pytest.approx(np.max(np.abs(error)) / 256, rel=1e-6)
    assert harmonic(error, 2) == pytest.approx(np.sqrt(2) * rms * 256, rel=1e-3)  # 2n theta
    for big in (0.1, 0.5):  # the series holds far from delta << 1
        e = np.arctan2((1 + big) * np.sin(phi), np.cos(phi)) - phi
        e = np.angle(np.exp(1j * e))
        assert ind.gain_imbalance_rms_rad(big, 1) == pytest.approx(np.sqrt(np.mean(e**2)), 1e-6)


def test_gain_match_of_two_closed_loop_amplifiers_computed_directly():
    p = ind.Preamp()
    a, k = p.open_loop_gain, p.feedback_gain

    def gain(a, k):
        return a * k / (a + k)

    # the pair at the worst corners: A 5 % apart, K 0.01 % high in one and low in the other
    high = gain(a, k * (1 + p.resistor_tolerance))
    low = gain(a * (1 - p.open_loop_match), k * (1 - p.resistor_tolerance))
    # the report's first-order analysis is 2.4 % under the exact difference (dA/A = 5 % is
    # not infinitesimal: K/(A+K) dA/A grows as 1/(1 - 0.05))
    assert (high - low) / high == pytest.approx(p.gain_match, rel=0.03)


def test_a_passive_kronacher_converter_is_an_order_of_magnitude_worse():
    """Sec. 4.2.1.3: the active converter's +/-0.025-0.03 deg is "at least an order of
    magnitude better than passive phase shifters", and its single capacitor's sensitivity
    about 100 times lower.  A passive converter: V_c + V_s through the all-pass
    (1 - jwRC)/(1 + jwRC) at wRC = 1 (-90 deg), R and C each 1 % off (worst case)."""
    theta = np.linspace(0, 2 * np.pi, 3601)

    def phase_error(x):
        h = (1 - 1j * x) / (1 + 1j * x)
        out = np.cos(theta) + np.sin(theta) * h
        error = np.angle(out * np.exp(1j * theta))
        return (error.max() - error.min()) / 2  # the angle-dependent part, +/-

    assert phase_error(1.0) < 1e-12
    passive = phase_error(1.01 * 1.01) / RAD_PER_DEG
    assert 0.5 < passive < 0.65  # +/-0.57 deg el
    active = ind.PhaseConverter().phase_error_rad / RAD_PER_DEG
    assert passive / active > 10
    # the capacitor's share in the active circuit (sensitivity / 100) is within its 0.03 deg
    assert phase_error(1.01) / RAD_PER_DEG / 100 < active


# (b) the report's own numbers


def test_the_reports_intermediate_numbers():
    disc, encoder, preamp = ind.InductosynDisc(), ind.Encoder(), ind.Preamp()
    assert encoder.excitation_hz == pytest.approx(10327.15, abs=0.01)
    assert encoder.quantization / encoder.cycles == pytest.approx(273 + 1 / 15)
    assert encoder.lsb_rad * ARCSEC_PER_RAD == pytest.approx(0.309, abs=5e-4)
    assert 2 * math.pi / 2**21 / RAD_PER_DEG == pytest.approx(0.000172, abs=5e-7)
    assert arcsec(ind.resolution()) == pytest.approx(0.089, abs=5e-4)  # printed 0.08
    k_share = preamp.feedback_gain / (preamp.open_loop_gain + preamp.feedback_gain)
    assert k_share == pytest.approx(3.3e-3, abs=5e-5)
    assert k_share * preamp.open_loop_match == pytest.approx(1.65e-4, rel=0.01)
    assert preamp.gain_match == pytest.approx(3.65e-4, rel=0.005)
    assert ind.gain_imbalance_peak_rad(preamp.gain_match) * ARCSEC_PER_RAD == pytest.approx(
        0.147, abs=5e-4
    )
    assert arcsec(ind.gain_unbalance()) == pytest.approx(0.104, abs=5e-4)  # printed 0.13
    assert arcsec(ind.a_phi_converter()) == pytest.approx(0.141, abs=5e-4)  # printed 0.13
    assert ind.phase_error_rad(math.radians(0.03)) * ARCSEC_PER_RAD == pytest.approx(0.42, 0.01)
    assert arcsec(ind.theta_mechanical()) == pytest.approx(0.747, abs=5e-3)  # printed 0.7
    assert arcsec(ind.multispeed_mechanical()) == pytest.approx(0.707, abs=5e-3)  # printed 0.5
    assert disc.diameter_m == pytest.approx(0.127)
    for leaf in (ind.theta_mechanical, ind.multispeed_mechanical, ind.resolution):
        d = leaf()
        assert "\n" not in d.equation + d.basis and "arcsec" in d.basis


# (c) what-ifs on a physical input


def test_what_ifs():
    disc = ind.InductosynDisc()
    base = arcsec(ind.theta_mechanical(disc))
    twice = dataclasses.replace(disc, eccentricity_m=2 * disc.eccentricity_m)
    assert arcsec(ind.theta_mechanical(twice)) == pytest.approx(2 * base)
    tilted = dataclasses.replace(disc, gap_variation_m=2 * disc.gap_variation_m)
    assert arcsec(ind.theta_mechanical(tilted)) == pytest.approx(2 * base)
    bigger = dataclasses.replace(disc, diameter_m=2 * disc.diameter_m)
    assert arcsec(ind.theta_mechanical(bigger)) == pytest.approx(base / 4)  # 1/D^2
    ppcs = dataclasses.replace(disc, speed=360)  # finer pitch, more gap-sensitive
    assert arcsec(ind.theta_mechanical(ppcs)) == pytest.approx(base * 360 / 256)
    assert arcsec(ind.gain_unbalance(disc=ppcs)) == pytest.approx(
        arcsec(ind.gain_unbalance()) * 256 / 360
    )
    assert arcsec(ind.resolution(word_bits=23)) == pytest.approx(arcsec(ind.resolution()) / 2)
    assert ind.resolution(word_bits=0).sigma_rad == 0  # no word: the angle is not rounded
    exact = ind.Preamp(resistor_tolerance=0.0)
    assert arcsec(ind.gain_unbalance(exact)) == pytest.approx(0.104 * 1.65 / 3.65, rel=0.01)
    text = ind.PhaseConverter(phase_error_rad=0.025 * RAD_PER_DEG)  # Sec. 4.2.1.3's figure
    assert arcsec(ind.a_phi_converter(text)) == pytest.approx(0.117, abs=5e-4)


# (d) bad input refused; the fields declared as the derivation module asks


@pytest.mark.parametrize(
    "design, field, value",
    [
        (ind.InductosynDisc, "diameter_m", 0.0),
        (ind.InductosynDisc, "speed", 0),
        (ind.InductosynDisc, "eccentricity_m", -1e-6),
        (ind.InductosynDisc, "eccentricity_m", 0.0635),
        (ind.InductosynDisc, "pattern_accuracy_rad", float("nan")),
        (ind.Encoder, "cycles", 16),  # not relatively prime to 4096
        (ind.Encoder, "quantization", 4096.0),
        (ind.Encoder, "clock_hz", -2.82e6),
        (ind.Preamp, "open_loop_gain", 0.0),
        (ind.Preamp, "resistor_tolerance", -1e-4),
        (ind.PhaseConverter, "worst_case_divisor", 0.0),
    ],
)
def test_bad_input_is_refused_naming_the_field(design, field, value):
    with pytest.raises(ValueError, match=f"^{field}: "):
        design(**{field: value})


@pytest.mark.parametrize("design", DESIGNS)
def test_the_inputs_are_declared(design):
    fields = inputs_of(design())
    # every field but the Encoder's word, which is the system's tracker.inductosyn.encoder_bits
    assert len(fields) == len(dataclasses.fields(design)) - (design is ind.Encoder)
    for f in fields:
        yaml_key(f)
        assert f.metadata["doc"].startswith(("Sec. ", "assumption:"))
