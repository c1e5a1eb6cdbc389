"""The curve families behind one interface: each muscle's row says which (rows.FAMILY).

Every family module (anderson2007.py, thelen2003.py) has the same five compiled scalar functions,
`q` being the muscle's parameter row (rows.py):

- active_fl(lN, q) -> (F_L, dF_L/dlN)               lN = L^M / L_o^M
- passive_fl(lN, q) -> (F^PE/F_o, d/dlN)
- tendon_fl(strain, q) -> (F^T/F_o, d/dstrain)      strain = L^T / L_s^T - 1
- fv(vN, a, q) -> F_V                                vN = dL^M/dt / (V_max L_o^M), lengthening > 0
- fv_inverse(ft, a, q) -> (vN, dvN/dft)              ft = F~ of Eq 43, the inverse of fv

and the same five over numpy arrays (`elementwise`) under their long names, for tests, plots and
notebooks: active_force_length, passive_force_length, tendon_force_length, force_velocity,
fiber_velocity.
"""

from __future__ import annotations

from ..jit import jit_inline
from . import anderson2007 as _seed
from . import thelen2003 as _thelen
from .columns import FAMILY, THELEN2003


@jit_inline
def active_fl(lN, q):
    if q[FAMILY] == THELEN2003:
        return _thelen.active_fl(lN, q)
    return _seed.active_fl(lN, q)


@jit_inline
def passive_fl(lN, q):
    if q[FAMILY] == THELEN2003:
        return _thelen.passive_fl(lN, q)
    return _seed.passive_fl(lN, q)


@jit_inline
def tendon_fl(strain, q):
    if q[FAMILY] == THELEN2003:
        return _thelen.tendon_fl(strain, q)
    return _seed.tendon_fl(strain, q)


@jit_inline
def fv(vN, a, q):
    if q[FAMILY] == THELEN2003:
        return _thelen.fv(vN, a, q)
    return _seed.fv(vN, a, q)


@jit_inline
def fv_inverse(ft, a, q):
    if q[FAMILY] == THELEN2003:
        return _thelen.fv_inverse(ft, a, q)
    return _seed.fv_inverse(ft, a, q)
