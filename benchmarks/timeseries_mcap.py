#!/usr/bin/env python3
"""MCAP time series cost (issues 14 and 18): size per run-hour, writing time per run-hour,
the writer's peak memory, the file's time order (log times out of order in file order, and
how many chunks a player decompresses for one moment), what ``run.timeseries_runs: all``
adds to a saved simulation at 10 s decimation (goal: under 20 %).

Usage: .venv/bin/python benchmarks/timeseries_mcap.py [--runs 20] [--repeat 3] [--process]
       [--skip-writer] [--skip-saved]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "studies/simulate/geo_baseline.yaml"


def series(runs: int):
    """The decimated steps and updates of ``runs`` baseline runs (2 h, 10 s decimation)."""
    from pads_models.analyses import simulation as sim
    from pads_models.kinds.simulation import Plan, true_tracker_mount
    from pads_models.study.loader import load_study

    plan = Plan(load_study(BASELINE, "simulation", [f"run.runs={runs}"]))
    res = sim.simulate_batch(plan.config, plan.env, plan.seeds)
    runs_data = [
        ({k: v[j] for k, v in res.steps.items()}, {k: v[j] for k, v in res.updates.items()})
        for j in range(runs)
    ]
    return plan, runs_data, true_tracker_mount(plan.config.tracker)


def write(path: Path, runs_data, mount, compression: str) -> tuple[float, float]:
    """Seconds to write the file: wall clock and CPU time of the process."""
    from pads_models.kinds import timeseries

    t0, c0 = time.perf_counter(), time.process_time()
    w = timeseries.TimeseriesWriter(
        path, 946_728_000 * 10**9, len(runs_data), "bench", mount, compression
    )
    for j, (steps, updates) in enumerate(runs_data):
        w.add_run(j, steps, updates)
    w.close()
    return time.perf_counter() - t0, time.process_time() - c0


def process(variants: list[list[str]], repeat: int) -> list[list[float]]:
    """Seconds of whole ``pads simulate`` processes, per variant of arguments (alternated)."""
    out = [[] for _ in variants]
    with tempfile.TemporaryDirectory() as db:
        for _ in range(repeat):
            for args, times in zip(variants, out, strict=True):
                t0 = time.perf_counter()
                subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "pads_cli",
                        "simulate",
                        str(BASELINE),
                        "--db",
                        db,
                        *args,
                    ],
                    check=True,
                    capture_output=True,
                    cwd=ROOT,
                )
                times.append(time.perf_counter() - t0)
    return out


def saved(runs: int, timeseries_runs: str, db: str) -> tuple[float, float]:
    """Seconds of one saved simulation in this process (Parquet, MCAP, PNG, manifest): wall
    clock and CPU time of the process."""
    from pads_models.runner import run_study
    from pads_models.study.loader import load_study

    study = load_study(
        BASELINE,
        "simulation",
        [f"run.runs={runs}", "run.decimation=10 s", f"run.timeseries_runs={timeseries_runs}"],
    )
    t0, c0 = time.perf_counter(), time.process_time()
    run_study(study, db=db)
    return time.perf_counter() - t0, time.process_time() - c0


def peak_bytes(path: Path, runs_data, mount) -> int:
    """The writer's peak memory (tracemalloc: Python and numpy allocations) while it writes
    ``runs_data`` as the simulation hands them over, one run at a time; the series
    themselves, allocated before, are not counted."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    write(path, runs_data, mount, "zstd")
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    return peak


def held_per_run(runs_data, mount) -> float:
    """Bytes the writer keeps per run until the summary once every record is written: its
    channels, their counts, its entries of the chunk index (one chunk here: 400 short
    runs)."""
    from pads_models.kinds import timeseries

    short = (
        {k: v[:20] for k, v in runs_data[0][0].items()},
        {k: v[:2] for k, v in runs_data[0][1].items()},
    )
    with tempfile.TemporaryDirectory() as d:
        w = timeseries.TimeseriesWriter(Path(d) / "m.mcap", 0, 401, "bench", mount)
        w.add_run(0, *short)
        tracemalloc.start()
        before = tracemalloc.take_snapshot()
        for j in range(1, 401):
            w.add_run(j, *short)
        w._chunks()  # every record written, none held
        after = tracemalloc.take_snapshot()
        tracemalloc.stop()
        w.close()
    return sum(s.size_diff for s in after.compare_to(before, "filename")) / 400


def layout(path: Path) -> dict:
    """The file as a player meets it: messages whose log time is below one before them in
    the file, chunks, the most chunks spanning a moment (what a player decompresses to show
    it; 201 moments), and whether mcap's reader finds every message the summary counts
    (CRCs checked)."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        latest, behind, n = 0, 0, 0
        for _, _, m in reader.iter_messages(log_time_order=False):
            behind += m.log_time < latest
            latest = max(latest, m.log_time)
            n += 1
    spans = [(c.message_start_time, c.message_end_time) for c in summary.chunk_indexes]
    lo, hi = min(a for a, _ in spans), max(b for _, b in spans)
    moments = [lo + (hi - lo) * k // 200 for k in range(201)]
    per_moment = [sum(a <= t <= b for a, b in spans) for t in moments]
    return {
        "messages": n,
        "valid": n == summary.statistics.message_count,
        "out_of_order": behind,
        "chunks": len(spans),
        "chunks_per_moment": max(per_moment),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--process", action="store_true", help="also time whole processes")
    ap.add_argument("--skip-writer", action="store_true")
    ap.add_argument("--skip-saved", action="store_true", help="no saved simulations")
    a = ap.parse_args()
    plan, runs_data, mount = series(a.runs)
    hours = plan.config.duration_s / 3600 * a.runs
    n_t = len(runs_data[0][0]["t_s"])
    print(
        f"{a.runs} runs x {plan.config.duration_s / 3600:g} h, {n_t} steps per run "
        f"(decimation {plan.config.decimation_s:g} s)"
    )
    with tempfile.TemporaryDirectory() as d:
        for comp in () if a.skip_writer else ("zstd", "lz4"):
            path = Path(d) / f"{comp}.mcap"
            times = [write(path, runs_data, mount, comp) for _ in range(a.repeat)]
            med = statistics.median(t for t, _ in times)
            cpu = statistics.median(c for _, c in times)
            print(
                f"writer {comp:5s}: {path.stat().st_size / hours / 1e6:6.3f} MB per run-hour,"
                f" {med / hours * 1e3:6.1f} ms per run-hour (median of {a.repeat}: "
                f"{med:.3f} s for {hours:g} run-hours; CPU time {cpu / hours * 1e3:.1f} ms "
                f"per run-hour, min {min(c for _, c in times) / hours * 1e3:.1f})"
            )
        if not a.skip_writer:
            path = Path(d) / "layout.mcap"
            peak = peak_bytes(path, runs_data, mount)
            lay = layout(path)
            from pads_models.kinds.timeseries import writer_memory_bytes

            estimate = writer_memory_bytes(a.runs, n_t, len(runs_data[0][1]["t_s"]))
            print(
                f"held by the writer per run until the summary: "
                f"{held_per_run(runs_data, mount):,.0f} bytes"
            )
            print(
                f"writer peak memory {peak / 2**20:.1f} MiB (estimate "
                f"{estimate / 2**20:.1f} MiB) for {a.runs} runs "
                f"({path.stat().st_size / 2**20:.1f} MiB file); {lay['messages']:,} messages"
                f" (all read back: {lay['valid']}), {lay['out_of_order']:,} with a log time "
                f"below one before them, {lay['chunks']} chunks, "
                f"at most {lay['chunks_per_moment']} span a moment"
            )
    if a.skip_saved:
        return
    with tempfile.TemporaryDirectory() as db:
        saved(a.runs, "0", db)  # warm: imports, numba cache, matplotlib
        base, full = [], []
        for _ in range(a.repeat):  # alternated, so load drifts hit both
            base.append(saved(a.runs, "0", db))
            full.append(saved(a.runs, "all", db))
    for k, clock in enumerate(("wall clock", "CPU time")):
        bs, fs = [x[k] for x in base], [x[k] for x in full]
        b, f = statistics.median(bs), statistics.median(fs)
        pairs = statistics.median(y / x - 1 for x, y in zip(bs, fs, strict=True))
        print(
            f"saved simulation in process, {a.runs} runs, {clock}: timeseries_runs 0 median "
            f"{b:.3f} s (min {min(bs):.3f}), all median {f:.3f} s (min {min(fs):.3f}): "
            f"+{(f - b) / b * 100:.1f} % (medians), "
            f"+{(min(fs) - min(bs)) / min(bs) * 100:.1f} % (minima), "
            f"+{pairs * 100:.1f} % (median of the {a.repeat} alternated pairs)"
        )
    if a.process:
        common = ["--set", f"run.runs={a.runs}", "--set", "run.decimation=10 s"]
        base, full = process(
            [
                [*common, "--set", "run.timeseries_runs=0"],
                [*common, "--set", "run.timeseries_runs=all"],
            ],
            a.repeat,
        )
        b, f = statistics.median(base), statistics.median(full)
        pairs = statistics.median(y / x - 1 for x, y in zip(base, full, strict=True))
        print(
            f"saved simulation, whole process: timeseries_runs 0 median {b:.3f} s "
            f"(min {min(base):.3f}), all median {f:.3f} s (min {min(full):.3f}): "
            f"+{(f - b) / b * 100:.1f} % (medians), "
            f"+{(min(full) - min(base)) / min(base) * 100:.1f} % (minima), "
            f"+{pairs * 100:.1f} % (median of the {a.repeat} alternated pairs)"
        )


if __name__ == "__main__":
    main()
