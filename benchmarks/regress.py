#!/usr/bin/env python3
"""`pads regress`, the CI gate: how many studies and checks it runs and how long it takes.

Each repeat is a fresh whole process, `python -m pads_cli regress --format json` from the
checkout, after one run that is not counted (numba and matplotlib caches warm).  Prints the
machine (/proc/cpuinfo), the load average (/proc/loadavg, 1 minute) before and after, and per
run the counts, the time the command reports (inside), the wall time and the CPU time of the
process, then the medians, as the Markdown rows of benchmarks/RESULTS-regress.md.
Usage: .venv/bin/python benchmarks/regress.py [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def machine() -> str:
    cpus = [
        line.split(":", 1)[1].strip()
        for line in Path("/proc/cpuinfo").read_text().splitlines()
        if line.startswith("model name")
    ]
    return f"{len(cpus)} cores, {cpus[0] if cpus else 'unknown CPU'}"


def one_run() -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "pads_cli", "regress", "--format", "json"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    doc = json.loads(out.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {
        "studies": doc["studies"],
        "checks": doc["passed"] + doc["failed"],
        "failed": doc["failed"],
        "inside_s": doc["elapsed_s"],
        "wall_s": wall,
        "cpu_s": cpu,
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"machine: {machine()}, Python {sys.version.split()[0]}")
    one_run()  # warm the caches
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    runs = [one_run() for _ in range(args.repeat)]
    print(f"load average after: {os.getloadavg()[0]:.2f}\n")
    print("| run | studies | checks | failed | inside | wall | CPU |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for i, r in enumerate(runs, 1):
        print(
            f"| {i} | {r['studies']} | {r['checks']} | {r['failed']} | {r['inside_s']:.1f} s "
            f"| {r['wall_s']:.1f} s | {r['cpu_s']:.1f} s |"
        )
    med = {k: statistics.median(r[k] for r in runs) for k in ("inside_s", "wall_s", "cpu_s")}
    print(
        f"| median | | | | {med['inside_s']:.1f} s | {med['wall_s']:.1f} s | {med['cpu_s']:.1f} s |"
    )


if __name__ == "__main__":
    main()
