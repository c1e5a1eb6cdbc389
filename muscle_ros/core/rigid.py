"""Models 1a, 1b, 2a and 2b: inextensible tendon, closed-form force (Eqs 1-25).

Each function returns (F^T, F^CE, F^PE [N], L^M [m], dL^M/dt [m/s], cos alpha). The 'a' models are
the 'b' models with w = 0 (no pennation).
"""
from __future__ import annotations

import numpy as np

from . import pennation
from .elastic import LN_MAX


def activation_only(a, lmt, vmt, p):
    """Models 1a and 1b. 1b: F^T = a F_o cos(alpha) (Eq 2, cos alpha from Eq 6), 0 when slack.
    1a (Eq 1: F^T = a F_o) is the group with w = 0 and L_s = 0."""
    L, cos, v = pennation.rigid_tendon(lmt, vmt, p.tendon_slack_length, p.w)
    cos = np.where(p.ignores_length, 1.0, cos)
    active = a * p.max_isometric_force
    return active * cos, active, 0.0 * active, L, v, cos


def force_length_velocity(a, lmt, vmt, p, curves):
    """Models 2a (Eqs 8-14) and 2b (Eqs 15-22): F^T = (F^CE + F^PE) cos(alpha),
    F^CE = a F_o F_L F_V (Eq 9), F^PE = F_o f_PE (Eq 12); a negative fibre force (fast shortening
    beyond a curve's extrapolation) is floored at 0: a tendon cannot push."""
    L, cos, v = pennation.rigid_tendon(lmt, vmt, p.tendon_slack_length, p.w)
    lN = np.minimum(L * p.inv_Lo, LN_MAX)
    fal = curves.active_force_length(lN, p)[0]
    fpe = curves.passive_force_length(lN, p)[0]
    fv = curves.force_velocity(v / p.vmax_lo, a, p)
    active = p.max_isometric_force * a * fal * fv
    passive = p.max_isometric_force * fpe
    return np.maximum((active + passive) * cos, 0.0), active, passive, L, v, cos
