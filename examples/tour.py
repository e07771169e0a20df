#!/usr/bin/env python3
"""A tour of the pads library (docs/api.md): a budget what-if, star availability in a
sun-synchronous orbit, and a 50-run closed-loop simulation, with their figures.

    python examples/tour.py [OUTPUT_FOLDER]        (default: ./tour-output)

Runs from any folder: the studies are the built-in ones.  The test suite runs it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pads_models as pads


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)

    # 1. The Table 3-1 budget, and the same budget with a 10-minute update.
    baseline = pads.run("builtin:budget/pads_baseline")
    slower = pads.run(
        pads.load_study("builtin:budget/pads_baseline", {"update_interval": "10 min"})
    )
    gra = {e.id: e for e in slower.elements}["gra"]
    print(
        f"budget total {baseline.total.sigma_arcsec:.3f} arcsec at 5 min, "
        f"{slower.total.sigma_arcsec:.3f} at 10 min (requirement "
        f"{slower.requirement_arcsec:.2f}); gyro reference {gra.sigma_arcsec:.2f} against "
        f"its allocation {gra.allocation_arcsec:.1f}: over = {gra.over_allocation}"
    )
    swept = pads.run("builtin:budget/pads_baseline", sweep_spec="update_interval=1 min:20 min:20")
    for c in swept.sweep.crossings:
        print(f"  {c.id} {c.direction} its {c.limit} at {c.at:.2f} min")
    swept.figures()["sweep.png"].savefig(out / "budget_sweep.png")

    # 2. Star availability along an 800 km sun-synchronous orbit for a day.
    leo = pads.run(pads.load_study("builtin:availability/sso_800km", {"span.step": "60 s"}))
    print(
        f"LEO availability: mean {leo.mean_available:.1f} stars, three separated stars "
        f"{100 * leo.fraction_ge3_separated:.1f} % of the time, longest gap "
        f"{leo.longest_gap_s:.0f} s"
    )
    leo.figure().savefig(out / "availability_leo.png")

    # 3. The Table 3-6 simulation, 50 runs on two worker processes.
    sim = pads.run(pads.load_study("builtin:simulate/geo_baseline", {"run.runs": 50}), workers=2)
    m = sim.metrics
    print(
        f"simulation: steady-state RSS error {m.steady_state_rss_arcsec:.2f} arcsec "
        f"(requirement met: {sim.requirements.attitude_met}), final bias error "
        f"{m.final_bias_error_deg_per_hr:.4f} deg/hr, NEES {m.nees_mean:.1f}"
    )
    updates = sim.tables()["updates"]
    late = updates[updates["t_s"] >= 3600]
    print(
        f"  {len(updates)} update rows; after 1 h the RSS error has median "
        f"{late['error_rss_arcsec'].median():.2f} arcsec"
    )
    sim.figure().savefig(out / "figure_3_2.png")
    print(f"figures in {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "tour-output"))
