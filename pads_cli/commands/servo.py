"""``pads servo-design``: the Section 3.3 gimbal servo from a ``pads-servo/1`` study file.

Analyses (all by default; ``--analysis`` picks some): ``tables`` (Tables 3-8/3-9 and
Figure 3-9), ``anomalies`` (Sec. 3.3.2 leakage with Figure 3-11, ripple, spikes),
``bending`` (Figure 3-13 and the filter options' margins) and ``synthesis`` (Sec. 3.3.3,
CasADi/IPOPT, verified in the friction simulation).
"""

from __future__ import annotations

import click

from pads_models.kinds.servo import ANALYSES, GIMBALS

from .. import completion, present
from ..options import cache_option, execution_options, load, study_options

DEFAULT = "builtin:servo/pads_sta"

EPILOG = """\b
Examples:
  pads servo-design                                  # everything, inner and outer gimbals
  pads servo-design --analysis tables                # Tables 3-8/3-9 and Figure 3-9 only
  pads servo-design --analysis synthesis --gimbal inner --format json
  pads servo-design --set lead_ratio=1.47            # the limit-cycle amplitude moves
  pads servo-design --set objective=friction_transient --analysis synthesis
  pads servo-design --set synthesis.limits.tach_min="0.1 V"   # infeasible: names the conflict
  pads servo-design --analysis tables --system builtin:systems/pads_1977   # a system's gimbals
"""


@click.command(epilog=EPILOG)
@click.argument(
    "study_file", metavar="[STUDY.yaml]", required=False, shell_complete=completion.study
)
@click.option(
    "--analysis",
    "analyses",
    multiple=True,
    type=click.Choice(ANALYSES),
    help="Run only this analysis (repeatable) [default: all].",
)
@click.option(
    "--gimbal",
    type=click.Choice(tuple(GIMBALS)),
    default="both",
    show_default=True,
    help="Gimbal(s) to synthesise.",
)
@click.option(
    "--strict", is_flag=True, help="Exit 1 when a requirement the study states is not met."
)
@cache_option
@execution_options(sweeps_only=True)
@study_options(("table", "json"))
def command(
    study_file, analyses, gimbal, strict, execution, rerun, overrides, system, fmt, db, no_save
):
    """Gimbal servo analysis and synthesis (Sec. 3.3).

    STUDY.yaml is a pads-servo/1 file; without it studies/servo/pads_sta.yaml reproduces
    Tables 3-8 and 3-9, Figures 3-9, 3-11 and 3-13, the Sec. 3.3.2 anomaly figures and the
    Sec. 3.3.3 design for the inner and outer gimbals.  Transients are in arcsec; the
    printed gains are in the report's units (ft-lb, V).
    """
    study = load(study_file, DEFAULT, "servo", overrides=overrides, system=system)
    result = present.run(
        study,
        db=db,
        no_save=no_save,
        execution=execution,
        rerun=rerun,
        label="servo-design",
        analyses=list(analyses),
        gimbal=gimbal,
    )
    present.show(result, fmt)
    present.exit_if_not_met(result, strict)
