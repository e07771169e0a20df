#!/usr/bin/env python3
"""Linear covariance analysis speed and agreement with the Monte Carlo (issue 12 goals, this
machine):

* one 2-hour baseline analysis: under 0.2 s of computation;
* the 15 studies (baseline and the 14 Table 3-7 cases): under 5 s in all;
* beside it, the N-run Monte Carlo of the same study: its agreement with the analysis, update
  by update, and how many runs give the same answer to 1 % (1 sigma) and at what cost.

Usage: .venv/bin/python benchmarks/covariance.py [--repeat 7] [--runs 1000] [--case-runs 300]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ["geo_baseline"] + sorted(
    f"table_3_7/{p.stem}" for p in (ROOT / "studies/simulate/table_3_7").glob("*.yaml")
)
ARCSEC = np.pi / 180 / 3600


def plan(name: str):
    from pads_models.kinds.simulation import Plan
    from pads_models.study.loader import load_study

    return Plan(
        load_study(ROOT / f"studies/simulate/{name}.yaml", "simulation", ["run.duration=2 h"])
    )


def analysis_times(p, repeat: int) -> tuple[list[float], object]:
    from pads_models.analyses import covariance as cov

    a = cov.analyse(p.config, p.env)  # numba cache loaded
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        a = cov.analyse(p.config, p.env)
        out.append(time.perf_counter() - t0)
    return out, a


def process_time(repeat: int) -> list[float]:
    """A whole Python process: import, load the study, build the environment, analyse."""
    code = (
        "import pads_models as pads; from pads_models.kinds.simulation import Plan; "
        "from pads_models.analyses import covariance as cov; "
        "p = Plan(pads.load_study('builtin:simulate/geo_baseline')); "
        "cov.analyse(p.config, p.env)"
    )
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        out.append(time.perf_counter() - t0)
    return out


def monte_carlo(p, a, runs: int, seed: int = 1, skip: int = 3) -> dict:
    """The Monte Carlo of the study against the analysis: per update after ``skip`` the
    deviation of the RMS |error| after the update from the analysis' sqrt(trace), in %
    and in standard errors; the steady-state RMS of both; the runs that would give each
    update's RMS to 1 % (1 sigma) and their cost at the measured rate."""
    from pads_models.analyses import covariance as cov
    from pads_models.analyses import simulation as sim

    seeds = np.random.SeedSequence(seed).spawn(runs)
    t0 = time.perf_counter()
    res = sim.simulate_batch(p.config, p.env, seeds)
    seconds = time.perf_counter() - t0
    check = cov.check_monte_carlo(
        a, res.updates, skip=skip, convergence_updates=p.metrics.convergence_updates
    )
    dev, rel_se = check.deviation_post, check.rel_se_post
    e2 = np.sum(res.updates["error_post_rad"] ** 2, axis=-1)
    window = p.metrics.steady_state_window_s
    inside = a.times_s >= a.times_s[-1] - window
    per_run = e2[:, inside].mean(axis=1)  # each run's mean square in the window
    ss_se = per_run.std() / (2 * np.sqrt(runs) * per_run.mean())
    runs_1pc = int(np.ceil(runs * np.max(rel_se[skip:] / 0.01) ** 2))
    return {
        "seconds": seconds,
        "failed": sum(bool(f) for f in res.failure),
        "max_dev_pc": 100 * np.max(np.abs(dev[skip:])),
        "max_dev_se": np.max(np.abs(dev[skip:]) / rel_se[skip:]),
        "ss_mc": np.sqrt(per_run.mean()) / ARCSEC,
        "ss_se_pc": 100 * ss_se,
        "ss_cov": cov.steady_state_rss_rad(a.true_rss_rad, a.times_s, window) / ARCSEC,
        "nees_mc": check.nees_mean,
        "nees_cov": check.expected_nees,
        "passed": check.passed,
        "runs_1pc": runs_1pc,
        "cost_1pc_s": seconds / runs * runs_1pc,
    }


def show(name: str, times: list[float]) -> None:
    print(
        f"{name:52s} min {min(times):7.3f} s  median {statistics.median(times):7.3f} s  "
        f"max {max(times):7.3f} s"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--runs", type=int, default=1000, help="Monte Carlo runs, baseline")
    parser.add_argument("--case-runs", type=int, default=300, help="runs per Table 3-7 case")
    args = parser.parse_args()
    plans = {name: plan(name) for name in STUDIES}
    times, analyses = {}, {}
    for name, p in plans.items():
        times[name], analyses[name] = analysis_times(p, args.repeat if name == STUDIES[0] else 3)
    show("analyse(), 2-hour baseline", times[STUDIES[0]])
    total = sum(statistics.median(t) for t in times.values())
    print(f"{'analyse(), the 15 studies (sum of medians)':52s} {total:7.3f} s")
    show("whole process: import, study, environment, analyse", process_time(3))
    from pads_models.analyses import simulation as sim

    base = plans[STUDIES[0]]
    sim.simulate_batch(base.config, base.env, np.random.SeedSequence(0).spawn(2))  # cache
    print(
        f"\n{'study':36s} {'analyse s':>9s} {'MC runs':>7s} {'MC s':>6s} {'ss cov':>7s} "
        f"{'ss MC':>7s} {'se %':>5s} {'max dev %':>9s} {'max dev/se':>10s} {'NEES cov':>8s} "
        f"{'NEES MC':>7s} {'runs@1%':>8s} {'cost@1% s':>9s}"
    )
    for name, p in plans.items():
        runs = args.runs if name == STUDIES[0] else args.case_runs
        m = monte_carlo(p, analyses[name], runs)
        print(
            f"{name:36s} {statistics.median(times[name]):9.3f} {runs:7d} {m['seconds']:6.1f} "
            f"{m['ss_cov']:7.3f} {m['ss_mc']:7.3f} {m['ss_se_pc']:5.2f} {m['max_dev_pc']:9.1f} "
            f"{m['max_dev_se']:10.1f} {m['nees_cov']:8.2f} {m['nees_mc']:7.2f} "
            f"{m['runs_1pc']:8d} {m['cost_1pc_s']:9.1f}"
            + ("" if m["passed"] else "  (check_monte_carlo failed)")
            + (f"  ({m['failed']} failed)" if m["failed"] else "")
        )
    print(f"numpy {np.__version__}, python {sys.version.split()[0]}")


if __name__ == "__main__":
    main()
