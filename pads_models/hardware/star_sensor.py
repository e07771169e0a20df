"""Star Sensor Unit photometry and null shift (report Section 4.1.1).

The NEA chain of Section 4.1.1: the S-20-weighted irradiance of a +3.5 Mv A0 star
(6e-14 W/cm^2) through a 54 cm^2 aperture, 0.072 A/W photocathode and 0.7 optics gives a
photocurrent of 1.64e-13 A, about 850 photoelectrons per 1/1200 s axis sample, a centroid
error of theta/sqrt(N) = 3.04 arcsec per scan for an 88.6 arcsec IFOV, and, averaged over
n = f_s / (2 B) = 6 samples, an NEA of 1.24 arcsec.  Shot noise only, as in the report;
background and a dynode excess-noise factor are optional additions (defaults reproduce it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pads_models import checks
from pads_models.units import ARCSEC_PER_RAD

ELECTRON_CHARGE_C = 1.6e-19  # the report's rounded value (Sec. 4.1.1)


@dataclass(frozen=True)
class Photometry:
    """Sensor constants of Section 4.1.1 (SI inside; names carry the unit)."""

    ifov_rad: float = 88.6 / ARCSEC_PER_RAD
    ref_magnitude: float = 3.5
    ref_irradiance_W_per_m2: float = 6e-14 * 1e4  # 6e-14 W/cm^2, A0 star of +3.5 Mv
    aperture_m2: float = 54e-4
    responsivity_A_per_W: float = 0.072
    transmission: float = 0.7
    sample_time_s: float = 1.0 / 1200.0
    scan_frequency_hz: float = 300.0
    bandwidth_hz: float = 25.0
    background_e_per_s: float = 0.0
    excess_noise_factor: float = 1.0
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
