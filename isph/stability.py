r"""Linear stability of one projection: does the pressure step over-correct?

One step of the projection (:mod:`isph.integrator`) solves A p = b(u**) and sets
u = u** + Δt a^p(p).  The divergence it leaves, D u, depends linearly on the divergence
it was given:

    D u = T D u**,    T = I − D G A⁻¹ ,

with D the discrete divergence of the PPE's right-hand side (:mod:`isph.pressure`),
G the linear part of the pressure acceleration p ↦ a^p (:mod:`isph.forces`) and A the
PPE matrix.  An exact projection has T = 0.  SPH's is not exact: the wide stencil of
D G does not see the checkerboard modes the compact A does, so T has eigenvalues near
+1 (those modes are left alone), which is harmless.  An eigenvalue below −1 is not: that
mode flips sign and grows every step — an odd–even-in-time pressure oscillation.  It is
what the plain renormalised gradient L = M⁻¹ does at the tips of a stretched drop
(:func:`isph.forces.renormalisation`).

:func:`projection_spectrum` builds D, G and A from the engine's own kernels (one kernel
call per unknown, so the analysis is of exactly the code that runs) for a small problem
and returns the eigenvalues of T.  Cost: 3 N_fluid kernel passes and a dense N_fluid²
eigenproblem — for N_fluid up to a few thousand.
"""
from __future__ import annotations

import numpy as np

from . import forces

MAX_FLUID = 6000


def projection_spectrum(sim, pressure_gradient=None, bound=True):
    """Eigenvalues of T = I − D G A⁻¹ at the current state of ``sim`` (a
    :class:`isph.integrator.Simulation`).

    ``pressure_gradient``: ``"symmetric"`` or ``"renormalised"`` (default: the run's);
    ``bound``: the renormalised form's eigenvalue bound (:func:`isph.forces.renormalisation`).
    Returns a dict: ``eigenvalues`` (complex array), ``radius`` (max |λ|),
    ``most_negative`` (min Re λ), ``n_fluid``.
    """
    if pressure_gradient is None:
        pressure_gradient = "renormalised" if sim.renormalise else "symmetric"
    return projection_spectra(sim, [(pressure_gradient, bound)])[0]


def projection_spectra(sim, variants):
    """:func:`projection_spectrum` for several (pressure_gradient, bound) variants at one
    state (D and A are built once)."""
    nf, d = sim.nf, sim.dim
    if not 0 < nf <= MAX_FLUID:
        raise ValueError(f"projection_spectrum needs 0 < N_fluid <= {MAX_FLUID}, got {nf}")
    for pg, _ in variants:
        if pg not in ("symmetric", "renormalised"):
            raise ValueError(f"pressure_gradient must be 'symmetric' or 'renormalised', "
                             f"got {pg!r}")
    st, der = sim.state, sim.der
    sim._neighbours()
    ap = np.empty_like(st.x)
    ppe = sim.ppe

    def rhs(v):
        ppe.assemble(st.x, v, st.kind, nf, sim.indptr, sim.indices, sim.lengths, sim.gw, 1.0)
        return ppe.rhs.copy()

    v0 = np.zeros_like(st.v)
    v0[nf:] = st.v[nf:]  # walls and solids keep their own velocity (affine part)
    b0 = rhs(v0)
    A = ppe.matrix().toarray()
    D = np.empty((nf, nf * d))
    for k in range(nf * d):
        v = v0.copy()
        v[k // d, k % d] = 1.0
        D[:, k] = -(rhs(v) - b0)  # rhs = −div/Δt + affine terms (Δt = 1 here)
    out = []
    Ainv = np.linalg.inv(A)
    for pg, bound in variants:
        renorm = pg == "renormalised"
        if renorm:
            Lm = forces.renormalisation(st.x, nf, sim.indptr, sim.indices, sim.lengths,
                                        der.h, der.V, bound=bound)
        else:
            Lm = forces.identity_correction(1)

        def accel(p):
            forces._pressure_acc(st.x, p, st.kind, nf, sim.indptr, sim.indices, sim.lengths,
                                 der.h, der.m, der.rho, sim.p_o, sim.gw, Lm, ap, renorm=renorm)
            return ap[:nf, :d].ravel().copy()
        p = np.full(len(st.x), sim.p_o)
        a0 = accel(p)
        G = np.empty((nf * d, nf))
        for k in range(nf):
            p[k] += 1.0
            G[:, k] = accel(p) - a0
            p[k] -= 1.0
        T = np.eye(nf) - D @ G @ Ainv
        w = np.linalg.eigvals(T)
        out.append({"pressure_gradient": pg, "bound": bool(bound), "eigenvalues": w,
                    "radius": float(np.abs(w).max()), "most_negative": float(w.real.min()),
                    "n_fluid": nf})
    return out
