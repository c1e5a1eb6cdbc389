"""Pennation at constant width (Anderson (2007) Eqs 3-6, 16-22).

w = L_o^M sin(alpha_o) (Eq 4) stays constant (Eq 3: w = L^M sin alpha). Models without pennation
('a' models) use w = 0, for which every formula below reduces to the unpennated one.
"""

from __future__ import annotations

import math

from ..jit import jit_inline

TINY_LENGTH = 1e-300  # keeps 0/0 finite for an unpennated, slack rigid musculotendon


def width(optimal_fiber_length, pennation_angle_at_optimal):
    """Eq 4: w = L_o^M sin(alpha_o) [m]."""
    return optimal_fiber_length * math.sin(pennation_angle_at_optimal)


def minimum_fiber_length(optimal_fiber_length, w, maximum_pennation_angle):
    """Shortest fibre allowed for an elastic tendon [m]: where alpha reaches its maximum (OpenSim's
    clamp), and never below 1 % of L_o (an unpennated fibre cannot reach zero length)."""
    return max(w / math.sin(maximum_pennation_angle), 0.01 * optimal_fiber_length)


@jit_inline
def angle(w, fiber_length):
    """alpha [rad] of a fibre of length L^M [m] (> 0) at width w [m]: asin(w / L^M) (Eq 3); at small
    angles better conditioned than the arccosine of cos(alpha), and cheaper to compute."""
    return math.asin(min(w / fiber_length, 1.0))


@jit_inline
def rigid_tendon(lmt, vmt, tendon_slack_length, w):
    """Fibre length L^M [m], cos(alpha) and fibre velocity [m/s] for an inextensible tendon.

    L^M cos(alpha) = L^MT - L_s (Eq 16) and Eq 3 give L^M = sqrt(w^2 + (L^MT - L_s)^2) (Eq 17 with
    Eq 6); dL^M/dt = dL^MT/dt cos(alpha) (Eq 22). A slack musculotendon (L^MT <= L_s) has
    cos(alpha) = 0, so it transmits no force.
    """
    along = max(lmt - tendon_slack_length, 0.0)
    fiber_length = max(math.sqrt(w * w + along * along), TINY_LENGTH)
    cos_alpha = along / fiber_length
    return fiber_length, cos_alpha, vmt * cos_alpha
