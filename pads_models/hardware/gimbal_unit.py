"""The Sensor Gimbal Unit's rows of Table 3-2 from its bearings and structure (Sec. 2.3.1,
4.1.2): runout and perpendicularity (the alignment of the gimbal axes), stress relaxation and
thermal shifts (their thermo-mechanical stability).

Each gimbal axis is the line through the centres of its two balls, one in each drive
housing, a bearing span ``L`` apart.  A radial motion of a ball centre, or a change of the
height at which a housing holds it, tilts that line by the displacement over ``L``.  One
gimbal's tilt moves the line of sight in one axis (the tilt about the boresight moves it
not at all), so the inner gimbal sets one axis and the outer gimbal the other; the row's one
per-axis value is their quadratic mean, sqrt((s_inner^2 + s_outer^2) / 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pads_models import checks
from pads_models.hardware.derivation import Derivation, Thermal, arcsec, physical

UIN = 1e-6 * 0.0254  # a micro-inch in metres


@dataclass(frozen=True)
class GimbalBearing:
    """The single-ball suspension of a gimbal axis (Sec. 4.1.2): tungsten-carbide balls in
    lapped stellite cups; the stationary cup inclined and eccentric, turned to adjust."""

    ball_diameter_m: float = physical(
        "0.5 in",
        "length",
        "assumption: 0.5 in, a ball carrying the 40 lb to 200 lb loads of Sec. 4.1.2",
    )
    sphericity: float = physical(
        "2 ppm", "ratio", "Sec. 4.1.2: ball sphericity two parts in a million (of its diameter)"
    )
    cup_roundness_m: float = physical(
        "5e-6 in",
        "length",
        "assumption: 5 uin out-of-round (peak to valley) of a lapped conical contact circle",
    )
    centering_residual_m: float = physical(
        "10e-6 in",
        "length",
        "assumption: 10 uin eccentricity left by the eccentric adjustment, the finest "
        "graduation of an electronic indicator",
    )
    retainer_inclination_rad: float = physical(
        "40 arcmin", "angle", "Sec. 4.1.2: stationary cup inclined 40 minutes of arc"
    )
    retainer_setting_rad: float = physical(
        "1 arcmin",
        "angle",
        "assumption: 1 arcmin, the step a stationary retainer is turned in by hand before "
        "it is clamped",
    )
    setting_divisor: float = physical(
        math.sqrt(12.0),
        "number",
        "assumption: the retainer stops anywhere within one step: uniform, sigma = step/sqrt(12)",
    )
    autocollimator_sigma_rad: float = physical(
        "0.2 arcsec",
        "angle",
        "assumption: 0.2 arcsec 1 sigma per reading, a photoelectric autocollimator",
    )
    alignment_readings: int = physical(
        2,
        "count",
        "assumption: the non-orthogonality read as the difference of two readings, one of "
        "each axis against a common reference",
    )

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "ball_diameter_m",
            "retainer_inclination_rad",
            "setting_divisor",
        )
        checks.fields(
            self,
            checks.non_negative,
            "sphericity",
            "cup_roundness_m",
            "centering_residual_m",
            "retainer_setting_rad",
            "autocollimator_sigma_rad",
        )
        checks.whole("alignment_readings", self.alignment_readings, low=1)


@dataclass(frozen=True)
class GimbalStructure:
    """The aged 356 aluminium housings and gimbal ring (Sec. 2.3.1, 4.1.2): identical drive
    housings on both ends of each axis for mechanical and thermal symmetry."""

    inner_bearing_span_m: float = physical(
        "8 in",
        "length",
        "assumption: 8 in between the inner balls, the SSU's 4 in primary in a 5 in barrel "
        "(Sec. 4.1.1) plus a drive housing on each side",
    )
    outer_bearing_span_m: float = physical(
        "12 in",
        "length",
        "assumption: 12 in between the outer balls, the I-beam ring around the inner gimbal",
    )
    support_height_m: float = physical(
        "3 in",
        "length",
        "assumption: 3 in from a housing's mounting face to its ball centre, about the "
        "radius of a housing carrying a 5 in Inductosyn disc (Sec. 4.1.2)",
    )
    expansion_per_K: float = physical(
        "21.4 ppm/K",
        "expansion",
        "assumption: 21.4 ppm/K, the handbook expansion of 356 aluminium (Sec. 2.3.1 "
        "names the alloy)",
    )
    gradient_fraction: float = physical(
        0.1,
        "ratio",
        "assumption: the two housings of an axis differ by a tenth of the band the unit "
        "moves in (identical dissipation on both ends, Sec. 4.1.2)",
    )
    band_divisor: float = physical(
        math.sqrt(12.0),
        "number",
        "assumption: the residual difference uniform over its span: sigma = span/sqrt(12)",
    )
    instability: float = physical(
        "2 ppm",
        "ratio",
        "assumption: 2 ppm 1 sigma dimensional change of an aged (stabilised) aluminium "
        "casting over the mission, about 1 ppm a year for two years",
    )

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "inner_bearing_span_m",
            "outer_bearing_span_m",
            "support_height_m",
            "band_divisor",
        )
        checks.fields(
            self, checks.non_negative, "expansion_per_K", "gradient_fraction", "instability"
        )

    @property
    def spans_m(self) -> tuple[float, float]:
        """The bearing spans (inner, outer)."""
        return self.inner_bearing_span_m, self.outer_bearing_span_m


def per_axis(inner_rad: float, outer_rad: float) -> float:
    """The one per-axis value of a row whose axes the two gimbals set: the quadratic mean."""
    return math.sqrt((inner_rad**2 + outer_rad**2) / 2.0)


def end_amplitude_m(bearing: GimbalBearing) -> float:
    """The amplitude of one ball centre's once-per-turn radial motion: the RSS of the ball's
    sphericity (a quarter of the diameter spread), half the cup's out-of-roundness and the
    eccentricity the adjustment leaves."""
    return math.hypot(
        bearing.sphericity * bearing.ball_diameter_m / 4.0,
        bearing.cup_roundness_m / 2.0,
        bearing.centering_residual_m,
    )


def runout(bearing: GimbalBearing, structure: GimbalStructure) -> Derivation:
    """Runout: the wobble of each gimbal axis as its ball centres move.

    A centre moving on a circle of amplitude A has, along any fixed direction, the rms
    A/sqrt(2); the two ends of an axis move independently, so the axis' tilt along that
    direction has the rms sqrt(2) (A/sqrt(2)) / L = A / L per gimbal."""
    amp = end_amplitude_m(bearing)
    inner, outer = (amp / span for span in structure.spans_m)
    sigma = per_axis(inner, outer)
    b = bearing
    return Derivation(
        sigma,
        "A = RSS(s D/4, R/2, e); sigma_g = A / L_g; sigma = sqrt((sigma_i^2 + sigma_o^2)/2)",
        f"A = RSS({b.sphericity * 1e6:.3g} ppm x {b.ball_diameter_m / 0.0254:.3g} in / 4, "
        f"{b.cup_roundness_m / UIN:.3g} uin / 2, {b.centering_residual_m / UIN:.3g} uin) = "
        f"{amp / UIN:.3g} uin; / {structure.inner_bearing_span_m / 0.0254:.3g} in = "
        f"{arcsec(inner)}, / {structure.outer_bearing_span_m / 0.0254:.3g} in = "
        f"{arcsec(outer)}; quadratic mean {arcsec(sigma)}",
    )


def perpendicularity(bearing: GimbalBearing) -> Derivation:
    """Perpendicularity: the non-orthogonality of the two axes left after the stationary
    retainers are turned to set it.  Turning an inclined retainer swings the axis on a cone of
    half-angle i, by at most i per radian turned (at the zero crossing, where a small error is
    set), so a setting step d leaves a uniform residual of span i d; the error is read as the
    difference of ``alignment_readings`` autocollimator readings, whose noise adds.  The
    angle enters the row whole (one gimbal's axis off the other's normal, per axis)."""
    setting = bearing.retainer_inclination_rad * bearing.retainer_setting_rad
    adjust = setting / bearing.setting_divisor
    measure = math.sqrt(bearing.alignment_readings) * bearing.autocollimator_sigma_rad
    sigma = math.hypot(adjust, measure)
    return Derivation(
        sigma,
        "sigma = RSS(i d / k, sqrt(n) sigma_ac)",
        f"RSS({bearing.retainer_inclination_rad / math.radians(1 / 60):.3g} arcmin x "
        f"{bearing.retainer_setting_rad / math.radians(1 / 60):.3g} arcmin = {arcsec(setting)}"
        f" / {bearing.setting_divisor:.3g}, sqrt({bearing.alignment_readings}) x "
        f"{arcsec(bearing.autocollimator_sigma_rad)}) = RSS({arcsec(adjust)}, "
        f"{arcsec(measure)}) = {arcsec(sigma)}",
    )


def stress_relaxation(structure: GimbalStructure) -> Derivation:
    """Stress relaxation: the two housings of an axis are separate castings whose heights
    ``H`` change by independent strains of 1 sigma ``instability`` over the mission; their
    difference, sqrt(2) eps H, tilts the axis over its span."""
    eps, height = structure.instability, structure.support_height_m
    inner, outer = (math.sqrt(2.0) * eps * height / span for span in structure.spans_m)
    sigma = per_axis(inner, outer)
    return Derivation(
        sigma,
        "sigma_g = sqrt(2) eps H / L_g; sigma = sqrt((sigma_i^2 + sigma_o^2)/2)",
        f"sqrt(2) x {eps * 1e6:.3g} ppm x {height / 0.0254:.3g} in / "
        f"({structure.inner_bearing_span_m / 0.0254:.3g}, "
        f"{structure.outer_bearing_span_m / 0.0254:.3g}) in = ({arcsec(inner)}, "
        f"{arcsec(outer)}); quadratic mean {arcsec(sigma)}",
    )


def thermal_shifts(structure: GimbalStructure, thermal: Thermal) -> Derivation:
    """Thermal shifts: the two housings of an axis differ in temperature by a residual
    ``gradient_fraction`` of the steady-state band, uniformly over that span; the difference
    of their expansion, alpha dT H, tilts the axis over its span."""
    delta_K = structure.gradient_fraction * thermal.steady_band_K / structure.band_divisor
    lift = structure.expansion_per_K * delta_K * structure.support_height_m
    inner, outer = (lift / span for span in structure.spans_m)
    sigma = per_axis(inner, outer)
    return Derivation(
        sigma,
        "dT = f band / k; sigma_g = alpha dT H / L_g; sigma = sqrt((sigma_i^2 + sigma_o^2)/2)",
        f"dT = {structure.gradient_fraction:.3g} x {thermal.steady_band_K:.3g} K / "
        f"{structure.band_divisor:.3g} = {delta_K:.3g} K; {structure.expansion_per_K * 1e6:.3g}"
        f" ppm/K x {delta_K:.3g} K x {structure.support_height_m / 0.0254:.3g} in / "
        f"({structure.inner_bearing_span_m / 0.0254:.3g}, "
        f"{structure.outer_bearing_span_m / 0.0254:.3g}) in = ({arcsec(inner)}, "
        f"{arcsec(outer)}); quadratic mean {arcsec(sigma)}",
    )
