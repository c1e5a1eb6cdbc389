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
"""
from __future__ import annotations

import math

import numpy as np

from . import solver

GAMMA = 1.0 - math.sqrt(0.5)
# Floor of a*F_L in Eq 43's denominator: keeps F~ finite where F_L is vanishingly small (the seed's
# F_L is 3e-8 at L^M = 0). It only acts below F_L = 0.1 at the minimum activation 0.01.
AFL_FLOOR = 1e-3
TOLERANCE = 1e-11  # Newton tolerance on the fibre length, relative to L_o
# Curves are evaluated at L^M / L_o <= LN_MAX: beyond it a fibre has torn, and the passive
# exponentials would overflow. Inputs that far out are flagged by the bank.
LN_MAX = 3.0


def fiber_velocity(L, lmt, a, p, curves):
    """dL^M/dt [m/s] at fibre length L [m] (Eqs 39-44) and its derivative d(dL^M/dt)/dL^M [1/s].

    Also returns cos(alpha), d cos(alpha)/dL and the normalised tendon and passive forces.
    """
    sin = p.w / L
    cos = np.sqrt(1.0 - sin * sin)
    inv_cos = 1.0 / cos
    strain = (lmt - L * cos) * p.inv_Ls - 1.0
    fse, dfse = curves.tendon_force_length(strain, p)
    lN_raw = L * p.inv_Lo
    lN = np.minimum(lN_raw, LN_MAX)
    dlN = (lN_raw < LN_MAX) * p.inv_Lo
    fal, dfal = curves.active_force_length(lN, p)
    fpe, dfpe = curves.passive_force_length(lN, p)
    fm = fse * inv_cos - fpe
    afl_raw = a * fal
    afl = np.maximum(afl_raw, AFL_FLOOR)
    ft = fm / afl
    vN, dvN = curves.fiber_velocity(ft, a, p)
    # d/dL: d(L cos)/dL = 1/cos, d(1/cos)/dL = -sin^2 / (L cos^3) (constant width, Eq 3)
    dinv_cos = -(sin * sin) * inv_cos * inv_cos * inv_cos / L
    dfm = -dfse * inv_cos * inv_cos * p.inv_Ls + fse * dinv_cos - dfpe * dlN
    dafl = (afl_raw > AFL_FLOOR) * (a * dfal * dlN)
    dft = (dfm - ft * dafl) / afl
    dcos = sin * sin * inv_cos / L
    return p.vmax_lo * vN, p.vmax_lo * dvN * dft, cos, dcos, fse, fpe


def slack_fiber_length(lmt, p):
    """Fibre length [m] at which the tendon is exactly at its slack length, floored at L_min."""
    along = np.maximum(lmt - p.tendon_slack_length, 0.0)
    return np.maximum(np.sqrt(along * along + p.w * p.w), p.min_fiber_length)


def _stage(c, beta, lmt, a, x0, p, curves):
    """Solve x = c + beta * dL^M/dt(x) per muscle (one implicit SDIRK stage)."""

    def residual(x, idx):
        q = p if idx is None else p.take(idx)
        cc, ll, aa = (c, lmt, a) if idx is None else (c[idx], lmt[idx], a[idx])
        v, dv = fiber_velocity(x, ll, aa, q, curves)[:2]
        return (x - cc) / beta - v, 1.0 / beta - dv

    lo = p.min_fiber_length.copy()
    hi = np.maximum(slack_fiber_length(lmt, p), c)
    return solver.solve(residual, x0, lo, hi, TOLERANCE * p.optimal_fiber_length)


def step(L, v_prev, lmt0, lmt1, a_stage, a1, h, p, curves):
    """Advance fibre length L [m] over h [s]; returns (L, dL^M/dt, converged mask).

    lmt0, lmt1: L^MT at the start and end of the step (linear in between); a_stage, a1: activation
    at t + gamma h and t + h; v_prev: the previous step's fibre velocity (Newton predictor only).
    """
    beta = GAMMA * h
    lmt_stage = lmt0 + GAMMA * (lmt1 - lmt0)
    y1, ok1 = _stage(L, beta, lmt_stage, a_stage, L + beta * v_prev, p, curves)
    v1 = (y1 - L) / beta
    c2 = L + (1.0 - GAMMA) * h * v1
    y2, ok2 = _stage(c2, beta, lmt1, a1, L + h * v1, p, curves)
    return y2, (y2 - c2) / beta, ok1 & ok2


def equilibrium(lmt, vmt, a, p, curves):
    """Fibre length [m] where dF^T/dt = 0 (Eq 37): dL^M/dt = dL^MT/dt cos(alpha) (Eq 22).

    Where the musculotendon shortens faster than a slack fibre can, the result is the slack length.
    """

    def residual(x, idx):
        q = p if idx is None else p.take(idx)
        ll, vv, aa = (lmt, vmt, a) if idx is None else (lmt[idx], vmt[idx], a[idx])
        v, dv, cos, dcos = fiber_velocity(x, ll, aa, q, curves)[:4]
        return vv * cos - v, vv * dcos - dv

    lo = p.min_fiber_length.copy()
    hi = slack_fiber_length(lmt, p)
    return solver.solve(residual, 0.5 * (lo + hi), lo, hi, TOLERANCE * p.optimal_fiber_length)


def outputs(L, lmt, a, p, curves):
    """Tendon force F^T, fibre force components F^CE and F^PE [N], and pennation cos at L."""
    _, _, cos, _, fse, fpe = fiber_velocity(L, lmt, a, p, curves)
    tendon = p.max_isometric_force * fse
    passive = p.max_isometric_force * fpe
    return tendon, tendon / cos - passive, passive, cos
