"""EMG envelope to muscle activation, as CEINMS does it: delay, neural filter, shape factor.

The one place the calibration turns EMG into activation (to be replaced by muscle_ros/emg's own
functions when that stage lands: same equations).

- electromechanical delay d [s]: e(t - d), linearly interpolated, the first sample held before 0;
- neural filter (Lloyd & Besier 2003, CEINMS): u_k = alpha e_k - beta1 u_{k-1} - beta2 u_{k-2},
  beta1 = C1 + C2, beta2 = C1 C2, alpha = 1 + beta1 + beta2 (unit gain), |C1|, |C2| < 1;
- shape factor A in (-3, 0): a = (e^(A u) - 1) / (e^A - 1) (A -> 0: a = u).
"""
from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

SHAPE_EPS = 1e-6  # |A| below this is the linear limit a = u


def neural_filter(e: np.ndarray, c1: float = -0.5, c2: float = -0.5) -> np.ndarray:
    """u from e along the last axis (one sample per frame), starting at rest at e's first value."""
    beta1, beta2 = c1 + c2, c1 * c2
    alpha = 1.0 + beta1 + beta2
    e = np.asarray(e, float)
    zi = np.empty(e.shape[:-1] + (2,))
    # steady state at e[..., 0]: the filter's internal state for a constant input (unit gain)
    zi[..., 0] = e[..., 0] * (1.0 - alpha)
    zi[..., 1] = -beta2 * e[..., 0]
    return lfilter([alpha], [1.0, beta1, beta2], e, axis=-1, zi=zi)[0]


def delayed(u: np.ndarray, frames: np.ndarray, delay: np.ndarray, dt: float) -> np.ndarray:
    """u (muscles x samples) at samples `frames` minus delay[p] / dt: candidates x muscles x frames."""
    shift = frames[None, :] - np.asarray(delay, float)[:, None] / dt  # candidates x frames, fractional sample
    shift = np.clip(shift, 0.0, u.shape[-1] - 1)
    k = np.minimum(np.floor(shift).astype(np.int64), u.shape[-1] - 2)
    w = (shift - k)[:, None, :]
    return u[:, k].transpose(1, 0, 2) * (1.0 - w) + u[:, k + 1].transpose(1, 0, 2) * w


def shape(u: np.ndarray, a: np.ndarray) -> np.ndarray:
    """a = (e^(A u) - 1) / (e^A - 1), A broadcast against u (A in (-3, 0))."""
    a = np.asarray(a, float)
    linear = np.abs(a) < SHAPE_EPS
    safe = np.where(linear, -1.0, a)
    return np.where(linear, u, np.expm1(safe * u) / np.expm1(safe))
