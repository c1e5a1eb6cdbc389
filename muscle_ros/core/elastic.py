"""Models 3a and 3b: elastic tendon, force-length-velocity fibre, optional pennation (Eqs 26-46).

Anderson (2007) writes the model as an ODE in tendon force (Eqs 28, 37): dF^T/dt = k^T (dL^MT/dt - dL^M/dt).
With F^T = F_o f_T((L^MT - L^M cos alpha)/L_s - 1) (Eqs 26, 30, 39; a linear f_T for anderson2007,
Thelen's toe-and-linear curve for thelen2003), tendon force and fibre length are two coordinates of
one state; this module integrates the fibre length L^M, which keeps a slack tendon (F^T = 0) inside
the state space. dL^M/dt comes from the force-velocity inverse (Eqs 40-44):

    F^M  = F^T / cos(alpha)                    fibre force (Eq 23)
    F^CE = F^M - F^PE                           (Eq 40)
    F~   = F^CE / (a F_o F_L(L^M))              (Eq 43)
    dL^M/dt = V_max L_o F_V^-1(F~)              (Eq 44; the exact inverse of Eq 11 replaces Eq 45)

The ODE is stiff (the models page of the manual, docs/models.md). Each step is a two-stage,
L-stable, stiffly accurate SDIRK of order 2 (Alexander 1977, gamma = 1 - 1/sqrt 2); every stage is
solved with the safeguarded Newton of solver.py. Everything here is compiled and scalar: one
muscle, `q` its parameter row (rows.py).

Per step, two stages of usually one residual evaluation each (accurate predictors, and a Newton
step under ACCEPT L_o is taken without evaluating again, see solver.py), then one evaluation of
the outputs without derivatives.
"""

from __future__ import annotations

import math

from ..jit import jit_inline, jit_noalloc
from . import curves, solver
from .columns import FO, INV_LO, INV_LS, LS, MIN_FIBER_LENGTH, NEWTON_ACCEPT, NEWTON_TOLERANCE, VMAX_LO, W2

GAMMA = 1.0 - math.sqrt(0.5)
# Floor of a*F_L in Eq 43's denominator: keeps F~ finite where F_L is vanishingly small (anderson2007's
# F_L is 3e-8 at L^M = 0). It only acts below F_L = 0.1 at the minimum activation 0.01.
AFL_FLOOR = 1e-3
TOLERANCE = 1e-11  # Newton tolerance on the fibre length, relative to L_o
# A Newton step s shorter than ACCEPT L_o ends the iteration without a new evaluation (solver.py):
# the error left is K s^2, K = |R''| / (2 |R'|), below 600 / L_o (a = 0.01, the stiffest;
# ~1 / L_o at a = 0.5) over bench/bench_core.py's random muscles, i.e. below 6e-14 L_o; only a step
# across a kink of a curve (slack tendon, F_V^-1 band, a F_L floor) can leave more, at most ~s.
# With the step predictors of step() nearly every stage ends after one evaluation at 1 kHz; the
# results differ from those of full convergence by <= 5e-13 L_o (1.2e-11 F_o) over those muscles.
ACCEPT = 1e-8
# Curves are evaluated at L^M / L_o <= LN_MAX: beyond it a fibre has torn, and the passive
# exponentials would overflow. Inputs that far out are flagged by the bank.
LN_MAX = 3.0


@jit_inline
def _velocity(L, strain0, a, q):
    """Normalised fibre velocity vN = dL^M/dt / (V_max L_o) at fibre length L [m] (Eqs 39-44) and
    -dvN/dL^M [1/m] (positive where the fibre's dynamics are stable), with the tendon force
    F^T/F_o, passive force F^PE/F_o and 1/cos(alpha) at L. strain0 = L^MT / L_s - 1 (per stage), so
    that the tendon strain (Eq 39) is strain0 - L^M cos(alpha) / L_s."""
    w2, inv_Lo = q[W2], q[INV_LO]
    Lc2 = L * L - w2
    Lc = math.sqrt(Lc2)  # L^M cos(alpha) (Eq 3: constant width w)
    inv_cos = L / Lc
    fse, dfse = curves.tendon_fl(strain0 - Lc * q[INV_LS], q)
    lN_raw = L * inv_Lo
    lN = min(lN_raw, LN_MAX)
    dlN = inv_Lo if lN_raw < LN_MAX else 0.0
    fal, dfal = curves.active_fl(lN, q)
    fpe, dfpe = curves.passive_fl(lN, q)
    afl_raw = a * fal
    inv_afl = 1.0 / max(afl_raw, AFL_FLOOR)
    ft = (fse * inv_cos - fpe) * inv_afl  # Eqs 23, 40, 43
    vN, dvN = curves.fv_inverse(ft, a, q)  # Eq 44
    # -dF~/dL^M (a F_L): d(L cos)/dL = 1/cos, d(1/cos)/dL = -w^2 / (L cos)^3, dF_L floored with a F_L
    tendon = dfse * q[INV_LS] * (inv_cos * inv_cos) + fse * w2 / (Lc2 * Lc)
    fibre = (dfpe + ft * (a * dfal if afl_raw > AFL_FLOOR else 0.0)) * dlN
    return vN, dvN * (tendon + fibre) * inv_afl, fse, fpe, inv_cos


@jit_noalloc
def fiber_velocity(L, lmt, a, q):
    """dL^M/dt [m/s] at fibre length L [m] (Eqs 39-44), its derivative d(dL^M/dt)/dL^M [1/s],
    cos(alpha) and d cos(alpha)/dL [1/m]."""
    vN, dvN_neg, fse, fpe, inv_cos = _velocity(L, lmt * q[INV_LS] - 1.0, a, q)
    dcos = q[W2] * inv_cos / (L * L * L)  # sin^2 / (L cos)
    return q[VMAX_LO] * vN, -q[VMAX_LO] * dvN_neg, 1.0 / inv_cos, dcos


@jit_inline
def slack_fiber_length(lmt, q):
    """Fibre length [m] at which the tendon is exactly at its slack length, floored at L_min."""
    along = max(lmt - q[LS], 0.0)
    return max(math.sqrt(along * along + q[W2]), q[MIN_FIBER_LENGTH])


@jit_inline
def _stage(c, beta, lmt, a, x0, q):
    """Solve x = c + beta * dL^M/dt(x) (one implicit SDIRK stage), written as
    R(x) = x - c - beta V_max L_o vN(x) = 0; returns (x, converged)."""
    strain0 = lmt * q[INV_LS] - 1.0
    bv = beta * q[VMAX_LO]
    lo, hi = q[MIN_FIBER_LENGTH], max(slack_fiber_length(lmt, q), c)
    x = min(max(x0, lo), hi)
    for _ in range(solver.MAX_ITERATIONS):
        vN, dvN_neg = _velocity(x, strain0, a, q)[:2]
        x, lo, hi, done = solver.update(
            x, (x - c) - bv * vN, 1.0 + bv * dvN_neg, lo, hi, q[NEWTON_TOLERANCE], q[NEWTON_ACCEPT]
        )
        if done:
            return x, True
    return x, False


@jit_inline
def step(L, v_prev, lmt0, lmt1, a_stage, a1, h, lead0, lead1, gap0, gap1, q):
    """Advance fibre length L [m] over h [s]; returns (L, dL^M/dt, converged, lead, gap).

    lmt0, lmt1: L^MT at the start and end of the step (linear in between); a_stage, a1: activation
    at t + gamma h and t + h. The other arguments only make the Newton predictors, so they change
    the result only within the Newton tolerance: v_prev, the previous step's fibre velocity, and
    (lead0, lead1), (gap0, gap1) returned by the previous step and the one before, where
    lead = v1 - v_prev and gap = v2 - v1 compare the stage slopes v1 = (y1 - L) / beta,
    v2 = (y2 - c2) / beta with each other and with the velocity at the step's start.

    Predictors: y1 = L + beta (v_prev + lead) and y2 = c2 + beta (v1 + gap), with lead and gap
    extrapolated linearly from the last two steps. Both vary smoothly with time, stiff or not, so
    the predictors' error is beta O(h^2) (~1e-10 L_o at 1 kHz for smooth inputs).
    """
    beta, rest = GAMMA * h, (1.0 - GAMMA) * h
    lmt_stage = lmt0 + GAMMA * (lmt1 - lmt0)
    y1, ok1 = _stage(L, beta, lmt_stage, a_stage, L + beta * (v_prev + (lead0 + lead0 - lead1)), q)
    v1 = (y1 - L) / beta
    c2 = L + rest * v1
    y2, ok2 = _stage(c2, beta, lmt1, a1, c2 + beta * (v1 + (gap0 + gap0 - gap1)), q)
    v2 = (y2 - c2) / beta
    return y2, v2, ok1 and ok2, v1 - v_prev, v2 - v1


@jit_noalloc
def equilibrium(lmt, vmt, a, q):
    """Fibre length [m] where dF^T/dt = 0 (Eq 37): dL^M/dt = dL^MT/dt cos(alpha) (Eq 22).

    Where the musculotendon shortens faster than a slack fibre can, the result is the slack length.
    """
    lo, hi = q[MIN_FIBER_LENGTH], slack_fiber_length(lmt, q)
    tol = q[NEWTON_TOLERANCE]
    x = min(max(0.5 * (lo + hi), lo), hi)
    for _ in range(solver.MAX_ITERATIONS):
        v, dv, cos, dcos = fiber_velocity(x, lmt, a, q)
        x, lo, hi, done = solver.update(x, vmt * cos - v, vmt * dcos - dv, lo, hi, tol, tol)
        if done:
            break
    return x


@jit_noalloc
def outputs(L, lmt, q):
    """Tendon force F^T and the fibre force's components F^CE and F^PE [N] at L (without
    derivatives)."""
    Lc = math.sqrt(L * L - q[W2])  # L^M cos(alpha)
    fse = curves.tendon_fl((lmt * q[INV_LS] - 1.0) - Lc * q[INV_LS], q)[0]
    fpe = curves.passive_fl(min(L * q[INV_LO], LN_MAX), q)[0]
    tendon = q[FO] * fse
    passive = q[FO] * fpe
    cos = Lc / L
    return tendon, tendon / cos - passive, passive
