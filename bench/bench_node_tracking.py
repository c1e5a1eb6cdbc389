#!/usr/bin/env python3
"""muscle_node in a tracking mode against the same node in open loop: CPU, rate and residual at 1 kHz.

    python bench/bench_node_tracking.py [--mode hybrid] [--one-tick-ahead] [--solve-every 1] [--duration 10]
                                        [--repeats 3]

The node (its console entry point) runs the 43 right-leg muscles of gait2392
(config/ceinms_gait2392_right_leg.yaml) in joint space over 5 DoFs
(config/geometry/ceinms_gait2392_right_leg.npz) at rate_hz 1000, publish_details on. Another
process publishes at 1 kHz the walk45 trial (test/data/ceinms/data/walk45, as
bench/bench_tracking_tick.py reads it, looped): joint_states (angles and velocities),
reference_torque (id.sto) and a constant excitation 0.1 of the 11 muscles with EMG (CEINMS-RT's
channel map), the others predicted. Runs alternate the node in --mode and in open_loop (same
inputs; open loop ignores the reference) --repeats times; each reports the node's CPU (% of one
core, psutil), the tendon_force messages received per second here, and, in the tracking mode,
the last tracking status (solved and fallen-back ticks, residual RMS). The table gives medians
over the repeats, and each pair's difference (tracking minus the open loop run after it) with
their median. A script: asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]

from bench_tracking_tick import GEOMETRY, PARAMS, trajectory  # noqa: E402

from muscle_ros.calibration.setup_file import DEFAULT  # noqa: E402
from muscle_ros.runtime.params_file import read_parameters  # noqa: E402

DOFS = ("hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r")
EXCITATION = 0.1
WARM_UP = 2.0  # [s] of inputs before the measured window: the first solves and the bank's start left out
DOMAIN = 210  # outside the tests' (1-100) and bench_node.py's (150-199)


def muscles():
    """(tracked, predicted) muscle names: those with EMG in CEINMS-RT's channel map, the others."""
    names = list(read_parameters(PARAMS).muscles)
    tracked = DEFAULT.muscles(names)
    return tracked, [m for m in names if m not in tracked]


def publish(duration: float) -> None:
    """The input process: walk45 at 1 kHz for `duration` [s], looped (sleeps between messages)."""
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    tracked, _ = muscles()
    _, q, qdot, tau = trajectory(DOFS, 10.0)
    rclpy.init()
    node = Node("bench_tracking_inputs")
    pubs = [node.create_publisher(JointState, t, 10) for t in ("joint_states", "excitation", "reference_torque")]
    while any(p.get_subscription_count() == 0 for p in pubs[:2]):  # open loop takes no reference
        rclpy.spin_once(node, timeout_sec=0.01)
    print("connected", flush=True)
    drive = JointState(name=tracked, position=[EXCITATION] * len(tracked))
    k, t0 = 0, time.monotonic()
    while time.monotonic() - t0 < duration:
        i = k % len(q)
        pubs[0].publish(JointState(name=list(DOFS), position=q[i].tolist(), velocity=qdot[i].tolist()))
        pubs[1].publish(drive)
        pubs[2].publish(JointState(name=list(DOFS), effort=tau[i].tolist()))
        k += 1
        time.sleep(max(0.0, t0 + k * 1e-3 - time.monotonic()))
    node.destroy_node()
    rclpy.shutdown()


def run(mode: str, duration: float, tmp: Path, one_tick_ahead: bool = False, solve_every: int = 1) -> dict:
    """One run of the node in `mode`: its CPU, the output rate and its last tracking status."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    _, predicted = muscles()
    overrides = tmp / f"{mode}.yaml"
    node_params = {
        "rate_hz": 1000.0,
        "publish_details": True,
        "input_timeout": 0.1,
        "mode": mode,
        "geometry": {"file": str(GEOMETRY)},
        "tracking": {"predicted_muscles": predicted, "one_tick_ahead": one_tick_ahead, "solve_every": solve_every},
    }
    overrides.write_text(yaml.safe_dump({"muscle_node": {"ros__parameters": node_params}}))
    env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    exe = Path(sys.executable).parent / "muscle_node"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "muscle_ros.nodes.muscle_node_main"]
    files = ["--params-file", str(PARAMS), "--params-file", str(overrides)]
    timeout = ["timeout", "-k", "5", str(int(duration) + 120)]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.STDOUT}
    node = subprocess.Popen([*timeout, *cmd, "--ros-args", *files], env=env, **quiet)
    inputs = None
    rclpy.init(domain_id=DOMAIN)
    me = Node("bench_tracking_listener")
    forces, tracking = [], []

    def on_diagnostics(msg):
        tracking.extend({kv.key: kv.value for kv in s.values} for s in msg.status if s.name.endswith(": tracking"))

    me.create_subscription(JointState, "tendon_force", lambda m: forces.append(time.monotonic()), 1000, raw=True)
    me.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 10)
    try:
        deadline = time.monotonic() + 120
        while me.count_publishers("tendon_force") == 0 and time.monotonic() < deadline:
            rclpy.spin_once(me, timeout_sec=0.05)
        script = [sys.executable, str(Path(__file__).resolve()), "--publish", str(WARM_UP + duration + 0.5)]
        inputs = subprocess.Popen([*timeout, *script], env=env, stdout=subprocess.PIPE, text=True)
        assert inputs.stdout.readline().strip() == "connected"
        end = time.monotonic() + WARM_UP
        while time.monotonic() < end:
            rclpy.spin_once(me, timeout_sec=0.005)
        proc = psutil.Process(node.pid)
        target = (proc.children(recursive=True) or [proc])[0]  # `timeout` runs the node as its child
        cpu0, wall0, first = target.cpu_times(), time.monotonic(), len(forces)
        tracking.clear()
        while time.monotonic() < wall0 + duration:
            rclpy.spin_once(me, timeout_sec=0.005)
        cpu1, wall1 = target.cpu_times(), time.monotonic()
        inputs.wait(timeout=30)  # its last messages sent, it ends by itself
    finally:
        for p in (inputs, node):
            if p is not None and p.poll() is None:
                p.terminate()
                p.wait(timeout=20)
        me.destroy_node()
        rclpy.shutdown()
    cpu = (cpu1.user + cpu1.system - cpu0.user - cpu0.system) / (wall1 - wall0) * 100
    out = {"mode": mode, "cpu_percent": cpu, "outputs_hz": (len(forces) - first) / (wall1 - wall0)}
    if tracking:
        last = tracking[-1]
        out.update({k: float(last[k]) for k in ("solved_ticks", "held_ticks", "fallback_ticks", "residual_rms")})
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mode", choices=("hybrid", "emg_assisted", "static_optimization"), default="hybrid")
    p.add_argument(
        "--one-tick-ahead",
        action="store_true",
        help="tracking.one_tick_ahead: solve past the activation dynamics",
    )
    p.add_argument("--solve-every", type=int, default=1, help="tracking.solve_every: solve one tick in this many")
    p.add_argument("--duration", type=float, default=10.0, help="measured seconds per run")
    p.add_argument("--repeats", type=int, default=3, help="tracking/open-loop pairs, alternating")
    p.add_argument("--publish", type=float, help=argparse.SUPPRESS)  # the input process
    args = p.parse_args(argv)
    if args.publish:
        publish(args.publish)
        return 0
    tracked, predicted = muscles()
    rows = {args.mode: [], "open_loop": []}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for mode in rows:
                rows[mode].append(run(mode, args.duration, Path(tmp), args.one_tick_ahead, args.solve_every))
    load_after = os.getloadavg()

    def median(mode, key):
        values = [r[key] for r in rows[mode] if key in r]
        return float(np.median(values)) if values else float("nan")

    print(
        f"{len(tracked) + len(predicted)} muscles ({len(tracked)} tracked, {len(predicted)} predicted) x "
        f"{len(DOFS)} DoFs at 1 kHz, median of {args.repeats} alternating pairs of {args.duration:g} s; "
        f"load average {load_before[0]:.2f} before, {load_after[0]:.2f} after\n"
    )
    print(
        f"| figure | {args.mode} | open_loop | difference | pairs' differences (median) |\n"
        "| --- | --- | --- | --- | --- |"
    )
    for key, label in (("cpu_percent", "CPU [% of a core]"), ("outputs_hz", "tendon_force received [Hz]")):
        a, b = median(args.mode, key), median("open_loop", key)
        pairs = [x[key] - y[key] for x, y in zip(rows[args.mode], rows["open_loop"])]
        each = ", ".join(f"{d:+.1f}" for d in pairs)
        print(f"| {label} | {a:.1f} | {b:.1f} | {a - b:+.1f} | {each} ({float(np.median(pairs)):+.1f}) |")
    print(
        f"\n{args.mode}, last status period: {median(args.mode, 'solved_ticks'):.0f} ticks solved, "
        f"{median(args.mode, 'held_ticks'):.0f} held, {median(args.mode, 'fallback_ticks'):.0f} fallen back, "
        f"residual RMS {median(args.mode, 'residual_rms'):.2f} N m"
    )
    print(
        f"reproduce: python bench/bench_node_tracking.py --mode {args.mode} "
        f"{'--one-tick-ahead ' if args.one_tick_ahead else ''}--solve-every {args.solve_every} "
        f"--duration {args.duration:g} "
        f"--repeats {args.repeats}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
