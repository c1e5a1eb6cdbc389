"""The curves of Anderson (2007), normalised, each returned with its derivative.

Compiled scalar functions with the interface of curves.py (`q`, the muscle's parameter row, is
read only for the tendon's strain at F_o); the long names are the same curves over arrays.
"""

from __future__ import annotations

import functools
import math

from ..jit import jit_inline
from .columns import E0, row_of
from .elementwise import elementwise
from .params import DEFAULTS_BY_CURVES

NAME = "anderson2007"

FL_SHAPE = 17.33  # Eq 10
FV_MAX = 1.8  # Eq 11: F_V -> 1.8 for fast lengthening, 0 for fast shortening; F_V(0) = 0.9
PE_SCALE, PE_RATE, PE_SHIFT = 3e4, 6.0, 3.2  # Eq 12
# Eq 45 replaced: the exact inverse of Eq 11 is used on F~ in [5 %, 95 %] of 1.8 (|vN| <= 2.944)
# and continued linearly (C1) outside, so that every F~ gives a finite velocity.
FV_INVERSE_BAND = (0.05 * FV_MAX, 0.95 * FV_MAX)

# Folded constants: Eq 12 is exp(6 lN + ln 3e4 - 6 * 3.2).
_FL_NEG, _FL_SLOPE = -FL_SHAPE, -3.0 * FL_SHAPE
_PE_OFFSET = math.log(PE_SCALE) - PE_RATE * PE_SHIFT
_FV_LO, _FV_HI = FV_INVERSE_BAND


@jit_inline
def active_fl(lN, q):
    """Eq 10, with its misprints corrected: F_L = exp(-17.33 |lN - 1|^3) (the models page of the
    manual, docs/models.md)."""
    d = lN - 1.0
    d_ad = d * abs(d)
    f = math.exp(d_ad * d * _FL_NEG)  # d |d| d = |d|^3
    return f, d_ad * f * _FL_SLOPE


@jit_inline
def passive_fl(lN, q):
    """Eq 12 divided by F_o: 3e4 exp(6 (lN - 3.2)); never zero (5.6 % of F_o at L_o)."""
    f = math.exp(lN * PE_RATE + _PE_OFFSET)
    return f, f * PE_RATE


@jit_inline
def tendon_fl(strain, q):
    """Eqs 30-35 divided by F_o: linear tendon, strain / fmax_tendon_strain; slack (0) below L_s."""
    if strain > 0.0:
        return strain / q[E0], 1.0 / q[E0]
    return 0.0, 0.0


@jit_inline
def fv(vN, a, q):
    """Eq 11 as printed: F_V = 1.8 - 1.8 / (1 + exp(vN)); F_V(0) = 0.9 (not 1)."""
    return FV_MAX - FV_MAX / (1.0 + math.exp(vN))


@jit_inline
def fv_inverse(ft, a, q):
    """Inverse of Eq 11 (replaces Eq 45): vN = ln(F~ / (1.8 - F~)), linear outside FV_INVERSE_BAND."""
    fc = min(max(ft, _FV_LO), _FV_HI)
    rest = FV_MAX - fc
    slope = FV_MAX / (fc * rest)
    return math.log(fc / rest) + slope * (ft - fc), slope


@functools.cache
def default_row():
    """The row these curves read (only E0) for a muscle with the default parameters."""
    return row_of(DEFAULTS_BY_CURVES[NAME])


active_force_length = elementwise(active_fl, default_row)
passive_force_length = elementwise(passive_fl, default_row)
tendon_force_length = elementwise(tendon_fl, default_row)
force_velocity = elementwise(fv, default_row)
fiber_velocity = elementwise(fv_inverse, default_row)
