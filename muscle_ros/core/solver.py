"""A vectorised, safeguarded Newton solve for one scalar unknown per muscle.

Newton's step is taken when it stays inside the bracket that the iterates have proved so far, and
bisection otherwise (Numerical Recipes' rtsafe, vectorised), so it cannot diverge: each iterate
either converges quadratically or halves the bracket.

A muscle stops once its step is small enough, so its result does not depend on the other muscles
of the bank (the iterates of a muscle that has stopped are frozen):

- a Newton step (inside the bracket) no longer than `accept` is taken and ends the iteration
  without evaluating the residual again. Newton's error after a step s is e = K s^2 (1 + O(s)),
  K = |R''| / (2 |R'|) near the root, so the result is within K accept^2 of the root;
- any step (Newton or bisection) no longer than `tol` ends it too (a root at a kink or at a bound).

The first `FULL_ARRAY_ITERATIONS` iterations run on the whole array while more than a
`SUBSET_FRACTION` of it is unconverged; then the unconverged muscles go on alone (their
parameters gathered once), so a few hard muscles do not slow the rest.
"""
from __future__ import annotations

import numpy as np

FULL_ARRAY_ITERATIONS = 4
MAX_ITERATIONS = 60
SUBSET_FRACTION = 0.25
_ZERO, _HALF = np.array(0.0), np.array(0.5)  # 0-d: faster than Python floats in ufuncs


def solve(make_residual, x0, lo, hi, tol, accept):
    """Find x in [lo, hi] with R(x) crossing zero, R(lo) < 0 < R(hi).

    `make_residual(idx)` returns a function x -> (R, dR/dx) for the muscles `idx` (None = all).
    `tol`, `accept`: per-muscle step lengths (see the module docstring). Where no sign change is
    found the result converges to the bound (a clamped state). Returns (x, converged mask); `lo`,
    `hi` are used as work arrays and overwritten.
    """
    n = x0.shape[0]
    x = np.minimum(np.maximum(x0, lo), hi)
    residual = make_residual(None)
    done = _iterate(residual, x, lo, hi, None, tol, accept)
    remaining = n - np.count_nonzero(done)
    iterations = 1
    while remaining and iterations < FULL_ARRAY_ITERATIONS and remaining > SUBSET_FRACTION * n:
        done |= _iterate(residual, x, lo, hi, done, tol, accept)
        remaining = n - np.count_nonzero(done)
        iterations += 1
    if not remaining:
        return x, done
    # The rest, alone: compact copies, iterated until each is done (a done muscle is frozen).
    active = np.flatnonzero(~done)
    residual = make_residual(active)
    xs, los, his, tols, accepts = x[active], lo[active], hi[active], tol[active], accept[active]
    dones = np.zeros(active.size, bool)
    while iterations < MAX_ITERATIONS:
        dones |= _iterate(residual, xs, los, his, dones, tols, accepts)
        iterations += 1
        if np.count_nonzero(dones) == active.size:
            break
    x[active] = xs
    done[active] = dones
    return x, done


def _iterate(residual, x, lo, hi, frozen, tol, accept):
    """One safeguarded Newton iteration in place on x, lo, hi (x not where `frozen`); returns the
    mask of the muscles whose iteration ended with this step."""
    r, dr = residual(x)
    positive = r > _ZERO
    np.copyto(hi, x, where=positive)
    np.copyto(lo, x, where=~positive)
    newton = x - r / dr
    inside = (newton >= lo) & (newton <= hi)  # False for NaN and for steps that leave the bracket
    step = np.abs(newton - x)
    done = step <= accept
    if np.count_nonzero(inside) != inside.size:  # some bisection steps (rare)
        outside = ~inside
        np.copyto(newton, _HALF * (lo + hi), where=outside)
        step = np.abs(newton - x)
        done &= inside
        done |= step <= tol
    if frozen is None:
        x[...] = newton
    else:
        np.copyto(x, newton, where=~frozen)
    return done
