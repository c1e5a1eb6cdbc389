#!/usr/bin/env python3
"""Benchmark of the offline replay: a 60 s, 1 kHz, 100-muscle model-3b bag through muscle_replay.

    python bench/bench_replay.py [--quick] [--json FILE] [--seconds 60] [--muscles 100] [--keep DIR]

Writes, in a temporary directory, a bag as another tool would record it (BagWriter, no metadata):
excitation and musculotendon_state (lengths with velocities) of N random model-3b muscles
(bench_core.random_muscles, Anderson 2007 curves) at 1 kHz each, and the ROS params file, and the
same for 1 s. Then, in-process:

0. a replay of the 1 s bag, not timed: numba's cache filled (after a change to the sources, the
   first process compiles);
1. plain: `muscle_replay BAG --params-file PARAMS --output OUT` (fixed-rate ticks at 1 kHz, zstd
   output with the inputs and the six output topics) of the 1 s bag and of the long one; the
   difference is the replay without its start-up (imports done, compilation, opening files), and
   the real-time factor is (span - 1 s) / that difference;
2. --verify: that output (a muscle_node recording) replayed with --verify (compare only, nothing
   written), the same way;
3. timed: the plain replay with CPU-time timers wrapped around the leaves of the work, for the
   split of time per tick between reading the bag (parsing chunks; their reading, decompression and
   CRC run on a second thread, shown apart), the compiled run of a batch's inputs and ticks (input
   decoding and rules, the model), building and encoding the output messages, writing the output bag
   (a batch's records packed by one compiled call a chunk; each chunk joined, compressed, checked
   and written on a second thread, shown apart); "other" is the replay loop itself. A timer
   adds about 1 µs a call (a CPU clock read is a system call), so this run is longer than the plain one.

--quick: 2 s and 10 muscles (a smoke run). --json FILE writes the figures. A script, not a test: it
asserts nothing about timing. The goals: a real-time factor of at least 20, 30 with --verify.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import shlex
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parent)]

from bench_core import cpu_model, random_muscles  # noqa: E402  (after the path set-up)

from muscle_ros.bag import cdr, chunks  # noqa: E402
from muscle_ros.bag.chunk_writer import ChunkWriter  # noqa: E402
from muscle_ros.bag.reader import BagReader  # noqa: E402
from muscle_ros.bag.recording import params_yaml  # noqa: E402
from muscle_ros.bag.writer import BagWriter  # noqa: E402
from muscle_ros.runtime.engine import Engine  # noqa: E402
from muscle_ros.runtime.node_tick import NodeTick  # noqa: E402
from muscle_ros.tools import replay  # noqa: E402

RATE = 1000.0  # [Hz] of the inputs and of the replay's ticks
GOAL = 20.0  # real-time factor asked for
VERIFY_GOAL = 30.0  # the same with --verify


def make_bag(path: Path, params_path: Path, n: int, seconds: float) -> None:
    """The input bag (1 kHz excitation and musculotendon_state) and its params file."""
    rng = np.random.default_rng(0)
    muscles = random_muscles("3b", "anderson2007", n, rng)
    names = list(muscles)
    params_path.write_text(
        params_yaml(
            "muscle_node", {"rate_hz": RATE, "input_mode": "excitation", "muscle_names": names, "muscles": muscles}
        )
    )
    nominal = Engine(muscles).bank.nominal_length()
    lo = np.array([muscles[m]["optimal_fiber_length"] for m in names])
    f_l, ph_l, f_u, ph_u = (
        rng.uniform(0.5, 2.0, n),
        rng.uniform(0, 2 * np.pi, n),
        rng.uniform(0.3, 1.0, n),
        rng.uniform(0, 2 * np.pi, n),
    )
    t0 = 1_700_000_000 * 10**9
    with BagWriter(path) as w:
        w.add_topic("/excitation", "sensor_msgs/msg/JointState")
        w.add_topic("/musculotendon_state", "sensor_msgs/msg/JointState")
        for k in range(int(seconds * RATE)):
            t = k / RATE
            stamp = t0 + k * 1_000_000
            sec, nsec = divmod(stamp, 10**9)
            u = 0.5 + 0.4 * np.sin(2 * np.pi * f_u * t + ph_u)
            lmt = nominal + 0.05 * lo * np.sin(2 * np.pi * f_l * t + ph_l)
            vmt = 0.05 * lo * 2 * np.pi * f_l * np.cos(2 * np.pi * f_l * t + ph_l)
            w.write("/excitation", cdr.encode_joint_state(sec, nsec, "", names, u, [], []), stamp + 200_000)
            w.write("/musculotendon_state", cdr.encode_joint_state(sec, nsec, "", names, lmt, vmt, []), stamp + 300_000)


class Timers:
    """Wall-clock timers wrapped around functions (patched in place, restored on exit)."""

    def __init__(self):
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._patches = []

    def wrap(self, owner, attr: str, label: str) -> None:
        original = getattr(owner, attr)
        perf = time.thread_time  # CPU time of the calling thread: robust to a loaded machine

        def timed(*args, **kwargs):
            start = perf()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds[label] = self.seconds.get(label, 0.0) + perf() - start
                self.calls[label] = self.calls.get(label, 0) + 1

        self._patches.append((owner, attr, original))
        setattr(owner, attr, timed)

    def wrap_generator(self, owner, attr: str, label: str) -> None:
        """Time spent inside a generator method (its next() calls)."""
        original = getattr(owner, attr)
        perf = time.thread_time  # CPU time of the calling thread: robust to a loaded machine
        timers = self

        def timed(*args, **kwargs):
            iterator = original(*args, **kwargs)
            while True:
                start = perf()
                try:
                    item = next(iterator)
                except StopIteration:
                    return
                finally:
                    timers.seconds[label] = timers.seconds.get(label, 0.0) + perf() - start
                yield item

        self._patches.append((owner, attr, original))
        setattr(owner, attr, timed)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for owner, attr, original in reversed(self._patches):
            setattr(owner, attr, original)


def run_replay(*args) -> tuple[float, float, str]:
    """One in-process `muscle_replay ARGS`: (wall seconds, CPU seconds of the process, its stdout)."""
    stdout = io.StringIO()
    cpu = time.process_time()
    start = time.perf_counter()
    with contextlib.redirect_stdout(stdout):
        status = replay.main([str(a) for a in args])
    elapsed = time.perf_counter() - start
    cpu = time.process_time() - cpu
    if status != 0:
        raise SystemExit(f"muscle_replay failed with status {status}")
    return elapsed, cpu, stdout.getvalue().strip()


def replay_pair(work: Path, name: str, args_of) -> dict:
    """The replay of the 1 s bag and of the long one with the arguments args_of(bag, out): seconds of
    each, and the long one's minus the short one's (start-up excluded)."""
    short_s, short_cpu, _ = run_replay(*args_of(work / "input_1s", work / f"{name}_1s"))
    long_s, long_cpu, line = run_replay(*args_of(work / "input", work / f"{name}_out"))
    return {
        "short_s": short_s,
        "long_s": long_s,
        "net_s": long_s - short_s,
        "net_cpu_s": long_cpu - short_cpu,
        "line": line,
    }


def timed_parts(bag: Path, params: Path, out: Path) -> tuple[float, dict]:
    """The replay with timers around the leaves of its work: (CPU seconds of the main thread, {part: CPU
    seconds of the thread that ran it})."""
    with Timers() as timers:
        timers.wrap_generator(BagReader, "batches", "read bag (parse chunks; decompression is one chunk ahead)")
        timers.wrap(NodeTick, "run", "decode + apply inputs, model (NodeTick.run: one compiled call a batch)")
        timers.wrap(NodeTick, "encode_run", "build + encode outputs (one compiled call a batch)")
        timers.wrap(BagWriter, "write_many", "write output bag (pack records)")
        timers.wrap(BagWriter, "write_packed", "write output bag (pack records)")
        timers.wrap(BagWriter, "close", "write output bag (pack records)")
        timers.wrap(ChunkWriter, "_write_chunk", SECOND)
        timers.wrap(chunks, "read_chunk", SECOND_READ)
        cpu = time.thread_time()
        run_replay(bag, "--params-file", params, "--output", out)
        cpu = time.thread_time() - cpu
    return cpu, dict(timers.seconds)


SECOND = "join + compress + CRC + write output chunks (second thread)"
SECOND_READ = "read + decompress + CRC input chunks (second thread)"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 s of 10 muscles (smoke run)")
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--muscles", type=int, default=100)
    parser.add_argument("--json", type=Path, help="write the figures to this file")
    parser.add_argument("--keep", type=Path, help="make the bags in this (new) directory and keep them")
    args = parser.parse_args(argv)
    seconds, n = (2.0, 10) if args.quick else (args.seconds, args.muscles)
    work = Path(tempfile.mkdtemp(prefix="bench_replay_")) if args.keep is None else args.keep
    work.mkdir(parents=True, exist_ok=True)
    try:
        bag, params = work / "input", work / "params.yaml"
        start = time.perf_counter()
        make_bag(bag, params, n, seconds)
        make_bag(work / "input_1s", work / "params_1s.yaml", n, 1.0)
        make_s = time.perf_counter() - start
        with BagReader(bag) as r:
            span = (r.time_span[1] - r.time_span[0]) * 1e-9
            in_messages = r.message_count
        input_mb = sum(f.stat().st_size for f in bag.iterdir()) / 1e6
        run_replay(work / "input_1s", "--params-file", params, "--output", work / "warm_up")  # numba's cache filled
        plain = replay_pair(work, "plain", lambda b, o: (b, "--params-file", params, "--output", o))
        # the output is a muscle_node recording: replay it with --verify (compare, write nothing)
        verify = replay_pair(
            work, "verify", lambda b, o: (work / f"plain_{'1s' if b.name.endswith('1s') else 'out'}", "--verify")
        )
        output_mb = sum(f.stat().st_size for f in (work / "plain_out").iterdir()) / 1e6
        timed_s, split = timed_parts(bag, params, work / "out_timed")
        second = {k: split.pop(k) for k in (SECOND, SECOND_READ) if k in split}
        split["other (replay loop)"] = timed_s - sum(split.values())
    finally:
        if args.keep is None:
            shutil.rmtree(work)
    net_span = span - 1.0  # the 1 s bag's span is subtracted with its replay time
    rtf = net_span / plain["net_s"]
    verify_rtf = net_span / verify["net_s"]
    command = "python " + " ".join(
        shlex.quote(a) for a in [os.path.relpath(__file__), *(sys.argv[1:] if argv is None else argv)]
    )
    load = os.getloadavg()
    print(
        f"CPU: {cpu_model()}  |  numpy {np.__version__}  |  Python {platform.python_version()}  |  "
        f"load average {load[0]:.2f} {load[1]:.2f}"
    )
    print(f"Reproduce (from the repository root): `{command}`\n")
    print(
        f"Input: {seconds:g} s, {n} model-3b muscles, {in_messages} messages at 1 kHz, {input_mb:.1f} MB "
        f"(made in {make_s:.1f} s); output {output_mb:.1f} MB"
    )
    print(f"{plain['line']}\n{verify['line'].splitlines()[-1]}\n")
    print("Start-up excluded: each figure is the replay of the long bag minus that of a 1 s bag of the same muscles.\n")
    print(
        "| replay | long bag [s] | 1 s bag [s] | net [s] | real-time factor | net CPU, all threads [s] | "
        "bag seconds per CPU second |\n|---|---:|---:|---:|---:|---:|---:|"
    )
    for label, r in (("plain (writes the output)", plain), ("--verify of that output", verify)):
        print(
            f"| {label} | {r['long_s']:.2f} | {r['short_s']:.2f} | {r['net_s']:.2f} | {net_span / r['net_s']:.1f}x | "
            f"{r['net_cpu_s']:.2f} | {net_span / r['net_cpu_s']:.1f} |"
        )
    ticks = int(seconds * RATE)
    print(
        f"\n| part (timed plain run: {timed_s:.2f} s of CPU with start-up) | CPU [s] | share | per tick [µs] |"
        "\n|---|---:|---:|---:|"
    )
    for label, s in split.items():
        print(f"| {label} | {s:.2f} | {100 * s / timed_s:.0f} % | {1e6 * s / ticks:.1f} |")
    for label, s in second.items():
        print(f"| {label} | {s:.2f} | (overlapped) | {1e6 * s / ticks:.1f} |")
    print(f"\nGoals: {GOAL:g}x real time plain ({rtf:.1f}x), {VERIFY_GOAL:g}x with --verify ({verify_rtf:.1f}x).")
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "machine": {
                        "cpu": cpu_model(),
                        "numpy": np.__version__,
                        "python": platform.python_version(),
                        "load": load,
                    },
                    "command": command,
                    "seconds": seconds,
                    "muscles": n,
                    "input_messages": in_messages,
                    "input_mb": input_mb,
                    "output_mb": output_mb,
                    "plain": plain,
                    "real_time_factor": rtf,
                    "verify": verify,
                    "verify_real_time_factor": verify_rtf,
                    "timed_replay_s": timed_s,
                    "split_s": split,
                    "second_thread_s": second,
                    "goal": GOAL,
                    "verify_goal": VERIFY_GOAL,
                },
                indent=2,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
