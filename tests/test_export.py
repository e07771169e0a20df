"""``pads export``: a simulation's attitude as a CCSDS AEM (checked by a reader written here
from the standard's text, by the ccsds-ndm package for the KVN and XML forms, against scipy
for the quaternion convention, and back against the run's stored attitude), run tables as
CSV and Parquet, and the bad input refused with nothing written."""

from __future__ import annotations

import json
import re
from datetime import datetime, timedelta, timezone

import numpy as np
import pytest

from .conftest import Pads

# --------------------------------------------------------------------------- a reader
# written from CCSDS 504.0-B-1 and -B-2 section 4 (tables 4-2 to 4-4), annex F and -B-2's
# annex J (changes from version 1), not from the writer: the header and metadata keywords
# in the tables' order, which are mandatory, the data block, and in version 1.0 the
# quaternion order (QUATERNION_TYPE) and direction (ATTITUDE_DIR).

HEADER = {
    "1.0": ("CCSDS_AEM_VERS", "COMMENT", "CREATION_DATE", "ORIGINATOR"),
    "2.0": (
        "CCSDS_AEM_VERS",
        "COMMENT",
        "CLASSIFICATION",
        "CREATION_DATE",
        "ORIGINATOR",
        "MESSAGE_ID",
    ),
}
HEADER_MANDATORY = ("CCSDS_AEM_VERS", "CREATION_DATE", "ORIGINATOR")
METADATA = {
    "1.0": (
        "COMMENT",
        "OBJECT_NAME",
        "OBJECT_ID",
        "CENTER_NAME",
        "REF_FRAME_A",
        "REF_FRAME_B",
        "ATTITUDE_DIR",
        "TIME_SYSTEM",
        "START_TIME",
        "USEABLE_START_TIME",
        "USEABLE_STOP_TIME",
        "STOP_TIME",
        "ATTITUDE_TYPE",
        "QUATERNION_TYPE",
        "EULER_ROT_SEQ",
        "RATE_FRAME",
        "INTERPOLATION_METHOD",
        "INTERPOLATION_DEGREE",
    ),
    "2.0": (
        "COMMENT",
        "OBJECT_NAME",
        "OBJECT_ID",
        "CENTER_NAME",
        "REF_FRAME_A",
        "REF_FRAME_B",
        "TIME_SYSTEM",
        "START_TIME",
        "USEABLE_START_TIME",
        "USEABLE_STOP_TIME",
        "STOP_TIME",
        "ATTITUDE_TYPE",
        "EULER_ROT_SEQ",
        "ANGVEL_FRAME",
        "INTERPOLATION_METHOD",
        "INTERPOLATION_DEGREE",
    ),
}
METADATA_MANDATORY = {
    "1.0": (
        "OBJECT_NAME",
        "OBJECT_ID",
        "REF_FRAME_A",
        "REF_FRAME_B",
        "ATTITUDE_DIR",
        "TIME_SYSTEM",
        "START_TIME",
        "STOP_TIME",
        "ATTITUDE_TYPE",
    ),
    "2.0": (
        "OBJECT_NAME",
        "OBJECT_ID",
        "REF_FRAME_A",
        "REF_FRAME_B",
        "TIME_SYSTEM",
        "START_TIME",
        "STOP_TIME",
        "ATTITUDE_TYPE",
    ),
}
EPOCH = re.compile(r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?$")


def _epoch(text: str) -> datetime:
    assert EPOCH.match(text), text
    return datetime.fromisoformat(text).replace(tzinfo=timezone.utc)


def _ordered(keys: list[str], order: tuple[str, ...], where: str) -> None:
    """The keywords in the table's order (so COMMENT only where the table has it)."""
    positions = [order.index(k) for k in keys]
    assert positions == sorted(positions), f"{where}: keywords out of order: {keys}"


def read_aem(text: str) -> dict:
    """An AEM (KVN, one segment, ATTITUDE_TYPE QUATERNION): header and metadata dicts
    (COMMENT lines as a list), epochs and the quaternions from A to B, (Q1, Q2, Q3, QC)."""
    lines = [ln.strip() for ln in text.splitlines()]
    lines = [ln for ln in lines if ln]
    key, _, version = lines[0].partition("=")
    assert key.strip() == "CCSDS_AEM_VERS", "the first line is the version"
    version = version.strip()

    def kv(line):
        if line.startswith("COMMENT"):
            return "COMMENT", line[len("COMMENT") :].strip()
        key, sep, value = line.partition("=")
        assert sep, f"not KEY = value: {line!r}"
        return key.strip(), value.strip()

    i = lines.index("META_START")
    header_pairs = [kv(ln) for ln in lines[:i]]
    j = lines.index("META_STOP")
    meta_pairs = [kv(ln) for ln in lines[i + 1 : j]]
    assert lines[j + 1] == "DATA_START" and lines[-1] == "DATA_STOP"
    data = lines[j + 2 : -1]
    for pairs, order, mandatory, where in (
        (header_pairs, HEADER[version], HEADER_MANDATORY, "header"),
        (meta_pairs, METADATA[version], METADATA_MANDATORY[version], "metadata"),
    ):
        keys = [k for k, _ in pairs]
        assert set(keys) <= set(order), f"{where}: keywords not in the standard: {keys}"
        _ordered(keys, order, where)
        assert all(keys.count(k) == 1 for k in keys if k != "COMMENT")
        assert set(mandatory) <= set(keys), f"{where}: mandatory keywords missing"
    header = {k: v for k, v in header_pairs if k != "COMMENT"}
    meta = {k: v for k, v in meta_pairs if k != "COMMENT"}
    assert meta["ATTITUDE_TYPE"] == "QUATERNION"
    if version == "2.0":  # fixed: A to B, Q1 Q2 Q3 QC
        meta = {**meta, "QUATERNION_TYPE": "LAST", "ATTITUDE_DIR": "A2B"}
    assert meta["QUATERNION_TYPE"] in ("FIRST", "LAST")  # mandatory with quaternions
    assert meta["ATTITUDE_DIR"] in ("A2B", "B2A")
    epochs, q = [], []
    for line in data:
        items = line.split()
        assert len(items) == 5, line
        epochs.append(_epoch(items[0]))
        values = [float(v) for v in items[1:]]
        if meta["QUATERNION_TYPE"] == "FIRST":  # QC Q1 Q2 Q3
            values = values[1:] + values[:1]
        q.append(values)
    q = np.array(q)
    if meta["ATTITUDE_DIR"] == "B2A":  # the inverse rotation
        q[:, :3] *= -1
    assert all(b > a for a, b in zip(epochs[:-1], epochs[1:], strict=True)), "epochs must increase"
    assert _epoch(meta["START_TIME"]) == epochs[0] and _epoch(meta["STOP_TIME"]) == epochs[-1]
    _epoch(header["CREATION_DATE"].split(".")[0])
    return {
        "version": version,
        "header": header,
        "meta": meta,
        "epochs": epochs,
        "q": q,
        "comments": [v for k, v in header_pairs + meta_pairs if k == "COMMENT"],
    }


def m_ba(q: np.ndarray) -> np.ndarray:
    """Annex F2: X_B = M_BA X_A, written out from the standard's matrix."""
    q1, q2, q3, qc = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack(
                [q1**2 - q2**2 - q3**2 + qc**2, 2 * (q1 * q2 + q3 * qc), 2 * (q1 * q3 - q2 * qc)],
                -1,
            ),
            np.stack(
                [
                    2 * (q1 * q2 - q3 * qc),
                    -(q1**2) + q2**2 - q3**2 + qc**2,
                    2 * (q2 * q3 + q1 * qc),
                ],
                -1,
            ),
            np.stack(
                [
                    2 * (q1 * q3 + q2 * qc),
                    2 * (q2 * q3 - q1 * qc),
                    -(q1**2) - q2**2 + q3**2 + qc**2,
                ],
                -1,
            ),
        ],
        -2,
    )


def test_the_reader_and_annex_f_example():
    """The F2.2 example: B is A turned +90 deg about Z; (0, 0, 0.7071, 0.7071) from A to B,
    X_A = (1, 0, 0) is (0, -1, 0) in B; scipy's rotation of that quaternion, transposed, is
    the same frame transformation, and so is the report's A(p)."""
    from scipy.spatial.transform import Rotation

    from pads_models.ground.rotations import dcm_from_esp

    s = np.sqrt(0.5)
    q = np.array([0.0, 0.0, s, s])
    M = m_ba(q)
    np.testing.assert_allclose(M @ [1, 0, 0], [0, -1, 0], atol=1e-15)
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix().T, M, atol=1e-15)
    np.testing.assert_allclose(dcm_from_esp(q), M, atol=1e-15)
    text = "\n".join(
        [
            "CCSDS_AEM_VERS = 1.0",
            "CREATION_DATE = 2026-01-01T00:00:00",
            "ORIGINATOR = X",
            "META_START",
            "OBJECT_NAME = X",
            "OBJECT_ID = UNKNOWN",
            "REF_FRAME_A = EME2000",
            "REF_FRAME_B = SC_BODY_1",
            "ATTITUDE_DIR = B2A",
            "TIME_SYSTEM = UTC",
            "START_TIME = 2026-01-01T00:00:00",
            "STOP_TIME = 2026-01-01T00:00:01",
            "ATTITUDE_TYPE = QUATERNION",
            "QUATERNION_TYPE = FIRST",
            "META_STOP",
            "DATA_START",
            f"2026-01-01T00:00:00 {s} 0 0 {s}",
            f"2026-01-01T00:00:01 {s} 0 0 {-s}",
            "DATA_STOP",
        ]
    )
    np.testing.assert_allclose(read_aem(text)["q"][0], [0, 0, -s, s])
    with pytest.raises(AssertionError):
        read_aem(
            text.replace(
                "REF_FRAME_B = SC_BODY_1\nATTITUDE_DIR",
                "ATTITUDE_DIR = B2A\nREF_FRAME_B = SC_BODY_1\nX",
            )
        )


# --------------------------------------------------------------------------- the runs


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    """A simulation of 3 runs with the time series of the first 2, and a budget run."""
    pads = Pads(tmp_path_factory.mktemp("export") / "db")
    assert (
        pads(
            "simulate", "--runs", "3", "--duration", "20 min", "--set", "run.timeseries_runs=2"
        ).exit_code
        == 0
    )
    assert pads("budget").exit_code == 0
    runs = pads.json("runs", "list")["runs"]
    pads.sim = next(r["run_id"] for r in runs if r["kind"] == "simulation")
    pads.budget = next(r["run_id"] for r in runs if r["kind"] == "budget")
    return pads


def stored_attitude(db, run: int, field: str):
    """The run's attitude read straight from its MCAP file: log times (ns), t_s, p."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
    from mcap.reader import make_reader

    times, t_s, p, decoder = [], [], [], None
    with open(db.db / "runs" / db.sim / "timeseries.mcap", "rb") as fh:
        for schema, _, msg in make_reader(fh).iter_messages(topics=[f"/run_{run:04d}/attitude"]):
            if decoder is None:  # google.protobuf's, not pads' own reader
                pool = descriptor_pool.DescriptorPool()
                for file in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
                    pool.Add(file)
                decoder = message_factory.GetMessageClass(
                    pool.FindMessageTypeByName(schema.name)
                ).FromString
            body = decoder(msg.data)
            times.append(msg.log_time)
            t_s.append(body.t_s)
            p.append(list(getattr(body, field)))
    return np.array(times), np.array(t_s), np.array(p)


def export(db, tmp_path, *args, name="out.aem"):
    out = tmp_path / name
    result = db("export", db.sim, *args, "-o", str(out))
    assert result.exit_code == 0, result.stderr
    assert result.stderr.startswith(f"wrote {out}") and result.stderr.count("\n") == 1
    return out


def _epoch_of_study(db) -> datetime:
    study = json.loads((db.db / "runs" / db.sim / "study.json").read_text())
    return datetime.fromisoformat(study["environment"]["start"].replace("Z", "+00:00"))


@pytest.mark.parametrize("which, field", [("truth", "p_true"), ("estimate", "p_hat")])
def test_aem_round_trip_icrf(db, tmp_path, which, field):
    """ICRF (the simulated GCRS axes): the quaternions are the stored ESP to 1e-12 and the
    epochs the study's start plus the simulated time, to the microsecond."""
    out = export(db, tmp_path, "--format", "aem", "--which", which, "--run", "1", "--frame", "ICRF")
    aem = read_aem(out.read_text())
    _, t_s, p = stored_attitude(db, 1, field)
    assert aem["meta"]["REF_FRAME_A"] == "ICRF" and aem["meta"]["REF_FRAME_B"] == "SC_BODY_1"
    assert aem["meta"]["ATTITUDE_DIR"] == "A2B" and aem["meta"]["TIME_SYSTEM"] == "UTC"
    assert aem["version"] == "1.0"
    assert len(aem["q"]) == len(p) == 120  # 20 min at the 10 s decimation
    np.testing.assert_allclose(aem["q"], p, rtol=0, atol=1e-12)
    start = _epoch_of_study(db)
    for e, t in zip(aem["epochs"], t_s, strict=True):
        assert abs((e - (start + timedelta(seconds=float(t)))).total_seconds()) <= 1e-6


def test_aem_eme2000_against_scipy(db, tmp_path):
    """EME2000: the quaternion's frame transformation (scipy, and annex F's matrix) is the
    stored A(p) times the transpose of the IAU 2006 frame bias, to 1e-12 (both normalised:
    scipy normalises, and the stored ESP are rounded to 12 decimals)."""
    import erfa
    from scipy.spatial.transform import Rotation

    from pads_models.ground.rotations import dcm_from_esp

    aem = read_aem(export(db, tmp_path, "--format", "aem").read_text())
    assert aem["meta"]["REF_FRAME_A"] == "EME2000"
    _, _, p = stored_attitude(db, 0, "p_true")
    rb = erfa.bp06(2451545.0, 0.0)[0]
    unit = p / np.linalg.norm(p, axis=-1, keepdims=True)  # stored to 12 decimals
    expected = dcm_from_esp(unit) @ rb.T
    np.testing.assert_allclose(
        Rotation.from_quat(aem["q"]).as_matrix().transpose(0, 2, 1), expected, rtol=0, atol=1e-12
    )
    q = aem["q"] / np.linalg.norm(aem["q"], axis=-1, keepdims=True)
    np.testing.assert_allclose(m_ba(q), expected, rtol=0, atol=1e-12)
    angle = np.arccos(np.clip((np.trace(rb) - 1) / 2, -1, 1)) * 206264.806e3
    assert 10 < angle < 30  # the 23 mas of the frame bias (mas)
    assert np.all(np.einsum("ij,ij->i", aem["q"], p) > 0)  # the sign of p kept


def test_aem_read_by_ccsds_ndm(db, tmp_path):
    """The ccsds-ndm package reads the KVN and the XML form into its AEM 1.0 models, with
    the metadata and quaternions the reader here found."""
    ndm = pytest.importorskip("ccsds_ndm.ndm_io")
    kvn = export(db, tmp_path, "--format", "aem", "--which", "estimate", name="a.aem")
    xml = export(db, tmp_path, "--format", "aem-xml", "--which", "estimate", name="a.xml")
    ours = read_aem(kvn.read_text())
    for path in (kvn, xml):
        doc = ndm.NdmIo().from_path(path)
        assert type(doc).__name__ == "Aem"
        assert doc.version == "1.0" and doc.header.originator == "PADS"
        seg = doc.body.segment
        seg = seg[0] if isinstance(seg, list) else seg
        m = seg.metadata
        assert (m.ref_frame_a, m.ref_frame_b) == ("EME2000", "SC_BODY_1")
        assert m.attitude_dir.value == "A2B" and m.quaternion_type.value == "LAST"
        assert m.time_system.value == "UTC" and m.attitude_type.value == "QUATERNION"
        assert m.object_name == ours["meta"]["OBJECT_NAME"]
        states = [s.quaternion_state for s in seg.data.attitude_state]
        q = np.array(
            [[s.quaternion.q1, s.quaternion.q2, s.quaternion.q3, s.quaternion.qc] for s in states],
            dtype=float,
        )
        np.testing.assert_allclose(q, ours["q"], rtol=0, atol=1e-15)
        assert [_epoch(s.epoch) for s in states] == ours["epochs"]
        assert (m.start_time, m.stop_time) == (
            ours["meta"]["START_TIME"],
            ours["meta"]["STOP_TIME"],
        )


def test_aem_version_2(db, tmp_path):
    """Version 2.0 (504.0-B-2): no ATTITUDE_DIR or QUATERNION_TYPE, the same data lines;
    ccsds-ndm reads its XML form (its 3.1.1 KVN reader fails on AEM 2.0 files)."""
    v1 = read_aem(export(db, tmp_path, name="v1.aem").read_text())
    text = export(db, tmp_path, "--aem-version", "2.0", name="v2.aem").read_text()
    v2 = read_aem(text)
    assert v2["version"] == "2.0" and "ATTITUDE_DIR" not in text and "QUATERNION_TYPE" not in text
    np.testing.assert_array_equal(v2["q"], v1["q"])
    assert v2["epochs"] == v1["epochs"]
    ndm = pytest.importorskip("ccsds_ndm.ndm_io")
    xml = export(db, tmp_path, "--aem-version", "2.0", "--format", "aem-xml", name="v2.xml")
    doc = ndm.NdmIo().from_path(xml)
    assert doc.version == "2.0"
    seg = doc.body.segment
    seg = seg[0] if isinstance(seg, list) else seg
    states = [s.quaternion_ephemeris for s in seg.data.attitude_state]
    q = np.array(
        [[s.quaternion.q1, s.quaternion.q2, s.quaternion.q3, s.quaternion.qc] for s in states],
        dtype=float,
    )
    np.testing.assert_allclose(q, v1["q"], rtol=0, atol=1e-15)
    assert [_epoch(s.epoch) for s in states] == v1["epochs"]


def test_python_api(db, tmp_path):
    """``db.run(id).attitude()`` and ``db.export(...)``, as docs/api.md says."""
    import pads_models as pads

    database = pads.open_database(db.db)
    series = database.run(db.sim).attitude(run=1, which="estimate")
    np.testing.assert_array_equal(series.p, stored_attitude(db, 1, "p_hat")[2])
    line = database.export(
        db.sim, tmp_path / "api.aem", "aem", run=1, which="estimate", frame="ICRF"
    )
    assert line.startswith("wrote ")
    np.testing.assert_allclose(
        read_aem((tmp_path / "api.aem").read_text())["q"], series.p, rtol=0, atol=1e-15
    )


def test_a_damaged_time_series(db, tmp_path):
    """A time series that no longer matches its sha256 is a one-line error, not an AEM."""
    import shutil

    copy = Pads(tmp_path / "db")
    shutil.copytree(db.db, copy.db)
    mcap = copy.db / "runs" / db.sim / "timeseries.mcap"
    data = bytearray(mcap.read_bytes())
    data[len(data) // 2] ^= 0xFF
    mcap.write_bytes(bytes(data))
    out = tmp_path / "out"
    out.mkdir()
    refused(
        copy,
        out,
        db.sim,
        "-o",
        str(out / "x.aem"),
        message="damaged run (timeseries.mcap does not match its sha256)",
    )


def test_a_time_series_damaged_with_its_manifest_rewritten(db, tmp_path):
    """Damage that the manifest was made to agree with (its sha256 and size rewritten): the
    reader meets messages it cannot decode and says so in one line."""
    import hashlib
    import shutil

    copy = Pads(tmp_path / "db")
    shutil.copytree(db.db, copy.db)
    from mcap.writer import Writer

    run = copy.db / "runs" / db.sim
    mcap = run / "timeseries.mcap"
    manifest_path = run / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    with open(mcap, "wb") as fh:  # a valid MCAP holding a damaged message
        w = Writer(fh, use_chunking=False)
        w.start()
        schema = w.register_schema("pads.attitude", "protobuf", b"")
        channel = w.register_channel("/run_0000/attitude", "protobuf", schema)
        w.add_message(channel, 0, b"\x09\x00\x00", 0)  # a double cut short
        w.finish()
    body = mcap.read_bytes()
    for f in manifest["files"]:
        if f["name"] == "timeseries.mcap":
            f["bytes"], f["sha256"] = len(body), hashlib.sha256(body).hexdigest()
    manifest_path.write_text(json.dumps(manifest))
    out = tmp_path / "out"
    out.mkdir()
    refused(
        copy,
        out,
        db.sim,
        "-o",
        str(out / "x.aem"),
        message="timeseries.mcap cannot be read (/run_0000/attitude: a truncated or "
        "damaged message)",
    )


def test_names(db, tmp_path):
    """OBJECT_NAME, OBJECT_ID and ORIGINATOR as given; a value of more than one line is
    refused."""
    aem = read_aem(
        export(
            db,
            tmp_path,
            "--object-name",
            "PADS TEST SAT",
            "--object-id",
            "2027-001A",
            "--originator",
            "GSFC",
        ).read_text()
    )
    assert (aem["meta"]["OBJECT_NAME"], aem["meta"]["OBJECT_ID"]) == ("PADS TEST SAT", "2027-001A")
    assert aem["header"]["ORIGINATOR"] == "GSFC"
    refused(
        db,
        tmp_path,
        db.sim,
        "--object-name",
        "A\nB",
        "-o",
        str(tmp_path / "x.aem"),
        message="object name",
    )


def test_library_call(db):
    """The library function the command calls: the attitude as stored, and the text."""
    from pads_models.db.export import aem_kvn, read_attitude

    series = read_attitude(db.db, db.sim[:-6], run=0, which="truth")  # a unique prefix
    assert series.run_id == db.sim and len(series.p) == 120
    text = aem_kvn(series, "ICRF", created="2026-12-17T00:00:00")
    assert "CREATION_DATE = 2026-12-17T00:00:00\n" in text
    np.testing.assert_allclose(read_aem(text)["q"], series.p, atol=1e-15)


@pytest.mark.parametrize("table", ["updates", "runs"])
def test_tables_as_csv_and_parquet(db, tmp_path, table):
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    stored = db.db / "runs" / db.sim / f"{table}.parquet"
    pq_out = export(db, tmp_path, "--format", "parquet", "--table", table, name=f"{table}.parquet")
    assert pq_out.read_bytes() == stored.read_bytes()
    csv_out = export(db, tmp_path, "--format", "csv", "--table", table, name=f"{table}.csv")
    back, original = pacsv.read_csv(csv_out).to_pandas(), pq.read_table(stored).to_pandas()
    assert list(back.columns) == list(original.columns) and len(back) == len(original)
    for col in original.columns:
        if original[col].dtype.kind == "f":
            np.testing.assert_allclose(
                back[col].astype(float), original[col], rtol=1e-15, equal_nan=True
            )


# --------------------------------------------------------------------------- bad input


def refused(db, folder, *args, message):
    before = sorted(p.name for p in folder.iterdir())
    result = db("export", *args)
    assert result.exit_code == 2, (result.exit_code, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pads: error:"), result.stderr
    assert message in lines[0], lines[0]
    assert sorted(p.name for p in folder.iterdir()) == before  # nothing written
    return lines[0]


def test_bad_input(db, tmp_path):
    out = str(tmp_path / "x.aem")
    refused(
        db,
        tmp_path,
        "20991231T000000-simulation-00000000",
        "-o",
        out,
        message="no run '20991231T000000-simulation-00000000'",
    )
    refused(
        db,
        tmp_path,
        db.budget,
        "--format",
        "aem",
        "-o",
        out,
        message="a budget run holds no attitude",
    )
    refused(
        db, tmp_path, db.sim, "-o", str(tmp_path / "missing" / "x.aem"), message="no such folder"
    )
    refused(db, tmp_path, db.sim, "-o", str(tmp_path), message="is a folder")
    run_folder = db.db / "runs" / db.sim
    refused(
        db,
        run_folder,
        db.sim,
        "--format",
        "parquet",
        "--table",
        "runs",
        "--force",
        "-o",
        str(run_folder / "updates.parquet"),
        message="inside the study database",
    )
    refused(
        db,
        tmp_path,
        db.sim,
        "--run",
        "2",
        "-o",
        out,
        message="Monte Carlo run 2 was not stored: its time series holds runs 0, 1 only",
    )
    refused(
        db,
        tmp_path,
        db.sim,
        "--format",
        "csv",
        "--table",
        "tree",
        "-o",
        out,
        message="no table 'tree'; this simulation run holds updates, runs",
    )
    refused(db, tmp_path, db.budget, "--format", "csv", "-o", out, message="give --table")
    refused(
        db,
        tmp_path,
        db.sim,
        "--table",
        "updates",
        "-o",
        out,
        message="--table is for --format csv or parquet",
    )


def test_existing_file_needs_force(db, tmp_path):
    target = tmp_path / "keep.aem"
    target.write_text("mine\n")
    refused(db, tmp_path, db.sim, "-o", str(target), message="exists (use --force")
    assert target.read_text() == "mine\n"
    result = db("export", db.sim, "-o", str(target), "--force")
    assert result.exit_code == 0 and target.read_text().startswith("CCSDS_AEM_VERS = 1.0\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.aem"]  # no temporary file


def test_a_failed_run(tmp_path):
    """A Monte Carlo run that failed (here at 15 min: NIS above a tight limit): its estimate
    is exported up to the failure, its truth whole, and the AEM says so in a COMMENT."""
    pads = Pads(tmp_path / "db")
    assert (
        pads(
            "simulate", "--runs", "2", "--duration", "20 min", "--set", "filter.nis_limit=3"
        ).exit_code
        == 0
    )
    run_id = pads.json("runs", "list")["runs"][0]["run_id"]
    estimate = pads(
        "export", run_id, "--run", "1", "--which", "estimate", "-o", str(tmp_path / "e.aem")
    )
    assert estimate.exit_code == 0 and "run 1 failed at t = 900 s" in estimate.stderr
    aem = read_aem((tmp_path / "e.aem").read_text())
    assert (aem["epochs"][-1] - aem["epochs"][0]).total_seconds() == 900.0
    assert any("failed at t = 900 s" in c and "up to then" in c for c in aem["comments"])
    assert pads("export", run_id, "--run", "1", "-o", str(tmp_path / "t.aem")).exit_code == 0
    truth = read_aem((tmp_path / "t.aem").read_text())
    assert len(truth["epochs"]) == 120 and any("the truth goes on" in c for c in truth["comments"])
    assert (
        pads("export", run_id, "--which", "estimate", "-o", str(tmp_path / "ok.aem")).exit_code == 0
    )
    assert not any("failed" in c for c in read_aem((tmp_path / "ok.aem").read_text())["comments"])


def test_a_run_without_time_series(tmp_path):
    pads = Pads(tmp_path / "db")
    assert (
        pads(
            "simulate", "--runs", "2", "--duration", "20 min", "--set", "run.timeseries_runs=0"
        ).exit_code
        == 0
    )
    run_id = pads.json("runs", "list")["runs"][0]["run_id"]
    refused(
        pads,
        tmp_path,
        run_id,
        "-o",
        str(tmp_path / "x.aem"),
        message="Monte Carlo run 0 was not stored: it holds no time series",
    )
