"""A rosbag2-compatible MCAP bag writer.

What it writes matches rosbag2's MCAP storage plugin (Jazzy, bag metadata version 9):

- a bag directory ``<dir>/`` holding ``<dir-name>_0.mcap`` (then ``_1``, ... when split) and,
  written at :meth:`BagWriter.close`, ``metadata.yaml``; or, with ``bare=True``, one ``.mcap``
  file and no ``metadata.yaml``;
- MCAP profile ``ros2``; schemas with encoding ``ros2msg`` (the ``.msg`` text with its
  dependencies, see :mod:`muscle_ros.bag.schemas`); channels with message encoding ``cdr`` and
  the metadata ``offered_qos_profiles`` (a YAML list of QoS profiles, as text) and
  ``topic_type_hash``;
- in each file, before its summary, a Metadata record named ``rosbag2`` whose key
  ``serialized_metadata`` holds the bag metadata as YAML;
- chunks compressed with ``none``, ``zstd`` (level 1 by default, the mcap C++ library's default level
  that rosbag2's MCAP plugin uses) or ``lz4`` (rosbag2 leaves ``compression_format`` empty for this
  storage-level compression), with chunk CRCs.

The MCAP records themselves are written by the ``mcap`` library's ``Writer``, through
:class:`~muscle_ros.bag.chunk_writer.ChunkWriter` (the same bytes, a faster message path).
"""

from __future__ import annotations

import collections
import operator
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import yaml
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, IndexType, Writer

from .chunk_writer import ChunkWriter
from .schemas import message_definition, normalize_type, type_hash

METADATA_VERSION = 9
LIBRARY = f"muscle_ros bag writer; {LIBRARY_IDENTIFIER}"
COMPRESSIONS = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
_TOPIC, _SEQUENCE = operator.itemgetter(0), operator.itemgetter(4)  # of write_many's tuples
ZSTD_LEVEL = 1  # the mcap C++ library's CompressionLevel::Default for zstd (rosbag2's MCAP storage plugin)


@dataclass(frozen=True)
class Duration:
    """A QoS duration."""

    sec: int
    nsec: int


INFINITE = Duration(9223372036, 854775807)
"""``RMW_DURATION_INFINITE`` as rosbag2 records it."""


@dataclass(frozen=True)
class Qos:
    """One offered QoS profile, with rosbag2's version-9 field names and values."""

    history: str = "keep_last"
    depth: int = 10
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: Duration = INFINITE
    lifespan: Duration = INFINITE
    liveliness: str = "automatic"
    liveliness_lease_duration: Duration = INFINITE
    avoid_ros_namespace_conventions: bool = False


def qos_profiles_yaml(profiles: Sequence[Qos]) -> str:
    """Return the ``offered_qos_profiles`` channel metadata text for ``profiles``."""
    return yaml.safe_dump([asdict(p) for p in profiles], sort_keys=False).rstrip("\n")


@dataclass
class _Topic:
    name: str
    type: str
    qos: tuple[Qos, ...]
    count: int = 0


@dataclass
class FileInfo:
    """One file of a bag as ``metadata.yaml`` lists it: name, messages, first and last log time [ns]."""

    path: str
    count: int = 0
    start: int | None = None
    end: int = 0

    def as_dict(self) -> dict:
        return {
            "path": self.path,
            "starting_time": {"nanoseconds_since_epoch": self.start or 0},
            "duration": {"nanoseconds": self.end - (self.start or 0)},
            "message_count": self.count,
        }


def topic_metadata(name: str, type_name: str, qos: list[dict], type_description_hash: str) -> dict:
    """One ``topic_metadata`` entry of ``metadata.yaml``."""
    return {
        "name": name,
        "type": type_name,
        "serialization_format": "cdr",
        "offered_qos_profiles": qos,
        "type_description_hash": type_description_hash,
    }


def bag_information(topics: Sequence[tuple[dict, int]], files: Sequence[FileInfo], ros_distro: str) -> dict:
    """The ``rosbag2_bagfile_information`` of ``(topic_metadata, message count)`` and the files."""
    starts = [f.start for f in files if f.start is not None]
    start = min(starts) if starts else 0
    end = max((f.end for f in files if f.start is not None), default=0)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(count for _, count in topics),
        "topics_with_message_count": [{"topic_metadata": meta, "message_count": count} for meta, count in topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [f.as_dict() for f in files],
        "custom_data": None,
        "ros_distro": ros_distro,
    }


def write_metadata_yaml(directory: Path, info: dict) -> None:
    """Write ``directory/metadata.yaml`` atomically (a temporary file, fsync'ed, renamed)."""
    tmp = directory / "metadata.yaml.tmp"
    with open(tmp, "w", encoding="utf-8") as file:
        yaml.safe_dump({"rosbag2_bagfile_information": info}, file, sort_keys=False)
        file.flush()
        os.fsync(file.fileno())
    os.replace(tmp, directory / "metadata.yaml")


class BagWriter:
    """Write a rosbag2 bag directory (or, with ``bare=True``, a single ``.mcap`` file).

    ``path`` is the bag directory to create (it must not exist or be empty) or, if ``bare``,
    the file.  ``compression`` is ``"none"``, ``"zstd"`` or ``"lz4"``; ``chunk_size`` the
    uncompressed size at which a chunk is finalised.  Directory bags only, as rosbag2's
    ``--max-bag-size`` and ``--max-bag-duration`` (0 for no limit): ``max_file_size`` [bytes]
    starts a new ``_N.mcap`` file after the write that makes the file reach it (a file exceeds
    it by at most the chunk being written and the summary), ``max_duration`` [s] before the
    message that is that much later than the file's first.  Each split file is complete on its
    own: its schemas, channels, metadata records and summary.  ``background=True`` compresses
    each chunk on a worker thread while the next one fills (see
    :class:`~muscle_ros.bag.chunk_writer.ChunkWriter`; not with ``max_file_size``, whose split
    points need the file's size after each write).  ``compression_level`` is zstd's level.
    I/O errors (``OSError``) propagate.  Use as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        compression: str = "zstd",
        chunk_size: int = 1 << 20,
        bare: bool = False,
        max_file_size: int = 0,
        max_duration: float = 0.0,
        ros_distro: str | None = None,
        background: bool = False,
        compression_level: int = ZSTD_LEVEL,
    ):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSIONS)}, not {compression!r}")
        if bare and (max_file_size or max_duration):
            raise ValueError("a bare .mcap file cannot be split")
        if max_file_size < 0 or not 0 <= max_duration < float("inf"):
            raise ValueError(
                f"max_file_size = {max_file_size!r} and max_duration = {max_duration!r} must be >= 0 (0: no limit)"
            )
        self.path = Path(path)
        self.bare = bare
        self.compression = compression
        self.chunk_size = chunk_size
        self.max_file_size = max_file_size
        self._chunk_options = {"background": background and not max_file_size, "compression_level": compression_level}
        self._max_duration_ns = round(max_duration * 1e9)
        self.ros_distro = ros_distro or os.environ.get("ROS_DISTRO", "jazzy")
        self._topics: dict[str, _Topic] = {}
        self._files: list[FileInfo] = []
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._metadata: list[tuple[str, dict[str, str]]] = []
        self._stream = None
        self._mcap: Writer | None = None
        if not bare:
            self.path.mkdir(parents=True, exist_ok=True)
            if any(self.path.iterdir()):
                raise FileExistsError(f"bag directory {self.path} exists and is not empty")
        self._open_file()

    # -- public API -------------------------------------------------------------------------

    @property
    def files(self) -> list[Path]:
        """The MCAP files written so far (the last one is open)."""
        if self.bare:
            return [self.path]
        return [self.path / f.path for f in self._files]

    @property
    def message_count(self) -> int:
        """Messages written so far, over all topics and files."""
        return sum(t.count for t in self._topics.values())

    def add_topic(self, topic: str, type_name: str, qos: Qos | Sequence[Qos] = Qos()) -> None:
        """Declare ``topic`` of ``type_name`` (e.g. ``sensor_msgs/msg/JointState``)."""
        if topic in self._topics:
            raise ValueError(f"topic {topic!r} already added")
        profiles = (qos,) if isinstance(qos, Qos) else tuple(qos)
        self._topics[topic] = _Topic(topic, normalize_type(type_name), profiles)
        self._register(self._topics[topic])

    def write(
        self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None, sequence: int | None = None
    ) -> None:
        """Append one serialised CDR message to ``topic``; ``sequence`` defaults to the topic's count."""
        entry = self._topics.get(topic)
        if entry is None:
            raise KeyError(f"unknown topic {topic!r}: call add_topic first")
        start = self._files[-1].start
        if self._max_duration_ns and start is not None and log_time_ns - start >= self._max_duration_ns:
            self.split()
        self._mcap.add_message(
            self._channels[topic],
            log_time_ns,
            data,
            log_time_ns if publish_time_ns is None else publish_time_ns,
            entry.count if sequence is None else sequence,
        )
        entry.count += 1
        info = self._files[-1]
        info.count += 1
        info.start = log_time_ns if info.start is None else min(info.start, log_time_ns)
        info.end = max(info.end, log_time_ns)
        if self.max_file_size and self._stream.tell() >= self.max_file_size:
            self.split()

    def write_many(self, messages) -> None:
        """:meth:`write` for each ``(topic, data, log_time_ns, publish_time_ns or None, sequence or None)``,
        in order: the same file, byte for byte, in fewer steps.  An unknown topic raises ``KeyError``
        before any of them is written."""
        if self._max_duration_ns or self.max_file_size or not hasattr(self._mcap, "add_messages"):
            for message in messages:
                self.write(*message)
            return
        channels = self._channels
        try:
            rows = [(channels[t], log, data, log if pub is None else pub, seq) for t, data, log, pub, seq in messages]
        except KeyError as exc:
            raise KeyError(f"unknown topic {exc.args[0]!r}: call add_topic first") from None
        if not rows:
            return
        counts = collections.Counter(map(_TOPIC, messages))
        if None in map(_SEQUENCE, messages):  # default sequence numbers: each topic's count so far
            next_sequence = {topic: self._topics[topic].count for topic in counts}
            for i, (topic, *_, sequence) in enumerate(messages):
                if sequence is None:
                    rows[i] = (*rows[i][:4], next_sequence[topic])
                next_sequence[topic] += 1
        for topic, count in counts.items():
            self._topics[topic].count += count
        self._mcap.add_messages(rows)
        info = self._files[-1]
        info.count += len(rows)
        info.start, info.end = self._mcap.message_span  # the file's (first, last) log time

    def write_packed(self, topics, topic, log_time_ns, publish_time_ns, sequence, sources, source, start, end) -> None:
        """:meth:`write` of each message i, given as arrays: topic topics[topic[i]], log and publish
        time, sequence, and CDR bytes sources[source[i]][start[i]:end[i]] (sources: uint8 arrays).
        The same file, byte for byte, with no Python step per message (ChunkWriter.add_packed). An
        unknown topic raises ``KeyError`` before any of them is written."""
        unknown = [t for t in topics if t not in self._topics]
        if unknown:
            raise KeyError(f"unknown topic {unknown[0]!r}: call add_topic first")
        topic = np.asarray(topic, np.int64)
        if not len(topic):
            return
        if self._max_duration_ns or self.max_file_size or not hasattr(self._mcap, "add_packed"):
            for i in range(len(topic)):
                data = bytes(sources[source[i]][start[i] : end[i]])
                self.write(topics[topic[i]], data, int(log_time_ns[i]), int(publish_time_ns[i]), int(sequence[i]))
            return
        channels = np.array([self._channels[t] for t in topics], np.int64)
        self._mcap.add_packed(channels[topic], sequence, log_time_ns, publish_time_ns, sources, source, start, end)
        for name, count in zip(topics, np.bincount(topic, minlength=len(topics)).tolist()):
            self._topics[name].count += count
        info = self._files[-1]
        info.count += len(topic)
        info.start, info.end = self._mcap.message_span

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Write an MCAP Metadata record (e.g. the node's parameter set) to the current file and
        to every split file after it."""
        if name == "rosbag2":
            raise ValueError("the 'rosbag2' metadata record is written by the writer itself")
        record = (name, {str(k): str(v) for k, v in data.items()})
        self._metadata.append(record)
        self._mcap.add_metadata(*record)

    def flush(self) -> None:
        """Finalise the open chunk and hand everything written so far to the OS."""
        self._mcap.flush()

    def split(self) -> None:
        """Close the current file and continue in the next ``_N.mcap`` file."""
        if self.bare:
            raise ValueError("a bare .mcap file cannot be split")
        self._close_file()
        self._open_file()
        for entry in self._topics.values():
            self._register(entry)
        for record in self._metadata:
            self._mcap.add_metadata(*record)

    def close(self) -> None:
        """Finish the open file and write ``metadata.yaml`` (directory bags)."""
        if self._mcap is None:
            return
        try:
            self._close_file()
        finally:
            self._mcap = None
        if not self.bare:
            write_metadata_yaml(self.path, self.bag_info())

    def bag_info(self) -> dict:
        """Return the rosbag2 bag metadata (the content of ``metadata.yaml``) so far."""
        topics = [
            (topic_metadata(t.name, t.type, [asdict(q) for q in t.qos], type_hash(t.type)), t.count)
            for t in self._topics.values()
        ]
        return bag_information(topics, self._files, self.ros_distro)

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals --------------------------------------------------------------------------

    def _open_file(self) -> None:
        if self.bare:
            path = self.path
        else:
            path = self.path / f"{self.path.name}_{len(self._files)}.mcap"
        self._stream = open(path, "wb")
        self._files.append(FileInfo(path.name))
        self._mcap = ChunkWriter(
            self._stream,
            chunk_size=self.chunk_size,
            compression=COMPRESSIONS[self.compression],
            # No attachments are written: an empty attachment index group is flagged invalid.
            index_types=IndexType.CHUNK | IndexType.MESSAGE | IndexType.METADATA,
            **self._chunk_options,
        )
        self._mcap.start(profile="ros2", library=LIBRARY)
        self._schemas = {}
        self._channels = {}

    def _register(self, entry: _Topic) -> None:
        schema_id = self._schemas.get(entry.type)
        if schema_id is None:
            definition = message_definition(entry.type).encode("utf-8")
            schema_id = self._mcap.register_schema(entry.type, "ros2msg", definition)
            self._schemas[entry.type] = schema_id
        self._channels[entry.name] = self._mcap.register_channel(
            entry.name,
            "cdr",
            schema_id,
            {"offered_qos_profiles": qos_profiles_yaml(entry.qos), "topic_type_hash": type_hash(entry.type)},
        )

    def _close_file(self) -> None:
        try:
            serialized = yaml.safe_dump(self.bag_info(), sort_keys=False)
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": serialized})
            self._mcap.finish()
            self._stream.flush()
        finally:
            getattr(self._mcap, "shutdown", lambda: None)()
            self._stream.close()


class BufferedWriter:
    """A :class:`BagWriter` whose :meth:`write` calls are collected and written ``size`` at a time with
    :meth:`BagWriter.write_many` (the same file, byte for byte, as writing each at once).

    Everything else (topics, metadata, :meth:`close`) writes what was collected first.  An unknown
    topic raises ``KeyError`` at :meth:`write`.
    """

    def __init__(self, writer: BagWriter, size: int = 512):
        self.writer = writer
        self.size = size
        self._rows: list = []
        self._topics = writer._topics

    def write(
        self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None, sequence: int | None = None
    ) -> None:
        if topic not in self._topics:
            raise KeyError(f"unknown topic {topic!r}: call add_topic first")
        rows = self._rows
        rows.append((topic, data, log_time_ns, publish_time_ns, sequence))
        if len(rows) >= self.size:
            self.flush_rows()

    def write_many(self, messages) -> None:
        """:meth:`write` of each ``(topic, data, log_time_ns, publish_time_ns or None, sequence or None)``."""
        topics = self._topics
        for message in messages:
            if message[0] not in topics:
                raise KeyError(f"unknown topic {message[0]!r}: call add_topic first")
        rows = self._rows
        rows += messages
        if len(rows) >= self.size:
            self.flush_rows()

    def write_packed(self, *args) -> None:
        """:meth:`BagWriter.write_packed`, after what was collected."""
        self.flush_rows()
        self.writer.write_packed(*args)

    def flush_rows(self) -> None:
        """Write what was collected."""
        rows, self._rows = self._rows, []
        if rows:
            self.writer.write_many(rows)

    def add_topic(self, *args, **kwargs) -> None:
        self.flush_rows()
        self.writer.add_topic(*args, **kwargs)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        self.flush_rows()
        self.writer.add_metadata(name, data)

    def flush(self) -> None:
        self.flush_rows()
        self.writer.flush()

    @property
    def files(self) -> list[Path]:
        return self.writer.files

    def close(self) -> None:
        try:
            self.flush_rows()
        finally:
            self.writer.close()

    def __enter__(self) -> "BufferedWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
