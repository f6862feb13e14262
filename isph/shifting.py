r"""Fickian particle shifting (Lind et al. 2012, J. Comput. Phys. 231:1499), optional.

Not part of Nair & Pöschel's method: ``numerics.shifting`` = A > 0 switches it on
(0, the default, leaves every scene as the paper has it).  After each step every fluid
particle i is moved down the gradient of the particle concentration and its velocity
is carried along by a first-order Taylor step:

    δr_i = −D ∇C_i ,   D = A h² ,
    ∇C_i = Σ_b V ∇_iW_ib [1 + R (W_ib / W(Δx))^n] ,   R = 0.2, n = 4 (Lind's values)
    u_i ← u_i + (∇u)_i δr_i ,   (∇u)_i = Σ_b V (u_b − u_i) ⊗ ∇_iW_ib

over all neighbours b (liquid, wall and solid particles: a wall lattice counts as
concentration, so the liquid beside it is spaced like the bulk; wall and solid
velocities are their own).  Near a free surface the component along the surface
normal is removed (Lind's free-surface treatment), so that shifting moves those
particles only along the surface and neither swells nor shrinks the liquid.  "Near" is
δ⁺-SPH's rule (Sun et al. 2017): the particle or one of its liquid neighbours is a
surface particle, kernel fill φ = Σ_b V W_ib / ΣW_lattice below ``SURFACE_FILL``
(liquid, wall and solid neighbours count, so a wetted wall is no surface); that reaches
2h into the liquid, where the cut kernel's ∇C would otherwise push particles outwards
(0.06 Δx a step at depth 4Δx below a flat lattice surface for A = 0.5,
tests/test_shifting.py).  The normal is that of the fill field, n_i = −∇φ_i/|∇φ_i| with
∇φ_i = Σ_{b liquid} V (φ_b − φ_i) ∇_iW_ib: smooth on the scale h, so unlike ∇C_i's
own direction it keeps the tangential part of a disordered particle's shift.  Particles
near a free surface *and* within 2h of a wall or solid particle (the contact-line
region) get only the part of the shift due to neighbours nearer than ``CLOSE_PAIR`` Δx:
a shift along the liquid surface there moves the contact line, which the wetting force
alone must set (2D sessile drop, calibrated 60°, R₀/Δx 10, h/Δx 3, A = 0.1: 69.6° with
the projected shift there, 59.5° unshifted), while a close pair's own part is equal and
opposite, moves the pair apart and leaves its centre where it was.
Each step's shift is capped at ``CAP`` Δx.

What it is for.  Under capillary suction (negative gauge pressure in a rising column)
pairs of particles close up: the Wendland gradient vanishes as r → 0, so a closing
pair loses its pressure repulsion (the paper-resolution capillary rise of session 10:
155–529 particles nearer than 0.5 Δx in 6 of 61 frames and a cavity).  ∇C of a pair
at distance r grows as V |W''(0)| r, so shifting pushes it apart at a rate
D V |W''(0)| = A · 35/(4π) (Δx/h)² per step in 2D (0.23 A at h/Δx = 3.5).

Cost: one pass over the fluid rows of the neighbour list (each row writes only its
own output row: no race).
"""
import math

import numpy as np

from . import forces, kernels
from ._numba import dual, prange
from .kinds import FLUID
from .neighbors import min_image

R_TENSILE = 0.2
N_TENSILE = 4
SURFACE_FILL = 0.8  # kernel fill below which a particle is a surface particle
# (a flat lattice surface at h/Δx 3.5: 0.61, 0.79, 0.91 in its first three rows)
CAP = 0.1  # largest shift of one step, in Δx
CLOSE_PAIR = 0.5  # in the contact-line region only pairs nearer than this (Δx) are shifted


def _shift_impl(x, v, phi, nf, indptr, indices, lengths, h, dx, V, D, surface_fill, cap,
                dr, du):
    """dr[i], du[i] for fluid rows i < nf (see module docstring); phi: kernel fill of
    the fluid rows."""
    d = x.shape[1]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    wdx = kernels.w(dx, h, d)
    close = CLOSE_PAIR * dx
    for i in prange(nf):
        gc0 = 0.0
        gc1 = 0.0
        gc2 = 0.0
        gn0 = 0.0
        gn1 = 0.0
        gn2 = 0.0
        gp0 = 0.0
        gp1 = 0.0
        gp2 = 0.0
        near = phi[i] < surface_fill
        walled = False  # a wall or solid particle within 2h
        g00 = 0.0  # Σ V (u_j − u_i) ⊗ ∇W, without V: g_ab = ∂u_a/∂x_b / V
        g01 = 0.0
        g02 = 0.0
        g10 = 0.0
        g11 = 0.0
        g12 = 0.0
        g20 = 0.0
        g21 = 0.0
        g22 = 0.0
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2] if d == 3 else 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            r0 = min_image(xi0 - x[j, 0], L0)
            r1 = min_image(xi1 - x[j, 1], L1)
            r2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
            r = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)  # < 2h, j ≠ i: the list's pairs
            f = kernels.dw_over_r(r, h, d)
            q = kernels.w(r, h, d) / wdx
            ft = f * (1.0 + R_TENSILE * q ** N_TENSILE)
            gc0 += ft * r0
            gc1 += ft * r1
            gc2 += ft * r2
            if r < close:  # a close pair: its own part of the shift
                gp0 += ft * r0
                gp1 += ft * r1
                gp2 += ft * r2
            if j >= nf:  # fluid rows come first: a wall or solid particle
                walled = True
            else:  # liquid neighbour: the fill field's gradient
                near = near or phi[j] < surface_fill
                dp = phi[j] - phi[i]
                gn0 += dp * f * r0
                gn1 += dp * f * r1
                gn2 += dp * f * r2
            fr0 = f * r0
            fr1 = f * r1
            fr2 = f * r2
            du0 = v[j, 0] - v[i, 0]
            du1 = v[j, 1] - v[i, 1]
            g00 += du0 * fr0
            g01 += du0 * fr1
            g10 += du1 * fr0
            g11 += du1 * fr1
            if d == 3:
                du2 = v[j, 2] - v[i, 2]
                g02 += du0 * fr2
                g12 += du1 * fr2
                g20 += du2 * fr0
                g21 += du2 * fr1
                g22 += du2 * fr2
        s0 = -D * V * gc0
        s1 = -D * V * gc1
        s2 = -D * V * gc2
        if near and walled:  # contact-line region: only the close pairs' part
            s0 = -D * V * gp0
            s1 = -D * V * gp1
            s2 = -D * V * gp2
        elif near:
            nn = math.sqrt(gn0 * gn0 + gn1 * gn1 + gn2 * gn2)
            if nn > 0.0:
                n0 = gn0 / nn
                n1 = gn1 / nn
                n2 = gn2 / nn
                sn = s0 * n0 + s1 * n1 + s2 * n2
                s0 -= sn * n0
                s1 -= sn * n1
                s2 -= sn * n2
            else:  # an isolated particle or a one-particle filament: leave it
                s0 = 0.0
                s1 = 0.0
                s2 = 0.0
        mag = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        if mag > cap * dx:
            c = cap * dx / mag
            s0 *= c
            s1 *= c
            s2 *= c
        dr[i, 0] = s0
        dr[i, 1] = s1
        if d == 3:
            dr[i, 2] = s2
        du[i, 0] = V * (g00 * s0 + g01 * s1 + g02 * s2)
        du[i, 1] = V * (g10 * s0 + g11 * s1 + g12 * s2)
        if d == 3:
            du[i, 2] = V * (g20 * s0 + g21 * s1 + g22 * s2)


_SHIFT = dual(_shift_impl)


def shift(x, v, kind, nf, indptr, indices, lengths, h, dx, coefficient, ksum_full,
          surface_fill=SURFACE_FILL, cap=CAP, phi=None):
    """Shifts (nf, d) and velocity corrections (nf, d) of fluid rows 0..nf−1 for
    ``coefficient`` A (D = A h², see module docstring).  The caller adds them.  ``phi``
    (nf,) or None: the kernel fill at ``x`` (:func:`isph.forces.kernel_fill`) where the
    caller has it (the integrator's a* pass computes it); else computed here."""
    d = x.shape[1]
    if not (np.isfinite(coefficient) and coefficient > 0):
        raise ValueError(f"shifting coefficient must be finite and > 0, got {coefficient!r}")
    if not (np.isfinite(h) and h > 0 and np.isfinite(dx) and dx > 0):
        raise ValueError(f"h and dx must be finite and > 0, got h={h!r}, dx={dx!r}")
    if not ksum_full > 0:
        raise ValueError(f"ksum_full must be > 0, got {ksum_full!r}")
    if not 0.0 < cap <= 0.5:
        raise ValueError(f"cap must be in (0, 0.5] Δx, got {cap!r}")
    if nf and not np.all(kind[:nf] == FLUID):
        raise ValueError("rows 0..nf-1 must be fluid particles")
    V = float(dx) ** d
    if phi is None:
        phi = forces.kernel_fill(x, nf, indptr, indices, lengths, h, V, ksum_full)
    elif phi.shape != (nf,) or not np.all(np.isfinite(phi)):
        raise ValueError(f"phi must be a finite array of shape ({nf},), got {phi.shape}")
    dr = np.zeros((nf, d))
    du = np.zeros((nf, d))
    _SHIFT(int(indptr[nf]), x, v, phi, int(nf), indptr, indices, lengths, float(h),
           float(dx), V, float(coefficient) * h * h, float(surface_fill), float(cap), dr, du)
    return dr, du
