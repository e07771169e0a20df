"""Inductosyn readout encoding (report Section 4.2.1): how encoder imperfections become angle.

A multispeed Inductosyn of ``speed`` n (256 for the fine channel) divides an electrical phase
error by n on its way to a mechanical angle.  The encoder's 22-bit output word (8 coarse +
14 fine bits) has an LSB of 360 deg / 2^22 = 0.309 arcsec; the text's 0.618 arcsec (2^21)
omits the factor two of full-wave counting (report-reading.md D12).
"""

from __future__ import annotations

import math

FULL_TURN_RAD = 2.0 * math.pi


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
