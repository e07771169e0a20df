#!/usr/bin/env python3
"""Whole-process wall time of `pads --help` and `pads budget` (issue: goals 0.3 s and 0.5 s).

Runs each command REPEAT times in fresh processes and prints min / median / max.
Usage: .venv/bin/python benchmarks/startup.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PADS = [str(Path(sys.executable).with_name("pads"))]
CASES = {
    "pads --help": ["--help"],
    "pads budget --no-save": ["budget", "--no-save"],
    "pads budget (saved)": ["budget"],
    "pads budget --format json": ["budget", "--format", "json"],
    "pads budget --sweep (20 points)": ["budget", "--sweep", "update_interval=1 min:20 min:20"],
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as db:
        for name, argv in CASES.items():
            subprocess.run(
                PADS + argv + (["--db", db] if argv[0] == "budget" else []),
                capture_output=True,
                check=True,
            )  # warm the caches
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                subprocess.run(
                    PADS + argv + (["--db", db] if argv[0] == "budget" else []),
                    capture_output=True,
                    check=True,
                )
                times.append(time.perf_counter() - t0)
            print(
                f"{name:34s} min {min(times):.3f} s  median {statistics.median(times):.3f} s"
                f"  max {max(times):.3f} s"
            )


if __name__ == "__main__":
    main()
