"""Bending and the gimbal rate loop, end of report Section 3.3.2 (report-reading.md Sec. 10.8).

Two-inertia model (Figure 3-12, confidence L-M on the topology, H on the inner numbers): the
housing IH is compliantly mounted (K) to the gimbal ring and the motor torques between it
and the telescope (effective inertia 2 IT); the Inductosyn reads telescope minus housing::

    (thT - thH)/T = ((IH + 2 IT) s^2 + K) / (2 IT s^2 (IH s^2 + K))
    inner pole sqrt(K/IH) = 832 rad/s (report 835), zero sqrt(K/(IH + 2 IT)) = 412 (410)
    outer pole sqrt(2 K (IH + IT)/(IH IT)) = 1511 (report 1500; a numerical match only)

The collocated factor N(s) (zero below the pole, damping 0.003) multiplies the rate loop
``L(s) = wR N(s) F(s) / s`` (wR = KT/I, the rate-loop bandwidth; F the filters).  Without
filters the loop is phase-stabilised; the report's filters at 3000 rad/s leave it marginal,
at 6000 rad/s about 6 dB and 40 deg; the final design lowers wR to 60 rad/s and adds a sharp
36 dB/octave cut-off at 400 rad/s to gain-stabilise it (50 dB below 0 dB at 835 rad/s is
what the report asks; the filters and the lower bandwidth give it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models import checks
from pads_models.analyses.servo.lti import (
    Poly,
    TransferFunction,
    butterworth,
    crossings,
    feedback,
)


@dataclass(frozen=True)
class BendingModel:
    """Figure 3-12 lumped bending model (SI)."""

    housing_inertia_kg_m2: float
    telescope_inertia_kg_m2: float
    stiffness_N_m_per_rad: float
    damping_ratio: float = 0.003

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "housing_inertia_kg_m2",
            "telescope_inertia_kg_m2",
            "stiffness_N_m_per_rad",
        )
        checks.between("damping_ratio", self.damping_ratio, 1e-6, 0.999)

    @property
    def inner_pole_rad_per_s(self) -> float:
        return math.sqrt(self.stiffness_N_m_per_rad / self.housing_inertia_kg_m2)

    @property
    def zero_rad_per_s(self) -> float:
        return math.sqrt(
            self.stiffness_N_m_per_rad
            / (self.housing_inertia_kg_m2 + 2.0 * self.telescope_inertia_kg_m2)
        )

    @property
    def outer_pole_rad_per_s(self) -> float:
        ih, it = self.housing_inertia_kg_m2, self.telescope_inertia_kg_m2
        return math.sqrt(2.0 * self.stiffness_N_m_per_rad * (ih + it) / (ih * it))

    def pole_rad_per_s(self, gimbal: str) -> float:
        return self.inner_pole_rad_per_s if gimbal == "inner" else self.outer_pole_rad_per_s


@dataclass(frozen=True)
class FilterSection:
    """A rate-loop filter: ``butterworth`` (order), ``second_order`` (damping) or
    ``first_order``, at ``frequency``, repeated ``count`` times."""

    kind: str
    frequency_rad_per_s: float
    order: int = 1
    damping_ratio: float = 0.5
    count: int = 1

    def __post_init__(self):
        checks.choice("kind", self.kind, ("butterworth", "second_order", "first_order"))
        checks.positive("frequency_rad_per_s", self.frequency_rad_per_s)
        checks.whole("order", self.order, 1, 8)
        checks.positive("damping_ratio", self.damping_ratio)
        checks.whole("count", self.count, 1, 8)

    def transfer(self) -> TransferFunction:
        """The section, ``count`` times over."""
        w = self.frequency_rad_per_s
        if self.kind == "butterworth":
            one = butterworth(self.order, w)
        elif self.kind == "second_order":
            one = TransferFunction((1.0,), (1.0 / w**2, 2.0 * self.damping_ratio / w, 1.0))
        else:
            one = TransferFunction((1.0,), (1.0 / w, 1.0))
        return one**self.count


def filter_polynomials(filters) -> tuple[Poly, Poly]:
    """The product of several sections as one (num, den)."""
    out = TransferFunction((1.0,))
    for f in filters:
        out = out * f.transfer()
    return out.num, out.den


@dataclass(frozen=True)
class BendingCase:
    """One rate-loop configuration of the Section 3.3.2 discussion."""

    id: str
    gimbal: str  # "inner" | "outer"
    bandwidth_rad_per_s: float  # wR = KT/I
    filters: tuple[FilterSection, ...] = ()

    def __post_init__(self):
        checks.choice("gimbal", self.gimbal, ("inner", "outer"))
        checks.positive("bandwidth_rad_per_s", self.bandwidth_rad_per_s)


def bending_factor(model: BendingModel, gimbal: str) -> TransferFunction:
    """N(s) = (s^2/wz^2 + 2 z s/wz + 1)/(s^2/wp^2 + 2 z s/wp + 1), N(0) = 1."""
    wz, wp, z = model.zero_rad_per_s, model.pole_rad_per_s(gimbal), model.damping_ratio
    return TransferFunction((1.0 / wz**2, 2.0 * z / wz, 1.0), (1.0 / wp**2, 2.0 * z / wp, 1.0))


def rate_loop(model: BendingModel, case: BendingCase) -> TransferFunction:
    """Open gimbal rate loop wR N(s) F(s)/s."""
    loop = TransferFunction((case.bandwidth_rad_per_s,), (1.0, 0.0)) * bending_factor(
        model, case.gimbal
    )
    for f in case.filters:
        loop = loop * f.transfer()
    return loop


@dataclass(frozen=True)
class BendingResult:
    case: BendingCase
    pole_rad_per_s: float
    gain_at_pole_db: float  # loop gain at the bending pole
    gain_margin_db: float  # the phase crossover closest to neutral (signed)
    gain_margin_rad_per_s: float
    phase_margin_deg: float  # the gain crossover closest to -180 deg (signed)
    phase_margin_rad_per_s: float
    closed_loop_stable: bool
    verdict: str  # gain-stabilised | phase-stabilised | marginal |
    #                                        unstable


def analyse(model: BendingModel, case: BendingCase, marginal_db: float = 3.0) -> BendingResult:
    """Margins of one configuration.  With a lightly damped resonance the loop crosses 0 dB
    and -180 deg several times: of every crossing (lti.crossings) the one closest to
    neutral stability is reported.  Verdict:
    gain-stabilised when the loop gain at the bending pole is below 0 dB; marginal when the
    closest gain margin is within ``marginal_db`` of neutral (on either side); otherwise
    unstable or phase-stabilised by the closed-loop poles."""
    loop = rate_loop(model, case)
    wp = model.pole_rad_per_s(case.gimbal)
    c = crossings(loop)
    wpc, wgc, pm = c.phase_crossover_rad_per_s, c.gain_crossover_rad_per_s, c.phase_margin_deg
    gm_db = 20.0 * np.log10(c.gain_margin)
    gi = int(np.argmin(np.abs(gm_db))) if gm_db.size else None
    pi = int(np.argmin(np.abs(pm))) if pm.size else None
    stable = bool(np.all(feedback(loop).poles().real < 0))
    gain_at_pole = 20.0 * math.log10(abs(complex(loop(1j * wp))))
    gm_best = float(gm_db[gi]) if gi is not None else math.inf
    if gain_at_pole < 0.0 and stable:
        verdict = "gain-stabilised"
    elif abs(gm_best) < marginal_db:
        verdict = "marginal" if stable else "marginal (unstable)"
    else:
        verdict = "phase-stabilised" if stable else "unstable"
    return BendingResult(
        case,
        wp,
        gain_at_pole,
        gm_best,
        float(wpc[gi]) if gi is not None else math.nan,
        float(pm[pi]) if pi is not None else math.inf,
        float(wgc[pi]) if pi is not None else math.nan,
        stable,
        verdict,
    )


def gain_phase(loop, omega_rad_per_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gain (dB) and unwrapped phase (deg) over ``omega`` for a gain-phase plot."""
    response = np.asarray(loop(1j * omega_rad_per_s), dtype=complex)
    return 20.0 * np.log10(np.abs(response)), np.degrees(np.unwrap(np.angle(response)))
