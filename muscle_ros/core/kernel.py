"""The compiled bank step: a loop over muscles, each sanitised, stepped and evaluated on its own.

Arrays (one row per muscle, in the bank's order): `P` the parameter rows (rows.py), `S` the state
(the STATE columns below), inputs `drive` (excitation or activation), `lmt` L^MT [m], `vmt`
dL^MT/dt [m/s]; `out` (len(OUTPUTS), muscles) receives the results and `flags` the input_flags
bits; `last` holds the previous outputs (what a non-finite result is replaced by).
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import jit_inline, jit_noalloc
from . import activation, elastic, pennation, rigid
from .columns import A_MIN, ACTIVATION_ONLY, ELASTIC, KIND, MAX_LENGTH, MIN_FIBER_LENGTH, TAU_ACT, TAU_DEACT, W

# State columns: activation a, fibre length L^M [m] and velocity [m/s] (elastic tendon), the
# elastic step's predictor history (elastic.step's lead and gap, last and the one before), and the
# last valid inputs (held when an input is bad).
STATE = (
    "activation",
    "fiber_length",
    "fiber_velocity",
    "lead",
    "lead_before",
    "gap",
    "gap_before",
    "lmt",
    "vmt",
    "drive",
)
A, L, V, LEAD0, LEAD1, GAP0, GAP1, LMT, VMT, DRIVE = range(len(STATE))
OUTPUTS = (
    "tendon_force",
    "fiber_length",
    "fiber_velocity",
    "activation",
    "pennation_angle",
    "active_fiber_force",
    "passive_fiber_force",
)
FORCE, FIBER_LENGTH, FIBER_VELOCITY, ACTIVATION, PENNATION, ACTIVE, PASSIVE = range(len(OUTPUTS))

# input_flags bits: what the step did to a muscle's inputs or result (documented in the README).
DRIVE_CLAMPED = 1  # excitation/activation outside [0, 1]: clamped
DRIVE_HELD = 2  # excitation/activation not finite: last valid value held
LENGTH_HELD = 4  # L^MT not finite, <= 0 or > MAX_LENGTH_FACTOR (L_s + L_o): last valid L^MT held
VELOCITY_HELD = 8  # dL^MT/dt not finite: last valid value held
SOLVER_FAILED = 16  # Newton did not converge (never seen; the state is then kept)
FORCE_HELD = 32  # a non-finite result: the last finite outputs are held

MAX_SPEED = 1e3  # |dL^MT/dt| above this [m/s] is clamped (and flagged VELOCITY_HELD)
# An internal step moves any muscle's activation by at most this much: a tick during a fast
# activation transient takes equal substeps (at most MAX_ACTIVATION_SUBSTEPS), which keeps the
# error right after a hard excitation step near that of a smooth input.
MAX_ACTIVATION_STEP = 0.02
MAX_ACTIVATION_SUBSTEPS = 16


@jit_inline
def _geometry(q, s, lmt, vmt):
    """L^MT and dL^MT/dt with bad values held at the state's last valid ones, and their flags."""
    flag = 0
    if not (lmt > 0.0 and lmt <= q[MAX_LENGTH]):  # also catches NaN
        lmt, flag = s[LMT], LENGTH_HELD
    if not math.isfinite(vmt):
        vmt, flag = s[VMT], flag | VELOCITY_HELD
    elif abs(vmt) > MAX_SPEED:
        vmt, flag = min(max(vmt, -MAX_SPEED), MAX_SPEED), flag | VELOCITY_HELD
    return lmt, vmt, flag


@jit_inline
def _drive(s, drive):
    """The drive with a non-finite value held and one outside [0, 1] clamped, and its flags."""
    flag = 0
    if not math.isfinite(drive):
        drive, flag = s[DRIVE], DRIVE_HELD
    if drive < 0.0 or drive > 1.0:
        drive, flag = min(max(drive, 0.0), 1.0), flag | DRIVE_CLAMPED
    return drive, flag


@jit_inline
def _substeps(q, a, target, dt, base, excitation):
    """dt / max_step substeps (`base`), more where the activation would move by more than
    MAX_ACTIVATION_STEP in one (at most MAX_ACTIVATION_SUBSTEPS for that reason)."""
    change = abs(target - a)
    if excitation:
        # the shortest time constant this muscle can have: tau_act (0.5 + 1.5 a) and
        # tau_deact / (0.5 + 1.5 a) are at least half of tau_act and tau_deact
        if change * dt / (0.5 * min(q[TAU_ACT], q[TAU_DEACT])) <= MAX_ACTIVATION_STEP:
            return base
        # the first-order response over dt, at its initial rate
        change = change * (1.0 - math.exp(-dt / activation.time_constant(a, target, q[TAU_ACT], q[TAU_DEACT])))
    elif change <= MAX_ACTIVATION_STEP:
        return base
    return max(int(min(math.ceil(change / MAX_ACTIVATION_STEP - 1e-9), MAX_ACTIVATION_SUBSTEPS)), base)


@jit_inline
def _activation_path(q, a, a_start, target, h, k, n, excitation):
    """Activation at t + gamma h and t + h of substep k of n (a: the value at t, a_start: at the
    call's start); `target` is the drive clamped to [min_activation, 1]."""
    if not excitation:  # a(t) is an input: linear from the previous call's value to the new one
        a0 = a_start + (k - 1) / n * (target - a_start)
        a1 = a_start + k / n * (target - a_start)
        return a0 + elastic.GAMMA * (a1 - a0), a1
    rate = activation.exponential_midpoint(a, target, h, q[TAU_ACT], q[TAU_DEACT])
    gap = a - target
    return target + gap * math.exp(-elastic.GAMMA * h * rate), target + gap * math.exp(-h * rate)


@jit_inline
def _substep(q, s, lmt_a, lmt_b, a_stage, a_end, h):
    """One substep of h [s]: L^MT lmt_a to lmt_b, activation a_stage at t + gamma h and a_end at
    t + h; returns the SOLVER_FAILED flag."""
    flag = 0
    if q[KIND] == ELASTIC:
        Ln, v, ok, lead, gap = elastic.step(
            s[L], s[V], lmt_a, lmt_b, a_stage, a_end, h, s[LEAD0], s[LEAD1], s[GAP0], s[GAP1], q
        )
        s[LEAD1], s[GAP1] = s[LEAD0], s[GAP0]
        if ok and math.isfinite(Ln):
            s[L], s[V] = Ln, v
            s[LEAD0] = lead if math.isfinite(lead) else 0.0
            s[GAP0] = gap if math.isfinite(gap) else 0.0
        else:
            flag = SOLVER_FAILED
            s[LEAD0], s[GAP0] = 0.0, 0.0
    s[A] = a_end
    return flag


@jit_inline
def _advance(q, s, lmt0, lmt, target, dt, n, excitation):
    """n equal substeps over dt from L^MT lmt0 to lmt (linear); returns the SOLVER_FAILED flag."""
    flag = 0
    a_start = s[A]
    h = dt / n
    for k in range(1, n + 1):
        if n == 1:  # the usual case: the arithmetic below at k = n = 1, folded by the compiler
            lmt_a, lmt_b = lmt0, lmt
            a_stage, a_end = _activation_path(q, a_start, a_start, target, dt, 1, 1, excitation)
        else:
            lmt_a = lmt0 + (k - 1) / n * (lmt - lmt0)
            lmt_b = lmt if k == n else lmt0 + k / n * (lmt - lmt0)
            a_stage, a_end = _activation_path(q, s[A], a_start, target, h, k, n, excitation)
        flag |= _substep(q, s, lmt_a, lmt_b, a_stage, a_end, h)
    return flag


@jit_inline
def _outputs(q, s, lmt, vmt):
    """The OUTPUTS of a muscle at its state and these inputs, in that order."""
    a = s[A]
    if q[KIND] == ELASTIC:
        F, fce, fpe = elastic.outputs(s[L], lmt, q)
        Lm, v = s[L], s[V]
    elif q[KIND] == ACTIVATION_ONLY:
        F, fce, fpe, Lm, v, _ = rigid.activation_only(a, lmt, vmt, q)
    else:
        F, fce, fpe, Lm, v, _ = rigid.force_length_velocity(a, lmt, vmt, q)
    return F, Lm, v, a, pennation.angle(q[W], Lm), fce, fpe


@jit_inline
def _store(out, i, last, outputs):
    """The OUTPUTS (a tuple) into out[:, i]; where one is not finite or the force is negative,
    last[:, i] instead, and FORCE_HELD returned."""
    F, Lm, v, a, alpha, fce, fpe = outputs
    finite = math.isfinite(F) & math.isfinite(Lm) & math.isfinite(v) & math.isfinite(a)
    if F >= 0.0 and finite & math.isfinite(alpha) & math.isfinite(fce) & math.isfinite(fpe):
        out[FORCE, i], out[FIBER_LENGTH, i], out[FIBER_VELOCITY, i], out[ACTIVATION, i] = F, Lm, v, a
        out[PENNATION, i], out[ACTIVE, i], out[PASSIVE, i] = alpha, fce, fpe
        return 0
    for f in range(out.shape[0]):
        out[f, i] = last[f, i]
    return FORCE_HELD


@jit_noalloc
def substep_base(dt, max_step):
    """The substeps of a tick of dt [s] with substeps of at most max_step [s], before _substeps'
    activation refinement."""
    return max(1, int(math.ceil(dt / max_step - 1e-9)))


@jit_noalloc
def step(P, S, drive, lmt, vmt, dt, max_step, excitation, out, flags, last):
    """Advance every muscle by dt [s] with inputs held at these values (see the module docstring);
    max_step [s]: the longest substep."""
    base = substep_base(dt, max_step)
    for i in range(P.shape[0]):
        q, s = P[i], S[i]
        li, vi, flag = _geometry(q, s, lmt[i], vmt[i])
        u, drive_flag = _drive(s, drive[i])
        target = min(max(u, q[A_MIN]), 1.0)  # u or a(t), in [a_min, 1]
        n = _substeps(q, s[A], target, dt, base, excitation)
        flag |= drive_flag | _advance(q, s, s[LMT], li, target, dt, n, excitation)
        s[LMT], s[VMT], s[DRIVE] = li, vi, u
        flags[i] = flag | _store(out, i, last, _outputs(q, s, li, vi))


@jit_noalloc
def run(P, S, drive, lmt, vmt, dt, max_step, excitation, out, flags, last):
    """step() once per frame: drive, lmt, vmt frames x muscles, out frames x len(OUTPUTS) x
    muscles, flags frames x muscles; last: the outputs before the first frame."""
    for k in range(drive.shape[0]):
        step(P, S, drive[k], lmt[k], vmt[k], dt, max_step, excitation, out[k], flags[k], last if k == 0 else out[k - 1])


@jit_noalloc
def reset(P, S, lmt, vmt, a, out, last):
    """Every muscle at equilibrium for these inputs (bad ones replaced by the state's LMT and VMT):
    activation a (already in [min_activation, 1]), elastic tendons where dF^T/dt = 0."""
    for i in range(P.shape[0]):
        q, s = P[i], S[i]
        li, vi, _ = _geometry(q, s, lmt[i], vmt[i])
        s[:] = 0.0
        s[A], s[DRIVE], s[LMT], s[VMT] = a[i], a[i], li, vi
        if q[KIND] == ELASTIC:
            s[L] = elastic.equilibrium(li, vi, a[i], q)
            s[V] = elastic.fiber_velocity(s[L], li, a[i], q)[0]
        _store(out, i, last, _outputs(q, s, li, vi))


@jit_noalloc
def restart(P, S, nominal, lmt, vmt, a, out, last):
    """reset() as MuscleBank.reset starts the bank: the state's held inputs the nominal L^MT [m]
    and zero velocity (what a bad lmt or vmt is replaced by), and `a` made an activation in place
    (NaN taken as 0, then clamped to [min_activation, 1])."""
    for i in range(P.shape[0]):
        S[i, LMT], S[i, VMT] = nominal[i], 0.0
        ai = 0.0 if math.isnan(a[i]) else a[i]
        a[i] = min(max(ai, P[i, A_MIN]), 1.0)
    reset(P, S, lmt, vmt, a, out, last)


@jit_noalloc
def keep_fiber_lengths(P, S, fiber_length, keep):
    """Fibre lengths `fiber_length` [m] for the elastic muscles where `keep` (floored at their
    shortest), with the velocity there and no predictor history."""
    for i in range(P.shape[0]):
        q, s = P[i], S[i]
        if keep[i] and q[KIND] == ELASTIC:
            s[L] = max(fiber_length[i], q[MIN_FIBER_LENGTH])
            s[V] = elastic.fiber_velocity(s[L], s[LMT], s[A], q)[0]
            s[LEAD0], s[LEAD1], s[GAP0], s[GAP1] = 0.0, 0.0, 0.0, 0.0


def warm_up():
    """Compile (or load from numba's cache) every function above for the bank's argument types:
    one muscle of each kind and curve family, stepped once in each input mode."""
    from .params import validate_muscle
    from .rows import parameter_rows

    dicts = [
        validate_muscle(
            f"{model}{curves}",
            {
                "model": model,
                "curves": curves,
                "max_isometric_force": 1.0,
                "optimal_fiber_length": 0.1,
                "tendon_slack_length": 0.2,
            },
        )
        for model in ("1a", "2b", "3b")
        for curves in ("anderson2007", "thelen2003")
    ]
    P = parameter_rows(dicts)
    n = len(dicts)
    S = np.zeros((n, len(STATE)))
    out, last, flags = np.zeros((len(OUTPUTS), n)), np.zeros((len(OUTPUTS), n)), np.zeros(n, np.uint8)
    lmt, vmt = np.full(n, 0.3), np.zeros(n)
    reset(P, S, lmt, vmt, np.full(n, 0.5), out, last)
    restart(P, S, lmt, lmt, vmt, np.full(n, 0.5), out, last)
    for excitation in (True, False):
        step(P, S, np.full(n, 0.9), lmt, vmt, 1e-3, 2e-3, excitation, out, flags, last)
        frames = np.full((2, n), 0.3)
        run(
            P,
            S,
            np.full((2, n), 0.9),
            frames,
            np.zeros((2, n)),
            1e-3,
            2e-3,
            excitation,
            np.zeros((2, len(OUTPUTS), n)),
            np.zeros((2, n), np.uint8),
            last,
        )
    keep_fiber_lengths(P, S, np.full(n, 0.1), np.ones(n, np.bool_))
