#!/usr/bin/env python3
"""Whole-process wall time of the two availability benchmarks of issue 3:

* GEO over one year at 60 s steps, bright catalogue cut at the magnitude limit: goal < 5 s;
* SSO (800 km) over one day at 10 s steps: goal < 3 s.

Each command runs REPEAT times in fresh processes, saved into a temporary study database
(as a user runs it), with --no-save, and with --no-save --sky none (without the wrong-star-lock
test, to show its cost); prints min / median / max and the goal.  --in-process times the
commands in this process (imports paid once), with and without the sky, so the difference is
the test's own cost.  --profile runs each analysis once in this process under cProfile and
prints where the time goes.

Usage: .venv/bin/python benchmarks/availability.py [--repeat N] [--in-process] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PADS = [str(Path(sys.executable).with_name("pads"))]
CASES = {
    "geo, 1 year at 60 s (525 960 epochs)": (
        [
            "availability",
            "--orbit",
            "geo",
            "--start",
            "2026-01-01T00:00:00Z",
            "--duration",
            "365.25 day",
            "--step",
            "60 s",
        ],
        5.0,
    ),
    "leo-sso 800 km, 1 day at 10 s (8 640 epochs)": (
        [
            "availability",
            "--orbit",
            "leo-sso",
            "--altitude-km",
            "800",
            "--start",
            "2026-03-20T00:00:00Z",
            "--duration",
            "1 day",
            "--step",
            "10 s",
        ],
        3.0,
    ),
}


def timed(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(PADS + argv, capture_output=True, check=True)
    return time.perf_counter() - t0


def in_process(argv: list[str], repeat: int) -> float:
    """Minimum time of the command run in this process (after a warm-up run)."""
    from pads_cli.main import cli

    times = []
    with open(os.devnull, "w") as sink:
        stdout, sys.stdout = sys.stdout, sink
        try:
            for _ in range(repeat + 1):
                t0 = time.perf_counter()
                cli(argv + ["--no-save", "--format", "json"], standalone_mode=False)
                times.append(time.perf_counter() - t0)
        finally:
            sys.stdout = stdout
    return min(times[1:])


def profile(argv: list[str]) -> None:
    from pads_cli.main import cli

    profiler = cProfile.Profile()
    profiler.enable()
    try:
        cli(argv + ["--no-save", "--format", "json"], standalone_mode=False)
    finally:
        profiler.disable()
    sys.stdout.flush()
    pstats.Stats(profiler, stream=sys.stderr).sort_stats("tottime").print_stats(12)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--in-process", action="store_true")
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    if args.in_process:
        for name, (argv, _) in CASES.items():
            with_sky = in_process(argv, args.repeat)
            without = in_process(argv + ["--sky", "none"], args.repeat)
            print(
                f"{name} [in process, min of {args.repeat}]: {with_sky:.3f} s, with --sky "
                f"none {without:.3f} s: the wrong-star-lock test {with_sky - without:+.3f} s"
            )
        print(f"load average {os.getloadavg()[0]:.2f}")
        return
    with tempfile.TemporaryDirectory() as db:
        for name, (argv, goal) in CASES.items():
            for label, extra in (
                ("saved", ["--db", db]),
                ("--no-save", ["--no-save"]),
                ("--no-save --sky none", ["--no-save", "--sky", "none"]),
            ):
                timed(argv + extra)  # warm the caches
                times = [timed(argv + extra) for _ in range(args.repeat)]
                verdict = "ok" if statistics.median(times) < goal else "OVER"
                print(
                    f"{name} [{label}]: min {min(times):.2f} s  median "
                    f"{statistics.median(times):.2f} s  max {max(times):.2f} s  "
                    f"(goal {goal:g} s: {verdict})"
                )
            if args.profile:
                with open(os.devnull, "w") as sink:
                    stdout, sys.stdout = sys.stdout, sink
                    try:
                        profile(argv)
                    finally:
                        sys.stdout = stdout
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
