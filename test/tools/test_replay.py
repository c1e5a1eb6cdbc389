"""muscle_replay: golden recordings verify, a changed model fails, foreign bags replay at a fixed rate,
bad bags give clear errors, the output is a readable, self-describing recording, --live drives a node."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from ros_harness import write_params
from sensor_msgs.msg import JointState

from muscle_ros.bag.cdr import decode_joint_state, encode_joint_state
from muscle_ros.bag.reader import BagReader
from muscle_ros.bag.recording import METADATA_NAME, decode_control
from muscle_ros.bag.writer import BagWriter
from muscle_ros.runtime.engine import Engine
from muscle_ros.runtime.node_tick import NodeTick
from muscle_ros.runtime.roles import OUTPUT_ROLES
from muscle_ros.tools import replay

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "test" / "data" / "golden"
SCENARIOS = ("rigid_activation", "elastic_excitation", "all_models", "hybrid_joint_space")
SAMPLES = ROOT / "test" / "data" / "rosbag2_samples"
sys.path.insert(0, str(ROOT / "scripts"))
MUSCLES = {
    "sol": {
        "model": "3b",
        "curves": "thelen2003",
        "max_isometric_force": 3549,
        "optimal_fiber_length": 0.05,
        "tendon_slack_length": 0.25,
        "pennation_angle_at_optimal": 0.436,
    },
    "ta": {"model": "2a", "max_isometric_force": 905, "optimal_fiber_length": 0.098, "tendon_slack_length": 0.223},
}
T0 = 1_000_000_000_000  # [ns] start of the synthetic bags (1000 s)


def run(capsys, *args):
    """replay.main(args) in-process: (exit status, stdout, stderr)."""
    status = replay.main([str(a) for a in args])
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    return status, out.out, out.err


def inputs_at(i):
    """Synthetic inputs of message i (every 2.5 ms): excitations and L^MT [m] with velocities [m/s]."""
    t = i * 2.5e-3
    u = [0.5 + 0.4 * np.sin(6 * t), 0.3 + 0.2 * np.cos(4 * t)]
    lmt = [0.295 + 0.005 * np.sin(5 * t), 0.31 + 0.004 * np.sin(3 * t)]
    vmt = [0.025 * np.cos(5 * t), 0.012 * np.cos(3 * t)]
    return T0 + round(t * 1e9), u, lmt, vmt


def foreign_bag(path, n=400, drive="/emg/envelope", lengths="/mt/state", drive_type="sensor_msgs/msg/JointState"):
    """A bag as another tool writes it: inputs only (on other topic names), no metadata record."""
    names = list(MUSCLES)
    with BagWriter(path) as w:
        w.add_topic(drive, drive_type)
        w.add_topic(lengths, "sensor_msgs/msg/JointState")
        for i in range(n):
            t, u, lmt, vmt = inputs_at(i)
            sec, nsec = divmod(t, 10**9)
            w.write(drive, encode_joint_state(sec, nsec, "", names, u, [], []), t)
            w.write(lengths, encode_joint_state(sec, nsec, "", names, lmt, vmt, []), t)
    return path


def params_file(tmp_path, **node_params):
    return write_params(tmp_path / "params.yaml", MUSCLES, **node_params)


def messages(bag, topic):
    with BagReader(bag) as r:
        return list(r.messages(topics=[topic]))


# ---- golden recordings ---------------------------------------------------------------------
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_golden_recording_verifies(scenario, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)  # hybrid_joint_space names its geometry file from the repository root
    status, out, err = run(capsys, GOLDEN / scenario, "--verify", "--output", tmp_path / "out")
    assert status == 0, err
    ticks = int(out.split("verify: OK: ")[1].split()[0])
    assert ticks == len(messages(GOLDEN / scenario, "/tendon_force")) > 100


def test_golden_recordings_cover_models_curves_modes_and_events():
    models, curves, modes, tracking, events = set(), set(), set(), set(), []
    for scenario in SCENARIOS:
        with BagReader(GOLDEN / scenario) as r:
            info = next(m.data for m in r.metadata_records() if m.name == METADATA_NAME)
            control = json.loads(info["topics"])["control"]
            events += [decode_control(m.data) for m in r.messages(topics=[control])]
        p = yaml.safe_load(info["parameters"])["/muscle_node"]["ros__parameters"]
        models |= {m["model"] for m in p["muscles"].values()}
        curves |= {m["curves"] for m in p["muscles"].values()}
        modes.add(p["input_mode"])
        tracking.add(p.get("mode", "open_loop"))
    assert models == {"1a", "1b", "2a", "2b", "3a", "3b"} and curves == {"anderson2007", "thelen2003"}
    assert modes == {"excitation", "activation"} and tracking == {"open_loop", "hybrid"}
    changed = {name for e in events if e["event"] == "set_parameters" for name in e["parameters"]}
    assert {"rate_hz", "publish_details"} <= changed and any(n.startswith("muscles.") for n in changed)
    assert {"event": "reset"} in events
    with BagReader(GOLDEN / "elastic_excitation") as r:  # lengths without velocities: differentiated
        assert all(decode_joint_state(m.data).velocity.size == 0 for m in r.messages(topics=["/musculotendon_state"]))


def test_the_hybrid_golden_recording_solves_falls_back_and_changes_its_weights():
    """hybrid_joint_space (scripts/make_golden_bags.py): the predicted muscles solved while the
    reference is fresh, at 0 while it is paused beyond input_timeout, and tracking.beta changed."""
    bag = GOLDEN / "hybrid_joint_space"
    reference = [m.log_time_ns for m in messages(bag, "/reference_torque")]
    # the ticks while the driver ran (the node also ticks before its first inputs and until SIGINT)
    during = [m for m in messages(bag, "/excitation_used") if reference[0] < m.log_time_ns <= reference[-1]]
    used = [decode_joint_state(m.data) for m in during]
    names = list(used[0].names)
    iliopsoas = np.array([u.position[names.index("iliopsoas_r")] for u in used])
    fallback = np.count_nonzero(iliopsoas == 0.0)
    assert np.count_nonzero(iliopsoas > 0.01) > 1000 and 100 < fallback < 400  # 0.3 s paused, 0.1 s timeout
    with BagReader(GOLDEN / "hybrid_joint_space") as r:
        info = next(m.data for m in r.metadata_records() if m.name == METADATA_NAME)
        control = json.loads(info["topics"])["control"]
        events = [decode_control(m.data) for m in r.messages(topics=[control])]
    assert any("tracking.beta" in e.get("parameters", {}) for e in events)


def test_a_changed_model_fails_verify_with_the_worst_error(monkeypatch, tmp_path, capsys):
    from muscle_ros.core import bank, columns, rows

    def stronger(dicts):  # every muscle's F_o 0.1 % higher than its parameters say
        r = rows.parameter_rows(dicts)
        r[:, columns.FO] *= 1.001
        return r

    monkeypatch.setattr(bank, "parameter_rows", stronger)
    status, out, err = run(capsys, GOLDEN / "all_models", "--verify", "--output", tmp_path / "out")
    assert status == 1
    worst = err.split("worst: ")[1].splitlines()[0]
    assert worst.startswith("muscle m") and "topic /" in worst and "field " in worst and "relative error" in worst
    assert "into the bag" in worst and "FAILED" in err


def test_a_model_change_within_the_tolerance_verifies_with_its_own_error(monkeypatch, tmp_path, capsys):
    """Outputs that differ from the recorded ones in their last digits are compared value by value
    with the replayed message of their own tick, also right after a control event (a parameter
    change or ~/reset ends a compiled run: the messages of the tick before it are compared after)."""
    from muscle_ros.core import bank, columns, rows

    def stronger(dicts):  # every muscle's F_o higher by 1e-12 of itself
        r = rows.parameter_rows(dicts)
        r[:, columns.FO] *= 1.0 + 1e-12
        return r

    monkeypatch.setattr(bank, "parameter_rows", stronger)
    status, out, err = run(capsys, GOLDEN / "all_models", "--verify")
    assert status == 0, err
    error = float(out.split("max relative error ")[1].split()[0])
    assert 1e-13 < error < 1e-10, out


def test_live_node_recording_verifies_after_sigint(ros, tmp_path, capsys):
    import make_golden_bags

    bag = make_golden_bags.record("elastic_excitation", tmp_path / "rec", ros)
    status, out, err = run(capsys, bag, "--verify", "--output", tmp_path / "out")
    assert status == 0, err
    assert int(out.split("verify: OK: ")[1].split()[0]) > 100


# ---- foreign bags, topics, parameters ------------------------------------------------------
def bag_records(bag) -> list:
    """Every message of a bag: (topic, log time, publish time, sequence, bytes), in file order."""
    with BagReader(bag) as r:
        return [(m.topic, m.log_time_ns, m.publish_time_ns, m.sequence, m.data) for m in r.messages(order="sequence")]


def replayed(bag, params, mapping, out, per_message, monkeypatch, capsys) -> tuple:
    """(the output bag's records, every tick's outputs an on_tick observer saw) of a replay of `bag`
    (with a params file and {role: topic} when given), through the compiled runs of NodeTick.run
    or (per_message) one message and one tick at a time."""
    args = [bag, *(["--params-file", params] if params else [])]
    args += [a for role, topic in mapping.items() for a in ("--topic", f"{role}={topic}")]
    with monkeypatch.context() as m:
        if per_message:
            m.setattr(NodeTick, "runs", property(lambda self: False))
        status, _, err = run(capsys, *args, "--output", out)
        assert status == 0, err
        seen = []
        source = replay.open_source(bag, params, mapping)
        try:
            replay.replay_offline(
                source,
                params is not None,
                mapping,
                write=False,
                progress=False,
                on_tick=lambda *tick: seen.append(tick),
            )
        finally:
            source.reader.close()
    return bag_records(out), seen


@pytest.mark.parametrize("scenario", ["rigid_activation", "elastic_excitation", "all_models", "foreign"])
def test_compiled_runs_replay_what_one_message_and_tick_at_a_time_does(scenario, tmp_path, monkeypatch, capsys):
    """The replay's fast path (NodeTick.run: a chunk's inputs and ticks in one compiled call) writes
    the bag, byte for byte, that the node's own path (on_inputs, tick) writes, and shows an on_tick
    observer the same outputs: recorded ticks with parameter changes and resets between runs, and
    fixed-rate ticks of a bag from another tool."""
    bag, params, mapping = GOLDEN / scenario, None, {}
    if scenario == "foreign":
        bag, params = foreign_bag(tmp_path / "foreign", n=1500), params_file(tmp_path, rate_hz=1000)
        mapping = {"excitation": "/emg/envelope", "musculotendon_state": "/mt/state"}
    fast, fast_ticks = replayed(bag, params, mapping, tmp_path / "fast", False, monkeypatch, capsys)
    slow, slow_ticks = replayed(bag, params, mapping, tmp_path / "slow", True, monkeypatch, capsys)
    assert len(fast) == len(slow) > 1000 and fast == slow
    assert len(fast_ticks) == len(slow_ticks) > 300
    for (t, a), (t_slow, a_slow) in zip(fast_ticks, slow_ticks):
        assert t == t_slow and a.keys() == a_slow.keys()
        for role in a:
            for field, field_slow in zip(a[role], a_slow[role]):
                np.testing.assert_array_equal(field, field_slow)


def test_foreign_bag_replays_at_the_fixed_rate_like_the_engine(tmp_path, capsys):
    bag = foreign_bag(tmp_path / "foreign")
    status, out, err = run(
        capsys,
        bag,
        "--params-file",
        params_file(tmp_path, rate_hz=1000),
        "--output",
        tmp_path / "out",
        "--topic",
        "excitation=/emg/envelope",
        "--topic",
        "musculotendon_state=mt/state",
    )
    assert status == 0, err
    forces = messages(tmp_path / "out", "/tendon_force")
    last_input = inputs_at(399)[0]
    times = [m.log_time_ns for m in forces]
    assert times == list(range(T0, last_input + 1, 1_000_000))  # 1 kHz from the first input to the last
    # the same computation with the engine directly: inputs applied at the first tick at or after them
    engine = Engine(MUSCLES, input_timeout=0.1)
    names, i, expected = list(MUSCLES), 0, []
    for t in times:
        while i < 400 and inputs_at(i)[0] <= t:
            ti, u, lmt, vmt = inputs_at(i)
            engine.on_drive(names, u, ti)
            engine.on_lengths(names, lmt, vmt, ti, ti)
            i += 1
        expected.append(engine.tick(t, 1e-3).outputs.tendon_force)
    np.testing.assert_array_equal([decode_joint_state(m.data).effort for m in forces], expected)
    assert decode_joint_state(forces[5].data).stamp_nanosec == 5_000_000  # stamped with the tick's time


def test_replay_output_is_a_self_describing_recording(tmp_path, capsys):
    bag = foreign_bag(tmp_path / "foreign", n=100, drive="/excitation", lengths="/musculotendon_state")
    status, _, err = run(capsys, bag, "--params-file", params_file(tmp_path, rate_hz=500), "--output", tmp_path / "out")
    assert status == 0, err
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    with AnyReader([tmp_path / "out"], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        topics = {c.topic for c in reader.connections}
        assert {f"/{r}" for r in OUTPUT_ROLES} | {"/excitation", "/musculotendon_state"} <= topics
        conns = [c for c in reader.connections if c.topic == "/muscle_state"]
        msgs = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]
    assert len(msgs) == 124 and list(msgs[0].name) == list(MUSCLES) and msgs[-1].effort.shape == (2,)
    with BagReader(tmp_path / "out") as r:
        info = next(m.data for m in r.metadata_records() if m.name == METADATA_NAME)
    params = yaml.safe_load(info["parameters"])["muscle_node"]["ros__parameters"]
    assert params["rate_hz"] == 500.0 and params["muscles"]["sol"]["kshape_active"] == 0.45  # defaults filled in
    assert info["replay_of"] == str(bag)
    status, out, err = run(capsys, tmp_path / "out", "--verify", "--output", tmp_path / "again")
    assert status == 0 and "verify: OK: 124 ticks" in out, err


@pytest.mark.parametrize("sample", ["talker", "cdr_test"])
def test_bags_without_muscle_topics_list_what_they_hold(sample, capsys):
    status, _, err = run(capsys, SAMPLES / sample)
    assert status == 2 and "no muscle input topics" in err
    with BagReader(SAMPLES / sample) as r:
        for t in r.topics.values():
            assert f"{t.name} ({t.type}" in err


def test_a_mapped_topic_of_another_type_is_refused(tmp_path, capsys):
    bag = foreign_bag(tmp_path / "bag", n=10, drive="/emg", drive_type="std_msgs/msg/String")
    status, _, err = run(
        capsys,
        bag,
        "--params-file",
        params_file(tmp_path),
        "--topic",
        "excitation=/emg",
        "--topic",
        "musculotendon_state=/mt/state",
    )
    assert status == 2
    assert (
        "/emg (excitation) is std_msgs/msg/String in the bag, but excitation must be sensor_msgs/msg/JointState" in err
    )
    status, _, err = run(capsys, bag, "--params-file", params_file(tmp_path), "--topic", "excitation=/nothing")
    assert status == 2 and "no topic /nothing" in err and "/mt/state (sensor_msgs/msg/JointState" in err
    status, _, err = run(capsys, bag, "--topic", "musculotendon_state=/mt/state")
    assert status == 2 and "--params-file" in err  # no metadata record and no parameters


def test_integer_params_and_refusing_an_existing_output(tmp_path, capsys):
    bag = foreign_bag(tmp_path / "b", n=20, drive="/excitation", lengths="/musculotendon_state")
    p = params_file(tmp_path, rate_hz=200, input_timeout=1)  # integers for doubles, as in YAML
    assert run(capsys, bag, "--params-file", p)[0] == 0
    assert len(messages(tmp_path / "b_replay", "/tendon_force")) == 10  # default output: beside, _replay
    status, _, err = run(capsys, bag, "--params-file", p)
    assert status == 2 and "exists and is not empty" in err


# ---- bad files -----------------------------------------------------------------------------
def golden_file(scenario="rigid_activation"):
    return next((GOLDEN / scenario).glob("*.mcap"))


def test_a_truncated_bag_replays_up_to_its_last_message_with_a_warning(tmp_path, capsys):
    data = golden_file().read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    status, out, err = run(capsys, cut, "--verify", "--output", tmp_path / "out")
    assert status == 0 and "truncated MCAP file" in err and str(cut) in err
    ticks = int(out.split("verify: OK: ")[1].split()[0])
    assert 0 < ticks < len(messages(GOLDEN / "rigid_activation", "/tendon_force"))


def test_corrupted_empty_and_foreign_files_give_clear_errors(tmp_path, capsys):
    data = bytearray(golden_file().read_bytes())
    data[20_000:20_064] = bytes(64)  # inside the first compressed chunk (it starts after ~3 kB of schemas and channels)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    status, _, err = run(capsys, bad, "--verify", "--output", tmp_path / "out")
    assert status == 2 and str(bad) in err and "corrupted" in err
    empty = tmp_path / "empty.mcap"
    empty.touch()
    status, _, err = run(capsys, empty)
    assert status == 2 and f"{empty}: empty file" in err
    text = tmp_path / "notes.mcap"
    text.write_text("not a bag")
    status, _, err = run(capsys, text)
    assert status == 2 and f"{text}: not an MCAP file" in err
    status, _, err = run(capsys, tmp_path / "missing")
    assert status == 2 and "no such file" in err


# ---- live ----------------------------------------------------------------------------------
def test_live_publishes_clock_and_inputs_that_a_sim_time_node_processes(ros, tmp_path):
    bag = foreign_bag(tmp_path / "bag", n=400, drive="/excitation", lengths="/musculotendon_state")  # 1 s of bag time
    ros.start_node(params_file(tmp_path, rate_hz=100.0), "-p", "use_sim_time:=true")
    forces = []
    ros.node.create_subscription(JointState, "tendon_force", forces.append, 100)
    ros.spin_until(
        lambda: ros.node.count_publishers("tendon_force") > 0 and ros.node.count_subscribers("/excitation") > 0,
        what="the node",
    )
    cmd = [
        "timeout",
        "-k",
        "5",
        "120",
        sys.executable,
        "-m",
        "muscle_ros.tools.replay",
        str(bag),
        "--live",
        "--rate",
        "1000",
    ]
    proc = subprocess.Popen(cmd, env=ros.env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ros.spin_until(lambda: proc.poll() is not None, timeout_s=60, what="muscle_replay --live")
        out, err = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=20)
    assert proc.returncode == 0, err
    assert "published 800 inputs" in out
    ros.spin_for(0.2)
    stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in forces])
    assert len(stamps) > 30  # 1 s of sim time at 100 Hz
    assert np.all((stamps >= 1000.0) & (stamps <= 1001.0))  # the bag's time, via /clock
    # the node ticked through the bag's second of sim time, which only /clock can have told it
    assert stamps.max() - stamps.min() >= 0.5
    assert max(m.effort[1] for m in forces) > 100.0  # excitations reached the 2a muscle: force rose
