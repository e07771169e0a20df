"""A lean chunked MCAP writer for many small messages (the time series of a simulation).

The ``mcap`` package's ``Writer`` spends about 30 microseconds of Python per message
(a record object, a record builder, per-field struct calls), which made the time series of
``run.timeseries_runs: all`` cost several times the simulation itself.  This writer takes a
run's message records already laid out (``pads_models.db.timeseries`` builds them with numpy,
from ``message_record_start``) with their message indexes as numpy arrays, and appends them
to the open chunk; every other record (header, schemas, channels, chunk, indexes, statistics,
summary offsets, footer) is serialised by the ``mcap`` package's own record classes, in the
order and with the CRCs its ``Writer`` uses: magic, header, data section (metadata; chunks
holding the schema and channel records before their first message, each chunk followed by
its message indexes), data end, summary (schemas, channels, statistics, chunk indexes,
metadata indexes), summary offsets, footer, magic.  Files are read back by ``mcap.reader``
in the tests.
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
    ChunkIndex,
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
ZSTD_LEVEL = 1       # zstd level 3 (its default) is 2.4x slower and 6 % larger on these chunks
_MESSAGE_FIXED = 2 + 4 + 8 + 8              # channel, sequence, log and publish times


def message_record_start(data_length: int) -> bytes:
    """The opcode and length of a Message record with ``data_length`` bytes of data; then come
    its channel id (uint16), sequence (uint32), log and publish times (uint64) and the data,
    little-endian."""
    return struct.pack("<BQ", Opcode.MESSAGE, _MESSAGE_FIXED + data_length)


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
        self.chunk_indexes: list[bytes] = []   # serialised: every run's channels in each
        self.metadata_indexes: list[MetadataIndex] = []
        self.message_count = 0
        self.start_time = self.end_time = None
        self._reset_chunk()

    def _reset_chunk(self) -> None:
        self.parts: list = []                # the open chunk's records, joined when it closes
        self.chunk_length = 0
        self.index: dict[int, list] = {}     # channel -> arrays (n, 2) of (log time, offset)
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
        channel = Channel(id=len(self.channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id, metadata={})
        self.channels[channel.id] = channel
        self._append(self._records(channel))
        return channel.id

    def add_records(self, segments: list, index: dict[int, np.ndarray], start_time: int,
                    end_time: int) -> None:
        """Message records already laid out (``message_record_start``, channel, sequence, log
        and publish times, data), ``segments`` of bytes-like objects written in this order;
        per channel the (log time, offset from the first segment's start) pairs of its
        messages, uint64 (n, 2) in file order (their offsets moved into the chunk in place);
        their first and last log times.  The segments are held, not copied, until the chunk
        closes: after them, once it holds more than ``chunk_size`` bytes."""
        base = np.uint64(self.chunk_length)
        for segment in segments:
            self._append(segment)
        for channel_id, pairs in index.items():
            pairs[:, 1] += base
            self.index.setdefault(channel_id, []).append(pairs)
            self.counts[channel_id] += len(pairs)
        if index:
            self.chunk_start = start_time if self.chunk_start is None else \
                min(self.chunk_start, start_time)
            self.chunk_end = end_time if self.chunk_end is None else max(self.chunk_end, end_time)
        if self.chunk_length > self.chunk_size:
            self.finish_chunk()

    def _append(self, data) -> None:
        self.parts.append(data)
        self.chunk_length += len(data)

    def add_metadata(self, name: str, data: dict) -> None:
        record = self._records(Metadata(name=name, metadata=data))
        self.metadata_indexes.append(MetadataIndex(offset=self.stream.tell(),
                                                   length=len(record), name=name))
        self.stream.write(record)

    def finish_chunk(self) -> None:
        if not self.index:
            return
        data = b"".join(self.parts)
        compressed = self._compress(data)
        n = sum(len(a) for v in self.index.values() for a in v)
        self.message_count += n
        self.start_time = self.chunk_start if self.start_time is None else \
            min(self.start_time, self.chunk_start)
        self.end_time = self.chunk_end if self.end_time is None else \
            max(self.end_time, self.chunk_end)
        record = self._records(Chunk(compression=self.compression, data=compressed,
                                     message_start_time=self.chunk_start,
                                     message_end_time=self.chunk_end,
                                     uncompressed_crc=zlib.crc32(data),
                                     uncompressed_size=len(data)))
        chunk_offset = self.stream.tell()
        self.stream.write(record)
        offsets, indexes = {}, bytearray()
        for channel_id, parts in self.index.items():
            offsets[channel_id] = chunk_offset + len(record) + len(indexes)
            pairs = np.concatenate(parts).tobytes()           # (log time, offset) pairs
            body = struct.pack("<HI", channel_id, len(pairs)) + pairs
            indexes += struct.pack("<BQ", Opcode.MESSAGE_INDEX, len(body)) + body
        self.stream.write(indexes)
        self.chunk_indexes.append(self._records(ChunkIndex(
            message_start_time=self.chunk_start, message_end_time=self.chunk_end,
            chunk_start_offset=chunk_offset, chunk_length=len(record),
            message_index_offsets=offsets, message_index_length=len(indexes),
            compression=self.compression, compressed_size=len(compressed),
            uncompressed_size=len(data))))
        self._reset_chunk()

    def finish(self) -> None:
        self.finish_chunk()
        self.stream.write(self._records(DataEnd(data_section_crc=0)))
        summary_start = self.stream.tell()
        groups = [(Opcode.SCHEMA, list(self.schemas.values())),
                  (Opcode.CHANNEL, list(self.channels.values())),
                  (Opcode.STATISTICS, [Statistics(
                      message_count=self.message_count, schema_count=len(self.schemas),
                      channel_count=len(self.channels), attachment_count=0,
                      metadata_count=len(self.metadata_indexes),
                      chunk_count=len(self.chunk_indexes),
                      message_start_time=self.start_time or 0,
                      message_end_time=self.end_time or 0,
                      channel_message_counts=dict(self.counts))]),
                  (Opcode.CHUNK_INDEX, self.chunk_indexes),
                  (Opcode.METADATA_INDEX, self.metadata_indexes)]
        summary, offsets = bytearray(), []
        for opcode, records in groups:
            if not records:
                continue
            group = b"".join(r if isinstance(r, bytes) else self._records(r) for r in records)
            offsets.append(SummaryOffset(group_opcode=opcode,
                                         group_start=summary_start + len(summary),
                                         group_length=len(group)))
            summary += group
        summary_offset_start = summary_start + len(summary)
        summary += self._records(*offsets)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start,
                                     summary_offset_start), zlib.crc32(summary))
        self.stream.write(bytes(summary) + self._records(Footer(
            summary_start=summary_start, summary_offset_start=summary_offset_start,
            summary_crc=crc)) + MAGIC)
