"""``pads export``: a stored run in the formats other tools read (CCSDS AEM, CSV, Parquet)."""

from __future__ import annotations

import click

from pads_models.db.export import AEM_VERSIONS, FORMATS, FRAMES, WHICH
from pads_models.db.store import resolve_db

from .. import completion
from ..options import db_option

EPILOG = """\b
Examples:
  pads export 20261214T040935-simulation-21e28dcd --format aem -o attitude.aem
  pads export 20261214T0409-simulation --format aem --which estimate --run 1 \\
      -o estimate.aem
  pads export 20261214T0409-simulation --format aem-xml --frame ICRF -o attitude.xml
  pads export 20261214T0409-simulation --aem-version 2.0 -o attitude_v2.aem
  pads export 20261214T0409-simulation --object-name "PADS TEST SAT" --object-id 2027-001A \\
      --originator GSFC -o named.aem
  pads export 20261214T0409-simulation --format csv --table updates -o updates.csv
  pads export 20261214T030150-budget-1a2b3c4d --format parquet --table tree -o tree.parquet
"""


@click.command(epilog=EPILOG)
@click.argument("run_id", shell_complete=completion.run_id)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(FORMATS),
    default="aem",
    show_default=True,
    help="aem: CCSDS Attitude Ephemeris Message (KVN); aem-xml: its XML form; "
    "csv, parquet: one table of the run (--table).",
)
@click.option(
    "--which",
    type=click.Choice(WHICH),
    default="truth",
    show_default=True,
    help="AEM: the true attitude or the flight software's estimate.",
)
@click.option(
    "--run",
    "mc_run",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    metavar="N",
    help="AEM: the Monte Carlo run (one of the first "
    "run.timeseries_runs, whose time series are stored).",
)
@click.option(
    "--frame",
    type=click.Choice(FRAMES),
    default="EME2000",
    show_default=True,
    help="AEM: REF_FRAME_A, the inertial frame (EME2000: GCRS with the IAU 2006 "
    "frame bias; ICRF: the GCRS axes as simulated).",
)
@click.option(
    "--aem-version",
    "version",
    type=click.Choice(AEM_VERSIONS),
    default="1.0",
    show_default=True,
    help="AEM: 1.0 (CCSDS 504.0-B-1, with ATTITUDE_DIR and "
    "QUATERNION_TYPE) or 2.0 (504.0-B-2).  A reader of "
    "version 2.0 only refuses the default 1.0: give it "
    "2.0 (and a reader of 1.0 only, 1.0).",
)
@click.option(
    "--object-name",
    metavar="NAME",
    help="AEM: OBJECT_NAME, the spacecraft [default: the study's name].",
)
@click.option(
    "--object-id",
    metavar="ID",
    default="UNKNOWN",
    show_default=True,
    help="AEM: OBJECT_ID, the international designator (YYYY-NNNP) if known.",
)
@click.option(
    "--originator",
    metavar="NAME",
    default="PADS",
    show_default=True,
    help="AEM: ORIGINATOR, the agency or operator creating the message.",
)
@click.option(
    "--table",
    metavar="NAME",
    help="csv, parquet: the run's table (pads query --tables lists them).",
)
@click.option(
    "-o",
    "--output",
    required=True,
    metavar="FILE",
    help="The file to write (its folder must exist; never inside the study database).",
)
@click.option(
    "--force",
    is_flag=True,
    help="Replace FILE if it is a regular file (a link, a device or a FIFO is never replaced).",
)
@db_option()
def command(
    run_id,
    fmt,
    which,
    mc_run,
    frame,
    version,
    object_name,
    object_id,
    originator,
    table,
    output,
    force,
    db,
):
    """Write a stored run for other tools: a simulation's attitude as a CCSDS Attitude
    Ephemeris Message (CCSDS 504.0-B-1, version 1.0, or 504.0-B-2, 2.0: EME2000 or ICRF to
    SC_BODY_1, the PADS axes, ATTITUDE_DIR = A2B, QUATERNION_TYPE = LAST in 1.0, UTC, one
    line per stored sample),
    or any run table as CSV or Parquet.  FILE is written whole or not at all; one line on
    stderr says what was written.  RUN_ID may be a unique prefix."""
    from pads_models.db.export import export

    line = export(
        resolve_db(db),
        run_id,
        output,
        fmt,
        which=which,
        run=mc_run,
        table=table,
        frame=frame,
        version=version,
        force=force,
        object_name=object_name,
        object_id=object_id,
        originator=originator,
    )
    click.echo(line, err=True)
