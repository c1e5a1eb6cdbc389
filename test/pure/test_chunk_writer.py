"""ChunkWriter writes the bytes the mcap library's Writer writes (its fast message path, its lists of
messages and its chunks compressed on a worker thread change how, not what)."""

import io

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

from muscle_ros.bag.chunk_writer import ChunkWriter

COMPRESSIONS = (CompressionType.NONE, CompressionType.ZSTD, CompressionType.LZ4)


def _messages():
    """600 messages on two channels with out-of-order log times: (channel index, log, data, publish, sequence)."""
    rng = np.random.default_rng(1)
    out = []
    for k in range(600):
        data = rng.bytes(int(rng.integers(0, 300)))
        log = 10_000_000 + 1_000_000 * k + int(rng.integers(-3_000_000, 3_000_000))
        out.append((k % 2, log, data, log + 17, k))
    return out


def _add_packed(writer, messages) -> None:
    """add_packed of (channel, log, data, publish, sequence) messages, their data split over two buffers."""
    sources = [bytearray(), bytearray()]
    source, start, end = [], [], []
    for i, (_, _, data, _, _) in enumerate(messages):
        buffer = sources[i % 3 == 0]
        buffer += b"x" * (i % 5)  # gaps between the slices
        source.append(int(i % 3 == 0))
        start.append(len(buffer))
        buffer += data
        end.append(len(buffer))
    channel, log, publish, sequence = (np.array([m[k] for m in messages], np.int64) for k in (0, 1, 3, 4))
    arrays = [np.frombuffer(bytes(b), np.uint8) for b in sources]
    writer.add_packed(channel, sequence, log, publish, arrays, np.array(source), np.array(start), np.array(end))


def _write(writer_class, compression, batch: int = 0, packed: bool = False, **kw) -> bytes:
    """Two channels, a metadata record between chunks, a flush, several chunks; messages one by one
    (batch 0) or in lists of `batch`, as lists or (packed) as arrays."""
    stream = io.BytesIO()
    w = writer_class(
        stream,
        chunk_size=4096,
        compression=compression,
        index_types=IndexType.CHUNK | IndexType.MESSAGE | IndexType.METADATA,
        **kw,
    )
    w.start(profile="ros2", library="test")
    schema = w.register_schema("sensor_msgs/msg/JointState", "ros2msg", b"float64[] position")
    channels = [w.register_channel(f"/t{i}", "cdr", schema, {"k": str(i)}) for i in range(2)]
    messages = [(channels[c], log, data, publish, seq) for c, log, data, publish, seq in _messages()]
    pieces = [messages[:251], messages[251:401], messages[401:]]  # metadata after 250, flush after 400
    for i, piece in enumerate(pieces):
        if batch:
            for start in range(0, len(piece), batch):
                (_add_packed if packed else ChunkWriter.add_messages)(w, piece[start : start + batch])
        else:
            for message in piece:
                w.add_message(*message)
        if i == 0:
            w.add_metadata("between", {"k": "250"})
        if i == 1:
            w.flush()
    w.add_metadata("end", {"a": "b"})
    w.finish()
    return stream.getvalue()


@pytest.mark.parametrize("compression", COMPRESSIONS, ids=lambda c: c.name)
def test_same_bytes_as_the_mcap_writer(compression):
    expected = _write(Writer, compression)
    written = _write(ChunkWriter, compression)
    assert ChunkWriter(io.BytesIO()).fast  # the installed mcap has the private state the fast path uses
    assert written == expected
    summary = make_reader(io.BytesIO(written)).get_summary()
    assert len(summary.chunk_indexes) > 10  # several chunks, each finalised from the fast path
    assert sum(1 for _ in make_reader(io.BytesIO(written)).iter_messages()) == 600


@pytest.mark.parametrize("batch", (1, 7, 64, 1000))
@pytest.mark.parametrize("compression", COMPRESSIONS, ids=lambda c: c.name)
def test_lists_of_messages_and_background_compression_write_the_same_bytes(compression, batch):
    """add_messages in lists of any length, with chunks compressed inline or on the worker thread."""
    expected = _write(Writer, compression)
    assert _write(ChunkWriter, compression, batch) == expected
    assert _write(ChunkWriter, compression, batch, background=True) == expected


@pytest.mark.parametrize("batch", (1, 7, 64, 1000))
@pytest.mark.parametrize("compression", COMPRESSIONS, ids=lambda c: c.name)
def test_messages_packed_from_arrays_write_the_same_bytes(compression, batch):
    """add_packed (heads as arrays, data as slices of two buffers) in groups of any length: the
    library's bytes, chunks split where its per-message path splits them (4 kB chunks of 0-300 byte
    messages: a group of 64 or 1000 spans several)."""
    expected = _write(Writer, compression)
    assert _write(ChunkWriter, compression, batch, packed=True) == expected
    assert _write(ChunkWriter, compression, batch, packed=True, background=True) == expected


def test_compression_level_is_zstds():
    """Level 3 is the library's (zstandard.compress); level 1 makes other, valid chunks of the same messages."""
    expected = _write(Writer, CompressionType.ZSTD)
    assert _write(ChunkWriter, CompressionType.ZSTD, 16, compression_level=3) == expected
    fast = _write(ChunkWriter, CompressionType.ZSTD, 16, compression_level=1, background=True)
    assert fast != expected
    read = [(m.channel_id, m.log_time, m.data) for _, _, m in make_reader(io.BytesIO(fast)).iter_messages()]
    assert read == [(m.channel_id, m.log_time, m.data) for _, _, m in make_reader(io.BytesIO(expected)).iter_messages()]
