"""emg_node as a user runs it (its console script, own ROS domain): real walking EMG in as
Float32MultiArray blocks and as JointState samples; excitation out equal to the pure chain; the
stale rule; dead channels and muscles; malformed messages counted; the sample clock's drift and
gaps; the recording (with rest levels set) replayed bit for bit by emg_replay."""

import time
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.serialization import deserialize_message
from ros_harness import node_command
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32MultiArray, MultiArrayDimension

from muscle_ros.bag.reader import BagReader
from muscle_ros.emg import EmgChain
from muscle_ros.emg.engine import RATE_WINDOW_S
from muscle_ros.runtime.emg_node_parameters import settings_and_config
from muscle_ros.tools.emg_replay import main as replay_main
from muscle_ros.tools.emg_replay import recorded_parameters, replay

DATA = Path(__file__).parents[1] / "data" / "emg"
EMG_NODE = node_command("emg_node", "muscle_ros.nodes.emg_node")
CHANNELS = ["TA", "SO", "GM"]
COLUMNS = [9, 13, 11]  # their columns in raw_emg.csv (1 = ME, ...)


def real_emg():
    raw = np.loadtxt(DATA / "raw_emg.csv", delimiter=",", skiprows=1)
    return raw[:, COLUMNS]


def params(tmp_path, **extra):
    p = {
        "rate_hz": 200.0,
        "sample_rate": 1000.0,
        "input_timeout": 0.3,
        "channel_names": CHANNELS,
        "channels": {"TA": {"mvc": 150.0}, "SO": {"mvc": 60.0}, "GM": {"mvc": 60.0}},
        "muscle_names": ["tib_ant", "soleus", "passive"],
        "muscles": {
            "tib_ant": {"emg_channels": ["TA"]},
            "soleus": {
                "emg_channels": ["SO", "GM"],
                "emg_weights": [0.7, 0.3],
                "c1": -0.5,
                "c2": -0.4,
                "shape_factor": -1.0,
                "electromechanical_delay": 3,
            },
            "passive": {"constant_excitation": 0.05},
        },
        **extra,
    }
    path = tmp_path / "emg.yaml"
    path.write_text(yaml.safe_dump({"emg_node": {"ros__parameters": p}}, sort_keys=False))
    return path, p


class Driver:
    def __init__(self, ros, msg_type=Float32MultiArray):
        self.ros = ros
        self.pub = ros.node.create_publisher(msg_type, "emg", 10)
        self.out, self.diags = [], []
        ros.node.create_subscription(JointState, "excitation", self.out.append, 10)
        ros.node.create_subscription(DiagnosticArray, "/diagnostics", self.diags.append, 10)

    def wait_connected(self):
        self.ros.spin_until(
            lambda: self.pub.get_subscription_count() > 0 and self.out,
            what="emg_node's subscription and first excitation",
        )

    def status(self, name):
        for msg in reversed(self.diags):
            for s in msg.status:
                if s.name == f"emg_node: {name}":
                    return s
        return None

    def wait_status(self, name, level, timeout_s=10.0, each=None, where=lambda s: True):
        """The first fresh '<name>' status at `level` (and for which where(status) holds)."""
        self.diags.clear()

        def seen():
            s = self.status(name)
            return s is not None and s.level == level and where(s)

        end = self.ros.node.get_clock().now().nanoseconds + int(timeout_s * 1e9)
        while not seen():
            assert self.ros.node.get_clock().now().nanoseconds < end, (
                f"no '{name}' status at level {level}: {self.status(name)}"
            )
            self.ros.spin_for(0.02, each)
        return self.status(name)


def block_msg(block):
    m = Float32MultiArray()
    m.layout.dim = [
        MultiArrayDimension(label="samples", size=block.shape[0], stride=block.size),
        MultiArrayDimension(label="channels", size=block.shape[1], stride=block.shape[1]),
    ]
    m.data = block.astype(np.float32).ravel().tolist()
    return m


def values(status):
    return {kv.key: kv.value for kv in status.values}


def test_float32_blocks_excitation_equals_the_chain_and_replays_bit_for_bit(ros):
    rest_set = {"TA": {"mvc": 150.0, "rest": 4.0}, "SO": {"mvc": 60.0, "rest": 3.0}, "GM": {"mvc": 60.0}}
    path, p = params(ros.tmp_path, channels=rest_set, record={"path": str(ros.tmp_path / "bag")})
    ros.start_node(path, command=EMG_NODE)
    d = Driver(ros)
    d.wait_connected()
    x = real_emg()[:3000]
    blocks = [x[i : i + 10] for i in range(0, len(x), 10)]
    for b in blocks:  # 10 samples every 5 ms (2x real time)
        d.pub.publish(block_msg(b))
        ros.spin_for(0.005)
    # Stale: excitation 0 for the muscles with EMG, the constant one kept; diagnostics ERROR.
    ros.spin_until(lambda: list(d.out[-1].position[:2]) == [0.0, 0.0], what="excitation 0 after input_timeout")
    assert d.out[-1].position[2] == 0.05
    live = [np.array(m.position) for m in d.out if np.any(np.array(m.position)[:2] > 0)]
    assert live and np.all((0 <= np.vstack(live)) & (np.vstack(live) <= 1))
    assert [*d.out[-1].name] == ["tib_ant", "soleus", "passive"]
    assert d.wait_status("input", DiagnosticStatus.ERROR).level == DiagnosticStatus.ERROR
    assert d.wait_status("muscles", DiagnosticStatus.ERROR).level == DiagnosticStatus.ERROR
    # Malformed blocks are counted, the node keeps running.
    bad = Float32MultiArray(data=[1.0, 2.0])  # two values for three channels
    d.pub.publish(bad)
    d.diags.clear()
    ros.spin_until(
        lambda: d.status("input") is not None and "total_wrong_layout" in values(d.status("input")),
        what="the malformed message counted",
    )
    node = ros.procs[0]
    node.terminate()  # SIGTERM: the node closes the recording
    assert node.wait(timeout=30) == 0
    # The pure chain on the samples the node received (as recorded; best-effort input QoS may drop a
    # few): the last excitation published before the EMG went stale is its final state, exactly.
    with BagReader(ros.tmp_path / "bag") as reader:
        received = [deserialize_message(m.data, Float32MultiArray) for m in reader.messages(topics=["/emg"])]
    received = [m for m in received if len(m.layout.dim) == 2]  # not the malformed one
    assert len(received) >= 0.9 * len(blocks)
    _, config = settings_and_config(p)
    chain = EmgChain(config)
    chain.process(np.vstack([np.asarray(m.data, np.float64).reshape(-1, 3) for m in received]))
    np.testing.assert_array_equal(live[-1], chain.excitation)
    if len(received) == len(blocks):
        np.testing.assert_array_equal(
            np.vstack([np.asarray(m.data, np.float64).reshape(-1, 3) for m in received]), x.astype(np.float32)
        )
    with BagReader(ros.tmp_path / "bag") as reader:  # the rest levels are in the recording's parameters
        assert recorded_parameters(reader)[0]["channels"]["TA"] == {"mvc": 150.0, "rest": 4.0}
    r = replay(ros.tmp_path / "bag")
    assert len(r.tick_ns) > 100 and r.mismatches == 0
    assert np.any(r.excitation[:, 0] > 0.05)
    assert replay_main([str(ros.tmp_path / "bag"), "--verify"]) == 0


def test_joint_state_samples_dead_channels_clock_drift_and_gaps(ros):
    path, _ = params(ros.tmp_path, input_type="joint_state", adc_range=500.0, rate_tolerance=0.01, silence_timeout=0.05)
    ros.start_node(path, command=EMG_NODE)
    d = Driver(ros, JointState)
    d.wait_connected()
    x = real_emg()
    state = {"i": 0, "t": 1000.0, "sent": 0, "start": time.monotonic()}
    device_rate = 2148.0  # real samples at 2148 Hz, parameters say 1000 Hz

    def send(nan_so=False, skip=0, n=None):
        """Publish at most 600 messages a second of wall time (one sample each, stamped by the device clock)."""
        due = int((time.monotonic() - state["start"]) * 600) - state["sent"] if n is None else n
        for _ in range(max(0, min(due, 20))):
            state["sent"] += 1
            i = state["i"] % len(x)
            state["t"] += (1 + skip) / device_rate
            skip = 0
            m = JointState(name=CHANNELS, position=[float(v) for v in x[i]])
            if nan_so:
                m.position[1] = float("nan")
            sec = int(state["t"])
            m.header.stamp.sec, m.header.stamp.nanosec = sec, int((state["t"] - sec) * 1e9)
            d.pub.publish(m)
            state["i"] += 1

    s = d.wait_status(
        "sample clock",
        DiagnosticStatus.WARN,
        timeout_s=30,
        each=send,
        where=lambda s: float(values(s)["measured_rate_hz"]) > 0,
    )
    # Device stamps: every lost message is a gap, excluded from the rate, which is then exact.
    assert abs(float(values(s)["measured_rate_hz"]) / device_rate - 1) < 1e-4, values(s)
    assert "set sample_rate" in s.message
    assert d.wait_status("muscles", DiagnosticStatus.OK, each=send).level == DiagnosticStatus.OK
    # A gap of 500 samples in the stamps.
    before = values(s)
    send(skip=500, n=1)
    d.diags.clear()
    ros.spin_until(
        lambda: d.status("sample clock") is not None and "gaps" in d.status("sample clock").message,
        what="a gap reported",
    )
    after = values(d.status("sample clock"))
    assert int(after["gaps"]) > int(before["gaps"])
    assert int(after["missing_samples"]) - int(before["missing_samples"]) >= 500  # and those the input QoS lost
    # SO non-finite: SO dead; soleus still has GM, so it lives; then GM flat too: soleus dead, 0.
    s = d.wait_status("channels", DiagnosticStatus.WARN, each=lambda: send(nan_so=True))
    assert "non-finite" in values(s)["channel SO"]
    assert d.status("muscles").level == DiagnosticStatus.OK

    def so_nan_gm_flat():
        send(nan_so=True)
        x[:, 2] = 7.0

    s = d.wait_status("muscles", DiagnosticStatus.ERROR, each=so_nan_gm_flat)
    assert "soleus" in s.message and "tib_ant" not in s.message
    ros.spin_until(
        lambda: d.out[-1].position[1] == 0.0 and d.out[-1].position[0] > 0, what="soleus at 0, tib_ant alive"
    )
    # Malformed JointState (2 names, 1 value) counted.
    d.pub.publish(JointState(name=["TA", "SO"], position=[1.0]))
    ros.spin_until(
        lambda: "total_names_values_mismatch" in values(d.wait_status("input", d.status("input").level, each=send)),
        what="mismatch counted",
    )
    # Stamped excitation: the time of the newest EMG sample used (the device clock, not the test's).
    stamp = d.out[-1].header.stamp.sec + d.out[-1].header.stamp.nanosec * 1e-9
    assert 1000.0 < stamp <= state["t"] + 1e-6


def test_invalid_parameters_exit_with_the_reason(ros):
    path, _ = params(ros.tmp_path, highpass_frequency=900.0)
    proc = ros.start_node(path, command=EMG_NODE)
    assert proc.wait(timeout=60) == 2
    assert "highpass_frequency = 900.0 is outside" in ros.node_log()


class Paced:
    """Blocks of `block` samples of 3 channels at exactly `rate` samples/s of wall time, each
    published when due, except that every 0.3 s the source stalls for 15 ms and then sends what it
    held in a burst (at most 5 blocks a call: the input keeps the last 5)."""

    def __init__(self, pub, rate=1000.0, block=5, channels=3):
        self.pub, self.rate, self.block, self.channels = pub, rate, block, channels
        self.start, self.sent = time.monotonic(), 0
        self.x = real_emg()

    def __call__(self):
        elapsed = time.monotonic() - self.start
        if elapsed % 0.3 < 0.015:
            return
        due = int(elapsed * self.rate / self.block) - self.sent
        for _ in range(max(0, min(due, 5))):
            i = (self.sent * self.block) % (len(self.x) - self.block)
            b = np.zeros((self.block, self.channels))
            b[:, : min(3, self.channels)] = self.x[i : i + self.block, : min(3, self.channels)]
            self.pub.publish(block_msg(b))
            self.sent += 1


def test_an_exact_rate_source_with_stalls_and_bursts_is_on_rate(ros):
    """Receive-stamped 5-sample blocks at exactly 1000 samples/s, stalled and made up by bursts:
    the sample clock is on rate, with no gaps (the transport delayed the blocks, lost nothing).
    Read once the rate's window is full (RATE_WINDOW_S of blocks): over its first second alone, the
    receive times of a loaded machine can put the measured rate 1 % off."""
    path, _ = params(ros.tmp_path, diagnostics_period=0.5)
    ros.start_node(path, command=EMG_NODE)
    d = Driver(ros)
    d.wait_connected()
    send = Paced(d.pub)
    s = d.wait_status(
        "sample clock",
        DiagnosticStatus.OK,
        timeout_s=40,
        each=send,
        where=lambda s: time.monotonic() - send.start > RATE_WINDOW_S + 1 and float(values(s)["measured_rate_hz"]) > 0,
    )
    assert abs(float(values(s)["measured_rate_hz"]) / 1000.0 - 1) < 5e-3, values(s)
    assert s.message == "on rate"


def test_a_wrong_layout_is_said_as_it_is_logged_once_and_every_status_returns_to_ok(ros):
    """Blocks of 4 channels for 3: 'EMG arriving but rejected' with what came and what was expected,
    logged once; no EMG at all: the stale ERROR; good blocks: every status back to OK. Excitation
    is never stamped 0."""
    path, _ = params(ros.tmp_path, diagnostics_period=0.2)
    ros.start_node(path, command=EMG_NODE)
    d = Driver(ros)
    d.wait_connected()
    assert d.wait_status("input", DiagnosticStatus.ERROR).message.startswith("no EMG for more than input_timeout")
    wrong = Paced(d.pub, channels=4)
    s = d.wait_status("input", DiagnosticStatus.ERROR, each=wrong, where=lambda s: "arriving" in s.message)
    assert s.message.startswith("EMG arriving but rejected: ")
    assert "blocks of 4 channels, expected 3 (channel_names)" in s.message
    assert int(values(s)["total_wrong_layout"]) > 0
    ros.spin_for(1.0, wrong)  # five more periods of rejected blocks
    assert "arriving but rejected" in d.status("input").message
    log = ros.node_log()
    assert log.count("EMG messages rejected (wrong_layout)") == 1, log
    assert "blocks of 4 channels, expected 3 (channel_names)" in log
    s = d.wait_status("input", DiagnosticStatus.ERROR, where=lambda s: s.message.startswith("no EMG"))
    good = Paced(d.pub)
    for name in ("input", "muscles", "channels", "sample clock", "recording"):
        assert d.wait_status(name, DiagnosticStatus.OK, each=good).level == DiagnosticStatus.OK
    assert d.status("input").message == "EMG fresh"
    assert all(m.header.stamp.sec > 0 for m in d.out), "an excitation stamped 0"
