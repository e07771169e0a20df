"""The simulation kind (Sec. 3.2, Figure 3-2, Tables 3-6 and 3-7): the closed-loop Monte Carlo
of a ``pads-simulation/1`` study and its typed result.

``plan`` turns a study into the library's configuration, the shared environment (orbit,
catalogue, exclusion rules: the same set-up as an availability study), the run seeds and
fixed chunks of runs.  ``run`` sends the chunks to an executor (``execution``: this
process, a local pool, Dask, or any ``map``) and streams each finished chunk into the sink:
its rows go to the ``updates`` and ``runs`` tables, its first runs to the MCAP time series,
and only a few numbers per run stay in memory for the batch statistics, so memory stays
flat in the number of runs.  A chunk runs a time segment (``run.segment``) at a time, so
memory stays flat in the duration too; ``estimate`` says before the work what the batch
will need in memory and time.  The same seed gives the same bits whatever the executor and
the segment.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pads_models.errors import PadsError
from pads_models.results import Result, internal, optional
from pads_models.units import ARCSEC_PER_RAD, RAD_PER_S_PER_DEG_PER_HR

if TYPE_CHECKING:
    import numpy as np

    from pads_models.study.loader import Study

FORMAT = "pads-simulation-result/2"
PLOT_RUNS = 2000  # Figure 3-2's percentile bands use at most this many runs
PLOT_POINTS = 1441  # and at most this many times (every 10 s of 4 h)
MEMORY_FRACTION = 0.8  # of the available memory a batch may need


@dataclass(frozen=True)
class Failure:
    run: int
    reason: str
    t_s: float


@dataclass(frozen=True)
class Metrics:
    """The batch statistics, over the runs that did not fail."""

    runs_ok: int
    update_times_s: list[float]
    rss_after_update_arcsec: list[float]  # mean RSS error just after each update
    rss_after_update_p90_arcsec: list[float]
    steady_state_rss_arcsec: float | None  # mean over the steady-state window
    threshold_arcsec: float
    time_to_threshold_s: float | None
    runs_reaching_threshold: int
    final_bias_error_deg_per_hr: float | None
    cumulative_power: float
    cumulative_measure_arcsec: float | None
    nees_mean: float | None
    nees_bounds_95: list[float] | None
    nis_mean: float | None
    nis_bounds_95: list[float] | None


@dataclass(frozen=True)
class Frames:
    """A strapdown tracker's frames at the updates (nominal attitude; ``tracker.type:
    strapdown``): those with a solution, their mean stars, those without."""

    frames: int
    mean_stars: float | None
    without_solution: int


@dataclass(frozen=True)
class Acquisitions:
    """The star acquisitions of the batch (Sec. 2.3.1 search mode; ``analyses.acquisition``),
    over every run up to its failure: what the tracker locked on, what the residual test
    rejected, the updates without a measurement and the time the searches took."""

    sky: str  # the truth sky searched ("none": no sky)
    residual_gate_nis: float | None  # NIS above which a measurement is rejected
    acquisitions: int  # searches made (a star selected)
    target_locks: int
    wrong_star_locks: int
    wrong_star_rejected: int  # by the residual test
    wrong_star_accepted: int  # used by the filter
    target_rejected: int  # the test's false alarms
    missed: int  # nothing above the threshold in time
    skipped_updates: int  # updates a run went without a measurement
    gimbal_searches: int  # searches with the pattern in force (Sec. 2.1)
    filter_resets: int  # P back to P0 after rejections in a row
    fields_searched_max: int
    acquisition_time_mean_s: float | None
    acquisition_time_max_s: float | None


@dataclass(frozen=True)
class CalibrationState:
    """One column of the filter's estimated calibration states (filter.estimate) after the
    last update, over the runs that did not fail: the RMS of its error (truth - estimate)
    and the mean of the filter's own sigma (arcsec; ppm for a scale factor)."""

    source: str
    component: str
    unit: str
    rms_error_in_unit: float
    mean_sigma_in_unit: float


@dataclass(frozen=True)
class Requirements:
    """Sec. 2.2's accuracy and bias requirements (study keys metrics.*) and the verdicts."""

    attitude_per_axis_arcsec: float
    attitude_rss_arcsec: float
    bias_deg_per_hr: float
    attitude_met: bool | None
    bias_met: bool | None

    @property
    def met(self) -> bool | None:
        verdicts = [v for v in (self.attitude_met, self.bias_met) if v is not None]
        return all(verdicts) if verdicts else None


@dataclass(frozen=True)
class OnboardCatalog:
    """The on-board catalogue chosen for the study's own orbit, start, duration, tracker
    field, mount and exclusions (``environment.catalog: {source: select}``): the
    candidates (``source`` as the study writes it, ``title`` the catalogue's), the epochs of the
    selection analysis and what it chose and left out (``kinds.availability``'s
    ``CatalogSelection``), and the chosen stars as a catalogue file."""

    source: str
    title: str
    mag_limit: float
    magnitude: str
    step_s: float
    epochs: int
    selection: object  # kinds.availability.CatalogSelection
    csv_text: str = internal()

    def line(self) -> str:
        """The text output's line: how many stars, from what, and how well they cover."""
        s = self.selection
        left_out = (
            ""
            if s.max_wrong_lock_fraction is None
            else f"; {len(s.excluded)} left out for a wrong-lock chance over "
            f"{s.max_wrong_lock_fraction:g}"
        )
        return (
            f"catalogue: {s.n_stars} stars selected from {self.source} for the orbit "
            f"(three separated stars {100 * s.coverage:.4g} % of the time, longest gap "
            f"{s.longest_gap_s:g} s, {s.mean_available:.1f} available on average{left_out})"
        )


@dataclass(frozen=True)
class StarGaps:
    """Updates with no star available at their selection time (nominal attitude), which
    the runs skip (propagation only): how many, in how many gaps, the longest (its length,
    the updates times the update interval, and its start: the selection time of its first
    update) and ``environment.max_star_gap``; ``warning`` the line a run shows."""

    updates_without_star: int
    updates: int
    gaps: int
    longest_gap_s: float
    longest_gap_start_s: float
    longest_gap_start_utc: str
    max_star_gap_s: float
    warning: str


@dataclass(frozen=True)
class Curve:
    """Figure 3-2's data: the RSS error and cumulative measure at the decimated times of up
    to PLOT_RUNS good runs (arcsec), and sqrt(trace P_att) after each update of every good
    run."""

    t_s: object
    rss_arcsec: object
    cumulative_arcsec: object
    update_t_s: object
    sqrt_trace_arcsec: object
    runs_shown: int
    runs_ok: int


@dataclass
class SimulationResult(Result):
    kind = "simulation"

    format: str
    title: str
    study: str
    runs: int
    seed: int
    failed: int
    failures: list[Failure]
    duration_s: float
    update_interval_s: float
    steady_state_window_s: float
    orbit: str
    catalog: str
    metrics: Metrics
    requirements: Requirements
    acquisition: Acquisitions
    overrides: list[str]
    calibration: list[CalibrationState] | None = optional()
    # how Q, R and P0 were set (analyses.filter_tuning.FilterTuning), and where the truth
    # lies far outside them (filter_tuning.findings)
    filter_tuning: object = optional()
    filter_warnings: list[str] = dataclasses.field(default_factory=list)
    catalog_selection: OnboardCatalog | None = optional()
    star_gaps: StarGaps | None = optional()
    frames: Frames | None = optional()
    curve: Curve = internal()

    def summary(self) -> dict:
        m = self.metrics
        out = {
            "steady_state_rss_arcsec": m.steady_state_rss_arcsec,
            "time_to_threshold_s": m.time_to_threshold_s,
            "final_bias_error_deg_per_hr": m.final_bias_error_deg_per_hr,
            "runs": self.runs,
            "failed": self.failed,
            "requirements_met": self.requirements.met,
            **tuning_summary(self),
        }
        return out | extra_summary(self.catalog_selection, self.star_gaps)

    def figures(self) -> dict:
        from pads_models.render import simulation as render

        return {"figure_3_2.png": render.figure_3_2(self)}

    def saved_figures(self) -> dict:
        """A saved run keeps its tables; Figure 3-2 is drawn on demand (``pads plot``,
        ``result.figure()``, and ``pads report`` from the stored tables): matplotlib and the
        drawing were a third of a saved 200-run simulation (benchmarks/RESULTS-startup.md)."""
        return {}

    def text(self, fmt: str = "table") -> str:
        from pads_models.render import simulation as render

        return render.text(self)


def extra_summary(chosen: OnboardCatalog | None, gaps: StarGaps | None) -> dict:
    """What a run's manifest records of a chosen catalogue and of the updates without a
    star, when there are (mappings: a sweep's table shows the scalars only)."""
    out = {}
    if chosen is not None:
        s = chosen.selection
        out["catalog_selection"] = {
            "from": chosen.source,
            "stars": s.n_stars,
            "coverage": s.coverage,
            "ids": [x.id for x in s.stars],
        }
    if gaps is not None:
        out["star_gaps"] = {
            "updates_without_star": gaps.updates_without_star,
            "gaps": gaps.gaps,
            "longest_gap_s": gaps.longest_gap_s,
            "warning": gaps.warning,
        }
    return out


def write_selected_catalog(chosen: OnboardCatalog | None, sink) -> None:
    """``selected_catalog.csv`` in a run that stores files, for a chosen catalogue."""
    if chosen is not None and sink is not None and getattr(sink, "stores_files", False):
        sink.path("selected_catalog.csv").write_text(chosen.csv_text)


# --------------------------------------------------------------------------- the plan


class Plan:
    """Everything a validated study needs before running: the library configuration, the
    environment every run shares, the seeds and the chunks of runs."""

    def __init__(
        self,
        study: Study,
        workers: int = 1,
        tables_in_memory: bool = False,
        memory_check: bool = True,
    ):
        from pads_models.analyses import filter_tuning

        m = study.model
        self.study = study
        self.config = m.simulation_config()
        self.tuning = m.filter_tuning()
        self.findings = filter_tuning.findings(self.config, self.tuning)
        self.metrics = m.metrics.config()

        def memory():  # a covariance analysis checks its own needs
            check_memory(self.config, m.run, workers, tables_in_memory)

        setting = study.simulation_setting(self.config, memory if memory_check else None)
        self.sky, self.env, self.availability = setting.sky, setting.env, setting.availability
        self.catalog_selection, self.star_gaps = setting.catalog_selection, setting.star_gaps
        self.epoch = self.sky.epoch
        run = m.run
        self.seed, self.runs = run.seed, run.runs
        self.series_runs = series_runs(run)  # the first runs go to the MCAP file
        self.chunks = [
            (
                self.config,
                self.metrics,
                self.env,
                run.seed,
                i,
                min(run.chunk_runs, run.runs - i),
                run.segment,
                list(range(max(0, min(run.chunk_runs, self.series_runs - i)))),
            )
            for i in range(0, run.runs, run.chunk_runs)
        ]

    @property
    def seeds(self) -> list:
        """Every run's seed: ``SeedSequence(seed).spawn(runs)``."""
        return run_seeds(self.seed, 0, self.runs)


def tuning_summary(result) -> dict:
    """What a run's manifest records of its filter tuning: the tuning (derived, study or
    report) and the warnings (``filter_tuning.findings``)."""
    tuning = result.filter_tuning
    return {
        "tuning": None if tuning is None else tuning.tuning,
        "filter_warnings": list(result.filter_warnings),
    }


def warn(plan) -> None:
    """Each finding of the plan (a truth far outside the filter's prior or noise) on stderr,
    before the work."""
    from pads_models import notices

    for line in plan.findings:
        notices.notify(f"warning: {line}")


def series_runs(run) -> int:
    """How many runs (the first ones) the MCAP time series holds: ``run.timeseries_runs``,
    ``all`` meaning every run."""
    return run.runs if run.timeseries_runs == "all" else min(run.timeseries_runs, run.runs)


def true_tracker_mount(tracker):
    """The tracker mount of the truth (the simulation's C_tracker_from_pads_true): the
    nominal mount turned by the uncalibrated misalignment, (3, 3)."""
    import numpy as np

    from pads_models.ground.rotations import skew

    return (np.eye(3) - skew(np.asarray(tracker.misalignment_rad, dtype=float))) @ np.asarray(
        tracker.C_tracker_from_pads, dtype=float
    )


# What a batch needs (bytes), fitted to peaks measured from 1 h to 30 days and 1 to 10^4 runs
# (benchmarks/memory.py, benchmarks/RESULTS-memory.md); the time, to chunk timings
# the process with its imports, on the safe side: a 1-run batch peaked at 254 MiB when it
# imported numba and scipy, and at 111 MiB saved (71 MiB unsaved) since they are not
BASE_BYTES = 270 * 2**20
WORKER_BYTES = 40 * 2**20  # a forked pool worker's own pages
RUN_BYTES = 5 * 2**10  # per run kept: a dozen numbers, the writers' share
UPDATE_BYTES = 16  # per run and update kept: RSS error and sqrt(trace) after it
STEP_BYTES = 200  # per run and Level-1 step of the interval being simulated
SEGMENT_UPDATE_BYTES = 1000  # per run and update of a segment held: arrays, table rows
DECIMATED_BYTES = 200  # per run and decimated step of a segment held
ENVIRONMENT_STEP_BYTES = 48  # per Level-1 step of a segment: its times and attitude
KEPT_UPDATE_BYTES = 320  # per run and update of a chunk kept for its metrics
REPEAT = 1.75  # a later segment or chunk: the earlier's pages stay mapped
UPDATE_ROW_BYTES = 550  # a row of the updates table held in memory (no database)
RUN_ROW_BYTES = 2 * 2**10  # a row of the runs table held in memory
MEMORY_SAFETY = 1.25  # the estimate: the fitted needs times this, plus the process
SECONDS_PER_RUN_HOUR = 0.0045  # a core to itself, per run-hour of a chunk
SECONDS_PER_CHUNK_HOUR = 0.03  # and per chunk-hour: what its runs share
SECONDS_START = 3.0  # the environment, the figure, the files
SECONDS_ANNOUNCED = 120.0  # a batch expected to take longer says so before it starts


@dataclass(frozen=True)
class Estimate:
    """What a batch is expected to need before it runs: its peak memory (this process and
    its workers, bytes: the refusal judges it) and wall time (s), and its run-hours."""

    memory_bytes: int
    seconds: float
    run_hours: float


def estimate(study: Study, workers: int = 1, tables_in_memory: bool = False) -> Estimate:
    """The Estimate of a validated simulation study (``tables_in_memory``: no database, the
    tables kept in memory) on ``workers`` local workers."""
    m = study.model
    config = m.simulation_config()
    return Estimate(
        memory_needed_bytes(config, m.run, workers, tables_in_memory),
        seconds_needed(config, m.run, workers),
        m.run.runs * config.duration_s / 3600.0,
    )


def memory_parts(config, run, workers: int, tables_in_memory: bool = False) -> dict:
    """What a batch holds at its peak beyond the process itself, by part (bytes): per run,
    the batch statistics (a dozen numbers, and per update the RSS error and sqrt(trace) for
    the means and percentiles), or the tables too without a database; the Figure 3-2
    sample; the chunks being simulated (an interval's Level-1 arrays, a segment's history
    and attitude, the updates its metrics keep), in this process (``chunk_threads`` at a
    time, with the segments they finished waiting, two each) or in each pool worker, with
    the workers' results (a chunk's parts) waiting in both; the MCAP writer
    (``timeseries.writer_memory_bytes``)."""
    from pads_models.analyses.simulation import segment_updates
    from pads_models.execution import chunk_threads
    from pads_models.kinds.timeseries import writer_memory_bytes

    n_upd, n_per = config.n_updates, config.steps_per_update
    n_dec = n_upd * -(-n_per // config.decimation_steps)
    seg = segment_updates(config, run.segment)
    chunk = min(run.chunk_runs, run.runs)
    n_chunks = -(-run.runs // run.chunk_runs)
    pooled = workers > 1 and n_chunks > 1
    threads = 1 if pooled else chunk_threads(n_chunks)
    repeat = REPEAT if n_upd > seg or n_chunks > (workers if pooled else threads) else 1.0
    working = (
        repeat
        * (
            chunk
            * (
                n_per * STEP_BYTES
                + seg * SEGMENT_UPDATE_BYTES
                + seg * n_dec // n_upd * DECIMATED_BYTES
            )
            + seg * n_per * ENVIRONMENT_STEP_BYTES
        )
        + chunk * n_upd * KEPT_UPDATE_BYTES
    )
    result = chunk * n_upd * UPDATE_ROW_BYTES if pooled else 0
    return {
        "runs": run.runs * (RUN_BYTES + n_upd * UPDATE_BYTES),
        "tables": run.runs * (RUN_ROW_BYTES + n_upd * UPDATE_ROW_BYTES) if tables_in_memory else 0,
        "figure": min(PLOT_RUNS, run.runs) * min(n_dec, PLOT_POINTS) * 8,
        "chunks": int(
            workers * (WORKER_BYTES + working + result) + 2 * workers * result
            if pooled
            else threads * working + (threads - 1) * 2 * chunk * seg * UPDATE_ROW_BYTES
        ),
        "series": writer_memory_bytes(series_runs(run), n_dec, n_upd),
    }


def memory_needed_bytes(config, run, workers: int, tables_in_memory: bool = False) -> int:
    """The estimate of a batch's peak memory, the process and its workers: the process and
    ``memory_parts`` with a safety margin."""
    return int(
        BASE_BYTES
        + MEMORY_SAFETY * sum(memory_parts(config, run, workers, tables_in_memory).values())
    )


def seconds_needed(config, run, workers: int) -> float:
    """The expected wall time of a batch: its run-hours at the measured marginal cost and
    per chunk its hours at what a chunk's runs share, over the workers that have chunks (in
    this process, over the chunks it computes at once, ``chunk_threads``), slowed by the
    machine's load (the 1-minute load average per core, when above 1), and the start."""
    from pads_models.execution import chunk_threads

    hours = config.duration_s / 3600.0
    n_chunks = -(-run.runs // run.chunk_runs)
    busy = (
        max(1.0, os.getloadavg()[0] / (os.cpu_count() or 1)) if hasattr(os, "getloadavg") else 1.0
    )
    lanes = min(workers, n_chunks) if workers > 1 else chunk_threads(n_chunks)
    return SECONDS_START + busy * (
        run.runs * hours * SECONDS_PER_RUN_HOUR + n_chunks * hours * SECONDS_PER_CHUNK_HOUR
    ) / max(lanes, 1)


def check_memory(config, run, workers: int, tables_in_memory: bool = False) -> None:
    """Refuse, up front and with the estimate, a batch that would not fit in memory."""
    need = memory_needed_bytes(config, run, workers, tables_in_memory)
    available = available_memory_bytes()
    if available is not None and need > MEMORY_FRACTION * available:
        raise PadsError(
            f"run.runs = {run.runs}, run.duration = {span(config.duration_s)}: the batch "
            f"needs about {need / 2**30:.1f} GiB (estimate), more than "
            f"{MEMORY_FRACTION:.0%} of the {available / 2**30:.1f} GiB available now (fewer "
            "runs or a shorter run.duration; a shorter run.segment, smaller run.chunk_runs, "
            "fewer --workers"
            + (" or a --db to keep the tables on disk)" if tables_in_memory else ")")
        )


def announce_time(config, run, workers: int) -> None:
    """Say, before it starts, how long a batch expected to take over SECONDS_ANNOUNCED will."""
    from pads_models import notices

    seconds = seconds_needed(config, run, workers)
    if seconds > SECONDS_ANNOUNCED:
        notices.notify(
            f"simulating {run.runs} run{'s' * (run.runs != 1)} of "
            f"{span(config.duration_s)} on {workers} worker"
            f"{'s' * (workers != 1)}: about {span(seconds)} (estimate)"
        )


def span(seconds: float) -> str:
    """A time for a person: 40 s, 25 min, 5.2 h, 30 d."""
    units = (("d", 86400.0), ("h", 3600.0), ("min", 60.0), ("s", 1.0))
    unit, size = next(((u, z) for u, z in units if seconds / z >= 2), units[-1])
    value = seconds / size
    return f"{value:.0f} {unit}" if value >= 10 else f"{value:.1f} {unit}"


def available_memory_bytes() -> int | None:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


# --------------------------------------------------------------------------- one chunk


METRIC_FIELDS = (
    "t_s",
    "error_post_rad",
    "sigma_rad",
    "nees",
    "nis",
    "measured",
    "acquisition",
    "gated",
    "acquisition_time_s",
    "gimbal_search",
    "filter_reset",
    "fields_searched",
)  # of the updates: what the per-run metrics read


def run_chunk(task) -> list[dict]:
    """One chunk of Monte Carlo runs (picklable, for worker processes): all its parts
    (``chunk_parts``)."""
    return list(chunk_parts(task))


def chunk_parts(task) -> Iterator[dict]:
    """One chunk of Monte Carlo runs, a time segment (``run.segment``) at a time: per
    segment a part with its rows of the ``updates`` table and, for the runs that go to the
    MCAP file, their time series of the segment; the last part also has the per-run
    metrics, the rows of the ``runs`` table, the Figure 3-2 curves (at ``plot_stride``)
    and the calibration states.  What is held between segments is what the metrics need:
    a dozen numbers per run and update, and the errors of the steady-state window."""
    import numpy as np

    from pads_models.analyses import acquisition, performance
    from pads_models.analyses import simulation as sim

    config, metrics, env, seed, first, count, segment_s, keep = task
    seeds = run_seeds(seed, first, count)
    t_all = decimated_times(config)
    stride = plot_stride(len(t_all))
    per_step = performance.StepMetrics(float(t_all[-1]), metrics)
    curve = performance.CumulativeMeasure(
        metrics.cumulative_power, metrics.cumulative_start_s, metrics.cumulative_form
    )
    kept, e_shown, j_shown = [], [], []
    u0 = d0 = 0
    for res in sim.simulate_segments(config, env, seeds, segment_s):
        t = np.array(res.steps["t_s"][0])
        e = np.linalg.norm(res.steps["error_rad"], axis=-1)
        per_step.add(t, e)
        e_arcsec = e * ARCSEC_PER_RAD
        measure = curve.add(t, e_arcsec)
        shown = (d0 + np.arange(len(t))) % stride == 0
        e_shown.append(e_arcsec[:, shown].astype(np.float32))
        j_shown.append(measure[:, shown].astype(np.float32))
        kept.append({k: res.updates[k] for k in METRIC_FIELDS})
        bias = res.updates["bias_error_rad_per_s"]
        part = {
            "updates_table": updates_columns(res.updates, first, env.star_ids, env.sky_ids, u0),
            "series": [
                (
                    first + j,
                    {k: np.array(v[j]) for k, v in res.steps.items()},
                    {k: np.array(v[j]) for k, v in res.updates.items()},
                )
                for j in keep
            ],
        }
        u0 += res.updates["t_s"].shape[1]
        d0 += len(t)
        res.steps = res.updates = None  # not held while the next segment runs
        yield part
    updates = {k: np.concatenate([u[k] for u in kept], 1) for k in METRIC_FIELDS}
    updates["bias_error_rad_per_s"] = bias  # of the last segment
    per_run = performance.update_metrics(updates, metrics, per_step.metrics())
    per_run.update(acquisition.run_counts(updates))
    yield {
        "updates_table": None,
        "series": [],
        "t_s": t_all[::stride],
        "update_t_s": updates["t_s"][0],
        "per_run": per_run,
        "failure": res.failure,
        "failed_at_s": res.failed_at_s,
        "e_arcsec": np.concatenate(e_shown, 1),
        "cumulative_arcsec": np.concatenate(j_shown, 1),
        "runs_table": runs_columns(res, per_run, first, config, seeds),
        "calibration": None
        if not res.calibration or not res.calibration["names"]
        else {
            "names": res.calibration["names"],
            "error": res.calibration["error"][:, -1],
            "sigma": res.calibration["sigma"][:, -1],
        },
    }


def decimated_times(config) -> np.ndarray:
    """The times of the decimated steps of a run (every ``run.decimation`` within each update
    interval, from its start): the bits of the simulation's own."""
    import numpy as np

    n_per = config.steps_per_update
    k = (
        np.arange(config.n_updates)[:, None] * n_per
        + np.arange(0, n_per, config.decimation_steps)[None, :]
    ).ravel()
    return k * config.level1_s


def plot_stride(n_times: int) -> int:
    """Every how many decimated steps Figure 3-2's curves keep one: at most PLOT_POINTS."""
    return -(-n_times // PLOT_POINTS)


def run_seeds(seed: int, first: int, count: int) -> list:
    """The seeds of runs first .. first + count - 1: the children of ``SeedSequence(seed)``
    that ``spawn`` would give them, made where the chunk runs (no list of every run's seed
    is kept or sent)."""
    import numpy as np

    return [np.random.SeedSequence(seed, spawn_key=(first + j,)) for j in range(count)]


def updates_columns(
    u: dict, first: int, star_ids: tuple, sky_ids: tuple = (), first_update: int = 0
) -> dict:
    """The ``updates`` table rows of a chunk (of its updates from ``first_update`` on): one
    per run and update (arcsec, deg/hr), with the acquisition: the star selected, the
    outcome, its time, fields and rasters, the sky star of a wrong-star lock, and the
    residual test's rejections with their NIS."""
    import numpy as np

    from pads_models.analyses.acquisition import OUTCOMES

    n_runs, n_upd = u["t_s"].shape

    def flat(a):
        return a.reshape(n_runs * n_upd, *a.shape[2:])

    err, pre = flat(u["error_post_rad"]) * ARCSEC_PER_RAD, flat(u["error_pre_rad"]) * ARCSEC_PER_RAD
    sig = flat(u["sigma_rad"]) * ARCSEC_PER_RAD
    bias = flat(u["bias_error_rad_per_s"]) / RAD_PER_S_PER_DEG_PER_HR
    res = flat(u["residual_rad"]) * ARCSEC_PER_RAD
    star = flat(u["star"])
    ids = np.asarray(star_ids, dtype=object) if star_ids else None
    columns = {
        "run": first + np.repeat(np.arange(n_runs), n_upd),
        "update": np.tile(first_update + np.arange(n_upd), n_runs),
        "t_s": flat(u["t_s"]),
    }
    for i, axis in enumerate("xyz"):
        columns[f"error_{axis}_arcsec"] = err[:, i]
    columns["error_rss_arcsec"] = np.linalg.norm(err, axis=-1)
    columns["error_pre_rss_arcsec"] = np.linalg.norm(pre, axis=-1)
    for i, axis in enumerate("xyz"):
        columns[f"sigma_{axis}_arcsec"] = sig[:, i]
    columns["sqrt_trace_arcsec"] = np.linalg.norm(sig, axis=-1)
    for i, axis in enumerate("xyz"):
        columns[f"bias_error_{axis}_deg_per_hr"] = bias[:, i]
    columns["residual_1_arcsec"], columns["residual_2_arcsec"] = res[:, 0], res[:, 1]
    columns["nis"], columns["nees"] = flat(u["nis"]), flat(u["nees"])
    columns["star"] = star
    columns["star_id"] = [None if s < 0 or ids is None else str(ids[s]) for s in star]
    columns["measured"] = flat(u["measured"])
    columns["outer_deg"] = np.degrees(flat(u["eps_o_rad"]))
    columns["inner_deg"] = np.degrees(flat(u["eps_i_rad"]))
    selected = flat(u["selected_star"])
    columns["selected_star_id"] = [None if s < 0 or ids is None else str(ids[s]) for s in selected]
    columns["acquisition"] = [OUTCOMES[o] for o in flat(u["acquisition"])]
    columns["acquisition_time_s"] = flat(u["acquisition_time_s"])
    columns["fields_searched"] = flat(u["fields_searched"]).astype(np.int64)
    columns["rasters"] = flat(u["rasters"]).astype(np.int64)
    columns["gimbal_search"] = flat(u["gimbal_search"])
    columns["locked_star_id"] = [
        None if k < 0 else str(sky_ids[k]) if sky_ids else str(k)
        for k in flat(u["locked_sky_star"])
    ]
    columns["gated"] = flat(u["gated"])
    columns["rejected_nis"] = flat(u["rejected_nis"])
    columns["filter_reset"] = flat(u["filter_reset"])
    return columns


def runs_columns(res, per_run: dict, first: int, config, seeds) -> dict:
    """The ``runs`` table rows of a chunk: status, per-run metrics and every draw."""
    import numpy as np

    n = len(res.failure)
    return {
        "run": first + np.arange(n),
        "seed": [int(s.entropy) for s in seeds],
        "spawn_key": [int(s.spawn_key[-1]) for s in seeds],
        "status": ["failed" if f else "ok" for f in res.failure],
        "failure": list(res.failure),
        "failed_at_s": res.failed_at_s,
        "steady_state_rss_arcsec": per_run["steady_state_rss_rad"] * ARCSEC_PER_RAD,
        "time_to_threshold_s": per_run["time_to_threshold_s"],
        "final_rss_arcsec": per_run["final_rss_rad"] * ARCSEC_PER_RAD,
        "final_bias_error_deg_per_hr": per_run["final_bias_error_rad_per_s"]
        / RAD_PER_S_PER_DEG_PER_HR,
        "cumulative_measure_arcsec": per_run["cumulative_measure_rad"] * ARCSEC_PER_RAD,
        "nees_mean": per_run["nees_mean"],
        "nis_mean": per_run["nis_mean"],
        "n_measurements": per_run["n_measurements"],
        "wrong_star_locks": per_run["n_wrong_star_locks"],
        "wrong_star_rejected": per_run["n_wrong_star_rejected"],
        "missed_acquisitions": per_run["n_missed"],
        "rejected_measurements": per_run["n_target_rejected"] + per_run["n_wrong_star_rejected"],
        "skipped_updates": per_run["n_skipped"],
        "gimbal_searches": per_run["n_gimbal_searches"],
        "filter_resets": per_run["n_filter_resets"],
        "acquisition_time_max_s": per_run["acquisition_time_max_s"],
        **res.dispersions.table(),
    }


# --------------------------------------------------------------------------- the batch


SUMMARY_KEYS = (
    "time_to_threshold_s",
    "steady_state_rss_rad",
    "final_rss_rad",
    "final_bias_error_rad_per_s",
    "cumulative_measure_rad",
    "nees_mean",
    "nis_mean",
    "n_measurements",
    "rss_after_update_rad",
    "sqrt_trace_rad",
    "n_nees_late",
    "n_nis_late",
    "n_acquisitions",
    "n_target_locks",
    "n_wrong_star_locks",
    "n_wrong_star_rejected",
    "n_wrong_star_accepted",
    "n_target_rejected",
    "n_missed",
    "n_skipped",
    "n_gimbal_searches",
    "n_filter_resets",
    "fields_searched_max",
    "acquisition_time_sum_s",
    "acquisition_time_max_s",
)


def run(study: Study, sink=None, *, execution=None, progress=None) -> SimulationResult:
    """Run the Monte Carlo batch of a validated simulation study into ``sink``."""
    import numpy as np

    from pads_models.execution import IN_PROCESS

    execution = execution or IN_PROCESS
    in_memory = sink is not None and not getattr(sink, "stores_files", False)
    plan = Plan(study, execution.workers, tables_in_memory=in_memory)
    warn(plan)
    if execution.map is None and execution.executor == "local":
        announce_time(plan.config, study.model.run, execution.workers)
    from pads_models import jit
    from pads_models.flight import gyro_reference
    from pads_models.hardware import gyro, vehicle

    jit.announce(
        "the simulation kernels",
        [gyro._pulse_kernel, vehicle._truth_kernel, gyro_reference._propagate_kernel],
    )

    m = study.model
    updates = runs_table = mcap = None
    per_run = {k: [] for k in SUMMARY_KEYS}
    failure, failed_at, e_sample, j_sample = [], [], [], []
    calibration = []
    shown = done = 0
    t_s = update_t_s = None
    try:
        for part in _parts(plan, execution):
            if updates is None and sink is not None:  # the first part came: write from here
                updates = sink.table_writer(
                    "updates",
                    strings=("star_id", "selected_star_id", "acquisition", "locked_star_id"),
                )
                runs_table = sink.table_writer("runs", strings=("status", "failure"))
                if plan.series_runs and getattr(sink, "stores_files", False):
                    from pads_models.kinds.timeseries import TimeseriesWriter

                    mcap = TimeseriesWriter(
                        sink.path("timeseries.mcap"),
                        _unix_ns(plan.epoch),
                        plan.series_runs,
                        m.title,
                        true_tracker_mount(plan.config.tracker),
                    )
            if updates is not None and part["updates_table"] is not None:
                updates.append(part["updates_table"])
            if mcap is not None:
                for j, steps_run, updates_run in part["series"]:
                    mcap.add_run(j, steps_run, updates_run)
            if "per_run" not in part:  # a segment: the chunk goes on
                continue
            for k in SUMMARY_KEYS:
                per_run[k].append(part["per_run"][k])
            if part.get("calibration") is not None:
                calibration.append(part["calibration"])
            failure += part["failure"]
            failed_at.append(part["failed_at_s"])
            t_s, update_t_s = part["t_s"], part["update_t_s"]
            ok = np.array([not f for f in part["failure"]], bool)
            if shown < PLOT_RUNS and ok.any():
                take = np.flatnonzero(ok)[: PLOT_RUNS - shown]
                e_sample.append(part["e_arcsec"][take])
                j_sample.append(part["cumulative_arcsec"][take])
                shown += len(take)
            if runs_table is not None:
                runs_table.append(part["runs_table"])
            done += 1
            if progress:
                progress(done, len(plan.chunks))
    finally:
        if mcap is not None:
            mcap.close()
    arrays = {k: np.concatenate(v) for k, v in per_run.items()}
    result = build_result(
        study,
        plan,
        arrays,
        failure,
        np.concatenate(failed_at),
        t_s,
        update_t_s,
        e_sample,
        j_sample,
        calibration,
    )
    if sink is not None and getattr(sink, "stores_files", False):
        from pads_models.results import save_figures

        save_figures(result.saved_figures(), sink)
    write_selected_catalog(plan.catalog_selection, sink)
    return result


def _parts(plan: Plan, execution) -> Iterator[dict]:
    """The parts of every chunk (``chunk_parts``), in order: streamed a segment at a time
    in this process (two chunks at a time on two processors), a chunk's parts at a time from
    other processes."""
    from pads_models.execution import chunk_threads, imap_chunks, in_process, stream_chunks

    if in_process(execution, len(plan.chunks)):
        yield from stream_chunks(chunk_parts, plan.chunks, chunk_threads(len(plan.chunks)))
        return
    for parts in imap_chunks(run_chunk, plan.chunks, execution):
        yield from parts


def _unix_ns(epoch) -> int:
    return int(round((epoch.jd_utc - 2440587.5) * 86400.0 * 1e9))


def build_result(
    study: Study,
    plan: Plan,
    per_run: dict,
    failure: list[str],
    failed_at,
    t_s,
    update_t_s,
    e_sample,
    j_sample,
    calibration=None,
) -> SimulationResult:
    import numpy as np

    from pads_models.analyses import performance

    ok = np.array([not f for f in failure], bool)
    strapdown = plan.config.tracker.is_strapdown
    s = performance.summary(update_t_s, per_run, ok, plan.metrics, 3 if strapdown else 2)
    metrics = Metrics(
        **{
            **s,
            "nees_bounds_95": _pair(s["nees_bounds_95"]),
            "nis_bounds_95": _pair(s["nis_bounds_95"]),
        }
    )
    m = study.model
    per_axis = m.metrics.attitude_requirement * ARCSEC_PER_RAD
    rss_limit = per_axis * 3**0.5
    bias_limit = m.metrics.bias_requirement / RAD_PER_S_PER_DEG_PER_HR

    def met(value, limit):
        return None if value is None else value <= limit

    empty = np.zeros((0, len(t_s)), np.float32)
    curve = Curve(
        t_s,
        np.concatenate(e_sample) if e_sample else empty,
        np.concatenate(j_sample) if j_sample else empty,
        update_t_s,
        per_run["sqrt_trace_rad"][ok] * ARCSEC_PER_RAD,
        sum(len(x) for x in e_sample),
        int(ok.sum()),
    )
    return SimulationResult(
        format=FORMAT,
        title=m.title,
        study=study.name,
        runs=m.run.runs,
        seed=m.run.seed,
        failed=int((~ok).sum()),
        failures=[Failure(i, f, float(failed_at[i])) for i, f in enumerate(failure) if f],
        duration_s=plan.config.duration_s,
        update_interval_s=plan.config.update_interval_s,
        steady_state_window_s=plan.metrics.steady_state_window_s,
        orbit=m.environment.orbit.type,
        catalog=plan.sky.catalog_label,
        metrics=metrics,
        requirements=Requirements(
            per_axis,
            rss_limit,
            bias_limit,
            met(metrics.steady_state_rss_arcsec, rss_limit),
            met(metrics.final_bias_error_deg_per_hr, bias_limit),
        ),
        acquisition=_acquisitions(per_run, plan),
        overrides=list(study.overrides),
        curve=curve,
        calibration=_calibration(calibration, ok) if calibration else None,
        filter_tuning=plan.tuning,
        filter_warnings=list(plan.findings),
        catalog_selection=plan.catalog_selection,
        star_gaps=plan.star_gaps,
        frames=_frames(plan.env.frame_stars) if strapdown else None,
    )


def _frames(frame_stars) -> Frames:
    n = (frame_stars >= 0).sum(axis=1)
    valid = n > 0
    return Frames(
        int(valid.sum()), float(n[valid].mean()) if valid.any() else None, int((~valid).sum())
    )


def _acquisitions(per_run: dict, plan: Plan) -> Acquisitions:
    """The batch's acquisition counts (every run, up to its failure)."""
    import numpy as np

    def total(key):
        return int(np.sum(per_run[key]))

    n = total("n_acquisitions")
    worst = float(np.nanmax(per_run["acquisition_time_max_s"], initial=-np.inf))
    return Acquisitions(
        sky=plan.env.sky_label,
        residual_gate_nis=plan.config.filter.residual_gate_nis,
        acquisitions=n,
        target_locks=total("n_target_locks"),
        wrong_star_locks=total("n_wrong_star_locks"),
        wrong_star_rejected=total("n_wrong_star_rejected"),
        wrong_star_accepted=total("n_wrong_star_accepted"),
        target_rejected=total("n_target_rejected"),
        missed=total("n_missed"),
        skipped_updates=total("n_skipped"),
        gimbal_searches=total("n_gimbal_searches"),
        filter_resets=total("n_filter_resets"),
        fields_searched_max=int(np.max(per_run["fields_searched_max"], initial=0)),
        acquisition_time_mean_s=float(np.sum(per_run["acquisition_time_sum_s"]) / n) if n else None,
        acquisition_time_max_s=worst if np.isfinite(worst) else None,
    )


def _calibration(parts: list, ok) -> list:
    """The estimated calibration states after the last update (CalibrationState)."""
    import numpy as np

    from pads_models import sources

    error = np.concatenate([p["error"] for p in parts])[ok]
    sigma = np.concatenate([p["sigma"] for p in parts])[ok]
    out = []
    for i, (source, field, *index) in enumerate(parts[0]["names"]):
        ppm = sources.by_name(source).state_unit == "ppm"
        scale = 1e6 if ppm else ARCSEC_PER_RAD
        if source.startswith("gyro_"):
            component = f"gyro {index[0] + 1}" + ("" if ppm else f" e{index[1] + 1}")
        else:
            component = f"{field}[{index[0]}]"
        out.append(
            CalibrationState(
                source,
                component,
                "ppm" if ppm else "arcsec",
                float(np.sqrt(np.mean(error[:, i] ** 2)) * scale) if len(error) else float("nan"),
                float(np.mean(sigma[:, i]) * scale) if len(sigma) else float("nan"),
            )
        )
    return out


def _pair(bounds):
    return None if bounds is None else list(bounds)


# --------------------------------------------------------------------------- stored runs


def overlay(ax, entries: list) -> str:
    """Stored runs overlaid (``Kind.overlay_figure``): the Figure 3-2 curves, the mean RSS
    error and sqrt(trace) after each update."""
    import numpy as np

    from pads_models.render.overlay import axes, label, table

    for i, e in enumerate(entries):
        names = ["t_s", "error_rss_arcsec", "sqrt_trace_arcsec"]
        u = table(e, "updates", names)
        t, err, sig = (np.asarray(u[k], float) for k in names)
        times = np.unique(t)
        ax.plot(
            times / 60,
            [np.nanmean(err[t == x]) for x in times],
            color=f"C{i % 10}",
            marker=".",
            label=f"{label(e)}: RSS error",
        )
        ax.plot(
            times / 60,
            [np.nanmean(sig[t == x]) for x in times],
            color=f"C{i % 10}",
            ls="--",
            label="sqrt(trace P_att)",
        )
    return axes(ax, "time (min)", "arcsec", "Figure 3-2 curves", "log")


def requirement_rows(result: dict) -> list[list]:
    """[requirement, value, limit, verdict] rows of a stored result (``pads report``)."""
    req, metrics = result.get("requirements"), result.get("metrics") or {}
    if not isinstance(req, dict):
        return []
    return [
        [
            "steady-state RSS error (arcsec)",
            metrics.get("steady_state_rss_arcsec"),
            req.get("attitude_rss_arcsec"),
            req.get("attitude_met"),
        ],
        [
            "final bias-estimate error (deg/hr)",
            metrics.get("final_bias_error_deg_per_hr"),
            req.get("bias_deg_per_hr"),
            req.get("bias_met"),
        ],
    ]


RESULT = SimulationResult
