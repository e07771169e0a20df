#!/usr/bin/env python3
"""Closed-loop simulation speed (issue 5 goals, this machine):

* one 2-hour baseline run: under 0.1 s of simulation time, under 2 s for the whole process;
* 1000 runs of 2 hours: under 15 s on 2 cores.

Usage: .venv/bin/python benchmarks/simulate.py [--repeat N] [--big-runs 1000]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PADS = str(Path(sys.executable).with_name("pads"))


def simulation_time(runs: int, repeat: int) -> list[float]:
    """Seconds inside simulate_batch for ``runs`` baseline runs (environment built once)."""
    from click.testing import CliRunner  # noqa: F401  (keeps imports comparable)

    from pads_models.analyses import simulation as sim
    from pads_models.kinds.simulation import Plan
    from pads_models.study.loader import load_study

    study = load_study(
        ROOT / "studies/simulate/geo_baseline.yaml", "simulation", [f"run.runs={runs}"]
    )
    plan = Plan(study)
    sim.simulate_batch(plan.config, plan.env, plan.seeds[:1])  # compile / load cache
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        sim.simulate_batch(plan.config, plan.env, plan.seeds)
        out.append(time.perf_counter() - t0)
    return out


def process_time(args: list[str], repeat: int) -> list[float]:
    out = []
    with tempfile.TemporaryDirectory() as db:
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([PADS, "simulate", *args, "--db", db], check=True, capture_output=True)
            out.append(time.perf_counter() - t0)
    return out


def show(name: str, times: list[float], simulated_s: float | None = None) -> None:
    med = statistics.median(times)
    extra = f"  ({simulated_s / med:,.0f} simulated s per wall s)" if simulated_s else ""
    print(
        f"{name:46s} min {min(times):7.3f} s  median {med:7.3f} s  max {max(times):7.3f} s{extra}"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--big-runs", type=int, default=1000)
    args = parser.parse_args()
    show("simulation time, 1 run x 2 h", simulation_time(1, args.repeat), 7200)
    show("simulation time, 50 runs x 2 h (1 core)", simulation_time(50, 3), 50 * 7200)
    show(
        "process: pads simulate --runs 1 --no-save",
        process_time(["--runs", "1", "--no-save"], args.repeat),
    )
    show("process: pads simulate --runs 1 (saved)", process_time(["--runs", "1"], args.repeat))
    n = args.big_runs
    show(
        f"process: pads simulate --runs {n} --workers 2 (saved)",
        process_time(["--runs", str(n), "--workers", "2"], 3),
        n * 7200,
    )
    show(
        f"process: pads simulate --runs {n} --workers 1 (saved)",
        process_time(["--runs", str(n), "--workers", "1"], 1),
        n * 7200,
    )
    print(f"numpy {np.__version__}, python {sys.version.split()[0]}")


if __name__ == "__main__":
    main()
