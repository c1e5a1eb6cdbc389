"""A vectorised, safeguarded Newton solve for one scalar unknown per muscle.

Newton's step is taken when it stays inside the bracket that the iterates have proved so far, and
bisection otherwise (Numerical Recipes' rtsafe, vectorised), so it cannot diverge: each iterate
either converges quadratically or halves the bracket. A muscle stops changing once its step is
below tolerance, so its result does not depend on the other muscles of the bank. Muscles still
unconverged after `FULL_ARRAY_ITERATIONS` go on alone, so one hard muscle does not slow the rest.
"""
from __future__ import annotations

import numpy as np

FULL_ARRAY_ITERATIONS = 4
MAX_ITERATIONS = 60


def solve(residual, x0, lo, hi, tol):
    """Find x in [lo, hi] with residual(x, idx) = (R, dR/dx) crossing zero, R(lo) < 0 < R(hi).

    `residual(x, idx)` evaluates the muscles `idx` (None = all). Where no sign change is found
    the result converges to the bound (a clamped state). Returns (x, converged mask); `lo`, `hi`
    are used as work arrays and overwritten.
    """
    x = np.minimum(np.maximum(x0, lo), hi)
    done = np.zeros(x.shape, bool)
    for _ in range(FULL_ARRAY_ITERATIONS):
        step = _iterate(residual, x, lo, hi, None, done)
        done |= step <= tol
        if done.all():
            return x, done
    active = np.flatnonzero(~done)
    for _ in range(MAX_ITERATIONS - FULL_ARRAY_ITERATIONS):
        xs, los, his = x[active], lo[active], hi[active]
        step = _iterate(residual, xs, los, his, active, None)
        x[active], lo[active], hi[active] = xs, los, his
        active = active[step > tol[active]]
        if active.size == 0:
            return x, np.ones(x.shape, bool)
    converged = np.ones(x.shape, bool)
    converged[active] = False
    return x, converged


def _iterate(residual, x, lo, hi, idx, frozen):
    """One safeguarded Newton iteration in place on x, lo, hi (not on `frozen`); returns |dx|."""
    r, dr = residual(x, idx)
    positive = r > 0.0
    np.copyto(hi, x, where=positive)
    np.copyto(lo, x, where=~positive)
    newton = x - r / dr
    inside = (newton >= lo) & (newton <= hi)  # False for NaN and for steps that leave the bracket
    np.copyto(newton, 0.5 * (lo + hi), where=~inside)
    step = np.abs(newton - x)
    if frozen is None:
        x[...] = newton
    else:
        np.copyto(x, newton, where=~frozen)
    return step
