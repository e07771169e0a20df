#!/usr/bin/env python3
"""The Monte Carlo's cost per Level-1 step of one run (issue 22), per component and in total,
against a floor estimated from measurements of this machine.

Measured: the built-in ``simulate/geo_baseline`` study (RUNS runs of HOURS hours, in memory,
``pads.run``) with timing wrappers on the components, exclusive of what they call: every
``jit.Kernel`` call (the truth attitude, gyro pulse and Level-1 attitude kernels),
``Batch.normals`` (per noise source), ``gyro_reference.rate_estimate``, and for the rest
the functions of ``analyses.simulation`` in ``OTHER``.  A run-step is one run's 0.2 s
Level-1 step: runs x duration / level1 period of them.  After a warm-up run, the run with the
smallest total of REPEAT gives the table (its rows add up to it).

Floor: per component, the operations and bytes of one run-step counted from its source
(``WORK``), each operation priced at its per-element cost in numpy's vectorised loops on
L2-resident float64 arrays (the slope between 1024 and 8192 elements, so without the call's
own cost), standard normals at ``Generator.standard_normal``'s cost per number, bytes at the
streaming bandwidth of ``np.copyto`` on 256 MB arrays (bytes read + written per second).  A
component's floor is max(compute, bytes / bandwidth).  The two recursions (pulse, Level-1
attitude: each run's steps a dependency chain) also get their chain bound: the loop-carried
critical path (``CHAINS``) at typical latencies (cycles at the /proc/cpuinfo clock) and at
the latencies measured here (dependent chains compiled by numba's JIT).  A chain bound holds
for the loops as written; interleaving independent chains (gyros, runs) can hide it.

Usage: .venv/bin/python benchmarks/kernel_floor.py [--repeat N] [--runs 200] [--hours 1]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import time
from collections import defaultdict

import numpy as np

# Per run-step, counted from the source (a subexpression the compiler computes once counted
# once): adds/subtracts/multiplies, divides, sqrt, atan2, floor, standard normals, and the
# bytes read + written of the per-run arrays (those shared by all runs, the times and the LVLH
# attitude, cached across runs and not counted).
WORK = {
    # 3 triangle waves (t/period once, + phase, floor, 4 add/mul), dq series (a2: 5, s0, c0:
    # 6 and 3 divides), q 3, two quaternion products 2 x 28, |v| 5 + sqrt, 2 atan2 / |v| (1 mul,
    # 1 divide), dtheta 6; writes p (32 B) and dtheta (24 B)
    "truth attitude (_truth_kernel)": {
        "addmul": 97,
        "div": 5,
        "sqrt": 1,
        "atan2": 1,
        "floor": 3,
        "bytes": 56,
    },
    # 3 gyro white-noise draws; writes them (24 B)
    "normals, gyro ARW (Batch.normals)": {"normal": 3, "bytes": 24},
    # per gyro 17 (along 5, sensed angle 10, acc - count q 2), acc / q, floor; reads dtheta and
    # the normals (48 B), writes the pulses (24 B)
    "gyro pulses (_pulse_kernel)": {"addmul": 51, "div": 3, "floor": 3, "bytes": 72},
    # q / dT scaling 3, G (3 x 3) 15, - bias 3; reads the pulses, writes omega (48 B)
    "rate estimate (rate_estimate)": {"addmul": 21, "bytes": 48},
    # theta 3, a2 5, s0 and c0 6 + 3 divides, q 3, product 28, norm 7 + sqrt + divide, scale 4,
    # A(p) 31, the three accumulated rows 54; reads omega (24 B), writes p (32 B)
    "Level-1 attitude (_propagate_kernel)": {"addmul": 141, "div": 4, "sqrt": 1, "bytes": 56},
}
# The loop-carried critical path per run-step of the two recursions.
CHAINS = {
    # per gyro: acc += x; c = floor(acc / q); acc -= c q; the three gyros one after another,
    # as the kernel ran them before it stepped them together (which overlaps their chains)
    "gyro pulses (_pulse_kernel)": {"add": 6, "mul": 3, "div": 3, "floor": 3},
    # p -> dq (x) p (mul, 3 adds) -> |n|^2 (mul, 3 adds) -> sqrt -> 1 / . -> n * norm
    "Level-1 attitude (_propagate_kernel)": {"add": 6, "mul": 3, "div": 1, "sqrt": 1},
}
TYPICAL_CYCLES = {"add": 3, "mul": 3, "div": 13, "sqrt": 15, "floor": 3}  # x86 latencies, low end
OTHER = {  # the timed parts of the rest (analyses.simulation), exclusive of the above
    "draw_dispersions": "per-run set-up (draw_dispersions, prepare)",
    "Environment.attitude": "LVLH attitude of each segment",
    "propagate": "propagate: transition, covariance",
    "select": "Level 2 select",
    "measure": "measure",
    "update": "Kalman update",
    "step_rows": "decimated step rows",
}
SPENT: dict[str, float] = defaultdict(float)  # component -> exclusive seconds
_open: list[float] = []  # seconds spent in the timed calls inside each open timed call


def timed(key, function):
    """``function`` adding its wall time, less that of the timed calls inside it, to SPENT."""

    def wrapper(*args, **kwargs):
        _open.append(0.0)
        t0 = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            spent = time.perf_counter() - t0
            SPENT[key(*args) if callable(key) else key] += spent - _open.pop()
            if _open:
                _open[-1] += spent

    return wrapper


def instrument() -> None:
    from pads_models import jit
    from pads_models.analyses import simulation
    from pads_models.flight import gyro_reference

    def kernel(self, *args):
        return self.__name__

    jit.Kernel.__call__ = timed(kernel, jit.Kernel.__call__)
    simulation.Batch.normals = timed(
        lambda self, name, shape: f"normals {name}", simulation.Batch.normals
    )
    gyro_reference.rate_estimate = timed("rate_estimate", gyro_reference.rate_estimate)
    for name in (*OTHER, "prepare"):
        key = "draw_dispersions" if name == "prepare" else name
        owner, _, attr = name.rpartition(".")
        owner = getattr(simulation, owner) if owner else simulation
        setattr(owner, attr, timed(key, getattr(owner, attr)))


def simulation_times(runs: int, hours: float, repeat: int) -> tuple[float, dict, int]:
    """(total s, exclusive s per component, run-steps) of the run with the smallest total."""
    import pads_models as pads
    from pads_models.kinds.simulation import Plan

    study = pads.load_study(
        "builtin:simulate/geo_baseline", overrides={"run.runs": runs, "run.duration": f"{hours} h"}
    )
    config = Plan(study).config
    run_steps = round(runs * config.duration_s / config.level1_s)
    instrument()
    pads.run(study)  # warm-up: loads the kernels, fills the caches
    best = None
    for _ in range(repeat):
        SPENT.clear()
        t0 = time.perf_counter()
        pads.run(study)
        total = time.perf_counter() - t0
        if best is None or total < best[0]:
            best = (total, dict(SPENT))
    return best[0], best[1], run_steps


def per_element(make, small: int = 1024, large: int = 8192, reps: int = 300) -> float:
    """ns per element of ``make(n)()``: the slope between two sizes, min of 7 timings each."""
    times = []
    for n in (small, large):
        f = make(n)
        f()
        best = float("inf")
        for _ in range(7):
            t0 = time.perf_counter()
            for _ in range(reps):
                f()
            best = min(best, (time.perf_counter() - t0) / reps)
        times.append(best)
    return (times[1] - times[0]) / (large - small) * 1e9


def operation_costs() -> dict[str, float]:
    """ns per element of each operation class (numpy ufuncs, out= arrays, L2-resident)."""
    rng = np.random.default_rng(1)

    def ufunc(u, n_in):
        def make(n):
            args = [rng.random(n) + 0.5 for _ in range(n_in)]
            out = np.empty(n)
            return lambda: u(*args, out=out)

        return make

    def normals(n):
        gen, out = np.random.default_rng(2), np.empty(n)
        return lambda: gen.standard_normal(out=out)

    add, mul = per_element(ufunc(np.add, 2)), per_element(ufunc(np.multiply, 2))
    return {
        "addmul": (add + mul) / 2,
        "div": per_element(ufunc(np.divide, 2)),
        "sqrt": per_element(ufunc(np.sqrt, 1)),
        "atan2": per_element(ufunc(np.arctan2, 2)),
        "floor": per_element(ufunc(np.floor, 1)),
        "normal": per_element(normals),
    }


def bandwidth_gb_per_s(mb: int = 256) -> float:
    """Streaming bandwidth, bytes read + written per second, of np.copyto (min of 5)."""
    a = np.ones(mb * 2**20 // 8)
    b = np.empty_like(a)
    np.copyto(b, a)
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t0)
    return 2 * a.nbytes / best / 1e9


def latencies_ns(n: int = 2_000_000) -> dict[str, float]:
    """ns per dependent operation: chains compiled by numba's JIT for this CPU (no fastmath,
    so nothing reassociated); the chains of sqrt and floor carry an add, subtracted."""
    from numba import njit

    @njit
    def add(n, c):
        x = 1.0
        for _ in range(n):
            x = x + c
        return x

    @njit
    def mul(n, c):
        x = 1.0
        for _ in range(n):
            x = x * c
        return x

    @njit
    def div(n, c):
        x = 1.0
        for _ in range(n):
            x = x / c
        return x

    @njit
    def sqrt(n, c):
        x = 2.0
        for _ in range(n):
            x = np.sqrt(x) + c
        return x

    @njit
    def floor(n, c):
        x = 2.0
        for _ in range(n):
            x = np.floor(x) + c
        return x

    out = {}
    for f in (add, mul, div, sqrt, floor):
        f(10, 1.0000001)
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            f(n, 1.0000001)
            best = min(best, time.perf_counter() - t0)
        out[f.__name__] = best / n * 1e9
    out["sqrt"] -= out["add"]
    out["floor"] -= out["add"]
    return out


def best_of(f, reps: int = 20) -> float:
    """Seconds of one call of ``f``: the minimum of ``reps``."""
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def cpu_mhz() -> float:
    """The clock /proc/cpuinfo states (the first core's)."""
    with open("/proc/cpuinfo") as f:
        return float(next(line for line in f if line.startswith("cpu MHz")).split(":")[1])


def machine(load_before: str) -> str:
    """The machine line: CPU, cores, clock, load, versions, which kernels ran."""
    import numba

    from pads_models.hardware import vehicle

    lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = next(
        (ln.split(":", 1)[1].strip() for ln in lscpu.splitlines() if "Model name" in ln), "?"
    )
    kernels = "compiled ahead of time" if vehicle._truth_kernel.compiled() else "numba JIT"
    return (
        f"{model}, {os.cpu_count()} cores, {cpu_mhz():.0f} MHz (/proc/cpuinfo); load average "
        f"{load_before} before, {load_avg()} after; Python {platform.python_version()}, numpy "
        f"{np.__version__}, numba {numba.__version__}; kernels {kernels}"
    )


def load_avg() -> str:
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--hours", type=float, default=1.0)
    args = parser.parse_args()
    load_before = load_avg()
    total_s, spent, run_steps = simulation_times(args.runs, args.hours, args.repeat)
    cost, gbps, lat, mhz = operation_costs(), bandwidth_gb_per_s(), latencies_ns(), cpu_mhz()

    ns = {key: s / run_steps * 1e9 for key, s in spent.items()}
    total = total_s / run_steps * 1e9
    names = {
        "_truth_kernel": "truth attitude (_truth_kernel)",
        "normals gyro_arw": "normals, gyro ARW (Batch.normals)",
        "_pulse_kernel": "gyro pulses (_pulse_kernel)",
        "rate_estimate": "rate estimate (rate_estimate)",
        "_propagate_kernel": "Level-1 attitude (_propagate_kernel)",
    }
    print(f"{args.runs} runs x {args.hours:g} h: {run_steps} run-steps; total {total_s:.3f} s\n")
    print(
        "| component | measured ns/run-step | floor ns/run-step | bound by | ratio"
        " | chain bound ns |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    floors, notes = {}, []
    for key, name in names.items():
        work = WORK[name]
        compute = sum(n * cost[op] for op, n in work.items() if op != "bytes")
        memory = work["bytes"] / gbps
        floors[name] = max(compute, memory)
        chain = CHAINS.get(name)
        chain_ns = sum(n * lat[op] for op, n in chain.items()) if chain else None
        bound = "compute" if compute >= memory else "memory"
        print(
            f"| {name} | {ns.get(key, 0.0):.1f} | {floors[name]:.1f} | {bound} | "
            f"{ns.get(key, 0.0) / floors[name]:.1f} | {f'{chain_ns:.1f}' if chain else '-'} |"
        )
        ops = ", ".join(f"{n} {op}" for op, n in work.items() if op != "bytes")
        notes.append(f"{name}: {ops}: compute {compute:.1f} ns; {work['bytes']} B: {memory:.1f} ns")
        if chain:
            cycles = sum(n * TYPICAL_CYCLES[op] for op, n in chain.items())
            path = ", ".join(f"{n} {op}" for op, n in chain.items())
            notes.append(
                f"  chain per run-step {path}: {cycles} cycles = {cycles / mhz * 1e3:.1f} ns at "
                f"{mhz:.0f} MHz; {chain_ns:.1f} ns at the measured latencies"
            )
    other = total - sum(ns.get(key, 0.0) for key in names)
    print(f"| other (filter, measurements, bookkeeping) | {other:.1f} | ~0 | - | - | - |")
    parts = {label: ns.get(key, 0.0) for key, label in OTHER.items()}
    parts["measurement normals"] = sum(
        v for k, v in ns.items() if k.startswith("normals ") and k != "normals gyro_arw"
    )
    parts["the rest (not timed apart): the update loop itself, results"] = other - sum(
        parts.values()
    )
    for label, value in parts.items():
        print(f"| &nbsp;&nbsp;of which {label} | {value:.1f} | | | | |")
    floor = sum(floors.values())
    print(f"| **total** | **{total:.1f}** | **{floor:.1f}** | | **{total / floor:.1f}** | |")

    print("\nper-element costs (ns): " + ", ".join(f"{op} {v:.3f}" for op, v in cost.items()))
    print(f"streaming bandwidth (np.copyto, 256 MB, read + write): {gbps:.1f} GB/s")
    print("measured latencies (ns): " + ", ".join(f"{op} {v:.2f}" for op, v in lat.items()))
    print("\n".join(notes))
    print(f"\nmachine: {machine(load_before)}")


if __name__ == "__main__":
    main()
