#!/usr/bin/env python3
"""Whole-process start-up of the commands a user feels (issue 22): wall and CPU time, cold
and warm, as ratios to a unit measured in the same run, and what each command imports.

u: the minimum wall time of ``python -c "import numpy, yaml"``, so that the figures survive a
noisier machine, measured with each command: one run of it before each of the command's (a u
taken once at the start of a run moved from 0.117 s to 0.201 s between runs of one day on
this shared machine, more than the commands' own minima did).  Per command, the
minimum of REPEAT whole-process runs of
* cold: fresh user caches each run (XDG_CACHE_HOME, so numba compiles its kernels and the
  Computation row is not memoised; MPLCONFIGDIR, so matplotlib rebuilds its font cache), as
  on the first run after install;
* warm: after one run that fills the caches;
and the floors under them: Python with numpy, yaml and click, and with pydantic and one model
built as well (a command that validates its study with pydantic cannot start faster).
CPU time is the children's user + system time (``resource.getrusage``).  One more warm run
under ``-X importtime`` gives the TOP imported top-level modules by cumulative cost, and
whether numba, scipy, pyarrow and matplotlib were imported at all.
Usage: .venv/bin/python benchmarks/startup.py [--repeat N] [--top N] [--only NAME]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PADS = [sys.executable, "-m", "pads_cli"]
CASES = {
    "pads --help": ["--help"],
    "pads budget --no-save": ["budget", "--no-save"],
    "pads servo-design --no-save": ["servo-design", "--no-save"],
    "pads covariance --no-save": ["covariance", "--no-save"],
    "pads simulate --runs 2 --duration 1h --no-save": [
        *("simulate", "--runs", "2", "--duration", "1h", "--no-save"),
    ],
    "pads simulate --runs 200 --duration 1h": ["simulate", "--runs", "200", "--duration", "1h"],
}
WATCHED = ("numba", "scipy", "pyarrow", "matplotlib", "pydantic")
# What a command cannot go below while it uses these libraries: Python with numpy and yaml (u),
# click, and pydantic with one model built (its first model imports the rest of pydantic).
FLOORS = {
    "floor: numpy, yaml, click": "import numpy, yaml, click",
    "floor: numpy, yaml, click, pydantic + 1 model": (
        "import numpy, yaml, click\n"
        "from pydantic import BaseModel\n"
        "class Model(BaseModel):\n    x: float = 1.0\n"
        "Model(x=2.0)"
    ),
}


def run(argv: list[str], env: dict, extra: tuple[str, ...] = ()) -> tuple[float, float, str]:
    """(wall s, CPU s of the child, stderr) of one whole process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, *extra, *argv], cwd=ROOT, env=env, capture_output=True, text=True
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"{argv}: exit {done.returncode}: {done.stderr[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stderr


def environment(tmp: Path, name: str) -> dict:
    env = {
        **os.environ,
        "PYTHONPATH": str(ROOT),
        "PADS_DB": str(tmp / "db"),
        "XDG_CACHE_HOME": str(tmp / name / "cache"),
        "MPLCONFIGDIR": str(tmp / name / "mpl"),
    }
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("PADS_NO_CACHE", None)
    return env


def imports(stderr: str) -> tuple[dict[str, float], set[str]]:
    """(cumulative import time (s) of each top-level module, every module imported), from
    ``-X importtime``."""
    top, every = {}, set()
    for line in stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, name = line[len("import time:") :].split("|")
        every.add(name.strip())
        if not name.startswith("  "):  # top level: imported by the program itself
            top[name.strip()] = int(cumulative) / 1e6
    return top, every


def unit() -> float:
    """One run of u's command (wall s)."""
    return run(["-c", "import numpy, yaml"], os.environ)[0]


def first_run_budget(tmp: Path, repeat: int) -> tuple[float, float, float]:
    """The first ``pads budget`` (saved) after install: fresh caches and database each run;
    (wall s, CPU s, u s)."""
    runs, units = [], []
    for i in range(repeat):
        env = {**environment(tmp, f"first{i}"), "PADS_DB": str(tmp / f"first{i}" / "db")}
        units.append(unit())
        runs.append(run([*PADS[1:], "budget"], env))
    return min(r[0] for r in runs), min(r[1] for r in runs), min(units)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--top", type=int, default=6)
    parser.add_argument("--only", help="run only the commands whose name contains this")
    args = parser.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        print(
            f"{'command':48s} {'cold wall':>14s} {'cold CPU':>9s}"
            f" {'warm wall':>14s} {'warm CPU':>9s} {'u':>7s}"
        )
        if not args.only or args.only in "pads budget (first after install)":
            wall, cpu, u = first_run_budget(tmp, args.repeat)
            name = "pads budget (first after install, saved)"
            print(f"{name:48s} {wall:6.2f}s {wall / u:5.1f}u {cpu:8.2f}s {'':25s} {u:6.3f}s")
        for name, code in FLOORS.items():
            if args.only and args.only not in name:
                continue
            units, walls = [], []
            for _ in range(args.repeat):
                units.append(unit())
                walls.append(run(["-c", code], os.environ)[0])
            u, wall = min(units), min(walls)
            print(f"{name:48s} {'':25s} {wall:6.2f}s {wall / u:5.1f}u {'':9s} {u:6.3f}s")
        tops = {}
        for name, argv in CASES.items():
            if args.only and args.only not in name:
                continue
            warm_env = environment(tmp, "warm")
            run([*PADS[1:], *argv], warm_env)  # fill the caches
            units, cold, warm = [], [], []
            for i in range(args.repeat):
                units.append(unit())
                cold.append(run([*PADS[1:], *argv], environment(tmp, f"cold{i}")))
                warm.append(run([*PADS[1:], *argv], warm_env))
            u = min(units)
            cw, cc = min(r[0] for r in cold), min(r[1] for r in cold)
            ww, wc = min(r[0] for r in warm), min(r[1] for r in warm)
            print(
                f"{name:48s} {cw:6.2f}s {cw / u:5.1f}u {cc:8.2f}s"
                f" {ww:6.2f}s {ww / u:5.1f}u {wc:8.2f}s {u:6.3f}s"
            )
            tops[name] = imports(run([*PADS[1:], *argv], warm_env, ("-X", "importtime"))[2])
        print(f"\nwarm imports (cumulative s, top {args.top}; then which of {', '.join(WATCHED)})")
        for name, (found, every) in tops.items():
            best = sorted(found.items(), key=lambda kv: -kv[1])[: args.top]
            loaded = [m for m in WATCHED if m in every]
            print(f"{name}:\n  " + ", ".join(f"{m} {s:.2f}" for m, s in best))
            print(f"  imports: {', '.join(loaded) or 'none of them'}")
    print(f"\nload average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
