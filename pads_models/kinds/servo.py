"""The servo kind (Sec. 3.3): the gimbal servo of a ``pads-servo/1`` study: Tables 3-8/3-9
with the friction simulation (``tables``), the Sec. 3.3.2 anomalies (``anomalies``), bending
and the rate-loop filters (``bending``), and the Sec. 3.3.3 synthesis with CasADi/IPOPT,
checked in the friction simulation (``synthesis``); the typed result.

Result keys carry their units (``wn_rad_per_s``, ``K_ft_lb_per_rad``); gains are in the
report's units (ft-lb, ft-lb-s^2, V), errors in arcsec (format ``pads-servo-result/2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pads_models.errors import PadsError, StudyError
from pads_models.results import Result, internal, optional
from pads_models.units import ARCSEC_PER_RAD, FT_LB_IN_N_M, RAD_PER_DEG

if TYPE_CHECKING:
    from pads_models.study.loader import Study

FORMAT = "pads-servo-result/2"
ANALYSES = ("tables", "anomalies", "bending", "synthesis")
GIMBALS = {"inner": ("inner",), "outer": ("outer",), "both": ("inner", "outer")}


def _a(rad: float | None) -> float | None:
    return None if rad is None else rad * ARCSEC_PER_RAD


def _ft_lb(value_si: float) -> float:
    return value_si / FT_LB_IN_N_M


@dataclass(frozen=True)
class Assumptions:
    """What the report leaves open and the results depend on (loop.* keys)."""

    lead_ratio: float | str
    sensor_lags: int
    sensor_bandwidth_rad_per_s: float
    rate_filter_rad_per_s: float
    breakaway_ratio: float
    synthesis_lead_ratio: float | str


@dataclass(frozen=True)
class TableRow:
    wn_rad_per_s: float
    KI_per_s: float
    K_ft_lb_per_rad: float
    K_KI_ft_lb_per_rad_per_s: float
    transient_formula_arcsec: float
    transient_refined_arcsec: float
    transient_sim_arcsec: float | None
    limit_cycle: str  # none, limit_cycle or unstable
    limit_cycle_arcsec: float | None  # amplitude of a limit cycle
    limit_cycle_period_s: float | None
    reported_transient_arcsec: float | None
    reported_limit_cycle: float | str | None
    linear_phase_margin_deg: float | None
    linear_max_pole_real_per_s: float


@dataclass(frozen=True)
class FrictionTable:
    """Table 3-8 or 3-9: one rate gain, one row per natural frequency."""

    id: str
    KT_ft_lb_s_per_rad: float
    KR_s: float
    note: str
    rows: list[TableRow]


@dataclass(frozen=True)
class DesignComparison:
    """Sec. 3.3.1: the design without gimbal rate feedback against the one with it."""

    wn_rad_per_s: float
    without_K_KI_ft_lb_per_rad_per_s: float
    without_KR_s: float
    without_transient_arcsec: float
    without_stable: bool
    with_K_KI_ft_lb_per_rad_per_s: float
    with_transient_arcsec: float


@dataclass(frozen=True)
class LeakageCase:
    leakage_ft_lb_per_rad: float
    corner_rad_per_s: float
    peak_arcsec: float
    max_difference_arcsec: float


@dataclass(frozen=True)
class Ripple:
    fundamental_arcsec: float
    attenuation_db: float
    jitter_arcsec: float
    reported: str


@dataclass(frozen=True)
class Spikes:
    velocity_kick_ratio: float
    displacement_arcsec: float
    max_velocity_kick_rad_per_s: float
    max_displacement_arcsec: float
    steady_displacement_arcsec: float
    reported: str


@dataclass(frozen=True)
class Anomalies:
    leakage: list[LeakageCase]
    leakage_reference_peak_arcsec: float
    ripple: Ripple
    spikes: Spikes


@dataclass(frozen=True)
class BendingCaseResult:
    id: str
    gimbal: str
    bandwidth_rad_per_s: float
    gain_at_pole_db: float
    gain_margin_db: float | None
    gain_margin_rad_per_s: float | None
    phase_margin_deg: float | None
    phase_margin_rad_per_s: float | None
    closed_loop_stable: bool
    verdict: str


@dataclass(frozen=True)
class BendingResult:
    inner_pole_rad_per_s: float
    outer_pole_rad_per_s: float
    zero_rad_per_s: float
    damping_ratio: float
    reported: str
    cases: list[BendingCaseResult]


@dataclass(frozen=True)
class Verification:
    reversal_peak_arcsec: float
    reversal_predicted_arcsec: float
    reversal_steady: str
    slew_peak_rate_deg_per_s: float
    slew_final_error_arcsec: float
    slew_dead_band_arcsec: float
    track_peak_rate_deg_per_s: float
    track_predicted_rate_deg_per_s: float
    track_final_error_arcsec: float


@dataclass(frozen=True)
class GimbalDesign:
    """A Sec. 3.3.3 design: the ten gains and limits, the residuals of equations (1)-(8),
    its margins (servo.lti) and its check in the friction simulation."""

    inertia_ft_lb_s2: float
    status: str
    iterations: int
    gains: dict[str, float]
    units: dict[str, str]
    natural_frequency_rad_per_s: float
    rate_loop_bandwidth_rad_per_s: float
    rate_gain_ft_lb_s_per_rad: float
    position_gain_ft_lb_per_rad: float
    residuals: dict[str, float]
    residuals_max: float
    equations: dict[str, dict]
    active_inequalities: list[str]
    phase_margin_deg: float | None
    gain_margin_db: float | None
    crossover_rad_per_s: float | None
    transient_error_arcsec: float
    verification: Verification


@dataclass(frozen=True)
class RequirementCheck:
    gimbal: str
    requirement: str  # phase_margin_min, transient_max or no_limit_cycle
    value: float | str | None
    limit: float | str
    met: bool


@dataclass
class ServoResult(Result):
    kind = "servo"

    format: str
    study: str
    title: str
    analyses: list[str]
    overrides: list[str]
    assumptions: Assumptions
    friction_tables: list[FrictionTable] | None = optional()
    design_comparison: list[DesignComparison] | None = optional()
    anomalies: Anomalies | None = optional()
    bending: BendingResult | None = optional()
    objective: str | None = optional()
    gimbals: dict[str, GimbalDesign] | None = optional()
    requirements: list[RequirementCheck] | None = optional()
    raw: dict = internal()  # the analyses' own objects (SI), for plots

    @property
    def requirements_met(self) -> bool | None:
        return None if not self.requirements else all(c.met for c in self.requirements)

    def summary(self) -> dict:
        out = {"analyses": self.analyses}
        for table in self.friction_tables or ():
            out[f"table_{table.id}_limit_cycle"] = [
                row.limit_cycle_arcsec if row.limit_cycle == "limit_cycle" else row.limit_cycle
                for row in table.rows
            ]
        for g, design in (self.gimbals or {}).items():
            out[f"{g}_transient_arcsec"] = design.transient_error_arcsec
            out[f"{g}_residuals_max"] = design.residuals_max
        out["requirements_met"] = self.requirements_met
        return out

    def table_columns(self) -> dict:
        from pads_models.render import servo as render

        return render.table_columns(self)

    def figures(self) -> dict:
        from pads_models.render import servo as render

        return render.figures(self)

    def text(self, fmt: str = "table") -> str:
        from pads_models.render import servo as render

        return render.text(self)


# --------------------------------------------------------------------------- running


def run(
    study: Study,
    sink=None,
    *,
    execution=None,
    progress=None,
    analyses: list[str] | tuple[str, ...] = (),
    gimbal: str = "both",
) -> ServoResult:
    """Run the chosen analyses (all by default) of a validated servo study; ``gimbal`` is
    the gimbal(s) to synthesise (inner, outer or both)."""
    from pads_models.analyses.servo.friction import RunTooLong

    unknown = [a for a in analyses if a not in ANALYSES]
    if unknown:
        raise PadsError(
            f"analyses: unknown analysis {unknown[0]!r} (expected {', '.join(ANALYSES)})"
        )
    if gimbal not in GIMBALS:
        raise PadsError(f"gimbal: expected inner, outer or both, got {gimbal!r}")
    chosen = [a for a in ANALYSES if not analyses or a in analyses]
    gimbals = [g for g in GIMBALS[gimbal] if g in study.model.synthesis.gimbals]
    if "synthesis" in chosen and not gimbals:
        raise StudyError(
            study.file,
            f"no {' or '.join(GIMBALS[gimbal])} gimbal in the study "
            f"(gimbals: {', '.join(study.model.synthesis.gimbals)})",
            "synthesis.gimbals",
        )
    from pads_models import jit
    from pads_models.analyses.servo import friction

    if {"tables", "anomalies", "synthesis"} & set(chosen):
        jit.announce("the gimbal friction loop", [friction._integrate, friction._clip])
    try:
        raw = run_analyses(study, chosen, gimbals, progress)
    except RunTooLong as exc:
        raise StudyError(
            study.file, f"{exc}: raise it, or check for a very slow loop", "simulation.max_duration"
        ) from None
    out = build_result(study, chosen, raw)
    if sink is not None:
        out.write(sink)
    return out


def run_analyses(study: Study, chosen: list[str], gimbals: list[str], progress=None) -> dict:
    """The chosen analyses' raw outputs.  The syntheses run one after another in a second
    thread (casadi and IPOPT solve one problem at a time) while the other analyses run in
    this one: most of both is the compiled friction loop, which releases the GIL, so on two
    processors they overlap.  The outputs, and the error raised, are those of running the
    steps in order."""
    from concurrent.futures import ThreadPoolExecutor, as_completed

    steps = [
        f"synthesis {g}" if a == "synthesis" else a
        for a in chosen
        for g in (gimbals if a == "synthesis" else [None])
    ]
    with ThreadPoolExecutor(1) as syntheses, ThreadPoolExecutor(1) as others:
        futures = [
            (syntheses if step.startswith("synthesis") else others).submit(_analysis, study, step)
            for step in steps
        ]
        try:
            for done, _ in enumerate(as_completed(futures)):
                if progress:
                    progress(done + 1, len(steps))
        except BaseException:  # an interrupt: the steps not started are not run
            for future in futures:
                future.cancel()
            raise
    out: dict = {}
    for step, future in zip(steps, futures, strict=True):
        if step.startswith("synthesis"):
            out.setdefault("synthesis", {})[step.split()[1]] = future.result()
        else:
            out.update(future.result())
    return out


def _analysis(study: Study, step: str) -> dict:
    """One step of ``run_analyses``: its outputs (a synthesis: ``synthesize``'s)."""
    from pads_models.analyses.servo import anomalies as servo_anomalies
    from pads_models.analyses.servo import bending as servo_bending
    from pads_models.analyses.servo import loop as servo

    m = study.model
    if step.startswith("synthesis"):
        return synthesize(study, step.split()[1])
    sim = m.simulation.settings()
    loop = m.loop.model()
    if step == "tables":
        t = m.tables
        return {
            "tables": servo.friction_tables(
                t.inertia,
                [(c.rate_gain, c.lead_time_constant) for c in t.cases],
                t.natural_frequencies,
                t.coulomb_friction,
                t.limit_cycle_rate,
                loop,
                sim,
                t.damping_ratio,
            ),
            "base_rate_rad_per_s": t.limit_cycle_rate,
            "comparison": servo.compare_designs(
                t.inertia,
                t.cases[0].rate_gain,
                t.natural_frequencies,
                t.coulomb_friction,
                t.limit_cycle_rate,
                loop,
                t.damping_ratio,
            ),
        }
    if step == "anomalies":
        a, t = m.anomalies, m.tables
        gains = servo.gains_with_rate_feedback(
            t.inertia, a.leakage.rate_gain, a.leakage.natural_frequency, t.damping_ratio
        )
        r, p = a.ripple, a.spikes
        return {
            "leakage": servo_anomalies.leakage_study(
                gains,
                t.inertia,
                t.coulomb_friction,
                t.limit_cycle_rate,
                a.leakage.leakages,
                a.leakage.duration,
                loop,
                sim,
            ),
            "ripple": servo_anomalies.carrier_ripple(
                r.quadrant, r.frequency, r.loop_gain, r.filter, r.filter_order
            ),
            "spikes": servo_anomalies.quadrant_spikes(
                p.slew_rate,
                p.steady_rate,
                p.rate_gain,
                p.inertia,
                p.net_torque,
                p.filter,
                p.filter_poles,
            ),
        }
    model = m.bending.model()
    return {
        "bending_model": model,
        "bending": [
            servo_bending.analyse(model, c.case(), m.bending.marginal_db) for c in m.bending.cases
        ],
    }


def synthesize(study: Study, gimbal: str) -> dict:
    from pads_models.analyses.servo import synthesis as syn
    from pads_models.analyses.servo.loop import margins

    s = study.model.synthesis
    loop = study.model.loop.model(s.lead_ratio)
    limits = s.limits.limits()
    try:
        design = syn.synthesize(s.constants(gimbal), limits, s.objective, loop, s.filters())
    except syn.InfeasibleDesign as exc:
        names = ", ".join(
            f"{c.name} (synthesis.limits.{_limit_key(c.limit)})" for c in exc.conflicts
        )
        raise StudyError(
            study.file,
            f"infeasible design for the {gimbal} gimbal: these "
            f"limits cannot all hold with equations (1)-(8): {names}",
            "synthesis.limits",
        ) from None
    except syn.NotConverged as exc:
        raise StudyError(
            study.file,
            f"IPOPT did not converge for the {gimbal} gimbal "
            f"({exc}); try other limits or another objective",
            "synthesis",
        ) from None
    linear = margins(
        syn.loop_transfer(
            design.natural_frequency_rad_per_s,
            design.rate_loop_bandwidth_rad_per_s,
            loop,
            s.filters(),
        )
    )
    check = syn.verify(
        design,
        loop,
        s.filters(),
        limits,
        syn.Scenarios(s.verification.slew_angle, s.verification.track_step),
        study.model.simulation.settings(),
    )
    return {"design": design, "margins": linear, "verification": check}


def _limit_key(name: str) -> str:
    """'tach_min_V' -> 'tach_min' (the study key of a Limits field)."""
    for suffix in ("_V", "_rad_per_s", "_deg", "_rad"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


# --------------------------------------------------------------------------- the result


def _ideal(ratio: float) -> float | str:
    return "ideal" if math.isinf(ratio) else ratio


def build_result(study: Study, chosen: list[str], r: dict) -> ServoResult:
    m = study.model
    out = ServoResult(
        format=FORMAT,
        study=study.name,
        title=m.title,
        analyses=chosen,
        overrides=list(study.overrides),
        assumptions=Assumptions(
            _ideal(m.loop.lead_ratio),
            m.loop.sensor_lags,
            m.loop.sensor_bandwidth,
            m.loop.rate_filter,
            m.loop.breakaway_ratio,
            _ideal(m.synthesis.lead_ratio),
        ),
        raw=r,
    )
    if "tables" in r:
        out.friction_tables = [
            _table(case, table, m.loop.lead_ratio)
            for case, table in zip(m.tables.cases, r["tables"], strict=True)
        ]
        out.design_comparison = [
            DesignComparison(
                c.natural_frequency_rad_per_s,
                _ft_lb(c.without.torque_gain_N_m_per_rad_per_s),
                c.without.lead_time_constant_s,
                _a(c.without_transient_rad),
                c.without_linear.closed_loop_stable,
                _ft_lb(c.with_rate_feedback.torque_gain_N_m_per_rad_per_s),
                _a(c.with_transient_rad),
            )
            for c in r["comparison"]
        ]
    if "leakage" in r:
        lk, rp, sp = r["leakage"], r["ripple"], r["spikes"]
        out.anomalies = Anomalies(
            leakage=[
                LeakageCase(_ft_lb(kl), corner, _a(peak), _a(diff))
                for kl, corner, peak, diff in zip(
                    lk.leakages_N_m_per_rad,
                    lk.corner_rad_per_s,
                    lk.peak_error_rad,
                    lk.max_difference_rad,
                    strict=True,
                )
            ],
            leakage_reference_peak_arcsec=_a(float(lk.run.peak_error_rad[0])),
            ripple=Ripple(
                _a(rp.fundamental_rad),
                rp.attenuation_db,
                _a(rp.jitter_rad),
                m.anomalies.ripple.reported,
            ),
            spikes=Spikes(
                sp.velocity_kick_ratio,
                _a(sp.displacement_rad),
                sp.max_velocity_kick_rad_per_s,
                _a(sp.max_displacement_rad),
                _a(sp.steady_displacement_rad),
                m.anomalies.spikes.reported,
            ),
        )
    if "bending" in r:
        bm = r["bending_model"]
        out.bending = BendingResult(
            bm.inner_pole_rad_per_s,
            bm.outer_pole_rad_per_s,
            bm.zero_rad_per_s,
            bm.damping_ratio,
            m.bending.reported,
            [
                BendingCaseResult(
                    b.case.id,
                    b.case.gimbal,
                    b.case.bandwidth_rad_per_s,
                    b.gain_at_pole_db,
                    b.gain_margin_db,
                    b.gain_margin_rad_per_s,
                    b.phase_margin_deg,
                    b.phase_margin_rad_per_s,
                    b.closed_loop_stable,
                    b.verdict,
                )
                for b in r["bending"]
            ],
        )
    if "synthesis" in r:
        out.objective = m.synthesis.objective
        out.gimbals = {g: _gimbal(s) for g, s in r["synthesis"].items()}
        out.requirements = _requirements(m.requirements, out.gimbals) or None
    return out


def _requirements(req, gimbals: dict) -> list[RequirementCheck]:
    checks = []
    for g, d in gimbals.items():
        if req.phase_margin_min is not None:
            limit = math.degrees(req.phase_margin_min)
            pm = d.phase_margin_deg
            checks.append(
                RequirementCheck(g, "phase_margin_min", pm, limit, pm is not None and pm >= limit)
            )
        if req.transient_max is not None:
            limit, peak = _a(req.transient_max), d.verification.reversal_peak_arcsec
            checks.append(RequirementCheck(g, "transient_max", peak, limit, peak <= limit))
        if req.no_limit_cycle:
            steady = d.verification.reversal_steady
            checks.append(RequirementCheck(g, "no_limit_cycle", steady, "none", steady == "none"))
    return checks


def _table(case, table, lead_ratio: float) -> FrictionTable:
    rows = []
    rep = case.reported
    for i, row in enumerate(table.rows):
        g, lc = row.gains, row.limit_cycle
        rows.append(
            TableRow(
                wn_rad_per_s=row.natural_frequency_rad_per_s,
                KI_per_s=g.integral_gain_per_s,
                K_ft_lb_per_rad=_ft_lb(g.position_gain_N_m_per_rad),
                K_KI_ft_lb_per_rad_per_s=_ft_lb(g.torque_gain_N_m_per_rad_per_s),
                transient_formula_arcsec=_a(row.transient_formula_rad),
                transient_refined_arcsec=_a(row.transient_refined_rad),
                transient_sim_arcsec=_a(row.transient_sim_rad),
                limit_cycle=lc.kind,
                limit_cycle_arcsec=_a(lc.amplitude_rad) if lc.kind == "limit_cycle" else None,
                limit_cycle_period_s=lc.period_s,
                reported_transient_arcsec=rep.transient_arcsec[i]
                if i < len(rep.transient_arcsec)
                else None,
                reported_limit_cycle=rep.limit_cycle[i] if i < len(rep.limit_cycle) else None,
                linear_phase_margin_deg=row.linear.phase_margin_deg,
                linear_max_pole_real_per_s=row.linear.max_pole_real_per_s,
            )
        )
    return FrictionTable(
        case.id,
        _ft_lb(table.rate_gain_N_m_s),
        table.lead_time_constant_s,
        f"limit-cycle amplitudes depend on the assumed lead ratio "
        f"({_ideal(lead_ratio)}); test the pattern, not the amplitude",
        rows,
    )


def _gimbal(s: dict) -> GimbalDesign:
    from pads_models.analyses.servo.synthesis import EQUATIONS, VARIABLE_UNITS

    d, lin, v = s["design"], s["margins"], s["verification"]
    return GimbalDesign(
        inertia_ft_lb_s2=_ft_lb(d.constants.inertia_kg_m2),
        status=d.status,
        iterations=d.iterations,
        gains=dict(d.values),
        units=dict(VARIABLE_UNITS),
        natural_frequency_rad_per_s=d.natural_frequency_rad_per_s,
        rate_loop_bandwidth_rad_per_s=d.rate_loop_bandwidth_rad_per_s,
        rate_gain_ft_lb_s_per_rad=_ft_lb(d.rate_gain_N_m_s),
        position_gain_ft_lb_per_rad=_ft_lb(d.position_gain_N_m_per_rad),
        residuals={str(k): r for k, r in d.residuals.items()},
        residuals_max=max(abs(r) for r in d.residuals.values()),
        equations={str(k): {"form": f, "confidence": c} for k, (f, c) in EQUATIONS.items()},
        active_inequalities=list(d.active),
        phase_margin_deg=lin.phase_margin_deg,
        gain_margin_db=lin.gain_margin_db,
        crossover_rad_per_s=lin.gain_crossover_rad_per_s,
        transient_error_arcsec=_a(d.transient_rad),
        verification=Verification(
            _a(v.reversal_peak_rad),
            _a(v.reversal_predicted_rad),
            v.reversal_steady,
            v.slew_peak_rate_rad_per_s / RAD_PER_DEG,
            _a(v.slew_final_error_rad),
            _a(v.slew_dead_band_rad),
            v.track_peak_rate_rad_per_s / RAD_PER_DEG,
            v.track_predicted_rate_rad_per_s / RAD_PER_DEG,
            _a(v.track_final_error_rad),
        ),
    )


# --------------------------------------------------------------------------- stored runs


def overlay(ax, entries: list) -> str:
    """Stored runs overlaid (``Kind.overlay_figure``): the Table 3-8/3-9 simulated
    transients against the natural frequency, a line per friction case."""
    from pads_models.render.overlay import axes, label, table

    for i, e in enumerate(entries):
        tab = table(e, "tables")
        wn = tab.get("wn_rad_per_s") or tab.get("wn_rad_s")  # before result format 2
        kts = tab["KT_ft_lb_s_per_rad"]
        for kt in sorted(set(kts)):
            rows = [j for j, k in enumerate(kts) if k == kt]
            ax.plot(
                [wn[j] for j in rows],
                [tab["transient_sim_arcsec"][j] for j in rows],
                color=f"C{i % 10}",
                marker="o",
                ls="-" if kt == min(kts) else "--",
                label=f"{label(e)}: KT = {kt:g}",
            )
    return axes(
        ax,
        "natural frequency wn (rad/s)",
        "simulated transient (arcsec)",
        "Tables 3-8 / 3-9",
        "log",
        xscale="log",
    )


def requirement_rows(result: dict) -> list[list]:
    """[requirement, value, limit, verdict] rows of a stored result (``pads report``)."""
    req = result.get("requirements")
    return [
        [
            " ".join(str(r.get(k, "")) for k in ("gimbal", "requirement")),
            r.get("value"),
            r.get("limit"),
            r.get("met"),
        ]
        for r in (req if isinstance(req, list) else [])
        if isinstance(r, dict)
    ]


RESULT = ServoResult
