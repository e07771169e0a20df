"""Four Sensor Electronics rows of Table 3-3 from the Inductosyn electronics of Sec. 4.2.1:
the zero-crossing offset and the logic phase stability (bias drifts over the steady
temperature band), the excitation harmonics and the sine/cosine cross-coupling (periodic
errors of the electrical angle phi = n theta).

The encoder measures the relative phase of the converter outputs A ~ sin(w t - phi) and
B ~ sin(w t + phi): a differential delay dt between the A and B paths is an electrical error
w dt / 2, a mechanical one w dt / (2 n) (0.0261 arcsec per ns for n = 256).  The phase counter
counts "full-wave" (both edges of A and B), so a symmetric edge shift (a DC offset) cancels.

The amplitude-to-phase converter (Figure 4-16) is modelled by what its design criteria give
(tau = 1/w_e, A1 = K1, A2 = K2): A = V_c + P(s) V_s, B = V_c - P(s) V_s with the first-order
all-pass P(s) = (1 - s tau)/(1 + s tau), P(j w_e) = -j.  An excitation harmonic h meets
P(j h w_e), not -j, and moves the zero crossings by an amount that depends on phi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pads_models import checks
from pads_models.hardware.derivation import Derivation, Thermal, arcsec, physical
from pads_models.units import ARCSEC_PER_RAD

UNIFORM_SPAN = math.sqrt(12.0)  # 1 sigma of a value spread uniformly over a span


@dataclass(frozen=True)
class EncoderTiming:
    """The clock, carrier and time-sharing of the encoder (Sec. 4.2.1, 4.2.1.1, 4.2.1.4): a
    system's ``sensor_electronics.encoder`` and its Inductosyn's speed (``of``)."""

    clock_hz: float = 2.82e6  # Sec. 4.2.1.1: the main clock f_c
    quantization: int = 4096  # Sec. 4.2.1.1: N, clock cycles per count
    counting_cycles: int = 15  # Sec. 4.2.1.1: n_c, carrier cycles counted
    channel_cycles: int = 16  # Sec. 4.2.1.4: per channel (15 counting + 1 housekeeping)
    channels: int = 4  # Sec. 4.2.1.4: 2 axes x coarse and fine, one encoder
    speed: int = 256  # Sec. 4.2.1: n, the multi-speed winding's speed

    @classmethod
    def of(cls, encoder, disc) -> EncoderTiming:
        """The timing of an ``inductosyn.Encoder`` reading an ``inductosyn.InductosynDisc``."""
        return cls(
            encoder.clock_hz,
            encoder.quantization,
            encoder.cycles,
            encoder.channel_cycles,
            encoder.channels,
            disc.speed,
        )

    def __post_init__(self):
        checks.positive("clock_hz", self.clock_hz)
        for name in ("quantization", "counting_cycles", "channel_cycles", "channels", "speed"):
            checks.whole(name, getattr(self, name), 1)
        if self.channel_cycles < self.counting_cycles:
            raise ValueError("channel_cycles: expected at least counting_cycles")

    @property
    def excitation_hz(self) -> float:
        """f_e = (n_c / N) f_c = 10.327 kHz."""
        return self.counting_cycles / self.quantization * self.clock_hz

    @property
    def rad_per_s(self) -> float:
        """Mechanical angle per second of A-B differential delay, w_e / (2 n)."""
        return 2.0 * math.pi * self.excitation_hz / (2 * self.speed)

    @property
    def channel_period_s(self) -> float:
        """One channel's encoding period, 16 carrier cycles (1.55 ms)."""
        return self.channel_cycles / self.excitation_hz

    @property
    def frame_period_s(self) -> float:
        """The time between two reads of one channel, 4 channels (6.20 ms)."""
        return self.channels * self.channel_period_s


# --- 1. zero-crossing offset -----------------------------------------------------------------


@dataclass(frozen=True)
class ZeroCrossingDetectors:
    """The A and B zero-crossing detectors (comparators) after the converters (Sec. 4.2.1)."""

    delay_tempco_s_per_K: float = physical(
        "0.2 ns/K",
        "time_drift",
        "assumption: an IC comparator of ~200 ns delay changing ~0.1 %/K (datasheet order)",
    )
    tempco_spread: float = physical(
        0.2, "ratio", "assumption: two comparators of one type differ by 20 % in delay tempco"
    )
    offset_drift_V_per_K: float = physical(
        "10 uV/K", "voltage_drift", "assumption: typical input offset drift of an IC comparator"
    )
    signal_amplitude_V: float = physical(
        "0.3 V",
        "voltage",
        "Sec. 4.2.1: 'a few millivolts' (3 mV, assumption) times the preamplifiers' gain of 100",
    )
    offset_rejection: float = physical(
        0.1,
        "ratio",
        "assumption: full-wave counting cancels an offset's edge shifts to 10 % (rising and"
        " falling slopes matched to 10 %)",
    )
    span_divisor: float = physical(
        UNIFORM_SPAN, "number", "assumption: temperature uniform over the band, span / sqrt 12"
    )

    def __post_init__(self):
        checks.fields(
            self,
            checks.non_negative,
            "delay_tempco_s_per_K",
            "tempco_spread",
            "offset_drift_V_per_K",
            "offset_rejection",
        )
        checks.fields(self, checks.positive, "signal_amplitude_V", "span_divisor")


def zero_crossing_offset(
    zcd: ZeroCrossingDetectors,
    timing: EncoderTiming,
    thermal: Thermal,
) -> Derivation:
    """Bias drift of the A-B timing from the two zero-crossing detectors over the steady
    band: their delay tempcos' difference and their offset drifts over the signal's slope
    2 pi f_e V (what full-wave counting leaves of it); the two detectors independent."""
    band = thermal.steady_band_K
    slope = 2.0 * math.pi * timing.excitation_hz * zcd.signal_amplitude_V
    delay_s = math.sqrt(2.0) * zcd.tempco_spread * zcd.delay_tempco_s_per_K * band
    offset_s = math.sqrt(2.0) * zcd.offset_rejection * zcd.offset_drift_V_per_K * band / slope
    span_s = math.hypot(delay_s, offset_s)
    sigma = span_s * timing.rad_per_s / zcd.span_divisor
    return Derivation(
        sigma_rad=sigma,
        equation="sigma = sqrt2 dT RSS(s k_d, r k_v / (2 pi f_e V)) w_e / (2 n) / d",
        basis=(
            f"sqrt2 x {band:g} K x RSS({zcd.tempco_spread:g} x"
            f" {zcd.delay_tempco_s_per_K * 1e9:g} ns/K, {zcd.offset_rejection:g} x"
            f" {zcd.offset_drift_V_per_K * 1e6:g} uV/K / {slope:.3g} V/s) = {span_s * 1e9:.3g} ns"
            f" x {timing.rad_per_s * 1e-9 * ARCSEC_PER_RAD:.4f} arcsec/ns"
            f" / {zcd.span_divisor:.3g} = {arcsec(sigma)}"
        ),
    )


# --- 2. logic phase stability ----------------------------------------------------------------


@dataclass(frozen=True)
class LogicPaths:
    """The logic between the zero-crossing detectors and the phase counter: channel select,
    synchronizer to the clock, sense logic (Sec. 4.2.1.4).  The reference R only times the
    frame, so its delay does not enter the A-B count."""

    gate_delay_tempco_s_per_K: float = physical(
        "0.2 ns/K",
        "time_drift",
        "assumption: a low-power CMOS gate of ~60 ns delay changing ~0.3 %/K (datasheet order)",
    )
    gates_a: int = physical(
        4, "count", "assumption: channel select AND-OR, synchronizer, sense gate on A"
    )
    gates_b: int = physical(4, "count", "assumption: the same stages on B")
    tempco_spread: float = physical(
        0.2, "ratio", "assumption: gates of one type differ by 20 % in delay tempco"
    )
    span_divisor: float = physical(
        UNIFORM_SPAN, "number", "assumption: temperature uniform over the band, span / sqrt 12"
    )

    def __post_init__(self):
        checks.non_negative("gate_delay_tempco_s_per_K", self.gate_delay_tempco_s_per_K)
        checks.non_negative("tempco_spread", self.tempco_spread)
        checks.whole("gates_a", self.gates_a)
        checks.whole("gates_b", self.gates_b)
        checks.positive("span_divisor", self.span_divisor)


def logic_phase_stability(
    logic: LogicPaths,
    timing: EncoderTiming,
    thermal: Thermal,
) -> Derivation:
    """Bias drift of the A-B differential logic delay over the steady band: the gate-count
    difference drifts coherently, each gate's tempco spread independently.  The gimbal's
    motion during the time-shared reads is rate-dependent noise, not in this row
    (``read_latency_error``)."""
    band = thermal.steady_band_K
    k = logic.gate_delay_tempco_s_per_K
    odd = logic.gates_a - logic.gates_b
    spread2 = (logic.gates_a + logic.gates_b) * logic.tempco_spread**2
    span_s = k * band * math.sqrt(odd**2 + spread2)
    sigma = span_s * timing.rad_per_s / logic.span_divisor
    return Derivation(
        sigma_rad=sigma,
        equation="sigma = k dT sqrt((N_A - N_B)^2 + (N_A + N_B) s^2) w_e / (2 n) / d",
        basis=(
            f"{k * 1e9:g} ns/K x {band:g} K x sqrt({odd}^2 + {logic.gates_a + logic.gates_b}"
            f" x {logic.tempco_spread:g}^2) = {span_s * 1e9:.3g} ns"
            f" x {timing.rad_per_s * 1e-9 * ARCSEC_PER_RAD:.4f} arcsec/ns"
            f" / {logic.span_divisor:.3g} = {arcsec(sigma)}"
        ),
    )


def read_latency_error(rate_rad_per_s: float, timing: EncoderTiming) -> dict:
    """What the time-shared encoder does to a turning gimbal (not a bias: it follows the
    rate): the angle moved during one 15-cycle count (the count gives its mean), between the
    count's middle and the end of its channel period, and over one 4-channel frame (the
    oldest a read can be)."""
    counting_s = timing.counting_cycles / timing.excitation_hz
    return {
        "window_rad": rate_rad_per_s * counting_s,
        "mid_window_to_dump_rad": rate_rad_per_s * (timing.channel_period_s - counting_s / 2),
        "frame_rad": rate_rad_per_s * timing.frame_period_s,
    }


# --- 3. excitation harmonics -----------------------------------------------------------------


@dataclass(frozen=True)
class Excitation:
    """The synthesized excitation (Sec. 4.2.1.1): 15 steps per half cycle (the 15 x 15 loop
    counter, then the divide-by-two's polarity), a tone filter, the power amplifier driving
    the Inductosyn rotors."""

    steps: int = physical(30, "count", "Sec. 4.2.1.1: 309.81 kHz / 10.327 kHz steps per cycle")
    filter_center_hz: float = physical(
        "10.5 kHz", "frequency", "Sec. 4.2.1.1: the standard telemetry tone filter's centre"
    )
    filter_q: float = physical(
        7.0, "number", "assumption: a band of +/-7.5 % (IRIG channel 13 at 10.5 kHz), Q = 1/0.15"
    )
    filter_sections: int = physical(
        2, "count", "assumption: two tuned sections (a 4-pole band-pass, usual for such filters)"
    )
    step_tolerance: float = physical(
        "0.1 %", "ratio", "assumption: step levels set by 0.1 % resistors (1 sigma)"
    )
    highest_harmonic: int = physical(
        601, "count", "assumption: harmonics above this left out (they change sigma < 0.1 %)"
    )

    def __post_init__(self):
        checks.whole("steps", self.steps, 2)
        if self.steps % 2:
            raise ValueError(f"steps: expected an even number (two half cycles), got {self.steps}")
        checks.positive("filter_center_hz", self.filter_center_hz)
        checks.positive("filter_q", self.filter_q)
        checks.whole("filter_sections", self.filter_sections)
        checks.non_negative("step_tolerance", self.step_tolerance)
        checks.whole("highest_harmonic", self.highest_harmonic, 3)


def step_levels(steps: int) -> np.ndarray:
    """The staircase's levels over one cycle: sin at each step's centre, the second half the
    first half inverted."""
    half = np.sin(np.pi * (np.arange(steps // 2) + 0.5) / (steps // 2))
    return np.concatenate([half, -half])


def staircase_harmonics(levels: np.ndarray, orders: np.ndarray) -> np.ndarray:
    """Complex amplitudes E_h (signal = sum Im(E_h exp(j h w t))) of a staircase of equal steps
    with these levels (a trailing axis: one staircase per column), for each order h."""
    basis = _staircase_basis(len(levels), tuple(np.asarray(orders, dtype=float)))
    return basis @ np.asarray(levels, dtype=complex)  # complex @ complex: BLAS, the same bits


@lru_cache(maxsize=16)
def _staircase_basis(m: int, orders: tuple[float, ...]) -> np.ndarray:
    """E_h per unit level of each of m equal steps (the same for every what-if of a budget's
    elasticities, which vary everything but the staircase)."""
    h = np.array(orders)
    turns = np.exp(-1j * np.outer(h, 2.0 * np.pi * np.arange(m + 1) / m))
    basis = (turns[:, :-1] - turns[:, 1:]) / (np.pi * h[:, None])
    basis.setflags(write=False)
    return basis


def chain_response(exc: Excitation, f_e_hz: float, orders: np.ndarray) -> np.ndarray:
    """Tone filter (identical second-order band-pass sections) times the rotor-to-stator
    coupling (emf = M dI/dt, the rotor current following the voltage: x h)."""
    x = orders * f_e_hz / exc.filter_center_hz
    section = 1.0 / (1.0 + 1j * exc.filter_q * (x - 1.0 / x))
    return section**exc.filter_sections * orders


def normalized(orders: np.ndarray, amplitudes: np.ndarray) -> np.ndarray:
    """Harmonics relative to the fundamental (orders[0] must be 1), in time re-referenced so
    that the fundamental is sin(w t)."""
    first = amplitudes[0]
    return amplitudes / abs(first) * np.exp(-1j * orders * np.angle(first))


def allpass(orders: np.ndarray) -> np.ndarray:
    """The converter's all-pass P(j h w_e) with tau = 1/w_e."""
    return (1.0 - 1j * orders) / (1.0 + 1j * orders)


def error_sine_coefficients(orders: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First order in the harmonics z_h (relative to the fundamental): the electrical error
    sum_m s_m sin(m phi), with s_m = -sum Re(z_h p_h) [h + 1 = m] - sum Re(z_h q_h) [h - 1 = m],
    p = (1 - j P)/2, q = (1 + j P)/2.  Returns (m, s_m); z may carry a trailing axis (one
    column per cause), and s_m then has it too."""
    g = allpass(orders)
    p = (1.0 - 1j * g) / 2.0
    q = (1.0 + 1j * g) / 2.0
    shape = z.shape[1:]
    weights = (p, q) if not shape else (p[:, None], q[:, None])
    s = np.zeros((int(orders.max()) + 2, *shape))
    np.add.at(s, orders + 1, -np.real(z * weights[0]))
    np.add.at(s, orders - 1, -np.real(z * weights[1]))
    m = np.arange(1, len(s))
    return m, s[1:]


def harmonic_error_closed_form(phi: np.ndarray, orders: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The electrical error at each phi, to first order (``error_sine_coefficients``)."""
    m, s = error_sine_coefficients(orders, z)
    return np.sin(np.outer(phi, m)) @ s


def _excitation_terms(exc: Excitation, timing: EncoderTiming):
    """The odd harmonic orders and, at the converter's input relative to the fundamental,
    the nominal staircase's amplitudes and each distinct step level's 1-sigma contribution
    (levels i and m/2 - 1 - i are one resistor, used in both half cycles)."""
    orders = np.arange(1, exc.highest_harmonic + 1, 2)
    levels = step_levels(exc.steps)
    half = exc.steps // 2
    chain = chain_response(exc, timing.excitation_hz, orders)
    nominal = staircase_harmonics(levels, orders) * chain
    masks = np.zeros((exc.steps, (half + 1) // 2))
    for j in range(masks.shape[1]):
        masks[[j, half - 1 - j, j + half, 2 * half - 1 - j], j] = 1.0
    per_level = staircase_harmonics(levels[:, None] * masks, orders) * chain[:, None]
    per_level *= exc.step_tolerance
    first = nominal[0]
    scale = np.exp(-1j * orders * np.angle(first)) / abs(first)
    return orders, nominal * scale, per_level * scale[:, None]


def excitation_harmonics(exc: Excitation, timing: EncoderTiming) -> Derivation:
    """The periodic error of the excitation's residual harmonics (the 30-step staircase's
    h = 30 k +/- 1 of amplitude 1/h, and the 3rd, 5th, ... of the step levels' tolerance),
    through the tone filter and the rotor, turned into an error of phi by the converter's
    all-pass: sigma over a uniform angle, sqrt(sum_m s_m^2 / 2) / n."""
    orders, nominal, per_level = _excitation_terms(exc, timing)
    m, s_nom = error_sine_coefficients(orders, nominal)
    _, s_tol = error_sine_coefficients(orders, per_level)
    var_nom = float(np.sum(s_nom**2)) / 2.0
    var_tol = float(np.sum(s_tol**2)) / 2.0
    sigma = math.sqrt(var_nom + var_tol) / timing.speed
    worst = int(m[np.argmax(np.abs(s_nom))])
    return Derivation(
        sigma_rad=sigma,
        equation=(
            "e(phi) = -sum_h [Re(z_h p_h) sin((h+1) phi) + Re(z_h q_h) sin((h-1) phi)];"
            " sigma = sqrt(sum s_m^2 / 2) / n"
        ),
        basis=(
            f"staircase {exc.steps} steps, filter Q {exc.filter_q:g} x {exc.filter_sections},"
            f" x h at the rotor: RSS(steps {math.sqrt(var_nom) * 1e6:.3g} urad el, largest at"
            f" {worst} phi; {exc.step_tolerance:.2g} levels {math.sqrt(var_tol) * 1e6:.3g}"
            f" urad el) / {timing.speed} = {arcsec(sigma)}"
        ),
    )


def converter_error_numeric(
    waveform: np.ndarray, phi: np.ndarray, samples_per_cycle: int = 7680
) -> np.ndarray:
    """The electrical error at each phi by brute force: one period of the excitation as
    it reaches the converter (``waveform``, any sampling), V_s = sin(phi) e(t), V_c =
    cos(phi) e(t); A = V_c + P V_s and B = V_c - P V_s formed by the FFT; the rising and
    falling zero crossings of A and B found by interpolation and averaged (full-wave); the
    error is half the A-B phase difference less phi."""
    spectrum = np.fft.rfft(waveform) / len(waveform)
    orders = np.arange(len(spectrum))
    full = np.zeros(samples_per_cycle // 2 + 1, complex)
    keep = min(len(spectrum), len(full) - 1)
    full[:keep] = spectrum[:keep]
    e = np.fft.irfft(full * samples_per_cycle, samples_per_cycle)
    ap = np.ones(len(full), complex)
    ap[1:] = allpass(orders[1 : len(full)].astype(float))
    e_ap = np.fft.irfft(full * ap * samples_per_cycle, samples_per_cycle)
    t = 2.0 * np.pi * np.arange(samples_per_cycle) / samples_per_cycle
    errors = np.empty(len(phi))
    for k, ph in enumerate(phi):
        a = np.cos(ph) * e + np.sin(ph) * e_ap
        b = np.cos(ph) * e - np.sin(ph) * e_ap
        errors[k] = (_mean_crossing(a, t) - _mean_crossing(b, t)) / 2.0
    return np.angle(np.exp(1j * 2.0 * (errors - phi))) / 2.0


def _mean_crossing(x: np.ndarray, t: np.ndarray) -> float:
    """Carrier phase of a near-sinusoid's upward zero crossing, from the mean of its rising
    crossing and its falling crossing less pi (full-wave)."""
    nxt = np.roll(x, -1)
    step = t[1] - t[0]
    found = {}
    for sign in (1, -1):
        idx = np.nonzero((sign * x <= 0) & (sign * nxt > 0))[0]
        if len(idx) != 1:
            raise ValueError("the waveform does not cross zero once each way per cycle")
        i = idx[0]
        found[sign] = t[i] + step * x[i] / (x[i] - nxt[i])
    rising, falling = found[1], found[-1] - np.pi
    mean = rising + np.angle(np.exp(1j * (falling - rising))) / 2.0
    return float(mean)


# --- 4. cross-coupling -----------------------------------------------------------------------


@dataclass(frozen=True)
class CrossCoupling:
    """In-phase coupling between the sine and cosine channels (preamplifiers, gimbal cable,
    the data link to the SEA)."""

    isolation_db: float = physical(
        70.0,
        "number",
        "assumption: 70 dB channel-to-channel isolation at 10 kHz (60 to 80 dB typical of"
        " a shared harness and board), all of it in phase (the worst case)",
    )

    def __post_init__(self):
        checks.positive("isolation_db", self.isolation_db)

    @property
    def coupling(self) -> float:
        """c = 10^(-isolation/20)."""
        return 10.0 ** (-self.isolation_db / 20.0)


def cross_coupling(xc: CrossCoupling, timing: EncoderTiming) -> Derivation:
    """V_s + c V_c and V_c + c V_s: the electrical error c cos(2 phi) (512 theta on the
    256-speed channel), sigma over a uniform angle c / (sqrt 2 n).  A coupling in quadrature
    with the carrier (a stray capacitance into a resistive node) moves A and B alike and
    cancels in their relative phase to first order."""
    c = xc.coupling
    sigma = c / (math.sqrt(2.0) * timing.speed)
    return Derivation(
        sigma_rad=sigma,
        equation="e(theta) = (c / n) cos(2 n theta), c = 10^(-I/20); sigma = c / (sqrt2 n)",
        basis=(
            f"c = 10^(-{xc.isolation_db:g}/20) = {c:.3g} rad el / (sqrt2 x {timing.speed})"
            f" = {arcsec(sigma)}"
        ),
    )


def coupled_error_numeric(coupling: complex, phi: np.ndarray) -> np.ndarray:
    """The electrical error of coupled channels by phasors: V_s = sin phi + c cos phi,
    V_c = cos phi + c sin phi (c complex: its imaginary part in quadrature with the
    carrier), A = V_c - j V_s, B = V_c + j V_s at the carrier; half the A-B phase less phi."""
    vs = np.sin(phi) + coupling * np.cos(phi)
    vc = np.cos(phi) + coupling * np.sin(phi)
    a = vc - 1j * vs
    b = vc + 1j * vs
    relative = np.angle(b / a)
    return np.angle(np.exp(1j * (relative - 2.0 * phi))) / 2.0
