#!/usr/bin/env python3
"""The simulation kernel before and after a change, interleaved A/B (issue 19 item 6: the
split of the core loops must be no slower).

Each repetition times, in each of two source trees A and B in turn:

* in-process: ``simulate_batch`` of ``--runs`` baseline runs of ``--duration-s`` (the
  environment built once, the first call for the numba cache, then the median of 3 calls),
  and ``covariance.analyse`` of the same study (likewise);
* whole process: ``python -m pads_cli simulate --runs 200 --duration 1h --no-save``.

Usage: .venv/bin/python benchmarks/core_split.py --a OLD_TREE --b NEW_TREE [--repeat 5]
(a tree is a checkout of the repository, e.g. ``git archive COMMIT | tar -x -C /tmp/old``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

IN_PROCESS = """
import statistics, sys, time
from pads_models.analyses import covariance as cov
from pads_models.analyses import simulation as sim
from pads_models.kinds.simulation import Plan
from pads_models.study.loader import load_study

study = load_study(
    "builtin:simulate/geo_baseline", "simulation",
    [f"run.runs={sys.argv[1]}", f"run.duration={sys.argv[2]} s"],
)
plan = Plan(study)
sim.simulate_batch(plan.config, plan.env, plan.seeds[:1])
cov.analyse(plan.config, plan.env)
times, cov_times = [], []
for _ in range(3):
    t0 = time.perf_counter()
    sim.simulate_batch(plan.config, plan.env, plan.seeds)
    times.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    cov.analyse(plan.config, plan.env)
    cov_times.append(time.perf_counter() - t0)
print(statistics.median(times), statistics.median(cov_times))
"""
PROCESS = ["-m", "pads_cli", "simulate", "--runs", "200", "--duration", "1h", "--no-save"]


def timed(tree: str, args: list[str]) -> tuple[float, str]:
    env = dict(os.environ, PYTHONPATH=tree)
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, *args], cwd=tree, env=env, check=True, capture_output=True, text=True
    )
    return time.perf_counter() - t0, out.stdout


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--a", required=True)
    parser.add_argument("--b", required=True)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--duration-s", type=float, default=7200.0)
    args = parser.parse_args()
    rows = {(tree, what): [] for tree in "ab" for what in ("simulate", "covariance", "process")}
    for tree in (args.a, args.b):  # warm the numba caches of both trees
        timed(tree, ["-c", IN_PROCESS, "1", "600"])
    for _ in range(args.repeat):
        for key, tree in (("a", args.a), ("b", args.b)):
            _, out = timed(tree, ["-c", IN_PROCESS, str(args.runs), str(args.duration_s)])
            s, c = map(float, out.split())
            rows[key, "simulate"].append(s)
            rows[key, "covariance"].append(c)
            rows[key, "process"].append(timed(tree, PROCESS)[0])
    for what in ("simulate", "covariance", "process"):
        for key in "ab":
            t = rows[key, what]
            print(
                f"{what:10s} {key}: min {min(t):7.3f} s  median {statistics.median(t):7.3f} s  "
                f"max {max(t):7.3f} s"
            )


if __name__ == "__main__":
    main()
