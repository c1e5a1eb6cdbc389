"""Benchmark of muscle_node at 1 kHz: N muscles of model 3b, inputs from another process at 1 kHz,
against its floor in the same run; recording on; both inputs flooded.

Three processes: the node (its console entry point), an input publisher, and this one, which
subscribes to the outputs. Each run alternates the node with its floor (bench/floor_node.py: a
minimal rclpy node with the node's topics, QoS, message sizes and executor but no model:
pre-encoded messages, stamps patched per tick), --repeats times, and reports each figure of the
node beside the floor's (the machine is shared and noisy: compare the two, not absolute times). Reported per N: achieved
rate, tick interval p50/p99/max (from the
outputs' stamps, the node's clock), overruns (the node's diagnostics), node CPU (% of one core,
psutil), node RSS, and input-to-output latency p50/p99: from the stamp of the musculotendon_state
message a tick used to this process receiving that tick's muscle_state. Which message a tick used
is exact: a probe muscle (model 1a) gets L^MT = 1 + k 1e-6 m in message k, and 1a reports
L^M = L^MT (its L_s is 0).

Each repeat runs, alternating: per N the node then its floor; then the node at the first N with
recording on (every topic, zstd; its CPU is compared with the node without recording of the same
repeat, and the largest gap between two tendon_force messages received here is reported, with
the periods in which the node's timing status was WARN, beside the same node without); then
the flood: both inputs published at --flood-rate for --flood-seconds (ticks per second, counted
from the muscle_state messages received). The tables give the median over the repeats, with the
load average before and after.

    python bench/bench_node.py [--muscles 18,100] [--duration 15] [--repeats 3] [--quick] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_core import cpu_model  # noqa: E402  (bench/ is the script's directory)

REPO = Path(__file__).resolve().parent.parent
PROBE = "probe"
PUBLISHER = r'''
import sys, time, rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
names = sys.argv[1].split(","); rate = float(sys.argv[2]); duration = float(sys.argv[3])
lmt = [float(x) for x in sys.argv[4].split(",")]
rclpy.init(); node = Node("bench_inputs")
pu = node.create_publisher(JointState, "excitation", 10)
pl = node.create_publisher(JointState, "musculotendon_state", 10)
while pu.get_subscription_count() == 0 or pl.get_subscription_count() == 0:
    rclpy.spin_once(node, timeout_sec=0.01)
print("connected", flush=True)
u = JointState(name=names, position=[0.5] * len(names))
l = JointState(name=names, position=list(lmt), velocity=[0.0] * len(names))
period, k, t0 = 1.0 / rate, 0, time.monotonic()
stamps = []
while time.monotonic() - t0 < duration:
    k += 1
    ns = time.time_ns()
    for m in (u, l):
        m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    l.position[0] = 1.0 + k * 1e-6
    pu.publish(u)
    pl.publish(l)
    stamps.append(ns)
    time.sleep(max(0.0, t0 + k * period - time.monotonic()))  # sleep, not spin: the node needs the cores
print(" ".join(map(str, stamps)), flush=True)
'''


def muscles(n: int, seed: int = 0) -> dict:
    """N model-3b muscles with spread parameters, plus the 1a probe (first)."""
    rng = np.random.default_rng(seed)
    out = {PROBE: {"model": "1a", "max_isometric_force": 1.0}}
    for i in range(n):
        out[f"m{i:04d}"] = {
            "model": "3b",
            "max_isometric_force": float(rng.uniform(500, 4000)),
            "optimal_fiber_length": float(rng.uniform(0.04, 0.12)),
            "tendon_slack_length": float(rng.uniform(0.05, 0.3)),
            "pennation_angle_at_optimal": float(rng.uniform(0.0, 0.4)),
        }
    return out


def lengths(ms: dict) -> list:
    """The inputs' L^MT [m] of muscles(): the probe's 1 m (its first message's is 1 + 1e-6), each
    3b muscle's L_s stretched 2 % plus L_o."""
    return [1.0] + [m["tendon_slack_length"] * 1.02 + m["optimal_fiber_length"] for m in list(ms.values())[1:]]


def start(cmd, env, **kw):
    return subprocess.Popen(["timeout", "-k", "5", "900", *cmd], env=env, **kw)


def run(
    n: int,
    duration: float,
    rate: float = 1000.0,
    publish_details: bool = True,
    floor: bool = False,
    record: bool = False,
    input_rate: float | None = None,
) -> dict:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    domain = 150 + n % 50  # outside the tests' 1-100
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    ms = muscles(n)
    names = list(ms)
    lmt = lengths(ms)
    tmp = Path(tempfile.mkdtemp())
    params = tmp / "params.yaml"
    node_params = {
        "rate_hz": rate,
        "publish_details": publish_details,
        "input_timeout": 1.0,
        "muscle_names": names,
        "muscles": ms,
    }
    if record:
        node_params["record"] = {"root": str(tmp), "path": str(tmp / "bag"), "compression": "zstd"}
    params.write_text(yaml.safe_dump({"muscle_node": {"ros__parameters": node_params}}))
    exe = Path(sys.executable).parent / "muscle_node"
    node_cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "muscle_ros.nodes.muscle_node_main"]
    if floor:
        node = start(
            [sys.executable, str(REPO / "bench" / "floor_node.py"), str(params)],
            env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.STDOUT,
        )
    else:
        node = start(
            [*node_cmd, "--ros-args", "--params-file", str(params)],
            env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.STDOUT,
        )
    rclpy.init(domain_id=domain)
    me = Node("bench_listener")
    received, diag, forces = [], [], []
    me.create_subscription(JointState, "muscle_state", lambda m: received.append((time.time_ns(), m)), 1000)
    me.create_subscription(JointState, "tendon_force", lambda m: forces.append(time.time_ns()), 1000, raw=True)
    me.create_subscription(DiagnosticArray, "/diagnostics", diag.append, 10)
    pub = None
    try:
        deadline = time.monotonic() + 60
        while me.count_publishers("muscle_state") == 0 and time.monotonic() < deadline:
            rclpy.spin_once(me, timeout_sec=0.05)
        pub = start(
            [
                sys.executable,
                "-c",
                PUBLISHER,
                ",".join(names),
                str(input_rate or rate),
                str(duration),
                ",".join(map(str, lmt)),
            ],
            env,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert pub.stdout.readline().strip() == "connected"
        proc = psutil.Process(node.pid)
        children = proc.children(recursive=True)
        target = children[0] if children else proc  # `timeout` runs the node as its child
        rss0 = target.memory_info().rss
        cpu0, wall0 = target.cpu_times(), time.monotonic()
        first, first_force = len(received), len(forces)
        rss_max = rss0
        end = time.monotonic() + duration
        while time.monotonic() < end:
            rclpy.spin_once(me, timeout_sec=0.005)
            rss_max = max(rss_max, target.memory_info().rss) if len(received) % 500 == 0 else rss_max
        cpu1, wall1 = target.cpu_times(), time.monotonic()
        rss1 = target.memory_info().rss
        stamps_in = [int(x) for x in pub.stdout.readline().split()]
        window = received[first:]
        force_times = np.array(forces[first_force:], np.int64)
    finally:
        for p in (pub, node):
            if p is not None and p.poll() is None:
                p.terminate()
                p.wait(timeout=20)
        me.destroy_node()
        rclpy.shutdown()
    tick_stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in window])
    intervals = np.diff(tick_stamps) * 1e-6  # [ms]
    latencies = []
    for t_recv, m in window:
        k = int(round((m.position[0] - 1.0) * 1e6))
        if 1 <= k <= len(stamps_in):
            latencies.append((t_recv - stamps_in[k - 1]) * 1e-6)
    overruns = [
        int(kv.value)
        for msg in diag
        for s in msg.status
        if s.name == "muscle_node: timing"
        for kv in s.values
        if kv.key == "overruns_total"
    ]
    timing = [s for msg in diag for s in msg.status if s.name == "muscle_node: timing"]
    cpu = (cpu1.user + cpu1.system - cpu0.user - cpu0.system) / (wall1 - wall0) * 100
    lat = np.array(latencies)
    return {
        "process": "floor" if floor else "muscle_node",
        "recording": record,
        "input_rate_hz": len(stamps_in) / duration,
        "muscles": n,
        "rate_hz": rate,
        "duration_s": duration,
        "publish_details": publish_details,
        "ticks_received": len(window),
        "achieved_rate_hz": len(window) / duration,
        "interval_p50_ms": float(np.percentile(intervals, 50)),
        "interval_p99_ms": float(np.percentile(intervals, 99)),
        "interval_max_ms": float(intervals.max()),
        "late_ticks": int(np.count_nonzero(intervals > 1.5e3 / rate)),
        "tendon_force_gap_max_ms": float(np.diff(force_times).max() * 1e-6) if force_times.size > 1 else None,
        "overruns_total": overruns[-1] if overruns else None,
        "timing_periods": len(timing) if not floor else None,
        "timing_warn_periods": sum(s.level == DiagnosticStatus.WARN for s in timing) if not floor else None,
        "node_cpu_percent": cpu,
        "latency_p50_ms": float(np.percentile(lat, 50)) if lat.size else None,
        "latency_p99_ms": float(np.percentile(lat, 99)) if lat.size else None,
        "rss_start_mb": rss0 / 2**20,
        "rss_max_mb": rss_max / 2**20,
        "rss_end_mb": rss1 / 2**20,
    }


def table(rows) -> str:
    head = (
        "| N | process | details | inputs [Hz] | achieved [Hz] | interval p50 / p99 / max [ms] | "
        "ticks > 1.5 periods apart | overruns | CPU [% of a core] | latency p50 / p99 [ms] | "
        "largest tendon_force gap [ms] | RSS start / max / end [MB] |"
    )
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        lat = "-" if r["latency_p50_ms"] is None else f"{r['latency_p50_ms']:.3f} / {r['latency_p99_ms']:.3f}"
        gap = "-" if r["tendon_force_gap_max_ms"] is None else f"{r['tendon_force_gap_max_ms']:.2f}"
        process = r["process"] + (", recording" if r["recording"] else "")
        lines.append(
            f"| {r['muscles']} | {process} | {r['publish_details']} | {r['input_rate_hz']:.0f} | "
            f"{r['achieved_rate_hz']:.1f} | "
            f"{r['interval_p50_ms']:.3f} / {r['interval_p99_ms']:.3f} / {r['interval_max_ms']:.2f} | "
            f"{r['late_ticks']} | "
            f"{r['overruns_total']} | {r['node_cpu_percent']:.1f} | {lat} | {gap} | "
            f"{r['rss_start_mb']:.0f} / {r['rss_max_mb']:.0f} / {r['rss_end_mb']:.0f} |"
        )
    return "\n".join(lines)


FIGURES = (  # (key, label, format) of the summary table, medians over the repeats
    ("node_cpu_percent", "CPU [% of a core]", "{:.1f}"),
    ("late_ticks", "ticks > 1.5 periods apart", "{:.0f}"),
    ("latency_p50_ms", "latency p50 [ms]", "{:.3f}"),
    ("latency_p99_ms", "latency p99 [ms]", "{:.3f}"),
    ("achieved_rate_hz", "achieved rate [Hz]", "{:.1f}"),
)


def _median(rows, key):
    values = [r[key] for r in rows if r.get(key) is not None]
    return float(np.median(values)) if values else None


def _warns(rows) -> str:
    """'W of P': the timing status's WARN periods and all its periods, summed over the runs."""
    return f"{sum(r['timing_warn_periods'] for r in rows)} of {sum(r['timing_periods'] for r in rows)}"


def summary(rows, records, floods, duration) -> str:
    """The median tables: node vs floor per N, recording on, the flood."""
    out = [
        f"muscle_node vs its floor, median of {max(1, len(rows) // 2 // len({r['muscles'] for r in rows}))} "
        f"alternating pairs, {duration:g} s each, inputs at 1 kHz:",
        "",
        "| N | figure | muscle_node | floor | node - floor | node / floor |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for n in sorted({r["muscles"] for r in rows}):
        node = [r for r in rows if r["muscles"] == n and r["process"] == "muscle_node"]
        floor = [r for r in rows if r["muscles"] == n and r["process"] == "floor"]
        for key, label, fmt in FIGURES:
            a, b = _median(node, key), _median(floor, key)
            if a is None or b is None:
                continue
            ratio = f"{a / b:.2f}" if b else "-"
            out.append(f"| {n} | {label} | {fmt.format(a)} | {fmt.format(b)} | {a - b:+.3g} | {ratio} |")
    if records:
        n = records[0]["muscles"]
        plain = [r for r in rows if r["muscles"] == n and r["process"] == "muscle_node"]
        over = [rec["node_cpu_percent"] - p["node_cpu_percent"] for rec, p in zip(records, plain)]
        out += [
            "",
            f"Recording on (N = {n}, every topic, zstd), median of {len(records)}:",
            "",
            "| figure | recording on | same node without |",
            "|---|---:|---:|",
            f"| CPU [% of a core] | {_median(records, 'node_cpu_percent'):.1f} | "
            f"{_median(plain, 'node_cpu_percent'):.1f} |",
            f"| CPU over the node without [points] | {float(np.median(over)):+.1f} | - |",
            f"| largest gap between two tendon_force [ms] | {_median(records, 'tendon_force_gap_max_ms'):.2f} | "
            f"{_median(plain, 'tendon_force_gap_max_ms'):.2f} |",
            f"| ticks > 1.5 periods apart | {_median(records, 'late_ticks'):.0f} | "
            f"{_median(plain, 'late_ticks'):.0f} |",
            f"| timing status WARN, periods of the run (all runs) | {_warns(records)} | {_warns(plain)} |",
        ]
    if floods:
        out += [
            "",
            f"Both inputs flooded (N = {floods[0]['muscles']}, {floods[0]['duration_s']:g} s), "
            f"median of {len(floods)}:",
            "",
            "| figure | value |",
            "|---|---:|",
            f"| inputs published per topic [Hz] | {_median(floods, 'input_rate_hz'):.0f} |",
            f"| ticks per second | {_median(floods, 'achieved_rate_hz'):.1f} |",
            f"| largest gap between two tendon_force [ms] | {_median(floods, 'tendon_force_gap_max_ms'):.2f} |",
            f"| CPU [% of a core] | {_median(floods, 'node_cpu_percent'):.1f} |",
        ]
    return "\n".join(out)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--muscles", default="18,100")
    parser.add_argument("--duration", type=float, default=15.0, help="measured seconds per run")
    parser.add_argument("--repeats", type=int, default=3, help="node/floor pairs per N, alternating")
    parser.add_argument("--no-details", action="store_true", help="publish_details: false")
    parser.add_argument("--no-record", action="store_true", help="without the recording-on runs")
    parser.add_argument("--flood-rate", type=float, default=10000.0, help="[Hz] per input topic (0: no flood runs)")
    parser.add_argument("--flood-seconds", type=float, default=5.0)
    parser.add_argument("--quick", action="store_true", help="10 muscles, 3 s, one pair, no recording or flood")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    sizes = [10] if args.quick else [int(x) for x in args.muscles.split(",")]
    duration = 3.0 if args.quick else args.duration
    repeats = 1 if args.quick else args.repeats
    details = not args.no_details
    load_before = os.getloadavg()
    rows, records, floods = [], [], []
    for _ in range(repeats):
        for n in sizes:
            for floor in (False, True):
                rows.append(run(n, duration, publish_details=details, floor=floor))
        if not (args.quick or args.no_record):
            records.append(run(sizes[0], duration, publish_details=details, record=True))
        if not args.quick and args.flood_rate > 0:
            floods.append(run(sizes[0], args.flood_seconds, publish_details=details, input_rate=args.flood_rate))
    load_after = os.getloadavg()
    cmd = "python bench/bench_node.py " + " ".join(argv if argv is not None else sys.argv[1:])
    load = " / ".join(f"{x:.2f}" for x in load_before) + " before, " + " / ".join(f"{x:.2f}" for x in load_after)
    print(
        f"Reproduce: `{cmd}`  |  CPU: {cpu_model()}, {os.cpu_count()} cores  |  "
        f"load average (1/5/15 min): {load} after\n"
    )
    print(summary(rows, records, floods, duration))
    print("\nEvery run:\n")
    print(table(rows + records + floods))
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "command": cmd,
                    "cpu": cpu_model(),
                    "load_average": {"before": load_before, "after": load_after},
                    "node": rows,
                    "recording": records,
                    "flood": floods,
                },
                indent=2,
            )
        )


if __name__ == "__main__":
    main()
