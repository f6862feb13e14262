r"""Particle accelerations (paper Eq. 3) and their exact reactions on rigid solids.

Non-pressure part, evaluated before the pressure solve:

    a*_a = Σ_b m_b (μ_a+μ_b)/(ρ_aρ_b) (r_ab·∇_aW_ab)/(r_ab²+ε²) u_ab      (Morris 1997)
         + Σ_b F_αβ(r_ab)/m_a r̂_ab                                      (Eqs. 11–12)
         + g

Pressure part (symmetric form, gauge p − p_o so the missing free-surface neighbours
contribute nothing):

    a^p_a = −Σ_b m_b ((p_a − p_o) + (p_b − p_o))/(ρ_aρ_b) ∇_aW_ab ,

with the wall pressure p_b = p_a + ρ(g − a_b)·(r_b − r_a) (see :mod:`isph.pressure`).
Wall velocities u_b are the wall's own (zero, or the rigid-body velocity): no slip.
For SOLID particles the same pair terms are evaluated from the solid's row with the
opposite sign, so the fluid → solid force is the exact reaction of every pair force.
Each ``prange`` iteration writes only its own row.
"""
import math

import numpy as np

from . import kernels
from ._numba import pnjit, prange
from .capillary import pair_force
from .kinds import FLUID, SOLID


@pnjit
def _nonpressure(x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu, eps2,
                 s_ll, s_ls, g, out):
    """out[i] = a*_i for fluid i; out[i] = force on SOLID particle i (N); else 0."""
    n, d = x.shape
    for i in prange(n):
        ki = kind[i]
        for a in range(d):
            out[i, a] = 0.0
        if ki != FLUID and ki != SOLID:
            continue
        acc = np.zeros(3)
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            kj = kind[j]
            if ki == SOLID and kj != FLUID:
                continue
            r2 = 0.0
            rv = np.zeros(3)
            for a in range(d):
                dx = x[i, a] - x[j, a]
                if lengths[a] > 0.0:
                    dx -= lengths[a] * math.floor(dx / lengths[a] + 0.5)
                rv[a] = dx
                r2 += dx * dx
            r = math.sqrt(r2)
            fr = kernels.dw_over_r(r, h, d)
            visc = V * (2.0 * mu / rho) * r2 * fr / (r2 + eps2)
            s = s_ll if (ki == FLUID and kj == FLUID) else s_ls
            pf = 0.0
            if s != 0.0 and r > 0.0:
                pf = pair_force(r, h, s) / (m * r)
            for a in range(d):
                acc[a] += visc * (vel[i, a] - vel[j, a]) + pf * rv[a]
        if ki == FLUID:
            for a in range(d):
                out[i, a] = acc[a] + g[a]
        else:
            # acc is the acceleration the solid particle would get from the pair terms
            # evaluated from its side; by symmetry of every term it equals minus the
            # sum of the accelerations it causes on its fluid neighbours, times m/m.
            for a in range(d):
                out[i, a] = m * acc[a]


@pnjit
def _pressure_acc(x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw, out):
    """out[i] = a^p_i for fluid i; force on SOLID particle i (N); else 0."""
    n, d = x.shape
    for i in prange(n):
        ki = kind[i]
        for a in range(d):
            out[i, a] = 0.0
        if ki != FLUID and ki != SOLID:
            continue
        acc = np.zeros(3)
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            kj = kind[j]
            if ki == SOLID and kj != FLUID:
                continue
            r2 = 0.0
            rv = np.zeros(3)
            for a in range(d):
                dx = x[i, a] - x[j, a]
                if lengths[a] > 0.0:
                    dx -= lengths[a] * math.floor(dx / lengths[a] + 0.5)
                rv[a] = dx
                r2 += dx * dx
            fr = kernels.dw_over_r(math.sqrt(r2), h, d)
            if ki == FLUID:
                pi = p[i] - p_o
                if kj == FLUID:
                    pj = p[j] - p_o
                else:
                    gd = 0.0
                    for a in range(d):
                        gd -= gw[j, a] * rv[a]  # (g - a_j).(r_j - r_i)
                    pj = pi + rho * gd
            else:
                # solid row i, fluid neighbour j: wall pressure seen by j
                pj = p[j] - p_o
                gd = 0.0
                for a in range(d):
                    gd += gw[i, a] * rv[a]  # (g - a_i).(r_i - r_j)
                pi = pj + rho * gd
            coef = -m * (pi + pj) / (rho * rho) * fr
            for a in range(d):
                acc[a] += coef * rv[a]
        if ki == FLUID:
            for a in range(d):
                out[i, a] = acc[a]
        else:
            for a in range(d):
                out[i, a] = m * acc[a]
