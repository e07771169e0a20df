"""``pads covariance``: linear covariance analysis of a simulation study."""

from __future__ import annotations

import sys

import click

from .. import completion, present
from ..options import cache_option, execution_options, load, study_options

DEFAULT = "builtin:simulate/geo_baseline"
EXIT_FAILED = 1  # the analysis stopped (its covariance lost positive definiteness)

EPILOG = """\b
Examples:
  pads covariance                                  # the Table 3-6 baseline, 2 h
  pads covariance studies/simulate/table_3_7/sensor_bias_3.yaml
  pads covariance --check-mc 200                   # beside a 200-run Monte Carlo
  pads covariance --set tracker.sensor_bias="0 arcsec" --format json
  pads covariance --duration 6h
  pads covariance --system builtin:systems/pads_1977_specification   # Table 3-1's hardware
"""


@click.command(epilog=EPILOG)
@click.argument(
    "study_file", metavar="[STUDY.yaml]", required=False, shell_complete=completion.study
)
@click.option("--duration", metavar="TIME", help="Analysed time, e.g. 6h [run.duration].")
@click.option(
    "--check-mc",
    "check_mc",
    type=click.IntRange(min=0),
    default=0,
    metavar="N",
    help="Also run an N-run Monte Carlo (2 to 100,000 runs, not saved) and compare it "
    "update by update.",
)
@cache_option
@execution_options(sweeps_only=True)
@study_options(("table", "json"))
def command(study_file, duration, check_mc, execution, rerun, overrides, system, fmt, db, no_save):
    """Linear covariance (consider) analysis of a pads-simulation/1 study (Sec. 3.2): along
    the nominal trajectory and star schedule of `pads simulate`, with the flight filter's own
    gains, the covariance of the true attitude error after each update, the filter's own, the
    expected NEES, and each error source's share of the true variance (the shares add up to
    it).  One deterministic pass instead of a Monte Carlo; --check-mc N runs one beside it.

    Without STUDY.yaml it analyses studies/simulate/geo_baseline.yaml (Table 3-6).  Takes
    the same study files as `pads simulate` (their expectations are the simulation's and are
    left out) or pads-covariance/1 files; saves the per-update and per-source tables
    (`pads plot RUN_ID` draws the Figure 3-2 style plot).  Exits 1 when the analysis stops
    (a covariance no longer positive definite: the time and reason are printed, and saved
    with the run).
    """
    pairs = [(f"--duration {duration}", f"run.duration={duration}")] if duration else []
    study = load(study_file, DEFAULT, "covariance", pairs, overrides, system)
    result = present.run(
        study,
        db=db,
        no_save=no_save,
        execution=execution,
        rerun=rerun,
        label="covariance",
        check_mc=check_mc,
    )
    present.show(result, fmt)
    if getattr(result, "failure", None):
        sys.exit(EXIT_FAILED)
