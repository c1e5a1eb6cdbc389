"""muscle_node's per-message path and tick, shared by the node and muscle_replay (no ROS here):
raw CDR input messages in, each applied with its receive time; at each tick, the engine stepped
and every output message encoded. The node and the replay call the same two methods, so what
the replay computes from a recording is what the node computed when it made it.
"""

from __future__ import annotations

import numpy as np

from muscle_ros.bag import cdr
from muscle_ros.core.bank import MAX_SPEED, BankOutputs
from muscle_ros.runtime import compiled_tick, input_rules, joint_space, raw_inputs
from muscle_ros.runtime.engine import Tick
from muscle_ros.runtime.output_messages import EncodedRun, OutputMessages
from muscle_ros.runtime.outputs import (
    geometry_arrays,
    geometry_outputs,
    output_arrays,
    tracking_arrays,
    tracking_outputs,
)
from muscle_ros.runtime.roles import REFERENCE_ROLE, TRACKING_ROLES

COORDINATE_ROLES = ("joint_torque", TRACKING_ROLES[0])  # outputs named by coordinate
UNDECODABLE = "undecodable_message"  # count key: an input whose bytes are not a JointState
_SHARED = (
    (raw_inputs.UNDECODABLE, UNDECODABLE),
    (raw_inputs.MISMATCHED, input_rules.MISMATCHED_LENGTHS),
    (raw_inputs.NON_FINITE, input_rules.NON_FINITE),
)
_COORDINATES = (
    (raw_inputs.UNKNOWN, joint_space.UNKNOWN_COORDINATE),
    (raw_inputs.DUPLICATE, joint_space.DUPLICATE_COORDINATE),
)
# per role code, raw_inputs' count columns as the engine's count keys
COUNT_KEYS = {
    raw_inputs.DRIVE: (
        *_SHARED,
        (raw_inputs.UNKNOWN, input_rules.UNKNOWN_NAME),
        (raw_inputs.DUPLICATE, input_rules.DUPLICATE_NAME),
        (raw_inputs.CLAMPED, input_rules.CLAMPED),
    ),
    raw_inputs.LENGTHS: (
        *_SHARED,
        (raw_inputs.UNKNOWN, input_rules.UNKNOWN_NAME),
        (raw_inputs.DUPLICATE, input_rules.DUPLICATE_NAME),
        (raw_inputs.INVALID, input_rules.INVALID_LENGTH),
    ),
    raw_inputs.JOINTS: (
        *_SHARED,
        *_COORDINATES,
        (raw_inputs.CLAMPED, joint_space.POSE_CLAMPED),
        (raw_inputs.INVALID, joint_space.SPEED_CLAMPED),
    ),
    raw_inputs.REFERENCE: (*_SHARED, *_COORDINATES),
}
_NO_JOINTS = (np.zeros((4, 0)), np.zeros((2, 0)), np.zeros((3, 0), np.int64), np.zeros(0, bool), 0.01)
_NO_REFERENCE = (np.zeros(0), np.zeros(0, np.int64))


class NodeTick:
    """Inputs and ticks of one engine; `settings` is the node's (read at each call: rate_hz and
    publish_details may change between ticks)."""

    def __init__(self, engine, settings: dict):
        self.engine = engine
        self.settings = settings
        self.drive_role = settings["input_mode"]
        self.length_role = "musculotendon_state" if engine.joints is None else "joint_states"
        self.last = None  # the last tick's engine.Tick
        # the compiled path: role codes, and per topic the last name section and its layout
        self._codes = {self.drive_role: raw_inputs.DRIVE, self.length_role: raw_inputs.LENGTHS}
        self._index = {raw_inputs.DRIVE: engine.index, raw_inputs.LENGTHS: engine.index}
        width = len(engine.names)
        if engine.joints is not None:
            self._codes[self.length_role] = raw_inputs.JOINTS
            self._index[raw_inputs.JOINTS] = engine.joints.index
            width = max(width, len(engine.joints.names))
            if engine.tracking is not None:
                self._codes[REFERENCE_ROLE] = raw_inputs.REFERENCE
                self._index[raw_inputs.REFERENCE] = engine.joints.index
        topics = raw_inputs.TOPICS
        self._sections = np.zeros((topics, 64), np.uint8)
        self._layout = np.full((topics, 5), raw_inputs.NO_LAYOUT, np.int64)
        self._layout_idx = np.zeros((topics, width), np.intp)
        self._layout_pos = np.zeros((topics, width), np.intp)
        self._stamps = np.zeros(64, np.int64)
        self._counts = np.zeros((topics, 7), np.int64)
        raw_inputs.warm_up(width)
        self._outputs = (None, None)  # (publish_details, its OutputMessages)
        for details in (False, True):
            OutputMessages(engine.names, details).warm_up(np.zeros((len(BankOutputs.FIELDS), len(engine.names))))
        if self.runs:
            self._warm_up_step()

    def on_input(self, role: str, data: bytes, receive_ns: int) -> int | None:
        """One raw input message of `role`, received at receive_ns [ns]: applied to the engine.
        Returns its header stamp [ns] (0 when it has none), or None when its bytes do not decode
        (counted under UNDECODABLE). A role the engine does not take is ignored."""
        stamp = int(self.on_inputs([(role, data, receive_ns)])[0])
        return None if stamp < 0 else stamp

    def on_inputs(self, items) -> list:
        """on_input of each (role, data, receive_ns) in order, in as few compiled calls as the
        messages' name sections allow; their header stamps [ns] (0: none, -1: undecodable) in an
        array that the next call overwrites."""
        return self._take(items)[0] if items else self._stamps[:0]

    def step(self, items, now_ns: int) -> tuple:
        """on_inputs(items), then tick(now_ns): (the tick's messages, the items' header stamps);
        when `runs`, inputs, tick and messages in one compiled call (compiled_tick.step)."""
        if not self.runs:
            stamps = self.on_inputs(items)
            return self.tick(now_ns), stamps
        bank, messages = self.engine.bank, self._messages()
        P, S, nominal, max_step, excitation, last = bank.tick_arguments()
        n = last.shape[1]
        out, flags = np.empty_like(last), np.empty(n, np.uint8)
        used, stale = np.empty((2, n)), np.empty((3, n), bool)
        tick = (now_ns, 1.0 / self.settings["rate_hz"], self.engine.clock, -self.engine.stale_before(0))
        tick += ((P, S, nominal, max_step, excitation), last, used, stale, out, flags, *messages.arguments)
        stamps, dt = self._take(items, tick)
        bank.stepped(out)
        self.last = Tick(now_ns, dt, BankOutputs(out, flags), stale[0], stale[1], stale[2])
        return messages.current(), stamps

    def _take(self, items, tick=None) -> tuple:
        """Apply items (on_inputs), and with `tick` (compiled_tick.step's arguments from `now`)
        tick after them in the same compiled call: (the stamps, the tick's dt [s] or None)."""
        codes, python = self._codes, raw_inputs.PYTHON
        meta = [x for role, data, t in items for x in (len(data), codes.get(role, python), t)]
        meta = np.array(meta, np.int64).reshape(-1, 3)
        count = len(items)
        if self._stamps.size < count:
            self._stamps = np.zeros(2 * count, np.int64)
        stamps = self._stamps
        data = b"".join([data for _, data, _ in items])
        state = self._inputs(stamps)
        k, dt, counted = 0, None, False
        while True:
            if tick is None:
                k = raw_inputs.apply_batch(data, meta, k, *state)
                counted = True
            else:
                k, dt, counted = compiled_tick.step(data, meta, k, state, *tick)
            if k == count:
                break
            stamp = self._python_path(*items[k], meta[k, 1])
            stamps[k] = -1 if stamp is None else stamp
            state = self._inputs(stamps)  # the Python path may have cached a layout in new arrays
            k += 1
        if counted and self._counts.any():  # counts: zero between calls
            self._take_counts(self._counts)
        return stamps[:count], dt

    def _python_path(self, role: str, data: bytes, receive_ns: int, code: int) -> int | None:
        """A message the compiled path left (role code `code`): _python_input, then, decodable, its
        name section's layout cached for the next messages of its topic."""
        stamp = self._python_input(role, data, receive_ns)
        if stamp is not None and code != raw_inputs.PYTHON:
            self._cache_layout(code, data)
        return stamp

    def _inputs(self, stamps) -> tuple:
        """raw_inputs.apply_batch's arguments after the messages (compiled_tick's `inputs`)."""
        e = self.engine
        joints = _NO_JOINTS if e.joints is None else e.joints.compiled_state()
        reference = _NO_REFERENCE if e.tracking is None else (e.tracking.reference, e.tracking.reference_time)
        state = (self._sections, self._layout, self._layout_idx, self._layout_pos, e.values, e.times_held)
        state += (e._first_input, float(e.velocity_filter_time_constant), MAX_SPEED, *joints)
        return state + (joint_space.MAX_JOINT_SPEED, *reference, stamps, self._counts)

    @property
    def runs(self) -> bool:
        """Whether run() can take this engine's ticks (open loop, without a geometry)."""
        return self.engine.joints is None and self.engine.tracking is None

    def run(self, buffer, starts, ends, topic, topic_roles, receive, events, tick_times) -> tuple:
        """Input messages and ticks in order, as on_inputs() and tick() would take them one by one,
        in one compiled call (compiled_tick.run; a message only the Python path takes is handed to
        it, and the run goes on). events[e] >= 0: input message k = events[e], bytes
        buffer[starts[k]:ends[k]] of topic code topic[k] (role topic_roles[topic[k]]), received at
        receive[k] [ns]; events[e] < 0: tick ~events[e] at tick_times[~events[e]] [ns]. Only when
        `runs`. Returns (outputs, input_flags): ticks x len(BankOutputs.FIELDS) x muscles, ticks x
        muscles; `last` is the last tick's."""
        e, bank = self.engine, self.engine.bank
        codes = np.array([self._codes.get(role, raw_inputs.PYTHON) for role in topic_roles], np.int64)
        roles = codes[topic] if len(topic) else np.zeros(0, np.int64)
        *model, last = bank.tick_arguments()
        ticks, n = len(tick_times), len(last[0])
        outputs, flags = np.empty((ticks, *last.shape)), np.empty((ticks, n), np.uint8)
        counts = self._counts
        stamps = np.zeros(len(starts), np.int64)
        inputs = self._inputs(stamps)
        tick_times = np.asarray(tick_times, np.int64)
        ticking = (1.0 / self.settings["rate_hz"], e.clock, -e.stale_before(0), tuple(model), last)
        used, stale, dts = np.empty((2, n)), np.empty((3, n), bool), np.empty(ticks)
        first = 0
        while True:
            first = compiled_tick.run(
                buffer, starts, ends, roles, receive, events, first, tick_times, inputs, *ticking,
                used, stale, outputs, flags, dts,
            )  # fmt: skip
            if first == len(events):
                break
            k = events[first]  # a message for the Python path (which changes no model state)
            self._python_path(topic_roles[topic[k]], bytes(buffer[starts[k] : ends[k]]), int(receive[k]), roles[k])
            inputs = self._inputs(stamps)  # the Python path may have cached a layout in new arrays
            first += 1
        if counts.any():
            self._take_counts(counts)
        if ticks:
            bank.stepped(outputs[-1])
            self.last = Tick(int(tick_times[-1]), float(dts[-1]), BankOutputs(outputs[-1], flags[-1]), *stale)
        return outputs, flags

    def _warm_up_step(self) -> None:
        """Compile (or load from numba's cache) compiled_tick.step for this engine: a tick of copies."""
        e, messages = self.engine, OutputMessages(self.engine.names)
        P, S, nominal, max_step, excitation, last = e.bank.tick_arguments()
        n = len(nominal)
        inputs = list(self._inputs(self._stamps))  # without messages the tick writes first_input alone
        inputs[compiled_tick.FIRST_INPUT] = e._first_input.copy()
        inputs = tuple(inputs)
        model = (P, S.copy(), nominal, max_step, excitation)
        state = (0, 1e-3, e.clock.copy(), 0, model, last, np.empty((2, n)), np.empty((3, n), bool))
        state += (np.empty_like(last), np.empty(n, np.uint8), messages.buffer, messages.starts, messages.copies)
        compiled_tick.step(b"", np.zeros((0, 3), np.int64), 0, inputs, *state)

    def warm_up_run(self) -> None:
        """Compile (or load from numba's cache) run() for this engine: an empty run."""
        none = np.zeros(0, np.int64)
        self.run(np.frombuffer(b"", np.uint8), none, none, none, [], none, none, none)

    def _take_counts(self, counts) -> None:
        """The compiled path's counts (role x column) into the engine's counts by key; `counts`
        zeroed for the next call."""
        e = self.engine
        for role, keys in COUNT_KEYS.items():
            row = counts[role]
            if not row.any():
                continue
            for column, key in keys:
                if not row[column]:
                    continue
                if key == joint_space.UNKNOWN_COORDINATE and role == raw_inputs.JOINTS and e.joints.ignore_unknown:
                    e.joints.ignored += int(row[column])
                else:
                    e.counts[key] += int(row[column])
        counts.fill(0)

    def _cache_layout(self, code: int, data: bytes) -> None:
        """The name section of a decodable message of topic `code` and its layout, for the next ones."""
        _, end, names = cdr.parse_names(data, 12)
        section = data[12:end]
        if len(section) > self._sections.shape[1]:
            self._sections = np.zeros((raw_inputs.TOPICS, 2 * len(section)), np.uint8)
            self._layout[:, raw_inputs.SECTION] = raw_inputs.NO_LAYOUT  # every topic's section is gone
        idx, pos, unknown, dup = input_rules.layout_of(names, self._index[code])
        self._sections[code, : len(section)] = np.frombuffer(section, np.uint8)
        self._layout[code] = (len(section), len(idx), unknown, dup, len(names))
        self._layout_idx[code, : len(idx)] = idx
        self._layout_pos[code, : len(idx)] = pos

    def _python_input(self, role: str, data: bytes, receive_ns: int) -> int | None:
        """on_input through bag/cdr.py and the engine's methods."""
        try:
            msg = cdr.decode_joint_state(data)
        except ValueError:
            self.engine.counts[UNDECODABLE] += 1
            return None
        stamp = msg.stamp_sec * 1_000_000_000 + msg.stamp_nanosec
        stamp = stamp if stamp > 0 else 0
        if role == self.drive_role:
            self.engine.on_drive(msg.names, msg.position, receive_ns)
        elif role == self.length_role == "musculotendon_state":
            self.engine.on_lengths(msg.names, msg.position, msg.velocity, stamp, receive_ns)
        elif role == self.length_role:
            self.engine.on_joint_states(msg.names, msg.position, msg.velocity, stamp, receive_ns)
        elif role == REFERENCE_ROLE and self.engine.tracking is not None:
            self.engine.on_reference(msg.names, msg.effort, receive_ns)
        return stamp

    def tick(self, now_ns: int) -> list:
        """Step to now_ns; [(role, CDR bytes)] of every output, in publishing order."""
        self.last = self.engine.tick(now_ns, 1.0 / self.settings["rate_hz"])
        details = self.settings["publish_details"]
        messages = self._messages().encode(now_ns, self.last.outputs.buffer)
        if self.engine.joints is not None:
            messages += geometry_outputs(now_ns, self.engine.joints, details)
        if self.engine.tracking is not None:
            messages += tracking_outputs(now_ns, self.engine, details)
        return messages

    def encode_run(self, tick_times, outputs) -> EncodedRun:
        """tick()'s messages of each tick of a run (run()'s outputs)."""
        return self._messages().encode_run(tick_times, outputs)

    def _messages(self) -> OutputMessages:
        """The per-muscle output messages for the current publish_details."""
        details = self.settings["publish_details"]
        if self._outputs[0] != details:
            self._outputs = (details, OutputMessages(self.engine.names, details))
        return self._outputs[1]

    def arrays(self) -> dict:
        """{role: (position, velocity, effort)} of the last tick's outputs."""
        details = self.settings["publish_details"]
        arrays = dict(output_arrays(self.last.outputs, details))
        if self.engine.joints is not None:
            arrays.update((role, fields) for role, _, fields in geometry_arrays(self.engine.joints, details))
        if self.engine.tracking is not None:
            arrays.update((role, fields) for role, _, fields in tracking_arrays(self.engine, details))
        return arrays

    def names(self, role: str) -> list:
        """The name list of an output role's messages (joint_torque, torque_residual: the coordinates)."""
        return self.engine.joints.names if role in COORDINATE_ROLES else self.engine.names
