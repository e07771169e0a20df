"""Star Sensor Unit photometry and null shift (report Section 4.1.1).

The NEA chain of Section 4.1.1: the S-20-weighted irradiance of a +3.5 Mv A0 star
(6e-14 W/cm^2) through a 54 cm^2 aperture, 0.072 A/W photocathode and 0.7 optics gives a
photocurrent of 1.64e-13 A, about 850 photoelectrons per 1/1200 s axis sample, a centroid
error of theta/sqrt(N) = 3.04 arcsec per scan for an 88.6 arcsec IFOV, and, averaged over
n = f_s / (2 B) = 6 samples, an NEA of 1.24 arcsec.  Shot noise only, as in the report;
background and a dynode excess-noise factor are optional additions (defaults reproduce it).

The null shift of Section 4.1.1 (the "Electronic Bias" row of Table 3-2): LM101A offset
drifts over the steady-state band at the track integrator's input, the coil driver's input
and the output error amplifier, carried through the tracking loop's gains to the output
and divided by the output scale factor: 0.48 mV / 6.67 mV/arcsec = 0.072 arcsec.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pads_models import checks
from pads_models.hardware.derivation import Derivation, Thermal, arcsec, physical
from pads_models.units import ARCSEC_PER_RAD

ELECTRON_CHARGE_C = 1.6e-19  # the report's rounded value (Sec. 4.1.1)


@dataclass(frozen=True)
class Photometry:
    """Sensor constants of Section 4.1.1 (SI inside; names carry the unit)."""

    ifov_rad: float = physical(
        "88.6 arcsec", "angle", "Sec. 4.1.1: the image dissector's IFOV theta in the NEA"
    )
    ref_magnitude: float = physical(3.5, "magnitude", "Sec. 4.1.1: the reference A0 star, +3.5 Mv")
    ref_irradiance_W_per_m2: float = physical(
        "6e-14 W/cm^2", "irradiance", "Sec. 4.1.1: S-20-weighted irradiance of the reference star"
    )
    aperture_m2: float = physical("54 cm^2", "area", "Sec. 4.1.1: effective collecting aperture")
    responsivity_A_per_W: float = physical(
        "0.072 A/W", "responsivity", "Sec. 4.1.1: S-20 photocathode peak response"
    )
    transmission: float = physical(0.7, "ratio", "Sec. 4.1.1: optical efficiency, 70 %")
    sample_time_s: float = physical(
        "1/1200 s", "time", "Sec. 4.1.1: one axis sample (four arms per 300 Hz scan)"
    )
    scan_frequency_hz: float = physical(
        "300 Hz", "frequency", "Sec. 4.1.1: the tracking scan's sweep frequency f_s"
    )
    bandwidth_hz: float = physical("25 Hz", "frequency", "Sec. 4.1.1: tracking bandwidth B")
    background_e_per_s: float = physical(
        0.0, "number", "assumption: background photoelectrons per second, none (the report's)"
    )
    excess_noise_factor: float = physical(
        1.0, "number", "assumption: dynode excess-noise factor, 1 (shot noise only, the report's)"
    )
    electron_charge_C: float = ELECTRON_CHARGE_C

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "ifov_rad",
            "ref_irradiance_W_per_m2",
            "aperture_m2",
            "responsivity_A_per_W",
            "transmission",
            "sample_time_s",
            "scan_frequency_hz",
            "bandwidth_hz",
            "excess_noise_factor",
            "electron_charge_C",
        )
        checks.number("ref_magnitude", self.ref_magnitude)
        checks.non_negative("background_e_per_s", self.background_e_per_s)


@dataclass(frozen=True)
class NeaChain:
    """Every intermediate of the Section 4.1.1 NEA derivation for one star magnitude."""

    magnitude: float
    irradiance_W_per_m2: float
    photocurrent_A: float
    electron_rate_per_s: float
    electrons_per_sample: float
    scan_error_rad: float
    samples_per_measurement: float
    nea_rad: float


def nea_chain(magnitude: float, phot: Photometry = Photometry()) -> NeaChain:
    """Photon-noise NEA of a star of ``magnitude`` (instrument magnitude, A0 reference)."""
    irradiance = phot.ref_irradiance_W_per_m2 * 10.0 ** (-0.4 * (magnitude - phot.ref_magnitude))
    current = irradiance * phot.aperture_m2 * phot.responsivity_A_per_W * phot.transmission
    rate = current / phot.electron_charge_C
    signal = rate * phot.sample_time_s
    noise_count = math.sqrt(
        phot.excess_noise_factor * (signal + phot.background_e_per_s * phot.sample_time_s)
    )
    scan_error = phot.ifov_rad * noise_count / signal
    n_samples = phot.scan_frequency_hz / (2.0 * phot.bandwidth_hz)
    return NeaChain(
        magnitude,
        irradiance,
        current,
        rate,
        signal,
        scan_error,
        n_samples,
        scan_error / math.sqrt(n_samples),
    )


def nea_rad(magnitude: float, phot: Photometry = Photometry()) -> float:
    """NEA (rad, 1 sigma per axis); 1.24 arcsec at +3.5 Mv with the report's constants."""
    return nea_chain(magnitude, phot).nea_rad


def null_shift_output_V(
    dv_d1_V: float,
    dv_d2_V: float,
    dv_d3_V: float,
    k_ea: float = 3.7,
    r_c_V_per_mA: float = 0.2,
    k_i: float = 5e4,
    k_d_ifov_per_mA: float = 1.32,
    k_ed_V_per_ifov: float = 0.84,
) -> float:
    """RSS output offset of the three null-shift sources (Sec. 4.1.1, Figure 4-6):
    dV0 = K_EA dVd3 (+) K_EA R_C/(K_I K_D K_ED) dVd2 (+) K_EA R_C/(K_D K_ED) dVd1."""
    c1 = k_ea * r_c_V_per_mA / (k_d_ifov_per_mA * k_ed_V_per_ifov)
    c2 = c1 / k_i
    return math.hypot(k_ea * dv_d3_V, c2 * dv_d2_V, c1 * dv_d1_V)


def scale_factor_V_per_rad(
    ifov_rad: float = 84.0 / ARCSEC_PER_RAD,
    k_ea: float = 3.7,
    r_c_V_per_mA: float = 0.2,
    k_d_ifov_per_mA: float = 1.32,
) -> float:
    """SSU output per angle off null, K_EA R_C / (K_D theta) (Sec. 2.3.1.2): 6.674 mV/arcsec
    (printed 6.66 and 6.67) with the 84 arcsec IFOV of Sec. 2, 1376.6 V/rad, which is the
    servo's sensor gain Ks = 1375 V/rad of Sec. 3.3.3 (report-reading.md D7: 6.33 mV/arcsec with the
    88.6 arcsec of Sec. 4.1.1, so the scale factor fixes the IFOV at 84)."""
    return k_ea * r_c_V_per_mA / (k_d_ifov_per_mA * ifov_rad)


def opamp_drift_V(
    offset_tc_V_per_K: float, bias_tc_A_per_K: float, source_ohm: float, delta_T_K: float
) -> float:
    """Op-amp offset drift over a temperature excursion: (TCVos dT) (+) (TCIos R dT)."""
    return math.hypot(offset_tc_V_per_K * delta_T_K, bias_tc_A_per_K * source_ohm * delta_T_K)


def nea(photometry: Photometry, magnitude: float) -> Derivation:
    """The "Noise Equivalent Angle" row of Table 3-2: the photon-noise NEA of a star of
    ``magnitude`` (3.5, the reference star) per axis, Sec. 4.1.1's chain."""
    c = nea_chain(checks.number("magnitude", magnitude), photometry)
    background = photometry.background_e_per_s * photometry.sample_time_s
    ifov_arcsec = photometry.ifov_rad * ARCSEC_PER_RAD
    return Derivation(
        c.nea_rad,
        "NEA = theta sqrt(F (N + N_b)) / N / sqrt(f_s / 2B), N = H A S T t_s / q",
        f"{ifov_arcsec:.4g} arcsec x sqrt({photometry.excess_noise_factor:g}"
        f" x ({c.electrons_per_sample:.0f} + {background:.3g})) / {c.electrons_per_sample:.0f}"
        f" e- / sqrt({c.samples_per_measurement:g}) = {arcsec(c.nea_rad)}"
        f" ({magnitude:g} Mv)",
    )


@dataclass(frozen=True)
class Sensitivity:
    """The faintest star the SSU tracks (Sec. 2.3.1.2): the budget's NEA is its star's."""

    limit_magnitude: float = physical(
        3.5, "magnitude", "Sec. 2.3.1.2: sensitivity +3.5 Mv A0 stars (and brighter)"
    )

    def __post_init__(self):
        checks.number("limit_magnitude", self.limit_magnitude)


def limiting_nea(photometry: Photometry, sensitivity: Sensitivity) -> Derivation:
    """Table 3-2 "Noise Equivalent Angle": the NEA of the faintest star tracked (``nea``)."""
    return nea(photometry, sensitivity.limit_magnitude)


@dataclass(frozen=True)
class NullShift:
    """The tracking loop's null-shift electronics of one axis (Sec. 4.1.1, Figure 4-6):
    the LM101A drifts at three points of the loop and the loop's gains."""

    offset_voltage_drift_V_per_K: float = physical(
        "15 uV/K", "voltage_drift", "Sec. 4.1.1: LM101A input offset voltage drift, 15 uV/degC"
    )
    offset_current_drift_A_per_K: float = physical(
        "0.2 nA/K", "current_drift", "Sec. 4.1.1: LM101A input offset current drift, 0.2 nA/degC"
    )
    amplifier_source_ohm: float = physical(
        "90 kohm", "resistance", "Sec. 4.1.1: R = 90 kohm at the output error amplifier's input"
    )
    integrator_source_ohm: float = physical(
        "10 kohm",
        "resistance",
        "assumption: the track integrator's input resistor, a typical 10 kohm "
        "(the report's 0.076 mV implies about 12 kohm)",
    )
    driver_source_ohm: float = physical(
        "10 kohm", "resistance", "assumption: the coil driver's input resistor, a typical 10 kohm"
    )
    error_detector_V: float = physical(
        "0.3 mV",
        "voltage",
        "Sec. 4.1.1: error-detector summing point and video waveshape variations, 0.3 mV; "
        "a given level, not scaled with the temperature band",
    )
    integrator_gain: float = physical(5e4, "voltage_gain", "Sec. 4.1.1: K_I, integrator dc gain")
    deflection_ifov_per_A: float = physical(
        1320.0, "number", "Sec. 4.1.1: K_D = 1.32 IFOV/mA, deflection sensitivity (IFOV per A)"
    )
    error_amplifier_gain: float = physical(3.7, "voltage_gain", "Sec. 4.1.1: K_EA")
    detector_V_per_ifov: float = physical(
        0.84, "number", "Sec. 4.1.1: K_ED = 0.84 V/IFOV, the error detector's gain"
    )
    sense_resistor_ohm: float = physical(
        "200 ohm", "resistance", "Sec. 4.1.1: R_C = 0.2 V/mA, the current-sampling resistor"
    )
    ifov_rad: float = physical(
        "84 arcsec",
        "angle",
        "Sec. 2.3.1.2: the 84 arcsec IFOV, which the 6.67 mV/arcsec scale factor implies",
    )
    sigma_divisor: float = physical(
        1.0,
        "number",
        "Sec. 4.1.1 reading: the offset after a band-wide excursion taken as 1 sigma "
        "(sqrt(3) would read the band as the half-span of a uniform temperature)",
    )

    def __post_init__(self):
        checks.fields(
            self,
            checks.non_negative,
            "offset_voltage_drift_V_per_K",
            "offset_current_drift_A_per_K",
            "amplifier_source_ohm",
            "integrator_source_ohm",
            "driver_source_ohm",
            "error_detector_V",
        )
        checks.fields(
            self,
            checks.positive,
            "integrator_gain",
            "deflection_ifov_per_A",
            "error_amplifier_gain",
            "detector_V_per_ifov",
            "sense_resistor_ohm",
            "ifov_rad",
            "sigma_divisor",
        )


def null_offsets_V(null: NullShift, thermal: Thermal) -> tuple[float, float, float]:
    """dV_d1 (track integrator input: its LM101A (+) the error detector), dV_d2 (coil
    driver input) and dV_d3 (output error amplifier) over the steady-state band."""
    drift = (null.offset_voltage_drift_V_per_K, null.offset_current_drift_A_per_K)
    band = thermal.steady_band_K
    return (
        math.hypot(opamp_drift_V(*drift, null.integrator_source_ohm, band), null.error_detector_V),
        opamp_drift_V(*drift, null.driver_source_ohm, band),
        opamp_drift_V(*drift, null.amplifier_source_ohm, band),
    )


def electronic_bias(null: NullShift, thermal: Thermal) -> Derivation:
    """The "Electronic Bias" row of Table 3-2: the null shift's output offset over the
    steady-state band divided by the scale factor (Sec. 4.1.1: 0.072 arcsec; the table
    carries 0.14, about twice it)."""
    d1, d2, d3 = null_offsets_V(null, thermal)
    gains = dict(
        k_ea=null.error_amplifier_gain,
        r_c_V_per_mA=null.sense_resistor_ohm * 1e-3,
        k_d_ifov_per_mA=null.deflection_ifov_per_A * 1e-3,
    )
    out = null_shift_output_V(
        d1, d2, d3, k_i=null.integrator_gain, k_ed_V_per_ifov=null.detector_V_per_ifov, **gains
    )
    scale = scale_factor_V_per_rad(null.ifov_rad, **gains)
    c1 = (  # K_EA R_C / (K_D K_ED), dimensionless
        null.error_amplifier_gain
        * null.sense_resistor_ohm
        / (null.deflection_ifov_per_A * null.detector_V_per_ifov)
    )
    c2 = c1 / null.integrator_gain
    sigma = out / scale / null.sigma_divisor
    return Derivation(
        sigma,
        "RSS(K_EA dV_d3, K_EA R_C/(K_I K_D K_ED) dV_d2, K_EA R_C/(K_D K_ED) dV_d1) "
        "/ (K_EA R_C/(K_D theta)) / k, dV = RSS(TCV_os, TCI_os R) dT",
        f"RSS({null.error_amplifier_gain:g} x {d3 * 1e3:.3g} mV, {c2:.2g} x {d2 * 1e3:.3g} mV,"
        f" {c1:.3g} x {d1 * 1e3:.3g} mV) = {out * 1e3:.3g} mV / "
        f"{scale / ARCSEC_PER_RAD * 1e3:.3g} mV/arcsec / {null.sigma_divisor:.3g} = "
        f"{arcsec(sigma)} (dT {thermal.steady_band_K:g} K)",
    )
