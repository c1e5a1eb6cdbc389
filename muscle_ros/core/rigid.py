"""Models 1a, 1b, 2a and 2b: inextensible tendon, closed-form force (Eqs 1-25).

Each function returns (F^T, F^CE, F^PE [N], L^M [m], dL^M/dt [m/s], cos alpha) for one muscle
(`q`, its parameter row). The 'a' models are the 'b' models with w = 0 (no pennation).
"""

from __future__ import annotations

from ..jit import jit_inline
from . import curves, pennation
from .columns import FO, IGNORES_LENGTH, INV_LO, LS, VMAX_LO, W
from .elastic import LN_MAX


@jit_inline
def activation_only(a, lmt, vmt, q):
    """Models 1a and 1b. 1b: F^T = a F_o cos(alpha) (Eq 2, cos alpha from Eq 6), 0 when slack.
    1a (Eq 1: F^T = a F_o) is the muscle with w = 0 and L_s = 0."""
    L, cos, v = pennation.rigid_tendon(lmt, vmt, q[LS], q[W])
    if q[IGNORES_LENGTH] != 0.0:
        cos = 1.0
    active = a * q[FO]
    return active * cos, active, 0.0, L, v, cos


@jit_inline
def force_length_velocity(a, lmt, vmt, q):
    """Models 2a (Eqs 8-14) and 2b (Eqs 15-22): F^T = (F^CE + F^PE) cos(alpha),
    F^CE = a F_o F_L F_V (Eq 9), F^PE = F_o f_PE (Eq 12); a negative fibre force (fast shortening
    beyond a curve's extrapolation) is floored at 0: a tendon cannot push."""
    L, cos, v = pennation.rigid_tendon(lmt, vmt, q[LS], q[W])
    lN = min(L * q[INV_LO], LN_MAX)
    fal = curves.active_fl(lN, q)[0]
    fpe = curves.passive_fl(lN, q)[0]
    fv = curves.fv(v / q[VMAX_LO], a, q)
    active = q[FO] * a * fal * fv
    passive = q[FO] * fpe
    return max((active + passive) * cos, 0.0), active, passive, L, v, cos
