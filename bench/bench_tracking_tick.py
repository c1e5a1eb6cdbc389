#!/usr/bin/env python3
"""The node's tick in a tracking mode, in-process: the solve per tick and the whole engine tick.

    python bench/bench_tracking_tick.py [--mode hybrid] [--input-mode excitation]
                                        [--one-tick-ahead] [--solve-every 1] [--seconds 5.0] [--repeats 3]

The engine of muscle_node (runtime/engine.py, shared with muscle_replay) for the 43 right-leg
muscles of gait2392 (config/ceinms_gait2392_right_leg.yaml) over its 5 DoFs
(config/geometry/ceinms_gait2392_right_leg.npz), ticked at 1 kHz of simulated time over the walk45
trial (test/data/ceinms/data/walk45): joint angles of ik.sto and velocities by central
differences, the inverse-dynamics torques of id.sto as reference_torque, both interpolated to the
tick, each tick's inputs handed to the engine as the node applies them. The muscles with EMG
(CEINMS-RT's channel map: 11) get a constant drive 0.1 (--input-mode: excitation or activation)
and are tracked; the others are predicted (hybrid). Reported per tick, median and 99th
percentile (and mean) over the trial, best of --repeats: the solve alone (TrackingMode.drive: the
frame's program built and solved, warm-started from the last tick; with --solve-every k > 1 only
the ticks that solve), the engine's tick in the mode, and in open loop on the same inputs. A script: asserts nothing.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from muscle_ros.calibration.setup_file import DEFAULT  # noqa: E402
from muscle_ros.calibration.storage import read_storage  # noqa: E402
from muscle_ros.runtime.engine import Engine  # noqa: E402
from muscle_ros.runtime.params_file import read_parameters  # noqa: E402
from muscle_ros.runtime.tracking_mode import MODES, OPEN_LOOP  # noqa: E402

PARAMS = ROOT / "config" / "ceinms_gait2392_right_leg.yaml"
GEOMETRY = ROOT / "config" / "geometry" / "ceinms_gait2392_right_leg.npz"
TRIAL = ROOT / "test" / "data" / "ceinms" / "data" / "walk45"
RATE_HZ = 1000.0
EXCITATION = 0.1


def trajectory(dofs, seconds: float):
    """(tick times [s], angles, velocities, reference torques) per tick over the trial's first `seconds`."""
    ik, ident = read_storage(TRIAL / "ik.sto"), read_storage(TRIAL / "id.sto")
    t = np.arange(ik.time[0], min(ik.time[-1], ik.time[0] + seconds), 1.0 / RATE_HZ)
    q = np.stack([np.interp(t, ik.time, ik.angles(d)) for d in dofs], axis=1)
    qdot = np.gradient(q, t, axis=0)
    tau = np.stack([np.interp(t, ident.time, ident.column(f"{d}_moment")) for d in dofs], axis=1)
    return t, q, qdot, tau


def run(mode: str, input_mode: str, t, q, qdot, tau, predicted, tracked, one_tick_ahead=False, solve_every=1) -> dict:
    """One pass over the trial: per-tick times [us] of the solve (tracking modes) and of the tick."""
    params = read_parameters(PARAMS)
    settings = {**params.settings, "geometry.file": str(GEOMETRY), "mode": mode, "input_mode": input_mode}
    settings["tracking.predicted_muscles"] = predicted
    settings["tracking.one_tick_ahead"] = one_tick_ahead
    settings["tracking.solve_every"] = solve_every
    engine = Engine.from_settings(params.muscles, settings, params.joint_map)
    dofs = engine.joints.names
    ticks, solves = np.empty(t.size), np.full(t.size, np.nan)
    drive = [EXCITATION] * len(tracked)
    tracking = engine.tracking
    if tracking is not None:  # the solve timed inside the tick
        solve = tracking.drive

        def timed(*args):
            start = time.perf_counter()
            out = solve(*args)
            if tracking.solved:  # the ticks between solves hold the drives
                solves[k] = time.perf_counter() - start
            return out

        tracking.drive = timed
    for k in range(t.size):
        now = round(t[k] * 1e9)
        engine.on_joint_states(dofs, q[k], qdot[k], now, now)
        engine.on_drive(tracked, drive, now)
        if tracking is not None:
            engine.on_reference(dofs, tau[k], now)
        start = time.perf_counter()
        engine.tick(now, 1.0 / RATE_HZ)
        ticks[k] = time.perf_counter() - start
    out = {"tick": ticks * 1e6}
    if tracking is not None:
        out["solve"] = solves[np.isfinite(solves)] * 1e6
        out["residual_rms"] = tracking.stats.take()["residual_rms"]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mode", choices=MODES[1:], default="hybrid")
    p.add_argument("--input-mode", choices=("excitation", "activation"), default="excitation")
    p.add_argument(
        "--one-tick-ahead",
        action="store_true",
        help="tracking.one_tick_ahead (excitation input): solve past the activation dynamics",
    )
    p.add_argument("--solve-every", type=int, default=1, help="tracking.solve_every: solve one tick in this many")
    p.add_argument("--seconds", type=float, default=5.0, help="of the trial [s]")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    params = read_parameters(PARAMS)
    names = list(params.muscles)
    tracked = DEFAULT.muscles(names)
    predicted = [m for m in names if m not in tracked]
    dofs = ("hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r")
    t, q, qdot, tau = trajectory(dofs, args.seconds)
    best: dict = {}
    for _ in range(args.repeats):
        for mode in (args.mode, OPEN_LOOP):
            # the first sample's inputs are left out: they start the bank
            trial = (t[1:], q[1:], qdot[1:], tau[1:], predicted, tracked, args.one_tick_ahead, args.solve_every)
            r = run(mode, args.input_mode, *trial)
            for key in ("solve", "tick"):
                if key in r:
                    stats = (np.median(r[key]), np.percentile(r[key], 99), np.mean(r[key]))
                    name = f"{mode} {key}"
                    best[name] = min(best.get(name, stats), stats)
            best.setdefault("residual_rms", r.get("residual_rms"))
    print(
        f"{len(names)} muscles ({len(tracked)} tracked, {len(predicted)} predicted) x {len(dofs)} DoFs, "
        f"{t.size - 1} ticks at {RATE_HZ:g} Hz of walk45, best of {args.repeats}\n"
    )
    print("| per tick | median [us] | p99 [us] | mean [us] |\n| --- | --- | --- | --- |")
    for name in (f"{args.mode} solve", f"{args.mode} tick", f"{OPEN_LOOP} tick"):
        median, p99, mean = best[name]
        print(f"| {name} | {median:.1f} | {p99:.1f} | {mean:.1f} |")
    print(f"\nresidual RMS over the trial (reference - model torque): {best['residual_rms']:.2f} N m")
    print(
        f"reproduce: python bench/bench_tracking_tick.py --mode {args.mode} --input-mode {args.input_mode} "
        f"{'--one-tick-ahead ' if args.one_tick_ahead else ''}--solve-every {args.solve_every} "
        f"--seconds {args.seconds:g}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
