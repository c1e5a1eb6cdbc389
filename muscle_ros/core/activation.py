"""First-order activation dynamics, with OpenSim 4.6 Thelen2003Muscle's time constants.

    da/dt = (u - a) / tau(a, u)
    tau = tau_act (0.5 + 1.5 a)        if u > a   (activation)
    tau = tau_deact / (0.5 + 1.5 a)    otherwise  (deactivation)

Excitation u is clamped to [min_activation, 1], so a stays in [min_activation, 1] (OpenSim clamps
a and lets u below min_activation drive the state further down; the force is the same).
"""

from __future__ import annotations

import math

from ..jit import jit_inline


@jit_inline
def time_constant(a, u, tau_act, tau_deact):
    """tau(a, u) [s] of Thelen 2003 (OpenSim 4.6)."""
    scale = 0.5 + 1.5 * a
    if u > a:
        return tau_act * scale
    return tau_deact / scale


@jit_inline
def exponential_midpoint(a, u, h, tau_act, tau_deact):
    """Decay rate 1/tau [1/s] frozen at the step's midpoint, for a(s) = u + (a - u) exp(-s rate).

    Second-order accurate, unconditionally stable and monotone: a moves towards u without
    overshooting it, at any step h [s]. `u` must already be clamped to [min_activation, 1].
    """
    rate0 = 1.0 / time_constant(a, u, tau_act, tau_deact)
    a_mid = u + (a - u) * math.exp(-0.5 * h * rate0)
    return 1.0 / time_constant(a_mid, u, tau_act, tau_deact)
