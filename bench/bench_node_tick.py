#!/usr/bin/env python3
"""muscle_node's tick in process, without ROS: what Python costs around the compiled call.

    python bench/bench_node_tick.py [--muscles 18,100] [--ticks 3000] [--repeats 7] [--json FILE]

NodeTick.step (runtime/node_tick.py: muscle_node's tick in muscle space, shared with the replay)
with the two input messages of one tick of bench/bench_node.py (its muscles: N of model 3b and
the 1a probe; an excitation and a musculotendon_state message, raw CDR), ticked at 1 kHz. Reported
per tick, best of --repeats runs of --ticks ticks: the whole step, its one compiled call
(compiled_tick.step: decode, input rules, model, output encoding; timed around the call) and what
is left (the Python that builds its arguments and hands back the messages), and the model step
alone (kernel.step on the same state) for scale. Caches are warm here: in the running node, with
the middleware and other processes on the same cores, the same work takes about twice as long
(bench_node.py measures that). A script: asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from bench_node import lengths, muscles  # noqa: E402  (bench/ is the script's directory)

from muscle_ros.bag import cdr  # noqa: E402
from muscle_ros.core import kernel  # noqa: E402
from muscle_ros.core.params import validate_muscle  # noqa: E402
from muscle_ros.runtime import compiled_tick  # noqa: E402
from muscle_ros.runtime.engine import Engine  # noqa: E402
from muscle_ros.runtime.node_parameters import NODE_PARAMETERS  # noqa: E402
from muscle_ros.runtime.node_tick import NodeTick  # noqa: E402


class _TimedCall:
    """compiled_tick.step with the time spent in it summed [ns]."""

    def __init__(self, function):
        self.function, self.ns = function, 0

    def __call__(self, *args):
        start = time.perf_counter_ns()
        result = self.function(*args)
        self.ns += time.perf_counter_ns() - start
        return result


def measure(n: int, ticks: int, repeats: int) -> dict:
    given = muscles(n)
    names = list(given)
    settings = {name: default for name, (default, _, _) in NODE_PARAMETERS.items()}
    settings.update(rate_hz=1000.0, input_timeout=1.0)
    engine = Engine.from_settings({m: validate_muscle(m, p) for m, p in given.items()}, settings)
    node_tick = NodeTick(engine, settings)
    lmt = lengths(given)
    drive = cdr.encode_joint_state(0, 1, "", names, [0.5] * len(names), [], [])
    lengths_message = cdr.encode_joint_state(0, 1, "", names, lmt, [0.0] * len(names), [])
    now = [1_000_000_000]

    def tick():
        now[0] += 1_000_000
        items = [(settings["input_mode"], drive, now[0] - 1000), ("musculotendon_state", lengths_message, now[0] - 900)]
        node_tick.step(items, now[0])

    timed = _TimedCall(compiled_tick.step)
    compiled_tick.step = timed
    try:
        best_step, best_call = np.inf, np.inf
        for _ in range(ticks):  # warm
            tick()
        for _ in range(repeats):
            timed.ns = 0
            start = time.perf_counter_ns()
            for _ in range(ticks):
                tick()
            total = (time.perf_counter_ns() - start) / ticks
            if total < best_step:
                best_step, best_call = total, timed.ns / ticks
    finally:
        compiled_tick.step = timed.function
    P, S, _, max_step, excitation, last = engine.bank.tick_arguments()
    drive_now, lmt_now, vmt_now = np.full(len(names), 0.5), np.array(lmt), np.zeros(len(names))
    out, flags = np.empty_like(last), np.empty(len(names), np.uint8)
    best_kernel = np.inf
    for _ in range(repeats):
        start = time.perf_counter_ns()
        for _ in range(ticks):
            kernel.step(P, S, drive_now, lmt_now, vmt_now, 1e-3, max_step, excitation, out, flags, last)
        best_kernel = min(best_kernel, (time.perf_counter_ns() - start) / ticks)
    return {
        "muscles": n,
        "step_us": best_step / 1e3,
        "compiled_call_us": best_call / 1e3,
        "python_us": (best_step - best_call) / 1e3,
        "kernel_us": best_kernel / 1e3,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--muscles", default="18,100", help="model-3b muscles (plus the 1a probe)")
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    rows = [measure(int(n), args.ticks, args.repeats) for n in args.muscles.split(",")]
    command = "python bench/bench_node_tick.py" + (f" --muscles {args.muscles}" if args.muscles != "18,100" else "")
    print(f"Reproduce: `{command}`  (best of {args.repeats} runs of {args.ticks} ticks, caches warm)\n")
    print("| N | NodeTick.step [µs] | its compiled call [µs] | Python around it [µs] | kernel.step alone [µs] |")
    print("|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['muscles']} | {r['step_us']:.1f} | {r['compiled_call_us']:.1f} | {r['python_us']:.1f} "
            f"| {r['kernel_us']:.1f} |"
        )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
