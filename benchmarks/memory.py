#!/usr/bin/env python3
"""Peak memory and wall time of a saved Monte Carlo against pads' own estimates (issue 9:
100,000 runs x 2 h under 1 GB; issue 18: durations of 1 h to 30 days, 1 to 10^4 runs).

For each case, a `pads simulate` of the Table 3-6 baseline in a fresh process: the peak
resident set of the largest process (the kernel's ru_maxrss: the client, which holds what
the batch statistics need), the peak of the proportional set size summed over the client
and its workers (PSS: shared pages split between the processes sharing them, so the forked
workers' copy of the imports is not counted twice; sampled every 0.1 s with psutil), and the
wall time; beside them what `pads_models.kinds.simulation.estimate` predicts for the same
study (the memory the refusal judges, and the time announced before a long batch) and the
ratio of estimate to measurement (above 1: the estimate bounds the peak).

A case is RUNS:DURATION[:WORKERS[:KEY=VALUE,...]], e.g. 1:30d, 10000:2h:2,
100:1d:1:run.timeseries_runs=0 (KEY=VALUE are --set overrides; no-save for --no-save), or
cov:DURATION[:N] for `pads covariance --no-save` (with --check-mc N) against
`pads_models.kinds.covariance.memory_needed_bytes`.

Usage: .venv/bin/python benchmarks/memory.py [--case 1:1h 1:1d ...] [--grid]
       PADS_CODE=/path/to/other/checkout ... measures another checkout's code (PYTHONPATH;
       its estimate column is then this checkout's).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time

import psutil

GRID = [
    "1:1h",
    "1:1d",
    "1:10d",
    "1:30d",
    "10:30d",
    "50:10d",
    "100:1d",
    "1000:2h",
    "10000:1h",
    "100:1d:2",
    "1000:2h:2",
    "10000:2h:2",
    "100:1d:1:no-save",
    "10000:2h:1:no-save",
    "1000:2h:1:run.timeseries_runs=all",
    "100:1d:1:run.segment=2h",
    "20:2h:1:run.decimation=0.2s",
    "cov:1h",
    "cov:1d",
    "cov:3d",
    "cov:10d",
    "cov:2h:10000",
]


def peak_memory(argv: list[str], env: dict, cwd: str | None = None) -> tuple[float, float, float]:
    """(peak RSS of the largest process, peak summed PSS of the process tree, both MiB; wall
    seconds) of a command.  The first comes from the kernel (wait4's ru_maxrss: no sampling
    can miss it), the second from sampling every 0.1 s."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        argv, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    top = psutil.Process(proc.pid)
    peak = 0
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        try:
            procs = [top] + top.children(recursive=True)
            peak = max(peak, sum(p.memory_full_info().pss for p in procs))
        except psutil.Error:
            pass
        time.sleep(0.1)
    if os.waitstatus_to_exitcode(status):
        sys.exit(f"{' '.join(argv)} failed: {proc.stderr.read()}")
    return usage.ru_maxrss / 1024, peak / 2**20, time.perf_counter() - t0


def parse(case: str) -> tuple[int, str, int, list[str], bool]:
    runs, duration, *rest = case.split(":")
    workers = int(rest[0]) if rest else 1
    extra = rest[1].split(",") if len(rest) > 1 else []
    no_save = "no-save" in extra
    return int(runs), duration, workers, [e for e in extra if e != "no-save"], no_save


def estimated(runs: int, duration: str, workers: int, sets: list[str], no_save: bool):
    """pads' own estimate for the case (this checkout's code)."""
    from pads_models.kinds.simulation import estimate
    from pads_models.study.loader import load_study

    study = load_study(
        "builtin:simulate/geo_baseline",
        "simulation",
        [f"run.runs={runs}", f"run.duration={duration}", *sets],
    )
    return estimate(study, workers, tables_in_memory=no_save)


def covariance_case(case: str) -> tuple[list[str], float]:
    """The command of a cov:DURATION[:N] case and its memory estimate (bytes)."""
    from pads_models.kinds import covariance
    from pads_models.study.loader import load_study

    _, duration, *mc = case.split(":")
    check_mc = int(mc[0]) if mc else 0
    m = load_study(
        "builtin:simulate/geo_baseline", "simulation", [f"run.duration={duration}"]
    ).model
    config = m.simulation_config()
    argv = ["covariance", "--duration", duration, "--no-save", "--check-mc", str(check_mc)]
    return argv, covariance.memory_needed_bytes(config, m.run, check_mc)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--case", nargs="+", default=["1:1h", "1:1d", "1000:2h"])
    parser.add_argument("--grid", action="store_true", help="every case of GRID")
    args = parser.parse_args()
    env = dict(os.environ)
    code = env.pop("PADS_CODE", None)
    if code:
        env["PYTHONPATH"] = code
    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in open("/proc/cpuinfo")
            if line.startswith("model name")
        ),
        platform.processor(),
    )
    print(
        f"machine: {os.cpu_count()} cores, {cpu}, "
        f"{psutil.virtual_memory().total / 2**30:.0f} GiB; Python {platform.python_version()};"
        f" code: {code or 'this checkout'}"
    )
    print(
        f"{'case':<38} {'max RSS':>8} {'PSS, all':>9} {'estimate':>9} {'est/peak':>8} "
        f"{'wall':>7} {'est. time':>9} {'load':>5}   (MiB, s)"
    )
    for case in GRID if args.grid else args.case:
        load = os.getloadavg()[0]
        with tempfile.TemporaryDirectory() as db:
            if case.startswith("cov:"):
                command, memory = covariance_case(case)
                seconds = float("nan")
            else:
                runs, duration, workers, sets, no_save = parse(case)
                est = estimated(runs, duration, workers, sets, no_save)
                memory, seconds = est.memory_bytes, est.seconds
                command = [
                    "simulate",
                    "--runs",
                    str(runs),
                    "--duration",
                    duration,
                    "--workers",
                    str(workers),
                    "--db",
                    db,
                ]
                for s in sets:
                    command += ["--set", s]
                if no_save:
                    command.append("--no-save")
            # from the database's folder: `python -m` puts the working folder first on the
            # path, which would shadow PADS_CODE from inside a checkout
            rss, pss, wall = peak_memory([sys.executable, "-m", "pads_cli", *command], env, cwd=db)
        peak = max(rss, pss)
        print(
            f"{case:<38} {rss:>8.0f} {pss:>9.0f} {memory / 2**20:>9.0f} "
            f"{memory / 2**20 / peak:>8.2f} {wall:>7.1f} {seconds:>9.1f} {load:>5.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
