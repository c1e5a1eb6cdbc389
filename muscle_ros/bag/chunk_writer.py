"""The ``mcap`` library's Writer with a fast message path and chunks compressed off the caller's thread.

:class:`ChunkWriter` writes the records ``mcap.writer.Writer`` writes, byte for byte (test_chunk_writer
checks it), but faster:

- :meth:`ChunkWriter.add_message` packs a Message record (opcode, length, channel, sequence, log and
  publish times) with one ``struct`` call straight into the open chunk and updates the statistics and
  the message index in place, where the library builds a record object and writes it field by field;
- :meth:`ChunkWriter.add_messages` does the same for a list of messages, splitting it into chunks
  where the per-message path would; a chunk's records are kept as a list of byte strings and
  joined once when it is finished;
- :meth:`ChunkWriter.add_packed` takes many messages as arrays (their heads' fields, their data as
  slices of a few buffers) and packs each chunk's records in one compiled call (records.pack);
- a finished chunk's Message Index records are packed with one ``struct`` call per channel (the
  library writes two fields at a time), and its Chunk record is written straight to the stream;
- ``background=True`` joins, compresses and writes each finished chunk (with its CRC and Message Index
  records) on a worker thread while the caller fills the next ones: the join of a large chunk, zstd,
  lz4, zlib's CRC and the file write release the GIL, so this overlaps with the caller's work on a
  second core.  Records reach the stream in the order they were made: the worker writes the chunks
  in turn, and every other record (metadata, summary, ``flush``) waits for those handed to it.  The
  caller waits only when IN_FLIGHT chunks are still with the worker.  While chunks wait,
  ``stream.tell()`` lags behind what was handed in.

``compression_level`` is zstd's level (``None``: the library's, 3); lz4 keeps its default.

It reaches into the Writer's private state (``_Writer__*``): where the installed ``mcap`` lacks an
attribute it uses, or chunking is off, it is the plain Writer (``fast`` is then False).
"""

from __future__ import annotations

import collections
import struct
import zlib
from concurrent.futures import ThreadPoolExecutor

import lz4.frame
import numpy as np
import zstandard
from mcap.opcode import Opcode
from mcap.records import ChunkIndex
from mcap.writer import CompressionType, IndexType, Writer

from . import records
from .records import HEAD_FIELDS, HEAD_SIZE

_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel id, sequence, log time, publish time
_MESSAGE_OPCODE = Opcode.MESSAGE
_MESSAGE_INDEX_OPCODE = Opcode.MESSAGE_INDEX
_CHUNK_OPCODE = Opcode.CHUNK
_CHUNK_HEAD = struct.Struct("<BQQQQII")  # opcode, length, start, end, uncompressed size, crc, compression length
IN_FLIGHT = 2  # finished chunks handed to the worker thread and not yet written, at most
_LIBRARY_ZSTD_LEVEL = 3  # zstandard.compress's default, which the library calls
_PRIVATE = (
    "_Writer__statistics",
    "_Writer__chunk_builder",
    "_Writer__chunk_size",
    "_Writer__finalize_chunk",
    "_Writer__flush",
    "_Writer__compression",
    "_Writer__enable_crcs",
    "_Writer__index_types",
    "_Writer__chunk_indices",
    "_Writer__stream",
    "_Writer__record_builder",
)


class ChunkWriter(Writer):
    """``mcap.writer.Writer`` whose messages go into the chunk in one call each (or per list), and
    whose chunks may be compressed on a worker thread (``background``)."""

    def __init__(self, stream, *, compression_level: int | None = None, background: bool = False, **kwargs):
        super().__init__(stream, **kwargs)
        self.fast = (
            all(hasattr(self, name) for name in _PRIVATE)
            and self._Writer__chunk_builder is not None
            and not getattr(self, "_Writer__enable_data_crcs", True)  # its CRC covers only the library's writes
        )
        self._indices: dict[int, list] = {}  # channel id -> [log time, offset, ...] of the open chunk
        self._parts: list = []  # the open chunk's Message records after the builder's (header, data, ...)
        self._size = 0  # their bytes
        self._pending = collections.deque()  # futures of the worker's chunk writes, oldest first
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="mcap-compress") if background and self.fast else None
        level = _LIBRARY_ZSTD_LEVEL if compression_level is None else compression_level
        self._zstd = zstandard.ZstdCompressor(level=level)

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0):
        """As ``Writer.add_message``: the same record, the same statistics and index entries."""
        if not self.fast:
            return super().add_message(channel_id, log_time, data, publish_time, sequence)
        self.add_messages(((channel_id, log_time, data, publish_time, sequence),))

    def add_messages(self, messages) -> None:
        """``add_message`` for each ``(channel_id, log_time, data, publish_time, sequence)``, in order."""
        if not self.fast:
            for message in messages:
                super().add_message(*message)
            return
        counts = self._Writer__statistics.channel_message_counts
        indices = self._indices
        limit = self._Writer__chunk_size
        pack = _MESSAGE.pack
        parts = self._parts
        position = self._Writer__chunk_builder.record_writer.count + self._size
        first = position
        count = 0
        low = high = None
        for channel_id, log_time, data, publish_time, sequence in messages:
            index = indices.get(channel_id)
            if index is None:
                index = indices[channel_id] = []
            index += (log_time, position)
            size = len(data)
            parts += (pack(_MESSAGE_OPCODE, HEAD_FIELDS + size, channel_id, sequence, log_time, publish_time), data)
            position += HEAD_SIZE + size
            counts[channel_id] += 1
            count += 1
            if low is None:
                low = high = log_time
            elif log_time < low:
                low = log_time
            elif log_time > high:
                high = log_time
            if position > limit:
                self._added(count, position - first, low, high)
                self._Writer__finalize_chunk()
                indices, parts = self._indices, self._parts
                position = first = self._Writer__chunk_builder.record_writer.count
                count = 0
                low = None
        if count:
            self._added(count, position - first, low, high)

    def add_packed(self, channel, sequence, log_time, publish_time, sources, source, start, end) -> None:
        """``add_message`` for each message i, in order, given as arrays (its head's fields; its data
        sources[source[i]][start[i]:end[i]], sources being uint8 arrays): each chunk's records packed
        by one compiled call (records.pack), with no Python step per message."""
        channel, log_time = np.asarray(channel, np.int64), np.asarray(log_time, np.int64)
        start, end = np.asarray(start, np.int64), np.asarray(end, np.int64)
        if not self.fast:
            for i in range(len(channel)):
                data = bytes(sources[source[i]][start[i] : end[i]])
                super().add_message(int(channel[i]), int(log_time[i]), data, int(publish_time[i]), int(sequence[i]))
            return
        ends = np.cumsum(end - start + HEAD_SIZE)  # each record's end from the first's start
        first = 0
        while first < len(channel):
            position = self._Writer__chunk_builder.record_writer.count + self._size
            before = int(ends[first - 1]) if first else 0
            last = max(first, int(np.searchsorted(ends, self._Writer__chunk_size - position + before, side="right")))
            full = last < len(channel)  # record `last` makes the chunk reach its size: the chunk ends there
            group = slice(first, last + 1 if full else len(channel))
            data, offsets = records.pack(
                channel[group], sequence[group], log_time[group], publish_time[group],
                sources, source[group], start[group], end[group],
            )  # fmt: skip
            self._index(channel[group], log_time[group], offsets + position)
            self._parts.append(data)
            logs = log_time[group]
            self._added(len(offsets), len(data), int(logs.min()), int(logs.max()))
            if full:
                self._Writer__finalize_chunk()
            first = group.stop

    def _index(self, channel, log_time, offsets) -> None:
        """Count messages of `channel` and add their (log time, offset in the chunk) to its index."""
        order = np.argsort(channel, kind="stable")
        unique, first, count = np.unique(channel[order], return_index=True, return_counts=True)
        entries = np.column_stack((log_time[order], offsets[order])).ravel().tolist()
        counts, indices = self._Writer__statistics.channel_message_counts, self._indices
        for k in np.argsort(order[first]).tolist():  # channels in order of appearance, as the library's index
            c, a, n = int(unique[k]), int(first[k]), int(count[k])
            counts[c] += n
            indices.setdefault(c, []).extend(entries[2 * a : 2 * (a + n)])

    def _added(self, count: int, size: int, low: int, high: int) -> None:
        """Count messages packed into the chunk (``size`` bytes, log times ``low`` to ``high``)."""
        self._size += size
        stats = self._Writer__statistics
        builder = self._Writer__chunk_builder
        if stats.message_count == 0 or low < stats.message_start_time:
            stats.message_start_time = low
        if high > stats.message_end_time:
            stats.message_end_time = high
        stats.message_count += count
        if builder.num_messages == 0 or low < builder.message_start_time:
            builder.message_start_time = low
        if high > builder.message_end_time:
            builder.message_end_time = high
        builder.num_messages += count

    @property
    def message_span(self) -> tuple[int, int]:
        """(first, last) log time [ns] of the messages added so far (0, 0 before any)."""
        stats = self._Writer__statistics
        return stats.message_start_time, stats.message_end_time

    def _into_builder(self) -> None:
        """Move the packed messages into the library's chunk builder (before it adds a record of its own)."""
        if self._parts:
            self._Writer__chunk_builder.record_writer._buffer.writelines(self._parts)
            self._parts = []
            self._size = 0

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        if self.fast:
            self._into_builder()
        return super().register_schema(name, encoding, data)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int, metadata=None) -> int:
        if self.fast:
            self._into_builder()
        return super().register_channel(topic, message_encoding, schema_id, {} if metadata is None else metadata)

    def _compress(self, data: bytes) -> tuple[bytes, int]:
        """(compressed data, CRC of the uncompressed data)."""
        compression = self._Writer__compression
        if compression == CompressionType.ZSTD:
            compressed = self._zstd.compress(data)
        elif compression == CompressionType.LZ4:
            compressed = lz4.frame.compress(data)
        else:
            compressed = data
        return compressed, zlib.crc32(data) if self._Writer__enable_crcs else 0

    def _Writer__finalize_chunk(self) -> None:  # the library's private method, replaced
        if not self.fast:
            return Writer._Writer__finalize_chunk(self)
        builder = self._Writer__chunk_builder
        if builder.num_messages == 0:
            return
        self._Writer__statistics.chunk_count += 1
        parts = [builder.record_writer.end(), *self._parts]
        fields = (parts, builder.message_start_time, builder.message_end_time, self._indices)
        self._indices, self._parts, self._size = {}, [], 0
        builder.message_indices.clear()
        builder.message_start_time = builder.message_end_time = builder.num_messages = 0
        if self._pool is None:
            self._write_chunk(*fields)
            return
        pending = self._pending
        pending.append(self._pool.submit(self._write_chunk, *fields))
        while pending and (len(pending) > IN_FLIGHT or pending[0].done()):
            pending.popleft().result()  # raises what the worker raised

    def _Writer__flush(self) -> None:  # the library's private method: every other record waits for the chunks
        while self._pending:
            self._pending.popleft().result()
        Writer._Writer__flush(self)

    def _write_chunk(self, parts: list, start: int, end: int, indices: dict) -> None:
        """The Chunk record of these records (joined, compressed) and its Message Index records, as the
        library writes them; on the worker thread with background, one chunk after the other."""
        data = b"".join(parts)
        compressed_data, crc = self._compress(data)
        compression = {CompressionType.ZSTD: b"zstd", CompressionType.LZ4: b"lz4"}.get(self._Writer__compression, b"")
        stream = self._Writer__stream  # what the record builder holds was made after the chunk: it follows
        chunk_start = stream.tell()
        length = 8 + 8 + 8 + 4 + 4 + len(compression) + 8 + len(compressed_data)
        head = _CHUNK_HEAD.pack(_CHUNK_OPCODE, length, start, end, len(data), crc, len(compression))
        stream.write(head + compression + struct.pack("<Q", len(compressed_data)))
        stream.write(compressed_data)
        index = ChunkIndex(
            message_start_time=start,
            message_end_time=end,
            chunk_start_offset=chunk_start,
            chunk_length=9 + length,
            message_index_offsets={},
            message_index_length=0,
            compression=compression.decode(),
            compressed_size=len(compressed_data),
            uncompressed_size=len(data),
        )
        if self._Writer__index_types & IndexType.MESSAGE:
            offset = chunk_start + 9 + length
            index_records = []
            for channel_id, entries in indices.items():
                index.message_index_offsets[channel_id] = offset
                size = 8 * len(entries)
                index_records.append(
                    struct.pack(f"<BQHI{len(entries)}Q", _MESSAGE_INDEX_OPCODE, 6 + size, channel_id, size, *entries)
                )
                offset += 15 + size
            stream.write(b"".join(index_records))
            index.message_index_length = offset - (chunk_start + 9 + length)
        self._Writer__chunk_indices.append(index)

    def finish(self) -> None:
        """As ``Writer.finish``; the worker thread, if any, is stopped."""
        try:
            super().finish()
        finally:
            self.shutdown()

    def shutdown(self) -> None:
        """Stop the worker thread once it has written the chunks handed to it (their errors are not
        raised here: call ``finish`` or ``flush`` first)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
            self._pending.clear()
