#!/usr/bin/env python3
"""Cold and warm whole-process times of the commands a new user runs first (issue 11).

cold: empty user caches (XDG_CACHE_HOME, so numba compiles its kernels again, and
MPLCONFIGDIR, so matplotlib rebuilds its font cache), as on the first run after install;
warm: the median of REPEAT runs after that.  Every run saves to a scratch database unless
the case says --no-save.  With --setup, also the two Quick start commands on a fresh clone
(pip's download cache is whatever this machine has: say so when quoting the figure).
With --setup-only, the Quick start commands alone.
Usage: .venv/bin/python benchmarks/first_run.py [--repeat N] [--setup | --setup-only]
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

ROOT = Path(__file__).resolve().parents[1]
PADS = str(Path(sys.executable).with_name("pads"))
CASES = {
    "pads budget": ["budget"],
    "pads availability --orbit geo": ["availability", "--orbit", "geo"],
    "pads servo-design": ["servo-design"],
    "pads simulate --runs 200 --duration 1h": ["simulate", "--runs", "200", "--duration", "1h"],
    "pads simulate --runs 200 --duration 1h --no-save": [
        "simulate",
        "--runs",
        "200",
        "--duration",
        "1h",
        "--no-save",
    ],
    "pads simulate --runs 1000 (2 h)": ["simulate", "--runs", "1000"],
    "pads simulate --runs 1000 --workers 2": ["simulate", "--runs", "1000", "--workers", "2"],
    "pads regress (the CI gate)": ["regress"],
}


def timed(argv: list[str], cwd: Path, env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run([PADS, *argv], cwd=cwd, env=env, capture_output=True, check=True)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--setup", action="store_true")
    parser.add_argument("--setup-only", action="store_true")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print(f"{'command':50s} {'cold':>8s} {'warm median':>12s} {'warm min':>9s}")
    for name, argv in {} if args.setup_only else CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            env = {
                **os.environ,
                "PADS_DB": str(tmp / "db"),
                "XDG_CACHE_HOME": str(tmp / "cache"),
                "MPLCONFIGDIR": str(tmp / "mpl"),
            }
            env.pop("NUMBA_CACHE_DIR", None)
            (tmp / "studies").symlink_to(ROOT / "studies")  # regress runs the checkout's
            cold = timed(argv, tmp, env)
            warm = [timed(argv, tmp, env) for _ in range(args.repeat)]
        print(f"{name:50s} {cold:7.2f}s {statistics.median(warm):11.2f}s {min(warm):8.2f}s")
    if args.setup or args.setup_only:
        with tempfile.TemporaryDirectory() as tmp:
            clone = Path(tmp) / "pads"
            subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
            for step in ("run", "test"):
                t0 = time.perf_counter()
                subprocess.run(
                    ["python3", "scripts/dev.py", step], cwd=clone, capture_output=True, check=True
                )
                took = time.perf_counter() - t0
                print(f"fresh clone: python3 scripts/dev.py {step:5s} {took:7.1f}s")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
