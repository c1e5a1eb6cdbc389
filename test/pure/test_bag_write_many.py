"""BagWriter.write_many and write_packed write the files write per message does, byte for byte (with and without
splitting, with chunks compressed inline or on a worker thread)."""

from pathlib import Path

import numpy as np
import pytest

from muscle_ros.bag.reader import BagReader
from muscle_ros.bag.writer import BagWriter, BufferedWriter

JOINT_STATE = "sensor_msgs/msg/JointState"


def _messages():
    """(topic, data, log time, publish time or None, sequence or None) on three topics."""
    rng = np.random.default_rng(3)
    out = []
    for k in range(3000):
        topic = ("/a", "/b", "/c")[k % 3]
        log = 5_000_000_000 + 1_000_000 * k + int(rng.integers(-2_000_000, 2_000_000))
        out.append((topic, rng.bytes(int(rng.integers(1, 400))), log, log - 7 if k % 4 else None, k if k % 5 else None))
    return out


def _write_packed(writer, messages) -> None:
    """write_packed of write()'s messages: their bytes in one buffer, their defaults filled in."""
    topics = ["/c", "/a", "/b"]
    counts = {t: writer._topics[t].count for t in topics}
    topic, log, publish, sequence, start, end = [], [], [], [], [], []
    buffer = bytearray()
    for name, data, log_time, publish_time, seq in messages:
        topic.append(topics.index(name))
        log.append(log_time)
        publish.append(log_time if publish_time is None else publish_time)
        sequence.append(counts[name] if seq is None else seq)
        counts[name] += 1
        start.append(len(buffer))
        buffer += data
        end.append(len(buffer))
    arrays = (np.array(a, np.int64) for a in (topic, log, publish, sequence))
    source = np.zeros(len(messages), np.int64)
    writer.write_packed(topics, *arrays, [np.frombuffer(bytes(buffer), np.uint8)], source, start, end)


def _bag(path: Path, batch: int, packed: bool = False, **options) -> dict:
    messages = _messages()
    with BagWriter(path, chunk_size=1 << 14, **options) as writer:
        for topic in ("/a", "/b", "/c"):
            writer.add_topic(topic, JOINT_STATE)
        writer.add_metadata("params", {"n": "3"})
        for start in range(0, len(messages), batch or 1):
            if batch and packed:
                _write_packed(writer, messages[start : start + batch])
            elif batch:
                writer.write_many(messages[start : start + batch])
            else:
                writer.write(*messages[start])
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


OPTIONS = (
    {},
    {"compression": "lz4"},
    {"compression": "none"},
    {"background": True},
    {"max_duration": 0.7},
    {"max_file_size": 50_000},
    {"max_duration": 0.5, "background": True},
    {"compression_level": 3, "background": True},
)


@pytest.mark.parametrize("options", OPTIONS, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "default")
def test_write_many_writes_the_bytes_of_write(tmp_path, options):
    expected = _bag(tmp_path / "one" / "bag", 0, **{k: v for k, v in options.items() if k != "background"})
    for batch in (1, 8, 500):
        assert _bag(tmp_path / f"many{batch}" / "bag", batch, **options) == expected
    with BagReader(tmp_path / "many8" / "bag") as reader:
        read = [(m.topic, m.data, m.log_time_ns) for m in reader.messages()]
        assert sorted(read, key=lambda m: m[2]) == sorted(
            ((t, d, log) for t, d, log, _, _ in _messages()), key=lambda m: m[2]
        )
    if "max_duration" in options or "max_file_size" in options:
        assert len([name for name in expected if name.endswith(".mcap")]) >= 3


@pytest.mark.parametrize("options", OPTIONS, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "default")
def test_write_packed_writes_the_bytes_of_write(tmp_path, options):
    """Messages given as arrays (write_packed): the same files, split or not, the counts in metadata.yaml too."""
    expected = _bag(tmp_path / "one" / "bag", 0, **{k: v for k, v in options.items() if k != "background"})
    for batch in (1, 8, 500):
        assert _bag(tmp_path / f"packed{batch}" / "bag", batch, packed=True, **options) == expected


def test_write_many_refuses_an_unknown_topic_before_writing(tmp_path):
    writer = BagWriter(tmp_path / "bag")
    writer.add_topic("/a", JOINT_STATE)
    with pytest.raises(KeyError, match="/b"):
        writer.write_many([("/a", b"x", 1, None, None), ("/b", b"y", 2, None, None)])
    with pytest.raises(KeyError, match="/b"):
        writer.write_packed(
            ["/a", "/b"], [0, 1], [1, 2], [1, 2], [0, 0], [np.zeros(2, np.uint8)], [0, 0], [0, 1], [1, 2]
        )
    writer.write_many([("/a", b"x", 3, None, None)])
    writer.close()
    with BagReader(tmp_path / "bag") as reader:
        assert [(m.log_time_ns, m.sequence) for m in reader.messages()] == [(3, 0)]


def test_buffered_writer_writes_the_bytes_of_write(tmp_path):
    """BufferedWriter: writes collected and written in lists, a topic and metadata added midway, the same files."""

    def bag(path, buffered: bool):
        writer = BagWriter(path, chunk_size=1 << 14, background=buffered)
        out = BufferedWriter(writer, 100) if buffered else writer
        out.add_topic("/a", JOINT_STATE)
        out.add_topic("/b", JOINT_STATE)
        for i, message in enumerate(_messages()):
            if i == 1500:
                out.add_metadata("midway", {"i": str(i)})
                out.add_topic("/c", JOINT_STATE)
            if message[0] != "/c" or i > 1500:
                out.write(*message)
        out.close()
        return {p.name: p.read_bytes() for p in sorted(path.iterdir())}

    assert bag(tmp_path / "buffered" / "bag", True) == bag(tmp_path / "plain" / "bag", False)
    writer = BufferedWriter(BagWriter(tmp_path / "other"))
    with pytest.raises(KeyError, match="/x"):
        writer.write("/x", b"", 0)
    writer.close()
