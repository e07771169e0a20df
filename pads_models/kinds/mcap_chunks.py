"""A lean chunked MCAP writer for many small messages (the time series of a simulation).

The ``mcap`` package's ``Writer`` spends about 30 microseconds of Python per message
(a record object, a record builder, per-field struct calls), which made the time series of
``run.timeseries_runs: all`` cost several times the simulation itself.  This writer takes
message records already laid out (``pads_models.kinds.timeseries`` builds them with numpy, from
``message_record_start``) with their log times, offsets and channels as numpy arrays, and
appends them to the open chunk.  The message indexes and chunk indexes, which name every
series run's channels in every chunk, are laid out with numpy (``chunk_index_record`` as
``mcap.records.ChunkIndex`` writes it); every other record (header, schemas, channels, chunk,
statistics, summary offsets, footer) is serialised by the ``mcap`` package's own record
classes, in the order and with the CRCs its ``Writer`` uses: magic, header, data section
(metadata; chunks holding the schema and channel records before their first message, each
chunk followed by its message indexes), data end, summary (schemas, channels, statistics,
chunk indexes, metadata indexes), summary offsets, footer, magic.  Files are read back by
``mcap.reader`` in the tests.
"""

from __future__ import annotations

import struct
import zlib
from collections import defaultdict

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
ZSTD_LEVEL = 1  # zstd level 3 (its default) is 2.4x slower and 6 % larger on these chunks
_MESSAGE_FIXED = 2 + 4 + 8 + 8  # channel, sequence, log and publish times


def message_record_start(data_length: int) -> bytes:
    """The opcode and length of a Message record with ``data_length`` bytes of data; then come
    its channel id (uint16), sequence (uint32), log and publish times (uint64) and the data,
    little-endian."""
    return struct.pack("<BQ", Opcode.MESSAGE, _MESSAGE_FIXED + data_length)


def chunk_index_record(
    start_time: int,
    end_time: int,
    offset: int,
    length: int,
    ids,
    at,
    index_length: int,
    compression: str,
    compressed_size: int,
    uncompressed_size: int,
) -> bytes:
    """A ChunkIndex record as ``mcap.records.ChunkIndex.write`` lays it out, its map of the
    message index offsets (``ids`` -> ``at``: every channel of the chunk, so every series
    run) packed with numpy rather than an entry at a time."""
    entries = np.empty(len(ids), np.dtype([("id", "<u2"), ("offset", "<u8")]))
    entries["id"], entries["offset"] = ids, at
    name = compression.encode()
    body = b"".join(
        [
            struct.pack("<QQQQI", start_time, end_time, offset, length, entries.nbytes),
            entries.tobytes(),
            struct.pack("<QI", index_length, len(name)),
            name,
            struct.pack("<QQ", compressed_size, uncompressed_size),
        ]
    )
    return struct.pack("<BQ", Opcode.CHUNK_INDEX, len(body)) + body


class ChunkedWriter:
    """``start``; ``register_schema`` / ``register_channel`` (ids from 1); ``add_records``
    (``finish_chunk`` closes the open chunk);
    ``add_metadata``; ``finish``.  Chunks of about ``chunk_size`` uncompressed bytes,
    compressed with ``compression`` ("zstd" or "lz4")."""

    def __init__(self, stream, chunk_size: int = 4 * 2**20, compression: str = "zstd"):
        if compression == "zstd":
            import zstandard

            self._compress = zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress
        elif compression == "lz4":
            import lz4.frame

            self._compress = lz4.frame.compress
        else:
            raise ValueError(f"compression: expected zstd or lz4, not {compression!r}")
        self.stream, self.chunk_size, self.compression = stream, chunk_size, compression
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.counts: dict[int, int] = defaultdict(int)
        self.chunk_indexes: list[bytes] = []  # serialised: every run's channels in each
        self.metadata_indexes: list[MetadataIndex] = []
        self.message_count = 0
        self.start_time = self.end_time = None
        self._reset_chunk()

    def _reset_chunk(self) -> None:
        self.parts: list = []  # the open chunk's records, joined when it closes
        self.chunk_length = 0
        self.messages: list = []  # (log times, offsets, channel ids) arrays
        self.chunk_start = self.chunk_end = None

    def _records(self, *records) -> bytes:
        b = RecordBuilder()
        for r in records:
            r.write(b)
        return b.end()

    def start(self, profile: str = "", library: str = "pads") -> None:
        self.stream.write(MAGIC + self._records(Header(profile=profile, library=library)))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self.schemas) + 1, name=name, encoding=encoding, data=data)
        self.schemas[schema.id] = schema
        self._append(self._records(schema))
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        channel = Channel(
            id=len(self.channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata={},
        )
        self.channels[channel.id] = channel
        self._append(self._records(channel))
        return channel.id

    def add_records(
        self, segments: list, times: np.ndarray, offsets: np.ndarray, channels: np.ndarray
    ) -> None:
        """Message records already laid out (``message_record_start``, channel, sequence, log
        and publish times, data), ``segments`` of bytes-like objects written in this order;
        per message, in file order, its log time, its offset from the first segment's start
        (uint64) and its channel id (uint16).  The segments are held, not copied, until the
        chunk closes: after them, once it holds more than ``chunk_size`` bytes."""
        base = np.uint64(self.chunk_length)
        for segment in segments:
            self._append(segment)
        if len(times):
            self.messages.append((times, offsets + base, channels))
            start, end = int(times.min()), int(times.max())
            self.chunk_start = start if self.chunk_start is None else min(self.chunk_start, start)
            self.chunk_end = end if self.chunk_end is None else max(self.chunk_end, end)
        if self.chunk_length > self.chunk_size:
            self.finish_chunk()

    def _append(self, data) -> None:
        self.parts.append(data)
        self.chunk_length += len(data)

    def add_metadata(self, name: str, data: dict) -> None:
        record = self._records(Metadata(name=name, metadata=data))
        self.metadata_indexes.append(
            MetadataIndex(offset=self.stream.tell(), length=len(record), name=name)
        )
        self.stream.write(record)

    def finish_chunk(self) -> None:
        """Write the open chunk (if it holds a message) and its message indexes, one per
        channel, in channel order."""
        if not self.messages:
            return
        data = b"".join(self.parts)
        compressed = self._compress(data)
        times, offsets, channels = (np.concatenate(x) for x in zip(*self.messages, strict=True))
        self.message_count += len(times)
        self.start_time = (
            self.chunk_start if self.start_time is None else min(self.start_time, self.chunk_start)
        )
        self.end_time = (
            self.chunk_end if self.end_time is None else max(self.end_time, self.chunk_end)
        )
        record = self._records(
            Chunk(
                compression=self.compression,
                data=compressed,
                message_start_time=self.chunk_start,
                message_end_time=self.chunk_end,
                uncompressed_crc=zlib.crc32(data),
                uncompressed_size=len(data),
            )
        )
        chunk_offset = self.stream.tell()
        self.stream.write(record)
        by_channel = np.argsort(channels, kind="stable")  # file order within a channel
        pairs = np.stack([times, offsets], -1).astype("<u8")[by_channel].tobytes()
        ids, first, counts = np.unique(channels[by_channel], return_index=True, return_counts=True)
        # a message index per channel: opcode, length, channel id, its pairs' bytes, pairs
        heads = np.zeros(
            len(ids),
            np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("bytes", "<u4")]),
        )
        heads["op"], heads["channel"], heads["bytes"] = Opcode.MESSAGE_INDEX, ids, counts * 16
        heads["length"] = 2 + 4 + counts * 16
        sizes = heads.itemsize + counts * 16
        at = chunk_offset + len(record) + np.cumsum(sizes) - sizes
        head_bytes = heads.tobytes()
        indexes = b"".join(
            part
            for k, (a, n) in enumerate(zip(first.tolist(), counts.tolist(), strict=True))
            for part in (
                head_bytes[k * heads.itemsize : (k + 1) * heads.itemsize],
                pairs[a * 16 : (a + n) * 16],
            )
        )
        self.stream.write(indexes)
        for channel_id, n in zip(ids.tolist(), counts.tolist(), strict=True):
            self.counts[channel_id] += n
        self.chunk_indexes.append(
            chunk_index_record(
                self.chunk_start,
                self.chunk_end,
                chunk_offset,
                len(record),
                ids,
                at,
                len(indexes),
                self.compression,
                len(compressed),
                len(data),
            )
        )
        self._reset_chunk()

    def finish(self) -> None:
        self.finish_chunk()
        self.stream.write(self._records(DataEnd(data_section_crc=0)))
        summary_start = self.stream.tell()
        groups = [
            (Opcode.SCHEMA, list(self.schemas.values())),
            (Opcode.CHANNEL, list(self.channels.values())),
            (
                Opcode.STATISTICS,
                [
                    Statistics(
                        message_count=self.message_count,
                        schema_count=len(self.schemas),
                        channel_count=len(self.channels),
                        attachment_count=0,
                        metadata_count=len(self.metadata_indexes),
                        chunk_count=len(self.chunk_indexes),
                        message_start_time=self.start_time or 0,
                        message_end_time=self.end_time or 0,
                        channel_message_counts=dict(self.counts),
                    )
                ],
            ),
            (Opcode.CHUNK_INDEX, self.chunk_indexes),
            (Opcode.METADATA_INDEX, self.metadata_indexes),
        ]
        summary, offsets = bytearray(), []
        for opcode, records in groups:
            if not records:
                continue
            group = b"".join(r if isinstance(r, bytes) else self._records(r) for r in records)
            offsets.append(
                SummaryOffset(
                    group_opcode=opcode,
                    group_start=summary_start + len(summary),
                    group_length=len(group),
                )
            )
            summary += group
        summary_offset_start = summary_start + len(summary)
        summary += self._records(*offsets)
        crc = zlib.crc32(
            struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
            zlib.crc32(summary),
        )
        self.stream.write(
            bytes(summary)
            + self._records(
                Footer(
                    summary_start=summary_start,
                    summary_offset_start=summary_offset_start,
                    summary_crc=crc,
                )
            )
            + MAGIC
        )
