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
eigenproblem — for N_fluid up to a few thousand.  :func:`projection_extremes` gives the
extreme eigenvalues of the same T for any size: T applied as an operator (A factorised
once by sparse LU, one pressure-force and one assembly pass per application), ARPACK;
``isph measure projection FILE`` runs it at the last frame of a run file
(≈ 1 min for 5,000 fluid particles in 2D).

An eigenvalue near −1 is a mode that flips sign every step with little decay: any force
that alternates with it keeps it alive.  That is how the deficit wall rang
(:mod:`isph.pressure`): on a drop resting on it T has a mode at the drop's base (its
energy ≈ 5.5 Δx from the wall on average) whose eigenvalue falls with the drop's size —
a 110° drop in 2D, h/Δx 3.75, relaxed: λ = −0.12 / −0.59 / −0.87 at R₀/Δx 10 / 40 / 60
(t = 2 / 15 / 15), and −1.03 at R₀/Δx 80 (t = 2), where the drop rings by itself (a sign
flip of its base rows' velocity every step, |v| ≈ 0.19 √(σ/ρR₀)); the mirror wall's drop:
+0.003 at 10, −0.001 at 60.  Until session 24 the pressure force's clamp of the deficit
wall pressure, acting on alternate steps, fed the mode from R₀/Δx 60 on.  The wall-free
drop keeps T close to an exact projection's (−0.0095 … 0.999999 at 256 particles).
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


def _ppe_source(sim):
    """(rhs, v0, b0) at the state of ``sim`` (neighbour list and a* pass done): the
    PPE's right-hand side as a function of the velocities (Δt = 1), the velocities with
    the fluid rows zeroed (walls and solids keep theirs: the affine part) and rhs(v0),
    so that rhs(v) − b0 = −D v for v that agrees with v0 outside the fluid rows."""
    st, nf = sim.state, sim.nf

    def rhs(v):
        sim.ppe.assemble(st.x, v, st.kind, nf, sim.indptr, sim.indices, sim.lengths,
                         sim.gw, 1.0, fdef=sim.fdef, fill=sim._fill)
        return sim.ppe.rhs.copy()

    v0 = np.zeros_like(st.v)
    v0[nf:] = st.v[nf:]
    return rhs, v0, rhs(v0)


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
    sim._a_star(st.v)  # the deficit and fill the PPE's source reads, at these positions
    ap = np.empty_like(st.x)
    rhs, v0, b0 = _ppe_source(sim)
    A = sim.ppe.matrix().toarray()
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


def projection_operator(sim):
    """(apply, nf): T = I − D G A⁻¹ of ``sim`` at its state as a function on (nf,)
    vectors, for problems too large for the dense :func:`projection_spectrum` (A by
    sparse LU, factorised once; each application one pressure-force and one PPE
    assembly pass).  The run's own renormalisation, deficit and fill are used."""
    import scipy.sparse.linalg as spla
    if sim.cfg["numerics.free_surface"] == "none":
        raise ValueError("numerics.free_surface: none leaves A singular (its level is "
                         "pinned by the mean); the projection spectrum needs a free surface")
    st, nf, d = sim.state, sim.nf, sim.dim
    if nf == 0:
        raise ValueError("the state holds no fluid particle")
    sim._neighbours()
    sim._a_star(st.v)  # renormalisation, deficit and fill at these positions
    rhs, v0, b0 = _ppe_source(sim)
    lu = spla.splu(sim.ppe.matrix().tocsc())
    p0 = np.full(len(st.x), sim.p_o)
    a0 = sim._pressure_acc(p0)[:nf, :d]

    def apply(q):
        p = p0.copy()
        p[:nf] += lu.solve(q)
        v = v0.copy()
        v[:nf, :d] = sim._pressure_acc(p)[:nf, :d] - a0  # G A⁻¹ q
        return q + (rhs(v) - b0)  # rhs = −D v + affine, so q − D G A⁻¹ q

    return apply, nf


def projection_extremes(sim, k=4, tol=1e-6):
    """The ``k`` eigenvalues of T (:func:`projection_operator`) of smallest real part and
    the ``k`` of largest magnitude, by ARPACK; and where the most negative mode lives:
    its energy-weighted mean distance from the nearest wall or solid particle, in Δx
    (None without walls).  Raises ValueError if ARPACK does not converge."""
    import scipy.sparse.linalg as spla
    apply, n = projection_operator(sim)
    k = int(k)
    if not 1 <= k < n - 1:
        raise ValueError(f"k must be in [1, {n - 2}] for {n} fluid particles, got {k}")
    op = spla.LinearOperator((n, n), matvec=apply, dtype=np.float64)
    try:
        lo, vec = spla.eigs(op, k=k, which="SR", tol=tol, maxiter=20 * n)
        hi = spla.eigs(op, k=k, which="LM", tol=tol, maxiter=20 * n,
                       return_eigenvectors=False)
    except spla.ArpackNoConvergence as e:
        raise ValueError(f"projection spectrum: ARPACK did not converge ({e})") from e
    o = np.argsort(lo.real)
    lo, vec = lo[o], vec[:, o]
    hi = hi[np.argsort(-np.abs(hi))]
    out = {"eig_smallest_real": [float(v) for v in lo.real],
           "eig_smallest_imag": [float(v) for v in lo.imag],
           "eig_largest_abs": [float(v) for v in np.abs(hi)],
           "most_negative": float(lo.real[0]), "radius": float(np.abs(hi[0])),
           "n_fluid": int(n), "mode_wall_distance_dx": None}
    st, d = sim.state, sim.dim
    others = np.arange(len(st.x)) >= n  # fluid rows come first
    if np.any(others):
        from scipy.spatial import cKDTree
        dist, _ = cKDTree(st.x[others, :d]).query(st.x[:n, :d])
        e = np.abs(vec[:, 0]) ** 2
        out["mode_wall_distance_dx"] = float(np.sum(e * dist) / np.sum(e) / sim.der.dx)
    return out
