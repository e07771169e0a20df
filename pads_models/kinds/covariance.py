"""The covariance kind: linear covariance (consider) analysis of a ``pads-simulation/1`` study
(report Sec. 3.2 and its claim C2 that the filter's statistics match the true error;
``pads_models.analyses.covariance``).

The same study file as ``pads simulate`` (or a ``pads-covariance/1`` file, which may take a
simulation study as its ``base:``), the same orbit, catalogue, star schedule and flight
filter: one deterministic pass gives the true attitude-error covariance after each update, the
filter's own, and each error source's share of the true variance.  ``check_mc`` runs an N-run
Monte Carlo of the same study beside it (``pads covariance --check-mc N``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from pads_models.errors import StudyError
from pads_models.kinds.simulation import tuning_summary
from pads_models.results import Result, internal, optional
from pads_models.units import ARCSEC_PER_RAD, RAD_PER_S_PER_DEG_PER_HR

if TYPE_CHECKING:
    from pads_models.study.loader import Study

FORMAT = "pads-covariance-result/1"
MAX_CHECK_MC = 100_000  # runs of --check-mc: 7 floats per run and update stay in memory
COVARIANCE_STEP_BYTES = 360  # per Level-1 step, measured from 1 h to 10 days
COVARIANCE_UPDATE_BYTES = 20_000  # and per update (benchmarks/RESULTS-memory.md)
MC_UPDATE_BYTES = 56  # per --check-mc run and update: errors and NEES


@dataclass(frozen=True)
class SteadyState:
    """RMS over the updates of the steady-state window (``metrics.steady_state_window``)."""

    true_rss_arcsec: float
    filter_rss_arcsec: float
    window_s: float
    expected_nees: float
    expected_nis: float | None = None  # trace(S_f^-1 S_true), mean over the window


@dataclass(frozen=True)
class FilterState:
    """One column of the filter's extra states (filter.estimate / filter.consider): its
    sigma at the start (P0) and after the last update; an estimated state whose sigma stays
    at P0 is not observable with this trajectory and star schedule."""

    source: str
    role: str  # estimated | considered
    component: str  # e.g. sb[0], h[(0, 0, 1)]
    p0_arcsec: float
    final_sigma_arcsec: float


@dataclass(frozen=True)
class Contribution:
    """One error source's share of the true variance (contributions add in variance)."""

    source: str
    kind: str  # constant | process_noise | measurement_noise | initial
    budget_id: str | None  # the pads budget element it maps to, if one
    steady_state_rss_arcsec: float
    share_of_variance: float


@dataclass(frozen=True)
class MonteCarloCheck:
    """The analysis against an N-run Monte Carlo of the same study (``--check-mc N``;
    ``analyses.covariance.check_monte_carlo``): per update, the runs' RMS three-axis error
    after the update, its relative standard error and its relative difference from the
    analysis; the NEES mean after the filter's convergence against the expected one.  It
    agrees when every update after the first ``skip_updates``, before and after the update,
    lies within ``sigmas`` standard errors plus the linearisation ``allowance``, and the
    NEES likewise."""

    runs: int
    seed: int
    mc_true_rss_arcsec: list[float]
    mc_true_rss_pre_arcsec: list[float]
    relative_standard_error: list[float]
    relative_difference: list[float]
    nees_mean: float
    nees_standard_error: float
    expected_nees: float
    skip_updates: int
    sigmas: float
    allowance: float  # relative
    agrees: bool
    steady_state_mc_rss_arcsec: float


@dataclass
class CovarianceResult(Result):
    kind = "covariance"

    format: str
    title: str
    study: str
    duration_s: float
    update_interval_s: float
    orbit: str
    catalog: str
    times_s: list[float]
    true_rss_arcsec: list[float]  # RMS three-axis error just after each update
    true_rss_pre_arcsec: list[float]  # just before it
    filter_rss_arcsec: list[float]  # sqrt(trace P_att) of the filter, after it
    bias_rss_deg_per_hr: list[float]  # RMS three-axis bias-estimate error, after it
    expected_nees: list[float]  # trace(P_f^-1 P_true) of the attitude, after it
    steady_state: SteadyState
    contributions: list[Contribution]
    overrides: list[str]
    filter_states: list[FilterState] = optional()
    failed_at_s: float | None = optional()
    failure: str | None = optional()
    check_mc: MonteCarloCheck | None = optional()
    # how Q, R and P0 were set (analyses.filter_tuning.FilterTuning), and where the truth
    # lies far outside them (filter_tuning.findings)
    filter_tuning: object = optional()
    filter_warnings: list[str] = field(default_factory=list)
    catalog_selection: object = optional()  # kinds.simulation.OnboardCatalog
    star_gaps: object = optional()  # kinds.simulation.StarGaps
    analysis: object = internal()  # the library's CovarianceAnalysis (SI)

    def summary(self) -> dict:
        from pads_models.kinds.simulation import extra_summary

        s = self.steady_state
        return {
            "steady_state_true_rss_arcsec": s.true_rss_arcsec,
            "steady_state_filter_rss_arcsec": s.filter_rss_arcsec,
            "expected_nees": s.expected_nees,
            "largest_source": self.contributions[0].source if self.contributions else None,
            "failed": int(self.failure is not None),  # as a simulation counts
            "mc_agrees": None if self.check_mc is None else self.check_mc.agrees,
            **tuning_summary(self),
        } | extra_summary(self.catalog_selection, self.star_gaps)

    def table_columns(self) -> dict:
        from pads_models.render import covariance as render

        return render.table_columns(self)

    def figures(self) -> dict:
        from pads_models.render import covariance as render

        return {"covariance.png": render.figure(self)}

    def saved_figures(self) -> dict:
        """A saved run keeps its tables; the figure is drawn on demand (`pads plot`,
        ``result.figure()``): matplotlib would more than double the command's time."""
        return {}

    def text(self, fmt: str = "table") -> str:
        from pads_models.render import covariance as render

        return render.text(self)


# --------------------------------------------------------------------------- running


def run(
    study: Study, sink=None, *, execution=None, progress=None, check_mc: int = 0
) -> CovarianceResult:
    """The covariance analysis of a validated study; with ``check_mc`` = N, also an N-run
    Monte Carlo of the same study (in this process; its runs are not saved) compared update
    by update.  ``execution`` spreads the cases of a sweep only."""
    from pads_models.analyses import covariance as cov
    from pads_models.kinds.simulation import Plan, warn, write_selected_catalog

    if check_mc < 0 or check_mc == 1 or check_mc > MAX_CHECK_MC:
        raise StudyError(
            study.file,
            f"check_mc: expected 0 (none) or 2 to {MAX_CHECK_MC:,} "
            f"runs (their errors per update stay in memory), got "
            f"{check_mc}",
        )
    config = study.model.simulation_config()
    if check_mc:
        _check_mc_has_late_updates(study, config)
    check_memory(study, check_mc, config)
    plan = Plan(replace(study, kind="simulation"), memory_check=False)
    warn(plan)
    metrics = study.model.metrics.config()
    from pads_models import jit

    jit.announce("the covariance kernels", [cov._step_sums_kernel])
    analysis = cov.analyse(plan.config, plan.env)
    if progress:
        progress(1, 2 if check_mc else 1)
    mc = _check_mc(plan, analysis, metrics, check_mc) if check_mc else None
    if progress and check_mc:
        progress(2, 2)
    result = build_result(study, plan, analysis, metrics, mc)
    if sink is not None:
        result.write(sink)
    write_selected_catalog(plan.catalog_selection, sink)
    return result


def build_result(study, plan, a, metrics, mc) -> CovarianceResult:
    import numpy as np

    from pads_models.analyses import covariance as cov
    from pads_models.analyses import filter_states as fs

    window = metrics.steady_state_window_s
    true_rss, filter_rss = a.true_rss_rad, a.filter_rss_rad
    ss_true = cov.steady_state_rss_rad(true_rss, a.times_s, window)
    ss_filter = cov.steady_state_rss_rad(filter_rss, a.times_s, window)
    in_window = a.times_s >= a.times_s[-1] - window
    ss_nees = float(np.mean(a.expected_nees[in_window]))
    nis = a.expected_nis[in_window] if a.expected_nis is not None else np.full(1, np.nan)
    ss_nis = float(np.nanmean(nis)) if np.isfinite(nis).any() else None
    states = None
    if a.filter_states:
        estimated = {fs.ESTIMATES[n] for n in plan.config.filter.estimate or ()}
        sd0 = np.sqrt(np.diagonal(a.filter_cov_pre[0])[6:])
        sd = np.sqrt(np.diagonal(a.filter_cov_post[-1])[6:])
        states = [
            FilterState(
                e[0],
                "estimated" if e[0] in estimated else "considered",
                f"{e[1]}[{e[2]}]",
                float(sd0[i] * ARCSEC_PER_RAD),
                float(sd[i] * ARCSEC_PER_RAD),
            )
            for i, e in enumerate(a.filter_states)
        ]
    per_source = a.contributions_post_rad2.sum(axis=-1)  # (n_sources, n_updates)
    ss_var = per_source[:, in_window].mean(axis=1)
    total = ss_var.sum()
    order = np.argsort(-ss_var, kind="stable")
    contributions = [
        Contribution(
            a.sources[i].name,
            a.sources[i].kind,
            a.sources[i].budget_id,
            float(np.sqrt(ss_var[i]) * ARCSEC_PER_RAD),
            float(ss_var[i] / total) if total > 0 else 0.0,
        )
        for i in order
    ]
    m = study.model
    return CovarianceResult(
        format=FORMAT,
        title=m.title,
        study=study.name,
        duration_s=plan.config.duration_s,
        update_interval_s=plan.config.update_interval_s,
        orbit=m.environment.orbit.type,
        catalog=plan.sky.catalog_label,
        times_s=[float(t) for t in a.times_s],
        true_rss_arcsec=_arcsec(true_rss),
        true_rss_pre_arcsec=_arcsec(a.true_pre_rss_rad),
        filter_rss_arcsec=_arcsec(filter_rss),
        bias_rss_deg_per_hr=[
            float(b / RAD_PER_S_PER_DEG_PER_HR) for b in a.true_bias_rss_rad_per_s
        ],
        expected_nees=[float(x) for x in a.expected_nees],
        steady_state=SteadyState(
            float(ss_true * ARCSEC_PER_RAD),
            float(ss_filter * ARCSEC_PER_RAD),
            window,
            ss_nees,
            ss_nis,
        ),
        contributions=contributions,
        overrides=list(study.overrides),
        failed_at_s=a.failed_at_s,
        failure=a.failure,
        check_mc=mc,
        catalog_selection=plan.catalog_selection,
        star_gaps=plan.star_gaps,
        analysis=a,
        filter_states=states,
        filter_tuning=plan.tuning,
        filter_warnings=list(plan.findings),
    )


def _arcsec(values_rad) -> list[float]:
    return [float(v * ARCSEC_PER_RAD) for v in values_rad]


def memory_needed_bytes(config, run, check_mc: int = 0) -> int:
    """The estimate of an analysis' peak memory (bytes): the process; per Level-1 step, the
    nominal trajectories of the limit-cycle phases, their rotation vectors and the attitude;
    per update, the analysis' matrices of every source; with ``check_mc`` runs, per run and
    update their errors and NEES, and a chunk being simulated (the simulation's estimate);
    measured (benchmarks/RESULTS-memory.md), with a safety margin."""
    from pads_models.kinds import simulation as sim_kind

    n_steps = config.n_updates * config.steps_per_update
    need = COVARIANCE_STEP_BYTES * n_steps + COVARIANCE_UPDATE_BYTES * config.n_updates
    if check_mc:
        mc = run.model_copy(update={"runs": check_mc, "timeseries_runs": 0})
        need += (
            check_mc * config.n_updates * MC_UPDATE_BYTES
            + sim_kind.memory_parts(config, mc, 1)["chunks"]
        )
    return int(sim_kind.BASE_BYTES + sim_kind.MEMORY_SAFETY * need)


def check_memory(study: Study, check_mc: int, config) -> None:
    """Refuse, before any work and with the estimate, an analysis of ``config`` (the study's
    ``simulation_config()``) that would not fit in memory (the limit of a simulation batch:
    MEMORY_FRACTION of what is available)."""
    from pads_models.kinds import simulation as sim_kind

    need = memory_needed_bytes(config, study.model.run, check_mc)
    available = sim_kind.available_memory_bytes()
    if available is not None and need > sim_kind.MEMORY_FRACTION * available:
        raise StudyError(
            study.file,
            f"the analysis of {sim_kind.span(config.duration_s)}"
            + (f" with --check-mc {check_mc}" if check_mc else "")
            + f" needs about {need / 2**30:.1f} GiB (estimate), more than "
            f"{sim_kind.MEMORY_FRACTION:.0%} of the {available / 2**30:.1f} GiB "
            "available now (a shorter run.duration"
            + (" or fewer --check-mc runs)" if check_mc else ")"),
            "run.duration",
        )


def _check_mc_has_late_updates(study: Study, config) -> None:
    """Refuse a --check-mc whose runs (``config``) end before the updates its NEES is
    averaged over (those after ``metrics.convergence_updates``): it could only fail."""
    from pads_models.kinds.simulation import span

    late = study.model.metrics.convergence_updates
    if config.n_updates <= late:
        raise StudyError(
            study.file,
            f"check_mc: the check averages the NEES over the updates after the first {late} "
            f"(metrics.convergence_updates), and a run of {span(config.duration_s)} has "
            f"{config.n_updates}: expected a run.duration longer than "
            f"{span(late * config.update_interval_s)}",
            "run.duration",
        )


def _check_mc(plan, a, metrics, runs: int) -> MonteCarloCheck:
    """An N-run Monte Carlo of the same study, in this process (two chunks at a time on two
    processors, as a simulation's; nothing of it is saved)."""
    import numpy as np

    from pads_models.analyses import covariance as cov
    from pads_models.analyses import simulation as sim
    from pads_models.execution import chunk_threads, stream_chunks
    from pads_models.kinds.simulation import run_seeds

    run = plan.study.model.run
    keys = ("error_post_rad", "error_pre_rad", "nees")

    def segments(first):  # a chunk's runs' errors and NEES after each update, by segment
        seeds = run_seeds(plan.seed, first, min(run.chunk_runs, runs - first))
        for s in sim.simulate_segments(plan.config, plan.env, seeds, run.segment):
            yield first, {k: s.updates[k] for k in keys}

    firsts = list(range(0, runs, run.chunk_runs))
    chunks = {first: [] for first in firsts}
    for first, segment in stream_chunks(segments, firsts, chunk_threads(len(firsts))):
        chunks[first].append(segment)
    parts = [{k: np.concatenate([s[k] for s in chunks[f]], 1) for k in keys} for f in firsts]
    updates = {k: np.concatenate([u[k] for u in parts]) for k in keys}
    c = cov.check_monte_carlo(a, updates, convergence_updates=metrics.convergence_updates)
    ss = cov.steady_state_rss_rad(c.rms_post_rad, a.times_s, metrics.steady_state_window_s)
    return MonteCarloCheck(
        runs=c.runs,
        seed=plan.seed,
        mc_true_rss_arcsec=_arcsec(c.rms_post_rad),
        mc_true_rss_pre_arcsec=_arcsec(c.rms_pre_rad),
        relative_standard_error=[float(x) for x in c.rel_se_post],
        relative_difference=[float(x) for x in c.deviation_post],
        nees_mean=c.nees_mean,
        nees_standard_error=c.nees_se,
        expected_nees=c.expected_nees,
        skip_updates=c.skip,
        sigmas=c.sigmas,
        allowance=c.allowance,
        agrees=c.passed,
        steady_state_mc_rss_arcsec=float(ss * ARCSEC_PER_RAD),
    )


# --------------------------------------------------------------------------- stored runs


def overlay(ax, entries: list) -> str:
    """Stored runs overlaid (``Kind.overlay_figure``): the true and the filter's sigma."""
    import numpy as np

    from pads_models.render.overlay import axes, label, table

    for i, e in enumerate(entries):
        u = table(e, "updates")
        t = np.asarray(u["t_s"], float) / 60
        color = f"C{i % 10}"
        ax.plot(t, u["true_rss_arcsec"], color=color, marker=".", label=f"{label(e)}: true sigma")
        ax.plot(t, u["filter_rss_arcsec"], color=color, ls="--", label="filter sigma")
    return axes(ax, "time (min)", "1-sigma, RSS of 3 axes (arcsec)", "covariance analyses", "log")


RESULT = CovarianceResult
