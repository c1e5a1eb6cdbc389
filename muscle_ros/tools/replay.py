"""muscle_replay: run a bag's recorded inputs through the muscle models again, offline or into ROS.

    muscle_replay INPUT [--params-file PARAMS] [--output OUT] [--topic ROLE=/name ...] [--rate HZ]
                  [--verify [--tolerance 1e-9]] [--live [--speed 1.0]]

INPUT is a rosbag2 MCAP bag directory (split or not) or a bare .mcap file. Offline, the replay
drives the same Engine as muscle_node (engine.py) in one of two ways:

- recorded ticks: a recording made by muscle_node (it has the `muscle_ros` metadata record) replayed
  without --params-file or --rate: messages in their global sequence order (recording.py); each
  input goes to the engine with its recorded receive time, each recorded parameter change,
  reset and activation (managed node) is applied, and each recorded tendon_force message is a tick
  at its time. This reproduces the node's outputs exactly; --verify compares them with the
  recorded ones.
- fixed rate: any other bag, or --params-file / --rate given: ticks every 1/rate_hz (--rate, else
  the parameters' rate_hz) from the first input's log time to the last, each input applied at the
  first tick at or after its log time. Recorded parameter changes and resets are not applied.

The output (--output, default `<INPUT without .mcap>_replay` beside INPUT, but none with --verify
unless --output is given; an existing non-empty output is refused) is itself a muscle_node
recording: the inputs used, the control events applied, the six output topics at every tick, and
the `muscle_ros` metadata record with the parameters, so it can be replayed and verified in turn.
With --live nothing is written: the inputs are published into ROS with /clock, paced at --speed
times real time, for a node running with use_sim_time.

Exit status: 0 done (or verified), 1 --verify found a difference, 2 an error (unreadable bag,
parameters, topics or output), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from muscle_ros.bag import cdr
from muscle_ros.bag.chunks import MessageBatch
from muscle_ros.bag.reader import BagError, BagMessage, BagReader, BagWarning
from muscle_ros.bag.recording import (
    CONTROL_ROLE,
    JOINT_STATE,
    METADATA_NAME,
    decode_control,
    recording_metadata,
    topic_types,
)
from muscle_ros.bag.records import equal_slices
from muscle_ros.bag.writer import BagWriter, BufferedWriter
from muscle_ros.core import ParameterError
from muscle_ros.core.bank import BankOutputs
from muscle_ros.runtime.engine import Engine
from muscle_ros.runtime.node_parameters import apply_changes
from muscle_ros.runtime.node_tick import COORDINATE_ROLES, NodeTick
from muscle_ros.runtime.output_messages import EncodedRun
from muscle_ros.runtime.outputs import output_arrays, parameter_snapshot
from muscle_ros.runtime.params_file import (  # noqa: F401 (read_parameters: also the replay's API)
    NodeParameters,
    ParamsFileError,
    load_parameters,
    read_parameters,
)
from muscle_ros.runtime.roles import GEOMETRY_ROLES, INPUT_ROLES, OUTPUT_ROLES, REFERENCE_ROLE, TRACKING_ROLES

PROG = "muscle_replay"
ABS_FLOOR = 1e-6  # --verify: relative error = |replayed - recorded| / max(|recorded|, ABS_FLOOR) (SI units)
FIELDS = ("position", "velocity", "effort")
PROGRESS_PERIOD = 0.5  # [s] of wall time between progress lines
LIVE_WAIT = 10.0  # [s] --live waits at most this long for a subscriber on every topic it publishes
OUTPUT_BATCH = 512  # messages handed to the output bag's writer at a time


class ReplayError(Exception):
    """A problem with the bag, the parameters, the topics or the output: printed, exit status 2."""


def open_bag(path) -> BagReader:
    """Open INPUT; its warnings (truncated file, no metadata.yaml) are printed, its errors raised."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", BagWarning)
        try:
            reader = BagReader(path)
        except BagError as e:
            raise ReplayError(str(e)) from e
    for w in caught:
        print(f"{PROG}: warning: {w.message}", file=sys.stderr)
    if caught:
        print(
            f"{PROG}: the bag was not closed (its recorder killed?): `muscle_bag recover {path}` makes it a complete "
            "rosbag2 bag that every reader opens",
            file=sys.stderr,
        )
    return reader


def recording_info(reader: BagReader):
    """The muscle_ros metadata record of a muscle_node recording, or None."""
    return next((r.data for r in reader.metadata_records() if r.name == METADATA_NAME), None)


def _topic_name(name: str) -> str:
    return name if name.startswith("/") else f"/{name}"


def parse_mapping(items) -> dict:
    """--topic ROLE=NAME options as {role: /name}."""
    roles = (*INPUT_ROLES, *OUTPUT_ROLES, *GEOMETRY_ROLES, *TRACKING_ROLES)
    mapping = {}
    for item in items or ():
        role, sep, name = item.partition("=")
        if not sep or not name or role not in roles:
            raise ReplayError(f"--topic {item!r}: expected ROLE=/topic with ROLE one of {', '.join(roles)}")
        mapping[role] = _topic_name(name)
    return mapping


def bag_topics_text(reader: BagReader) -> str:
    return "; ".join(f"{t.name} ({t.type}, {t.message_count} messages)" for t in reader.topics.values()) or "none"


def input_topics(reader: BagReader, roles, recorded: dict, mapping: dict, warn_missing: bool = True) -> dict:
    """{role: topic in the bag} for the input roles the bag has; ReplayError when it has none of them,
    a role's topic is not a JointState, or a mapped topic is missing."""
    topics, bag = {}, reader.topics
    for role in roles:
        name = mapping.get(role) or recorded.get(role) or f"/{role}"
        info = bag.get(name)
        if info is None:
            if role in mapping:
                raise ReplayError(
                    f"--topic {role}={name}: the bag has no topic {name}; it holds: {bag_topics_text(reader)}"
                )
            continue
        if info.type != JOINT_STATE:
            raise ReplayError(f"topic {name} ({role}) is {info.type} in the bag, but {role} must be {JOINT_STATE}")
        topics[role] = name
    if not topics:
        wanted = ", ".join(mapping.get(r) or recorded.get(r) or f"/{r}" for r in roles)
        raise ReplayError(
            f"{reader.path}: no muscle input topics ({wanted}, {JOINT_STATE}); "
            f"the bag holds: {bag_topics_text(reader)}. Map a topic with --topic ROLE=/name."
        )
    for role in sorted(set(roles) - set(topics)) if warn_missing else ():
        print(f"{PROG}: warning: the bag has no {role} topic; replaying without it", file=sys.stderr)
    return topics


class Progress:
    """A progress line on stderr (percentage of the bag's time span) every PROGRESS_PERIOD of wall time."""

    def __init__(self, span, stream=sys.stderr):
        self.start, self.end = span or (0, 0)
        self.stream = stream
        self._next = time.monotonic() + PROGRESS_PERIOD
        self._shown = False

    def update(self, t_ns: int) -> None:
        now = time.monotonic()
        if now >= self._next:
            self._next = now + PROGRESS_PERIOD
            pct = 100.0 * (t_ns - self.start) / max(self.end - self.start, 1)
            tty = self.stream.isatty()
            line = f"{PROG}: {pct:5.1f} % of {(self.end - self.start) * 1e-9:.1f} s"
            self.stream.write("\r" + line if tty else line + "\n")
            self.stream.flush()
            self._shown = tty

    def close(self) -> None:
        if self._shown:
            self.stream.write("\n")


class Verifier:
    """Compares recorded output messages with the replayed arrays; keeps the worst relative error."""

    def __init__(self, tolerance: float, names, start_ns: int):
        self.tolerance = tolerance
        self.start_ns = start_ns
        self.names = list(names)
        self.names_by_topic: dict = {}  # topics whose messages name other things (joint_torque: coordinates)
        self.ticks = self.values = self.failures = 0
        self.max_error = 0.0
        self.worst = self.first_failure = None  # descriptions
        self._counts: dict = {}  # (topic, message size) -> values in it

    def _fail(self, err: float, what: str) -> None:
        self.failures += 1
        if self.first_failure is None:
            self.first_failure = what
        if self.worst is None or err > self.max_error:
            self.worst = what
        self.max_error = max(self.max_error, err)

    def compare(self, topic: str, t: int, recorded: bytes, replayed) -> None:
        """One recorded output message (its topic, log time [ns] and CDR bytes) against the replayed
        one of its tick: its CDR bytes, or None when the replay published nothing there."""
        if replayed is not None and replayed == recorded:
            # the replayed message, encoded as the node encodes it, is the recorded one byte for byte:
            # every value equal (decoding and comparing each field costs several times more)
            self.values += self.value_count(topic, replayed)
            return None
        where = f"topic {topic} at t = {t * 1e-9:.6f} s ({(t - self.start_ns) * 1e-9:.6f} s into the bag)"
        if replayed is None:
            return self._fail(np.inf, f"{where}: recorded, but the replay published nothing there")
        names = self.names_by_topic.get(topic, self.names)
        msg, ours = cdr.decode_joint_state(recorded), cdr.decode_joint_state(replayed)
        if msg.names != names:
            return self._fail(np.inf, f"{where}: names {msg.names} != replayed {names}")
        fields = zip(FIELDS, (msg.position, msg.velocity, msg.effort), (ours.position, ours.velocity, ours.effort))
        for field, recorded, replayed in fields:
            if recorded.shape != replayed.shape:
                self._fail(np.inf, f"{where}: {field} has {recorded.size} values, replayed {replayed.size}")
                continue
            self.values += recorded.size
            if not recorded.size:
                continue
            err = np.abs(replayed - recorded) / np.maximum(np.abs(recorded), ABS_FLOOR)
            err = np.where(np.isnan(err), np.where(np.isnan(recorded) & np.isnan(replayed), 0.0, np.inf), err)
            i = int(np.argmax(err))
            if err[i] > self.tolerance:
                self._fail(
                    float(err[i]),
                    f"{'muscle ' if names is self.names else 'coordinate '}{names[i]}, {where}, field {field}: "
                    f"recorded {recorded[i]:.17g}, replayed {replayed[i]:.17g}, relative error {err[i]:.3g}",
                )
            self.max_error = max(self.max_error, float(err[i]))

    def value_count(self, topic: str, data: bytes) -> int:
        """Values in a JointState message of `topic` (its names are fixed, so its size sets them)."""
        key = (topic, len(data))
        count = self._counts.get(key)
        if count is None:
            msg = cdr.decode_joint_state(data)
            count = self._counts[key] = msg.position.size + msg.velocity.size + msg.effort.size
        return count

    def report(self) -> tuple[int, str]:
        if self.ticks == 0:
            return 1, "verify: FAILED: the recording has no ticks (no tendon_force messages) to compare"
        if self.failures:
            return 1, (
                f"verify: FAILED: {self.failures} messages differ beyond the relative tolerance {self.tolerance:g} "
                f"(absolute floor {ABS_FLOOR:g}) over {self.ticks} ticks\n"
                f"  worst: {self.worst}\n  first: {self.first_failure}"
            )
        return 0, (
            f"verify: OK: {self.ticks} ticks, {self.values} values compared, max relative error {self.max_error:.3g} "
            f"(tolerance {self.tolerance:g}, absolute floor {ABS_FLOOR:g})"
        )


class Replayer:
    """One engine fed from bag messages through the node's own per-message path and tick
    (runtime/node_tick.py), optionally writing a muscle_node recording of what it did.

    topics: {role: topic} of the output recording (inputs, control, outputs)."""

    def __init__(self, params: NodeParameters, topics: dict, writer: BagWriter | None):
        try:
            self.engine = Engine.from_settings(params.muscles, params.settings, params.joint_map)
        except ParameterError as e:
            raise ReplayError(f"invalid parameters: {e}") from e
        self.settings = dict(params.settings)
        self.node_tick = NodeTick(self.engine, self.settings)
        if self.node_tick.runs:
            self.node_tick.warm_up_run()
        self.topics = topics
        self.writer = writer
        self.ticks = 0
        self._sequence = 0  # of the next message written
        self._inputs = []  # (role, data, receive time [ns]) received since the last tick or control event
        self.on_tick = None  # callable(now_ns, {role: arrays}) called after every tick, or None
        self.on_run = None  # callable(tick times [ns], tendon forces [N], ticks x muscles) after a compiled
        # run of ticks (replay()), in place of on_tick for them; or None

    def _write(self, role, data, log_time_ns, publish_time_ns=None):
        if self.writer is not None:
            self.writer.write(self.topics[role], data, log_time_ns, publish_time_ns, self._sequence)
            self._sequence += 1

    def on_input(self, role: str, message) -> None:
        """An input message, received at its log time (written with its recorded publish time);
        applied, with the others since the last tick or control event, before the next of them,
        as the node applies the messages held since its last tick."""
        self._write(role, message.data, message.log_time_ns, message.publish_time_ns)
        self._inputs.append((role, message.data, message.log_time_ns))

    def apply_inputs(self) -> None:
        """Apply the inputs received so far (NodeTick.on_inputs: one compiled call for most)."""
        if self._inputs:
            self.node_tick.on_inputs(self._inputs)
            self._inputs = []

    def on_control(self, message) -> None:
        """A recorded set_parameters, reset or activate event."""
        self.apply_inputs()
        event = decode_control(message.data)
        if event.get("event") == "set_parameters":
            try:
                apply_changes(self.engine, self.settings, event["parameters"])
            except ParameterError as e:
                print(
                    f"{PROG}: warning: recorded parameter change at t = {message.log_time_ns * 1e-9:.6f} s "
                    f"rejected: {e}",
                    file=sys.stderr,
                )
                return
        elif event.get("event") == "reset":
            self.engine.reset()
        elif event.get("event") == "activate":  # a managed node's activation (deactivate: no ticks follow)
            self.engine.restart()
        self._write(CONTROL_ROLE, message.data, message.log_time_ns, message.publish_time_ns)

    def tick(self, now_ns: int) -> list:
        """One tick at now_ns: [(output role, CDR bytes)], written when recording (one call a tick);
        their arrays are :meth:`arrays`."""
        self.apply_inputs()
        messages = self.node_tick.tick(now_ns)
        self.ticks += 1
        if self.writer is not None:
            topics, sequence = self.topics, self._sequence
            self.writer.write_many(
                [(topics[role], data, now_ns, None, sequence + i) for i, (role, data) in enumerate(messages)]
            )
            self._sequence += len(messages)
        if self.on_tick is not None:
            self.on_tick(now_ns, self.node_tick.arrays())
        return messages

    def replay(self, batch, topic_roles: list, events, tick_times) -> EncodedRun | None:
        """Input messages of a bag batch and ticks, in order: events[e] >= 0 is the batch's message
        k = events[e] (an input of role topic_roles[batch.topic[k]]), events[e] < 0 the tick
        ~events[e] at tick_times[~events[e]] [ns]. What on_input() and tick() do for each, in one
        compiled run when the engine allows it (NodeTick.run): then returns the ticks' messages
        (else None, the messages replayed one at a time)."""
        if not self.node_tick.runs:
            return self._replay_each(batch, topic_roles, events, tick_times)
        self.apply_inputs()
        buffer = np.frombuffer(batch.buffer, np.uint8)
        outputs, flags = self.node_tick.run(
            buffer,
            batch.start,
            batch.end,
            batch.topic,
            topic_roles,
            batch.log_time_ns,
            events,
            tick_times,
        )
        tick_times = np.asarray(tick_times, np.int64)
        encoded = self.node_tick.encode_run(tick_times, outputs)
        self.ticks += len(tick_times)
        if self.writer is not None:
            self._write_run(batch, buffer, topic_roles, np.asarray(events, np.int64), tick_times, encoded)
        if self.on_run is not None:
            self.on_run(tick_times, outputs[:, _FORCE_ROW])
        elif self.on_tick is not None:
            details = self.settings["publish_details"]
            for now, out, flag in zip(tick_times.tolist(), outputs, flags):
                self.on_tick(now, dict(output_arrays(BankOutputs(out, flag), details)))
        return encoded

    def _write_run(self, batch, buffer, topic_roles, events, tick_times, encoded: EncodedRun) -> None:
        """Write replay()'s input messages and ticks' messages, in order, with one write_packed."""
        inputs = events >= 0
        per_event = np.where(inputs, 1, len(encoded.roles))  # messages written for each event
        event = np.repeat(np.arange(len(events)), per_event)
        within = np.arange(len(event)) - (np.cumsum(per_event) - per_event)[event]  # role of a tick's message
        topic, log, publish, source, start, end = np.empty((6, len(event)), np.int64)
        taken = np.flatnonzero(inputs[event])
        k = events[event[taken]]  # the batch's messages
        codes = np.unique(batch.topic[k])
        topic[taken], source[taken] = np.searchsorted(codes, batch.topic[k]), 0
        log[taken], publish[taken] = batch.log_time_ns[k], batch.publish_time_ns[k]
        start[taken], end[taken] = batch.start[k], batch.end[k]
        ticked = np.flatnonzero(~inputs[event])
        tick, role = ~events[event[ticked]], within[ticked]
        topic[ticked], source[ticked] = len(codes) + role, 1
        log[ticked] = publish[ticked] = tick_times[tick]
        start[ticked], end[ticked] = encoded.slices(tick, role)
        topics = [self.topics[topic_roles[c]] for c in codes.tolist()] + [self.topics[r] for r in encoded.roles]
        sequence = self._sequence + np.arange(len(event))
        self._sequence += len(event)
        sources = [buffer, encoded.buffer.reshape(-1)]
        self.writer.write_packed(topics, topic, log, publish, sequence, sources, source, start, end)

    def _replay_each(self, batch, topic_roles, events, tick_times) -> None:
        """replay() a message and a tick at a time."""
        for k in np.asarray(events).tolist():
            if k >= 0:
                self.on_input(topic_roles[batch.topic[k]], _message(batch, k))
            else:
                self.tick(int(tick_times[~k]))


def run_recorded(
    reader, replayer: Replayer, inputs: dict, control: str | None, outputs: dict, verifier, progress
) -> None:
    """Replay a muscle_node recording in sequence order: its inputs, control events and ticks.

    The bag is read a chunk at a time (BagReader.batches); without a verifier, the recorded outputs
    other than tendon_force (whose log times are the ticks) are skipped without being looked at.
    Between control events, a batch's inputs and ticks are replayed in one Replayer.replay call,
    then its recorded outputs compared."""
    roles = {topic: role for role, topic in {**inputs, **outputs}.items()}
    force_topic = outputs["tendon_force"]
    wanted = [*roles, *([control] if control else [])]
    current = {}  # the last tick's messages {role: CDR bytes}
    for batch in reader.batches(topics=wanted, order="sequence"):
        names = batch.topics
        kinds = np.array([_kind(name, roles.get(name), control, force_topic) for name in names], np.int64)
        if verifier is None:
            batch = batch.take((kinds != _OUTPUT)[batch.topic])
        role_of = [roles.get(name) for name in names]
        kind = kinds[batch.topic] if len(batch) else np.zeros(0, np.int64)
        controls = np.flatnonzero(kind == _CONTROL).tolist()
        begin = 0
        for end in [*controls, len(batch)]:
            if end > begin:
                current = _replay_segment(batch, begin, end, kind, role_of, replayer, verifier, current)
                progress.update(int(batch.log_time_ns[end - 1]))
            if end < len(batch):
                replayer.on_control(_message(batch, end))
            begin = end + 1


def _replay_segment(batch, begin, end, kind, role_of, replayer, verifier, current) -> dict:
    """Messages begin..end of a batch (no control event among them): their inputs and ticks replayed,
    then each recorded output compared with the replayed message of the tick before it (`current`:
    the messages of the tick before the segment). Returns the last tick's messages."""
    if not replayer.node_tick.runs:
        return _replay_messages(batch, begin, end, kind, role_of, replayer, verifier, current)
    part = kind[begin:end]
    positions = np.arange(begin, end)
    replayed = (part == _INPUT) | (part == _FORCE)
    ticks = np.cumsum(part == _FORCE) - 1  # per message, the tick it follows (-1: one before the segment)
    events = np.where(part == _FORCE, ~ticks, positions)[replayed]
    encoded = replayer.replay(batch, role_of, events, batch.log_time_ns[begin:end][part == _FORCE])
    last = dict(encoded.messages(len(encoded) - 1)) if len(encoded) else current
    if verifier is None:
        return last
    compared = (part == _OUTPUT) | (part == _FORCE)
    verifier.ticks += int(np.count_nonzero(part == _FORCE))
    p, tick = positions[compared], ticks[compared]
    role_index = {role: r for r, role in enumerate(encoded.roles)}
    role = np.array([role_index.get(r, -1) for r in role_of], np.int64)[batch.topic[p]]
    ours = (tick >= 0) & (role >= 0)  # a message of this segment's ticks, of a role they published
    same = np.zeros(len(p), bool)
    starts, ends = encoded.slices(tick[ours], role[ours])
    recorded = np.frombuffer(batch.buffer, np.uint8)
    equal = np.empty(len(starts), bool)
    equal_slices(recorded, batch.start[p[ours]], batch.end[p[ours]], encoded.buffer.reshape(-1), starts, ends, equal)
    same[ours] = equal
    names, codes = batch.topics, batch.topic
    equal_codes, first, count = np.unique(codes[p[same]], return_index=True, return_counts=True)
    for code, k, n in zip(equal_codes.tolist(), p[same][first].tolist(), count.tolist()):  # byte for byte equal:
        verifier.values += n * verifier.value_count(names[code], batch.data(k))  # every value equal
    for i in np.flatnonzero(~same).tolist():
        k, j = int(p[i]), int(tick[i])
        code = int(codes[k])
        replayed = dict(encoded.messages(j)) if j >= 0 else current
        verifier.compare(names[code], int(batch.log_time_ns[k]), batch.data(k), replayed.get(role_of[code]))
    return last


def _replay_messages(batch, begin, end, kind, role_of, replayer, verifier, current) -> dict:
    """_replay_segment a message at a time (an engine NodeTick.run does not take)."""
    names = batch.topics
    for p in range(begin, end):
        code, log, data = int(batch.topic[p]), int(batch.log_time_ns[p]), batch.data(p)
        role = role_of[code]
        if kind[p] == _INPUT:
            replayer.on_input(role, _message(batch, p))
            continue
        if kind[p] == _FORCE:
            current = dict(replayer.tick(log))
            if verifier is None:
                continue
            verifier.ticks += 1
        verifier.compare(names[code], log, data, current.get(role))
    return current


def _message(batch, i: int) -> BagMessage:
    """Message i of a bag batch."""
    code = int(batch.topic[i])
    return BagMessage(
        batch.topics[code],
        batch.types[code],
        int(batch.log_time_ns[i]),
        int(batch.publish_time_ns[i]),
        batch.data(i),
        int(batch.sequence[i]),
    )


_CONTROL, _INPUT, _FORCE, _OUTPUT = range(4)
_FORCE_ROW = BankOutputs.FIELDS.index("tendon_force")  # of a run's outputs, ticks x FIELDS x muscles


def _kind(topic: str, role: str | None, control: str | None, force_topic: str) -> int:
    """What run_recorded does with a message of `topic` (checked in this order)."""
    if topic == control:
        return _CONTROL
    if role in INPUT_ROLES:
        return _INPUT
    if topic == force_topic:
        return _FORCE
    return _OUTPUT


def run_fixed(reader, replayer: Replayer, inputs: dict, rate_hz: float, progress) -> None:
    """Ticks every 1/rate_hz from the first input's log time to the last; inputs applied when due
    (the ticks due before an input, those due before its log time and every earlier one's)."""
    roles = {topic: role for role, topic in inputs.items()}
    start = last = None
    k = 0
    for batch in reader.batches(topics=list(roles)):
        if not len(batch):
            continue
        log = batch.log_time_ns
        if start is None:
            start = int(log[0])
        reached = np.maximum.accumulate(log)
        due = _due(start, rate_hz, k, int(reached[-1]))
        due = due[due < reached[-1]]
        before = np.searchsorted(due, reached, side="left")  # ticks before each message
        events = np.full(len(log) + len(due), -1, np.int64)
        at = np.arange(len(log)) + before
        events[at] = np.arange(len(log))
        ticks = np.ones(len(events), bool)
        ticks[at] = False
        events[ticks] = ~np.arange(len(due))
        replayer.replay(batch, [roles.get(name) for name in batch.topics], events, due)
        k += len(due)
        last = int(log[-1])
        progress.update(last)
    if start is not None:
        due = _due(start, rate_hz, k, last)
        due = due[due <= last]
        replayer.replay(_NO_MESSAGES, [], ~np.arange(len(due)), due)


_NONE = np.zeros(0, np.int64)
_NO_MESSAGES = MessageBatch([], [], _NONE, _NONE, _NONE, _NONE, b"", _NONE, _NONE)


def _due(start: int, rate_hz: float, k: int, until: int) -> np.ndarray:
    """Tick times start + round(k' 1e9 / rate_hz) [ns] for k' = k, k + 1, ... up to the first at or
    after `until` (Python's round: half to even, as np.rint)."""
    count = max(int(np.ceil((until - start) * rate_hz / 1e9)) - k + 2, 1)
    return start + np.rint(np.arange(k, k + count) * 1e9 / rate_hz).astype(np.int64)


def default_output(path: Path) -> Path:
    """`<INPUT without .mcap>_replay`, beside INPUT."""
    path = Path(path)
    stem = path.name[: -len(".mcap")] if path.name.endswith(".mcap") else path.name
    return path.with_name(f"{stem}_replay")


def open_output(path: Path, compression: str) -> BufferedWriter:
    """A writer for OUT (a bare file when it ends in .mcap); never overwrites. Messages are written
    OUTPUT_BATCH at a time and chunks compressed on a second thread (BagWriter's background)."""
    bare = path.name.endswith(".mcap")
    if path.exists() and (path.stat().st_size > 0 if path.is_file() else any(path.iterdir())):
        raise ReplayError(f"output {path} exists and is not empty: give another --output or remove it")
    try:
        return BufferedWriter(BagWriter(path, compression=compression, bare=bare, background=True), OUTPUT_BATCH)
    except OSError as e:
        raise ReplayError(f"output {path}: cannot create: {e}") from e


def live(reader, topics: dict, rate_hz: float, speed: float, ros_args: list) -> int:
    """Publish the inputs (raw CDR, on their bag topic names; remap with --ros-args -r) and /clock
    every 1/rate_hz of bag time, paced at `speed` times real time."""
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.qos import QoSProfile
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    rclpy.init(args=ros_args)
    node = rclpy.create_node("muscle_replay")
    try:
        pubs = {name: node.create_publisher(JointState, name, QoSProfile(depth=10)) for name in topics.values()}
        clock = node.create_publisher(Clock, "/clock", QoSProfile(depth=10))
        deadline = time.monotonic() + LIVE_WAIT
        waiting = [clock, *pubs.values()]
        while time.monotonic() < deadline and any(p.get_subscription_count() == 0 for p in waiting):
            time.sleep(0.01)
        missing = [p.topic_name for p in waiting if p.get_subscription_count() == 0]
        if missing:
            print(
                f"{PROG}: warning: no subscriber on {', '.join(missing)} after {LIVE_WAIT:g} s; publishing anyway",
                file=sys.stderr,
            )
        span = reader.time_span
        start_bag, period = span[0], round(1e9 / rate_hz)
        start_wall = time.monotonic()
        next_clock = start_bag
        progress = Progress(span)

        def at(t_ns):
            delay = start_wall + (t_ns - start_bag) * 1e-9 / speed - time.monotonic()
            if delay > 0:
                time.sleep(delay)

        def publish_clock(t_ns):
            sec, nsec = divmod(t_ns, 1_000_000_000)
            at(t_ns)
            clock.publish(Clock(clock=Time(sec=sec, nanosec=nsec)))

        count = 0
        for message in reader.messages(topics=list(pubs)):
            while next_clock <= message.log_time_ns:
                publish_clock(next_clock)
                next_clock += period
            at(message.log_time_ns)
            pubs[message.topic].publish(message.data)
            count += 1
            progress.update(message.log_time_ns)
        publish_clock(next_clock)
        progress.close()
        print(f"{PROG}: published {count} inputs and /clock over {(next_clock - start_bag) * 1e-9:.3f} s of bag time")
        return 0
    except KeyboardInterrupt:
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG,
        description=__doc__.splitlines()[0],
        epilog="See the module docstring (muscle_ros/tools/replay.py) for details.",
    )
    p.add_argument("input", type=Path, help="rosbag2 MCAP bag directory or .mcap file")
    p.add_argument(
        "--params-file", type=Path, help="ROS params YAML (first node entry); wins over the recording's parameters"
    )
    p.add_argument(
        "--output",
        type=Path,
        help="output bag (default: INPUT without .mcap, plus _replay; with --verify: none); "
        "a name ending in .mcap writes one bare file",
    )
    p.add_argument(
        "--topic",
        action="append",
        metavar="ROLE=/name",
        help=f"the bag topic of a role ({', '.join(INPUT_ROLES)}; outputs: {', '.join(OUTPUT_ROLES)}); repeatable",
    )
    p.add_argument(
        "--rate",
        type=float,
        metavar="HZ",
        help="fixed tick rate [Hz] (default: rate_hz of the parameters); implies fixed-rate ticks",
    )
    p.add_argument(
        "--verify",
        action="store_true",
        help="compare every recorded output with the replayed one (muscle_node recordings)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=1e-9,
        help="--verify: relative tolerance (default 1e-9; absolute floor %g)" % ABS_FLOOR,
    )
    p.add_argument(
        "--live", action="store_true", help="publish the inputs and /clock into ROS instead of replaying offline"
    )
    p.add_argument("--speed", type=float, default=1.0, help="--live: pace as a multiple of real time (default 1.0)")
    return p


@dataclass
class ReplaySource:
    """An open bag with what a replay needs: its recording metadata, parameters and input topics."""

    reader: BagReader
    info: dict | None  # the muscle_ros metadata record, None when not a muscle_node recording
    recorded_topics: dict
    params: NodeParameters | None
    inputs: dict  # {role: topic}
    has_inputs: bool


def open_source(path, params: NodeParameters | Path | None = None, mapping: dict | None = None) -> ReplaySource:
    """Open a bag for replay; `params` (NodeParameters, or a --params-file path read once the bag is
    open, so the bag's own warnings come first) wins over the recording's. The caller closes reader."""
    mapping = mapping or {}
    reader = open_bag(path)
    try:
        if params is not None and not isinstance(params, NodeParameters):
            params = read_parameters(params)
        info = recording_info(reader)
        recorded_topics = json.loads(info["topics"]) if info else {}
        if params is None and info is not None:
            params = load_parameters(info["parameters"], f"{path} (metadata record {METADATA_NAME})", info["node"])
        roles = params.input_roles if params else INPUT_ROLES
        inputs = input_topics(reader, roles, recorded_topics, mapping, warn_missing=params is not None)
        has_inputs = any(reader.topics[name].message_count for name in inputs.values())
    except BaseException:
        reader.close()
        raise
    return ReplaySource(reader, info, recorded_topics, params, inputs, has_inputs)


@dataclass
class ReplayResult:
    """What an offline replay did. verify: (exit status, text) with --verify, else None."""

    ticks: int
    how: str  # "recorded ticks" or "fixed rate R Hz"
    bag_seconds: float
    elapsed: float  # [s] of wall time
    output: Path | None
    names: list
    verify: tuple | None
    coordinates: dict | None = None  # joint space: {coordinate: unit, 'rad' or 'm'} in joint_torque's order


class _Silent:
    def update(self, t_ns):
        pass

    def close(self):
        pass


def replay_offline(
    source: ReplaySource,
    given_params: bool = False,
    mapping: dict | None = None,
    rate: float | None = None,
    output: Path | None = None,
    write: bool = True,
    verify: bool = False,
    tolerance: float = 1e-9,
    on_tick=None,
    progress: bool = True,
    on_run=None,
) -> ReplayResult:
    """Replay an opened source offline (recorded ticks, or fixed rate with given_params or rate).

    write=False replays without an output bag; on_tick(now_ns, {role: (position, velocity, effort)})
    sees every tick's outputs, except, when on_run is given, those of the compiled runs of ticks:
    on_run(tick times [ns], tendon forces [N], ticks x muscles) sees those a run at a time."""
    mapping = mapping or {}
    reader, info, recorded_topics, params = source.reader, source.info, source.recorded_topics, source.params
    if params is None:
        raise ReplayError(
            f"{reader.path}: not a muscle_node recording (no {METADATA_NAME} metadata record): "
            "give the parameters with --params-file"
        )
    output_roles = (*OUTPUT_ROLES, *(GEOMETRY_ROLES if params.settings["geometry.file"] else ()))
    output_roles += TRACKING_ROLES if REFERENCE_ROLE in params.input_roles else ()  # a tracking mode
    outputs = {role: mapping.get(role) or recorded_topics.get(role) or f"/{role}" for role in output_roles}
    force = reader.topics.get(outputs["tendon_force"])
    recorded = info is not None and not given_params and rate is None and force is not None and force.message_count > 0
    if verify and not recorded:
        raise ReplayError(
            "--verify needs a muscle_node recording with its tendon_force messages, without --params-file and --rate"
        )
    if not recorded and not source.has_inputs:
        raise ReplayError(
            f"{reader.path}: the input topics {', '.join(source.inputs.values())} hold no messages: "
            "nothing to replay at a fixed rate"
        )
    control = recorded_topics.get(CONTROL_ROLE) if recorded else None
    out_topics = {**source.inputs, **({CONTROL_ROLE: control} if control else {}), **outputs}
    if write:
        output = output or default_output(reader.path)
        writer = open_output(output, params.settings["record.compression"])
    else:
        output = writer = None
    started = time.perf_counter()
    progress = Progress(reader.time_span) if progress else _Silent()
    try:
        if writer is not None:
            for topic, type_name in topic_types(out_topics).items():
                writer.add_topic(topic, type_name)
        replayer = Replayer(params, out_topics, writer)
        replayer.on_tick, replayer.on_run = on_tick, on_run
        if writer is not None:
            snapshot = parameter_snapshot(replayer.settings, replayer.engine, params.use_sim_time)
            writer.add_metadata(
                METADATA_NAME,
                {**recording_metadata(params.node_name, snapshot, out_topics), "replay_of": str(reader.path)},
            )
        verifier = Verifier(tolerance, replayer.engine.names, reader.time_span[0]) if verify else None
        if verifier is not None and replayer.engine.joints is not None:
            for role in COORDINATE_ROLES:
                if role in outputs:
                    verifier.names_by_topic[outputs[role]] = replayer.engine.joints.names
        if recorded:
            run_recorded(reader, replayer, source.inputs, control, outputs, verifier, progress)
        else:
            run_fixed(reader, replayer, source.inputs, rate or params.settings["rate_hz"], progress)
    finally:
        progress.close()
        if writer is not None:
            writer.close()
    span = reader.time_span
    how = "recorded ticks" if recorded else f"fixed rate {rate or params.settings['rate_hz']:g} Hz"
    return ReplayResult(
        replayer.ticks,
        how,
        (span[1] - span[0]) * 1e-9 if span else 0.0,
        time.perf_counter() - started,
        output,
        list(replayer.engine.names),
        verifier.report() if verifier is not None else None,
        None
        if replayer.engine.joints is None
        else {c["name"]: c["unit"] for c in replayer.engine.joints.geometry.coordinates},
    )


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ros_args = []
    if "--ros-args" in argv:
        i = argv.index("--ros-args")
        argv, ros_args = argv[:i], argv[i:]
    args = build_parser().parse_args(argv)
    source = None
    try:
        if args.rate is not None and not 0 < args.rate < np.inf:
            raise ReplayError(f"--rate {args.rate!r}: must be a positive number of Hz")
        if not args.tolerance >= 0:
            raise ReplayError(f"--tolerance {args.tolerance!r}: must be >= 0")
        if args.speed <= 0:
            raise ReplayError(f"--speed {args.speed!r}: must be > 0")
        if args.verify and args.live:
            raise ReplayError("--verify and --live cannot be combined")
        mapping = parse_mapping(args.topic)
        source = open_source(args.input, args.params_file, mapping)
        if args.live:
            if not source.has_inputs:
                raise ReplayError(
                    f"{args.input}: the input topics {', '.join(source.inputs.values())} hold no messages"
                )
            rate = args.rate or (source.params.settings["rate_hz"] if source.params else 1000.0)
            return live(source.reader, source.inputs, rate, args.speed, [PROG, *ros_args])
        write = not (args.verify and args.output is None)  # --verify alone writes nothing
        result = replay_offline(
            source,
            args.params_file is not None,
            mapping,
            args.rate,
            args.output,
            write=write,
            verify=args.verify,
            tolerance=args.tolerance,
        )
        bag_s, elapsed = result.bag_seconds, result.elapsed
        print(
            f"{PROG}: {result.ticks} ticks ({result.how}) over {bag_s:.3f} s of bag time in {elapsed:.3f} s "
            f"({bag_s / elapsed if elapsed > 0 else 0.0:.1f}x real time)"
            + (f" -> {result.output}" if result.output is not None else ", nothing written")
        )
        if result.verify is not None:
            status, text = result.verify
            print(text, file=sys.stdout if status == 0 else sys.stderr)
            return status
        return 0
    except (ReplayError, ParamsFileError, BagError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    finally:
        if source is not None:
            source.reader.close()


if __name__ == "__main__":
    sys.exit(main())
