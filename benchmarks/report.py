#!/usr/bin/env python3
"""``pads report`` speed (issue 14 goal, this machine): the page of a 1000-run simulation in
under 3 s.

Runs a 1000-run simulation of the built-in baseline into a scratch database (about 35 s on
two cores; ``--db``/``--run`` reuse one), then times whole ``pads report`` processes (wall
and CPU time: on a shared machine the wall time includes waiting for a core).
Usage: .venv/bin/python benchmarks/report.py [--runs 1000] [--repeat 5] [--db DB --run ID]
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PADS = str(Path(sys.executable).with_name("pads"))


def simulate(db: Path, runs: int) -> str:
    subprocess.run(
        [PADS, "simulate", "--db", str(db), "--set", f"run.runs={runs}"],
        check=True,
        capture_output=True,
    )
    listed = subprocess.run(
        [PADS, "runs", "list", "--db", str(db), "--format", "json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(listed)["runs"][0]["run_id"]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--db")
    parser.add_argument("--run")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="pads-report-") as tmp:
        db = Path(args.db or Path(tmp) / "db")
        run = args.run or simulate(db, args.runs)
        page = Path(tmp) / "report.html"
        wall, cpu = [], []
        for _ in range(args.repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run(
                [PADS, "report", run, "--db", str(db), "-o", str(page), "--force"],
                check=True,
                capture_output=True,
            )
            wall.append(time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
        print(f"pads report of {run} ({page.stat().st_size / 1e3:.0f} kB page)")
        for name, values in (("wall", wall), ("cpu", cpu)):
            print(
                f"  {name}: min {min(values):.3f} s, median {statistics.median(values):.3f} s,"
                f" max {max(values):.3f} s"
            )


if __name__ == "__main__":
    main()
