"""Wendland C2 kernel (Wendland 1995) with compact support 2h.

    W(q) = α_d (1 − q/2)^4 (2q + 1),   q = r/h ∈ [0, 2]
    α_2 = 7 / (4 π h²),   α_3 = 21 / (16 π h³)

dW/dr = α_d · (−5 q) (1 − q/2)^3 / h.  ``grad_w(r, h, d)`` returns dW/dr / r (the factor
that multiplies the vector r_ab to give ∇_a W_ab); it is finite at r → 0.
Units: W [1/m^d], dW/dr [1/m^(d+1)].
"""
import math

import numpy as np

from ._numba import njit

SUPPORT = 2.0  # kernel support radius in units of h


@njit
def _alpha(h, d):
    if d == 2:
        return 7.0 / (4.0 * math.pi * h * h)
    return 21.0 / (16.0 * math.pi * h * h * h)


@njit
def w(r, h, d):
    """Kernel value W(r, h) in d dimensions."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return _alpha(h, d) * t * t * t * t * (2.0 * q + 1.0)


@njit
def dw_over_r(r, h, d):
    """(dW/dr)/r: multiply by the vector r_ab = r_a − r_b to get ∇_a W_ab."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * _alpha(h, d) * t * t * t / (h * h)


def kernel(r, h, dim):
    """Vectorised W for numpy arrays (checks its input)."""
    r = np.asarray(r, dtype=np.float64)
    _check(h, dim)
    if np.any(r < 0) or not np.all(np.isfinite(r)):
        raise ValueError("r must be finite and non-negative")
    return np.vectorize(lambda s: w(s, float(h), int(dim)))(r)


def kernel_gradient_factor(r, h, dim):
    """Vectorised (dW/dr)/r for numpy arrays."""
    r = np.asarray(r, dtype=np.float64)
    _check(h, dim)
    return np.vectorize(lambda s: dw_over_r(s, float(h), int(dim)))(r)


def _check(h, dim):
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"smoothing length h must be finite and > 0, got {h!r}")
