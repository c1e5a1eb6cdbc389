"""A safeguarded Newton iteration for one scalar unknown (one muscle's stage).

Newton's step is taken when it stays inside the bracket that the iterates have proved so far, and
bisection otherwise (Numerical Recipes' rtsafe), so it cannot diverge: each iterate either
converges quadratically or halves the bracket. The caller evaluates its residual R(x), dR/dx and
calls `update` until it reports done (at most MAX_ITERATIONS times). The iteration ends:

- with a Newton step (inside the bracket) no longer than `accept`, taken without evaluating the
  residual again. Newton's error after a step s is e = K s^2 (1 + O(s)),
  K = |R''| / (2 |R'|) near the root, so the result is within K accept^2 of the root;
- with any step (Newton or bisection) no longer than `tol` (a root at a kink or at a bound).
"""

from __future__ import annotations

from ..jit import jit_inline

MAX_ITERATIONS = 60


@jit_inline
def update(x, r, dr, lo, hi, tol, accept):
    """One safeguarded Newton iteration at x with R(x) = r, R'(x) = dr, root bracketed by
    R(lo) < 0 < R(hi): returns (next x, lo, hi, done). Where no sign change exists the iterates
    converge to the bound (a clamped state)."""
    if r > 0.0:
        hi = x
    else:
        lo = x
    newton = x - r / dr
    if newton >= lo and newton <= hi:  # False for NaN and for steps that leave the bracket
        return newton, lo, hi, abs(newton - x) <= accept
    middle = 0.5 * (lo + hi)
    return middle, lo, hi, abs(middle - x) <= tol
