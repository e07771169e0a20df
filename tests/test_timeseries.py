"""The MCAP time series (pads_models.kinds.timeseries): Foxglove's own protobuf schemas for the
frames and the line of sight, the numeric channels, read back with the ``mcap`` reader and
decoded independently of the writer (Foxglove's own classes, ``foxglove_schemas_protobuf``,
and classes google.protobuf builds from the file's schema records), checked against the
run's attitude (recomputed from its seeds: the same bits) and its Parquet tables."""

import json

import numpy as np
import pyarrow.parquet as pq
import pytest
from scipy.spatial.transform import Rotation

from pads_models.flight.tracker_reference import boresight
from pads_models.ground.rotations import dcm_from_esp
from pads_models.kinds import timeseries

from .conftest import ROOT

BASELINE = ROOT / "studies" / "simulate" / "geo_baseline.yaml"
RUNS = 3
SCHEMA_NAMES = {
    "tf": "foxglove.FrameTransforms",
    "line_of_sight": "foxglove.PoseInFrame",
    "attitude": "pads.attitude",
    "rates": "pads.rates",
    "gimbals": "pads.gimbals",
    "updates": "pads.updates",
}


def _r1(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _r3(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


# --------------------------------------------------------------------------- conventions


def test_frame_quaternions_follow_foxglove_convention_against_scipy():
    """A FrameTransform's rotation is the child frame's orientation in the parent
    (v_parent = R v_child).  A(p) maps ECI to PADS, so R of eci -> pads_true is A(p)^T;
    the gimbal frames are the mount's transpose, then R1(eps_O), then R3(eps_I)."""
    from pads_models.ground.tracker_geometry import tracker_mount

    rng = np.random.default_rng(3)
    p = Rotation.random(50, random_state=4).as_quat()
    p_hat = Rotation.random(50, random_state=5).as_quat()
    eo, ei = rng.uniform(-0.7, 0.7, 50), rng.uniform(-0.25, 0.25, 50)
    C = np.asarray(tracker_mount([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]))
    q = timeseries.frame_quaternions(p, p_hat, eo, ei, C)
    for name, k in q.items():
        assert np.allclose(np.linalg.norm(k, axis=-1), 1.0, atol=1e-12), name
    assert np.array_equal(q["pads_true"], p) and np.array_equal(q["pads_estimated"], p_hat)
    R = Rotation.from_quat(q["pads_true"]).as_matrix()
    assert np.allclose(R, np.swapaxes(dcm_from_esp(p), -1, -2), atol=1e-12)
    v_pads = rng.normal(size=(50, 3))
    assert np.allclose(
        Rotation.from_quat(q["pads_true"]).apply(v_pads),
        np.einsum("rji,rj->ri", dcm_from_esp(p), v_pads),
        atol=1e-12,
    )
    for r in range(50):
        outer = Rotation.from_quat(q["outer_gimbal"][r]).as_matrix()
        assert np.allclose(outer, C.T @ _r1(eo[r]), atol=1e-12)
        inner = Rotation.from_quat(q["inner_gimbal"][r]).as_matrix()
        assert np.allclose(inner, _r3(ei[r]), atol=1e-12)
        # the line of sight's +x is the boresight, (outer @ inner) e_y, in PADS axes
        los_x = Rotation.from_quat(q["line_of_sight"][r]).apply([1.0, 0.0, 0.0])
        assert np.allclose(los_x, C.T @ boresight(eo[r], ei[r]), atol=1e-12)
        assert np.allclose(los_x, (outer @ inner)[:, 1], atol=1e-12)


def test_a_misaligned_mount_is_the_truth_mount():
    from pads_models.analyses import simulation as sim
    from pads_models.kinds.simulation import true_tracker_mount

    t = sim.TrackerConfig(misalignment_rad=(1e-4, -2e-4, 3e-4))
    C = true_tracker_mount(t)
    q = timeseries.frame_quaternions(
        np.array([[0, 0, 0, 1.0]]), np.array([[0, 0, 0, 1.0]]), np.zeros(1), np.zeros(1), C
    )
    assert np.allclose(Rotation.from_quat(q["outer_gimbal"][0]).as_matrix(), C.T, atol=1e-7)


# --------------------------------------------------------------------------- a written run


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A saved 30-minute simulation of RUNS runs with every run in the MCAP file, and the
    same runs recomputed in memory from the study's seeds (the same bits)."""
    from click.testing import CliRunner

    import pads_models as pads
    from pads_cli.main import cli

    db = tmp_path_factory.mktemp("db")
    overrides = [f"run.runs={RUNS}", "run.duration=30 min", "run.timeseries_runs=all"]
    args = ["simulate", str(BASELINE), "--db", str(db), "--format", "json"]
    for o in overrides:
        args += ["--set", o]
    out = CliRunner().invoke(cli, args)
    assert out.exit_code == 0, out.stderr
    run_id = json.loads(out.stdout)["run_id"]
    setup = pads.simulation_setup(pads.load_study(BASELINE, overrides=overrides))
    res = pads.simulation(setup.config, setup.environment, runs=setup.runs, seed=setup.seed)
    return db / "runs" / run_id, res


def _read(path):
    from mcap.reader import make_reader

    with open(path / "timeseries.mcap", "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        messages = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            messages.setdefault(channel.topic, []).append((schema, channel, message))
        return summary, messages


def _descriptor_set(message_class):
    """The FileDescriptorSet of a generated protobuf class, its dependencies first."""
    from google.protobuf import descriptor_pb2

    out, seen = descriptor_pb2.FileDescriptorSet(), set()

    def add(file):
        if file.name not in seen:
            seen.add(file.name)
            for dependency in file.dependencies:
                add(dependency)
            out.file.add().CopyFrom(
                descriptor_pb2.FileDescriptorProto.FromString(file.serialized_pb)
            )

    add(message_class.DESCRIPTOR.file)
    return out


def _foxglove_class(name):
    from foxglove_schemas_protobuf import FrameTransforms_pb2, PoseInFrame_pb2

    return {
        "foxglove.FrameTransforms": FrameTransforms_pb2.FrameTransforms,
        "foxglove.PoseInFrame": PoseInFrame_pb2.PoseInFrame,
    }[name]


def _message_class(schema):
    """The class decoding a channel: Foxglove's own for its schemas; for the pads ones, built
    by google.protobuf from the schema record (a FileDescriptorSet)."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    if schema.name.startswith("foxglove."):
        return _foxglove_class(schema.name)
    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))


def _decoded(messages):
    """topic -> decoded messages (google.protobuf objects), no unknown fields."""
    from google.protobuf.unknown_fields import UnknownFieldSet

    out, classes = {}, {}
    for topic, items in messages.items():
        schema = items[0][0]
        cls = classes.setdefault(schema.name, _message_class(schema))
        out[topic] = [cls.FromString(m.data) for _, _, m in items]
        assert all(len(UnknownFieldSet(x)) == 0 for x in out[topic][:50]), topic
    return out


def _fields(message) -> dict:
    """A pads message as field -> value (lists for repeated fields)."""
    return {
        f.name: list(getattr(message, f.name)) if f.is_repeated else getattr(message, f.name)
        for f in message.DESCRIPTOR.fields
    }


def test_every_channel_schema_encoding_count_and_time(written):
    from google.protobuf import descriptor_pb2

    path, res = written
    summary, messages = _read(path)
    decoded = _decoded(messages)
    n_t = res.steps["t_s"].shape[1]
    n_upd = res.updates["t_s"].shape[1]
    topics = {c.topic for c in summary.channels.values()}
    assert topics == {f"/run_{r:04d}/{k}" for r in range(RUNS) for k in SCHEMA_NAMES}
    counts = summary.statistics.channel_message_counts
    for cid, channel in summary.channels.items():
        schema = summary.schemas[channel.schema_id]
        kind = channel.topic.split("/")[-1]
        run = int(channel.topic.split("/")[1][4:])
        assert schema.name == SCHEMA_NAMES[kind] and schema.encoding == "protobuf"
        assert channel.message_encoding == "protobuf"
        files = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
        if kind in timeseries.FOXGLOVE:  # Foxglove's own descriptors, as published
            assert files == _descriptor_set(_foxglove_class(schema.name))
        else:
            [file] = files.file
            assert file.package == "pads" and file.syntax == "proto3"
            [message] = [m for m in file.message_type if f"pads.{m.name}" == schema.name]
            assert [f.name for f in message.field] == [f for f, _ in timeseries.PADS_MESSAGES[kind]]
        tracked = int(np.isfinite(res.steps["eps_o_rad"][run]).sum())
        expected = {"updates": n_upd, "line_of_sight": tracked}.get(kind, n_t)
        assert counts[cid] == expected == len(messages[channel.topic]), channel.topic
        log = np.array([m.log_time for _, _, m in messages[channel.topic]])
        assert np.all(np.diff(log) > 0), channel.topic
        assert all(m.publish_time == m.log_time for _, _, m in messages[channel.topic])
        if kind not in timeseries.FOXGLOVE:
            assert np.allclose(
                [x.t_s for x in decoded[channel.topic]],
                (log - log[0]) / 1e9 + decoded[channel.topic][0].t_s,
                rtol=0,
                atol=1e-9,
            )
    assert summary.chunk_indexes and all(c.compression == "zstd" for c in summary.chunk_indexes)
    assert {m.name: m.metadata for m in _metadata(path)}["pads"]["runs"] == str(RUNS)


def test_pads_own_reader_agrees_with_google_protobuf(written):
    """``timeseries.decode`` (what ``pads export`` reads) gives what google.protobuf decodes,
    and reads the JSON messages of files written before the protobuf encoding."""
    from types import SimpleNamespace

    path, _ = written
    _, messages = _read(path)
    decoded = _decoded(messages)
    for topic, items in messages.items():
        if items[0][0].name.startswith("pads."):
            for (schema, channel, m), x in list(zip(items, decoded[topic], strict=True))[::7]:
                ours, theirs = timeseries.decode(schema, channel, m.data), _fields(x)
                assert ours.keys() == theirs.keys(), topic
                assert all(
                    type(ours[k]) is type(theirs[k])
                    and np.array_equal(ours[k], theirs[k], equal_nan=True)
                    for k in ours
                ), (topic, ours, theirs)
    old = (
        SimpleNamespace(name="pads.gimbals"),
        SimpleNamespace(message_encoding="json", topic="/run_0000/gimbals"),
    )
    got = timeseries.decode(*old, b'{"t_s":10.0,"outer_deg":null,"inner_deg":1.5}')
    assert got["t_s"] == 10.0 and np.isnan(got["outer_deg"]) and got["inner_deg"] == 1.5
    got = timeseries.decode(
        SimpleNamespace(name="pads.attitude"), old[1], b'{"t_s":0.0,"p_hat":[null,null,null,null]}'
    )
    assert np.isnan(got["p_hat"]).all()
    with pytest.raises(ValueError, match="not a pads message"):
        timeseries.decode(SimpleNamespace(name="foxglove.PoseInFrame"), old[1], b"")


@pytest.mark.parametrize(
    "data",
    [
        b"\x09\x00\x00",  # field 1 (double) cut short
        b"\x0a\x10\x00",  # a length past the end
        b"\x0b",  # wire type 3 (groups): never written
        b"\x08\x01",  # a double sent as a varint
        b"\x80\x80\x80",  # a varint that never ends
    ],
)
def test_a_damaged_message_is_a_one_line_error_not_a_traceback(data):
    from types import SimpleNamespace

    schema = SimpleNamespace(name="pads.attitude")
    for encoding in ("protobuf", "json"):
        channel = SimpleNamespace(message_encoding=encoding, topic="/run_0000/attitude")
        with pytest.raises(ValueError, match="truncated or damaged"):
            timeseries.decode(schema, channel, data)


def _metadata(path):
    from mcap.reader import make_reader

    with open(path / "timeseries.mcap", "rb") as fh:
        return list(make_reader(fh).iter_metadata())


def test_frame_transforms_are_the_run_attitude(written):
    """eci -> pads_true and pads_estimated are the run's p_true and p_hat, (x, y, z, w) =
    (xi, eta, zeta, chi), unit norm, to 1e-12; the gimbal frames follow eps_O, eps_I; the
    message timestamps are the log times."""
    path, res = written
    _, messages = _read(path)
    decoded = _decoded(messages)
    for run in range(RUNS):
        prefix = f"run_{run:04d}"
        tf = [
            (m.log_time, x)
            for (_, _, m), x in zip(
                messages[f"/{prefix}/tf"], decoded[f"/{prefix}/tf"], strict=True
            )
        ]
        got = {}
        for log_time, doc in tf:
            for t in doc.transforms:
                assert t.timestamp.seconds * 10**9 + t.timestamp.nanos == log_time
                assert (t.translation.x, t.translation.y, t.translation.z) == (0, 0, 0)
                got.setdefault((t.parent_frame_id, t.child_frame_id), []).append(
                    [getattr(t.rotation, k) for k in "xyzw"]
                )
        got = {k: np.array(v) for k, v in got.items()}
        for v in got.values():
            assert np.allclose(np.linalg.norm(v, axis=-1), 1.0, atol=1e-12)
        assert np.abs(got[("eci", f"{prefix}/pads_true")] - res.steps["p_true"][run]).max() <= 1e-12
        assert (
            np.abs(got[("eci", f"{prefix}/pads_estimated")] - res.steps["p_hat"][run]).max()
            <= 1e-12
        )
        tracked = np.isfinite(res.steps["eps_o_rad"][run])
        outer = got[(f"{prefix}/pads_true", f"{prefix}/outer_gimbal")]
        inner = got[(f"{prefix}/outer_gimbal", f"{prefix}/inner_gimbal")]
        assert len(outer) == len(inner) == tracked.sum()
        eo, ei = res.steps["eps_o_rad"][run][tracked], res.steps["eps_i_rad"][run][tracked]
        assert np.allclose(Rotation.from_quat(inner).as_euler("xyz")[:, 2], ei, atol=1e-12)
        C = Rotation.from_quat(outer[0]).as_matrix() @ _r1(eo[0]).T  # the mount, C^T
        assert np.allclose(
            Rotation.from_quat(outer).as_matrix(), C @ np.stack([_r1(a) for a in eo]), atol=1e-12
        )
        poses = decoded[f"/{prefix}/line_of_sight"]
        los = np.array([[getattr(x.pose.orientation, k) for k in "xyzw"] for x in poses])
        assert all(x.frame_id == f"{prefix}/pads_true" for x in poses)
        assert [x.timestamp.seconds * 10**9 + x.timestamp.nanos for x in poses] == [
            m.log_time for _, _, m in messages[f"/{prefix}/line_of_sight"]
        ]
        assert all(
            (x.pose.position.x, x.pose.position.y, x.pose.position.z) == (0, 0, 0) for x in poses
        )
        # the line of sight in ECI is the tracked star's direction (true attitude, true mount)
        los_pads = Rotation.from_quat(los).apply([1.0, 0.0, 0.0])
        p_true = res.steps["p_true"][run][tracked]
        los_eci = np.einsum("rji,rj->ri", dcm_from_esp(p_true), los_pads)
        cos = np.max(los_eci @ _stars_eci().T, axis=1)
        assert np.all(cos > np.cos(np.radians(0.01))), np.degrees(np.arccos(cos.min()))


def _stars_eci():
    import pads_models as pads

    study = pads.load_study(BASELINE, overrides=["run.runs=1", "run.duration=30 min"])
    return pads.simulation_setup(study).environment.star_eci


def test_numeric_channels_match_the_run_and_its_parquet(written):
    path, res = written
    _, messages = _read(path)
    decoded = {
        topic: [_fields(x) for x in xs]
        for topic, xs in _decoded(messages).items()
        if "/tf" not in topic and "line_of_sight" not in topic
    }
    table = pq.read_table(path / "updates.parquet").to_pandas()
    for run in range(RUNS):
        prefix = f"/run_{run:04d}"
        att = decoded[f"{prefix}/attitude"]
        assert np.array_equal([a["p_true"] for a in att], res.steps["p_true"][run])
        err = np.array([[a[f"error_{k}_arcsec"] for k in "xyz"] for a in att])
        assert np.allclose(err, res.steps["error_rad"][run] * 206264.80624709636, atol=1e-6)
        up = decoded[f"{prefix}/updates"]
        rows = table[table["run"] == run]
        for k in (
            "error_x_arcsec",
            "sigma_z_arcsec",
            "error_rss_arcsec",
            "nis",
            "bias_error_y_deg_per_hr",
            "residual_1_arcsec",
            "outer_deg",
        ):
            got = np.array([u[k] for u in up], dtype=float)
            assert np.allclose(got, rows[k].to_numpy(dtype=float), atol=1e-6, equal_nan=True), k
        assert np.allclose(
            [u["plus_3sigma_x_arcsec"] for u in up],
            3 * rows["sigma_x_arcsec"].to_numpy(),
            atol=1e-5,
        )
        assert np.allclose(
            [u["minus_3sigma_y_arcsec"] for u in up],
            -3 * rows["sigma_y_arcsec"].to_numpy(),
            atol=1e-5,
        )
        assert [u["measured"] for u in up] == rows["measured"].tolist()
        assert [u["star"] for u in up] == rows["star"].tolist()
        rates = decoded[f"{prefix}/rates"]
        assert np.allclose(
            [r["omega_hat_z_deg_per_hr"] for r in rates],
            np.degrees(res.steps["omega_hat_rad_per_s"][run][:, 2]) * 3600,
            rtol=1e-15,
            atol=0,
        )
        gim = decoded[f"{prefix}/gimbals"]
        outer = np.array([g["outer_deg"] for g in gim])
        assert np.allclose(
            outer, np.degrees(res.steps["eps_o_rad"][run]), atol=1e-8, equal_nan=True
        )


def test_timeseries_runs_all_in_the_schema_and_the_memory_estimate():
    from pads_models.kinds.simulation import Plan, memory_needed_bytes, series_runs
    from pads_models.study.loader import load_study

    study = load_study(
        BASELINE,
        "simulation",
        ["run.runs=7", "run.duration=30 min", "run.timeseries_runs=all", "run.chunk_runs=3"],
    )
    run = study.model.run
    assert run.timeseries_runs == "all" and series_runs(run) == 7
    plan = Plan(study)
    assert [c[-1] for c in plan.chunks] == [[0, 1, 2], [0, 1, 2], [0]]
    explicit = load_study(
        BASELINE,
        "simulation",
        ["run.runs=7", "run.duration=30 min", "run.timeseries_runs=7", "run.chunk_runs=3"],
    )
    assert memory_needed_bytes(plan.config, run, 1) == memory_needed_bytes(
        plan.config, explicit.model.run, 1
    )
    none = load_study(
        BASELINE,
        "simulation",
        ["run.runs=7", "run.duration=30 min", "run.timeseries_runs=0", "run.chunk_runs=3"],
    )
    assert (
        memory_needed_bytes(plan.config, run, 1)
        > memory_needed_bytes(plan.config, none.model.run, 1) + 7 * timeseries.SERIES_PER_RUN_BYTES
    )
    some = Plan(
        load_study(
            BASELINE,
            "simulation",
            ["run.runs=7", "run.duration=30 min", "run.timeseries_runs=4", "run.chunk_runs=3"],
        )
    )
    assert [c[-1] for c in some.chunks] == [[0, 1, 2], [0], []]


def test_timeseries_runs_refuses_other_words(pads):
    from .test_study_errors import assert_user_error

    result = pads("simulate", str(BASELINE), "--set", "run.timeseries_runs=some")
    assert_user_error(pads, result, "run.timeseries_runs: expected a number of runs", "or all")


def test_the_lean_writer_makes_a_valid_indexed_file(written):
    path, _ = written
    _valid_indexed_file(path / "timeseries.mcap")


def _valid_indexed_file(file):
    """What Foxglove relies on beyond what mcap's SeekingReader checks: every record and
    CRC (StreamReader with validate_crcs), the summary CRC, and message indexes whose
    offsets land on the messages they name."""
    import io
    import struct
    import zlib

    import zstandard
    from mcap.data_stream import ReadDataStream
    from mcap.reader import make_reader
    from mcap.records import Chunk, Footer, Message, MessageIndex
    from mcap.stream_reader import StreamReader, breakup_chunk

    data = file.read_bytes()
    with open(file, "rb") as fh:
        records = list(StreamReader(fh, validate_crcs=True, emit_chunks=True).records)
    [footer] = [r for r in records if isinstance(r, Footer)]
    summary = data[footer.summary_start : len(data) - 8 - 9 - 20]
    crc = zlib.crc32(
        struct.pack("<BQQQ", 0x02, 20, footer.summary_start, footer.summary_offset_start),
        zlib.crc32(summary),
    )
    assert crc == footer.summary_crc
    with open(file, "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        assert sum(1 for _ in reader.iter_messages()) == summary.statistics.message_count
    for ci in summary.chunk_indexes:
        stream = ReadDataStream(
            io.BytesIO(data[ci.chunk_start_offset + 9 : ci.chunk_start_offset + ci.chunk_length])
        )
        chunk = Chunk.read(stream)
        raw = zstandard.ZstdDecompressor().decompress(
            chunk.data, max_output_size=chunk.uncompressed_size
        )
        assert len(breakup_chunk(chunk, validate_crc=True)) > 0
        for channel_id, offset in ci.message_index_offsets.items():
            (length,) = struct.unpack_from("<Q", data, offset + 1)
            assert data[offset] == 0x07
            index = MessageIndex.read(
                ReadDataStream(io.BytesIO(data[offset + 9 : offset + 9 + length]))
            )
            assert index.channel_id == channel_id
            for log_time, at in index.records:
                assert raw[at] == 0x05
                (n,) = struct.unpack_from("<Q", raw, at + 1)
                m = Message.read(ReadDataStream(io.BytesIO(raw[at + 9 : at + 9 + n])), n)
                assert m.channel_id == channel_id and m.log_time == log_time


def test_a_chunk_index_is_laid_out_as_mcap_writes_it():
    from mcap.data_stream import RecordBuilder
    from mcap.records import ChunkIndex

    from pads_models.kinds.mcap_chunks import chunk_index_record

    ids, at = np.array([1, 5, 900], np.uint16), np.array([100, 2**40, 7], np.uint64)
    b = RecordBuilder()
    ChunkIndex(
        message_start_time=3,
        message_end_time=2**60,
        chunk_start_offset=11,
        chunk_length=99,
        message_index_offsets=dict(zip(ids.tolist(), at.tolist(), strict=True)),
        message_index_length=55,
        compression="zstd",
        compressed_size=8,
        uncompressed_size=77,
    ).write(b)
    assert b.end() == chunk_index_record(3, 2**60, 11, 99, ids, at, 55, "zstd", 8, 77)


def test_chunks_are_windows_of_time_of_every_run(written, tmp_path, monkeypatch):
    """A player decompresses one chunk for a moment: log times never go back across the
    file (in file order), each chunk's times follow the last's, every run is in every
    chunk; runs spooled by window (a group per run here) give the same bytes as runs held
    in memory, and no spool file is left."""
    from mcap.reader import make_reader

    _, res = written
    runs = [
        (
            {k: np.array(v[j]) for k, v in res.steps.items()},
            {k: np.array(v[j]) for k, v in res.updates.items()},
        )
        for j in range(RUNS)
    ]
    monkeypatch.setattr(timeseries, "CHUNK_SIZE_BYTES", 64 * 1024)  # several chunks
    files = []
    for group in (2**40, 1):  # held in memory; spooled after each run
        monkeypatch.setattr(timeseries, "GROUP_BYTES", group)
        files.append(tmp_path / f"group_{group}.mcap")
        w = timeseries.TimeseriesWriter(files[-1], 10**18, RUNS, "t", np.eye(3))
        for j, (steps, updates) in enumerate(runs):
            w.add_run(j, steps, updates)
        assert (w.spool is not None) == (group == 1)
        w.close()
    assert files[0].read_bytes() == files[1].read_bytes()
    assert sorted(tmp_path.iterdir()) == sorted(files)
    _valid_indexed_file(files[1])
    with open(files[1], "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        log = [m.log_time for _, _, m in reader.iter_messages(log_time_order=False)]
    assert len(log) == summary.statistics.message_count and np.all(np.diff(log) >= 0)
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 4
    assert all(
        a.message_end_time <= b.message_start_time for a, b in zip(chunks, chunks[1:], strict=False)
    )
    attitude = {c.id for c in summary.channels.values() if c.topic.endswith("/attitude")}
    assert len(attitude) == RUNS and all(attitude <= set(c.message_index_offsets) for c in chunks)


def test_the_shipped_foxglove_layout_names_what_the_file_holds(written):
    """docs/foxglove-layout.json: every plotted message path is a topic and a double field
    of its schema in a written file, the 3D panel follows a frame the file defines, and its
    topics exist."""
    path, _ = written
    summary, messages = _read(path)
    layout = json.loads((ROOT / "docs" / "foxglove-layout.json").read_text())
    topics = {
        c.topic: _message_class(summary.schemas[c.schema_id]).DESCRIPTOR
        for c in summary.channels.values()
    }
    frames = {t.child_frame_id for x in _decoded(messages)["/run_0000/tf"] for t in x.transforms}
    panels = layout["configById"]
    plotted = 0
    for panel_id, config in panels.items():
        if panel_id.startswith("Plot!"):
            for s in config["paths"]:
                topic, field = s["value"].split(".", 1)
                prop = topics[topic].fields_by_name[field]
                assert prop.type == prop.TYPE_DOUBLE and not prop.is_repeated, s["value"]
                plotted += 1
        elif panel_id.startswith("3D!"):
            assert config["followTf"] in frames
            assert set(config["topics"]) <= set(topics)
            assert {k.removeprefix("frame:") for k in config["transforms"]} <= frames
    assert plotted >= 10

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(layout["layout"])) == sorted(panels)


def test_non_finite_values_are_nan_and_undefined_frames_are_left_out(written, tmp_path):
    """A failed run's NaN (or a step without a star) stays NaN in the numeric channels, and
    no transform or line of sight is written where its quaternion is undefined."""
    from mcap.reader import make_reader

    _, res = written
    steps = {k: np.array(v[0], dtype=float) for k, v in res.steps.items()}
    updates = {k: np.array(v[0]) for k, v in res.updates.items()}
    steps["p_hat"][5] = np.nan
    steps["error_rad"][5] = np.nan
    updates["residual_rad"] = updates["residual_rad"].astype(float)
    updates["residual_rad"][2] = np.nan
    path = tmp_path / "x.mcap"
    w = timeseries.TimeseriesWriter(path, 10**18, 1, "t", np.eye(3))
    w.add_run(0, steps, updates)
    w.close()
    with open(path, "rb") as fh:
        messages = {}
        for schema, channel, m in make_reader(fh).iter_messages():
            messages.setdefault(channel.topic.split("/")[-1], []).append((schema, channel, m))
    got = {
        k: [_fields(x) if k not in timeseries.FOXGLOVE else x for x in v]
        for k, v in _decoded(messages).items()
    }
    assert np.isnan(got["attitude"][5]["p_hat"]).all()
    assert np.isnan(got["attitude"][5]["error_x_arcsec"])
    assert np.isfinite(got["attitude"][4]["error_x_arcsec"])
    assert np.isnan(got["updates"][2]["residual_1_arcsec"])
    assert got["updates"][2]["measured"] in (True, False)
    assert len(got["tf"]) == len(steps["t_s"]) - 1
    tracked = np.isfinite(steps["eps_o_rad"])
    assert sum(np.isnan(g["outer_deg"]) for g in got["gimbals"]) == (~tracked).sum()
    assert len(got["line_of_sight"]) == tracked.sum()
    assert [len(x.transforms) for x in got["tf"]] == [
        4 if ok else 2 for k, ok in enumerate(tracked) if k != 5
    ]


def test_timestamps_of_any_length_and_the_same_bytes(written, tmp_path):
    """Steps whose timestamps differ in varint length (nanoseconds zero or not, seconds
    across 2^28) are written with their own layouts, in time order; the same run gives the
    same bytes."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from mcap.reader import make_reader

    _, res = written
    steps = {k: np.array(v[1], dtype=float) for k, v in res.steps.items()}
    updates = {k: np.array(v[1]) for k, v in res.updates.items()}
    steps["t_s"] = steps["t_s"] + np.where(np.arange(len(steps["t_s"])) % 3 == 0, 0.0, 0.25)
    epoch = (2**28 - 30) * 10**9  # seconds: 4 bytes, then 5
    paths = [tmp_path / "a.mcap", tmp_path / "b.mcap"]
    for path in paths:
        w = timeseries.TimeseriesWriter(path, epoch, 1, "t", np.eye(3))
        w.add_run(0, steps, updates)
        w.close()
    assert paths[0].read_bytes() == paths[1].read_bytes()
    with open(paths[0], "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        log, tf, messages = [], [], {}
        for schema, channel, m in reader.iter_messages(log_time_order=False):
            log.append(m.log_time)
            messages.setdefault(channel.topic, []).append((schema, channel, m))
            if channel.topic.endswith("/tf"):
                tf.append((m.log_time, FrameTransforms.FromString(m.data)))
    assert np.all(np.diff(log) >= 0) and len(tf) == len(steps["t_s"])
    decoded = _decoded(messages)  # every channel parses, no unknown fields
    assert [x.t_s for x in decoded["/run_0000/attitude"]] == steps["t_s"].tolist()
    expected = epoch + np.round(steps["t_s"] * 1e9).astype(np.int64)
    assert [t for t, _ in tf] == expected.tolist()
    for log_time, x in tf:
        assert all(
            t.timestamp.seconds * 10**9 + t.timestamp.nanos == log_time for t in x.transforms
        )
