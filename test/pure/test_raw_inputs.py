"""The compiled per-message path (runtime/raw_inputs.py through NodeTick.on_inputs) against the
Python one (bag/cdr.py's decoder and the engine's methods, message by message) on valid, random
and malformed messages: the same stamps, counts and held inputs, bit for bit; and no compile after
construction."""

import math
import struct
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from muscle_ros.bag import cdr
from muscle_ros.runtime import joint_space, raw_inputs
from muscle_ros.runtime.engine import Engine
from muscle_ros.runtime.input_rules import NEVER
from muscle_ros.runtime.node_parameters import NODE_PARAMETERS, check_node_value
from muscle_ros.runtime.node_tick import NodeTick

GEOMETRY = Path(__file__).resolve().parents[2] / "config" / "geometry" / "gait10dof18musc.npz"

MUSCLES = {
    "m0": {"model": "1a", "max_isometric_force": 100.0},
    "m1": {"model": "3b", "max_isometric_force": 1000.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2},
    "m2": {"model": "2a", "max_isometric_force": 500.0, "optimal_fiber_length": 0.08, "tendon_slack_length": 0.1},
}
LAYOUTS = (["m0", "m1", "m2"], ["m2", "m0"], ["m1", "x", "m1"], ["m0", "m1", "m2", "m0"])


def message(rng, names, role):
    """Valid CDR of a JointState for `role`, with odd values now and then (NaN, out of range)."""
    n = len(names)
    values = rng.uniform(-0.2, 1.2, n) if role != "musculotendon_state" else rng.uniform(0.05, 0.35, n)
    if rng.random() < 0.1:
        values[rng.integers(n)] = rng.choice([np.nan, np.inf, -1.0])
    velocity = rng.uniform(-0.1, 0.1, n) if rng.random() < 0.5 else []
    if rng.random() < 0.05:  # mismatched lengths
        velocity = [0.0] * (n + 1)
    stamp = int(rng.integers(0, 3)) * int(rng.integers(1, 2**40))
    sec, nsec = divmod(stamp, 10**9)
    return cdr.encode_joint_state(sec, nsec, "", names, values, velocity, rng.uniform(0, 1, rng.integers(0, 2)))


def mutate(rng, data: bytes) -> bytes:
    """Flipped bytes, a huge or zero count, truncation, trailing junk or random bytes."""
    data = bytearray(data)
    kind = rng.choice(["flip", "u32", "truncate", "append", "raw", "header"])
    at = int(rng.integers(0, len(data)))
    if kind == "flip":
        data[at] ^= int(rng.integers(1, 256))
    elif kind == "u32" and len(data) >= 4:
        at = min(at, len(data) - 4)
        data[at : at + 4] = struct.pack("<I", int(rng.choice([0, 1, 2**31, 2**32 - 1, len(data)])))
    elif kind == "truncate":
        del data[at:]
    elif kind == "append":
        data += rng.bytes(int(rng.integers(1, 16)))
    elif kind == "raw":
        data = bytearray(rng.bytes(int(rng.integers(0, 64))))
    else:
        data[int(rng.integers(0, 2))] ^= 1
    return bytes(data)


def reference(engine, role, data, now):
    """One message through bag/cdr.py and the engine's methods (the Python path)."""
    try:
        msg = cdr.decode_joint_state(data)
    except ValueError:
        engine.counts["undecodable_message"] += 1
        return -1
    stamp = max(msg.stamp_sec * 1_000_000_000 + msg.stamp_nanosec, 0)
    if role == engine.bank.input_mode:
        engine.on_drive(msg.names, msg.position, now)
    elif role == "joint_states":
        engine.on_joint_states(msg.names, msg.position, msg.velocity, stamp, now)
    elif role == "reference_torque":
        engine.on_reference(msg.names, msg.effort, now)
    else:
        engine.on_lengths(msg.names, msg.position, msg.velocity, stamp, now)
    return stamp


@pytest.mark.parametrize("mode", ["excitation", "activation"])
def test_compiled_equals_python_on_valid_random_and_malformed_messages(mode):
    rng = np.random.default_rng(7)
    compiled, python = Engine(MUSCLES, input_mode=mode), Engine(MUSCLES, input_mode=mode)
    node = NodeTick(compiled, {"input_mode": mode})
    now, layouts, checked = 10**9, {}, Counter()
    for batch in range(400):
        items = []
        for _ in range(int(rng.integers(1, 12))):
            role = mode if rng.random() < 0.5 else "musculotendon_state"
            if role not in layouts or rng.random() < 0.1:  # mostly the same names: the compiled path
                layouts[role] = LAYOUTS[rng.integers(len(LAYOUTS))]
            data = message(rng, layouts[role], role)
            if rng.random() < 0.15:
                data = mutate(rng, data)
            now += int(rng.integers(0, 400_000))
            items.append((role, data, now))
        expected = [reference(python, role, data, t) for role, data, t in items]
        assert node.on_inputs(items).tolist() == expected
        assert compiled.values.tobytes() == python.values.tobytes()
        assert np.array_equal(compiled.times_held, python.times_held)
        assert np.array_equal(compiled._first_input, python._first_input)
        assert +compiled.counts == +python.counts
        checked.update("undecodable" if s < 0 else "decoded" for s in expected)
    assert checked["undecodable"] > 50 and checked["decoded"] > 1000
    assert {"mismatched_array_lengths", "unknown_muscle_name", "duplicate_muscle_name", "non_finite_value"} <= set(
        compiled.counts
    )


def joint_engine(ignore_unknown: bool) -> Engine:
    """A hybrid engine in joint space (gait10dof18musc's right leg), one coordinate's sign reversed."""
    settings = {name: check_node_value(name, default) for name, (default, _, _) in NODE_PARAMETERS.items()}
    muscles = {m: {"model": "1a", "max_isometric_force": 100.0} for m in ("hamstrings_r", "vasti_r", "soleus_r")}
    settings.update(
        {
            "geometry.file": str(GEOMETRY),
            "mode": "hybrid",
            "tracking.predicted_muscles": ["vasti_r"],
            "geometry.ignore_unknown_joints": ignore_unknown,
        }
    )
    return Engine.from_settings(muscles, settings, {"sign": {"knee_angle_r": -1.0}, "offset": {"hip_flexion_r": 0.1}})


def joint_message(rng, names, role):
    """Valid CDR of a joint_states or reference_torque JointState, odd values now and then."""
    n = len(names)
    values = rng.uniform(-2.5, 2.5, n)  # beyond the fit ranges at times
    if rng.random() < 0.1:
        values[rng.integers(n)] = rng.choice([np.nan, np.inf])
    velocity = rng.uniform(-5, 5, n) if rng.random() < 0.5 else []
    if rng.random() < 0.03:
        velocity = [2e3] * n  # beyond MAX_JOINT_SPEED
    effort = rng.uniform(-50, 50, n) if role == "reference_torque" else []
    if rng.random() < 0.05:  # mismatched lengths
        velocity, effort = [0.0] * (n + 1), [0.0] * (n + 2)
    stamp = int(rng.integers(0, 3)) * int(rng.integers(1, 2**40))
    sec, nsec = divmod(stamp, 10**9)
    return cdr.encode_joint_state(sec, nsec, "", names, [] if role == "reference_torque" else values, velocity, effort)


@pytest.mark.parametrize("ignore_unknown", [True, False])
def test_joint_states_and_references_compiled_equal_python(ignore_unknown):
    """joint_states and reference_torque through the compiled path against bag/cdr.py and
    Engine.on_joint_states / on_reference, with unknown and repeated coordinate names, stamped and
    unstamped messages, given and differentiated velocities, and malformed bytes."""
    rng = np.random.default_rng(11)
    compiled, python = joint_engine(ignore_unknown), joint_engine(ignore_unknown)
    node = NodeTick(compiled, {"input_mode": "excitation"})
    coordinates = list(compiled.joints.names)
    layouts = (coordinates, coordinates[::-1][:3], [coordinates[0], "wrist", coordinates[0]], coordinates[2:4])
    now, held, checked = 10**9, {}, Counter()
    for batch in range(300):
        items = []
        for _ in range(int(rng.integers(1, 10))):
            role = "joint_states" if rng.random() < 0.6 else "reference_torque"
            if role not in held or rng.random() < 0.1:
                held[role] = layouts[rng.integers(len(layouts))]
            data = joint_message(rng, held[role], role)
            if rng.random() < 0.1:
                data = mutate(rng, data)
            now += int(rng.integers(0, 3_000_000))
            items.append((role, data, now))
        expected = [reference(python, role, data, t) for role, data, t in items]
        assert node.on_inputs(items).tolist() == expected
        a, b = compiled.joints, python.joints
        assert a.held.tobytes() == b.held.tobytes() and np.array_equal(a.times_held, b.times_held)
        assert np.array_equal(a.clamped_since_report, b.clamped_since_report)
        assert (a.ignored, a.unknown_names) == (b.ignored, b.unknown_names)
        assert compiled.tracking.reference.tobytes() == python.tracking.reference.tobytes()
        assert np.array_equal(compiled.tracking.reference_time, python.tracking.reference_time)
        assert +compiled.counts == +python.counts
        checked.update("undecodable" if s < 0 else "decoded" for s in expected)
    assert checked["undecodable"] > 20 and checked["decoded"] > 1000
    keys = {"mismatched_array_lengths", "duplicate_coordinate_name", "non_finite_value", "pose_clamped_to_fit_range"}
    assert keys | {"joint_speed_clamped"} <= set(compiled.counts)
    assert (compiled.joints.ignored > 0) == ignore_unknown


def numpy_joint_rules(joints, names, positions, velocities, stamp_ns, now_ns, counts):
    """The joint_states rules written with NumPy (an independent reference for take_joint_states):
    non-finite rejected, sign and offset, pose outside the fit range flagged, velocity given or
    differentiated from stamps and low-passed, speed clamped."""
    idx, pos = joints._layout(names, counts)
    q, given = np.asarray(positions, float)[pos], len(velocities) > 0
    bad = ~np.isfinite(q) | (~np.isfinite(np.asarray(velocities, float)[pos]) if given else False)
    counts["non_finite_value"] += int(bad.sum())
    np.add.at(joints.rejected, idx[bad], 1)
    idx, q = idx[~bad], q[~bad]
    q = joints.sign[idx] * q + joints.offset[idx]
    outside = (q < joints.geometry.lower[idx]) | (q > joints.geometry.upper[idx])
    counts["pose_clamped_to_fit_range"] += int(outside.sum())
    joints.clamped_since_report[idx[outside]] = True
    if given:
        qdot = joints.sign[idx] * np.asarray(velocities, float)[pos][~bad]
    else:
        stamp = stamp_ns if stamp_ns > 0 else now_ns
        prev = joints._stamp[idx]
        fresh = prev != NEVER
        dt = np.where(fresh, (stamp - np.where(fresh, prev, 0)) * 1e-9, 0.0)
        fresh &= dt > 0.0
        raw = np.clip(np.where(fresh, (q - joints.q[idx]) / np.where(fresh, dt, 1.0), 0.0), -1e3, 1e3)
        alpha = np.array(
            [1.0 - math.exp(-d / joints.velocity_filter_time_constant) if f else 0.0 for d, f in zip(dt, fresh)]
        )
        joints._stamp[idx] = np.maximum(prev, stamp)
        qdot = joints.qdot[idx] + alpha * (raw - joints.qdot[idx])
    fast = np.abs(qdot) > joint_space.MAX_JOINT_SPEED
    counts["joint_speed_clamped"] += int(fast.sum())
    joints.q[idx], joints.qdot[idx], joints.time[idx] = q, np.clip(qdot, -1e3, 1e3), now_ns


def test_joint_rules_against_a_numpy_reference():
    rng = np.random.default_rng(5)
    ours, theirs = joint_engine(True), joint_engine(True)
    names = list(ours.joints.names)
    for k in range(2000):
        subset = [names[i] for i in rng.permutation(len(names))[: rng.integers(1, len(names) + 1)]]
        positions = rng.uniform(-2.5, 2.5, len(subset))
        if rng.random() < 0.1:
            positions[0] = np.nan
        velocities = rng.uniform(-5, 5, len(subset)) * rng.choice([1, 500]) if rng.random() < 0.3 else np.empty(0)
        stamp = 0 if rng.random() < 0.3 else 10**9 + k * 1_000_000 - int(rng.integers(0, 3)) * 1_000_000
        ours.on_joint_states(subset, positions, velocities, stamp, 10**9 + k * 500_000)
        numpy_joint_rules(theirs.joints, subset, positions, velocities, stamp, 10**9 + k * 500_000, theirs.counts)
    np.testing.assert_array_equal(ours.joints.times_held, theirs.joints.times_held)
    np.testing.assert_allclose(ours.joints.held, theirs.joints.held, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(ours.joints.clamped_since_report, theirs.joints.clamped_since_report)
    assert +ours.counts == +theirs.counts and ours.counts["joint_speed_clamped"] > 0
    assert np.abs(ours.joints.qdot).max() <= joint_space.MAX_JOINT_SPEED


def test_a_longer_name_section_grows_the_cache_and_an_engine_without_geometry_ignores_joint_states():
    engine = Engine({f"muscle_with_a_long_name_{i}": {"model": "1a", "max_isometric_force": 10.0} for i in range(40)})
    node = NodeTick(engine, {"input_mode": "excitation"})
    names = list(engine.names)
    before = [len(d.signatures) for d in (raw_inputs.apply_batch,)]
    data = cdr.encode_joint_state(1, 2, "", names, np.full(40, 0.25), [], [])
    assert node.on_inputs([("excitation", data, 5), ("excitation", data, 6)]).tolist() == [1_000_000_002] * 2
    assert engine.drive.tolist() == [0.25] * 40 and engine.drive_time.tolist() == [6] * 40
    assert node.on_input("joint_states", data, 7) == 1_000_000_002  # not an input of this engine: ignored
    assert engine.drive_time.tolist() == [6] * 40
    assert [len(d.signatures) for d in (raw_inputs.apply_batch,)] == before


@pytest.mark.parametrize("details", [True, False])
def test_preallocated_output_messages_are_the_encoder_bytes_and_rclpy_reads_them(details):
    """OutputMessages (patched in place each tick) against bag/cdr.py's encoder, byte for byte,
    and against rclpy's serialize_message of the same JointState values."""
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState

    from muscle_ros.runtime.output_messages import OutputMessages
    from muscle_ros.runtime.outputs import encode_outputs, output_arrays

    engine = Engine(MUSCLES)
    messages = OutputMessages(engine.names, details)
    rng = np.random.default_rng(3)
    times, outs, every = (0, 1_500_000_001, 2**31 * 10**9 - 1), [], []
    for t in times:
        engine.on_drive(engine.names, rng.uniform(0, 1, 3), 1)
        out = engine.tick(t, 1e-3).outputs
        outs.append(out.buffer.copy())
        ours = messages.encode(t, out.buffer)
        expected = encode_outputs(t, engine.names, output_arrays(out, details))
        assert ours == expected and len(ours) == (6 if details else 2)
        every.append(ours)
        for (role, data), (_, fields) in zip(ours, output_arrays(out, details)):
            msg = deserialize_message(data, JointState)
            assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == divmod(t, 10**9) and msg.name == engine.names
            for got, want in zip((msg.position, msg.velocity, msg.effort), fields):
                assert np.array(got).tobytes() == np.asarray(want, float).tobytes()
            same = deserialize_message(serialize_message(msg), JointState)
            assert (
                cdr.encode_joint_state(t // 10**9, t % 10**9, "", same.name, same.position, same.velocity, same.effort)
                == data
            )
    run = messages.encode_run(times, np.array(outs))  # a run's ticks at once: each tick's messages
    assert [run.messages(j) for j in range(len(run))] == every
    flat = run.buffer.reshape(-1)
    starts, ends = run.slices([2, 0, 1], [1, 0, 1])
    assert [bytes(flat[a:b]) for a, b in zip(starts, ends)] == [every[2][1][1], every[0][0][1], every[1][1][1]]


def test_the_velocity_filter_time_constant_changes_at_runtime_in_joint_space_too():
    from muscle_ros.runtime.node_parameters import apply_changes

    e = joint_engine(True)
    apply_changes(e, {}, {"velocity_filter_time_constant": 0.05})
    assert e.joints.compiled_state()[-1] == 0.05 == e.velocity_filter_time_constant


def test_no_compile_after_construction_in_joint_space():
    """The joint rules are compiled when the engine is built: neither the Python path's first
    message of a layout nor the compiled path's later ones compile anything."""
    from muscle_ros.runtime.tracking_mode import take_reference

    e = joint_engine(True)
    node = NodeTick(e, {"input_mode": "excitation"})
    compiled = [joint_space.take_joint_states, take_reference, raw_inputs.apply_batch]
    before = [len(f.signatures) for f in compiled]
    coordinates = list(e.joints.names)
    for k, velocity in enumerate(([0.1] * len(coordinates), [], [0.2] * len(coordinates))):
        position = [0.1] * len(coordinates)
        joints = cdr.encode_joint_state(0, 0, "", coordinates, position, velocity, [])
        reference = cdr.encode_joint_state(0, 0, "", coordinates, [], [], [1.0] * len(coordinates))
        node.on_inputs([("joint_states", joints, k + 1), ("reference_torque", reference, k + 1)])
    e.on_joint_states(coordinates[:2], [0.1, 0.2], [], 5, 5)
    e.on_reference(coordinates[:1], [3.0], 5)
    assert e.joints.time.max() == 5 and e.tracking.reference_time.max() == 5
    assert [len(f.signatures) for f in compiled] == before
