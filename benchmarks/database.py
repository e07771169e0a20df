#!/usr/bin/env python3
"""Study-database speed (issue 6 goals, this machine):

* ``pads runs list`` on a database of 10,000 runs: under 1 s;
* a ``pads query`` aggregating 1,000 run summaries: under 1 s;

and the peak memory (resident set) of queries built to exhaust it (issue 18): a billion rows
asked for, and a billion rows sorted.  Each runs as its own process, sampled with psutil,
and is killed if it passes ``--cap-gib`` (a pads without the limits would take the machine).

Builds the databases from real runs (a budget run and a simulation run, copied with new ids,
manifests rewritten), then times whole processes.
Usage: .venv/bin/python benchmarks/database.py [--runs 10000] [--repeat 5] [--memory-only]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PADS = str(Path(sys.executable).with_name("pads"))


def build(db: Path, n: int) -> None:
    """``n`` runs: half budget, half simulation, copies of two real runs."""
    subprocess.run([PADS, "budget", "--db", str(db)], check=True, capture_output=True)
    subprocess.run(
        [PADS, "simulate", "--runs", "4", "--duration", "1h", "--db", str(db)],
        check=True,
        capture_output=True,
    )
    templates = sorted((db / "runs").iterdir())
    for i in range(n - len(templates)):
        src = templates[i % len(templates)]
        run_id = f"20260101T{i // 3600 % 24:02d}{i // 60 % 60:02d}{i % 60:02d}-x{i:06d}"
        dst = db / "runs" / run_id
        shutil.copytree(src, dst)
        m = json.loads((dst / "manifest.json").read_text())
        m.update(run_id=run_id, started=f"2026-01-01T00:00:{i % 60:02d}.{i % 1000:03d}Z")
        (dst / "manifest.json").write_text(json.dumps(m))


def timed(args: list[str], repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([PADS, *args], check=True, capture_output=True)
        out.append(time.perf_counter() - t0)
    return out


def show(name: str, times: list[float]) -> None:
    print(
        f"{name:58s} min {min(times):.3f} s  median {statistics.median(times):.3f} s  "
        f"max {max(times):.3f} s"
    )


MEMORY_QUERIES = {
    "a billion rows (SELECT * FROM range(1000000000))": "SELECT * FROM range(1000000000)",
    "a billion rows sorted (... ORDER BY -range)": (
        "SELECT * FROM range(1000000000) ORDER BY -range"
    ),
}


def peak_rss(args: list[str], cap_bytes: int) -> tuple[float, float, str]:
    """(peak resident set in GiB, seconds, how it ended) of ``pads ARGS``, sampled every
    10 ms; killed once it passes ``cap_bytes``."""
    import psutil

    t0 = time.perf_counter()
    proc = subprocess.Popen([PADS, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    watched, peak, capped = psutil.Process(proc.pid), 0, False
    while proc.poll() is None:
        try:
            peak = max(peak, watched.memory_info().rss)
        except psutil.NoSuchProcess:
            break
        if peak > cap_bytes:
            proc.kill()
            capped = True
        time.sleep(0.01)
    err = proc.communicate()[1].decode().strip().splitlines()
    seconds = time.perf_counter() - t0
    ended = (
        f"killed at the {cap_bytes / 2**30:g} GiB cap"
        if capped
        else f"exit {proc.returncode}" + (f": {err[-1][:90]}" if err else "")
    )
    return peak / 2**30, seconds, ended


def memory(db: Path, cap_gib: float) -> None:
    for name, sql in MEMORY_QUERIES.items():
        gib, seconds, ended = peak_rss(["query", sql, "--db", str(db)], int(cap_gib * 2**30))
        print(f"{name:58s} peak {gib:.2f} GiB  {seconds:.1f} s  {ended}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--memory-only", action="store_true")
    parser.add_argument("--cap-gib", type=float, default=4.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.memory_only:
            build(Path(tmp) / "db", 2)
            memory(Path(tmp) / "db", args.cap_gib)
            return
        big, small = Path(tmp) / "big", Path(tmp) / "small"
        t0 = time.perf_counter()
        build(big, args.runs)
        build(small, 1000)
        print(f"built {args.runs} + 1000 runs in {time.perf_counter() - t0:.1f} s")
        show(
            f"pads runs list ({args.runs} runs)",
            timed(["runs", "list", "--db", str(big)], args.repeat),
        )
        show(
            f"pads runs list --format json ({args.runs} runs)",
            timed(["runs", "list", "--db", str(big), "--format", "json"], args.repeat),
        )
        sql = (
            "SELECT kind, count(*), avg(total_sigma_arcsec), avg(steady_state_rss_arcsec) "
            "FROM runs GROUP BY kind"
        )
        show(
            "pads query: aggregate 1000 run summaries",
            timed(["query", sql, "--db", str(small)], args.repeat),
        )
        sql = "SELECT count(*), avg(error_rss_arcsec) FROM simulation_updates"
        show(
            "pads query: aggregate the updates of 500 simulation runs",
            timed(["query", sql, "--db", str(small)], args.repeat),
        )
        memory(small, args.cap_gib)


if __name__ == "__main__":
    main()
