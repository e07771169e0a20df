#!/usr/bin/env python3
"""Did a change of the random streams move the Monte Carlo baselines by more than sampling?
(issue 19: every error source draws from its own stream, so every run's noise changed once.)

For each simulation study with baselines (studies/baselines/simulate/), each of two source
trees runs the study's regression case (its ``expectations.set``) at ``--seeds`` seeds
(run.seed = 1..K, the baseline's seed 1 among them).  The spread of a baselined value over
the seeds is its Monte Carlo standard error at the study's run count (SE).  Printed per
value: the baseline of each tree (seed 1), their difference in SE, and the difference of
the two trees' means over the seeds in standard errors of that difference
(SE x sqrt(2 / K)): a re-draw moves a value by about sqrt(2) SE, a model change moves the
means.

Usage: .venv/bin/python benchmarks/reseed_check.py --a OLD_TREE --b NEW_TREE [--seeds 8]
[--only NAME]
(a tree is a checkout, e.g. ``git archive COMMIT | tar -x -C /tmp/old``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys

WORKER = """
import json, sys
from pathlib import Path
from pads_models import api, runner
from pads_models.regression import lookup

path, seeds = sys.argv[1], int(sys.argv[2])
spec = api.load_study(path).expectations
keys = [m.path for m in spec.metrics if m.baseline]
out = {}
for seed in range(1, seeds + 1):
    study = api.load_study(path, list(spec.set) + [f"run.seed={seed}"])
    doc = runner.run_study(study).to_dict()
    out[seed] = {k: lookup(doc, k) for k in keys}
print(json.dumps(out))
"""


def values(tree: str, study: str, seeds: int) -> dict:
    env = dict(os.environ, PYTHONPATH=tree, PADS_NO_CACHE="1")
    out = subprocess.run(
        [sys.executable, "-c", WORKER, study, str(seeds)],
        cwd=tree,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return {int(k): v for k, v in json.loads(out.stdout).items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--a", required=True)
    parser.add_argument("--b", required=True)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--only", default="", help="only the studies whose name contains this")
    args = parser.parse_args()
    root = os.path.join(args.b, "studies", "baselines", "simulate")
    studies = sorted(
        os.path.relpath(os.path.join(d, f), os.path.join(args.b, "studies", "baselines"))
        for d, _, files in os.walk(root)
        for f in files
        if f.endswith(".json")
    )
    print(
        "| study | value | A seed 1 | B seed 1 | SE | moved / SE | A mean | B mean "
        "| means apart / SE of the difference |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for rel in [s for s in studies if args.only in s]:
        study = os.path.join("studies", rel.removesuffix(".json") + ".yaml")
        a, b = values(args.a, study, args.seeds), values(args.b, study, args.seeds)
        for key in a[1]:
            xa = [a[s][key] for s in a]
            xb = [b[s][key] for s in b]
            se = math.sqrt((statistics.variance(xa) + statistics.variance(xb)) / 2)
            ma, mb = statistics.fmean(xa), statistics.fmean(xb)
            apart = abs(mb - ma) / (se * math.sqrt(2 / args.seeds))
            print(
                f"| {rel.removesuffix('.json')} | {key} | {a[1][key]:.5g} | {b[1][key]:.5g} "
                f"| {se:.3g} | {abs(b[1][key] - a[1][key]) / se:.2f} | {ma:.5g} | {mb:.5g} "
                f"| {apart:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
