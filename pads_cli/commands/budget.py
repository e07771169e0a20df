"""``pads budget``: the Section 3.1 error budget from a ``pads-budget/1`` study file."""

from __future__ import annotations

import sys

import click

from pads_models.errors import PadsError

from .. import completion, present
from ..options import cache_option, execution_options, load, study_options

DEFAULT = "builtin:budget/pads_baseline"
EXIT_REPORT_DIFF = 3
EXIT_EXCEEDED = 1

EPILOG = """\b
Examples:
  pads budget                                   # Tables 3-1 to 3-4, computed
  pads budget --as-reported                     # the report's printed numbers exactly
  pads budget --set update_interval="10 min"    # every gyro row moves by its physics
  pads budget --set gra_random_drift.model=random_walk_over_interval \\
              --set gra_random_drift.arw="8.66e-4 deg/sqrt(hr)"
  pads budget --sweep update_interval="1 min:20 min:39"   # where allocations are crossed
  pads budget --set system.thermal.steady_band="10 K"     # the thermal rows by their physics
  pads budget --sweep "system.gimbal_unit.inductosyn.diameter=3 in:8 in:11"   # docs/budget.md
  pads budget --system builtin:systems/pads_1977  # on the simulated hardware (docs/systems.md)
  pads budget studies/budget/pads_photon_nea.yaml --format markdown
  pads budget --format json | jq .total
"""


@click.command(epilog=EPILOG)
@click.argument(
    "study_file", metavar="[STUDY.yaml]", required=False, shell_complete=completion.study
)
@click.option(
    "--as-reported",
    is_flag=True,
    help="Nodes with a printed sigma contribute it, reproducing the report exactly.",
)
@click.option(
    "--sweep",
    "sweep_spec",
    metavar="NAME=START:STOP:N",
    help="Tabulate the total and each element over a parameter and locate where "
    "the requirement and allocations are crossed.",
)
@click.option(
    "--top",
    type=click.IntRange(0),
    default=6,
    show_default=True,
    help="How many of the largest contributors to list.",
)
@click.option(
    "--check",
    is_flag=True,
    help=f"Exit {EXIT_REPORT_DIFF} when a computed value disagrees with the printed one "
    "and the study's known_differences do not explain it.",
)
@click.option(
    "--strict",
    is_flag=True,
    help=f"Exit {EXIT_EXCEEDED} when the requirement or an allocation is exceeded.",
)
@cache_option
@execution_options(sweeps_only=True)
@study_options(("table", "markdown", "csv", "json"))
def command(
    study_file,
    as_reported,
    sweep_spec,
    top,
    check,
    strict,
    execution,
    rerun,
    overrides,
    system,
    fmt,
    db,
    no_save,
):
    """Roll up an error budget (Sec. 3.1): system -> assembly -> source.

    STUDY.yaml is a pads-budget/1 file; without it the built-in baseline
    studies/budget/pads_baseline.yaml reproduces Tables 3-1 to 3-4.  Each node shows its
    capability sigma, allocation, linear margin and RSS headroom, share of the total
    variance and an over-allocation flag; values printed in the report are checked (the
    check is off while --set overrides or --system are active).  Units: arcsec, 1 sigma per axis.
    """
    study = load(study_file, DEFAULT, "budget", overrides=overrides, system=system)
    if study.sweep is not None and fmt in ("csv", "markdown"):
        raise PadsError(f"a sweep prints its summary as a table or JSON, not {fmt}")
    result = present.run(
        study,
        db=db,
        no_save=no_save,
        execution=execution,
        rerun=rerun,
        label="budget",
        as_reported=as_reported,
        sweep_spec=sweep_spec,
        top=top,
    )
    present.show(result, fmt)
    summaries = [c.summary for c in result.cases] if study.sweep is not None else [result.summary()]
    if check and any(s.get("report_diffs") for s in summaries):
        sys.exit(EXIT_REPORT_DIFF)
    if strict and any(
        s.get("requirement_met") is False or s.get("over_allocation") for s in summaries
    ):
        sys.exit(EXIT_EXCEEDED)
