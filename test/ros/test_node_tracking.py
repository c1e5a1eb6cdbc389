"""muscle_node in hybrid mode (mode: hybrid, geometry.file set): joint_states, excitation and
reference_torque in; excitation_used and torque_residual out, the tracking status in the
diagnostics; a stale reference gives ERROR and the open-loop fallback (tracked muscles at their
excitation, predicted ones at 0); the recording replays bit for bit; a tracking mode without a
geometry is refused at start."""

import signal
import time
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from ros_harness import STARTUP_S, latest_status, write_params
from sensor_msgs.msg import JointState

from muscle_ros.bag.reader import BagReader
from muscle_ros.tools import replay

ROOT = Path(__file__).resolve().parents[2]
GEOMETRY = ROOT / "config" / "geometry" / "gait10dof18musc.npz"
EVERY = yaml.safe_load((ROOT / "config" / "lower_limb.yaml").read_text())["/**"]["ros__parameters"]["muscles"]
NAMES = ["hamstrings_r", "glut_max_r", "iliopsoas_r", "rect_fem_r", "vasti_r", "gastroc_r", "soleus_r", "tib_ant_r"]
PREDICTED = ["glut_max_r", "iliopsoas_r"]
TRACKED = [m for m in NAMES if m not in PREDICTED]
COORDINATES = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
EXCITATION = 0.3


def test_hybrid_node_tracks_falls_back_on_a_stale_reference_and_replays(ros, capsys):
    bag = ros.tmp_path / "hybrid"
    params = write_params(
        ros.tmp_path / "p.yaml",
        {m: EVERY[m] for m in NAMES},
        input_timeout=0.2,
        diagnostics_period=0.2,
        mode="hybrid",
        tracking={"beta": 100.0, "predicted_muscles": PREDICTED},
        record={"path": str(bag)},
        geometry={"file": str(GEOMETRY)},
    )
    proc = ros.start_node(params)
    n = ros.node
    pubs = {t: n.create_publisher(JointState, t, 10) for t in ("joint_states", "excitation", "reference_torque")}
    got = {t: [] for t in ("excitation_used", "torque_residual")}
    for topic, store in got.items():
        n.create_subscription(JointState, topic, store.append, 1000)
    diagnostics = []
    n.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    ros.spin_until(
        lambda: all(p.get_subscription_count() > 0 for p in pubs.values()) and got["torque_residual"],
        timeout_s=STARTUP_S,
        what="the node's tracking topics",
    )

    def send(reference=True):
        pubs["joint_states"].publish(JointState(name=COORDINATES, position=[0.3, -0.6, 0.1], velocity=[0.0] * 3))
        pubs["excitation"].publish(JointState(name=TRACKED, position=[EXCITATION] * len(TRACKED)))
        if reference:
            pubs["reference_torque"].publish(JointState(name=COORDINATES, effort=[20.0, -10.0, -15.0]))

    def until(level, reference):
        """Send the inputs until the tracking status reports `level`, then for one more period."""
        deadline = time.monotonic() + 30.0
        while (s := latest_status(diagnostics, "tracking")) is None or s.level != level:
            assert time.monotonic() < deadline, f"tracking status {s and (s.level, s.message)}, expected {level}"
            ros.spin_for(0.05, lambda: send(reference))
        ros.spin_for(0.3, lambda: send(reference))
        status = latest_status(diagnostics, "tracking")
        assert status.level == level, status.message
        return status

    status = until(DiagnosticStatus.OK, reference=True)
    values = {kv.key: kv.value for kv in status.values}
    assert values["mode"] == "hybrid" and int(values["solved_ticks"]) > 0 and values["fallback_ticks"] == "0"
    used = got["excitation_used"][-1]
    residual = got["torque_residual"][-1]
    assert list(used.name) == NAMES and list(residual.name)[:3] == COORDINATES
    u = np.array(used.position)
    assert np.all((u >= 0) & (u <= 1)) and np.all(np.isfinite(residual.effort))
    assert u[NAMES.index("iliopsoas_r")] > 0.01  # predicted: solved for the hip flexion moment

    status = until(DiagnosticStatus.ERROR, reference=False)  # the reference stops: older than input_timeout
    assert "reference_torque" in status.message

    def fallback():  # the last excitation_used received: tracked muscles at their excitation, predicted at 0
        u = dict(zip(got["excitation_used"][-1].name, got["excitation_used"][-1].position))
        return all(u[m] == EXCITATION for m in TRACKED) and all(u[m] == 0.0 for m in PREDICTED)

    ros.spin_until(lambda: send(reference=False) or fallback(), what="the open-loop fallback")  # the test's backlog
    ros.spin_for(0.3, lambda: send(reference=False))
    assert fallback()

    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 0, ros.node_log(0)
    with BagReader(bag) as r:
        counts = {t.name: t.message_count for t in r.topics.values()}
    assert counts["/reference_torque"] > 100 and counts["/torque_residual"] == counts["/tendon_force"] > 100
    assert replay.main([str(bag), "--verify"]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "verify: OK" in out and "max relative error 0 " in out


def test_a_tracking_mode_needs_a_geometry(ros):
    params = write_params(ros.tmp_path / "p.yaml", {m: EVERY[m] for m in NAMES[:2]}, mode="static_optimization")
    proc = ros.start_node(params)
    assert proc.wait(timeout=60) != 0
    assert "needs geometry.file" in ros.node_log(0)
