"""One tick ahead: the frame problem posed for the activations the bank's muscles will have at the
end of the next step (core/kernel.py), and the drives that give them, for a bank with excitation
input (with activation input there is no activation lag to look past: the engine solves the frame
as it stands, tracking/frame.py).

Activation: a tick of dt moves the activation from its value a towards the clamped excitation u
through the exponential-midpoint steps of core/activation.py, in kernel.step's substeps.
end_activation repeats that arithmetic (the same functions, so the same result to the bit); it is
monotone in u, so one tick reaches exactly [end(min_activation), end(1)] from a, and drive_for
inverts it by safeguarded false position (Illinois) on u.

Force: each muscle's tendon force at the end of the tick as a line in that activation, F ~ F_0 +
G a, from two one-tick predictions (tick_force: kernel.step's substeps on a copy of the muscle's
state, with the drive that lands on each activation). For an elastic tendon (models 3a, 3b) this
linearises the fibre's response over one tick of the discretised model: the secant through the
two activations, exact at both; for a rigid tendon it is the secant of its curves at the tick's
L^MT and dL^MT/dt.

solve_tick poses and solves frame.py's program with these lines, each solved muscle bounded to
its reachable activations, the EMG target e of a tracked muscle (or the value of a fixed one) the
activation its held drive gives at the end of the tick, and MOVE_WEIGHT (a - a_now)^2 added per
solved muscle: an elastic tendon's force hardly answers activation within one tick, and without
that term the drives swing between their bounds from tick to tick (with it they still ripple;
docs/tracking.md). It returns the solved activations and the drives that give them (a fixed
muscle keeps its held drive).
"""

from __future__ import annotations

import numpy as np

from ..core import elastic, kernel
from ..core.columns import A_MIN, ELASTIC, KIND
from ..jit import jit_noalloc
from . import box_qp, frame

# [1] the drive between the two predictions of a force line (a tick moves the activation ~0.03-0.15 of it)
DRIVE_STEP = 1e-2
MOVE_WEIGHT = 100.0  # [1] weight of a solved activation's squared move over the tick, (a - a_now)^2
MAX_INVERSION = 100  # false-position iterations of drive_for (it needs fewer than 10)


@jit_noalloc
def end_activation(q, a, u, dt, base):
    """The activation after kernel.step's tick of dt [s] from activation a with drive u in [0, 1]."""
    target = min(max(u, q[A_MIN]), 1.0)
    n = kernel._substeps(q, a, target, dt, base, True)
    h = dt / n
    start = a
    for k in range(1, n + 1):
        a = kernel._activation_path(q, a, start, target, h, k, n, True)[1]
    return a


@jit_noalloc
def drive_for(q, a, target, dt, base, a_low, a_high):
    """The drive u in [min_activation, 1] whose tick of dt [s] from activation a ends at `target`
    (end_activation(q, a, u) = target), min_activation or 1 for a target beyond reach; a_low and
    a_high: end_activation at u = min_activation and 1."""
    lo, hi = q[A_MIN], 1.0
    f_lo, f_hi = a_low - target, a_high - target
    if f_lo >= 0.0:
        return lo
    if f_hi <= 0.0:
        return hi
    side = 0
    for _ in range(MAX_INVERSION):
        u = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not (lo < u < hi):
            u = 0.5 * (lo + hi)
        if u == lo or u == hi:
            break
        f = end_activation(q, a, u, dt, base) - target
        if f == 0.0:
            return u
        if f < 0.0:
            lo, f_lo = u, f
            if side < 0:  # Illinois: the same end twice, halve the other's value
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = u, f
            if side > 0:
                f_lo *= 0.5
            side = 1
    return lo if -f_lo <= f_hi else hi


@jit_noalloc
def tick_force(q, s, u, lmt, vmt, dt, base, row):
    """(F^T [N], activation) of the muscle after kernel.step's tick of drive u in [0, 1] from its
    state s (unchanged: row receives a copy and is advanced)."""
    for j in range(s.size):
        row[j] = s[j]
    li, vi, _ = kernel._geometry(q, row, lmt, vmt)
    target = min(max(u, q[A_MIN]), 1.0)
    n = kernel._substeps(q, row[kernel.A], target, dt, base, True)
    kernel._advance(q, row, row[kernel.LMT], li, target, dt, n, True)
    if q[KIND] == ELASTIC:
        return elastic.outputs(row[kernel.L], li, q)[0], row[kernel.A]
    return kernel._outputs(q, row, li, vi)[0], row[kernel.A]


@jit_noalloc
def force_line(q, s, u0, lower, upper, lmt, vmt, dt, base, row):
    """(F_0, G, a_0): the muscle's tendon force after the tick as F_0 + G a [N, N], the secant
    through the one-tick predictions of drives u0 and u0 +- DRIVE_STEP (kept within [lower, upper]),
    and a_0 the activation that u0 gives (G = 0 when the two activations are equal)."""
    F, a = tick_force(q, s, u0, lmt, vmt, dt, base, row)
    u1 = u0 + DRIVE_STEP if u0 + DRIVE_STEP <= upper else max(u0 - DRIVE_STEP, lower)
    if u1 == u0:
        return F, 0.0, a
    F1, a1 = tick_force(q, s, u1, lmt, vmt, dt, base, row)
    if a1 == a:
        return F, 0.0, a
    G = (F1 - F) / (a1 - a)
    return F - G * a, G, a


@jit_noalloc
def solve_tick(P, S, data, weights, roles, options, a, u, work):
    """Solve the next tick's program in place (module docstring): P, S the bank's parameter rows
    and state (kernel.py; unchanged); data (lmt [m], vmt [m/s], moment_arms [m], reference [N m],
    held drive per muscle); options (dt [s], max_step [s], tolerance, max_iterations, the weight
    of each activation's move, MOVE_WEIGHT).
    u: the last tick's drives (the warm start: the lines pass through the activations they give
    now, and the solve starts there), then the drives that give the solution; a receives the
    end-of-tick activations. Returns (iterations, converged); a non-finite input solves nothing
    and returns (0, False) with a and u unchanged."""
    if not frame._finite(data):
        return 0, False
    lmt, vmt, arms, reference, held = data
    dt, max_step, tolerance, max_iterations, move_weight = options
    qp, emg, reach, row = work
    base = kernel.substep_base(dt, max_step)
    F0, G, lower, upper = qp[1], qp[2], qp[7], qp[8]
    for i in range(a.size):
        q, s = P[i], S[i]
        now = s[kernel.A]
        if roles[i] == frame.FIXED:  # its held drive, and the force that gives
            F, emg[i] = tick_force(q, s, held[i], lmt[i], vmt[i], dt, base, row)
            lower[i] = upper[i] = a[i] = emg[i]
            F0[i], G[i] = F, 0.0
            continue
        if roles[i] == frame.TRACKED:
            emg[i] = end_activation(q, now, held[i], dt, base)
        reach[i, 0] = end_activation(q, now, 0.0, dt, base)
        reach[i, 1] = end_activation(q, now, 1.0, dt, base)
        lower[i], upper[i] = reach[i, 0], reach[i, 1]
        # below min_activation every drive lands on the same activation
        u0 = min(max(u[i], q[A_MIN]), 1.0) if np.isfinite(u[i]) else q[A_MIN]
        F0[i], G[i], a[i] = force_line(q, s, u0, q[A_MIN], 1.0, lmt[i], vmt[i], dt, base, row)
    frame.assemble((lmt, vmt, arms, reference, emg), weights, roles, qp)
    D, b = qp[4], qp[6]
    for i in range(a.size):  # the activation's move over the tick
        if roles[i] != frame.FIXED:
            D[i] += move_weight
            b[i] += move_weight * S[i, kernel.A]
    iterations, converged = box_qp.solve(qp[4], qp[5], qp[6], lower, upper, a, tolerance, max_iterations, qp[9])
    for i in range(a.size):
        if roles[i] == frame.FIXED:
            u[i] = held[i]
        else:
            u[i] = drive_for(P[i], S[i, kernel.A], a[i], dt, base, reach[i, 0], reach[i, 1])
    return iterations, converged


def workspace(n: int, dofs: int) -> tuple:
    """solve_tick's work arrays for n muscles and `dofs` DoFs."""
    return frame.workspace(n, dofs), np.zeros(n), np.zeros((n, 2)), np.zeros(len(kernel.STATE))
