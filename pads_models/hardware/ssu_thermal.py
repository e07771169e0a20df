"""The SSU's thermo-mechanical boresight stability (the "Thermo-mechanical stability" row of
Table 3-2): a side-to-side temperature difference across the optics' structure bends it.

The Cassegrain of Sec. 4.1.1 (aluminium optics, 32.63 in focal length, 4 in primary with a
2 in central obscuration, the 5.5 in optics barrel inside the sun shade) is held at its
mount in the primary's plane.  A difference dT across a structure of width w bends it into
an arc of curvature kappa = alpha dT / w (a free beam with a linear temperature field).
The secondary, at s in front of the primary, moves kappa s^2 / 2 sideways and tilts
kappa s: together its centre of curvature moves kappa s (s/2 + R_2), which moves the image
by (m - 1) times that (m the secondary's magnification).  The detector, at b behind the
primary, moves kappa b^2 / 2 the other way relative to the image.  The boresight shift is
the sum over the focal length.  A uniform temperature change leaves an all-aluminium
telescope's boresight alone (it only scales it), so only the difference counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pads_models import checks
from pads_models.hardware.derivation import Derivation, Thermal, arcsec, physical

INCH_M = 0.0254


@dataclass(frozen=True)
class SsuStructure:
    """The SSU's optics and the structure that holds them (Sec. 4.1.1, Sec. 2.3.1.2)."""

    focal_length_m: float = physical(
        "32.63 in", "length", "Sec. 4.1.1: effective focal length (83 cm in Sec. 2.3.1.2)"
    )
    primary_diameter_m: float = physical("4 in", "length", "Sec. 4.1.1: primary diameter")
    obscuration_diameter_m: float = physical(
        "2 in",
        "length",
        "Sec. 4.1.1: central obscuration, taken as the secondary's on-axis beam footprint",
    )
    secondary_spacing_m: float = physical(
        "5.5 in",
        "length",
        "assumption: primary to secondary, the optics barrel that is the inner 5.5 in of the "
        "11 in sun shade (Sec. 4.1.1), with the secondary at its front",
    )
    structure_width_m: float = physical(
        "4 in",
        "length",
        "assumption: the width across which the difference acts, the 4 in primary's barrel",
    )
    expansion_per_K: float = physical(
        "21.4 ppm/K",
        "expansion",
        "assumption: cast 356-T6 aluminium (datasheet, 20-100 degC), the aluminium optics of "
        "Sec. 4.1.1 and the 356 castings of Sec. 2.3",
    )
    lateral_fraction: float = physical(
        0.02,
        "ratio",
        "assumption: the side-to-side difference across the structure, 2 % of the "
        "steady-state band (0.1 K of 5 K): the thermally symmetric design of Sec. 4.1.1",
    )
    sigma_divisor: float = physical(
        math.sqrt(3.0),
        "number",
        "assumption: the difference uniform within +- its peak, 1 sigma = peak / sqrt(3)",
    )

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "focal_length_m",
            "primary_diameter_m",
            "obscuration_diameter_m",
            "secondary_spacing_m",
            "structure_width_m",
            "sigma_divisor",
        )
        checks.fields(self, checks.non_negative, "expansion_per_K", "lateral_fraction")
        if self.obscuration_diameter_m >= self.primary_diameter_m:
            raise ValueError(
                f"obscuration_diameter_m: expected less than the primary's "
                f"{self.primary_diameter_m:g} m, got {self.obscuration_diameter_m!r}"
            )
        if self.secondary_to_image_m <= self.secondary_spacing_m:
            raise ValueError(
                "focal_length_m: too short for a Cassegrain focus behind the primary with "
                f"this obscuration and spacing, got {self.focal_length_m!r}"
            )

    @property
    def primary_focal_m(self) -> float:
        """f_1 = s / (1 - d_obs / D): the secondary meets the converging beam where it is
        as wide as the obscuration (11 in)."""
        return self.secondary_spacing_m / (
            1.0 - self.obscuration_diameter_m / self.primary_diameter_m
        )

    @property
    def magnification(self) -> float:
        """The secondary's magnification m = f / f_1 (2.97)."""
        return self.focal_length_m / self.primary_focal_m

    @property
    def secondary_to_image_m(self) -> float:
        """The secondary to the focus, v = m (f_1 - s) (16.3 in)."""
        return self.magnification * (self.primary_focal_m - self.secondary_spacing_m)

    @property
    def back_focus_m(self) -> float:
        """The primary to the focus behind it, b = v - s (10.8 in)."""
        return self.secondary_to_image_m - self.secondary_spacing_m

    @property
    def secondary_radius_m(self) -> float:
        """The convex secondary's vertex radius, R_2 = 2 u v / (v - u), u = f_1 - s (16.6 in)."""
        u, v = self.primary_focal_m - self.secondary_spacing_m, self.secondary_to_image_m
        return 2.0 * u * v / (v - u)


def bend_image_shift_m(structure: SsuStructure, curvature_per_m: float) -> float:
    """The image's shift on the detector when the structure bends with ``curvature_per_m``
    (referenced at the primary): (m - 1) kappa s (s/2 + R_2) + kappa b^2 / 2."""
    s, b = structure.secondary_spacing_m, structure.back_focus_m
    secondary = (structure.magnification - 1.0) * s * (s / 2.0 + structure.secondary_radius_m)
    return curvature_per_m * (secondary + b * b / 2.0)


def thermo_mechanical(structure: SsuStructure, thermal: Thermal) -> Derivation:
    """The "Thermo-mechanical stability" row of Table 3-2: the boresight shift of the bent
    optics' structure over the focal length, the peak difference read as 1 sigma by
    ``sigma_divisor``."""
    difference_K = structure.lateral_fraction * thermal.steady_band_K
    curvature = structure.expansion_per_K * difference_K / structure.structure_width_m
    shift = bend_image_shift_m(structure, curvature)
    peak = shift / structure.focal_length_m
    sigma = peak / structure.sigma_divisor
    s, b, r2 = structure.secondary_spacing_m, structure.back_focus_m, structure.secondary_radius_m
    return Derivation(
        sigma,
        "kappa = alpha dT_lat / w; dy = (m - 1) kappa s (s/2 + R_2) + kappa b^2/2; "
        "sigma = dy / f / k",
        f"kappa = {structure.expansion_per_K * 1e6:.3g} ppm/K x {difference_K:.3g} K / "
        f"{structure.structure_width_m / INCH_M:.3g} in; ({structure.magnification:.3g} - 1)"
        f" kappa {s / INCH_M:.3g} in ({s / 2 / INCH_M:.3g} + {r2 / INCH_M:.3g}) in + kappa"
        f" ({b / INCH_M:.3g} in)^2/2 = {shift * 1e6:.3g} um / "
        f"{structure.focal_length_m / INCH_M:.4g} in = {arcsec(peak)} / "
        f"{structure.sigma_divisor:.3g} = {arcsec(sigma)}",
    )
