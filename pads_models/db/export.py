"""A stored run in the formats other tools read: a simulation's attitude as a CCSDS Attitude
Ephemeris Message (AEM, CCSDS 504.0-B Attitude Data Messages), any run table as CSV or
Parquet (``pads export``).

The AEM is written in its version 1.0 form (504.0-B-1) by default, which states the
conventions in its metadata: ``ATTITUDE_DIR = A2B`` and ``QUATERNION_TYPE = LAST``;
version 2.0 (504.0-B-2) dropped both keywords and fixed the same direction (REF_FRAME_A
to REF_FRAME_B) and order (Q1 Q2 Q3 QC), and names the XML state ``quaternionEphemeris``
(``quaternionState`` in 1.0).  The ADM quaternion
"from frame A to frame B" (504.0-B-2 annex F2) has the frame transformation matrix
X_B = M_BA(Q) X_A with the same formula as the report's A(p) (Figure 5-3), so with
A = the inertial frame and B = the PADS axes (``SC_BODY_1``) the data lines carry
(Q1, Q2, Q3, QC) = (xi, eta, zeta, chi), scalar last.  pads' ECI axes are GCRS (the ICRS
orientation, pads_models/ground/astro.py); ``frame="EME2000"`` (the default) turns them
into the mean equator and equinox of J2000 with the IAU 2006 frame bias (23 mas),
``frame="ICRF"`` writes the stored quaternions as they are.

The attitude comes from the run's time series (``timeseries.mcap``, the first
``run.timeseries_runs`` Monte Carlo runs, one sample per ``run.decimation``): the truth or
the flight software's estimate.  Times are UTC: the MCAP log times are the study's epoch
plus the simulated time, so a leap second inside the span is not shown as 23:59:60.
The attitude read back is checked (``_check_attitude``: unit quaternions at increasing
times) and every header and metadata value is one printable line (``_line``), so nothing
stored can add a keyword.  Every file is written by ``pads_models.outputs``: whole or not
at all, never inside the database, never over anything but a regular file.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from pathlib import Path

from pads_models import __version__
from pads_models.db.store import RunEntry, find_run, utc_now
from pads_models.errors import EnvironmentRefused, PadsError
from pads_models.outputs import check_output, write_output

FORMATS = ("aem", "aem-xml", "csv", "parquet")
WHICH = ("truth", "estimate")
FRAMES = ("EME2000", "ICRF")
AEM_VERSIONS = ("1.0", "2.0")
BODY_FRAME = "SC_BODY_1"
# |norm - 1| of a quaternion read back: the truth is normalised to 3e-16; the estimate as the
# flight arithmetic leaves it: 1.4e-9 in 32-bit fixed point, 3.6e-7 in 24-bit, 6.6e-5 in 16,
# 1.1e-3 in 12 (measured, 3-hour runs), so about 2e-2 in the shortest words (8 bits)
UNIT_TOLERANCE = {"truth": 1e-6, "estimate": 5e-2}
_FIELD = {"truth": "p_true", "estimate": "p_hat"}


@dataclass(frozen=True)
class AttitudeSeries:
    """One Monte Carlo run's attitude as stored: UTC times (Unix nanoseconds), simulated
    time (s) and the Euler symmetric parameters (n, 4), scalar last, ECI (GCRS) -> PADS."""

    run_id: str
    run: int
    which: str
    time_unix_ns: list[int]
    t_s: list[float]
    p: list[list[float]]
    study: str
    title: str
    note: str = ""  # why the series stops early (a failed run's estimate)


def stored_runs(entry: RunEntry) -> list[int]:
    """The Monte Carlo runs whose time series a simulation run holds (none without
    ``timeseries.mcap``); a file whose summary does not hold is a one-line error."""
    if not any(f["name"] == "timeseries.mcap" for f in entry.manifest["files"]):
        return []
    from pads_models.kinds.timeseries import stored_attitude_runs

    return _series(entry, stored_attitude_runs)


def _series(entry: RunEntry, read, *args):
    """``read(path, *args)`` of the run's time series, its failures as one line."""
    from pads_models.kinds.timeseries import Damaged

    path = entry.file("timeseries.mcap")
    try:
        return read(path, *args)
    except Damaged as exc:
        raise PadsError(f"{entry.run_id}: timeseries.mcap cannot be read ({exc})") from None
    except OSError as exc:
        raise EnvironmentRefused(f"{path}: cannot read: {exc.strerror or exc}") from None


def _simulation(entry: RunEntry) -> RunEntry:
    entry = entry.require_usable()
    kind = entry.manifest["kind"]
    if kind != "simulation":
        raise PadsError(
            f"{entry.run_id}: a {kind} run holds no attitude; an AEM is "
            "exported from a simulation run (pads simulate)"
        )
    return entry


def _span(runs: list[int]) -> str:
    if not runs:
        return "none"
    if runs == list(range(runs[0], runs[-1] + 1)) and len(runs) > 2:
        return f"{runs[0]} to {runs[-1]}"
    return ", ".join(map(str, runs))


def read_attitude(db: Path, run_id: str, run: int = 0, which: str = "truth") -> AttitudeSeries:
    """The attitude of Monte Carlo run ``run`` of a stored simulation run: the truth or the
    estimate (``which``), from its MCAP time series (checked against its sha256)."""
    return entry_attitude(find_run(Path(db), run_id), run, which)


def entry_attitude(entry: RunEntry, run: int = 0, which: str = "truth") -> AttitudeSeries:
    """``read_attitude`` of a run already found."""
    if which not in WHICH:
        raise PadsError(f"which {which!r}: expected one of {', '.join(WHICH)}")
    entry = _simulation(entry)
    held = stored_runs(entry)
    if run not in held:
        why = (
            "it holds no time series (run.timeseries_runs = 0)"
            if not held
            else f"its time series holds runs {_span(held)} only (the first run.timeseries_runs)"
        )
        raise PadsError(f"{entry.run_id}: Monte Carlo run {run} was not stored: {why}")
    from pads_models.kinds.timeseries import read_topic

    stored = _series(entry, read_topic, f"/run_{run:04d}/attitude")
    try:
        times = [t for t, _ in stored]
        t_s = [float(body["t_s"]) for _, body in stored]
        p = [body[_FIELD[which]] for _, body in stored]
    except (KeyError, TypeError, ValueError) as exc:  # a JSON message of other fields
        raise PadsError(
            f"{entry.run_id}: timeseries.mcap cannot be read (an attitude "
            f"message without a field or a number: {exc})"
        ) from None
    note = ""
    failed = _failure(entry, run)
    if failed:
        at_s, reason = failed
        if which == "estimate":  # after the failure the filter is reset, not estimating
            keep = [k for k, t in enumerate(t_s) if t <= at_s and _finite(p[k])]
            times, t_s, p = ([x[k] for k in keep] for x in (times, t_s, p))
            note = (
                f"run {run} failed at t = {at_s:g} s ({reason}): its estimate is given up to then"
            )
        else:
            note = f"run {run} failed at t = {at_s:g} s ({reason}); the truth goes on"
    _check_attitude(entry.run_id, run, which, times, t_s, p)
    p = [[float(v) for v in q] for q in p]
    m = entry.manifest
    return AttitudeSeries(
        entry.run_id, run, which, times, t_s, p, m.get("study", ""), m.get("title", ""), note
    )


def _check_attitude(run_id: str, run: int, which: str, times: list, t_s: list, p: list) -> None:
    """What was read back is an attitude history: four finite numbers of norm 1 (within
    ``UNIT_TOLERANCE``) at increasing times."""
    import math

    for k, (t, q) in enumerate(zip(t_s, p, strict=True)):
        where = f"{run_id}: run {run} has no {which} attitude at t = {t:g} s"
        if not _finite(q):
            raise PadsError(f"{where} (not a number in its time series)")
        norm = math.sqrt(sum(v * v for v in q))
        if abs(norm - 1) > UNIT_TOLERANCE[which]:
            raise PadsError(
                f"{where}: its quaternion's norm is {norm:.9g}, not 1 (a damaged time series)"
            )
        if k and times[k] <= times[k - 1]:
            raise PadsError(
                f"{where}: its time does not follow the one before (a damaged time series)"
            )


def _finite(q) -> bool:
    import math

    return (
        isinstance(q, list)
        and len(q) == 4
        and all(isinstance(v, (int, float)) and math.isfinite(v) for v in q)
    )


def _failure(entry: RunEntry, run: int) -> tuple[float, str] | None:
    """(time, reason) of a Monte Carlo run that failed, from the run's ``runs`` table."""
    import math

    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    if not any(f["name"] == "runs.parquet" for f in entry.manifest["files"]):
        return None
    try:
        table = pq.read_table(
            entry.file("runs.parquet"), columns=["run", "status", "failure", "failed_at_s"]
        )
        rows = table.filter(pc.equal(table["run"], run)).to_pylist()
    except (pa.ArrowException, KeyError) as exc:  # a manifest rewritten to agree
        raise PadsError(
            f"{entry.run_id}: runs.parquet cannot be read ({' '.join(str(exc).split())[:200]})"
        ) from None
    if (
        not rows
        or rows[0]["status"] == "ok"
        or rows[0]["failed_at_s"] is None
        or not math.isfinite(rows[0]["failed_at_s"])
    ):
        return None
    return float(rows[0]["failed_at_s"]), rows[0]["failure"] or rows[0]["status"]


def frame_bias_esp():
    """p_b with A(p_b) = the IAU 2006 frame bias matrix (GCRS -> mean J2000, EME2000)."""
    import erfa

    from pads_models.ground.rotations import esp_from_dcm

    rb, _, _ = erfa.bp06(2451545.0, 0.0)
    return esp_from_dcm(rb)


def quaternions(series: AttitudeSeries, frame: str = "EME2000"):
    """(Q1, Q2, Q3, QC) from ``frame`` to the PADS axes, (n, 4): the stored ESP (ICRF), or
    composed with the frame bias (EME2000), A(q) = A(p) B^T, keeping the sign of p."""
    import numpy as np

    from pads_models.ground.rotations import esp_conjugate, esp_multiply

    if frame not in FRAMES:
        raise PadsError(f"frame {frame!r}: expected one of {', '.join(FRAMES)}")
    p = np.asarray(series.p, dtype=float).reshape(-1, 4)
    if frame == "ICRF":
        return p
    return esp_multiply(p, esp_conjugate(frame_bias_esp()))


def utc_text(unix_ns: int) -> str:
    """ISO UTC time to the microsecond (CCSDS 'YYYY-MM-DDThh:mm:ss.dddddd', no zone)."""
    seconds, ns = divmod(int(unix_ns), 1_000_000_000)
    stamp = datetime(1970, 1, 1, tzinfo=timezone.utc) + timedelta(
        seconds=seconds, microseconds=round(ns / 1000)
    )
    return stamp.strftime("%Y-%m-%dT%H:%M:%S.%f")


def _creation(created: str | None) -> str:
    return (created or utc_now()).replace("Z", "")


def _line(value, what: str, limit: int | None = None) -> str:
    """A KVN/XML value: one line of printable characters (a control character, a line break
    above all, would start a keyword of its own), of up to ``limit`` if given."""
    text = str(value).strip()
    if not text or not text.isprintable() or (limit is not None and len(text) > limit):
        raise PadsError(
            f"{what} {value!r}: expected "
            + (f"up to {limit} " if limit is not None else "")
            + "printable characters on one line"
        )
    return text


def _name(value: str, option: str) -> str:
    """A name (OBJECT_NAME, OBJECT_ID, ORIGINATOR): ``_line`` of up to 100 characters."""
    return _line(value, option, 100)


def aem_fields(
    series: AttitudeSeries,
    frame: str = "EME2000",
    created: str | None = None,
    version: str = "1.0",
    *,
    object_name: str | None = None,
    object_id: str = "UNKNOWN",
    originator: str = "PADS",
) -> tuple[list, list, list]:
    """The AEM's header and metadata (KEY, value) pairs, in the standard's order, and its
    data rows (epoch text, Q1, Q2, Q3, QC).  ``object_name`` is the study's name unless
    given; ``object_id`` the international designator (YYYY-NNNP) if known."""
    note = _line(series.note, f"{series.run_id}: failure note") if series.note else ""
    if not series.time_unix_ns:
        raise PadsError(
            f"{series.run_id}: run {series.run} has no attitude samples"
            + (f" ({note})" if note else "")
        )
    q = quaternions(series, frame)
    epochs = [utc_text(t) for t in series.time_unix_ns]
    if version not in AEM_VERSIONS:
        raise PadsError(f"AEM version {version!r}: expected one of {', '.join(AEM_VERSIONS)}")
    header = [
        ("CCSDS_AEM_VERS", version),
        (
            "COMMENT",
            _line(
                f"pads {__version__}: {series.which} attitude of Monte Carlo "
                f"run {series.run} of {series.run_id}",
                "run id",
            ),
        ),
        *(
            [("COMMENT", _line(series.title or series.study, f"{series.run_id}: study title"))]
            if series.title or series.study
            else []
        ),
        *([("COMMENT", note)] if note else []),
        ("CREATION_DATE", _line(_creation(created), "creation date")),
        ("ORIGINATOR", _name(originator, "originator")),
    ]
    frame_note = (
        "GCRS axes rotated by the IAU 2006 frame bias"
        if frame == "EME2000"
        else "GCRS axes, as simulated"
    )
    meta = [
        (
            "COMMENT",
            f"REF_FRAME_A {frame}: {frame_note}; REF_FRAME_B {BODY_FRAME}: the PADS reference axes",
        ),
        ("COMMENT", "Q = (xi, eta, zeta, chi) of the report: X_B = M_BA(Q) X_A"),
        ("OBJECT_NAME", _name(object_name or series.study or "PADS", "object name")),
        ("OBJECT_ID", _name(object_id, "object id")),
        ("CENTER_NAME", "EARTH"),
        ("REF_FRAME_A", frame),
        ("REF_FRAME_B", BODY_FRAME),
        ("ATTITUDE_DIR", "A2B"),
        ("TIME_SYSTEM", "UTC"),
        ("START_TIME", epochs[0]),
        ("STOP_TIME", epochs[-1]),
        ("ATTITUDE_TYPE", "QUATERNION"),
        ("QUATERNION_TYPE", "LAST"),
    ]
    if version != "1.0":  # 504.0-B-2 annex J, changes 5 and 7
        meta = [(k, v) for k, v in meta if k not in ("ATTITUDE_DIR", "QUATERNION_TYPE")]
    rows = [(e, *map(float, qi)) for e, qi in zip(epochs, q, strict=True)]
    return header, meta, rows


def _number(v: float) -> str:
    return f"{v:18.15f}"


def aem_kvn(
    series: AttitudeSeries,
    frame: str = "EME2000",
    created: str | None = None,
    version: str = "1.0",
    **names,
) -> str:
    """The AEM in Keyword = Value Notation (``names``: as ``aem_fields``)."""
    header, meta, rows = aem_fields(series, frame, created, version, **names)
    kv = [f"{k} {v}" if k == "COMMENT" else f"{k} = {v}" for k, v in header]
    lines = [
        *kv,
        "",
        "META_START",
        *[f"{k} {v}" if k == "COMMENT" else f"{k} = {v}" for k, v in meta],
        "META_STOP",
        "",
        "DATA_START",
        *[f"{e} " + " ".join(_number(v) for v in qs) for e, *qs in rows],
        "DATA_STOP",
    ]
    return "\n".join(lines) + "\n"


def aem_xml(
    series: AttitudeSeries,
    frame: str = "EME2000",
    created: str | None = None,
    version: str = "1.0",
    **names,
) -> str:
    """The AEM in its XML form (NDM/XML, the ``aem`` element)."""
    from xml.sax.saxutils import escape

    header, meta, rows = aem_fields(series, frame, created, version, **names)
    state = "quaternionState" if version == "1.0" else "quaternionEphemeris"

    def element(k, v, indent):
        return f"{' ' * indent}<{k}>{escape(str(v))}</{k}>"

    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<aem id="CCSDS_AEM_VERS" version="{version}">',
        "  <header>",
        *[element(k, v, 4) for k, v in header if k != "CCSDS_AEM_VERS"],
        "  </header>",
        "  <body>",
        "    <segment>",
        "      <metadata>",
        *[element(k, v, 8) for k, v in meta],
        "      </metadata>",
        "      <data>",
    ]
    for e, *qs in rows:
        out += [
            "        <attitudeState>",
            f"          <{state}>",
            element("EPOCH", e, 12),
            "            <quaternion>",
            *[element(k, repr(v), 14) for k, v in zip(("Q1", "Q2", "Q3", "QC"), qs, strict=True)],
            "            </quaternion>",
            f"          </{state}>",
            "        </attitudeState>",
        ]
    out += ["      </data>", "    </segment>", "  </body>", "</aem>"]
    return "\n".join(out) + "\n"


def table_bytes(db: Path, run_id: str, table: str, fmt: str) -> tuple[bytes, str]:
    """One of a run's Parquet tables as CSV or Parquet bytes, and the run's full id."""
    entry = find_run(Path(db), run_id).require_usable()
    names = [f["name"][:-8] for f in entry.manifest["files"] if f["name"].endswith(".parquet")]
    if table not in names:
        raise PadsError(
            f"{entry.run_id}: no table {table!r}; this "
            f"{entry.manifest['kind']} run holds "
            f"{', '.join(names) if names else 'no tables'}"
        )
    path = entry.file(f"{table}.parquet")
    if fmt == "parquet":
        return path.read_bytes(), entry.run_id
    import io

    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    buffer = io.BytesIO()
    pacsv.write_csv(pq.read_table(path), buffer)
    return buffer.getvalue(), entry.run_id


def export(
    db: Path,
    run_id: str,
    output: str | Path,
    fmt: str = "aem",
    *,
    which: str = "truth",
    run: int = 0,
    table: str | None = None,
    frame: str = "EME2000",
    version: str = "1.0",
    force: bool = False,
    created: str | None = None,
    object_name: str | None = None,
    object_id: str = "UNKNOWN",
    originator: str = "PADS",
) -> str:
    """Write a stored run in ``fmt`` to ``output``: ``aem`` (KVN) or ``aem-xml``, the
    attitude of Monte Carlo run ``run`` (``which``: truth or estimate) of a simulation run;
    ``csv`` or ``parquet``, its table ``table``.  Returns one line saying what was written."""
    if fmt not in FORMATS:
        raise PadsError(f"format {fmt!r}: expected one of {', '.join(FORMATS)}")
    path = check_output(output, force=force, db=db)
    if fmt in ("csv", "parquet"):
        if not table:
            raise PadsError(f"--format {fmt} exports one table: give --table NAME")
        data, full_id = table_bytes(db, run_id, table, fmt)
        write_output(path, data, force=force, db=db)
        return f"wrote {path}: table {table} of {full_id} ({fmt}, {len(data)} bytes)"
    if table:
        raise PadsError(f"--table is for --format csv or parquet, not {fmt}")
    series = read_attitude(db, run_id, run, which)
    if version not in AEM_VERSIONS:
        raise PadsError(f"AEM version {version!r}: expected one of {', '.join(AEM_VERSIONS)}")
    text = (aem_kvn if fmt == "aem" else aem_xml)(
        series,
        frame,
        created,
        version,
        object_name=object_name,
        object_id=object_id,
        originator=originator,
    )
    write_output(path, text, force=force, db=db)
    kind = "KVN" if fmt == "aem" else "XML"
    return (
        f"wrote {path}: AEM {version} ({kind}), {series.which} attitude of run {run} of "
        f"{series.run_id}, {len(series.p)} quaternions {frame} -> {BODY_FRAME}, "
        f"{utc_text(series.time_unix_ns[0])} to {utc_text(series.time_unix_ns[-1])} UTC"
        + (f" ({series.note})" if series.note else "")
    )
