"""Time series of a simulation as MCAP that Foxglove opens natively (report Sec. 3.2 runs).

Per run ``i`` (``/run_NNNN/...``, NNNN = i) and per decimated step of ``run.decimation``:

* ``tf`` (``foxglove.FrameTransforms``, Foxglove's protobuf schema): the frames of the run,
  ``eci`` -> ``run_NNNN/pads_true`` (truth attitude) and ``eci`` -> ``run_NNNN/pads_estimated``
  (the flight software's estimate), and, while a star is tracked, ``run_NNNN/pads_true`` ->
  ``run_NNNN/outer_gimbal`` (tracker mount, then the outer rotation eps_O about x1) ->
  ``run_NNNN/inner_gimbal`` (the inner rotation eps_I about x3; its +y is the boresight);
* ``line_of_sight`` (``foxglove.PoseInFrame`` in ``run_NNNN/pads_true``): the tracked star's
  direction, the pose's +x axis (the arrow Foxglove draws), while a star is tracked;
* ``attitude`` (``pads.attitude``): ``p_true`` and ``p_hat`` as (xi, eta, zeta, chi), the
  attitude error per PADS axis and its RSS (arcsec), propagated between updates;
* ``rates`` (``pads.rates``): true and estimated body rates per axis (deg/hr);
* ``gimbals`` (``pads.gimbals``): gimbal angles of the tracked star (deg; NaN when none);

and per Kalman update, ``updates`` (``pads.updates``): the error before and after it, the
filter's 1-sigma and +/-3-sigma bounds per axis, residuals, NIS and NEES, the gyro bias
estimate, its error and its sigma per axis, the star and the gimbal angles.

Frames carry the run's prefix because Foxglove's transform tree is shared by every topic of
a file.  A FrameTransform's rotation is the child frame's orientation in the parent frame
(v_parent = R v_child), as a Hamilton quaternion (x, y, z, w).  The report's A(p) maps ECI to
PADS components, so R = A(p)^T, which is scipy's ``Rotation.from_quat(p)``: the quaternion of
``eci`` -> ``pads_true`` is p itself, (x, y, z, w) = (xi, eta, zeta, chi); in general a frame's
quaternion is the ESP of C_child_from_parent (``pads_models.ground.rotations``).

Log and publish times are the simulation epoch (UTC, as Unix nanoseconds) plus the simulated
time; the messages' ``timestamp`` fields are the same instant (google.protobuf.Timestamp).

Every channel is protobuf-encoded.  The schema records hold serialized
``google.protobuf.FileDescriptorSet``s: Foxglove's own for ``foxglove.FrameTransforms`` and
``foxglove.PoseInFrame`` (vendored in ``foxglove_schemas/``), and ``pads/timeseries.proto``
(package ``pads``, proto3), built here from ``PADS_MESSAGES``, for the four pads messages:
one field per number, numbered in the order listed, ``double`` (every bit; NaN where a value
is undefined, e.g. a failed run's estimate), ``repeated double`` for the ESPs, ``sfixed32``
star (-1: none) and ``bool`` measured.  The messages are encoded here, not by a protobuf
library: a message's size depends only on its shape (which transforms it holds, the varint
lengths of its timestamp), so the records of a run are laid out shape by shape with numpy
(``_Layout``: constant bytes, the MCAP record headers included, and numpy fields filled per
row), then concatenated in time order.  The encoding is the canonical one (proto3: packed
repeated fields; a zero translation is an empty Vector3), except that numbers equal to zero
are written rather than left out, which every reader accepts.  The file is chunked and
zstd-compressed (``mcap_chunks``) in log time order, each chunk a window of time of every
run (``TimeseriesWriter``), written inside the run's temporary folder (a crash leaves no
visible file); the same runs give the same bytes.  ``read_summary`` and ``read_topic`` read
a file back checked (the summary's and the chunks' CRCs), ``decode`` the pads messages (and
the JSON of files written before protobuf).
"""

from __future__ import annotations

import functools
import json
import math
import os
import re
import struct
from pathlib import Path
from typing import NamedTuple

import numpy as np

from pads_models.ground.rotations import esp_from_dcm, esp_multiply
from pads_models.units import ARCSEC_PER_RAD

DEG_PER_RAD = 180.0 / math.pi
DEG_PER_HR_PER_RAD_PER_S = DEG_PER_RAD * 3600.0
CHUNK_SIZE_BYTES = 4 * 2**20  # uncompressed MCAP chunk
GROUP_BYTES = 4 * CHUNK_SIZE_BYTES  # runs' records held before they are spooled
SPOOL_ZSTD_LEVEL = -20  # the spool's: 1.8 GB/s for 54 % (RESULTS-mcap.md)
SERIES_PER_RUN_BYTES = 4096  # a run's channels and their counts, held until the
# summary (RESULTS-mcap.md)
STEP_BYTES, UPDATE_BYTES = 800, 330  # a step's records (761 measured, a star tracked) and an
# update's (325)
FOXGLOVE_SCHEMAS = Path(__file__).with_name("foxglove_schemas")
# the orientation that turns a pose's +x onto +y (the boresight of the inner gimbal frame)
_X_TO_Y = np.array([0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])
_AXES = "xyz"


def _per_axis(prefix: str, unit: str) -> list:
    return [(f"{prefix}_{a}_{unit}", "double") for a in _AXES]


# The pads messages: (field, type) in field-number order (from 1).  Units are in the names;
# residuals are sin eps_I and sin eps_O in arcsec, the bias error is truth - estimate, the
# bounds are +/-3 times the filter's 1-sigma after the update.
PADS_MESSAGES = {
    "attitude": [
        ("t_s", "double"),
        ("p_true", "repeated double"),
        ("p_hat", "repeated double"),
        *_per_axis("error", "arcsec"),
        ("error_rss_arcsec", "double"),
    ],
    "rates": [
        ("t_s", "double"),
        *_per_axis("omega_true", "deg_per_hr"),
        *_per_axis("omega_hat", "deg_per_hr"),
    ],
    "gimbals": [("t_s", "double"), ("outer_deg", "double"), ("inner_deg", "double")],
    "updates": [
        ("star", "sfixed32"),
        ("measured", "bool"),
        ("t_s", "double"),
        ("error_pre_rss_arcsec", "double"),
        *_per_axis("error", "arcsec"),
        ("error_rss_arcsec", "double"),
        *_per_axis("sigma", "arcsec"),
        *_per_axis("plus_3sigma", "arcsec"),
        *_per_axis("minus_3sigma", "arcsec"),
        ("residual_1_arcsec", "double"),
        ("residual_2_arcsec", "double"),
        ("nis", "double"),
        ("nees", "double"),
        *_per_axis("bias_hat", "deg_per_hr"),
        *_per_axis("bias_error", "deg_per_hr"),
        *_per_axis("bias_sigma", "deg_per_hr"),
        ("outer_deg", "double"),
        ("inner_deg", "double"),
    ],
}
STEP_CHANNELS = ("tf", "line_of_sight", "attitude", "rates", "gimbals")
FOXGLOVE = {"tf": "foxglove.FrameTransforms", "line_of_sight": "foxglove.PoseInFrame"}
CHANNELS = (*STEP_CHANNELS, "updates")
PADS_PROTO = "pads/timeseries.proto"


def frame_quaternions(p_true, p_hat, eps_o_rad, eps_i_rad, C_tracker_from_pads) -> dict:
    """Foxglove (x, y, z, w) rotations of a run's frames, arrays (n_t, 4): ``pads_true`` and
    ``pads_estimated`` in ``eci``, ``outer_gimbal`` in ``pads_true``, ``inner_gimbal`` in
    ``outer_gimbal``, and ``line_of_sight`` (the pose whose +x is the boresight) in
    ``pads_true``.  Each is the ESP of C_child_from_parent."""
    return _frame_quaternions(
        p_true, p_hat, eps_o_rad, eps_i_rad, _gimbal_basis(C_tracker_from_pads)
    )


def _gimbal_basis(C_tracker_from_pads) -> tuple[np.ndarray, np.ndarray]:
    """The gimbal frames as linear maps of the half-angle sines and cosines (the ESP product
    is bilinear): outer = R1(eps_O)^T (x) mount = (s, c) @ K, K (2, 4), and the line of sight
    X_TO_Y (x) R3(eps_I)^T (x) outer = (s_I s, s_I c, c_I s, c_I c) @ L, L (4, 4), with
    s, c = sin, cos(eps_O / 2) and s_I, c_I = sin, cos(eps_I / 2)."""
    mount = esp_from_dcm(np.asarray(C_tracker_from_pads, dtype=float))
    x_axis, z_axis = np.array([1.0, 0.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0, 0.0])
    K = np.stack([esp_multiply(x_axis, mount), mount])
    L = np.stack(
        [esp_multiply(_X_TO_Y, esp_multiply(z_axis, k)) for k in K]
        + [esp_multiply(_X_TO_Y, k) for k in K]
    )
    return K, L


def _frame_quaternions(p_true, p_hat, eps_o_rad, eps_i_rad, basis) -> dict:
    """``frame_quaternions`` with the mount's ``_gimbal_basis``."""
    K, L = basis
    eo, ei = np.asarray(eps_o_rad, dtype=float) / 2, np.asarray(eps_i_rad, dtype=float) / 2
    s, c, s_i, c_i = np.sin(eo), np.cos(eo), np.sin(ei), np.cos(ei)
    z = np.zeros_like(ei)
    return {
        "pads_true": np.asarray(p_true, dtype=float),
        "pads_estimated": np.asarray(p_hat, dtype=float),
        "outer_gimbal": np.stack([s, c], -1) @ K,
        "inner_gimbal": np.stack([z, z, s_i, c_i], -1),  # R3(eps_I)^T
        "line_of_sight": np.stack([s_i * s, s_i * c, c_i * s, c_i * c], -1) @ L,
    }


# --------------------------------------------------------------------------- protobuf


def _varint(n: int) -> bytes:
    out = bytearray()
    while n >= 0x80:
        out.append(n & 0x7F | 0x80)
        n >>= 7
    out.append(n)
    return bytes(out)


def _tag(number: int, wire_type: int) -> bytes:
    return _varint(number << 3 | wire_type)


def _nested(number: int, items: list) -> list:
    """A length-delimited field (a message, a string, packed numbers) around ``items``."""
    return [_tag(number, 2) + _varint(_size(items)), *items]


def _string(number: int, text: str) -> list:
    return _nested(number, [text.encode()])


def _descriptor_set() -> bytes:
    """The FileDescriptorSet of ``pads/timeseries.proto`` (the pads messages), encoded by hand
    (descriptor.proto: FileDescriptorProto name 1, package 2, message_type 4, syntax 12;
    DescriptorProto name 1, field 2; FieldDescriptorProto name 1, number 3, label 4, type 5)."""
    types = {"double": (1, 1), "repeated double": (3, 1), "sfixed32": (1, 15), "bool": (1, 8)}
    messages = []
    for name, spec in PADS_MESSAGES.items():
        fields = []
        for number, (field, kind) in enumerate(spec, 1):
            label, type_ = types[kind]
            fields += _nested(
                2,
                [
                    *_string(1, field),
                    _tag(3, 0) + _varint(number),
                    _tag(4, 0) + _varint(label),
                    _tag(5, 0) + _varint(type_),
                ],
            )
        messages += _nested(4, [*_string(1, name), *fields])
    file = _nested(
        1, [*_string(1, PADS_PROTO), *_string(2, "pads"), *messages, *_string(12, "proto3")]
    )
    return b"".join(file)


class _Slot(NamedTuple):
    """Bytes of a record filled per row: ``values[key]`` (``values[name][:, index]`` for a key
    ``(name, index)``) or, with ``run``, the run's constant ``run[key]`` (channel ids, frame
    ids); into ``dtype``'s subfield ``field`` if given, over the ``initial`` bytes."""

    key: object
    dtype: np.dtype
    run: bool = False
    field: str | None = None
    initial: bytes = b""


class _Mark(NamedTuple):
    """Where a message record of ``channel`` (a name of CHANNELS) starts."""

    channel: str


_F8, _I4, _U1, _U2 = (np.dtype(t) for t in ("<f8", "<i4", "u1", "<u2"))
_F8X4 = np.dtype(("<f8", (4,)))
_TIMES = np.dtype(("<u8", (2,)))  # log and publish times
_VARINT_BYTES = [np.dtype(("u1", (n,))) for n in range(11)]


def _size(items) -> int:
    return sum(
        len(i) if isinstance(i, bytes) else 0 if isinstance(i, _Mark) else i.dtype.itemsize
        for i in items
    )


class _Layout:
    """Fixed-size records of constant bytes, slots and marks (a list of them)."""

    def __init__(self, items: list):
        template, names, formats, offsets = bytearray(), [], [], []
        self.slots, self.marks = [], []
        for item in items:
            if isinstance(item, bytes):
                template += item
            elif isinstance(item, _Mark):
                self.marks.append((item.channel, len(template)))
            else:
                names.append(f"f{len(names)}")
                formats.append(item.dtype)
                offsets.append(len(template))
                self.slots.append(item)
                template += item.initial or bytes(item.dtype.itemsize)
        self.size = len(template)
        self.template = np.frombuffer(bytes(template), np.uint8)
        self.dtype = np.dtype(
            {"names": names, "formats": formats, "offsets": offsets, "itemsize": self.size}
        )
        self.names = names
        self.arrays = {
            s.key if isinstance(s.key, str) else s.key[0] for s in self.slots if not s.run
        }

    def fill(self, n: int, values: dict, run: dict) -> np.ndarray:
        """The records of ``n`` rows, (n, size) bytes."""
        template = self.template.copy()
        constants = template.view(self.dtype)
        for name, slot in zip(self.names, self.slots, strict=True):
            if slot.run:
                constants[name] = run[slot.key]
        out = np.empty((n, self.size), np.uint8)
        out[:] = template
        rows = out.view(self.dtype)[:, 0]
        for name, slot in zip(self.names, self.slots, strict=True):
            if not slot.run:
                value = (
                    values[slot.key]
                    if isinstance(slot.key, str)
                    else values[slot.key[0]][:, slot.key[1]]
                )
                if slot.field is None:
                    rows[name] = value
                else:
                    rows[name][slot.field] = value
        return out


def _message(channel: str, payload: list) -> list:
    """An MCAP message record (``mcap_chunks.message_record_start``; sequence 0; publish time
    = log time = ``values["log"]``) of ``payload``."""
    from pads_models.kinds.mcap_chunks import message_record_start  # mcap: only when written

    return [
        _Mark(channel),
        message_record_start(_size(payload)),
        _Slot(f"channel.{channel}", _U2, run=True),
        bytes(4),
        _Slot(("log", None), _TIMES),
        *payload,
    ]


def _doubles(key, numbers: list[int]) -> list:
    """``double`` fields ``numbers`` from the columns ``values[key]`` (n, len(numbers)), as
    slots of (tag, value) pairs (one per tag length)."""
    items, start = [], 0
    tags = [_tag(n, 1) for n in numbers]
    while start < len(tags):
        stop = start
        while stop < len(tags) and len(tags[stop]) == len(tags[start]):
            stop += 1
        pair = np.dtype([("tag", _VARINT_BYTES[len(tags[start])]), ("v", _F8)])
        name, cols = key if isinstance(key, tuple) else (key, slice(0, len(numbers)))
        items.append(
            _Slot(
                (name, slice(cols.start + start, cols.start + stop)),
                np.dtype((pair, (stop - start,))),
                field="v",
                initial=b"".join(t + bytes(8) for t in tags[start:stop]),
            )
        )
        start = stop
    return items


def _pads_payload(kind: str) -> list:
    """A pads message whose numbers are the columns of ``values[kind]``, in field order."""
    items, col, run = [], 0, []  # run: consecutive double fields
    for number, (field, type_) in enumerate([*PADS_MESSAGES[kind], ("", "end")], 1):
        if type_ != "double" and run:
            items += _doubles((kind, slice(col - len(run), col)), run)
            run = []
        if type_ == "double":
            run.append(number)
            col += 1
        elif type_ == "repeated double":
            items += _nested(number, [_Slot((kind, slice(col, col + 4)), _F8X4)])
            col += 4
        elif type_ == "sfixed32":
            items += [_tag(number, 5), _Slot(field, _I4)]
        elif type_ == "bool":
            items += [_tag(number, 0), _Slot(field, _U1)]
    return items


def _timestamp(sec_len: int, nsec_len: int) -> list:
    """google.protobuf.Timestamp {seconds 1, nanos 2} from the varint bytes of the row (nanos
    left out when zero)."""
    return [_tag(1, 0), _Slot("sec", _VARINT_BYTES[sec_len])] + (
        [_tag(2, 0), _Slot("nsec", _VARINT_BYTES[nsec_len])] if nsec_len else []
    )


def _frame_id(number: int, frame: str, prefix_len: int) -> list:
    """A frame id field: ``eci``, or the run's ``run_NNNN/<frame>`` (``run["frame.<frame>"]``,
    ``prefix_len`` bytes of prefix)."""
    if frame == "eci":
        return _string(number, frame)
    return _nested(
        number, [_Slot(f"frame.{frame}", np.dtype(f"S{prefix_len + 1 + len(frame)}"), run=True)]
    )


_FRAMES = [
    ("eci", "pads_true"),
    ("eci", "pads_estimated"),
    ("pads_true", "outer_gimbal"),
    ("outer_gimbal", "inner_gimbal"),
]


@functools.lru_cache(maxsize=64)
def _step_layout(prefix_len: int, att: bool, gim: bool, sec_len: int, nsec_len: int) -> _Layout:
    """The records of a step: tf (if ``att``; with the gimbal frames if ``gim``),
    line_of_sight (if ``gim``), attitude, rates, gimbals."""
    stamp = _nested(1, _timestamp(sec_len, nsec_len))
    items = []
    if att:
        transforms = []
        for parent, child in _FRAMES[: 4 if gim else 2]:
            transforms += _nested(
                1,
                [
                    *stamp,
                    *_frame_id(2, parent, prefix_len),
                    *_frame_id(3, child, prefix_len),
                    *_nested(4, []),
                    *_nested(5, _doubles(child, [1, 2, 3, 4])),
                ],
            )
        items += _message("tf", transforms)
    if gim:
        pose = [*_nested(1, []), *_nested(2, _doubles("line_of_sight", [1, 2, 3, 4]))]
        items += _message(
            "line_of_sight", [*stamp, *_frame_id(2, "pads_true", prefix_len), *_nested(3, pose)]
        )
    for kind in ("attitude", "rates", "gimbals"):
        items += _message(kind, _pads_payload(kind))
    return _Layout(items)


@functools.lru_cache(maxsize=1)
def _updates_layout() -> _Layout:
    return _Layout(_message("updates", _pads_payload("updates")))


_VARINT_LIMITS = np.array([2 ** (7 * k) for k in range(1, 10)], dtype=np.uint64)
_SHIFTS = np.arange(0, 70, 7, dtype=np.uint64)


def _varint_lengths(u: np.ndarray):
    """The varint lengths of the uint64 ``u``: one number when they are all the same."""
    if u.size:
        lo, hi = np.searchsorted(_VARINT_LIMITS, [u.min(), u.max()], side="right") + 1
        if lo == hi:
            return int(lo)
    return np.searchsorted(_VARINT_LIMITS, u, side="right") + 1


def _varints(u: np.ndarray, length: int) -> np.ndarray:
    """Varints of ``length`` bytes (their canonical length) of the uint64 ``u``, (n, length)."""
    b = (u[:, None] >> _SHIFTS[:length]) & np.uint64(0x7F)
    b[:, :-1] |= np.uint64(0x80)
    return b.astype(np.uint8)


# --------------------------------------------------------------------------- the writer


def writer_memory_bytes(runs: int, steps: int, updates: int) -> int:
    """The writer's peak for ``runs`` series runs of ``steps`` decimated steps and
    ``updates`` updates each: the runs held (a group, at most ``GROUP_BYTES`` and a run, and
    their message arrays, a fifth more), a window merged into its chunk (the parts, the
    chunk joined and compressed), a run being laid out, and until the summary, per run, its
    channels and, per chunk, an index entry (10 bytes) for each of its six channels."""
    if runs <= 0:
        return 0
    run_bytes = steps * STEP_BYTES + updates * UPDATE_BYTES
    chunks = runs * run_bytes // CHUNK_SIZE_BYTES + 1
    held = min(runs * run_bytes, GROUP_BYTES + run_bytes) * 6 // 5
    return (
        held
        + 3 * CHUNK_SIZE_BYTES
        + 2 * run_bytes
        + runs * (SERIES_PER_RUN_BYTES + chunks * len(CHANNELS) * 10)
    )


class _Messages(NamedTuple):
    """Message records in log time order: their bytes and, per message, its log time, its
    start in ``data``, its length and its channel id."""

    data: bytes
    times: np.ndarray  # uint64
    starts: np.ndarray  # int64
    lengths: np.ndarray  # int64
    channels: np.ndarray  # uint16

    def rows(self, lo: int, hi: int) -> _Messages:
        return _Messages(
            self.data,
            self.times[lo:hi],
            self.starts[lo:hi],
            self.lengths[lo:hi],
            self.channels[lo:hi],
        )

    @classmethod
    def unpack(cls, blob: bytes) -> _Messages:
        """A piece of the spool (``_pack``)."""
        n, size = struct.unpack_from("<QQ", blob)
        at = 16 + size
        times = np.frombuffer(blob, "<u8", n, at)
        lengths = np.frombuffer(blob, "<u4", n, at + 8 * n).astype(np.int64)
        channels = np.frombuffer(blob, "<u2", n, at + 12 * n)
        return cls(memoryview(blob)[16:at], times, np.cumsum(lengths) - lengths, lengths, channels)


def _pack(segments: list, times, lengths, channels) -> bytes:
    """Merged records (``_merge``) as one piece of the spool: sizes, records, arrays."""
    size = int(lengths.sum())
    return b"".join(
        [
            struct.pack("<QQ", len(times), size),
            *segments,
            times.tobytes(),
            lengths.astype("<u4").tobytes(),
            channels.astype("<u2").tobytes(),
        ]
    )


def _merge(parts: list[_Messages]) -> tuple[list, np.ndarray, np.ndarray, np.ndarray]:
    """The messages of ``parts`` in log time order (at one time: in the order of the parts,
    then their own): the records as slices of the parts' data, and per message its log
    time, length and channel id."""
    times = np.concatenate([m.times for m in parts])
    order = np.argsort(times, kind="stable")
    times = times[order]
    part = np.repeat(np.arange(len(parts)), [len(m.times) for m in parts])[order]
    starts = np.concatenate([m.starts for m in parts])[order]
    lengths = np.concatenate([m.lengths for m in parts])[order]
    channels = np.concatenate([m.channels for m in parts])[order]
    # consecutive messages of one part that follow each other in its data: one slice
    cut = np.flatnonzero((part[1:] != part[:-1]) | (starts[1:] != starts[:-1] + lengths[:-1])) + 1
    first, last = np.concatenate([[0], cut]), np.concatenate([cut, [len(times)]]) - 1
    views = [memoryview(m.data) for m in parts]
    segments = [
        views[k][a:b]
        for k, a, b in zip(
            part[first].tolist(),
            starts[first].tolist(),
            (starts[last] + lengths[last]).tolist(),
            strict=True,
        )
    ]
    return segments, times, lengths, channels


class TimeseriesWriter:
    """An MCAP file written a run at a time (a simulation streams its Monte Carlo chunks):
    ``add_run`` with that run's decimated steps and updates (arrays (n_t, ...) and
    (n_updates, ...), SI units), then ``close``.  ``runs`` is how many runs will be added
    (the first ones); ``C_tracker_from_pads`` the true tracker mount (3, 3).

    The file is in log time order: each chunk holds a window of time of every run, its
    messages interleaved by log time, so a player decompresses one chunk for a moment.  The
    window is set by the first run (its bytes per second, times ``runs``, make a chunk of
    about ``CHUNK_SIZE_BYTES``).  The runs' records are held until they make
    ``GROUP_BYTES``; then that group is cut into its windows, each window's records merged in
    time order and kept, zstd-compressed at a fast level, in an unnamed spool file beside the
    file; at ``close`` each window's pieces (one per group) are merged into its chunk.
    Memory is bounded by a group and a window, not by the runs."""

    def __init__(
        self,
        path,
        epoch_unix_ns: int,
        runs: int,
        title: str,
        C_tracker_from_pads=None,
        compression: str = "zstd",
    ):
        from pads_models.kinds.mcap_chunks import ChunkedWriter

        if epoch_unix_ns < 0:
            raise ValueError("MCAP times are unsigned: an epoch before 1970 cannot be written")
        self.stream = open(path, "wb")
        self.writer = ChunkedWriter(self.stream, CHUNK_SIZE_BYTES, compression)
        self.writer.start(profile="", library="pads")
        pads = _descriptor_set()
        self.schema_ids = {
            name: self.writer.register_schema(name=f"pads.{name}", encoding="protobuf", data=pads)
            for name in PADS_MESSAGES
        }
        for name, schema in FOXGLOVE.items():
            self.schema_ids[name] = self.writer.register_schema(
                name=schema,
                encoding="protobuf",
                data=(FOXGLOVE_SCHEMAS / f"{schema.split('.')[1]}.bin").read_bytes(),
            )
        self.writer.add_metadata(
            "pads",
            {
                "title": title,
                "runs": str(runs),
                "frames": "eci -> run_NNNN/pads_true, "
                "run_NNNN/pads_estimated; run_NNNN/pads_true -> "
                "run_NNNN/outer_gimbal -> run_NNNN/inner_gimbal",
            },
        )
        self.epoch_unix_ns = epoch_unix_ns
        self.channels = {}  # each run's channel ids
        self.gimbal_basis = _gimbal_basis(
            np.eye(3) if C_tracker_from_pads is None else C_tracker_from_pads
        )
        self.folder, self.runs = Path(path).parent, max(runs, 1)
        self.window_ns: int | None = None
        self.group: list[_Messages] = []  # runs held, in the order added
        self.group_bytes = 0
        self.spool = None  # groups spooled: window -> pieces
        self.pieces: dict[int, list[tuple[int, int]]] = {}

    def _stamps(self, t_s) -> np.ndarray:
        return (
            self.epoch_unix_ns + np.round(np.asarray(t_s, dtype=float) * 1e9).astype(np.int64)
        ).astype(np.uint64)

    def add_run(self, run: int, steps: dict, updates: dict) -> None:
        """A run's steps and updates, or the next of its time segments (in time order)."""
        prefix = f"run_{run:04d}"
        if run not in self.channels:
            self.channels[run] = {
                f"channel.{name}": self.writer.register_channel(
                    f"/{prefix}/{name}", "protobuf", self.schema_ids[name]
                )
                for name in CHANNELS
            }
        constants = dict(self.channels[run])
        constants.update({f"frame.{f}": f"{prefix}/{f}".encode() for _, f in _FRAMES})
        t = np.asarray(steps["t_s"], dtype=float)
        stamps = self._stamps(t)
        values = self._step_values(steps, t, stamps)
        # a step's shape: transforms (p_true and p_hat defined; the gimbal frames: eps_O and
        # eps_I defined), line of sight (eps defined), the varint lengths of its timestamp
        att = np.isfinite(values["attitude"][:, 1:9]).all(-1)
        gim = np.isfinite(values["gimbals"][:, 1:]).all(-1)
        sec, nsec = np.divmod(stamps, np.uint64(10**9))
        shape = att * 1 + gim * 2 + _varint_lengths(sec) * 4
        if nsec.any():
            shape += np.where(nsec == 0, 0, _varint_lengths(nsec)) * 64
        codes, kind = np.unique(shape, return_inverse=True)
        order = np.argsort(kind, kind="stable")  # the steps grouped by shape, in time order
        first = np.searchsorted(kind[order], np.arange(len(codes)))
        if len(codes) > 1:
            values = {k: v[order] for k, v in values.items()}
            sec, nsec = sec[order], nsec[order]
        bounds = [*first.tolist(), len(t)]
        sources = []  # per shape: its layout, records and log times
        for i, code in enumerate(codes.tolist()):
            layout = _step_layout(
                len(prefix), bool(code & 1), bool(code & 2), code // 4 % 16, code // 64
            )
            rows = slice(bounds[i], bounds[i + 1])
            sub = {k: v[rows] for k, v in values.items()}
            sub["sec"] = _varints(sec[rows], code // 4 % 16)
            sub["nsec"] = _varints(nsec[rows], code // 64)
            sources.append((layout, layout.fill(len(sub["log"]), sub, constants), sub["log"]))
        u_stamps = self._stamps(updates["t_s"])
        if len(u_stamps):
            layout = _updates_layout()
            sources.append(
                (
                    layout,
                    layout.fill(len(u_stamps), self._update_values(updates, u_stamps), constants),
                    u_stamps,
                )
            )
        self._add(sources, kind, order, first, stamps, u_stamps, constants)

    def _add(self, sources, kind, order, first, stamps, u_stamps, constants) -> None:
        """The records of ``sources`` (per step shape, then the updates; step k is row
        ``k' - first[kind[k]]`` of source ``kind[k]``, k' its place in ``order``) in time
        order (an update after the step of its time), held as the run's ``_Messages``."""
        n_t = len(stamps)
        if not sources:
            return
        # source and row of every record, in the file's order: step k is at 2k + 1, an update
        # after the steps up to its time and before step k at 2k (stable: in their order)
        src = np.empty(n_t + len(u_stamps), np.int64)
        row = np.empty_like(src)
        src[:n_t] = kind
        row[order] = np.arange(n_t) - first[kind[order]]
        src[n_t:] = len(sources) - 1
        row[n_t:] = np.arange(len(u_stamps))
        key = np.concatenate(
            [2 * np.arange(n_t) + 1, 2 * np.searchsorted(stamps, u_stamps, side="right")]
        )
        order = np.argsort(key, kind="stable")
        src, row = src[order], row[order]
        times = np.concatenate([stamps, u_stamps])[order]
        sizes = np.array([layout.size for layout, _, _ in sources])[src]
        start = np.cumsum(sizes) - sizes
        # runs of consecutive records of one source are copied as one slice
        cut = np.flatnonzero((src[1:] != src[:-1]) | (row[1:] != row[:-1] + 1)) + 1
        begins = np.concatenate([[0], cut]).tolist()
        ends = np.concatenate([cut, [len(src)]]).tolist()
        data = [memoryview(records).cast("B") for _, records, _ in sources]
        src_l, row_l = src.tolist(), row.tolist()
        segments = []
        for a, b in zip(begins, ends, strict=True):
            size = sources[src_l[a]][0].size
            segments.append(data[src_l[a]][row_l[a] * size : (row_l[b - 1] + 1) * size])
        # per channel, where its message sits in each source's record (-1: not there)
        offset = np.full((len(sources), len(CHANNELS)), -1, np.int64)
        for s, (layout, _, _) in enumerate(sources):
            for channel, at in layout.marks:
                offset[s, CHANNELS.index(channel)] = at
        parts = []  # (log time, start, channel id) of every message
        for c, channel in enumerate(CHANNELS):
            at = offset[src, c]
            held = at >= 0
            if held.any():
                parts.append(
                    (
                        times[held],
                        (start + at)[held],
                        np.full(int(held.sum()), constants[f"channel.{channel}"], np.uint16),
                    )
                )
        msg_times, msg_starts, channels = (np.concatenate(x) for x in zip(*parts, strict=True))
        in_file = np.argsort(msg_starts, kind="stable")
        data = b"".join(segments)
        msg_starts = msg_starts[in_file]
        self._hold(
            _Messages(
                data,
                msg_times[in_file].astype(np.uint64),
                msg_starts,
                np.diff(msg_starts, append=len(data)),
                channels[in_file],
            )
        )

    def _windows(self, m: _Messages) -> np.ndarray:
        """The window of each message of ``m``, the first run's setting it."""
        if self.window_ns is None:
            span = int(m.times[-1]) - int(m.times[0])
            self.window_ns = (
                max(1, int(CHUNK_SIZE_BYTES * span / (len(m.data) * self.runs))) if span else 2**62
            )
        return (m.times.astype(np.int64) - self.epoch_unix_ns) // self.window_ns

    def _hold(self, m: _Messages) -> None:
        self._windows(m)
        self.group.append(m)
        self.group_bytes += len(m.data)
        if self.group_bytes >= GROUP_BYTES:
            self._spool_group()

    def _group_windows(self):
        """(window, the group's messages in it: a part per run) in window order; the group
        emptied."""
        group, self.group, self.group_bytes = self.group, [], 0
        if not group:
            return
        windows = [self._windows(m) for m in group]
        every = np.unique(np.concatenate(windows))
        bounds = [np.searchsorted(w, np.append(every, every[-1] + 1)).tolist() for w in windows]
        for k, w in enumerate(every.tolist()):
            yield (
                w,
                [
                    m.rows(b[k], b[k + 1])
                    for m, b in zip(group, bounds, strict=True)
                    if b[k + 1] > b[k]
                ],
            )

    def _spool_group(self) -> None:
        """The group's windows, each merged, appended to the spool."""
        import tempfile

        import zstandard

        if self.spool is None:
            self.spool = tempfile.TemporaryFile(dir=self.folder, prefix=".timeseries-")
        compress = zstandard.ZstdCompressor(level=SPOOL_ZSTD_LEVEL).compress
        for w, parts in self._group_windows():
            blob = compress(_pack(*_merge(parts)))
            self.pieces.setdefault(w, []).append((self.spool.tell(), len(blob)))
            self.spool.write(blob)

    def _spooled_windows(self):
        """(window, its pieces read back from the spool) in window order."""
        import zstandard

        decompress = zstandard.ZstdDecompressor().decompress
        pieces, self.pieces = self.pieces, {}
        for w in sorted(pieces):
            parts = []
            for at, size in pieces[w]:
                self.spool.seek(at)
                parts.append(_Messages.unpack(decompress(self.spool.read(size))))
            yield w, parts

    def _chunks(self) -> None:
        """Every window as one chunk: from the group held or, if groups were spooled, from
        their pieces (the group held spooled too)."""
        if self.spool is not None and self.group:
            self._spool_group()
        windows = self._group_windows() if self.spool is None else self._spooled_windows()
        for _, parts in windows:
            segments, times, lengths, channels = _merge(parts)
            offsets = (np.cumsum(lengths) - lengths).astype(np.uint64)
            self.writer.add_records(segments, times, offsets, channels)
            self.writer.finish_chunk()

    def _step_values(self, steps: dict, t: np.ndarray, stamps: np.ndarray) -> dict:
        q = _frame_quaternions(
            steps["p_true"],
            steps["p_hat"],
            steps["eps_o_rad"],
            steps["eps_i_rad"],
            self.gimbal_basis,
        )
        err = steps["error_rad"] * ARCSEC_PER_RAD
        return {
            **q,
            "log": stamps,
            "attitude": np.concatenate(
                [
                    t[:, None],
                    q["pads_true"],
                    q["pads_estimated"],
                    err,
                    np.linalg.norm(err, axis=-1, keepdims=True),
                ],
                -1,
            ),
            "rates": np.concatenate(
                [
                    t[:, None],
                    steps["omega_true_rad_per_s"] * DEG_PER_HR_PER_RAD_PER_S,
                    steps["omega_hat_rad_per_s"] * DEG_PER_HR_PER_RAD_PER_S,
                ],
                -1,
            ),
            "gimbals": np.stack(
                [t, steps["eps_o_rad"] * DEG_PER_RAD, steps["eps_i_rad"] * DEG_PER_RAD], -1
            ),
        }

    @staticmethod
    def _update_values(u: dict, stamps: np.ndarray) -> dict:
        n = len(stamps)
        sig = np.asarray(u["sigma_rad"], dtype=float) * ARCSEC_PER_RAD
        post = np.asarray(u["error_post_rad"], dtype=float) * ARCSEC_PER_RAD
        bias = [
            np.asarray(u.get(k, np.full((n, 3), np.nan)), dtype=float) * DEG_PER_HR_PER_RAD_PER_S
            for k in ("bias_hat_rad_per_s", "bias_error_rad_per_s", "bias_sigma_rad_per_s")
        ]
        m = np.concatenate(
            [
                np.asarray(u["t_s"], dtype=float)[:, None],
                np.linalg.norm(
                    np.asarray(u["error_pre_rad"], dtype=float) * ARCSEC_PER_RAD,
                    axis=-1,
                    keepdims=True,
                ),
                post,
                np.linalg.norm(post, axis=-1, keepdims=True),
                sig,
                3 * sig,
                -3 * sig,
                np.asarray(u["residual_rad"], dtype=float) * ARCSEC_PER_RAD,
                np.stack([u["nis"], u["nees"]], -1),
                *bias,
                np.stack([u["eps_o_rad"], u["eps_i_rad"]], -1) * DEG_PER_RAD,
            ],
            -1,
        )
        return {
            "log": stamps,
            "updates": m,
            "star": np.asarray(u["star"], dtype=np.int32),
            "measured": np.asarray(u["measured"], dtype=bool).astype(np.uint8),
        }

    def close(self) -> None:
        if self.stream is not None:
            try:
                self._chunks()
                self.writer.finish()
            finally:
                self.stream.close()
                self.stream = None
                if self.spool is not None:
                    self.spool.close()


# --------------------------------------------------------------------------- reading


class Damaged(ValueError):
    """A time series file that is not as pads writes it: its framing, its summary's CRC, a
    chunk's CRC, an index pointing outside the file, or a message."""


_FOOTER_BYTES = 1 + 8 + 8 + 8 + 4  # opcode, length, summary start, its offsets, CRC
_MAX_CHUNK_BYTES = 64 * CHUNK_SIZE_BYTES
_ATTITUDE_TOPIC = re.compile(r"/run_(\d{4,})/attitude")


def _damage_types() -> tuple:
    """What the mcap package and the decompressors raise on bytes that are no valid file
    (a record length, a string or a compressed frame read from damaged bytes)."""
    import zstandard
    from mcap.exceptions import McapError

    return (
        McapError,
        zstandard.ZstdError,
        RuntimeError,
        ValueError,
        KeyError,
        IndexError,
        struct.error,
        OverflowError,
        EOFError,
    )


def _why(exc: Exception) -> str:
    if isinstance(exc, KeyError):
        return f"a record names an unknown id {exc}"
    text = " ".join(str(exc).split())
    return text[:200] or type(exc).__name__


def read_summary(fh):
    """The summary of an open MCAP file (an ``mcap.summary.Summary``), checked before it is
    trusted: the magic at both ends, a footer pointing inside the file, the summary's CRC
    (which covers its channels and chunk indexes), and chunk indexes inside the data
    section, naming known channels, of sizes pads writes.  ``Damaged`` if any fails."""
    import io
    import zlib

    from mcap.records import Channel, ChunkIndex, Footer, Schema, Statistics
    from mcap.stream_reader import StreamReader
    from mcap.summary import Summary

    from pads_models.kinds.mcap_chunks import MAGIC

    size = os.fstat(fh.fileno()).st_size
    if size < 2 * len(MAGIC) + _FOOTER_BYTES:
        raise Damaged(f"{size} bytes, too short for an MCAP file")
    fh.seek(0)
    head = fh.read(len(MAGIC))
    end = size - len(MAGIC) - _FOOTER_BYTES
    fh.seek(end)
    tail = fh.read(_FOOTER_BYTES + len(MAGIC))
    if head != MAGIC or tail[_FOOTER_BYTES:] != MAGIC or tail[0] != 0x02:
        raise Damaged("not an MCAP file: its first or last bytes")
    length, start, offsets_start, crc = struct.unpack_from("<QQQI", tail, 1)
    if length != _FOOTER_BYTES - 9 or not len(MAGIC) < start <= offsets_start <= end:
        raise Damaged("its footer points outside the file (or to no summary)")
    fh.seek(start)
    body = fh.read(end - start)
    if crc and zlib.crc32(tail[: _FOOTER_BYTES - 4], zlib.crc32(body)) != crc:
        raise Damaged("its summary does not match the summary's CRC")
    summary = Summary()
    try:
        for record in StreamReader(
            io.BytesIO(body + tail[:_FOOTER_BYTES]), skip_magic=True
        ).records:
            if isinstance(record, Footer):
                break
            if isinstance(record, Statistics):
                summary.statistics = record
            elif isinstance(record, Schema):
                summary.schemas[record.id] = record
            elif isinstance(record, Channel):
                summary.channels[record.id] = record
            elif isinstance(record, ChunkIndex):
                summary.chunk_indexes.append(record)
    except _damage_types() as exc:
        raise Damaged(f"its summary: {_why(exc)}") from None
    for c in summary.channels.values():
        if c.schema_id not in summary.schemas:
            raise Damaged(f"channel {c.topic!r} names schema {c.schema_id}, not in the file")
    for ci in summary.chunk_indexes:
        if (
            not len(MAGIC)
            <= ci.chunk_start_offset
            <= ci.chunk_start_offset + ci.chunk_length
            <= start
            or ci.uncompressed_size > _MAX_CHUNK_BYTES
            or not set(ci.message_index_offsets) <= set(summary.channels)
        ):
            raise Damaged(
                f"the chunk index at {ci.chunk_start_offset} does not describe a chunk of this file"
            )
    return summary


def stored_attitude_runs(path) -> list[int]:
    """The Monte Carlo runs whose ``/run_NNNN/attitude`` a time series file holds (its
    checked summary)."""
    with open(path, "rb") as fh:
        channels = read_summary(fh).channels.values()
    found = (_ATTITUDE_TOPIC.fullmatch(c.topic) for c in channels)
    return sorted(int(m.group(1)) for m in found if m)


def read_topic(path, topic: str) -> list[tuple[int, dict]]:
    """The pads messages of ``topic`` in a time series file, as (log time, ``decode``d
    fields), in log time order: the summary checked (``read_summary``), every chunk read
    checked against its CRC.  ``Damaged`` if anything fails."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        read_summary(fh)
        fh.seek(0)
        try:
            return [
                (m.log_time, decode(s, c, m.data))
                for s, c, m in make_reader(fh, validate_crcs=True).iter_messages(topics=[topic])
            ]
        except _damage_types() as exc:
            raise Damaged(_why(exc)) from None


def decode(schema, channel, data: bytes) -> dict:
    """A pads message (``pads.attitude``, ``rates``, ``gimbals``, ``updates``) read back:
    field -> float, list of floats (the ESPs), int (star) or bool (measured); NaN where a
    number is undefined.  Protobuf as written now, or the JSON of files written before
    (its nulls read as NaN).  ``schema``, ``channel``: the mcap reader's records."""
    kind = schema.name.removeprefix("pads.")
    if schema.name != f"pads.{kind}" or kind not in PADS_MESSAGES:
        raise ValueError(f"{schema.name}: not a pads message")
    if channel.message_encoding not in ("json", "protobuf"):
        raise ValueError(f"{channel.topic}: encoding {channel.message_encoding!r}")
    fields = dict(enumerate(PADS_MESSAGES[kind], 1))
    defaults = {"double": 0.0, "repeated double": [], "sfixed32": 0, "bool": False}
    out = {field: defaults[type_] for field, type_ in fields.values()}
    try:
        if channel.message_encoding == "json":
            return {
                k: math.nan
                if v is None
                else [math.nan if x is None else x for x in v]
                if isinstance(v, list)
                else v
                for k, v in json.loads(data).items()
            }
        return _decode_protobuf(bytes(data), fields, out)
    except (IndexError, TypeError, AttributeError, ValueError, struct.error):
        raise ValueError(f"{channel.topic}: a truncated or damaged message") from None


def _decode_protobuf(data: bytes, fields: dict, out: dict) -> dict:
    i = 0
    while i < len(data):
        key, i = _read_varint(data, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _read_varint(data, i)
        elif wire == 1 or wire == 5:
            value, i = data[i : i + (8 if wire == 1 else 4)], i + (8 if wire == 1 else 4)
        elif wire == 2:
            n, i = _read_varint(data, i)
            value, i = data[i : i + n], i + n
        else:
            raise struct.error(f"wire type {wire}")
        if i > len(data):
            raise struct.error("past the end")
        if number in fields:
            field, type_ = fields[number]
            if type_ == "double":
                out[field] = struct.unpack("<d", value)[0]
            elif type_ == "repeated double":
                out[field] = list(struct.unpack(f"<{len(value) // 8}d", value))
            elif type_ == "sfixed32":
                out[field] = struct.unpack("<i", value)[0]
            else:
                out[field] = bool(value)
    return out


def _read_varint(data: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if b < 0x80:
            return value, i
