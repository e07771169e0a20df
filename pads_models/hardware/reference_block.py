"""The Reference Block Assembly's row of Table 3-1 from its structure (Sec. 2.3.4): the
thermal bending of the 1.75 in deep 356 aluminium block that carries the star tracker and
the gyro reference, after warm-up.

A free block (its edges suspended to displace freely in its plane) whose temperature varies
linearly through its depth ``t`` by ``dT`` bends without stress to a spherical cap of curvature
alpha dT / t, whatever its section (walls, gussets, face and shear plate).  The mounting pads
of the STA and the GRA, a span ``s`` apart, then turn by alpha dT s / t relative to each
other, about the in-plane axis normal to the line between them; the other two axes see none.
The row is that axis' value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pads_models import checks
from pads_models.hardware.derivation import Derivation, Thermal, arcsec, physical

INCH_M = 0.0254


@dataclass(frozen=True)
class ReferenceBlock:
    """The reference block of Sec. 2.3.4 and Figure 2-3."""

    thickness_m: float = physical(
        "1.75 in", "length", "Sec. 2.3.4: a thickness of 1.75 inch (the block's depth)"
    )
    wall_thickness_m: float = physical(
        "0.07 in", "length", "Sec. 2.3.4: walls and gussets nominally 0.07 inch"
    )
    mounting_surface_m: float = physical(
        "0.1 in", "length", "Sec. 2.3.4: the mounting surface 0.1 inch thick"
    )
    envelope_m: float = physical("20 in", "length", "Sec. 2.3.4, Figure 2-3: a 20 in envelope")
    pad_span_m: float = physical(
        "10 in",
        "length",
        "assumption: 10 in between the STA and the GRA mounting pads, half the envelope",
    )
    expansion_per_K: float = physical(
        "21.4 ppm/K",
        "expansion",
        "assumption: 21.4 ppm/K, the handbook expansion of 356 aluminium (Sec. 2.3.4 names "
        "the alloy)",
    )
    gradient_fraction: float = physical(
        0.01,
        "ratio",
        "assumption: after warm-up the passive, shielded block's face-to-back difference "
        "is a hundredth of the band its surroundings move in",
    )
    band_divisor: float = physical(
        math.sqrt(12.0),
        "number",
        "assumption: the residual difference uniform over its span: sigma = span/sqrt(12)",
    )

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "thickness_m",
            "wall_thickness_m",
            "mounting_surface_m",
            "envelope_m",
            "pad_span_m",
            "band_divisor",
        )
        checks.fields(self, checks.non_negative, "expansion_per_K", "gradient_fraction")
        if self.mounting_surface_m + self.wall_thickness_m >= self.thickness_m:
            raise ValueError(
                "mounting_surface_m: the mounting surface and the shear plate must be thinner "
                f"than the block ({self.thickness_m:g} m)"
            )
        if self.pad_span_m > self.envelope_m:
            raise ValueError(
                f"pad_span_m: the pads must lie within the envelope ({self.envelope_m:g} m), "
                f"got {self.pad_span_m:g} m"
            )


def stability(block: ReferenceBlock, thermal: Thermal) -> Derivation:
    """Reference block stability: the relative tilt of the STA and GRA pads under the
    face-to-back difference left after warm-up, ``gradient_fraction`` of the steady-state
    band, uniform over that span."""
    delta_K = block.gradient_fraction * thermal.steady_band_K / block.band_divisor
    curvature = block.expansion_per_K * delta_K / block.thickness_m
    sigma = curvature * block.pad_span_m
    return Derivation(
        sigma,
        "dT = f band / k; sigma = alpha dT s / t",
        f"dT = {block.gradient_fraction:.3g} x {thermal.steady_band_K:.3g} K / "
        f"{block.band_divisor:.3g} = {delta_K:.3g} K; {block.expansion_per_K * 1e6:.3g} ppm/K"
        f" x {delta_K:.3g} K x {block.pad_span_m / INCH_M:.3g} in / "
        f"{block.thickness_m / INCH_M:.3g} in = {arcsec(sigma)}",
    )
