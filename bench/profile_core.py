#!/usr/bin/env python3
"""Where the model kernel's time goes: CPU time of one 3b step and of its parts, per muscle.

    python bench/profile_core.py [--sizes 1000] [--curves anderson2007]

The bench_core.py muscles and inputs (1 kHz, activation input), stepped with kernel.step and with
loops that run one part of it over all muscles: the SDIRK2 step (elastic.step, the inputs used as
they come, dt an argument as in kernel.step: a constant would let the compiler fold the step's
coefficients, which a node, whose rate is a parameter, cannot do), the outputs (kernel._outputs,
stored) and their check and store (kernel._store). CPU time of this thread (time.thread_time: time
spent descheduled on a shared machine is not counted), min over 7 runs of 300 steps, the loops
taken in turn, in ns per muscle-step; what the full step has beyond the parts is its input checks,
activation path, substep rule and state writes (the two output columns both count the stores).
Meaningful for N >= 100: each loop's call costs ~1 µs, spread over the muscles.
A script, not a test: it asserts nothing about timing.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from bench_core import inputs, random_muscles  # noqa: E402

from muscle_ros.core import MuscleBank, elastic, kernel  # noqa: E402
from muscle_ros.core.kernel import GAP0, GAP1, LEAD0, LEAD1, LMT, L, V  # noqa: E402
from muscle_ros.jit import jit_noalloc  # noqa: E402

STEPS, REPEATS = 300, 7


@jit_noalloc
def sdirk_only(P, S, drive, lmt, dt, out, last, flags):
    for i in range(P.shape[0]):
        q, s = P[i], S[i]
        Ln, v, ok, lead, gap = elastic.step(
            s[L], s[V], s[LMT], lmt[i], drive[i], drive[i], dt, s[LEAD0], s[LEAD1], s[GAP0], s[GAP1], q
        )
        s[LEAD1], s[GAP1] = s[LEAD0], s[GAP0]
        s[L], s[V], s[LEAD0], s[GAP0], s[LMT] = Ln, v, lead, gap, lmt[i]


@jit_noalloc
def outputs_only(P, S, drive, lmt, dt, out, last, flags):
    for i in range(P.shape[0]):
        F, Lm, v, a, alpha, fce, fpe = kernel._outputs(P[i], S[i], lmt[i], 0.0)
        out[0, i], out[1, i], out[2, i], out[3, i], out[4, i], out[5, i], out[6, i] = F, Lm, v, a, alpha, fce, fpe


@jit_noalloc
def store_only(P, S, drive, lmt, dt, out, last, flags):
    for i in range(P.shape[0]):
        o = out[:, i]
        flags[i] = kernel._store(out, i, last, (o[0], o[1], o[2], o[3], o[4], o[5], o[6]))


def ns_per_muscle(run, bank):
    """CPU time per muscle-step [ns] of run(k, state) over STEPS steps from the bank's state."""
    S = bank._state.copy()
    run(0, S)  # compiles on the first call
    start = time.thread_time()
    for k in range(1, STEPS + 1):
        run(k, S)
    return (time.thread_time() - start) / STEPS / bank.size * 1e9


def best_ns(runs, bank):
    """Min over REPEATS of ns_per_muscle of each of runs, taken in turn (a slow spell of the
    machine then slows every one of them)."""
    times = [[ns_per_muscle(run, bank) for run in runs] for _ in range(REPEATS)]
    return np.min(times, axis=0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="1000", help="comma-separated bank sizes")
    ap.add_argument("--curves", default="anderson2007")
    args = ap.parse_args(argv)
    print(f"Reproduce: `python bench/profile_core.py --sizes {args.sizes} --curves {args.curves}`\n")
    print("| N | step [ns/muscle] | SDIRK2 step | outputs | output check and store | rest of the step |")
    print("|---:|---:|---:|---:|---:|---:|")
    for n in (int(s) for s in args.sizes.split(",")):
        bank = MuscleBank(random_muscles("3b", args.curves, n, np.random.default_rng(0)), input_mode="activation")
        act, lmt, vmt, nominal = inputs(bank, np.random.default_rng(1), STEPS + 1, 0.0)
        bank.reset(nominal, np.zeros(n), 0.5)
        out, last, flags = np.empty((len(kernel.OUTPUTS), n)), bank._last.copy(), np.empty(n, np.uint8)
        P = bank._rows

        def full(k, S):
            kernel.step(P, S, act[k], lmt[k], vmt[k], 1e-3, bank.max_step, False, out, flags, last)

        def only(f):
            return lambda k, S: f(P, S, act[k], lmt[k], 1e-3, out, last, flags)

        t = best_ns((full, only(sdirk_only), only(outputs_only), only(store_only)), bank)
        print(f"| {n} | {t[0]:.0f} | {t[1]:.0f} | {t[2]:.0f} | {t[3]:.0f} | {t[0] - t[1] - t[2] - t[3]:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
