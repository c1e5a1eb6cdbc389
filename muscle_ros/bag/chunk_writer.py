"""The ``mcap`` library's Writer with a fast message path and chunks compressed on a thread.

:class:`ChunkWriter` writes exactly the records ``mcap.writer.Writer`` writes, byte for byte
(test_bag_writer checks it), with two changes in how:

- :meth:`ChunkWriter.add_message` packs a Message record (opcode, length, channel, sequence,
  log and publish times) with one ``struct`` call straight into the open chunk, where the
  library builds a record object and writes it field by field (about 3/4 of a replay's writing
  time at 100 muscles);
- with ``background=True``, a finished chunk is compressed (and its CRC computed) on a worker
  thread while the next one fills: zstd and lz4 release the GIL. The chunk, its message
  indexes and its chunk index are written, in the library's order, before anything else reaches
  the stream (the next chunk, a metadata record, ``flush``, ``finish``). The file therefore
  lags the messages by at most one chunk: a writer that splits by file size uses
  ``background=False``.

It reaches into the Writer's private state (``_Writer__*``): where the installed ``mcap`` lacks an
attribute it uses, it behaves as the plain Writer (test_chunk_writer compares the bytes with it).
"""
from __future__ import annotations

import struct
import zlib
from concurrent.futures import ThreadPoolExecutor

from mcap.data_stream import RecordBuilder
from mcap.records import Chunk, ChunkIndex, MessageIndex
from mcap.writer import CompressionType, IndexType, Writer

try:
    import lz4.frame
except ImportError:  # the Writer itself refuses lz4 then
    lz4 = None
try:
    import zstandard
except ImportError:
    zstandard = None

_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel id, sequence, log time, publish time
_MESSAGE_OPCODE = 0x05
_PRIVATE = ("_Writer__statistics", "_Writer__chunk_builder", "_Writer__chunk_size", "_Writer__compression",
            "_Writer__enable_crcs", "_Writer__enable_data_crcs", "_Writer__index_types", "_Writer__chunk_indices",
            "_Writer__stream", "_Writer__flush")


def _compress(compression: CompressionType, data: bytes, crc: bool) -> tuple[str, bytes, int]:
    """(compression name, compressed bytes, CRC of the uncompressed bytes or 0), as the Writer makes them."""
    if compression == CompressionType.LZ4:
        name, out = "lz4", lz4.frame.compress(data)
    elif compression == CompressionType.ZSTD:
        name, out = "zstd", zstandard.compress(data)
    else:
        name, out = "", data
    return name, out, zlib.crc32(data) if crc else 0


class ChunkWriter(Writer):
    """``mcap.writer.Writer`` (chunked) with a one-call message path and optional background compression."""

    def __init__(self, stream, *, background: bool = False, **kwargs):
        super().__init__(stream, **kwargs)
        self.fast = all(hasattr(self, name) for name in _PRIVATE) and self._Writer__chunk_builder is not None
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="mcap-chunk") if background and self.fast else None
        self._pending = None  # (future, uncompressed size, start, end, {channel id: MessageIndex})

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0):
        """As ``Writer.add_message``: the same record, the same statistics and index entries."""
        if not self.fast:
            return super().add_message(channel_id, log_time, data, publish_time, sequence)
        stats = self._Writer__statistics
        builder = self._Writer__chunk_builder
        if stats.message_count == 0:
            stats.message_start_time = log_time
        elif log_time < stats.message_start_time:
            stats.message_start_time = log_time
        if log_time > stats.message_end_time:
            stats.message_end_time = log_time
        stats.channel_message_counts[channel_id] += 1
        stats.message_count += 1
        if builder.num_messages == 0:
            builder.message_start_time = log_time
        elif log_time < builder.message_start_time:
            builder.message_start_time = log_time
        if log_time > builder.message_end_time:
            builder.message_end_time = log_time
        buffer = builder.record_writer._buffer
        index = builder.message_indices.get(channel_id)
        if not index:
            index = builder.message_indices[channel_id] = MessageIndex(channel_id=channel_id, records=[])
        index.records.append((log_time, buffer.tell()))
        builder.num_messages += 1
        buffer.write(_MESSAGE.pack(_MESSAGE_OPCODE, 22 + len(data), channel_id, sequence, log_time, publish_time))
        buffer.write(data)
        if buffer.tell() > self._Writer__chunk_size:
            self._Writer__finalize_chunk()

    # Overrides of the Writer's private steps (the names are the mangled ones it calls).

    def _Writer__finalize_chunk(self):
        builder = self._Writer__chunk_builder
        if self._pool is None or builder.num_messages == 0:
            return super()._Writer__finalize_chunk()
        self._Writer__statistics.chunk_count += 1
        data = builder.end()
        indices = dict(builder.message_indices)
        start, end = builder.message_start_time, builder.message_end_time
        builder.reset()
        self._Writer__flush()  # the records before the chunk, and the chunk before it
        future = self._pool.submit(_compress, self._Writer__compression, data, self._Writer__enable_crcs)
        self._pending = (future, len(data), start, end, indices)

    def _Writer__flush(self):
        if self._pending is not None:
            self._write_pending()
        super()._Writer__flush()

    def _write_pending(self):
        """Write the compressed pending chunk, its message indexes, and record its chunk index."""
        future, size, start, end, indices = self._pending
        self._pending = None
        compression, compressed, crc = future.result()
        stream = self._Writer__stream
        records = RecordBuilder()
        chunk_start = stream.tell()
        Chunk(compression=compression, data=compressed, message_start_time=start, message_end_time=end,
              uncompressed_crc=crc, uncompressed_size=size).write(records)
        chunk_length = records.count
        index = ChunkIndex(message_start_time=start, message_end_time=end, chunk_start_offset=chunk_start,
                           chunk_length=chunk_length, message_index_offsets={}, message_index_length=0,
                           compression=compression, compressed_size=len(compressed), uncompressed_size=size)
        if self._Writer__index_types & IndexType.MESSAGE:
            for channel_id, message_index in indices.items():
                index.message_index_offsets[channel_id] = chunk_start + records.count
                message_index.write(records)
        index.message_index_length = records.count - chunk_length
        out = records.end()
        if self._Writer__enable_data_crcs:
            self._Writer__data_section_crc = zlib.crc32(out, self._Writer__data_section_crc)
        stream.write(out)
        self._Writer__chunk_indices.append(index)

    def finish(self):
        try:
            super().finish()
        finally:
            if self._pool is not None:
                self._pool.shutdown()
