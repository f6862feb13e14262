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
Every pair term is antisymmetric (u_ab, r_ab flip sign, the coefficients do not), so
each pair is evaluated once, from the row of its lower index (fluid rows come first,
so a fluid–wall or fluid–solid pair always belongs to the fluid row), and added to
both particles: half the pair work of a row-by-row evaluation, and the fluid → solid
force is the exact reaction of every pair force.  Rows are split into a fixed number
of chunks (by problem size, never by thread count, so results do not depend on the
number of threads); each chunk accumulates into its own buffer, summed afterwards in
chunk order: no races, deterministic.
"""
import math

import numpy as np

from . import kernels
from . import _numba
from ._numba import dual, njit, prange
from .capillary import Q_CUTOFF
from .kinds import FLUID, SOLID

CHUNKS = 4  # accumulation buffers for problems big enough to run in parallel

# fdlibm's __kernel_sin / __kernel_cos minimax coefficients (|x| ≤ π/4, error < 2^-58)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit
def cos_half_pi(u):
    """cos(π u / 2) for 0 ≤ u < 4, to a few ulp (|error| < 7e-16, measured).

    u = k + f with k = round(u), |f| ≤ ½; with x = π f / 2 (|x| ≤ π/4) the value is
    ±cos x or ±sin x by the quadrant k (fdlibm's kernel polynomials).  ``math.cos``
    costs 70–90 ns per call here and dominated the non-pressure pass; this ~15 ns."""
    k = math.floor(u + 0.5)
    x = (u - k) * (0.5 * math.pi)
    z = x * x
    ik = int(k)
    if ik & 1:
        v = x + z * x * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    else:
        r = z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
        hz = 0.5 * z
        w = 1.0 - hz
        v = w + (((1.0 - w) - hz) + r)
    if ((ik + 1) >> 1) & 1:
        v = -v
    return v


@njit
def pair_force_fast(r, h, s):
    """:func:`isph.capillary.pair_force` (F = s cos(3π r / 4h) for r < 2h, else 0) with
    :func:`cos_half_pi`; equal to it to round-off (tests/test_speed_kernels.py)."""
    if r >= Q_CUTOFF * h:
        return 0.0
    return s * cos_half_pi(1.5 * (r / h))


def _chunks(nnz):
    return 1 if nnz < _numba.PARALLEL_MIN_WORK else CHUNKS


def _nonpressure_impl(x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu, eps2,
                      s_ll, s_ls, g, out, buf):
    """out[i] = a*_i for fluid i; out[i] = force on SOLID particle i (N); else 0.
    buf: (chunks, N, 3) scratch."""
    n, d = x.shape
    nchunk = buf.shape[0]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    cv = V * (2.0 * mu / rho)
    for c in prange(nchunk):
        b = buf[c]
        for i in range(n):
            b[i, 0] = 0.0
            b[i, 1] = 0.0
            b[i, 2] = 0.0
        for i in range(c * nf // nchunk, (c + 1) * nf // nchunk):
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            xi2 = x[i, 2] if d == 3 else 0.0
            vi0 = vel[i, 0]
            vi1 = vel[i, 1]
            vi2 = vel[i, 2] if d == 3 else 0.0
            acc0 = 0.0
            acc1 = 0.0
            acc2 = 0.0
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if j < i:
                    continue  # evaluated from row j
                kj = kind[j]
                dx0 = xi0 - x[j, 0]
                dx1 = xi1 - x[j, 1]
                dx2 = xi2 - x[j, 2] if d == 3 else 0.0
                if L0 > 0.0:
                    dx0 -= L0 * math.floor(dx0 / L0 + 0.5)
                if L1 > 0.0:
                    dx1 -= L1 * math.floor(dx1 / L1 + 0.5)
                if L2 > 0.0:
                    dx2 -= L2 * math.floor(dx2 / L2 + 0.5)
                r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
                r = math.sqrt(r2)
                fr = kernels.dw_over_r(r, h, d)
                visc = cv * r2 * fr / (r2 + eps2)
                s = s_ll if kj == FLUID else s_ls
                pf = 0.0
                if s != 0.0 and r > 0.0:
                    pf = pair_force_fast(r, h, s) / (m * r)
                t0 = visc * (vi0 - vel[j, 0]) + pf * dx0
                t1 = visc * (vi1 - vel[j, 1]) + pf * dx1
                t2 = visc * (vi2 - vel[j, 2]) + pf * dx2 if d == 3 else 0.0
                acc0 += t0
                acc1 += t1
                acc2 += t2
                if kj == FLUID or kj == SOLID:
                    b[j, 0] -= t0
                    b[j, 1] -= t1
                    b[j, 2] -= t2
            b[i, 0] += acc0
            b[i, 1] += acc1
            b[i, 2] += acc2
    for i in prange(n):
        ki = kind[i]
        for a in range(d):
            s = 0.0
            for c in range(nchunk):
                s += buf[c, i, a]
            if ki == FLUID:
                out[i, a] = s + g[a]
            elif ki == SOLID:
                out[i, a] = m * s  # the reaction of the fluid-side pair terms
            else:
                out[i, a] = 0.0


_NONPRESSURE = dual(_nonpressure_impl)


def _nonpressure(x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu, eps2,
                 s_ll, s_ls, g, out):
    """Non-pressure accelerations (see module docstring) into ``out`` (N, d)."""
    nnz = indptr[nf]
    buf = np.empty((_chunks(nnz), x.shape[0], 3))
    _NONPRESSURE(nnz // 2, x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu,
                 eps2, s_ll, s_ls, g, out, buf)


def _pressure_acc_impl(x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw, out,
                       buf):
    """out[i] = a^p_i for fluid i; force on SOLID particle i (N); else 0."""
    n, d = x.shape
    nchunk = buf.shape[0]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    for c in prange(nchunk):
        b = buf[c]
        for i in range(n):
            b[i, 0] = 0.0
            b[i, 1] = 0.0
            b[i, 2] = 0.0
        for i in range(c * nf // nchunk, (c + 1) * nf // nchunk):
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            xi2 = x[i, 2] if d == 3 else 0.0
            pi = p[i] - p_o
            acc0 = 0.0
            acc1 = 0.0
            acc2 = 0.0
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if j < i:
                    continue
                kj = kind[j]
                dx0 = xi0 - x[j, 0]
                dx1 = xi1 - x[j, 1]
                dx2 = xi2 - x[j, 2] if d == 3 else 0.0
                if L0 > 0.0:
                    dx0 -= L0 * math.floor(dx0 / L0 + 0.5)
                if L1 > 0.0:
                    dx1 -= L1 * math.floor(dx1 / L1 + 0.5)
                if L2 > 0.0:
                    dx2 -= L2 * math.floor(dx2 / L2 + 0.5)
                r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
                fr = kernels.dw_over_r(math.sqrt(r2), h, d)
                if kj == FLUID:
                    pj = p[j] - p_o
                else:
                    # wall pressure p_j = p_i + rho (g - a_j).(r_j - r_i)
                    gd = -(gw[j, 0] * dx0 + gw[j, 1] * dx1)
                    if d == 3:
                        gd -= gw[j, 2] * dx2
                    pj = pi + rho * gd
                coef = -m * (pi + pj) / (rho * rho) * fr
                t0 = coef * dx0
                t1 = coef * dx1
                t2 = coef * dx2
                acc0 += t0
                acc1 += t1
                acc2 += t2
                if kj == FLUID or kj == SOLID:
                    b[j, 0] -= t0
                    b[j, 1] -= t1
                    b[j, 2] -= t2
            b[i, 0] += acc0
            b[i, 1] += acc1
            b[i, 2] += acc2
    for i in prange(n):
        ki = kind[i]
        for a in range(d):
            s = 0.0
            for c in range(nchunk):
                s += buf[c, i, a]
            if ki == FLUID:
                out[i, a] = s
            elif ki == SOLID:
                out[i, a] = m * s
            else:
                out[i, a] = 0.0


_PRESSURE_ACC = dual(_pressure_acc_impl)


def _pressure_acc(x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw, out):
    """Pressure accelerations (see module docstring) into ``out`` (N, d)."""
    nnz = indptr[nf]
    buf = np.empty((_chunks(nnz), x.shape[0], 3))
    _PRESSURE_ACC(nnz // 2, x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw,
                  out, buf)
