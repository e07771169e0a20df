#!/usr/bin/env python3
"""Study-database speed (issue 6 goals, this machine):

* ``pads runs list`` on a database of 10,000 runs: under 1 s;
* a ``pads query`` aggregating 1,000 run summaries: under 1 s.

Builds the databases from real runs (a budget run and a simulation run, copied with new ids,
manifests rewritten), then times whole processes.
Usage: .venv/bin/python benchmarks/database.py [--runs 10000] [--repeat 5]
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
    subprocess.run([PADS, "simulate", "--runs", "4", "--duration", "1h", "--db", str(db)],
                   check=True, capture_output=True)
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
    print(f"{name:58s} min {min(times):.3f} s  median {statistics.median(times):.3f} s  "
          f"max {max(times):.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        big, small = Path(tmp) / "big", Path(tmp) / "small"
        t0 = time.perf_counter()
        build(big, args.runs)
        build(small, 1000)
        print(f"built {args.runs} + 1000 runs in {time.perf_counter() - t0:.1f} s")
        show(f"pads runs list ({args.runs} runs)", timed(["runs", "list", "--db", str(big)],
                                                         args.repeat))
        show(f"pads runs list --format json ({args.runs} runs)",
             timed(["runs", "list", "--db", str(big), "--format", "json"], args.repeat))
        sql = ("SELECT kind, count(*), avg(total_sigma_arcsec), avg(steady_state_rss_arcsec) "
               "FROM runs GROUP BY kind")
        show("pads query: aggregate 1000 run summaries", timed(["query", sql, "--db", str(small)],
                                                               args.repeat))
        sql = "SELECT count(*), avg(error_rss_arcsec) FROM simulation_updates"
        show("pads query: aggregate the updates of 500 simulation runs",
             timed(["query", sql, "--db", str(small)], args.repeat))


if __name__ == "__main__":
    main()
