"""Star-tracker gimbal servo, report Section 3.3.1 (nominal design), Tables 3-8 and 3-9.

The gimbal (inertia I) null-tracks an inertially fixed star from a spacecraft whose
limit-cycle rate +-wD reverses abruptly; Coulomb friction Tc then locks the gimbal to the
spacecraft until the proportional-plus-integral controller has swung its torque from +Tc to
-Tc (report-reading.md Sec. 10.1 to 10.6):

    T_m = -K (1 + KI/s) (KR s + 1) y - KT w_g,     y = Gs(s) e,  w_g = Fr(s) phi'

Two designs, as gain rules:

* without gimbal rate feedback (KT = 0): KI = wn/10, K = I wn^2, KR = 2 zeta/wn, so that
  K KI = I wn^3/10 is fixed by wn;
* with rate feedback (the selected design): KR = I/KT cancels the rate-loop pole, then
  KI = wn/(2 zeta), K = 2 zeta wn KT (zeta = 0.5: KI = wn, K = wn KT, K KI = KT wn^2).

The friction-reversal error is ``e_max = sqrt(4 Tc wD / (K KI))`` (the report's formula).
The limit-cycle column needs elements the report's figures held: the loop model's defaults
(two 157 rad/s lags, a lead network of finite ratio 1.5, a 3000 rad/s rate filter, Coulomb
friction with stick-slip) reproduce its pattern; the amplitude depends on the lead ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models import checks
from pads_models.analyses.servo.friction import FrictionCase, FrictionRun, simulate
from pads_models.analyses.servo.lti import Poly, S, TransferFunction, feedback, stability_margins
from pads_models.units import RAD_PER_ARCSEC

SENSOR_BANDWIDTH_RAD_PER_S = 2.0 * math.pi * 25.0  # 25 Hz SSU tracking bandwidth: 157


@dataclass(frozen=True)
class LoopModel:
    """What the report leaves open about the loop (report-reading.md Sec. 10.6; confidence L-M)."""

    sensor_bandwidth_rad_per_s: float = SENSOR_BANDWIDTH_RAD_PER_S
    sensor_lags: int = 2  # the 157 rad/s pole plus an equal noise filter
    lead_ratio: float = 1.5  # (KR s + 1)/(KR s/ratio + 1); sets the LC size
    rate_filter_rad_per_s: float = 3000.0  # first-order derived-rate filter
    breakaway_ratio: float = 1.0  # Ts/Tc (1: pure Coulomb friction)

    def __post_init__(self):
        checks.fields(self, checks.positive, "sensor_bandwidth_rad_per_s", "rate_filter_rad_per_s")
        checks.whole("sensor_lags", self.sensor_lags, 0, 4)
        if not (self.lead_ratio > 1):
            raise ValueError(
                f"lead_ratio: expected a ratio above 1 (inf: ideal), got {self.lead_ratio!r}"
            )
        checks.between("breakaway_ratio", self.breakaway_ratio, 1.0, 10.0)


@dataclass(frozen=True)
class Simulation:
    """Time-domain settings of the friction simulations."""

    time_step_s: float = 2e-5
    sample_s: float = 1e-3
    min_duration_s: float = 8.0  # every run: at least this long after reversal
    window_s: float = 3.0  # limit cycles are judged over the last window
    limit_cycle_threshold_rad: float = 0.5 * RAD_PER_ARCSEC
    divergence_rad: float = 5000.0 * RAD_PER_ARCSEC
    max_duration_s: float = 120.0  # refuse runs longer than this (slow loops)

    def __post_init__(self):
        checks.fields(
            self,
            checks.positive,
            "time_step_s",
            "sample_s",
            "min_duration_s",
            "window_s",
            "limit_cycle_threshold_rad",
            "divergence_rad",
            "max_duration_s",
        )
        if self.window_s >= self.min_duration_s or self.min_duration_s > self.max_duration_s:
            raise ValueError("expected window_s < min_duration_s <= max_duration_s")
        if self.limit_cycle_threshold_rad >= self.divergence_rad:
            raise ValueError("limit_cycle_threshold_rad: expected it below divergence_rad")


@dataclass(frozen=True)
class Gains:
    """Controller gains in torque units (SI)."""

    position_gain_N_m_per_rad: float  # K
    integral_gain_per_s: float  # KI
    lead_time_constant_s: float  # KR
    rate_gain_N_m_s: float = 0.0  # KT (torque per rad/s; 0: no rate feedback)

    @property
    def torque_gain_N_m_per_rad_per_s(self) -> float:
        """K KI, which sets the friction transient."""
        return self.position_gain_N_m_per_rad * self.integral_gain_per_s


def gains_without_rate_feedback(
    inertia_kg_m2: float, natural_frequency_rad_per_s: float, damping_ratio: float = 0.5
) -> Gains:
    """Sec. 3.3.1 design without gimbal rate feedback: KI = wn/10 (KI well below the loop
    bandwidth), K = I wn^2, KR = 2 zeta/wn (the derived error rate supplies the damping)."""
    wn = natural_frequency_rad_per_s
    return Gains(inertia_kg_m2 * wn**2, wn / 10.0, 2.0 * damping_ratio / wn)


def gains_with_rate_feedback(
    inertia_kg_m2: float,
    rate_gain_N_m_s: float,
    natural_frequency_rad_per_s: float,
    damping_ratio: float = 0.5,
    lead_time_constant_s: float | None = None,
) -> Gains:
    """Sec. 3.3.1 design with gimbal rate feedback: KR = I/KT (the lead zero cancels the
    rate-loop pole at KT/I), wn^2 = K KI/KT and 2 zeta/wn = 1/KI, so KI = wn/(2 zeta) and
    K = 2 zeta wn KT.  ``lead_time_constant_s`` overrides KR (the tables print 1/61 and
    1/312 s)."""
    wn, kt = natural_frequency_rad_per_s, rate_gain_N_m_s
    kr = inertia_kg_m2 / kt if lead_time_constant_s is None else lead_time_constant_s
    return Gains(2.0 * damping_ratio * wn * kt, wn / (2.0 * damping_ratio), kr, kt)


def friction_transient_rad(gains: Gains, coulomb_N_m: float, base_rate_rad_per_s: float) -> float:
    """The report's e_max = sqrt(4 Tc wD / (K KI)): the gimbal locked to the spacecraft,
    the error ramps at wD until the integral torque has swung by 2 Tc."""
    return math.sqrt(4.0 * coulomb_N_m * base_rate_rad_per_s / gains.torque_gain_N_m_per_rad_per_s)


def refined_transient_rad(gains: Gains, coulomb_N_m: float, base_rate_rad_per_s: float) -> float:
    """Quasi-static estimate with the proportional path and the relative-rate feedback
    (report-reading.md Sec. 10.4): (K KI/(2 wD)) e^2 + K e - 2 (Tc + KT wD) = 0."""
    k, wd = gains.position_gain_N_m_per_rad, base_rate_rad_per_s
    a = gains.torque_gain_N_m_per_rad_per_s / (2.0 * wd)
    c = 2.0 * (coulomb_N_m + gains.rate_gain_N_m_s * wd)
    return (-k + math.sqrt(k * k + 4.0 * a * c)) / (2.0 * a)


def _product(*polys: Poly) -> Poly:
    out = np.array([1.0])
    for p in polys:
        out = np.polymul(out, p)
    return tuple(float(c) for c in out)


def error_filter(gains: Gains, model: LoopModel) -> tuple[Poly, Poly]:
    """Error channel E(s): the lead network and the sensor lags, (num, den)."""
    kr = gains.lead_time_constant_s
    lag = (1.0 / model.sensor_bandwidth_rad_per_s, 1.0)
    lags = [lag] * model.sensor_lags
    if kr == 0.0:
        return (1.0,), _product(*lags)
    if math.isinf(model.lead_ratio):  # ideal lead
        return (kr, 1.0), _product(*lags)
    return (kr, 1.0), _product((kr / model.lead_ratio, 1.0), *lags)


def rate_filter(model: LoopModel) -> tuple[Poly, Poly]:
    """Derived-rate series filter Fr(s)."""
    return (1.0,), (1.0 / model.rate_filter_rad_per_s, 1.0)


def loop_transfer(gains: Gains, inertia_kg_m2: float, model: LoopModel) -> TransferFunction:
    """Open position loop L(s) = K KI (s/KI + 1)/s * E(s) / (s (I s + KT Fr(s))), the loop
    broken at the torque command, with the pole-zero pairs that cancel removed."""
    k, ki, kt = gains.position_gain_N_m_per_rad, gains.integral_gain_per_s, gains.rate_gain_N_m_s
    (en, ed), (fn, fd) = error_filter(gains, model), rate_filter(model)
    fd_s, fn_s = TransferFunction(fd), TransferFunction(fn)
    pi = TransferFunction((k, k * ki), (1.0, 0.0))
    plant = fd_s / (S * (inertia_kg_m2 * S * fd_s + kt * fn_s))
    return (pi * TransferFunction(en, ed) * plant).minreal()


@dataclass(frozen=True)
class Margins:
    """Stability of a linear loop."""

    gain_margin_db: float  # inf when the phase never crosses -180 deg
    phase_margin_deg: float
    gain_crossover_rad_per_s: float
    phase_crossover_rad_per_s: float
    closed_loop_stable: bool
    max_pole_real_per_s: float  # largest real part of the closed-loop poles


def margins(loop: TransferFunction) -> Margins:
    """Gain and phase margins (lti.stability_margins) and the closed-loop poles."""
    m = stability_margins(loop)
    worst = float(np.max(feedback(loop).poles().real))
    gm = m.gain_margin
    gm_db = 20.0 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return Margins(
        gm_db,
        m.phase_margin_deg,
        m.gain_crossover_rad_per_s,
        m.phase_crossover_rad_per_s,
        worst < 0.0,
        worst,
    )


# --------------------------------------------------------------------------- friction runs


def reversal_case(
    gains: Gains,
    inertia_kg_m2: float,
    coulomb_N_m: float,
    base_rate_rad_per_s: float,
    model: LoopModel,
    sim: Simulation,
    leakage_N_m_per_rad: float = 0.0,
) -> FrictionCase:
    """A spacecraft-rate reversal from -wD to +wD during steady tracking, run long enough
    for the transient (twice the locked time plus ten time constants) and a window."""
    locked = friction_transient_rad(gains, coulomb_N_m, base_rate_rad_per_s) / base_rate_rad_per_s
    duration = max(
        sim.min_duration_s, 2.0 * locked + 10.0 / gains.integral_gain_per_s + sim.window_s
    )
    return FrictionCase(
        inertia_kg_m2=inertia_kg_m2,
        coulomb_N_m=coulomb_N_m,
        breakaway_N_m=coulomb_N_m * model.breakaway_ratio,
        position_gain_N_m_per_rad=gains.position_gain_N_m_per_rad,
        integral_gain_per_s=gains.integral_gain_per_s,
        rate_gain_N_m_s=gains.rate_gain_N_m_s,
        error_filter=error_filter(gains, model),
        rate_filter=rate_filter(model),
        leakage_N_m_per_rad=leakage_N_m_per_rad,
        base_rate_before_rad_per_s=-base_rate_rad_per_s,
        base_rate_rad_per_s=base_rate_rad_per_s,
        duration_s=duration,
    )


def first_peak_rad(error_rad: np.ndarray) -> float:
    """The transient peak: the running maximum of |e| when |e| first falls below half of
    it (the whole maximum if it never does)."""
    mag = np.abs(error_rad[np.isfinite(error_rad)])
    running = np.maximum.accumulate(mag)
    fallen = np.nonzero((mag < 0.5 * running) & (running > 0))[0]
    return float(running[fallen[0]] if fallen.size else running[-1])


@dataclass(frozen=True)
class LimitCycle:
    """Steady behaviour after the transient: 'none', 'unstable' or a limit cycle."""

    kind: str  # "none" | "limit_cycle" | "unstable"
    amplitude_rad: float | None  # half peak-to-peak over the window
    period_s: float | None  # mean time between stick events

    def label(self, unit_rad: float = RAD_PER_ARCSEC) -> str | float:
        return self.kind if self.kind != "limit_cycle" else self.amplitude_rad / unit_rad


def classify(run: FrictionRun, i: int, sim: Simulation) -> LimitCycle:
    """A run diverged (unstable), sticks repeatedly with a sizeable swing over the last
    window (limit cycle), or settled (none)."""
    if run.diverged[i]:
        return LimitCycle("unstable", None, None)
    e = run.error_rad[i]
    valid = np.isfinite(e)
    end = run.time_s[valid][-1]
    window = valid & (run.time_s > end - sim.window_s)
    amplitude = float(np.ptp(e[window]) / 2.0)
    sticks = np.nonzero(np.diff(run.stuck[i][window].astype(np.int8)) == 1)[0]
    if len(sticks) >= 2 and amplitude >= sim.limit_cycle_threshold_rad:
        period = float(np.mean(np.diff(run.time_s[window][sticks + 1])))
        return LimitCycle("limit_cycle", amplitude, period)
    return LimitCycle("none", None, None)


@dataclass(frozen=True)
class TableRow:
    """One row of Table 3-8/3-9 (SI), formula and simulation side by side."""

    natural_frequency_rad_per_s: float
    gains: Gains
    transient_formula_rad: float
    transient_refined_rad: float
    transient_sim_rad: float
    limit_cycle: LimitCycle
    linear: Margins


@dataclass(frozen=True)
class FrictionTable:
    """Tables 3-8/3-9 for one KT, with the simulated histories (Figure 3-9)."""

    rate_gain_N_m_s: float
    lead_time_constant_s: float
    rows: tuple[TableRow, ...]
    run: FrictionRun


def friction_tables(
    inertia_kg_m2: float,
    tables: list[tuple[float, float | None]],
    natural_frequencies_rad_per_s: list[float],
    coulomb_N_m: float,
    base_rate_rad_per_s: float,
    model: LoopModel = LoopModel(),
    sim: Simulation = Simulation(),
    damping_ratio: float = 0.5,
) -> list[FrictionTable]:
    """Tables 3-8 and 3-9: for each (KT, KR) and each wn the gains of the rate-feedback
    design, the friction transient (formula, quasi-static refinement, nonlinear simulation)
    and the limit-cycle column.  All cases are simulated in one batch."""
    designs = [
        [
            gains_with_rate_feedback(inertia_kg_m2, kt, wn, damping_ratio, kr)
            for wn in natural_frequencies_rad_per_s
        ]
        for kt, kr in tables
    ]
    flat = [g for row in designs for g in row]
    run = simulate(
        [
            reversal_case(g, inertia_kg_m2, coulomb_N_m, base_rate_rad_per_s, model, sim)
            for g in flat
        ],
        sim.time_step_s,
        sim.sample_s,
        sim.divergence_rad,
        sim.max_duration_s,
    )
    out = []
    for t, ((kt, _), row) in enumerate(zip(tables, designs, strict=True)):
        rows = []
        for j, (wn, g) in enumerate(zip(natural_frequencies_rad_per_s, row, strict=True)):
            i = t * len(row) + j
            rows.append(
                TableRow(
                    wn,
                    g,
                    friction_transient_rad(g, coulomb_N_m, base_rate_rad_per_s),
                    refined_transient_rad(g, coulomb_N_m, base_rate_rad_per_s),
                    first_peak_rad(run.error_rad[i]),
                    classify(run, i, sim),
                    margins(loop_transfer(g, inertia_kg_m2, model)),
                )
            )
        sl = slice(t * len(row), (t + 1) * len(row))
        out.append(FrictionTable(kt, row[0].lead_time_constant_s, tuple(rows), _select(run, sl)))
    return out


def _select(run: FrictionRun, sl: slice) -> FrictionRun:
    return FrictionRun(
        run.time_s,
        run.error_rad[sl],
        run.relative_rate_rad_per_s[sl],
        run.motor_torque_N_m[sl],
        run.stuck[sl],
        run.peak_error_rad[sl],
        run.diverged[sl],
    )


@dataclass(frozen=True)
class DesignComparison:
    """The two Sec. 3.3.1 designs at one natural frequency."""

    natural_frequency_rad_per_s: float
    without: Gains
    without_transient_rad: float
    without_linear: Margins
    with_rate_feedback: Gains
    with_transient_rad: float


def compare_designs(
    inertia_kg_m2: float,
    rate_gain_N_m_s: float,
    natural_frequencies_rad_per_s: list[float],
    coulomb_N_m: float,
    base_rate_rad_per_s: float,
    model: LoopModel = LoopModel(),
    damping_ratio: float = 0.5,
) -> list[DesignComparison]:
    """Why the report prefers rate feedback: without it K KI = I wn^3/10 is fixed by wn
    (and wn must stay a decade below 157 rad/s), with it K KI = KT wn^2 grows with KT."""
    out = []
    for wn in natural_frequencies_rad_per_s:
        a = gains_without_rate_feedback(inertia_kg_m2, wn, damping_ratio)
        b = gains_with_rate_feedback(inertia_kg_m2, rate_gain_N_m_s, wn, damping_ratio)
        no_lead = LoopModel(
            model.sensor_bandwidth_rad_per_s,
            model.sensor_lags,
            math.inf,
            model.rate_filter_rad_per_s,
            model.breakaway_ratio,
        )
        out.append(
            DesignComparison(
                wn,
                a,
                friction_transient_rad(a, coulomb_N_m, base_rate_rad_per_s),
                margins(loop_transfer(a, inertia_kg_m2, no_lead)),
                b,
                friction_transient_rad(b, coulomb_N_m, base_rate_rad_per_s),
            )
        )
    return out
