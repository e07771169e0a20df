"""Gimbal servo synthesis, report Section 3.3.3 (design implementation summary).

The report fixes the loop by eight constraint equations (read in report-reading.md Sec. 10.9;
confidence in brackets) in the ten gains and limiter levels of Figure 3-14::

    (1) KIp/Kp = wn                                  PI zero at wn                      [H]
    (2) Ks Kp KpA1 / KT = wn                          angle-to-rate gain K/KT = wn      [H/M]
    (3) KT KpA2 = BWT I / (KA Km)                     rate-loop torque gain BWT I        [H]
    (4) KpA1 L2 / KT = RL1                            saturated P path: 1 deg/s          [L-M]
        or (L2 KpA1 - RL1 KT) KpA2 KA Km = Tc         L2 on the PI output (a parameter)
    (5) L1 KpA1 KpA2 = 1.1 Tc / (KA Km)               saturated integrator: 110 % friction [M-H]
    (6) KR = 1/BWT                                    lead cancels the rate-loop pole    [M/H]
    (7) Kp2 = 0.1 BWT KT                              Inductosyn loop at BWT/10          [M]
    (8) (L3 - RL2 KT) KpA2 KA Km = Tc                 slew command leaves Tc at 4 deg/s  [M-H]

KT is the tach scale in V/(rad/s) here.  The set has no unique solution (a two-parameter
family), so the design is an NLP solved by IPOPT through CasADi: the gains and limiter
levels (in logarithms, so they stay positive) are the variables, (1)-(8) equality
constraints, the circuit limits inequalities, and the objective is selectable:

* ``dynamic_range``: maximise log L2 + log KT at the study's wn and BWT (the smallest
  limiter level and the noisiest signal's scale as large as the circuit limits allow);
* ``friction_transient``: free wn and BWT (BWT up to the bending limit), keep the phase
  margin of the linear loop above a minimum, minimise e_max = sqrt(4 Tc wD / (BWT I wn^2));
* ``phase_margin``: free wn and BWT, keep e_max under a maximum, maximise the phase margin.

The phase margin enters as a crossover frequency wc with |L(j wc)| = 1 and
Re L(j wc) = -cos(PM), which avoids the wrapping of atan2.  An infeasible set of limits is
reduced by a deletion filter to an irreducible set of conflicting constraints.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from pads_models import checks
from pads_models.analyses.servo.bending import FilterSection, filter_polynomials
from pads_models.analyses.servo.friction import FrictionCase, simulate
from pads_models.analyses.servo.loop import (
    Gains,
    LoopModel,
    Simulation,
    classify,
    error_filter,
    first_peak_rad,
)
from pads_models.analyses.servo.lti import Poly, S, TransferFunction
from pads_models.units import ARCSEC_PER_RAD, FT_LB_IN_N_M

VARIABLES = ("Kp", "KIp", "KpA1", "KpA2", "KT", "KR", "L1", "L2", "L3", "Kp2")
VARIABLE_UNITS = {
    "Kp": "V/V",
    "KIp": "1/s",
    "KpA1": "V/V",
    "KpA2": "V/V",
    "KT": "V/(rad/s)",
    "KR": "s",
    "L1": "V",
    "L2": "V",
    "L3": "V",
    "Kp2": "V/rad",
}
RANGED_GAINS = ("Kp", "KpA1", "KpA2", "KT", "Kp2")  # held within the gain range
OBJECTIVES = {
    "dynamic_range": "maximise log L2 + log KT at the given wn and BWT",
    "friction_transient": "minimise the friction transient, wn and BWT free, PM >= minimum",
    "phase_margin": "maximise the phase margin, wn and BWT free, transient <= maximum",
}
EQUATIONS = {
    1: ("KIp/Kp = wn", "H"),
    2: ("Ks Kp KpA1/KT = wn", "H (meaning), M (placement of KT)"),
    3: ("KT KpA2 = BWT I/(KA Km)", "H"),
    4: (
        "KpA1 L2/KT = RL1 (read as a limit on the PI output: (L2 KpA1 - RL1 KT) KpA2 KA Km = Tc)",
        "L-M",
    ),
    5: ("L1 KpA1 KpA2 = 1.1 Tc/(KA Km)", "M-H"),
    6: ("KR = 1/BWT", "M (symbol), H (relation)"),
    7: ("Kp2 = 0.1 BWT KT", "M"),
    8: ("(L3 - RL2 KT) KpA2 KA Km = Tc", "M-H"),
}
TIE_BREAK = 1e-3  # weight of the dynamic range in the other objectives
BRANCH = "Im L(j wc) <= 0"  # structural: always enforced


@dataclass(frozen=True)
class Constants:
    """The listed constants of Section 3.3.3 (SI) for one gimbal."""

    inertia_kg_m2: float
    amplifier_gain: float = 4.0  # KA, V/V
    motor_constant_N_m_per_V: float = 0.0312 * FT_LB_IN_N_M
    rate_loop_bandwidth_rad_per_s: float = 60.0  # BWT
    track_rate_limit_rad_per_s: float = math.radians(1.0)  # RL1
    slew_rate_limit_rad_per_s: float = math.radians(4.0)  # RL2
    sensor_scale_V_per_rad: float = 1375.0  # Ks
    natural_frequency_rad_per_s: float = 20.0  # wn
    coulomb_N_m: float = 0.2 * FT_LB_IN_N_M  # Tc
    limit_cycle_rate_rad_per_s: float = math.radians(0.04)  # wD (tach floor, transient)
    rate_limit_reading: str = "proportional_path"  # equation (4): L2 limits the
    #                                      proportional path, or "pi_output" (the PI sum)

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "inertia_kg_m2",
            "amplifier_gain",
            "motor_constant_N_m_per_V",
            "rate_loop_bandwidth_rad_per_s",
            "track_rate_limit_rad_per_s",
            "slew_rate_limit_rad_per_s",
            "sensor_scale_V_per_rad",
            "natural_frequency_rad_per_s",
            "coulomb_N_m",
            "limit_cycle_rate_rad_per_s",
        )
        checks.choice(
            "rate_limit_reading", self.rate_limit_reading, ("proportional_path", "pi_output")
        )


@dataclass(frozen=True)
class Limits:
    """Circuit limits (assumed 1970s op-amp practice, report-reading.md 10.10; not report data)."""

    limiter_min_V: float = 1.0
    limiter_max_V: float = 10.0
    tach_max_V: float = 10.0  # KT RL2: tach in range at the slew limit
    tach_min_V: float = 0.01  # KT wD: above offsets at the limit-cycle rate
    amplifier_input_max_V: float = 10.0  # KpA2 L3 (slew), KpA2 KpA1 (L1 + L2) (track)
    gain_min: float = 0.01
    gain_max: float = 1000.0
    bandwidth_max_rad_per_s: float = 60.0  # BWT: bending gain-stabilisation (Sec. 3.3.2)
    natural_frequency_min_rad_per_s: float = 1.0
    natural_frequency_max_rad_per_s: float = 80.0
    phase_margin_min_deg: float = 40.0  # friction_transient objective
    transient_max_rad: float = 160.0 / ARCSEC_PER_RAD  # phase_margin objective

    def __post_init__(self):
        checks.fields(self, checks.positive, *(f.name for f in dataclasses.fields(self)))
        checks.between("phase_margin_min_deg", self.phase_margin_min_deg, 0.0, 90.0)


@dataclass(frozen=True)
class Inequality:
    name: str  # "L3 <= limiter_max"
    limit: str  # the Limits field it comes from
    text: str  # what it means


@dataclass(frozen=True)
class Design:
    """A solved design for one gimbal."""

    constants: Constants
    objective: str
    status: str
    values: dict[str, float]  # VARIABLES in their VARIABLE_UNITS (SI)
    natural_frequency_rad_per_s: float
    rate_loop_bandwidth_rad_per_s: float
    residuals: dict[int, float]  # relative residual of each equation
    active: tuple[str, ...]  # inequalities at their bound
    iterations: int

    @property
    def rate_gain_N_m_s(self) -> float:
        """KT of Sec. 3.3.1 in torque units: KT KpA2 KA Km (= BWT I)."""
        return self.values["KT"] * self.torque_per_volt_N_m

    @property
    def torque_per_volt_N_m(self) -> float:
        """Torque per summing-junction volt, KpA2 KA Km."""
        c = self.constants
        return self.values["KpA2"] * c.amplifier_gain * c.motor_constant_N_m_per_V

    @property
    def position_gain_N_m_per_rad(self) -> float:
        """K = Ks Kp KpA1 KpA2 KA Km."""
        v = self.values
        return (
            self.constants.sensor_scale_V_per_rad * v["Kp"] * v["KpA1"] * self.torque_per_volt_N_m
        )

    @property
    def transient_rad(self) -> float:
        """e_max = sqrt(4 Tc wD / (K KI)) with K KI = BWT I wn^2."""
        c = self.constants
        kki = (
            self.rate_loop_bandwidth_rad_per_s
            * c.inertia_kg_m2
            * self.natural_frequency_rad_per_s**2
        )
        return math.sqrt(4.0 * c.coulomb_N_m * c.limit_cycle_rate_rad_per_s / kki)


class NotConverged(Exception):
    """IPOPT stopped without a solution that is not a proven infeasibility (its status)."""


class InfeasibleDesign(Exception):
    """No design satisfies the equations and every limit; ``conflicts`` is an irreducible
    set of limits that cannot hold together."""

    def __init__(self, constants: Constants, conflicts: list[Inequality]):
        self.constants, self.conflicts = constants, conflicts
        super().__init__("; ".join(f"{c.name} ({c.text})" for c in conflicts))


def equation_residuals(v: dict, c: Constants, wn, bwt) -> dict[int, object]:
    """Relative residual of each equation (floats or CasADi expressions)."""
    ka_km = c.amplifier_gain * c.motor_constant_N_m_per_V
    return {
        1: v["KIp"] / (v["Kp"] * wn) - 1.0,
        2: c.sensor_scale_V_per_rad * v["Kp"] * v["KpA1"] / (v["KT"] * wn) - 1.0,
        3: v["KT"] * v["KpA2"] * ka_km / (bwt * c.inertia_kg_m2) - 1.0,
        4: v["KpA1"] * v["L2"] / (v["KT"] * c.track_rate_limit_rad_per_s) - 1.0
        if c.rate_limit_reading == "proportional_path"
        else (v["L2"] * v["KpA1"] - c.track_rate_limit_rad_per_s * v["KT"])
        * v["KpA2"]
        * ka_km
        / c.coulomb_N_m
        - 1.0,
        5: v["L1"] * v["KpA1"] * v["KpA2"] * ka_km / (1.1 * c.coulomb_N_m) - 1.0,
        6: v["KR"] * bwt - 1.0,
        7: v["Kp2"] / (0.1 * bwt * v["KT"]) - 1.0,
        8: (v["L3"] - c.slew_rate_limit_rad_per_s * v["KT"]) * v["KpA2"] * ka_km / c.coulomb_N_m
        - 1.0,
    }


# --------------------------------------------------------------------------- the linear loop


def _cmul(a, b):
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def _cdiv(a, b):
    d = b[0] * b[0] + b[1] * b[1]
    return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)


def _poly_at_jw(coeffs, w):
    """sum c_k (jw)^(n-k) as (re, im)."""
    re, im = 0.0, 0.0
    n = len(coeffs) - 1
    for k, c in enumerate(coeffs):
        p = n - k
        mag = c * w**p
        re, im = (
            (re + mag, im)
            if p % 4 == 0
            else (re, im + mag)
            if p % 4 == 1
            else (re - mag, im)
            if p % 4 == 2
            else (re, im - mag)
        )
    return re, im


def loop_at(w, wn, bwt, model: LoopModel, filters: tuple[FilterSection, ...]):
    """L(jw) = wn^2 BWT (jw/wn + 1) lead(jw) Gs(jw)^n / ((jw)^2 (jw + BWT Fr(jw))), the
    position loop of the synthesised design (KR = 1/BWT, KI = wn, K/KT = wn), as (re, im);
    w, wn and bwt may be CasADi expressions."""
    return _loop_at(w, wn, bwt, model, filter_polynomials(filters))


def _loop_at(w, wn, bwt, model: LoopModel, polynomials: tuple[Poly, Poly]):
    """loop_at with the filters' product (num, den) given."""
    kr = 1.0 / bwt
    num = _cmul((wn * wn * bwt, 0.0), (1.0, w / wn))
    num = _cmul(num, (1.0, kr * w))
    den = (-w * w, 0.0)
    if not math.isinf(model.lead_ratio):
        den = _cmul(den, (1.0, kr * w / model.lead_ratio))
    for _ in range(model.sensor_lags):
        den = _cmul(den, (1.0, w / model.sensor_bandwidth_rad_per_s))
    fn, fd = polynomials
    fr = _cdiv(_poly_at_jw(fn, w), _poly_at_jw(fd, w))
    den = _cmul(den, (bwt * fr[0], w + bwt * fr[1]))
    return _cdiv(num, den)


def loop_transfer(
    wn: float, bwt: float, model: LoopModel, filters: tuple[FilterSection, ...]
) -> TransferFunction:
    """The same loop as a transfer function (nothing cancelled)."""
    kr = 1.0 / bwt
    fn, fd = filter_polynomials(filters)
    lead = (
        TransferFunction((kr, 1.0))
        if math.isinf(model.lead_ratio)
        else TransferFunction((kr, 1.0), (kr / model.lead_ratio, 1.0))
    )
    lag = TransferFunction((1.0,), (1.0 / model.sensor_bandwidth_rad_per_s, 1.0))
    rate = (S * TransferFunction(fd) + bwt * TransferFunction(fn)) / TransferFunction(fd)
    return (
        wn
        * wn
        * bwt
        * TransferFunction((1.0 / wn, 1.0))
        * lead
        * lag**model.sensor_lags
        / (S * S * rate)
    )


def _crossover(wn, bwt, model, filters) -> float:
    """Gain crossover of the loop by bisection on a log scale (a starting point)."""
    lo, hi = 1e-3 * wn, 1e3 * wn
    polynomials = filter_polynomials(filters)  # once: 0.3 ms a time, 30 times the loop's
    for _ in range(100):
        mid = math.sqrt(lo * hi)
        re, im = _loop_at(mid, wn, bwt, model, polynomials)
        lo, hi = (mid, hi) if re * re + im * im > 1.0 else (lo, mid)
    return math.sqrt(lo * hi)


# --------------------------------------------------------------------------- the NLP


def _inequalities(objective: str) -> list[Inequality]:
    out = []
    for name in ("L1", "L2", "L3"):
        out += [
            Inequality(f"{name} >= limiter_min", "limiter_min_V", f"limiter level {name}"),
            Inequality(f"{name} <= limiter_max", "limiter_max_V", f"limiter level {name}"),
        ]
    out += [
        Inequality("KT*RL2 <= tach_max", "tach_max_V", "tach voltage at the slew limit"),
        Inequality("KT*wD >= tach_min", "tach_min_V", "tach voltage at the limit-cycle rate"),
        Inequality(
            "KpA2*L3 <= amplifier_input_max",
            "amplifier_input_max_V",
            "power-amplifier input in slew",
        ),
        Inequality(
            "KpA2*KpA1*(L1+L2) <= amplifier_input_max",
            "amplifier_input_max_V",
            "power-amplifier input in track",
        ),
    ]
    for name in RANGED_GAINS:
        out += [
            Inequality(f"{name} >= gain_min", "gain_min", f"gain {name}"),
            Inequality(f"{name} <= gain_max", "gain_max", f"gain {name}"),
        ]
    if objective != "dynamic_range":
        out += [
            Inequality(
                "BWT <= bandwidth_max", "bandwidth_max_rad_per_s", "rate-loop bandwidth (bending)"
            ),
            Inequality(
                "wn >= natural_frequency_min",
                "natural_frequency_min_rad_per_s",
                "position-loop natural frequency",
            ),
            Inequality(
                "wn <= natural_frequency_max",
                "natural_frequency_max_rad_per_s",
                "position-loop natural frequency",
            ),
        ]
    if objective == "friction_transient":
        out.append(
            Inequality(
                "PM >= phase_margin_min",
                "phase_margin_min_deg",
                "phase margin of the position loop",
            )
        )
    if objective == "phase_margin":
        out.append(Inequality("e_max <= transient_max", "transient_max_rad", "friction transient"))
    return out


class _Problem:
    """The NLP in log variables, built once; inequalities can be relaxed one by one."""

    def __init__(
        self,
        c: Constants,
        lim: Limits,
        objective: str,
        model: LoopModel,
        filters: tuple[FilterSection, ...],
    ):
        import casadi as ca

        self.c, self.lim, self.objective = c, lim, objective
        free = objective != "dynamic_range"
        names = list(VARIABLES) + (["wn", "BWT", "wc"] if free else [])
        y = ca.SX.sym("y", len(names))
        v = {n: ca.exp(y[i]) for i, n in enumerate(names)}
        wn = v["wn"] if free else c.natural_frequency_rad_per_s
        bwt = v["BWT"] if free else c.rate_loop_bandwidth_rad_per_s
        log = ca.log
        res = equation_residuals(v, c, wn, bwt)
        eqs = [res[k] for k in sorted(res)]
        if free:
            re, im = loop_at(v["wc"], wn, bwt, model, filters)
            eqs.append(log(re * re + im * im))  # wc is the gain crossover
        self.n_eq = len(eqs)
        h = {  # each h <= 0
            "L1 >= limiter_min": log(lim.limiter_min_V) - y[6],
            "L1 <= limiter_max": y[6] - log(lim.limiter_max_V),
            "L2 >= limiter_min": log(lim.limiter_min_V) - y[7],
            "L2 <= limiter_max": y[7] - log(lim.limiter_max_V),
            "L3 >= limiter_min": log(lim.limiter_min_V) - y[8],
            "L3 <= limiter_max": y[8] - log(lim.limiter_max_V),
            "KT*RL2 <= tach_max": y[4] + log(c.slew_rate_limit_rad_per_s / lim.tach_max_V),
            "KT*wD >= tach_min": log(lim.tach_min_V / c.limit_cycle_rate_rad_per_s) - y[4],
            "KpA2*L3 <= amplifier_input_max": y[3] + y[8] - log(lim.amplifier_input_max_V),
            "KpA2*KpA1*(L1+L2) <= amplifier_input_max": y[3]
            + y[2]
            + log(v["L1"] + v["L2"])
            - log(lim.amplifier_input_max_V),
        }
        for name in RANGED_GAINS:
            i = VARIABLES.index(name)
            h[f"{name} >= gain_min"] = log(lim.gain_min) - y[i]
            h[f"{name} <= gain_max"] = y[i] - log(lim.gain_max)
        transient = 0.5 * log(
            4.0 * c.coulomb_N_m * c.limit_cycle_rate_rad_per_s / (bwt * c.inertia_kg_m2 * wn * wn)
        )
        if free:
            h["BWT <= bandwidth_max"] = y[11] - log(lim.bandwidth_max_rad_per_s)
            h["wn >= natural_frequency_min"] = log(lim.natural_frequency_min_rad_per_s) - y[10]
            h["wn <= natural_frequency_max"] = y[10] - log(lim.natural_frequency_max_rad_per_s)
        if objective == "friction_transient":
            h["PM >= phase_margin_min"] = -math.cos(math.radians(lim.phase_margin_min_deg)) - re
        if objective == "phase_margin":
            h["e_max <= transient_max"] = transient - log(lim.transient_max_rad)
        if free:
            h[BRANCH] = im  # the crossover with phase in (-180, 0)
        self.inequalities = _inequalities(objective)
        self.h_names = list(h)
        hv = ca.vertcat(*h.values())
        g = ca.vertcat(*eqs, hv)
        dyn = -(y[7] + y[4])
        cost = {
            "dynamic_range": dyn,
            "friction_transient": transient + TIE_BREAK * dyn,
            "phase_margin": (-re if free else 0.0) + TIE_BREAK * dyn,
        }[objective]
        opts = {
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.tol": 1e-12,
            "ipopt.constr_viol_tol": 1e-12,
            "ipopt.max_iter": 500,
        }
        self.names, self.y, self.g, self.hv = names, y, g, hv
        self.solver = ca.nlpsol("servo", "ipopt", {"x": y, "f": cost, "g": g}, opts)
        s = ca.SX.sym("s", hv.shape[0])
        w = ca.SX.sym("w", hv.shape[0])
        self.phase1 = ca.nlpsol(
            "servo_phase1",
            "ipopt",
            {"x": ca.vertcat(y, s), "p": w, "f": ca.dot(w, s), "g": ca.vertcat(*eqs, hv - s)},
            opts,
        )
        self.model, self.filters = model, filters

    def start(self) -> np.ndarray:
        """A point on the equations: KT = 1/RL2 (a 1 V tach at the slew limit), KpA1 = 1."""
        c = self.c
        wn, bwt = c.natural_frequency_rad_per_s, c.rate_loop_bandwidth_rad_per_s
        if self.objective != "dynamic_range":
            bwt = min(bwt, self.lim.bandwidth_max_rad_per_s)
        kt, kpa1 = 1.0 / c.slew_rate_limit_rad_per_s, 1.0
        ka_km = c.amplifier_gain * c.motor_constant_N_m_per_V
        kpa2 = bwt * c.inertia_kg_m2 / (kt * ka_km)
        kp = wn * kt / (c.sensor_scale_V_per_rad * kpa1)
        x = {
            "Kp": kp,
            "KIp": wn * kp,
            "KpA1": kpa1,
            "KpA2": kpa2,
            "KT": kt,
            "KR": 1.0 / bwt,
            "L1": 1.1 * c.coulomb_N_m / (kpa1 * kpa2 * ka_km),
            "L2": kt
            * (
                c.track_rate_limit_rad_per_s
                + (
                    0.0
                    if c.rate_limit_reading == "proportional_path"
                    else c.coulomb_N_m / (bwt * c.inertia_kg_m2)
                )
            )
            / kpa1,
            "L3": kt * (c.slew_rate_limit_rad_per_s + c.coulomb_N_m / (bwt * c.inertia_kg_m2)),
            "Kp2": 0.1 * bwt * kt,
            "wn": wn,
            "BWT": bwt,
        }
        if "wc" in self.names:  # wn and BWT free
            x["wc"] = _crossover(wn, bwt, self.model, self.filters)
        return np.log([x[n] for n in self.names])

    def solve(self):
        n_h = len(self.h_names)
        sol = self.solver(
            x0=self.start(),
            lbg=np.r_[np.zeros(self.n_eq), -np.inf * np.ones(n_h)],
            ubg=np.zeros(self.n_eq + n_h),
        )
        return sol, self.solver.stats()

    def feasible(self, enforced: list[str]) -> bool:
        """Phase 1: can the equations hold with every ``enforced`` inequality?"""
        n_h = len(self.h_names)
        weights = np.array([1.0 if n in enforced or n == BRANCH else 0.0 for n in self.h_names])
        x0 = np.r_[self.start(), np.ones(n_h)]
        sol = self.phase1(
            x0=x0,
            p=weights,
            lbx=np.r_[-np.inf * np.ones(len(self.names)), np.zeros(n_h)],
            lbg=np.r_[np.zeros(self.n_eq), -np.inf * np.ones(n_h)],
            ubg=np.zeros(self.n_eq + n_h),
        )
        return float(sol["f"]) < 1e-7

    def conflicts(self) -> list[Inequality]:
        """Deletion filter: drop each limit whose removal leaves the rest infeasible."""
        enforced = [q.name for q in self.inequalities]
        if self.feasible(enforced):
            return []
        for name in list(enforced):
            trial = [n for n in enforced if n != name]
            if not self.feasible(trial):
                enforced = trial
        return [q for q in self.inequalities if q.name in enforced]


def synthesize(
    constants: Constants,
    limits: Limits = Limits(),
    objective: str = "dynamic_range",
    model: LoopModel | None = None,
    filters: tuple[FilterSection, ...] = (),
) -> Design:
    """Solve the Section 3.3.3 design NLP for one gimbal; raises InfeasibleDesign naming
    the limits in conflict when no design satisfies them all, NotConverged when IPOPT stops
    without either."""
    if objective not in OBJECTIVES:
        raise ValueError(f"unknown objective {objective!r} (objectives: {', '.join(OBJECTIVES)})")
    problem = _Problem(constants, limits, objective, model or LoopModel(), filters)
    sol, stats = problem.solve()
    if not stats["success"]:
        conflicts = problem.conflicts()
        if conflicts:
            raise InfeasibleDesign(constants, conflicts)
        raise NotConverged(stats["return_status"])
    x = np.exp(np.asarray(sol["x"]).ravel())
    values = dict(zip(problem.names, (float(a) for a in x), strict=True))
    free = objective != "dynamic_range"
    wn = values.pop("wn") if free else constants.natural_frequency_rad_per_s
    bwt = values.pop("BWT") if free else constants.rate_loop_bandwidth_rad_per_s
    values.pop("wc", None)
    residuals = {k: float(r) for k, r in equation_residuals(values, constants, wn, bwt).items()}
    hv = np.asarray(sol["g"]).ravel()[problem.n_eq :]
    h = dict(zip(problem.h_names, (float(a) for a in hv), strict=True))
    active = tuple(n for n, a in h.items() if a > -1e-7 and n != BRANCH)
    return Design(
        constants,
        objective,
        stats["return_status"],
        values,
        wn,
        bwt,
        residuals,
        active,
        int(stats["iter_count"]),
    )


# --------------------------------------------------------------------------- verification


@dataclass(frozen=True)
class Scenarios:
    """The nonlinear checks of a design."""

    slew_angle_rad: float = math.radians(5.0)  # Inductosyn-mode step (slew at RL2)
    track_step_rad: float = math.radians(0.5)  # star-error step (track-mode rate limit)

    def __post_init__(self):
        checks.fields(self, checks.positive, "slew_angle_rad", "track_step_rad")


@dataclass(frozen=True)
class Verification:
    """A design in the nonlinear friction simulation."""

    reversal_peak_rad: float  # friction reversal at wD
    reversal_predicted_rad: float  # e_max formula
    reversal_steady: str  # none | limit_cycle | unstable
    slew_peak_rate_rad_per_s: float  # Inductosyn-mode slew
    slew_final_error_rad: float
    slew_dead_band_rad: float  # Tc/(Kp2 KpA2 KA Km): proportional mode stalls
    track_peak_rate_rad_per_s: float  # star-error step in track mode
    track_predicted_rate_rad_per_s: float  # (saturated PI torque - Tc)/KT
    track_final_error_rad: float


def verify(
    design: Design,
    model: LoopModel,
    filters: tuple[FilterSection, ...],
    limits: Limits,
    scenarios: Scenarios,
    sim: Simulation,
) -> Verification:
    """Friction reversal at wD, an Inductosyn-mode slew and a track-mode error step, with
    the design's limiters in torque units (torque per summing-junction volt KpA2 KA Km) and
    the power amplifier saturating at its input limit."""
    c, v = design.constants, design.values
    g = design.torque_per_volt_N_m
    kt = design.rate_gain_N_m_s
    wn, wd = design.natural_frequency_rad_per_s, c.limit_cycle_rate_rad_per_s
    pi_output = c.rate_limit_reading == "pi_output"
    gains = Gains(design.position_gain_N_m_per_rad, v["KIp"] / v["Kp"], v["KR"], kt)
    rate = filter_polynomials(filters)
    common = dict(
        inertia_kg_m2=c.inertia_kg_m2,
        coulomb_N_m=c.coulomb_N_m,
        breakaway_N_m=c.coulomb_N_m * model.breakaway_ratio,
        rate_gain_N_m_s=kt,
        rate_filter=rate,
        torque_limit_N_m=limits.amplifier_input_max_V
        * c.amplifier_gain
        * c.motor_constant_N_m_per_V,
    )
    track = dict(
        common,
        position_gain_N_m_per_rad=gains.position_gain_N_m_per_rad,
        integral_gain_per_s=gains.integral_gain_per_s,
        error_filter=error_filter(gains, model),
        integrator_limit_N_m=g * v["KpA1"] * v["L1"],
    )
    if pi_output:
        track["pi_limit_N_m"] = g * v["KpA1"] * v["L2"]
    else:
        track["proportional_limit_N_m"] = g * v["KpA1"] * v["L2"]
    saturated = g * v["KpA1"] * (v["L2"] if pi_output else v["L1"] + v["L2"])
    settle = sim.min_duration_s
    cases = [
        FrictionCase(
            **track,
            base_rate_before_rad_per_s=-wd,
            base_rate_rad_per_s=wd,
            duration_s=settle + 10.0 / wn,
        ),
        FrictionCase(
            **common,
            position_gain_N_m_per_rad=g * v["Kp2"],
            integral_gain_per_s=0.0,
            proportional_limit_N_m=g * v["L3"],
            relative_command_rad=scenarios.slew_angle_rad,
            duration_s=scenarios.slew_angle_rad / c.slew_rate_limit_rad_per_s + settle,
        ),
        FrictionCase(
            **track,
            base_rate_before_rad_per_s=wd,
            base_rate_rad_per_s=wd,
            initial_error_rad=scenarios.track_step_rad,
            duration_s=scenarios.track_step_rad / c.track_rate_limit_rad_per_s + settle,
        ),
    ]
    run = simulate(cases, sim.time_step_s, sim.sample_s, sim.divergence_rad, sim.max_duration_s)
    rates = np.abs(np.nan_to_num(run.relative_rate_rad_per_s))
    final = [float(e[np.isfinite(e)][-1]) for e in run.error_rad]
    return Verification(
        first_peak_rad(run.error_rad[0]),
        design.transient_rad,
        classify(run, 0, sim).kind,
        float(rates[1].max()),
        abs(final[1]),
        c.coulomb_N_m / (g * v["Kp2"]),
        float(rates[2].max()),
        (saturated - c.coulomb_N_m) / kt,
        abs(final[2]),
    )
