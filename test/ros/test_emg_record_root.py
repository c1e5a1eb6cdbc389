"""emg_node's recordings confined to record.root as muscle_node's (runtime/record_root.py): every
escape refused at start with its reason and nothing created outside; a relative path records
under the root ($MUSCLE_ROS_RECORD_ROOT by default) and replays bit for bit; both parameters are
read-only."""

import numpy as np
import pytest
import yaml
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from ros_harness import node_command
from std_msgs.msg import Float32MultiArray, MultiArrayDimension

from muscle_ros.bag.reader import BagReader
from muscle_ros.tools.emg_replay import recorded_parameters, replay

EMG_NODE = node_command("emg_node", "muscle_ros.nodes.emg_node")
ESCAPES = {  # record.path: the reason given
    "../outside/bag": "'..' is not allowed",
    "OUTSIDE/bag": "an absolute path outside record.root",
    "link/bag": "a symbolic link leads out of record.root",
    "dangling": "a symbolic link leads out of record.root",
    "ROOT": "record.root itself",
}


def _world(ros):
    root, outside = ros.tmp_path / "root", ros.tmp_path / "outside"
    root.mkdir(), outside.mkdir()
    (root / "link").symlink_to(outside)
    (root / "dangling").symlink_to(outside / "not_yet")
    return root, outside


def _params(ros, **record):
    p = {
        "rate_hz": 200.0,
        "input_timeout": 0.3,
        "diagnostics_period": 0.2,
        "channel_names": ["a", "b"],
        "muscle_names": ["m"],
        "muscles": {"m": {"emg_channels": ["a", "b"]}},
        "record": record,
    }
    path = ros.tmp_path / "emg.yaml"
    path.write_text(yaml.safe_dump({"emg_node": {"ros__parameters": p}}))
    return path


@pytest.mark.parametrize("template", ESCAPES)
def test_emg_node_refuses_to_start_recording_outside_the_root(ros, template):
    root, outside = _world(ros)
    path = template.replace("OUTSIDE", str(outside)).replace("ROOT", str(root))
    proc = ros.start_node(_params(ros, root=str(root), path=path), command=EMG_NODE)
    ros.spin_until(lambda: proc.poll() is not None, what="emg_node to refuse its parameters")
    assert proc.returncode == 2
    log = ros.node_log()
    assert ESCAPES[template] in log and "invalid parameters" in log and repr(path) in log
    assert list(outside.iterdir()) == []


def _run_and_stop(ros, proc, blocks=60):
    pub = ros.node.create_publisher(Float32MultiArray, "emg", 10)
    ros.spin_until(lambda: pub.get_subscription_count() > 0, what="emg_node's subscription")
    x = np.random.default_rng(0).normal(size=(blocks * 5, 2)).astype(np.float32)
    for i in range(blocks):
        m = Float32MultiArray(data=x[5 * i : 5 * i + 5].ravel().tolist())
        m.layout.dim = [MultiArrayDimension(size=5, stride=10), MultiArrayDimension(size=2, stride=2)]
        pub.publish(m)
        ros.spin_for(0.005)
    proc.terminate()
    assert proc.wait(timeout=30) == 0


def test_a_relative_path_records_under_the_root_and_replays(ros):
    root, outside = _world(ros)
    proc = ros.start_node(_params(ros, root=str(root), path="lab/run"), command=EMG_NODE)
    _run_and_stop(ros, proc)
    assert (root / "lab" / "run" / "metadata.yaml").is_file() and list(outside.iterdir()) == []
    r = replay(root / "lab" / "run")
    assert len(r.tick_ns) > 10 and r.mismatches == 0


def test_the_default_root_is_muscle_nodes_and_both_parameters_are_read_only(ros):
    """No record.root: $MUSCLE_ROS_RECORD_ROOT (the test's tmp_path), as for muscle_node."""
    proc = ros.start_node(_params(ros, path="bag"), command=EMG_NODE)
    client = AsyncParameterClient(ros.node, "emg_node")
    assert client.wait_for_services(10.0)
    for name, value in (("record.path", "elsewhere"), ("record.root", "/tmp")):
        # a service can see its client before it can answer it (Fast DDS drops the response, "failed
        # to send response (timeout)"): the refused change, which changes nothing, asked until answered
        for attempt in range(5):
            fut = client.set_parameters([Parameter(name, value=value)])
            try:
                ros.spin_until(fut.done, timeout_s=4.0, what="set_parameters")
                break
            except AssertionError:
                if attempt == 4:
                    raise
        result = fut.result().results[0]
        assert not result.successful and "read-only" in result.reason
    _run_and_stop(ros, proc)
    assert (ros.tmp_path / "bag" / "metadata.yaml").is_file()
    with BagReader(ros.tmp_path / "bag") as reader:
        assert recorded_parameters(reader)[0]["record"]["root"] == str(ros.tmp_path)
