"""The engine's tick as one compiled call, the node's tick with its inputs and output messages
(NodeTick.step), and runs of ticks with their input messages (NodeTick.run): the same outputs,
messages, flags, counts and state, bit for bit, as on_inputs() for the messages and tick() for
each tick."""

import numpy as np
import pytest

from muscle_ros.bag import cdr
from muscle_ros.runtime.engine import Engine
from muscle_ros.runtime.node_tick import NodeTick

MUSCLES = {
    "sol": {
        "model": "3b",
        "curves": "thelen2003",
        "max_isometric_force": 3549.0,
        "optimal_fiber_length": 0.05,
        "tendon_slack_length": 0.25,
        "pennation_angle_at_optimal": 0.436,
    },
    "ta": {"model": "2a", "max_isometric_force": 905.0, "optimal_fiber_length": 0.098, "tendon_slack_length": 0.223},
    "f": {"model": "1a", "max_isometric_force": 100.0},
}
NAMES = list(MUSCLES)
MS = 1_000_000  # [ns]


def events(mode: str) -> list:
    """(kind, ...) events: ticks before any input, first inputs, a renamed layout (Python path), bad
    bytes, a mismatched message, an unknown name, a non-finite value, lengths without velocities,
    and a gap longer than input_timeout."""
    lmt = [0.28, 0.31, 0.3]
    t, out = 0, []

    def msg(role, names, position, velocity=(), sec=0):
        out.append(("input", role, cdr.encode_joint_state(sec, t % 10**9, "", names, position, velocity, []), t))

    def tick():
        out.append(("tick", t))

    for k in range(40):
        t = (k + 1) * MS
        if k == 3:
            msg(mode, NAMES, [0.5, 0.2, 0.9])
        if 5 <= k < 30 and k % 2:
            msg("musculotendon_state", NAMES, [x + 1e-4 * k for x in lmt], [0.01, -0.02, 0.0])
        if k == 8:
            msg(mode, NAMES[::-1], [0.7, 0.4, 0.1])  # a new name section: the Python path, then cached
        if k == 10:
            out.append(("input", mode, b"\x00\x01\x00\x00garbage", t))
            msg(mode, NAMES, [0.5, 0.2])  # mismatched
            msg(mode, [*NAMES, "nobody"], [0.5, 0.2, 0.9, 1.0])
            msg(mode, NAMES, [np.nan, 1.5, -0.5])
        if k == 12:
            msg(mode, NAMES[::-1], [0.6, 0.3, 0.2])
        if k in (14, 16, 18):
            msg("musculotendon_state", NAMES, [x + 2e-4 * k for x in lmt], sec=k)  # differentiated
        tick()
    for k in range(3):  # after 200 ms without inputs: stale
        t = 250 * MS + k * MS
        tick()
    return out


def engine_and_tick(mode):
    engine = Engine(MUSCLES, input_mode=mode, input_timeout=0.1)
    return engine, NodeTick(engine, {"input_mode": mode, "rate_hz": 1000.0, "publish_details": True})


@pytest.mark.parametrize("mode", ["excitation", "activation"])
def test_a_run_equals_one_message_and_one_tick_at_a_time(mode):
    plan = events(mode)
    one_engine, one = engine_and_tick(mode)
    expected = []
    for kind, *rest in plan:
        if kind == "input":
            one.on_inputs([tuple(rest)])
        else:
            expected.append(one.tick(rest[0]))
            expected[-1] = (one.last.outputs.buffer, one.last.outputs.input_flags)
    run_engine, node = engine_and_tick(mode)
    inputs = [rest for kind, *rest in plan if kind == "input"]
    data = b"".join(d for _, d, _ in inputs)
    ends = np.cumsum([len(d) for _, d, _ in inputs])
    roles = [mode, "musculotendon_state"]
    topic = np.array([roles.index(r) for r, _, _ in inputs], np.int64)
    order, k, j, times = [], 0, 0, []
    for kind, *rest in plan:
        if kind == "input":
            order.append(k)
            k += 1
        else:
            order.append(~j)
            times.append(rest[0])
            j += 1
    outputs, flags = node.run(
        np.frombuffer(data, np.uint8),
        ends - [len(d) for _, d, _ in inputs],
        ends,
        topic,
        roles,
        np.array([r for _, _, r in inputs], np.int64),
        np.array(order, np.int64),
        times,
    )
    assert len(outputs) == len(expected) == 43
    for (buffer, flag), out, f in zip(expected, outputs, flags):
        np.testing.assert_array_equal(out, buffer)
        np.testing.assert_array_equal(f, flag)
    assert run_engine.counts == one_engine.counts and len(one_engine.counts) >= 5
    np.testing.assert_array_equal(run_engine.bank.kernel_arrays()[1], one_engine.bank.kernel_arrays()[1])
    np.testing.assert_array_equal(run_engine.times_held, one_engine.times_held)
    np.testing.assert_array_equal(run_engine.values, one_engine.values)
    assert run_engine.last_tick_ns == one_engine.last_tick_ns == 252 * MS
    for field in ("time_ns", "dt", "drive_stale", "length_stale", "length_missing"):
        np.testing.assert_array_equal(getattr(node.last, field), getattr(one.last, field))
    assert node.last.drive_stale.all() and node.last.length_stale.all()  # the gap: every input stale
    # the next ticks go on alike, whichever path took the run
    np.testing.assert_array_equal(node.tick(253 * MS)[0][1], one.tick(253 * MS)[0][1])


@pytest.mark.parametrize("mode", ["excitation", "activation"])
def test_the_node_step_equals_on_inputs_then_tick(mode):
    """NodeTick.step (the node's tick: its pending messages, the tick and its messages in one
    compiled call) against on_inputs then tick, with publish_details switched on the way."""
    one_engine, one = engine_and_tick(mode)
    step_engine, node = engine_and_tick(mode)
    pending, ticks = [], 0
    for kind, *rest in events(mode):
        if kind == "input":
            pending.append(tuple(rest))
            continue
        ticks += 1
        details = ticks % 10 < 5
        one.settings["publish_details"] = node.settings["publish_details"] = details
        stamps_one = list(one.on_inputs(pending))
        expected = one.tick(rest[0])
        messages, stamps = node.step(pending, rest[0])
        assert messages == expected and len(messages) == (6 if details else 2)
        assert list(stamps) == stamps_one
        np.testing.assert_array_equal(node.last.outputs.input_flags, one.last.outputs.input_flags)
        pending = []
    assert step_engine.counts == one_engine.counts and len(one_engine.counts) >= 5
    np.testing.assert_array_equal(step_engine.bank.kernel_arrays()[1], one_engine.bank.kernel_arrays()[1])
    np.testing.assert_array_equal(step_engine.times_held, one_engine.times_held)
    for field in ("time_ns", "dt", "drive_stale", "length_stale", "length_missing"):
        np.testing.assert_array_equal(getattr(node.last, field), getattr(one.last, field))


def test_a_layout_cached_midway_serves_the_next_messages_of_the_same_call():
    """Names long enough that caching the first message's layout enlarges the cache: the Python path
    takes only the first message of each topic, in a run and within one node step alike (the
    compiled path then reads the new cache, never the one it was called with)."""
    muscles = {f"a_muscle_with_a_long_name_{k:02d}": {"model": "1a", "max_isometric_force": 100.0} for k in range(8)}
    names = list(muscles)
    assert len(cdr.encode_joint_state(0, 0, "", names, [0.5] * 8, [], [])) > 12 + 64  # the cache's first width

    def message(role, k):
        return cdr.encode_joint_state(0, k, "", names, [0.01 * k] * 8, [0.0] * 8 if role != "excitation" else [], [])

    def node_and_calls():
        node = NodeTick(Engine(muscles), {"input_mode": "excitation", "rate_hz": 1000.0, "publish_details": True})
        calls = []
        python_path = node._python_path
        node._python_path = lambda role, *rest: calls.append(role) or python_path(role, *rest)
        return node, calls

    node, calls = node_and_calls()
    roles = ["excitation", "musculotendon_state"]
    data = [message(roles[k % 2], k) for k in range(20)]
    ends = np.cumsum([len(d) for d in data])
    order = [e for k in range(10) for e in (2 * k, 2 * k + 1, ~k)]
    node.run(
        np.frombuffer(b"".join(data), np.uint8), ends - [len(d) for d in data], ends,
        np.arange(20) % 2, roles, np.arange(20, dtype=np.int64) * MS, np.array(order), np.arange(1, 11) * MS,
    )  # fmt: skip
    assert calls == roles
    node, calls = node_and_calls()
    node.step([("excitation", message("excitation", k), k * MS) for k in range(3)], 3 * MS)
    assert calls == ["excitation"]
