r"""Particle accelerations (paper Eq. 3) and their exact reactions on rigid solids.

Non-pressure part, evaluated before the pressure solve:

    a*_a = Σ_b m_b (μ_a+μ_b)/(ρ_aρ_b) (r_ab·∇_aW_ab)/(r_ab²+ε²) u_ab      (Morris 1997)
         + Σ_b F_αβ(r_ab)/m_a r̂_ab                                      (Eqs. 11–12)
         + g

Pressure part (symmetric form, gauge p − p_o so the missing free-surface neighbours
contribute nothing):

    a^p_a = −Σ_b m_b ((p_a − p_o) + (p_b − p_o))/(ρ_aρ_b) ∇_aW_ab ,

with the wall pressure p_b = p_a + ρ(g − a_b)·(r_b − r_a) (see :mod:`isph.pressure`).

``numerics.pressure_gradient: renormalised`` replaces ∇_aW_ab by L_a∇_aW_ab in the
a-term and L_b∇_aW_ab in the b-term, L_a ∝ M_a⁻¹ (bounded, below), M_a = −Σ_b V_b r_ab ⊗ ∇_aW_ab over all
neighbours of fluid a (walls and solids keep L = I):

    a^p_a = −Σ_b m_b ((p_a − p_o) L_a + (p_b − p_o) L_b)/(ρ_aρ_b) ∇_aW_ab .

Why.  With the pairwise force the liquid's ISPH pressure is ≈ −P_v (Eqs. 22–23), 10–20
times the Laplace jump.  The virial of the symmetric pressure pair forces is
−Σ_a V_a p_a M_a, and M_a is anisotropic in the surface layer (the missing cap cuts
the normal more than the tangential second moment), so the symmetric form carries a
surface tension of its own: −0.48 σ on the relaxed 2D slab, −0.61 σ in 3D, halving the
effective σ (tests/test_capillary_physics.py).  The renormalised pair forces are still
antisymmetric (linear momentum exact; angular momentum only up to the non-central part)
and their virial is −Σ_a V_a p_a M_a L_aᵀ = −Σ_a V_a p_a I: isotropic, no surface tension
from the pressure, whatever the pressure field.  L is the *bounded* inverse
L_a = M_a⁻¹ · min(1, λ_min(M_a)) (:func:`renormalisation`): the plain M_a⁻¹ amplifies the
normal gradient 1.6–2× at free-surface particles with half a kernel, the projection
then over-corrects their normal velocity, and an odd–even pressure oscillation grows
(σ = 0 elliptical drop: centre pressure +2,860 % at Δx = 0.025, −23 % or +1.3 % at
Δx = 0.05 depending on the output cadence; bounded: −0.35 % / −0.37 % and +2.30 % /
+2.32 %; symmetric form −0.9 % and +1.8 %; tests/test_stability.py).  A scalar factor
keeps the virial isotropic.  Where
det M_a < det_min (spray, a one-particle filament) L_a = I.
Wall velocities u_b are the wall's own (zero, or the rigid-body velocity): no slip.
Every pair term is antisymmetric (u_ab, r_ab flip sign, the coefficients do not), so
each pair is evaluated once, from the row of its lower index (fluid rows come first,
so a fluid–wall or fluid–solid pair always belongs to the fluid row), and added to
both particles: half the pair work of a row-by-row evaluation, and the fluid → solid
force is the exact reaction of every pair force.  Rows are split into a fixed number
of chunks (by problem size, never by thread count, so results do not depend on the
number of threads); each chunk accumulates into its own buffer, summed afterwards in
chunk order: no races, deterministic.

The non-pressure pass is staged per row (session 28): the row's pairs j > i are
gathered (positions, r²), their functions of r — √, ∇W/r, the viscous factor, the
cosine force at unit strength (:func:`cos_three_quarter_pi`, branch-free), W — are
evaluated in loops of one output each, which the compiler vectorises (AVX2/AVX-512),
and then summed and scattered.  On the 3D drop (N 5·10⁴, 1 thread) that halved the pass
(0.50 → 0.26 s, 2.3 → 1.2 bare pair loops) and made the surface tension free beside the
viscous term; the same staging of the PPE assembly gained nothing (its one function of
r, ∇W/r, is cheap beside its scatters) and was not kept (results/bench/README.md).

Wall adhesion (``wall.adhesion``).  ``lattice`` (the paper): F_ls summed over the wall
particles.  Its tangential part along a flat wall is the lattice's corrugation, which
holds a liquid film at rest below a yield stress (benchmarks/film_flow.py).  ``normal``:
only the part along n = −Σ_wall ∇W/|·| (no grip; but at a plate's end n turns and half
the pull that holds a capillary column is lost).  ``smooth``: the normal part of the
lattice sum plus the tangential part of the wall as the continuum of its cells, each wall
particle's force the mean over k^d points of its cell (:func:`smooth_wall`): the flat
wall's grip falls 10× (k 3) to 40× (k 4), the end's pull stays within 1.3 %
(tests/test_speed_kernels.py).  The normal part stays the lattice's because a continuum
wall has no repulsive core of the cosine force: alone it lets the liquid in.
"""
import math

import numpy as np

from . import kernels
from . import _numba
from ._numba import dual, njit, prange
from .capillary import Q_CUTOFF
from .kinds import FLUID, SOLID, WALL
from .neighbors import min_image

CHUNKS = 4  # accumulation buffers for problems big enough to run in parallel
DEFICIT_FILL = (0.85, 0.95)  # kernel fill over which the deficit's weight rises 0 → 1

# cos ψ = Σ_n _CN z^n, sin ψ = ψ Σ_n _SN z^n (z = ψ²), Taylor to ψ^14 / ψ^15: for |ψ| ≤
# 3π/16 the first term left out is < 1.1e-17 / 3.5e-19
_C0, _C1, _C2, _C3, _C4, _C5, _C6, _C7 = ((-1.0) ** n / math.factorial(2 * n) for n in range(8))
_S0, _S1, _S2, _S3, _S4, _S5, _S6, _S7 = ((-1.0) ** n / math.factorial(2 * n + 1)
                                          for n in range(8))
# cos and sin of 3π/4 · (k + ½)/2 at the centres of the quarters k = 0..3 of [0, 2)
(_K0C, _K0S), (_K1C, _K1S), (_K2C, _K2S), (_K3C, _K3S) = (
    (math.cos(0.375 * math.pi * (k + 0.5)), math.sin(0.375 * math.pi * (k + 0.5)))
    for k in range(4))


@njit(inline="always")
def cos_three_quarter_pi(q):
    """cos(3π q / 4) for 0 ≤ q < 2 (the cosine force, Eq. 11, at q = r/h), to a few ulp
    (|error| < 1e-15, tests/test_speed_kernels.py), without a branch.

    q = (k + ½)/2 + τ, k = ⌊2q⌋ ∈ 0..3, |τ| ≤ ¼; with ψ = 3π τ/4 (|ψ| ≤ 3π/16) the value
    is cos θ_k cos ψ − sin θ_k sin ψ, θ_k = 3π (k + ½)/8 picked by selects and cos ψ,
    sin ψ Taylor polynomials in Estrin's form (short dependency chains).  Without
    branches the compiler vectorises a loop over the pairs of a row (the staged pair loop
    of :func:`_nonpressure_impl`): ``math.cos`` cost 70–90 ns a call, a quadrant
    reduction with branches (until session 28) 10 ns, this 3–4 ns in such a loop."""
    kf = math.floor(q * 2.0)
    psi = (q - 0.5 * kf - 0.25) * (0.75 * math.pi)
    z = psi * psi
    z2 = z * z
    z4 = z2 * z2
    cp = (_C0 + _C1 * z) + z2 * (_C2 + _C3 * z) + z4 * ((_C4 + _C5 * z) + z2 * (_C6 + _C7 * z))
    sp = psi * ((_S0 + _S1 * z) + z2 * (_S2 + _S3 * z)
                + z4 * ((_S4 + _S5 * z) + z2 * (_S6 + _S7 * z)))
    ck = _K0C if kf < 0.5 else (_K1C if kf < 1.5 else (_K2C if kf < 2.5 else _K3C))
    sk = _K0S if kf < 0.5 else (_K1S if kf < 1.5 else (_K2S if kf < 2.5 else _K3S))
    return ck * cp - sk * sp


@njit(inline="always")
def pair_force_fast(r, h, s):
    """:func:`isph.capillary.pair_force` (F = s cos(3π r / 4h) for r < 2h, else 0) with
    :func:`cos_three_quarter_pi`; equal to it to round-off (tests/test_speed_kernels.py)."""
    q = r / h
    return 0.0 if q >= Q_CUTOFF else s * cos_three_quarter_pi(q)  # (NaN stays NaN)


def _chunks(nnz):
    return 1 if nnz < _numba.PARALLEL_MIN_WORK else CHUNKS


@njit
def _smooth_wall_force(dx0, dx1, dx2, d, off, hc, scale):
    """Σ over the points δ ∈ off^d of scale · F₁(|r − δ|; h = hc) (r − δ)/|r − δ|, r =
    (dx0, dx1, dx2) from the wall particle to the fluid one; F₁ the cosine force of unit
    strength.  :func:`_nonpressure_impl` (``wall.adhesion: smooth``)."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    k = off.shape[0]
    for a in range(k):
        e0 = dx0 - off[a]
        for b in range(k):
            e1 = dx1 - off[b]
            for c in range(k if d == 3 else 1):
                e2 = dx2 - off[c] if d == 3 else 0.0
                rr = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
                if rr > 0.0:
                    f = pair_force_fast(rr, hc, scale) / rr
                    f0 += f * e0
                    f1 += f * e1
                    f2 += f * e2
    return f0, f1, f2


def smooth_wall(k, dx, h, dim):
    """(offsets, c, amplitude) of ``wall.adhesion: smooth`` with k points per axis: the
    offsets ((i + ½)/k − ½) Δx tile a wall particle's cell; c = 1 − δ_max/2h (δ_max the
    farthest point from the cell's centre, (k−1)/2k · Δx √d), so that every point within
    the shrunk range 2ch of a fluid particle belongs to a wall particle within 2h (the
    neighbour list); amplitude c^−(d+2) keeps the work of adhesion of a continuum wall,
    ∫ φ r^d dr, that the shrinking would lower.  k = 1: the lattice (no change)."""
    if k < 1:
        raise ValueError(f"wall.adhesion_points must be >= 1, got {k}")
    if k == 1:
        return _LATTICE_WALL, 1.0, 1.0
    off = ((np.arange(k) + 0.5) / k - 0.5) * dx
    c = 1.0 - (k - 1) / (2.0 * k) * dx * math.sqrt(dim) / (Q_CUTOFF * h)
    if not c > 0.5:
        raise ValueError(f"wall.adhesion smooth: h/dx = {h / dx:g} is too small for the cell "
                         f"points (range factor {c:.3f})")
    return off, c, c ** -(dim + 2)


def _nonpressure_impl(x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu, eps2,
                      s_ll, s_ls, g, out, buf, fdef, Lm, det_min, bound, ksum_full, fill_lo,
                      fill_hi, wall_visc, wall_normal, wall_off, wall_c, wall_amp, fill_out):
    """out[i] = a*_i for fluid i; out[i] = force on SOLID particle i (N); else 0.
    buf: (chunks, N, 3) scratch, (chunks, N, 10) when Lm or the fill weight is asked for.
    fdef: (nf, 3) — the wetting deficit of fluid i, the pair acceleration that the wall
    and solid neighbours lack against liquid ones, Σ_{b ∉ liquid} F_{s_ls − s_ll}(r_ab)/m
    r̂_ab (:mod:`isph.pressure`, ``wall_pressure: deficit``), weighted by the kernel fill
    (:func:`deficit_fill_weight`, limits ``fill_lo``, ``fill_hi``; ``ksum_full`` ≤ 0: no
    weight); or (1, 3), not written.  Lm: (nf, 3, 3) — the bounded renormalisation of
    fluid i (:func:`renormalisation`) from the same pass (M and the kernel sum are
    symmetric pair terms, so the half-pair loop adds them to both rows); or (1, 3, 3),
    not written.  fill_out: (nf,) — the kernel fill of fluid i (:func:`kernel_fill`,
    ``ksum_full`` > 0) from the same pass; or (0,), not written.  wall_visc: factor on
    the viscous term of pairs with WALL particles (1 no-slip, 0 free-slip walls).
    wall_normal: if True, the pair force of the WALL neighbours on fluid i is replaced by
    its component along the wall normal n_i = −Σ_wall ∇_iW_ib / |Σ_wall ∇_iW_ib|
    (``wall.adhesion: normal``); walls carry no reaction, so no pair's momentum balance
    is broken.  wall_off: (k,) offsets [m]; if
    k > 1 (``wall.adhesion: smooth``) the wall pair force on fluid i keeps its part along
    n_i and takes its tangential part from the wall as the continuum of its cells: the
    sum over WALL neighbours j of the mean over the k^d points x_j + δ, δ ∈ wall_off^d,
    of wall_amp F(|r − δ|) with the range shrunk by wall_c < 1 (so that every point within
    it belongs to a listed j).  The normal part stays the lattice's because the continuum
    has no repulsive core: alone it lets the liquid into the wall."""
    n, d = x.shape
    nsub = wall_off.shape[0]
    wall_smooth = nsub > 1
    hc = h * wall_c
    wsub = wall_amp / nsub ** d
    nchunk = buf.shape[0]
    width = buf.shape[2]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    cv = V * (2.0 * mu / rho)
    want_def = fdef.shape[0] == nf and nf > 0
    want_m = Lm.shape[0] == nf and nf > 0
    want_out = fill_out.shape[0] == nf and nf > 0
    want_fill = (want_def or want_out) and ksum_full > 0.0
    want_sym = want_m or want_fill  # buf columns 3..8: M (00 01 02 11 12 22), 9: Σ W
    sdef = s_ls - s_ll
    mx = 0  # the longest fluid row: the size of each chunk's pair buffers
    for i in range(nf):
        mx = max(mx, indptr[i + 1] - indptr[i])
    for c in prange(nchunk):
        b = buf[c]
        for i in range(n):
            for a in range(width):
                b[i, a] = 0.0
        # a row's pairs j > i: gathered (stage 1), their functions of r in loops of one
        # output each, which the compiler vectorises (stage 2), then summed (stage 3)
        pj = np.empty(mx, dtype=np.int64)
        p0 = np.empty(mx)
        p1 = np.empty(mx)
        p2 = np.empty(mx)
        pr2 = np.empty(mx)
        pr = np.empty(mx)
        pfr = np.empty(mx)
        pvis = np.empty(mx)
        pforce = np.empty(mx)
        pw = np.empty(mx if want_fill else 0)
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
            def0 = 0.0
            def1 = 0.0
            def2 = 0.0
            m00 = 0.0
            m01 = 0.0
            m02 = 0.0
            m11 = 0.0
            m12 = 0.0
            m22 = 0.0
            wsum = 0.0
            wf0 = 0.0  # wall pair force on i and the wall's kernel gradient (wall_normal)
            wf1 = 0.0
            wf2 = 0.0
            wg0 = 0.0
            wg1 = 0.0
            wg2 = 0.0
            sf0 = 0.0  # the continuum (cell-point) wall force on i (wall_smooth)
            sf1 = 0.0
            sf2 = 0.0
            npair = 0
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if j < i:
                    continue  # evaluated from row j
                dx0 = min_image(xi0 - x[j, 0], L0)
                dx1 = min_image(xi1 - x[j, 1], L1)
                dx2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
                pj[npair] = j
                p0[npair] = dx0
                p1[npair] = dx1
                p2[npair] = dx2
                pr2[npair] = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
                npair += 1
            for q in range(npair):
                pr[q] = math.sqrt(pr2[q])
            for q in range(npair):
                pfr[q] = kernels.dw_over_r(pr[q], h, d)
            for q in range(npair):
                pvis[q] = cv * pr2[q] * pfr[q] / (pr2[q] + eps2)
            for q in range(npair):  # F(r) / (m r) at unit strength
                pforce[q] = pair_force_fast(pr[q], h, 1.0) / (m * pr[q]) if pr[q] > 0.0 else 0.0
            if want_fill:
                for q in range(npair):
                    pw[q] = kernels.w(pr[q], h, d)
            for q in range(npair):
                j = pj[q]
                kj = kind[j]
                dx0 = p0[q]
                dx1 = p1[q]
                dx2 = p2[q]
                fr = pfr[q]
                visc = pvis[q]
                if kj == WALL:
                    visc *= wall_visc
                s = s_ll if kj == FLUID else s_ls
                pf = s * pforce[q]
                f0 = pf * dx0
                f1 = pf * dx1
                f2 = pf * dx2
                t0 = visc * (vi0 - vel[j, 0]) + f0
                t1 = visc * (vi1 - vel[j, 1]) + f1
                t2 = visc * (vi2 - vel[j, 2]) + f2 if d == 3 else 0.0
                if (wall_normal or wall_smooth) and kj == WALL:
                    wf0 += f0
                    wf1 += f1
                    wf2 += f2
                    wg0 += fr * dx0
                    wg1 += fr * dx1
                    wg2 += fr * dx2
                    if wall_smooth and s != 0.0:
                        c0, c1, c2 = _smooth_wall_force(dx0, dx1, dx2, d, wall_off, hc,
                                                        s * wsub / m)
                        sf0 += c0
                        sf1 += c1
                        sf2 += c2
                if want_def and kj != FLUID:
                    fd = sdef * pforce[q]
                    def0 += fd * dx0
                    def1 += fd * dx1
                    def2 += fd * dx2
                acc0 += t0
                acc1 += t1
                acc2 += t2
                if kj == FLUID or kj == SOLID:
                    b[j, 0] -= t0
                    b[j, 1] -= t1
                    b[j, 2] -= t2
                if want_sym:
                    cm = -V * fr
                    e00 = cm * dx0 * dx0
                    e01 = cm * dx0 * dx1
                    e11 = cm * dx1 * dx1
                    e02 = cm * dx0 * dx2
                    e12 = cm * dx1 * dx2
                    e22 = cm * dx2 * dx2
                    wk = pw[q] if want_fill else 0.0
                    m00 += e00
                    m01 += e01
                    m02 += e02
                    m11 += e11
                    m12 += e12
                    m22 += e22
                    wsum += wk
                    if kj == FLUID:
                        b[j, 3] += e00
                        b[j, 4] += e01
                        b[j, 5] += e02
                        b[j, 6] += e11
                        b[j, 7] += e12
                        b[j, 8] += e22
                        b[j, 9] += wk
            if wall_normal or wall_smooth:
                gg = math.sqrt(wg0 * wg0 + wg1 * wg1 + wg2 * wg2)
                if gg > 0.0:  # keep the normal part of the wall pair force; smooth: the
                    n0 = wg0 / gg  # continuum's tangential part added
                    n1 = wg1 / gg
                    n2 = wg2 / gg
                    fn = wf0 * n0 + wf1 * n1 + wf2 * n2
                    sn = sf0 * n0 + sf1 * n1 + sf2 * n2
                    acc0 += fn * n0 - wf0 + sf0 - sn * n0
                    acc1 += fn * n1 - wf1 + sf1 - sn * n1
                    acc2 += fn * n2 - wf2 + sf2 - sn * n2
            b[i, 0] += acc0
            b[i, 1] += acc1
            b[i, 2] += acc2
            if want_sym:
                b[i, 3] += m00
                b[i, 4] += m01
                b[i, 5] += m02
                b[i, 6] += m11
                b[i, 7] += m12
                b[i, 8] += m22
                b[i, 9] += wsum
            if want_def:
                fdef[i, 0] = def0
                fdef[i, 1] = def1
                fdef[i, 2] = def2
    w0 = kernels.w(0.0, h, d)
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
        if want_sym and i < nf:
            q00 = 0.0
            q01 = 0.0
            q02 = 0.0
            q11 = 0.0
            q12 = 0.0
            q22 = 0.0
            qw = 0.0
            for c in range(nchunk):
                q00 += buf[c, i, 3]
                q01 += buf[c, i, 4]
                q02 += buf[c, i, 5]
                q11 += buf[c, i, 6]
                q12 += buf[c, i, 7]
                q22 += buf[c, i, 8]
                qw += buf[c, i, 9]
            if want_m:
                _l_from_m(q00, q01, q02, q11, q12, q22, d, det_min, bound, Lm, i)
            if want_fill:
                fi = V * (w0 + qw) / ksum_full
                if want_out:
                    fill_out[i] = fi
                if want_def:
                    wgt = _fill_ramp(fi, fill_lo, fill_hi)
                    fdef[i, 0] *= wgt
                    fdef[i, 1] *= wgt
                    fdef[i, 2] *= wgt


_NONPRESSURE = dual(_nonpressure_impl)


def _nonpressure(x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu, eps2,
                 s_ll, s_ls, g, out, fdef=None, Lm=None, ksum_full=0.0, fill=DEFICIT_FILL,
                 det_min=0.05, bound=True, wall_slip=False, wall_normal=False,
                 wall_smooth=None, fill_out=None):
    """Non-pressure accelerations (see module docstring) into ``out`` (N, d); with
    ``fdef`` (nf, 3) also each fluid particle's wetting deficit, weighted by its kernel
    fill if ``ksum_full`` > 0 (the full lattice's kernel sum; :func:`deficit_fill_weight`);
    with ``Lm`` (nf, 3, 3) also the bounded renormalisation of each fluid particle
    (:func:`renormalisation` with ``det_min``, ``bound``), in the same pair loop
    (:func:`_nonpressure_impl`).  ``wall_slip``: drop the viscous term of the pairs with
    wall particles (free-slip walls; default no-slip, the wall particles at rest).
    ``wall_normal``: keep only the wall-normal part of the wall pair force on each fluid
    particle (``wall.adhesion: normal``; :func:`_nonpressure_impl`).  ``wall_smooth``:
    (offsets, c, amplitude) of :func:`smooth_wall` (``wall.adhesion: smooth``) or None.
    ``fill_out`` (nf,): also each fluid particle's kernel fill (:func:`kernel_fill`, needs
    ``ksum_full`` > 0), from the same pair loop."""
    nnz = indptr[nf]
    off, wc, wa = _LATTICE_WALL, 1.0, 1.0
    if wall_smooth is not None:
        off, wc, wa = wall_smooth
        if wall_normal:
            raise ValueError("wall_normal and wall_smooth exclude each other")
    if fill_out is None:
        fill_out = _NO_FILL
    else:
        if fill_out.shape != (nf,) or fill_out.dtype != np.float64:
            raise ValueError(f"fill_out must be a float64 array of shape ({nf},), got "
                             f"{fill_out.dtype} {fill_out.shape}")
        if not ksum_full > 0.0:
            raise ValueError(f"fill_out needs ksum_full > 0, got {ksum_full!r}")
    if fdef is None:
        fdef = _NO_DEFICIT
        if fill_out is _NO_FILL:
            ksum_full = 0.0
    if Lm is None:
        Lm = _NO_RENORM
    elif Lm.shape != (nf, 3, 3):
        raise ValueError(f"Lm must have shape ({nf}, 3, 3), got {Lm.shape}")
    lo, hi = fill
    if not 0.0 < lo < hi:
        raise ValueError(f"fill must be 0 < lo < hi, got {fill!r}")
    if not (det_min > 0):
        raise ValueError(f"det_min must be > 0, got {det_min!r}")
    sym = fdef.shape[0] == nf or fill_out.shape[0] == nf
    width = 10 if nf > 0 and (Lm.shape[0] == nf or (sym and ksum_full > 0)) else 3
    buf = np.empty((_chunks(nnz), x.shape[0], width))
    _NONPRESSURE(nnz // 2, x, vel, kind, nf, indptr, indices, lengths, h, m, V, rho, mu,
                 eps2, s_ll, s_ls, g, out, buf, fdef, Lm, float(det_min), bool(bound),
                 float(ksum_full), float(lo), float(hi), 0.0 if wall_slip else 1.0,
                 bool(wall_normal), np.ascontiguousarray(off, dtype=np.float64), float(wc),
                 float(wa), fill_out)


_NO_DEFICIT = np.zeros((1, 3))  # (1, 3): "not asked for" (never written)
_NO_FILL = np.zeros(0)  # (0,): "not asked for" (never written)
_NO_RENORM = np.zeros((1, 3, 3))  # (1, 3, 3): "not asked for" (never written)
_LATTICE_WALL = np.zeros(1)  # one point per wall particle: the lattice wall


@njit
def _fill_ramp(fill, lo, hi):
    """The deficit's weight: 0 below ``lo``, 1 above ``hi``, linear between."""
    return min(1.0, max(0.0, (fill - lo) / (hi - lo)))



@njit
def _row_fill(x, i, indptr, indices, lengths, h, V, ksum_full):
    """Kernel fill of particle i: Σ_b V W_ab over its neighbours (liquid, wall, solid;
    self included) over the full lattice's sum ``ksum_full`` (1 on the lattice)."""
    d = x.shape[1]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    s = kernels.w(0.0, h, d)
    xi0 = x[i, 0]
    xi1 = x[i, 1]
    xi2 = x[i, 2] if d == 3 else 0.0
    for k in range(indptr[i], indptr[i + 1]):
        j = indices[k]
        dx0 = min_image(xi0 - x[j, 0], L0)
        dx1 = min_image(xi1 - x[j, 1], L1)
        dx2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
        s += kernels.w(math.sqrt(dx0 * dx0 + dx1 * dx1 + dx2 * dx2), h, d)
    return V * s / ksum_full


def _fill_weight_impl(x, nf, indptr, indices, lengths, h, V, ksum_full, lo, hi, fdef):
    """Scale fdef[i] by the kernel fill of fluid i (:func:`_row_fill`): 0 below ``lo``,
    1 above ``hi``, linear between.  Each iteration writes only its own row."""
    for i in prange(nf):
        wgt = _fill_ramp(_row_fill(x, i, indptr, indices, lengths, h, V, ksum_full), lo, hi)
        fdef[i, 0] *= wgt
        fdef[i, 1] *= wgt
        fdef[i, 2] *= wgt


_FILL_WEIGHT = dual(_fill_weight_impl)


def _kernel_fill_impl(x, nf, indptr, indices, lengths, h, V, ksum_full, out):
    """out[i] = kernel fill of fluid i (:func:`_row_fill`); each iteration writes its own row."""
    for i in prange(nf):
        out[i] = _row_fill(x, i, indptr, indices, lengths, h, V, ksum_full)


_KERNEL_FILL = dual(_kernel_fill_impl)


def kernel_fill(x, nf, indptr, indices, lengths, h, V, ksum_full):
    """Kernel fill Σ_b V W_ab / (the full lattice's sum) of fluid rows 0..nf−1 (nf,):
    1 in a lattice bulk, < 1 where the kernel is cut (free surface), > 1 where the
    liquid is packed denser than one particle per Δx^d."""
    if not ksum_full > 0.0:
        raise ValueError(f"ksum_full must be > 0, got {ksum_full!r}")
    out = np.empty(int(nf))
    _KERNEL_FILL(int(indptr[nf]), x, int(nf), indptr, indices, lengths, h, V, ksum_full, out)
    return out


def deficit_fill_weight(x, nf, indptr, indices, lengths, h, V, ksum_full, fdef,
                        fill=DEFICIT_FILL):
    """Weight the wetting deficit ``fdef`` (nf, 3) in place by each particle's kernel fill:
    the deficit's Neumann condition is applied where the kernel is full (the liquid
    beside the wall) and faded out at free surfaces (contact lines, menisci), where it
    made the time step collapse (:mod:`isph.pressure`)."""
    lo, hi = fill
    if not 0.0 < lo < hi:
        raise ValueError(f"fill must be 0 < lo < hi, got {fill!r}")
    _FILL_WEIGHT(indptr[nf], x, nf, indptr, indices, lengths, h, V, ksum_full, lo, hi, fdef)


def _pressure_acc_impl(x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw, fdef, Lm,
                       renorm, out, buf):
    """out[i] = a^p_i for fluid i; force on SOLID particle i (N); else 0.  fdef (nf, 3):
    the wetting deficit that the wall pressure carries (``wall_pressure: deficit``), or
    (1, 3): none."""
    n, d = x.shape
    nchunk = buf.shape[0]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    use_def = fdef.shape[0] == nf and nf > 0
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
            e0 = fdef[i, 0] if use_def else 0.0
            e1 = fdef[i, 1] if use_def else 0.0
            e2 = fdef[i, 2] if use_def else 0.0
            pi = p[i] - p_o
            Li = Lm[i] if renorm else Lm[0]
            acc0 = 0.0
            acc1 = 0.0
            acc2 = 0.0
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if j < i:
                    continue
                kj = kind[j]
                dx0 = min_image(xi0 - x[j, 0], L0)
                dx1 = min_image(xi1 - x[j, 1], L1)
                dx2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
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
                    if use_def:
                        # + rho fdef_i.(r_j - r_i): the wall pressure the PPE solved
                        # with (isph.pressure), unclamped — a clamp here alone made the
                        # projection pump an odd-even oscillation (isph.pressure doc)
                        pj += rho * -(e0 * dx0 + e1 * dx1 + e2 * dx2)
                if not renorm:
                    coef = -m * (pi + pj) / (rho * rho) * fr
                    t0 = coef * dx0
                    t1 = coef * dx1
                    t2 = coef * dx2
                else:
                    # −m/ρ² (p_i L_i + p_j L_j) ∇_iW_ij, L = I for walls and solids
                    ci = -m * pi / (rho * rho) * fr
                    cj = -m * pj / (rho * rho) * fr
                    t0 = ci * (Li[0, 0] * dx0 + Li[0, 1] * dx1 + Li[0, 2] * dx2)
                    t1 = ci * (Li[1, 0] * dx0 + Li[1, 1] * dx1 + Li[1, 2] * dx2)
                    t2 = ci * (Li[2, 0] * dx0 + Li[2, 1] * dx1 + Li[2, 2] * dx2)
                    if kj == FLUID:
                        Lj = Lm[j]
                        t0 += cj * (Lj[0, 0] * dx0 + Lj[0, 1] * dx1 + Lj[0, 2] * dx2)
                        t1 += cj * (Lj[1, 0] * dx0 + Lj[1, 1] * dx1 + Lj[1, 2] * dx2)
                        t2 += cj * (Lj[2, 0] * dx0 + Lj[2, 1] * dx1 + Lj[2, 2] * dx2)
                    else:
                        t0 += cj * dx0
                        t1 += cj * dx1
                        t2 += cj * dx2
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


def _pressure_acc(x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw, Lm, out,
                  renorm=True, fdef=None):
    """Pressure accelerations (see module docstring) into ``out`` (N, d).
    ``Lm`` (nf, 3, 3): per-fluid-particle gradient correction (:func:`renormalisation`);
    ``renorm=False``: the paper's symmetric form, ``Lm`` not read (it may be (1, 3, 3))."""
    nnz = indptr[nf]
    buf = np.empty((_chunks(nnz), x.shape[0], 3))
    if fdef is None:
        fdef = _NO_DEFICIT
    _PRESSURE_ACC(nnz // 2, x, p, kind, nf, indptr, indices, lengths, h, m, rho, p_o, gw,
                  fdef, Lm, bool(renorm), out, buf)


@njit
def _sym_lambda_min(m00, m01, m02, m11, m12, m22, d):
    """Smallest eigenvalue of the symmetric matrix M (2×2 block if d == 2): closed form
    (3×3: the trigonometric solution of the characteristic cubic, Smith 1961)."""
    if d == 2:
        a = 0.5 * (m00 + m11)
        b = 0.5 * (m00 - m11)
        return a - math.sqrt(b * b + m01 * m01)
    q = (m00 + m11 + m22) / 3.0
    p1 = m01 * m01 + m02 * m02 + m12 * m12
    a0 = m00 - q
    a1 = m11 - q
    a2 = m22 - q
    p2 = a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * p1
    if p2 <= 1e-30 * q * q:
        return q
    pp = math.sqrt(p2 / 6.0)
    # det((M - qI)/pp) / 2
    r = (a0 * (a1 * a2 - m12 * m12) - m01 * (m01 * a2 - m12 * m02)
         + m02 * (m01 * m12 - a1 * m02)) / (2.0 * pp * pp * pp)
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    return q + 2.0 * pp * math.cos(phi + 2.0 * math.pi / 3.0)


@njit
def _l_from_m(m00, m01, m02, m11, m12, m22, d, det_min, bound, Lm, i):
    """Lm[i] from the symmetric M_i (:func:`_renorm_impl`); writes only row i."""
    for a in range(3):
        for b in range(3):
            Lm[i, a, b] = 0.0
    if d == 2:
        det = m00 * m11 - m01 * m01
        if det < det_min:
            Lm[i, 0, 0] = 1.0
            Lm[i, 1, 1] = 1.0
        else:
            sc = 1.0 / det
            if bound:
                sc *= min(1.0, _sym_lambda_min(m00, m01, 0.0, m11, 0.0, 0.0, 2))
            Lm[i, 0, 0] = m11 * sc
            Lm[i, 1, 1] = m00 * sc
            Lm[i, 0, 1] = -m01 * sc
            Lm[i, 1, 0] = -m01 * sc
        Lm[i, 2, 2] = 1.0
    else:
        c00 = m11 * m22 - m12 * m12
        c01 = m02 * m12 - m01 * m22
        c02 = m01 * m12 - m02 * m11
        det = m00 * c00 + m01 * c01 + m02 * c02
        if det < det_min:
            Lm[i, 0, 0] = 1.0
            Lm[i, 1, 1] = 1.0
            Lm[i, 2, 2] = 1.0
        else:
            sc = 1.0 / det
            if bound:
                sc *= min(1.0, _sym_lambda_min(m00, m01, m02, m11, m12, m22, 3))
            c12 = m01 * m02 - m00 * m12
            Lm[i, 0, 0] = c00 * sc
            Lm[i, 0, 1] = c01 * sc
            Lm[i, 0, 2] = c02 * sc
            Lm[i, 1, 0] = c01 * sc
            Lm[i, 1, 1] = (m00 * m22 - m02 * m02) * sc
            Lm[i, 1, 2] = c12 * sc
            Lm[i, 2, 0] = c02 * sc
            Lm[i, 2, 1] = c12 * sc
            Lm[i, 2, 2] = (m00 * m11 - m01 * m01) * sc


def _renorm_impl(x, nf, indptr, indices, lengths, h, V, det_min, bound, Lm):
    """Lm[i] = M_i⁻¹, M_i = −Σ_j V_j r_ij ⊗ ∇_iW_ij over all neighbours of fluid i
    (fluid, wall, solid); with ``bound`` scaled by min(1, λ_min(M_i)), so that no
    eigenvalue of L_i exceeds 1 (see :func:`renormalisation`).  Where det M_i < det_min
    (a particle with too few neighbours to define a gradient: spray, a one-particle
    filament) Lm[i] = I.  Each iteration writes only its own row."""
    d = x.shape[1]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    for i in prange(nf):
        m00 = 0.0
        m01 = 0.0
        m02 = 0.0
        m11 = 0.0
        m12 = 0.0
        m22 = 0.0
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2] if d == 3 else 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            dx0 = min_image(xi0 - x[j, 0], L0)
            dx1 = min_image(xi1 - x[j, 1], L1)
            dx2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
            r = math.sqrt(dx0 * dx0 + dx1 * dx1 + dx2 * dx2)
            c = -V * kernels.dw_over_r(r, h, d)
            m00 += c * dx0 * dx0
            m01 += c * dx0 * dx1
            m11 += c * dx1 * dx1
            if d == 3:
                m02 += c * dx0 * dx2
                m12 += c * dx1 * dx2
                m22 += c * dx2 * dx2
        _l_from_m(m00, m01, m02, m11, m12, m22, d, det_min, bound, Lm, i)


_RENORM = dual(_renorm_impl)


def identity_correction(nf):
    """Lm for the paper's symmetric pressure force (Eq. 3): identity per fluid particle."""
    Lm = np.zeros((nf, 3, 3))
    Lm[:, 0, 0] = Lm[:, 1, 1] = Lm[:, 2, 2] = 1.0
    return Lm


def renormalisation(x, nf, indptr, indices, lengths, h, V, det_min=0.05, out=None,
                    bound=True):
    """Per-fluid-particle correction L_i as (nf, 3, 3): M_i⁻¹ (see :func:`_renorm_impl`),
    with ``bound`` (the engine's form) scaled by min(1, λ_min(M_i)).

    Why the bound.  In the surface layer M_i loses its normal second moment (λ_min ≈ ½
    at a flat surface, ≈ 0.55 at the tips of a stretched drop), so M_i⁻¹ amplifies the
    normal pressure gradient 1.6–2×, while the PPE's Laplacian (Eqs. 5–7) does not: the
    projection then over-corrects the normal velocity of those particles, and the
    divergence left after one projection, T = I − D G A⁻¹ (D the divergence of
    the PPE's right-hand side, G the pressure gradient, A the PPE matrix), has an
    eigenvalue below −1: an odd–even-in-time mode that grows every step (σ = 0 elliptical
    drop, Δx = 0.05, t = 0.0066: −1.36; clipping L's eigenvalues at 1.5: −1.16; with the
    bound: −0.73, symmetric form −0.76; :func:`isph.stability.projection_spectrum`).  A scalar factor keeps the virial of
    the pressure pair forces isotropic (−Σ V p M L̃ᵀ = −Σ V (s p) I), so the renormalised form still carries no
    surface tension of its own, and leaves L untouched where every eigenvalue of M is
    ≥ 1 (in the bulk of a lattice λ_min(M) = 0.9999: L changes by 10⁻⁴).  ``bound=False``: the plain inverse (unstable; kept for the analysis).
    ``det_min``: threshold on det M_i (1 for a full kernel, ½ᵈ⁻¹…½ᵈ at a flat surface)."""
    if not (det_min > 0):
        raise ValueError(f"det_min must be > 0, got {det_min!r}")
    Lm = np.empty((nf, 3, 3)) if out is None else out
    _RENORM(indptr[nf], x, nf, indptr, indices, lengths, h, V, det_min, bool(bound), Lm)
    return Lm
