"""Test harness for tests that start ROS: an isolated domain per test, the node as a separate
process (its console entry point, as a user runs it), and discovery waited for, never slept."""

from __future__ import annotations

import fcntl
import itertools
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

_domains = itertools.count((os.getpid() * 7) % 100)
LOCK_DIR = Path(tempfile.gettempdir()) / "muscle_ros_test_domains"
# How long a node may take to connect: its first start after any change of the package compiles its
# code (numba's cache is keyed by the package's sources), tens of seconds on a slow machine.
STARTUP_S = 120.0


def claim_domain():
    """A ROS_DOMAIN_ID (1-100) that no other test on this machine holds (an flock'ed file per id,
    released when the returned file is closed), so concurrent test runs never share a graph."""
    LOCK_DIR.mkdir(exist_ok=True)
    for _ in range(1000):
        domain = 1 + next(_domains) % 100
        lock = open(LOCK_DIR / f"{domain}.lock", "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, lock
        except BlockingIOError:
            lock.close()
    raise RuntimeError("no free ROS domain id in 1-100")


def node_command(name: str = "muscle_node", module: str = "muscle_ros.nodes.muscle_node_main") -> list:
    """A node's console script next to this Python (pip install -e), else its module."""
    script = Path(sys.executable).parent / name
    return [str(script)] if script.exists() else [sys.executable, "-m", module]


def write_params(path: Path, muscles: dict, node_name: str = "muscle_node", **node_params) -> Path:
    doc = {node_name: {"ros__parameters": {**node_params, "muscle_names": list(muscles), "muscles": muscles}}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


class RosTest:
    """One test's ROS world: its domain, an rclpy context and node, and the node processes it started."""

    def __init__(self, tmp_path: Path):
        self.domain, self._domain_lock = claim_domain()
        self.tmp_path = tmp_path
        # record.root defaults to $MUSCLE_ROS_RECORD_ROOT: the nodes of a test record under its tmp_path
        self.env = {
            **os.environ,
            "ROS_DOMAIN_ID": str(self.domain),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
            "MUSCLE_ROS_RECORD_ROOT": str(tmp_path),
        }
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain)
        self.node = Node("test_driver", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.procs: list[subprocess.Popen] = []

    def start_node(
        self, params_file: Path, *ros_args: str, timeout_s: int = 300, node_args=(), command=None
    ) -> subprocess.Popen:
        """Start a node (muscle_node unless `command`, e.g. node_command("emg_node", "muscle_ros.nodes.emg_node"))."""
        cmd = [
            "timeout",
            "-k",
            "5",
            str(timeout_s),
            *(command or node_command()),
            *node_args,
            "--ros-args",
            "--params-file",
            str(params_file),
            *ros_args,
        ]
        log = open(self.tmp_path / f"node{len(self.procs)}.log", "w")
        proc = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT)
        self.procs.append(proc)
        return proc

    def node_log(self, i: int = 0) -> str:
        return (self.tmp_path / f"node{i}.log").read_text()

    def spin_until(self, predicate, timeout_s: float = 20.0, what: str = "condition"):
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if time.monotonic() > deadline:
                logs = "\n".join(self.node_log(i) for i in range(len(self.procs)))
                raise AssertionError(f"timed out after {timeout_s} s waiting for {what}; node log:\n{logs}")
            for p in self.procs:
                if p.poll() is not None and p.returncode not in (0, None):
                    raise AssertionError(f"node exited with {p.returncode}:\n{self.node_log(self.procs.index(p))}")
            self.executor.spin_once(timeout_sec=0.01)

    def spin_for(self, seconds: float, each=None):
        """Keep the graph running for `seconds` (calling `each()` every iteration, e.g. to publish)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if each is not None:
                each()
            self.executor.spin_once(timeout_sec=0.002)

    def close(self):
        for p in self.procs:
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
        self._domain_lock.close()


def latest_status(diagnostics, name: str):
    """The newest DiagnosticStatus 'muscle_node: <name>' among DiagnosticArray messages, or None."""
    for msg in reversed(diagnostics):
        for s in msg.status:
            if s.name == f"muscle_node: {name}":
                return s
    return None


class Driver:
    """Publishes inputs to the node under test and keeps what it publishes."""

    def __init__(self, ros, drive_topic="excitation"):
        self.ros = ros
        n = ros.node
        self.pub_drive = n.create_publisher(JointState, drive_topic, 10)
        self.pub_len = n.create_publisher(JointState, "musculotendon_state", 10)
        self.forces, self.states, self.diagnostics = [], [], []
        n.create_subscription(JointState, "tendon_force", self.forces.append, 100)
        n.create_subscription(JointState, "muscle_state", self.states.append, 100)
        n.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, 10)

    def wait_connected(self, ticking=True):
        """Until both inputs are matched and, for a ticking node, the first tendon_force has arrived
        (proving the output connection; a sim-time node without /clock does not tick)."""
        outputs = (
            (lambda: len(self.forces) > 0) if ticking else (lambda: self.ros.node.count_publishers("tendon_force") > 0)
        )
        self.ros.spin_until(
            lambda: (
                self.pub_drive.get_subscription_count() > 0 and self.pub_len.get_subscription_count() > 0 and outputs()
            ),
            timeout_s=STARTUP_S,
            what="the node's topics",
        )

    def send(self, names, drive=None, lmt=None, vmt=None):
        if drive is not None:
            self.pub_drive.publish(JointState(name=list(names), position=[float(x) for x in drive]))
        if lmt is not None:
            self.pub_len.publish(
                JointState(
                    name=list(names),
                    position=[float(x) for x in lmt],
                    velocity=[] if vmt is None else [float(x) for x in vmt],
                )
            )

    def run(self, seconds, names, drive, lmt, vmt=None):
        """Publish the same inputs for `seconds` (about 500 Hz) and return the last force message."""
        self.ros.spin_for(seconds, lambda: self.send(names, drive, lmt, vmt))
        return self.forces[-1]

    def wait_status(self, name, level, each=None, timeout_s=10.0):
        """Keep the graph running (calling `each`) until diagnostics `name` reports `level`."""
        deadline = time.monotonic() + timeout_s
        while (s := self.status(name)) is None or s.level != level:
            assert time.monotonic() < deadline, (
                f"diagnostics {name}: {s and (s.level, s.message)}, expected level {level}"
            )
            self.ros.spin_for(0.05, each)
        return s

    def status(self, name):
        return latest_status(self.diagnostics, name)
