"""The Inductosyn encoder (report Sections 4.1.2 and 4.2.1): the mechanical rows of Table 3-2
and the encoding rows of Table 3-3 derived from the disc, the encoder, the preamplifiers and
the amplitude-to-phase converter.

A multispeed Inductosyn of ``speed`` n (256 for the fine channel) divides an electrical phase
error by n on its way to a mechanical angle.  The encoder's 22-bit output word (8 coarse +
14 fine bits) has an LSB of 360 deg / 2^22 = 0.309 arcsec; the text's 0.618 arcsec (2^21)
omits the factor two of full-wave counting (report-reading.md D12).

The mechanical rows.  The windings cover the whole circle, and the reading is the average of
every pole pair's: a rotor centred ``e`` off the stator shifts the pattern under the stator at
angle psi by (e/R) sin(beta - psi), which one reading head would see in full (e/R once per
revolution) and the full circle averages to zero.  What the average leaves is its weighting:
a non-parallel gap g0 + dg cos(psi - gamma) weights the poles by exp(-k g) (the fundamental of
a planar winding of cycle pitch lambda decays across the gap with k = 2 pi / lambda), and the
weighted mean of the shift is (k dg / 2)(e/R) sin(beta - gamma): once per revolution when one
of the two turns with the gimbal.  The per-cycle (256 theta) row is the pattern's own cyclic
accuracy; the eccentricity and the tilt give nothing at 256 theta to first order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from pads_models import checks
from pads_models.hardware.derivation import Derivation, arcsec, physical
from pads_models.units import RAD_PER_DEG

FULL_TURN_RAD = 2.0 * math.pi
SQRT2 = math.sqrt(2.0)
SQRT12 = math.sqrt(12.0)


@dataclass(frozen=True)
class InductosynDisc:
    """The Inductosyn's discs and their mounting (Sec. 4.1.2)."""

    diameter_m: float = physical("5 in", "length", "Sec. 4.1.2: discs 5 in in diameter")
    speed: int = physical(256, "count", "Sec. 4.1.2: the multispeed (vernier) section's speed")
    eccentricity_m: float = physical(
        "0.0005 in",
        "length",
        "assumption: rotor-to-stator centring left after the stator's adjustment (Sec. 4.1.2), "
        "a typical 0.0005 in precision-mounting tolerance",
    )
    gap_variation_m: float = physical(
        "0.0005 in",
        "length",
        "assumption: peak non-parallel gap variation around the disc after the adjustment "
        "(Sec. 4.1.2), a typical 0.0005 in flatness/parallelism tolerance",
    )
    pattern_accuracy_rad: float = physical(
        "1 arcsec",
        "angle",
        "assumption: a manufacturer's typical cyclic accuracy (+/- peak) of a 5 in, 256-speed "
        "rotary Inductosyn pattern",
    )
    sinusoid_divisor: float = physical(
        SQRT2,
        "number",
        "assumption: a periodic error's amplitude over a uniformly distributed gimbal angle is "
        "sqrt(2) sigma",
    )

    def __post_init__(self):
        checks.fields(self, checks.positive, "diameter_m", "sinusoid_divisor")
        checks.whole("speed", self.speed, 1)
        checks.fields(
            self, checks.non_negative, "eccentricity_m", "gap_variation_m", "pattern_accuracy_rad"
        )
        if self.eccentricity_m >= self.radius_m:
            raise ValueError(
                f"eccentricity_m: expected less than the disc's radius, got {self.eccentricity_m!r}"
            )

    @property
    def radius_m(self) -> float:
        return self.diameter_m / 2.0

    @property
    def cycle_pitch_m(self) -> float:
        """One electrical cycle of the multispeed pattern along the rim, lambda = pi D / n."""
        return math.pi * self.diameter_m / self.speed

    @property
    def gap_weight_variation(self) -> float:
        """Relative variation of the poles' coupling around the disc, k dg = 2 pi dg / lambda."""
        return FULL_TURN_RAD * self.gap_variation_m / self.cycle_pitch_m

    @property
    def single_head_error_rad(self) -> float:
        """The eccentricity's once-per-revolution amplitude seen at one point, e / R."""
        return self.eccentricity_m / self.radius_m


def theta_mechanical(disc: InductosynDisc = InductosynDisc()) -> Derivation:
    """Table 3-2 "theta" (once per revolution): the eccentricity's shift e/R left over by the
    full-circle average weighted by the non-parallel gap, (k dg / 2)(e/R), as 1 sigma."""
    amplitude = disc.gap_weight_variation / 2.0 * disc.single_head_error_rad
    sigma = amplitude / disc.sinusoid_divisor
    return Derivation(
        sigma,
        "sigma = (2 pi dg / lambda) / 2 x (e / R) / sqrt2, lambda = pi D / n",
        f"(2 pi x {disc.gap_variation_m * 1e6:.3g} um / {disc.cycle_pitch_m * 1e3:.4g} mm) / 2 x "
        f"({disc.eccentricity_m * 1e6:.3g} um / {disc.radius_m * 1e3:.4g} mm = "
        f"{arcsec(disc.single_head_error_rad)}) = {arcsec(amplitude)} amplitude / "
        f"{disc.sinusoid_divisor:.4g} = {arcsec(sigma)}",
    )


def multispeed_mechanical(disc: InductosynDisc = InductosynDisc()) -> Derivation:
    """Table 3-2 "256 theta" (once per electrical cycle): the pattern's cyclic accuracy, a
    periodic error of the fine channel, as 1 sigma (the eccentricity and the tilt average out
    at 256 theta to first order)."""
    sigma = disc.pattern_accuracy_rad / disc.sinusoid_divisor
    return Derivation(
        sigma,
        "sigma = pattern accuracy (peak, at n theta) / sqrt2",
        f"+/-{arcsec(disc.pattern_accuracy_rad)} pattern at {disc.speed} theta / "
        f"{disc.sinusoid_divisor:.4g} = {arcsec(sigma)}",
    )


@dataclass(frozen=True)
class Encoder:
    """The phase encoder of Sec. 4.2.1: clock, multiple-cycle counting, output word."""

    clock_hz: float = physical("2.82 MHz", "frequency", "Sec. 4.2.1.1: clock f_c = 2.82 MHz")
    quantization: int = physical(4096, "count", "Sec. 4.2.1.1: quantization number N = 4096")
    cycles: int = physical(15, "count", "Sec. 4.2.1.1: n = 15 excitation cycles per encoding")
    channel_cycles: int = physical(
        16, "count", "Sec. 4.2.1.4: carrier cycles per channel (15 counting + 1 housekeeping)"
    )
    channels: int = physical(4, "count", "Sec. 4.2.1.4: 2 axes x coarse and fine, one encoder")
    # Sec. 4.2.1.4: 8 coarse + 14 fine bits, 22 in all; a system's tracker.inductosyn.encoder_bits
    # (the simulation's too: hardware.leaves), so not a physical input of this section
    word_bits: int = 22
    quantization_divisor: float = physical(
        SQRT12, "number", "assumption: a rounding error uniform over one LSB, sigma = LSB/sqrt12"
    )

    def __post_init__(self):
        checks.positive("clock_hz", self.clock_hz)
        checks.whole("quantization", self.quantization, 2)
        checks.whole("cycles", self.cycles, 1)
        checks.whole("channel_cycles", self.channel_cycles, self.cycles)
        checks.whole("channels", self.channels, 1)
        checks.whole("word_bits", self.word_bits, 1, 64)
        checks.positive("quantization_divisor", self.quantization_divisor)
        if math.gcd(self.quantization, self.cycles) != 1:
            raise ValueError(
                f"cycles: expected a number relatively prime to the quantization number "
                f"{self.quantization} (Sec. 4.2.1.1), got {self.cycles!r}"
            )

    @property
    def excitation_hz(self) -> float:
        """f_e = (n / N) f_c (10.327 kHz)."""
        return self.cycles / self.quantization * self.clock_hz

    @property
    def lsb_rad(self) -> float:
        """The output word's LSB, 360 deg / 2^bits (0.309 arcsec)."""
        return word_lsb_rad(self.word_bits)

    def counts_per_turn(self, speed: int) -> int:
        """The phase counter's counts per turn: double angle (2) x speed x N (the 2^21 of
        Sec. 4.2.1.1), doubled by the full-wave (0, 1, 2 times clock) counting of Sec.
        4.2.1.4."""
        return 2 * 2 * speed * self.quantization


def resolution(
    encoder: Encoder = Encoder(), disc: InductosynDisc = InductosynDisc(), word_bits=None
) -> Derivation:
    """Table 3-3 "Resolution": the output word's LSB as a uniform rounding error (of a word
    of ``word_bits`` bits, else the encoder's; 0: no word, the angle read unrounded)."""
    if word_bits == 0:
        return Derivation(0.0, "no encoder word", "encoder_bits 0: the angle is not rounded")
    if word_bits is not None:
        encoder = replace(encoder, word_bits=word_bits)
    sigma = encoder.lsb_rad / encoder.quantization_divisor
    half_counts = encoder.counts_per_turn(disc.speed) // 2
    return Derivation(
        sigma,
        "sigma = (360 deg / 2^bits) / sqrt12; counts per turn 2 (full wave) x 2 (double angle) "
        "x n x N",
        f"360 deg / 2^{encoder.word_bits} = {arcsec(encoder.lsb_rad)} (phase counting 2 x "
        f"{disc.speed} x {encoder.quantization} = {half_counts} per turn, "
        f"{arcsec(FULL_TURN_RAD / half_counts)}, x2 full wave) / "
        f"{encoder.quantization_divisor:.4g} = {arcsec(sigma)}",
    )


@dataclass(frozen=True)
class Preamp:
    """The on-gimbal sine/cosine preamplifier pair of Sec. 4.2.1.2, G = A K / (A + K)."""

    open_loop_gain: float = physical(3e4, "voltage_gain", "Sec. 4.2.1.2: A = 3 x 10^4")
    feedback_gain: float = physical(100.0, "voltage_gain", "Sec. 4.2.1.2: K = 100")
    open_loop_match: float = physical(
        "5 %", "ratio", "Sec. 4.2.1.2: the pair's open-loop gains within 5 % of one another"
    )
    resistor_tolerance: float = physical(
        "0.01 %", "ratio", "Sec. 4.2.1.2: feedback resistors within 0.01 % (2e-4 between a pair)"
    )

    def __post_init__(self):
        checks.fields(self, checks.positive, "open_loop_gain", "feedback_gain")
        checks.fields(self, checks.non_negative, "open_loop_match", "resistor_tolerance")

    @property
    def gain_match(self) -> float:
        """The pair's relative gain difference delta, linear worst case (3.65e-4)."""
        return preamp_gain_match(
            self.open_loop_gain,
            self.feedback_gain,
            self.open_loop_match,
            2.0 * self.resistor_tolerance,
        )


def gain_imbalance_rms_rad(ratio: float, speed: int = 256) -> float:
    """Rms over the angle of atan((1 + delta) tan phi) - phi, / speed.

    The error is the series sum_k q^k sin(2 k phi) / k with q = delta / (2 + delta), so its
    mean square is sum_k q^(2k) / (2 k^2) = Li2(q^2) / 2."""
    q2 = (ratio / (2.0 + ratio)) ** 2
    term, k, mean_square = q2, 1, 0.0
    while term > 1e-18 * max(mean_square, 1e-300) and k < 10000:
        mean_square += term / (2.0 * k * k)
        k += 1
        term *= q2
    return math.sqrt(mean_square) / speed


def gain_unbalance(
    preamp: Preamp = Preamp(), disc: InductosynDisc = InductosynDisc()
) -> Derivation:
    """Table 3-3 "Gain Unbalance" (512 theta): the sine/cosine gain mismatch delta of the
    preamplifiers, atan((1 + delta) tan phi) - phi / n, as its rms over the gimbal angle."""
    delta = preamp.gain_match
    total = preamp.open_loop_gain + preamp.feedback_gain
    sigma = gain_imbalance_rms_rad(delta, disc.speed)
    peak = gain_imbalance_peak_rad(delta, disc.speed)
    return Derivation(
        sigma,
        "delta = K/(A+K) dA/A + A/(A+K) dK/K; sigma = rms_phi[atan((1+delta) tan phi) - phi] / n",
        f"delta = {preamp.feedback_gain / total:.3g} x {preamp.open_loop_match:.3g} + "
        f"{preamp.open_loop_gain / total:.4g} x {2 * preamp.resistor_tolerance:.3g} = "
        f"{delta:.3g}: "
        f"peak {arcsec(peak)}, rms {arcsec(sigma)} at {2 * disc.speed} theta",
    )


@dataclass(frozen=True)
class PhaseConverter:
    """The amplitude-to-phase converter of Sec. 4.2.1.3 (active Kronacher style)."""

    phase_error_rad: float = physical(
        "0.03 deg",
        "angle",
        "Sec. 4.2.1: worst case +/-0.03 deg electrical (Sec. 4.2.1.3 prints +/-0.025 deg)",
    )
    worst_case_divisor: float = physical(
        3.0, "number", "assumption: a computed worst case read as 3 sigma"
    )

    def __post_init__(self):
        checks.non_negative("phase_error_rad", self.phase_error_rad)
        checks.positive("worst_case_divisor", self.worst_case_divisor)


def a_phi_converter(
    converter: PhaseConverter = PhaseConverter(), disc: InductosynDisc = InductosynDisc()
) -> Derivation:
    """Table 3-3 "A-phi Converter": the converter's worst-case electrical phase error / n,
    the worst case read as 3 sigma."""
    mechanical = phase_error_rad(converter.phase_error_rad, disc.speed)
    sigma = mechanical / converter.worst_case_divisor
    return Derivation(
        sigma,
        "sigma = dphi_el / n / 3",
        f"{converter.phase_error_rad / RAD_PER_DEG:.3g} deg el / {disc.speed} = "
        f"{arcsec(mechanical)} / {converter.worst_case_divisor:.3g} = {arcsec(sigma)}",
    )


def word_lsb_rad(bits: int = 22) -> float:
    """LSB of an encoder word of ``bits`` bits spanning one turn (0.309 arcsec for 22 bits)."""
    return FULL_TURN_RAD / 2**bits


def excitation_frequency_hz(clock_hz: float = 2.82e6, n: int = 15, N: int = 4096) -> float:
    """Excitation synthesised from the main clock, f_e = (n / N) f_c = 10.327 kHz."""
    return n / N * clock_hz


def phase_error_rad(phase_el_rad: float, speed: int = 256, relative: bool = False) -> float:
    """Mechanical angle of an electrical phase error on an n-speed channel; an error in the
    A-B relative phase (double angle) is halved again."""
    return phase_el_rad / (speed * (2 if relative else 1))


def gain_imbalance_peak_rad(ratio: float, speed: int = 256) -> float:
    """Peak mechanical error of a sine/cosine channel gain mismatch ``ratio`` (delta).

    The electrical error atan((1 + delta) tan phi) - phi peaks where tan phi = (1 + delta)^-1/2,
    at 2 atan(sqrt(1 + delta)) - pi/2 (about delta/2), and varies at 2n theta (the 512-theta row
    of Table 3-3)."""
    peak_el = abs(2.0 * math.atan(math.sqrt(1.0 + ratio)) - math.pi / 2)
    return peak_el / speed


def preamp_gain_match(
    open_loop_gain: float = 3e4,
    feedback_gain: float = 100.0,
    open_loop_match: float = 5e-2,
    resistor_match: float = 2e-4,
) -> float:
    """Relative gain mismatch of the closed-loop preamplifiers G = A K / (A + K), linear worst
    case: dG/G = K/(A+K) dA/A + A/(A+K) dK/K (Sec. 4.2.1; 3.65e-4 with the report's values)."""
    total = open_loop_gain + feedback_gain
    return feedback_gain / total * open_loop_match + open_loop_gain / total * resistor_match
