"""Tensor-product cubic B-splines: the fit (scipy, offline) and the compiled evaluation kernel.

A muscle's L^MT is a cubic B-spline over the D coordinates it spans (CEINMS-RT's MTUSpline does the
same on a uniform grid): L(q) = sum_k C[k_1..k_D] prod_d B_{k_d}(q_d), with one knot vector per
coordinate. The fit interpolates L^MT at the nodes of a regular grid (not-a-knot end conditions,
scipy.interpolate.make_interp_spline applied along each axis in turn: tensor-product interpolation
is separable). The kernel evaluates L and its analytic gradient dL/dq for every muscle in one call:
four non-zero basis functions per coordinate (Cox-de Boor, Piegl & Tiller A2.2), then the 4^D local
coefficients are contracted one coordinate at a time, carrying the value and the partial derivatives.
"""
from __future__ import annotations

import numpy as np

from ..jit import jit

DEGREE = 3
MAX_DIMENSIONS = 6  # coordinates per muscle (CEINMS-RT allows 8; 4^6 local coefficients is the cost bound)


def knot_vector(x, breaks=()) -> np.ndarray:
    """Not-a-knot cubic knots for nodes x, with a knot of multiplicity 4 (the spline may jump)
    at each break: x holds, around each break b, the nodes b - eps and b + eps (at least 4 nodes
    on each side)."""
    x = np.asarray(x, float)
    pieces = np.split(x, np.searchsorted(x, np.asarray(breaks, float)))
    ends = [x[0], *breaks, x[-1]]
    t = [ends[0]] * 4
    for piece, right in zip(pieces, ends[1:]):
        if len(piece) < 4:
            raise ValueError(f"a piece of the spline between breaks has {len(piece)} nodes, at least 4 are needed")
        t += list(piece[2:-2]) + [right] * 4
    return np.array(t)


def fit_coefficients(nodes: list, values: np.ndarray, breaks=None):
    """(knot vectors, coefficient array) of the interpolating cubic spline through `values`
    (shape = lengths of `nodes`, one node array per coordinate, at least 4 nodes each); breaks:
    per coordinate, where the spline may jump (see knot_vector)."""
    from scipy.interpolate import make_interp_spline

    breaks = [()] * len(nodes) if breaks is None else breaks
    coefficients = np.asarray(values, float)
    knots = []
    for axis, (x, b) in enumerate(zip(nodes, breaks)):
        spline = make_interp_spline(np.asarray(x, float), coefficients, k=DEGREE, t=knot_vector(x, b), axis=axis)
        knots.append(spline.t)
        coefficients = spline.c if axis == 0 else np.moveaxis(spline.c, 0, axis)
    return knots, coefficients


@jit
def _span(t, n_coef, x):
    """Index s in [3, n_coef - 1] with t[s] <= x < t[s + 1] (the last span for x at the end)."""
    lo, hi = DEGREE, n_coef
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@jit
def _basis(t, s, x, b, db):
    """The 4 non-zero cubic basis functions B_{s-3..s}(x) into b, their derivatives into db."""
    left = np.empty(4)
    right = np.empty(4)
    n = np.zeros(4)
    n2 = np.zeros(3)
    n[0] = 1.0
    for j in range(1, 4):
        left[j] = x - t[s + 1 - j]
        right[j] = t[s + j] - x
        saved = 0.0
        for r in range(j):
            temp = n[r] / (right[r + 1] + left[j - r])
            n[r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        n[j] = saved
        if j == 2:
            n2[0], n2[1], n2[2] = n[0], n[1], n[2]  # degree 2: B_{s-2..s,2}
    for k in range(4):
        i = s - 3 + k  # dB_{i,3} = 3 (B_{i,2} / (t[i+3] - t[i]) - B_{i+1,2} / (t[i+4] - t[i+1]))
        lower = n2[k - 1] / (t[i + 3] - t[i]) if k >= 1 else 0.0
        upper = n2[k] / (t[i + 4] - t[i + 1]) if k <= 2 else 0.0
        b[k] = n[k]
        db[k] = 3.0 * (lower - upper)


@jit
def evaluate_splines(q, ndim, coords, knot_offset, knot_count, knots, coef_offset, coef_stride, coefs, lmt, dl_dq, work):
    """L^MT [m] of every muscle into lmt and dL/dq into dl_dq (muscles x coordinates, zeroed for
    coordinates a muscle does not span), at the pose q (already inside every knot range).

    Per muscle m: ndim[m] coordinates coords[m, :ndim[m]] (indices into q); coordinate d's knots
    are knots[knot_offset[m, d] : + knot_count[m, d]]; the coefficient of local index (k_1..k_D) is
    coefs[coef_offset[m] + sum_d k_d coef_stride[m, d]]. work: (MAX_DIMENSIONS + 1) x 4^MAX_DIMENSIONS.
    """
    b = np.empty((MAX_DIMENSIONS, 4))
    db = np.empty((MAX_DIMENSIONS, 4))
    first = np.empty(MAX_DIMENSIONS, np.int64)
    dl_dq[:, :] = 0.0
    for m in range(ndim.shape[0]):
        dims = ndim[m]
        for d in range(dims):
            t = knots[knot_offset[m, d]: knot_offset[m, d] + knot_count[m, d]]
            x = q[coords[m, d]]
            s = _span(t, knot_count[m, d] - DEGREE - 1, x)
            _basis(t, s, x, b[d], db[d])
            first[d] = s - DEGREE
        n = 4 ** dims
        for i in range(n):  # gather the local 4^D block, the last coordinate fastest
            rem, off = i, coef_offset[m]
            for d in range(dims - 1, -1, -1):
                off += (first[d] + (rem & 3)) * coef_stride[m, d]
                rem >>= 2
            work[0, i] = coefs[off]
        for d in range(dims - 1, -1, -1):  # contract coordinate d: value, dL/dq_d, and the dL/dq_c already formed
            n //= 4
            for i in range(n):
                value = 0.0
                slope = 0.0
                for k in range(4):
                    a = work[0, 4 * i + k]
                    value += b[d, k] * a
                    slope += db[d, k] * a
                for c in range(d + 1, dims):
                    acc = 0.0
                    for k in range(4):
                        acc += b[d, k] * work[1 + c, 4 * i + k]
                    work[1 + c, i] = acc
                work[0, i] = value
                work[1 + d, i] = slope
        lmt[m] = work[0, 0]
        for d in range(dims):
            dl_dq[m, coords[m, d]] = work[1 + d, 0]


@jit
def clamp_pose(q, lower, upper, out, clamped):
    """out = q clamped to [lower, upper]; clamped[j] = 1 where coordinate j was outside."""
    for j in range(q.shape[0]):
        x = q[j]
        if x < lower[j]:
            out[j] = lower[j]
            clamped[j] = 1
        elif x > upper[j]:
            out[j] = upper[j]
            clamped[j] = 1
        else:
            out[j] = x
            clamped[j] = 0
