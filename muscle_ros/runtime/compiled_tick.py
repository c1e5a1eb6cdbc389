"""The engine's tick as one compiled call (no ROS here): the tick's time step, the inputs held for
it (input rules), the first inputs' start at equilibrium and the model step; the node's tick with
its input messages before it and its output messages after it, in one call (NodeTick.step); and
runs of ticks with the raw input messages between them, in one call (the replay's fast path,
NodeTick.run).

Each part is the one implementation of its rule: held_inputs (input_rules.py), apply_message and
apply_batch (raw_inputs.py), kernel.restart and kernel.step (core/kernel.py), write
(output_messages.py).
"""

from __future__ import annotations

import numpy as np

from muscle_ros.core import kernel
from muscle_ros.jit import jit
from muscle_ros.runtime.input_rules import NEVER, held_inputs
from muscle_ros.runtime.output_messages import write
from muscle_ros.runtime.raw_inputs import apply_batch, apply_message

MAX_TICK_DT = 1.0  # a tick after a longer pause [s] integrates only this much (the clock jumped)
NO_TICK = np.iinfo(np.int64).min  # clock[0] before the first tick


@jit
def advance_clock(now, nominal_dt, clock):
    """The time step [s] of a tick at `now` [ns] after the one at clock[0] (which becomes `now`):
    nominal_dt for the first tick and when the clock did not advance, at most MAX_TICK_DT."""
    dt = nominal_dt if clock[0] == NO_TICK else (now - clock[0]) * 1e-9
    if not dt > 0.0:
        dt = nominal_dt
    clock[0] = now
    return min(dt, MAX_TICK_DT)


@jit
def start_first_inputs(first_input, drive, lmt, vmt, P, S, nominal, out):
    """The bank at equilibrium at these inputs (kernel.restart) after a muscle's first inputs: those
    muscles with da/dt = 0 (activation = their drive), the others keeping their activation; the
    outputs there into `out`, first_input cleared."""
    a = np.empty(drive.size)
    for i in range(drive.size):
        a[i] = drive[i] if first_input[i] else S[i, kernel.A]
        first_input[i] = False
    kernel.restart(P, S, nominal, lmt, vmt, a, out, np.zeros_like(out))


@jit
def tick(
    now,
    nominal_dt,
    clock,
    timeout_ns,
    values,
    times_held,
    first_input,
    P,
    S,
    nominal,
    max_step,
    excitation,
    used,
    stale,
    out,
    flags,
    last,
):
    """One open-loop tick at `now` [ns] (advance_clock), returning its dt [s]: the held inputs
    (values: drive, L^MT, dL^MT/dt; times_held: their receive times, see Engine), those received
    more than timeout_ns before `now` stale; the first inputs' start; the step into out and flags
    (`last`: the outputs a bad result is held at). used: rows drive and dL^MT/dt the step took;
    stale: rows drive stale, length stale, length missing."""
    dt = advance_clock(now, nominal_dt, clock)
    drive, vmt = used[0], used[1]
    if held_inputs(
        values[0],
        times_held[0],
        values[2],
        times_held[1],
        now - timeout_ns,
        drive,
        vmt,
        stale[0],
        stale[1],
        stale[2],
        first_input,
    ):
        start = np.empty_like(out)
        start_first_inputs(first_input, drive, values[1], vmt, P, S, nominal, start)
        last = start
    kernel.step(P, S, drive, values[1], vmt, dt, max_step, excitation, out, flags, last)
    return dt


# `inputs`: the tuple of raw_inputs.apply_message's (and apply_batch's) arguments after the
# message (sections ... counts_out), whose values, times_held and first_input tick() takes too;
# `model`: tick()'s (P, S, nominal, max_step, excitation).
VALUES, TIMES_HELD, FIRST_INPUT = 4, 5, 6  # their places in `inputs`


@jit
def run(
    buf, starts, ends, roles, receive, events, first, tick_times, inputs, nominal_dt, clock, timeout_ns, model,
    last, used, stale, out, flags, dts,
):  # fmt: skip
    """Events first.. in order: events[e] >= 0 applies input message k = events[e] (bytes
    buf[starts[k]:ends[k]], role code roles[k], received at receive[k] [ns]; apply_message with
    `inputs`), events[e] < 0 is tick j = ~events[e] at tick_times[j] [ns] (tick(), into out[j],
    flags[j] and its dt [s] into dts[j], the step after the last's outputs `last`; used and stale:
    tick()'s, the last tick's when done). Returns the index of the first event the Python path
    must handle (len(events) when none)."""
    for e in range(first, events.size):
        k = events[e]
        if k >= 0:
            if not apply_message(buf, starts[k], ends[k], roles[k], receive[k], k, *inputs):
                return e
            continue
        j = ~k
        previous = last if j == 0 else out[j - 1]
        dts[j] = tick(
            tick_times[j], nominal_dt, clock, timeout_ns, inputs[VALUES], inputs[TIMES_HELD], inputs[FIRST_INPUT],
            *model, used, stale, out[j], flags[j], previous,
        )  # fmt: skip
    return events.size


@jit
def step(
    data, meta, first, inputs, now, nominal_dt, clock, timeout_ns, model, last, used, stale, out, flags, buffer,
    starts, copies,
):  # fmt: skip
    """The node's tick in one call: the messages first.. (raw_inputs.apply_batch with `inputs`),
    then, when every one was applied, the tick at `now` [ns] (tick()) and its output messages
    (output_messages.write into `buffer`). Returns (the index of the first message the Python
    path must handle, before any tick, or len(meta); the tick's dt [s] (0 before it); whether
    the counts, inputs' last, hold a count)."""
    k = apply_batch(data, meta, first, *inputs)
    counts = inputs[-1]
    if k < meta.shape[0]:
        return k, 0.0, counts.any()
    dt = tick(
        now, nominal_dt, clock, timeout_ns, inputs[VALUES], inputs[TIMES_HELD], inputs[FIRST_INPUT], *model,
        used, stale, out, flags, last,
    )  # fmt: skip
    write(buffer, starts, copies, now // 1_000_000_000, now % 1_000_000_000, out)
    return k, dt, counts.any()


def warm_up(bank) -> None:
    """Compile (or load from numba's cache) tick(), advance_clock() and start_first_inputs() for the
    argument types of `bank`'s engine (a MuscleBank, left as it was)."""
    P, S, nominal, max_step, excitation, last = bank.tick_arguments()
    n = len(nominal)
    values, times = np.ones((3, n)), np.full((4, n), NEVER, np.int64)
    used, stale, flags = np.empty((2, n)), np.empty((3, n), np.bool_), np.empty(n, np.uint8)
    clock = np.array([NO_TICK])
    first = np.ones(n, np.bool_)
    tick(
        0,
        1e-3,
        clock,
        0,
        values,
        times,
        first,
        P,
        S.copy(),
        nominal,
        max_step,
        excitation,
        used,
        stale,
        np.empty_like(last),
        flags,
        last,
    )
    # the tracking modes' tick (Engine.tick) calls these two on their own
    advance_clock(0, 1e-3, clock)
    start_first_inputs(first, values[0], values[1], used[1], P, S.copy(), nominal, np.empty_like(last))
