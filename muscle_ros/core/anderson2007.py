"""The seed's curves (Anderson 2007), normalised, each returned with its derivative.

Every curve family module has the same five functions, vectorised over muscles; `p` holds the
group's parameters as arrays (attributes named as in params.py):

- active_force_length(lN, p) -> (F_L, dF_L/dlN)          lN = L^M / L_o^M
- passive_force_length(lN, p) -> (F_PE/F_o, d/dlN)
- tendon_force_length(strain, p) -> (F^T/F_o, d/dstrain)  strain = L^T / L_s^T - 1
- force_velocity(vN, a, p) -> F_V                         vN = dL^M/dt / (V_max L_o^M), lengthening > 0
- fiber_velocity(ft, a, p) -> (vN, dvN/dft)              ft = F~ of Eq 43, the inverse of force_velocity

These run several times per muscle-bank step (core/elastic.py's Newton), so they are written for
few numpy calls: constants are folded and held as 0-d arrays (numpy combines an array with a 0-d
array ~0.15 µs faster than with a Python float at N = 100).
"""
from __future__ import annotations

import math

import numpy as np

NAME = "anderson2007"

FL_SHAPE = 17.33  # Eq 10
FV_MAX = 1.8  # Eq 11: F_V -> 1.8 for fast lengthening, 0 for fast shortening; F_V(0) = 0.9
PE_SCALE, PE_RATE, PE_SHIFT = 3e4, 6.0, 3.2  # Eq 12
# Eq 45 replaced: the exact inverse of Eq 11 is used on F~ in [5 %, 95 %] of 1.8 (|vN| <= 2.944)
# and continued linearly (C1) outside, so that every F~ gives a finite velocity.
FV_INVERSE_BAND = (0.05 * FV_MAX, 0.95 * FV_MAX)

# The same constants as 0-d arrays, folded: Eq 12 is exp(6 lN + ln 3e4 - 6 * 3.2).
_ZERO, _ONE = np.array(0.0), np.array(1.0)
_FL_NEG, _FL_SLOPE = np.array(-FL_SHAPE), np.array(-3.0 * FL_SHAPE)
_PE_RATE, _PE_OFFSET = np.array(PE_RATE), np.array(math.log(PE_SCALE) - PE_RATE * PE_SHIFT)
_FV_MAX = np.array(FV_MAX)
_FV_LO, _FV_HI = (np.array(b) for b in FV_INVERSE_BAND)


def active_force_length(lN, p):
    """Eq 10, with its misprints corrected (ERRATA): F_L = exp(-17.33 |lN - 1|^3)."""
    d = lN - _ONE
    ad = np.abs(d)
    d_ad = d * ad
    f = np.exp(d_ad * d * _FL_NEG)  # d |d| d = |d|^3
    return f, d_ad * f * _FL_SLOPE


def passive_force_length(lN, p):
    """Eq 12 divided by F_o: 3e4 exp(6 (lN - 3.2)); never zero (5.6 % of F_o at L_o)."""
    f = np.exp(lN * _PE_RATE + _PE_OFFSET)
    return f, f * _PE_RATE


def derived(p):
    """Parameter-only constants of these curves (none: their shapes are fixed)."""
    return {}


def tendon_force_length(strain, p):
    """Eqs 30-35 divided by F_o: linear tendon, strain / fmax_tendon_strain; slack (0) below L_s."""
    e0 = p.fmax_tendon_strain
    return np.maximum(strain, _ZERO) / e0, (strain > _ZERO) / e0


def force_velocity(vN, a, p):
    """Eq 11 as printed: F_V = 1.8 - 1.8 / (1 + exp(vN)); F_V(0) = 0.9 (not 1)."""
    return FV_MAX - FV_MAX / (1.0 + np.exp(vN))


def fiber_velocity(ft, a, p):
    """Inverse of Eq 11 (replaces Eq 45): vN = ln(F~ / (1.8 - F~)), linear outside FV_INVERSE_BAND."""
    fc = np.minimum(np.maximum(ft, _FV_LO), _FV_HI)
    rest = _FV_MAX - fc
    slope = _FV_MAX / (fc * rest)
    return np.log(fc / rest) + slope * (ft - fc), slope
