#!/usr/bin/env python3
"""Whole-process wall time of `pads flight-software` (issue 13: sizing under 0.5 s, a 2-hour
round-off case under 5 s), beside `pads budget` as a reference for the machine's state, and
the in-process cost of the sizing itself.  Cases are interleaved (one run of each per round),
so a change of load hits all.

Usage: .venv/bin/python benchmarks/flight_software.py [--repeat N] [--only WORD]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

PADS = [sys.executable, "-m", "pads_cli"]
ONE_CASE = [
    "--set",
    "roundoff.arithmetic=fixed",
    "--set",
    "roundoff.word_bits=32",
    "--set",
    "roundoff.rounding=round",
    "--set",
    "roundoff.renormalize_every=1",
]
CASES = {
    "pads flight-software --no-save": ["flight-software", "--no-save"],
    "pads flight-software (saved)": ["flight-software"],
    "pads flight-software --format json (saved)": ["flight-software", "--format", "json"],
    "pads budget (saved), for reference": ["budget"],
    "roundoff, one 2-hour case (32-bit, round, every cycle) --no-save": [
        "flight-software",
        "--analysis",
        "roundoff",
        "--no-save",
    ]
    + ONE_CASE,
    "roundoff, one 2-hour case (saved: tables and figure)": [
        "flight-software",
        "--analysis",
        "roundoff",
    ]
    + ONE_CASE,
    "roundoff, the default study's 21 2-hour cases --no-save": [
        "flight-software",
        "--analysis",
        "roundoff",
        "--no-save",
    ],
    "roundoff, the default study's 21 2-hour cases (saved)": [
        "flight-software",
        "--analysis",
        "roundoff",
    ],
    "commutation, the default sweep (12 cases) --no-save": [
        "flight-software",
        "--analysis",
        "commutation",
        "--no-save",
    ],
    "commutation, the default sweep (12 cases) (saved)": [
        "flight-software",
        "--analysis",
        "commutation",
    ],
}


def in_process(repeat: int) -> dict[str, float]:
    import pads_models as pads
    from pads_models import runner

    times: dict[str, list[float]] = {
        "load the study": [],
        "size, in memory": [],
        "size and save": [],
        "text": [],
    }
    with tempfile.TemporaryDirectory() as db:
        for _ in range(repeat):
            t0 = time.perf_counter()
            study = pads.load_study("builtin:flight_software/pads_table_5_1")
            t1 = time.perf_counter()
            runner.run_study(study)
            t2 = time.perf_counter()
            result = runner.run_study(study, db=db)
            t3 = time.perf_counter()
            result.text()
            t4 = time.perf_counter()
            for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
                times[key].append(dt)
    return {k: statistics.median(v) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--only", default="", help="only the cases whose name has this word")
    args = parser.parse_args()
    cases = {k: v for k, v in CASES.items() if args.only in k}
    print(f"load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as db:

        def run(argv):
            extra = [] if "--no-save" in argv else ["--db", db]
            subprocess.run(PADS + argv + extra, capture_output=True, check=True)

        for argv in cases.values():
            run(argv)  # warm the caches
        times: dict[str, list[float]] = {name: [] for name in cases}
        for _ in range(args.repeat):
            for name, argv in cases.items():
                t0 = time.perf_counter()
                run(argv)
                times[name].append(time.perf_counter() - t0)
    print("| command | min | median | max |\n|---|---:|---:|---:|")
    for name, ts in times.items():
        print(
            f"| `{name}` | {min(ts):.2f} s | **{statistics.median(ts):.2f} s** | {max(ts):.2f} s |"
        )
    if not args.only:
        print("\nin process (median):")
        for name, dt in in_process(args.repeat).items():
            print(f"  {name}: {dt * 1e3:.1f} ms")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
