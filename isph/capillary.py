r"""Pairwise cosine force for surface tension and wetting (paper Eqs. 11–12, 20–24).

Force law (Tartakovsky & Meakin 2005), cut-off H = 2h:

    F(r) = s cos(3π r / (4h))   for r ≤ 2h,   0 beyond.

Sign convention used here: the force on particle a from b is F(r_ab) r̂_ab with
r̂_ab = (r_a − r_b)/r_ab, so F > 0 is *repulsive*.  The law is repulsive for
r < 2h/3 and attractive for 2h/3 < r < 2h, and vanishes at the cut-off.  (The paper
prints a minus sign with the opposite direction convention; the physics is the same.)

Surface tension — derivation (Kirkwood–Buff for a flat free surface of a uniform
half-space of number density n = 1/Δx^d; pair potential φ with φ'(r) = −F(r)):

    σ = (n²/4) ∫ d^d r |z| φ'(r) (z² − x²)/r ,

the |z| being the finite part of the overlap of two half-spaces.  The angular
integrals are ∫|cos θ|(cos²θ − sin²θ)dθ = 4/3 (2D) and
∫|cos θ|(cos²θ − sin²θ cos²ϕ)dΩ = π/2 (3D), giving

    σ_2D = −(n²/3)  ∫_0^H r³ F(r) dr,      σ_3D = −(π n²/8) ∫_0^H r⁴ F(r) dr.

With u = r/H and F = s cos(3πu/2):

    σ_2D = λ_2 s (H/Δx)^4,       λ_2 = −(1/3) ∫_0^1 u³ cos(3πu/2) du  = 0.04757
    σ_3D = λ_3 s (H/Δx)^5 / Δx,  λ_3 = −(π/8) ∫_0^1 u⁴ cos(3πu/2) du = 0.04236 = 0.01348π

which are the paper's Eqs. 20–21 with λ = 0.0476 and 0.0135π.  (The prefactors
printed in Eqs. 18–19 do not reproduce these λ; the integral above does.)  λ is
computed here by quadrature, never hard-coded.

Virial pressure (Eqs. 22–23, with n², not n): the pair force contributes

    P_v = (n² / (2d)) ∫ r F(r) d^d r
        = (π n²/2) ∫ r² F dr  (2D),   (2π n²/3) ∫ r³ F dr  (3D),

which is negative (cohesive).  In the bulk the ISPH pressure rises by −P_v above the
free-surface value to hold the attraction, so the physical pressure is
p_ISPH + P_v.

Contact angle (Eq. 24): cos θ = (2 s_ls − s_ll)/s_ll ⇒ s_ls = s_ll (1 + cos θ)/2.

Units: in 2D s is a force per unit depth [N/m] (as σ); in 3D s is a force [N].
"""
import math

import numpy as np
from scipy.integrate import quad

from ._numba import njit

Q_CUTOFF = 2.0  # cut-off of the force in units of h (same as the kernel)


def _moment(p):
    return quad(lambda u: u ** p * math.cos(1.5 * math.pi * u), 0.0, 1.0,
                epsabs=1e-14, epsrel=1e-13)[0]


def lambda_coefficient(dim):
    """λ of Eqs. 20–21 by quadrature of the Kirkwood–Buff integral (see module doc)."""
    if dim == 2:
        return -_moment(3) / 3.0
    if dim == 3:
        return -math.pi * _moment(4) / 8.0
    raise ValueError(f"dim must be 2 or 3, got {dim!r}")


def _check(dim, dx, h):
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    if not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be finite and > 0, got {dx!r}")
    if not (math.isfinite(h) and h > 0):
        raise ValueError(f"h must be finite and > 0, got {h!r}")


def sigma_from_strength(s, dim, dx, h):
    """Surface tension σ [N/m] produced by liquid–liquid strength s (Eqs. 20–21)."""
    _check(dim, dx, h)
    H = Q_CUTOFF * h
    lam = lambda_coefficient(dim)
    if dim == 2:
        return lam * s * (H / dx) ** 4
    return lam * s * (H / dx) ** 5 / dx


def strength_from_sigma(sigma, dim, dx, h):
    """Liquid–liquid strength s_ll for a surface tension σ [N/m] (inverse of Eqs. 20–21)."""
    if not (math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma must be finite and >= 0, got {sigma!r}")
    return sigma / sigma_from_strength(1.0, dim, dx, h)


def solid_strength(s_ll, theta_deg):
    """Liquid–solid strength s_ls for a static contact angle θ (Eq. 24)."""
    if not (math.isfinite(theta_deg) and 0.0 < theta_deg < 180.0):
        raise ValueError(f"contact angle must be in (0, 180) degrees, got {theta_deg!r}")
    return s_ll * (1.0 + math.cos(math.radians(theta_deg))) / 2.0


def contact_angle_from_strengths(s_ll, s_ls):
    """Inverse of Eq. 24, in degrees."""
    c = (2.0 * s_ls - s_ll) / s_ll
    if not -1.0 <= c <= 1.0:
        raise ValueError("strength ratio outside the range of Eq. 24")
    return math.degrees(math.acos(c))


def virial_pressure(s, dim, dx, h):
    """Virial pressure P_v [Pa] of the pair force in a uniform bulk (negative)."""
    _check(dim, dx, h)
    H = Q_CUTOFF * h
    n = 1.0 / dx ** dim
    if dim == 2:
        # (π n²/2) ∫_0^H r² F dr = (π n²/2) s H³ ∫ u² cos(1.5πu) du
        return 0.5 * math.pi * n * n * s * H ** 3 * _moment(2)
    return (2.0 * math.pi / 3.0) * n * n * s * H ** 4 * _moment(3)


@njit
def pair_force(r, h, s):
    """F(r) [N (3D) or N/m (2D)], positive = repulsive; zero beyond 2h."""
    if r >= Q_CUTOFF * h:
        return 0.0
    return s * math.cos(0.75 * math.pi * r / h)


def pair_force_array(r, h, s):
    """Vectorised F(r) for numpy arrays."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < Q_CUTOFF * h, s * np.cos(0.75 * np.pi * r / h), 0.0)
