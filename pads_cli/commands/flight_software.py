"""``pads flight-software``: the Section 5 flight computer from a ``pads-flight-software/1``
study file.

Analyses (``--analysis``, one per run): ``sizing`` (Table 5-1 regenerated and re-sized for
the study's configuration and processor), ``roundoff`` (word length and round-off of the
Level-1 attitude algorithm, Figure 5-4) and ``commutation`` (the rate-held-constant update
against the true rotation, Figure 5-5).
"""

from __future__ import annotations

import click

from pads_models.kinds.flight_software import ANALYSES, DEFAULT_ANALYSIS

from .. import completion, present
from ..options import cache_option, execution_options, load, study_options

DEFAULT = "builtin:flight_software/pads_table_5_1"
DEFAULTS = {
    "roundoff": "builtin:flight_software/roundoff",  # per analysis, else DEFAULT
    "commutation": "builtin:flight_software/commutation",
}

EPILOG = """\b
Examples:
  pads flight-software                                # Table 5-1: the report's rates, the DPA
  pads flight-software --analysis sizing --format json
  pads flight-software studies/flight_software/pads_as_simulated.yaml
  pads flight-software --set sizing.n_states=9        # three calibration states more
  pads flight-software --set processor.mips=1         # the study's processor at 1 MIPS
  pads flight-software --set sizing.n_catalog_stars=24 --set sizing.level2_period="5 min"
  pads flight-software --set processor.word_bits=4    # an error: words are 8 to 64 bits
  pads flight-software --analysis roundoff            # Figure 5-4: 16/24/32-bit, float32, 2 h
  pads flight-software --analysis roundoff --set roundoff.word_bits=[28,32,36] \\
      --set roundoff.arithmetic=fixed --set roundoff.rounding=round
  pads flight-software --analysis commutation         # Figure 5-5: limit cycle and coning
  pads flight-software --analysis commutation --set "commutation.coning.frequency=0.2 Hz"
  pads flight-software --analysis sizing --system builtin:systems/pads_1977   # a system's DPA
"""


@click.command(epilog=EPILOG)
@click.argument(
    "study_file", metavar="[STUDY.yaml]", required=False, shell_complete=completion.study
)
@click.option(
    "--analysis",
    type=click.Choice(ANALYSES),
    default=DEFAULT_ANALYSIS,
    show_default=True,
    help="The analysis to run.",
)
@cache_option
@execution_options(sweeps_only=True)
@study_options(("table", "json"))
def command(study_file, analysis, execution, rerun, overrides, system, fmt, db, no_save):
    """Flight computer analysis (Sec. 5).

    STUDY.yaml is a pads-flight-software/1 file; without it
    studies/flight_software/pads_table_5_1.yaml sizes the flight software at Table 5-1's
    conditions (3 gyros, 6 states, Levels 1/2/3 at 5/s, 1/s and 1/30 s, 50 catalogue
    stars) on the report's processor (16-bit words, 32-bit arithmetic, 10 us short
    instruction).  --analysis sizing prints Table 5-1 beside pads' own operation counts per
    function, the totals in equivalent adds/s, the load and margin on the report's
    processor and on the study's, and why the counts differ.  --analysis roundoff (without
    STUDY.yaml: studies/flight_software/roundoff.yaml) runs
    the Level-1 attitude algorithm on the same gyro pulses in each arithmetic of the
    study's roundoff: section (fixed point of N-bit words with rounding or truncation,
    float32; renormalisation every K cycles or never) against float64, and prints the
    attitude error each adds over the run and per update interval.  --analysis
    commutation (without STUDY.yaml: studies/flight_software/commutation.yaml) runs the
    closed-form update with the rate held constant over each Level-1 interval against the
    true rotation, under the limit cycle and under coning, per Level-1 period, with the
    classical coning drift beside it.
    """
    study = load(
        study_file,
        DEFAULTS.get(analysis, DEFAULT),
        "flight-software",
        overrides=overrides,
        system=system,
    )
    result = present.run(
        study,
        db=db,
        no_save=no_save,
        execution=execution,
        rerun=rerun,
        label="flight-software",
        analysis=analysis,
    )
    present.show(result, fmt)
