"""OpenSim 4.6 Thelen2003Muscle curves (Thelen 2003, as implemented in opensim-core's
Thelen2003Muscle.cpp), normalised: compiled scalar functions with the interface of curves.py,
reading their shape constants from the muscle's parameter row `q` (rows.py, made by `derived`);
the long names are the same curves over arrays.

In fv_inverse, ft = Fm / (a fal) with Fm = fse/cos(alpha) - fpe. Thelen's force-velocity relation
depends on activation (c = 0.25 + 0.75 a) and, in OpenSim, only on the ratio ft = Fm/(a fal):
calcdlceN's b is proportional to a fal in both branches.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..jit import jit_inline, jit_noalloc
from .columns import (
    FV_BAND_TOP,
    FV_INV_AF,
    FV_K2,
    FV_K2_FLEN,
    INV_KSHAPE_ACTIVE,
    PASSIVE_RATE,
    PASSIVE_SCALE,
    PASSIVE_SLOPE,
    TENDON_KLIN,
    TOE_RATE,
    TOE_SLOPE,
    TOE_STRAIN,
    row_of,
)
from .elementwise import elementwise
from .params import validate_muscle

NAME = "thelen2003"

# Tendon (Thelen 2003's force-strain curve, OpenSim calcfse): exponential toe up to strain eToe, where the force is
# FTOE, then linear with slope klin; eToe and klin make the curve C1 with fse(e0T) = 1.
KTOE = 3.0
FTOE = 0.33
_E3 = math.exp(KTOE)
TOE_STRAIN_PER_E0 = (99.0 * _E3) / (166.0 * _E3 - 67.0)  # eToe / e0T = 0.6090...
TOE_SCALE = FTOE / (_E3 - 1.0)
FV_SLOPE_C = 0.75  # c = 0.25 + 0.75 a (Thelen 2003 Eq 6, as cited in OpenSim calcdlceN)


def derived(p):
    """Parameter-only constants of these curves (rows.COLUMNS names), from one muscle's parameters."""
    e0 = p["fmax_tendon_strain"]
    etoe = TOE_STRAIN_PER_E0 * e0
    inv_af = 1.0 / p["af"]
    k2 = (2.0 + 2.0 * inv_af) / (p["flen"] - 1.0)
    passive_rate = p["kshape_passive"] / p["fmax_muscle_strain"]
    with np.errstate(over="ignore"):  # a shape so steep that exp overflows: scale 0
        passive_scale = 1.0 / (np.exp(p["kshape_passive"]) - 1.0)
    return {
        "inv_kshape_active": 1.0 / p["kshape_active"],
        "passive_rate": passive_rate,
        "passive_scale": passive_scale,
        "passive_slope": passive_rate * passive_scale,
        "toe_strain": etoe,
        "toe_rate": KTOE / etoe,
        "toe_slope": TOE_SCALE * KTOE / etoe,
        "tendon_klin": 0.67 / (e0 - etoe),
        "fv_inv_af": inv_af,
        "fv_k2": k2,
        "fv_k2_flen": k2 * p["flen"],
        "fv_band_top": p["fv_linear_extrap_threshold"] * p["flen"],
    }


# The parameters each of derived()'s constants comes from.
DERIVED_FROM = {
    "inv_kshape_active": ("kshape_active",),
    "passive_rate": ("kshape_passive", "fmax_muscle_strain"),
    "passive_scale": ("kshape_passive",),
    "passive_slope": ("kshape_passive", "fmax_muscle_strain"),
    "toe_strain": ("fmax_tendon_strain",),
    "toe_rate": ("fmax_tendon_strain",),
    "toe_slope": ("fmax_tendon_strain",),
    "tendon_klin": ("fmax_tendon_strain",),
    "fv_inv_af": ("af",),
    "fv_k2": ("af", "flen"),
    "fv_k2_flen": ("af", "flen"),
    "fv_band_top": ("fv_linear_extrap_threshold", "flen"),
}


def non_finite_constants(p) -> list:
    """derived()'s constants that are not finite for one muscle's parameters (a value in range but
    too small or too large for the curves, a subnormal strain say), each with its parameters."""
    with np.errstate(all="ignore"):
        values = derived({k: np.float64(p[k]) for k in {n for names in DERIVED_FROM.values() for n in names}})
    return [(k, DERIVED_FROM[k]) for k, v in values.items() if not np.isfinite(v)]


@jit_inline
def active_fl(lN, q):
    """Thelen 2003's Gaussian active curve, OpenSim calcfal: fal = exp(-(lN - 1)^2 / KshapeActive)."""
    d = lN - 1.0
    g = q[INV_KSHAPE_ACTIVE]
    f = math.exp(-(d * d) * g)
    return f, (-2.0 * g) * d * f


@jit_inline
def passive_fl(lN, q):
    """Thelen 2003's passive curve, OpenSim calcfpe: (exp(kPE (lN - 1)/e0M) - 1)/(exp(kPE) - 1) for lN > 1, else 0."""
    e = math.exp(q[PASSIVE_RATE] * max(lN - 1.0, 0.0))
    return (e - 1.0) * q[PASSIVE_SCALE], q[PASSIVE_SLOPE] * e * (1.0 if lN > 1.0 else 0.0)


@jit_inline
def tendon_fl(strain, q):
    """Thelen 2003's tendon force-strain curve, OpenSim calcfse / calcDfseDtlN: 0 when slack, exponential toe for
    0 < strain <= eToe = 99 e0T e^3/(166 e^3 - 67), then klin (strain - eToe) + 0.33 with
    klin = 0.67/(e0T - eToe). The slope uses the C1 join: past eToe the toe's exponential is held at
    e^3, where its slope 0.33/(e^3 - 1) (3/eToe) e^3 equals klin."""
    x = max(strain, 0.0)
    xt = min(x, q[TOE_STRAIN])
    toe_exp = math.exp(q[TOE_RATE] * xt)
    f = TOE_SCALE * (toe_exp - 1.0) + q[TENDON_KLIN] * (x - xt)
    return f, q[TOE_SLOPE] * toe_exp * (1.0 if strain > 0.0 else 0.0)


@jit_noalloc
def _fv_branch(shortening, q):
    """Thelen 2003 Eq 7 as OpenSim's calcdlceN uses it, divided by a fal: b/(a fal) = alpha + beta ft;
    shortening (ft <= 1): 1 + ft/Af; lengthening: (2 + 2/Af)(Flen - ft)/(Flen - 1)."""
    s = 1.0 if shortening else 0.0
    alpha_l, k2 = q[FV_K2_FLEN], q[FV_K2]
    return alpha_l + (1.0 - alpha_l) * s, (q[FV_INV_AF] + k2) * s - k2


@jit_inline
def fv_inverse(ft, a, q):
    """OpenSim calcdlceN / calcDdlceDaFalFv (Thelen 2003 Eq 6): vN = c (ft - 1)/(b/(a fal)),
    c = 0.25 + 0.75 a, on 0 < ft < fv_linear_extrap_threshold Flen, extended linearly (C1)
    outside that band. Returns (vN, dvN/dft)."""
    c = 0.25 + FV_SLOPE_C * a
    fc = min(max(ft, 0.0), q[FV_BAND_TOP])
    alpha, beta = _fv_branch(fc <= 1.0, q)
    inv_d = 1.0 / (alpha + beta * fc)
    slope = c * (alpha + beta) * inv_d * inv_d
    return c * (fc - 1.0) * inv_d + slope * (ft - fc), slope


@jit_inline
def fv(vN, a, q):
    """Exact inverse of fv_inverse (including its linear extrapolation): ft = Fm/(a fal)
    = (c + alpha vN)/(c - beta vN) on the curve, linear below vN = -c (ft = 0) and above the
    velocity v0 at ft = fv_linear_extrap_threshold Flen."""
    c = 0.25 + FV_SLOPE_C * a
    f0 = q[FV_BAND_TOP]
    v0 = c * (f0 - 1.0) / (q[FV_K2_FLEN] - q[FV_K2] * f0)
    vc = min(max(vN, -c), v0)
    alpha, beta = _fv_branch(vc <= 0.0, q)
    fc = (c + alpha * vc) / (c - beta * vc)
    d = alpha + beta * fc
    return fc + (vN - vc) * d * d / (c * (alpha + beta))


@functools.cache
def default_row():
    """The row these curves read (the `derived` columns) for validate_muscle's default muscle
    (whose curves are anderson2007's, so its tendon strain at F_o is Anderson's)."""
    unit = {"max_isometric_force": 1.0, "optimal_fiber_length": 1.0, "tendon_slack_length": 1.0}
    return row_of(derived(validate_muscle("default", unit)))


active_force_length = elementwise(active_fl, default_row)
passive_force_length = elementwise(passive_fl, default_row)
tendon_force_length = elementwise(tendon_fl, default_row)
force_velocity = elementwise(fv, default_row)
fiber_velocity = elementwise(fv_inverse, default_row)
