"""Models 3a and 3b: elastic tendon, force-length-velocity fibre, optional pennation (Eqs 26-46).

The seed writes the model as an ODE in tendon force (Eqs 28, 37): dF^T/dt = k^T (dL^MT/dt - dL^M/dt).
With F^T = F_o f_T((L^MT - L^M cos alpha)/L_s - 1) (Eqs 26, 30, 39; a linear f_T for the seed,
Thelen's toe-and-linear curve for thelen2003), tendon force and fibre length are two coordinates of
one state; this module integrates the fibre length L^M, which keeps a slack tendon (F^T = 0) inside
the state space. dL^M/dt comes from the force-velocity inverse (Eqs 40-44):

    F^M  = F^T / cos(alpha)                    fibre force (Eq 23)
    F^CE = F^M - F^PE                           (Eq 40)
    F~   = F^CE / (a F_o F_L(L^M))              (Eq 43)
    dL^M/dt = V_max L_o F_V^-1(F~)              (Eq 44; the exact inverse of Eq 11 replaces Eq 45)

The ODE is stiff (ERRATA.md). Each step is a two-stage, L-stable, stiffly accurate SDIRK of
order 2 (Alexander 1977, gamma = 1 - 1/sqrt 2); every stage is solved per muscle with the
safeguarded Newton of solver.py.

Hot path (MuscleBank.step): per step, two stages of usually one residual evaluation each (accurate
predictors, and a Newton step under ACCEPT L_o is taken without evaluating again, see solver.py),
then one evaluation of the outputs without derivatives. A residual evaluation is ~60 numpy calls
(anderson2007), so numpy's per-call cost (~0.3 µs) bounds a step at small N.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from . import solver

GAMMA = 1.0 - math.sqrt(0.5)
# Floor of a*F_L in Eq 43's denominator: keeps F~ finite where F_L is vanishingly small (the seed's
# F_L is 3e-8 at L^M = 0). It only acts below F_L = 0.1 at the minimum activation 0.01.
AFL_FLOOR = 1e-3
TOLERANCE = 1e-11  # Newton tolerance on the fibre length, relative to L_o
# A Newton step s shorter than ACCEPT L_o ends the iteration without a new evaluation (solver.py):
# the error left is K s^2, K = |R''| / (2 |R'|), measured below 600 / L_o (a = 0.01, the stiffest;
# ~1 / L_o at a = 0.5) over bench/bench_core.py's random muscles, i.e. below 6e-14 L_o; only a step
# across a kink of a curve (slack tendon, F_V^-1 band, a F_L floor) can leave more, at most ~s.
# With the step predictors of step() nearly every stage ends after one evaluation at 1 kHz; the
# results moved from those of full convergence by <= 5e-13 L_o (1.2e-11 F_o) in that benchmark.
ACCEPT = 1e-8
# Curves are evaluated at L^M / L_o <= LN_MAX: beyond it a fibre has torn, and the passive
# exponentials would overflow. Inputs that far out are flagged by the bank.
LN_MAX = 3.0

# 0-d arrays: numpy combines them with arrays faster than Python floats (~0.15 µs a call at N = 100)
_ZERO, _ONE, _LN_MAX, _AFL_FLOOR, _GAMMA = (np.array(x) for x in (0.0, 1.0, LN_MAX, AFL_FLOOR, GAMMA))


def derived_parameters(optimal_fiber_length):
    """Per-muscle constants of this module, computed once per parameter change (GroupParams)."""
    return {"newton_tolerance": TOLERANCE * optimal_fiber_length, "newton_accept": ACCEPT * optimal_fiber_length}


def _velocity(L, strain0, a, p, curves):
    """Normalised fibre velocity vN = dL^M/dt / (V_max L_o) at fibre length L [m] (Eqs 39-44) and
    -dvN/dL^M [1/m] (positive where the fibre's dynamics are stable), with the tendon force
    F^T/F_o, passive force F^PE/F_o and 1/cos(alpha) at L. strain0 = L^MT / L_s - 1 (per stage), so
    that the tendon strain (Eq 39) is strain0 - L^M cos(alpha) / L_s."""
    Lc2 = L * L - p.w2
    Lc = np.sqrt(Lc2)  # L^M cos(alpha) (Eq 3: constant width w)
    inv_cos = L / Lc
    fse, dfse = curves.tendon_force_length(strain0 - Lc * p.inv_Ls, p)
    lN_raw = L * p.inv_Lo
    lN = np.minimum(lN_raw, _LN_MAX)
    dlN = (lN_raw < _LN_MAX) * p.inv_Lo
    fal, dfal = curves.active_force_length(lN, p)
    fpe, dfpe = curves.passive_force_length(lN, p)
    afl_raw = a * fal
    afl = np.maximum(afl_raw, _AFL_FLOOR)
    inv_afl = _ONE / afl
    ft = (fse * inv_cos - fpe) * inv_afl  # Eqs 23, 40, 43
    vN, dvN = curves.fiber_velocity(ft, a, p)  # Eq 44
    # -dF~/dL^M (a F_L): d(L cos)/dL = 1/cos, d(1/cos)/dL = -w^2 / (L cos)^3, dF_L floored with a F_L
    tendon = dfse * p.inv_Ls * (inv_cos * inv_cos) + fse * p.w2 / (Lc2 * Lc)
    fibre = (dfpe + ft * ((afl_raw > _AFL_FLOOR) * (a * dfal))) * dlN
    return vN, dvN * (tendon + fibre) * inv_afl, fse, fpe, inv_cos


def fiber_velocity(L, lmt, a, p, curves):
    """dL^M/dt [m/s] at fibre length L [m] (Eqs 39-44) and its derivative d(dL^M/dt)/dL^M [1/s].

    Also returns cos(alpha), d cos(alpha)/dL and the normalised tendon and passive forces.
    """
    vN, dvN_neg, fse, fpe, inv_cos = _velocity(L, lmt * p.inv_Ls - _ONE, a, p, curves)
    cos = _ONE / inv_cos
    dcos = p.w2 * inv_cos / (L * L * L)  # sin^2 / (L cos)
    return p.vmax_lo * vN, -p.vmax_lo * dvN_neg, cos, dcos, fse, fpe


def slack_fiber_length(lmt, p):
    """Fibre length [m] at which the tendon is exactly at its slack length, floored at L_min."""
    along = np.maximum(lmt - p.tendon_slack_length, _ZERO)
    return np.maximum(np.sqrt(along * along + p.w2), p.min_fiber_length)


def _stage(c, beta, lmt, a, x0, p, curves):
    """Solve x = c + beta * dL^M/dt(x) per muscle (one implicit SDIRK stage), written as
    R(x) = x - c - beta V_max L_o vN(x) = 0."""
    strain0 = lmt * p.inv_Ls - _ONE
    bv = beta * p.vmax_lo

    def make_residual(idx):
        q, cc, ss, aa, bb = (p, c, strain0, a, bv) if idx is None else (p.take(idx), c[idx], strain0[idx], a[idx], bv[idx])

        def residual(x):
            vN, dvN_neg = _velocity(x, ss, aa, q, curves)[:2]
            return (x - cc) - bb * vN, _ONE + bb * dvN_neg

        return residual

    lo = p.min_fiber_length.copy()
    hi = np.maximum(slack_fiber_length(lmt, p), c)
    return solver.solve(make_residual, x0, lo, hi, p.newton_tolerance, p.newton_accept)


def step(L, v_prev, lmt0, lmt1, a_stage, a1, h, p, curves, history=None):
    """Advance fibre length L [m] over h [s]; returns (L, dL^M/dt, converged mask, lead, gap).

    lmt0, lmt1: L^MT at the start and end of the step (linear in between); a_stage, a1: activation
    at t + gamma h and t + h. The other arguments only make the Newton predictors, so they change
    the result only within the Newton tolerance: v_prev, the previous step's fibre velocity, and
    history, rows (lead, lead, gap, gap) returned by the previous step and the one before (None =
    zeros), where lead = v1 - v_prev and gap = v2 - v1 compare the stage slopes v1 = (y1 - L) / beta,
    v2 = (y2 - c2) / beta with each other and with the velocity at the step's start.

    Predictors: y1 = L + beta (v_prev + lead) and y2 = c2 + beta (v1 + gap), with lead and gap
    extrapolated linearly from the last two steps. Both vary smoothly with time, stiff or not, so
    the predictors' error is beta O(h^2) (~1e-10 L_o at 1 kHz for smooth inputs).
    """
    beta, rest = _step_constants(h) if isinstance(h, float) else (GAMMA * h, (1.0 - GAMMA) * h)  # h per muscle
    lmt_stage = lmt0 + _GAMMA * (lmt1 - lmt0)
    y1, ok1 = _stage(L, beta, lmt_stage, a_stage, _predictor(L, beta, v_prev, history, 0), p, curves)
    v1 = (y1 - L) / beta
    c2 = L + rest * v1
    y2, ok2 = _stage(c2, beta, lmt1, a1, _predictor(c2, beta, v1, history, 2), p, curves)
    v2 = (y2 - c2) / beta
    return y2, v2, ok1 & ok2, v1 - v_prev, v2 - v1


def _predictor(base, beta, slope, history, row):
    """Newton's starting point base + beta (slope + d), d extrapolated linearly from history rows
    `row` (last step) and `row + 1` (the one before); d = 0 without history."""
    if history is None:
        return base + beta * slope
    return base + beta * (slope + (history[row] + history[row] - history[row + 1]))


@functools.lru_cache(maxsize=16)
def _step_constants(h):
    """beta = gamma h and (1 - gamma) h as 0-d arrays (h is the same step after step)."""
    return np.array(GAMMA * h), np.array((1.0 - GAMMA) * h)


def equilibrium(lmt, vmt, a, p, curves):
    """Fibre length [m] where dF^T/dt = 0 (Eq 37): dL^M/dt = dL^MT/dt cos(alpha) (Eq 22).

    Where the musculotendon shortens faster than a slack fibre can, the result is the slack length.
    """

    def make_residual(idx):
        q, ll, vv, aa = (p, lmt, vmt, a) if idx is None else (p.take(idx), lmt[idx], vmt[idx], a[idx])

        def residual(x):
            v, dv, cos, dcos = fiber_velocity(x, ll, aa, q, curves)[:4]
            return vv * cos - v, vv * dcos - dv

        return residual

    lo = p.min_fiber_length.copy()
    hi = slack_fiber_length(lmt, p)
    tol = p.newton_tolerance
    return solver.solve(make_residual, 0.5 * (lo + hi), lo, hi, tol, tol)


def outputs(L, lmt, a, p, curves):
    """Tendon force F^T, fibre force components F^CE and F^PE [N], and pennation cos at L.

    Evaluated without derivatives (once per step)."""
    Lc = np.sqrt(L * L - p.w2)  # L^M cos(alpha)
    fse = curves.tendon_force_length((lmt * p.inv_Ls - _ONE) - Lc * p.inv_Ls, p)[0]
    fpe = curves.passive_force_length(np.minimum(L * p.inv_Lo, _LN_MAX), p)[0]
    tendon = p.max_isometric_force * fse
    passive = p.max_isometric_force * fpe
    cos = Lc / L
    return tendon, tendon / cos - passive, passive, cos
