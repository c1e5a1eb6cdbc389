"""Whole MCAP chunks read at once: one read, one decompression, one CRC, and the chunk's messages
parsed together with numpy from its Message Index records.

:class:`MessageBatch` holds the messages of one chunk (or of a few chunks whose log times overlap)
as arrays: topic codes, log and publish times, sequence numbers, and the start and end of each
payload in one buffer.  :func:`read_chunk` reads and checks a chunk; :func:`chunk_messages` finds
its messages (from the Message Index records when the file has them, else by walking the records).
Errors are ``ValueError`` with what is wrong; the reader adds the file's name.
"""

from __future__ import annotations

import struct
import threading
import zlib
from dataclasses import dataclass

import lz4.frame
import numpy as np
import zstandard
from mcap.opcode import Opcode

from .records import HEAD_SIZE
from .records import heads as records_heads

_CHUNK_FIXED = struct.Struct("<BQQQQII")  # opcode, length, start, end, uncompressed size, crc, compression length
_RECORD_HEAD = struct.Struct("<BQ")
_INDEX_HEAD = struct.Struct("<BQHI")  # a Message Index record: opcode, length, channel id, records length


@dataclass
class MessageBatch:
    """Messages of one chunk, in reading order; ``topic[i]`` indexes ``topics`` (and ``types``)."""

    topics: list
    types: list
    topic: np.ndarray
    log_time_ns: np.ndarray
    publish_time_ns: np.ndarray
    sequence: np.ndarray
    buffer: bytes
    start: np.ndarray
    end: np.ndarray

    def __len__(self) -> int:
        return len(self.topic)

    def data(self, i: int) -> bytes:
        """The CDR payload of message ``i``."""
        return self.buffer[self.start[i] : self.end[i]]

    def payloads(self) -> list:
        """Every message's CDR payload, in order."""
        buffer = self.buffer
        return [buffer[s:e] for s, e in zip(self.start.tolist(), self.end.tolist())]

    def take(self, selection) -> "MessageBatch":
        """The messages ``selection`` (a slice, an index array or a boolean mask) picks, in its order."""
        return MessageBatch(
            self.topics,
            self.types,
            self.topic[selection],
            self.log_time_ns[selection],
            self.publish_time_ns[selection],
            self.sequence[selection],
            self.buffer,
            self.start[selection],
            self.end[selection],
        )

    def rows(self):
        """(topic code, log time, publish time, sequence, payload) of each message, as Python values."""
        return zip(
            self.topic.tolist(),
            self.log_time_ns.tolist(),
            self.publish_time_ns.tolist(),
            self.sequence.tolist(),
            self.payloads(),
        )


def from_messages(messages: list, topics: list, types: list, codes: dict) -> MessageBatch:
    """A batch of BagMessages (``codes``: topic name to topic code)."""
    sizes = np.fromiter((len(m.data) for m in messages), np.int64, len(messages))
    end = np.cumsum(sizes)
    return MessageBatch(
        topics,
        types,
        np.fromiter((codes[m.topic] for m in messages), np.int64, len(messages)),
        np.fromiter((m.log_time_ns for m in messages), np.int64, len(messages)),
        np.fromiter((m.publish_time_ns for m in messages), np.int64, len(messages)),
        np.fromiter((m.sequence for m in messages), np.int64, len(messages)),
        b"".join(m.data for m in messages),
        end - sizes,
        end,
    )


def merge(streams: list, key: str):
    """Batches of several streams of batches merged as ``heapq.merge`` merges their messages by the
    array ``key`` (ties: the earlier stream first), a run of messages at a time."""
    streams = [iter(s) for s in streams]

    def following(i):
        return next((b for b in streams[i] if len(b)), None)

    current = [following(i) for i in range(len(streams))]
    position = [0] * len(streams)
    while True:
        live = [i for i, b in enumerate(current) if b is not None]
        if not live:
            return
        if len(live) == 1:
            (i,) = live
            yield current[i].take(slice(position[i], None))
            yield from (b for b in streams[i] if len(b))
            return
        heads = {j: int(getattr(current[j], key)[position[j]]) for j in live}
        i = min(live, key=lambda j: (heads[j], j))
        keys = getattr(current[i], key)[position[i] :]
        ok = np.ones(len(keys), bool)
        before = [heads[j] for j in live if j < i]
        after = [heads[j] for j in live if j > i]
        if before:
            ok &= keys < min(before)
        if after:
            ok &= keys <= min(after)
        run = len(keys) if ok.all() else max(1, int(np.argmin(ok)))
        yield current[i].take(slice(position[i], position[i] + run))
        position[i] += run
        if position[i] == len(current[i]):
            current[i], position[i] = following(i), 0


def concatenate(batches: list) -> MessageBatch:
    """One batch of several (their buffers joined)."""
    if len(batches) == 1:
        return batches[0]
    shifts = np.cumsum([0] + [len(b.buffer) for b in batches[:-1]])
    return MessageBatch(
        batches[0].topics,
        batches[0].types,
        np.concatenate([b.topic for b in batches]),
        np.concatenate([b.log_time_ns for b in batches]),
        np.concatenate([b.publish_time_ns for b in batches]),
        np.concatenate([b.sequence for b in batches]),
        b"".join(b.buffer for b in batches),
        np.concatenate([b.start + s for b, s in zip(batches, shifts)]),
        np.concatenate([b.end + s for b, s in zip(batches, shifts)]),
    )


_LOCAL = threading.local()  # a zstd decompressor per thread (one must not be used by two threads at once)


def read_chunk(file, index) -> tuple[bytes, bytes]:
    """(the chunk's decompressed records, its Message Index records) of a ChunkIndex; ValueError if the
    chunk is malformed, does not decompress to its size, or fails its CRC."""
    file.seek(index.chunk_start_offset)
    raw = file.read(index.chunk_length + index.message_index_length)
    if len(raw) < index.chunk_length + index.message_index_length:
        raise ValueError(f"chunk at byte {index.chunk_start_offset} runs past the end of the file")
    opcode, length, _, _, size, crc, name_length = _CHUNK_FIXED.unpack_from(raw)
    if opcode != Opcode.CHUNK or 9 + length != index.chunk_length:
        raise ValueError(f"no chunk record at byte {index.chunk_start_offset}")
    at = _CHUNK_FIXED.size + name_length
    compression = raw[_CHUNK_FIXED.size : at].decode()
    (data_length,) = struct.unpack_from("<Q", raw, at)
    data = memoryview(raw)[at + 8 : at + 8 + data_length]
    if compression == "zstd":
        decompressor = getattr(_LOCAL, "zstd", None)
        if decompressor is None:
            decompressor = _LOCAL.zstd = zstandard.ZstdDecompressor()
        records = decompressor.decompress(data, max_output_size=size)
    elif compression == "lz4":
        records = lz4.frame.decompress(data)
    elif compression == "":
        records = bytes(data)
    else:
        raise ValueError(f"unsupported chunk compression {compression!r}")
    if len(records) != size:
        raise ValueError(f"chunk at byte {index.chunk_start_offset} decompresses to {len(records)} bytes, not {size}")
    if crc and (computed := zlib.crc32(records)) != crc:
        raise ValueError(f"chunk at byte {index.chunk_start_offset}: uncompressed crc {computed:#010x} != {crc:#010x}")
    return records, raw[index.chunk_length :]


def _indexed_offsets(index, message_indexes: bytes, codes: dict) -> tuple[np.ndarray, np.ndarray]:
    """(log times, offsets in the chunk) of the wanted channels' messages from the Message Index records."""
    logs, offsets = [], []
    base = index.chunk_start_offset + index.chunk_length
    for channel_id, at in index.message_index_offsets.items():
        if channel_id not in codes:
            raise ValueError(f"message on unknown channel {channel_id}")
        if codes[channel_id] is None:
            continue
        at -= base
        opcode, _, channel, size = _INDEX_HEAD.unpack_from(message_indexes, at)
        if opcode != Opcode.MESSAGE_INDEX or channel != channel_id:
            raise ValueError(f"no message index of channel {channel_id} at its offset")
        entries = np.frombuffer(message_indexes, "<u8", size // 8, at + _INDEX_HEAD.size).reshape(-1, 2)
        logs.append(entries[:, 0])
        offsets.append(entries[:, 1])
    if not logs:
        return np.empty(0, np.uint64), np.empty(0, np.uint64)
    return np.concatenate(logs), np.concatenate(offsets)


def _walked_offsets(records: bytes, codes: dict) -> np.ndarray:
    """Offsets of the wanted Message records in a chunk, found by walking its records."""
    offsets = []
    at, end = 0, len(records)
    unpack = _RECORD_HEAD.unpack_from
    while at + 9 <= end:
        opcode, length = unpack(records, at)
        if opcode == Opcode.MESSAGE:
            channel = struct.unpack_from("<H", records, at + 9)[0]
            if channel not in codes:
                raise ValueError(f"message on unknown channel {channel}")
            if codes[channel] is not None:
                offsets.append(at)
        at += 9 + length
    if at != end:
        raise ValueError("a record runs past the end of its chunk")
    return np.array(offsets, np.uint64)


def chunk_messages(records: bytes, index, message_indexes: bytes | None, codes: dict, topics, types):
    """The messages of a chunk in file order, as a MessageBatch.  ``codes`` maps every channel id of
    the file to its topic code, or to None for a channel not wanted.  Uses the Message Index records
    when the chunk has them."""
    channels = {channel_id: code for channel_id, code in codes.items() if code is not None}
    if index.message_index_offsets and message_indexes is not None:
        _, offsets = _indexed_offsets(index, message_indexes, codes)
        offsets = np.sort(offsets)
    else:
        offsets = _walked_offsets(records, codes)
    count = len(offsets)
    if count and int(offsets[-1]) + HEAD_SIZE > len(records):
        raise ValueError("a message index entry points past the end of its chunk")
    raw = np.frombuffer(records, np.uint8)
    heads = records_heads(raw, offsets)
    if count and not (heads["opcode"] == Opcode.MESSAGE).all():
        raise ValueError("a message index entry does not point at a message")
    start = offsets.astype(np.int64) + HEAD_SIZE
    end = offsets.astype(np.int64) + 9 + heads["length"].astype(np.int64)
    if count and (end.max() > len(records) or (end < start).any()):
        raise ValueError("a message runs past the end of its chunk")
    lookup = np.full(max(channels, default=0) + 1 if channels else 1, -1, np.int64)
    for channel_id, code in channels.items():
        lookup[channel_id] = code
    channel = heads["channel"].astype(np.intp)
    if count and (channel >= len(lookup)).any():
        raise ValueError("a message on an unknown channel")
    topic = lookup[channel] if count else np.empty(0, np.int64)
    if count and (topic < 0).any():
        raise ValueError("a message on an unknown channel")
    return MessageBatch(
        topics,
        types,
        topic,
        heads["log"].astype(np.int64),
        heads["publish"].astype(np.int64),
        heads["sequence"].astype(np.int64),
        records,
        start,
        end,
    )
