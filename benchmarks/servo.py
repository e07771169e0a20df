#!/usr/bin/env python3
"""Whole-process wall time of `pads servo-design` (issue goal: the default run under 10 s).

Runs each case REPEAT times in fresh processes and prints min / median / max, after one
warm-up run (which also fills numba's cache of the compiled friction loop).  The "cold"
case points NUMBA_CACHE_DIR at an empty folder each time, so the loop is compiled again,
as on the first run of a fresh checkout.
Usage: .venv/bin/python benchmarks/servo.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PADS = [str(Path(sys.executable).with_name("pads"))]
CASES = {
    "pads servo-design (default, saved)": ["servo-design"],
    "pads servo-design --no-save": ["servo-design", "--no-save"],
    "pads servo-design --format json": ["servo-design", "--format", "json"],
    "  --analysis tables": ["servo-design", "--analysis", "tables"],
    "  --analysis anomalies": ["servo-design", "--analysis", "anomalies"],
    "  --analysis bending": ["servo-design", "--analysis", "bending"],
    "  --analysis synthesis": ["servo-design", "--analysis", "synthesis"],
}


def timed(argv: list[str], db: str, env: dict | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run(PADS + argv + ["--db", db], capture_output=True, check=True, env=env)
    return time.perf_counter() - t0


def report(name: str, times: list[float]) -> None:
    print(
        f"{name:40s} min {min(times):.2f} s  median {statistics.median(times):.2f} s"
        f"  max {max(times):.2f} s"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(
        f"load average: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}"
    )
    with tempfile.TemporaryDirectory() as db:
        for name, argv in CASES.items():
            timed(argv, db)  # warm caches
            report(name, [timed(argv, db) for _ in range(args.repeat)])
        cold = []
        for _ in range(args.repeat):
            with tempfile.TemporaryDirectory() as cache:
                cold.append(
                    timed(
                        CASES["pads servo-design (default, saved)"],
                        db,
                        {**os.environ, "NUMBA_CACHE_DIR": cache},
                    )
                )
        report("default, numba cache empty (compiles)", cold)


if __name__ == "__main__":
    main()
