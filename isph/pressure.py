r"""Pressure Poisson equation (paper Eqs. 4–7) and its solution.

Discrete Laplacian (Lee et al. 2008, Eq. 5), with c_ab the pair coefficient

    c_ab = (m_b/ρ_b) · 4/(ρ_a+ρ_b) · (r_ab·∇_a W_ab)/(r_ab² + ε²)      (< 0)
    L(p)_a = Σ_b c_ab (p_a − p_b) = ∇·(∇p/ρ)_a .

Free surface — Nair & Tomar (2014), Eqs. 6–7: the neighbours that a particle near
the free surface lacks are taken at the ambient pressure p_o.  Their weight is the
kernel deficiency D_a = κ − Σ_{b present} c_ab, where the completion factor
κ = Σ_b c_ab is evaluated once per run over a full square/cubic lattice of spacing Δx
(the "exemplary full kernel neighbourhood") for the chosen kernel and h/Δx:

    L(p)_a = Σ_{b fluid} c_ab (p_a − p_b) + Σ_{b wall} c_ab (p_a − p_b) + D_a (p_a − p_o).

No particle is flagged: D_a is large at the surface and ≈ 0 (either sign) inside.

Walls (static or rigid-body particles) carry no pressure unknown.  Their pressure
enters each pair through a Neumann condition, ∂p/∂n = ρ (g − a_w)·n
(Adami et al. 2012 in pairwise form):

    p_b = p_a + ρ (g − a_b)·(r_b − r_a) ,

so that the wall terms are known and move to the right-hand side, and walls hold
hydrostatic fluid exactly.  The same per-pair wall pressure is used in the pressure
gradient, which makes fluid → wall forces exact reactions.

``numerics.wall_pressure: deficit`` adds the wetting deficit of the pairwise force to
that Neumann condition, ∂p/∂n = ρ (g − a_w + f_a)·n:

    p_b = p_a + ρ (g − a_b + f_a)·(r_b − r_a) ,   f_a = Σ_{b wall/solid} F_{s_ls − s_ll}(r_ab)/m r̂_ab ,

f_a the pair acceleration that particle a's wall neighbours lack against a liquid
continuation of the same lattice (Eq. 12 with strength s_ls − s_ll; zero for s_ls =
s_ll and without surface tension).  Why: a wall of the mirror kind acts on the liquid as
liquid would (its pressure is the liquid's, ≈ −P_v) except that it pulls with s_ls
instead of s_ll, so the first rows feel a net pull away from the wall, f_a, that no
pressure gradient answers (the Neumann condition fixes ∂p/∂n = ρg·n); they lift until
the kernel deficiency of the gap lowers their pressure: a 90° sessile drop's first row
rests 2.1 Δx from the wall particles instead of Δx, and the drop pulls its base in
(cap-fit angle 126°).  With f_a in ∂p/∂n the pressure gradient that balances the pull
is part of the solution, and the liquid keeps the lattice spacing (flat 2D layer, rows
at 0.98–1.11 Δx for θ = 10°–150° without the fade below; 1.11 / 1.10 / 1.01 Δx at
10° / 30° / 90° with it).  Only the deficit enters, not the
particle's whole a*: with all of a* (a Neumann condition in the projection's sense)
the wall also cancels the liquid's own restoring forces and the layer drifts into it.
The deficit is faded out where the kernel is not full (weight 0 below a kernel fill of
0.85, 1 above 0.95, :func:`isph.forces.deficit_fill_weight`): applied everywhere, it made
the time step collapse at free surfaces near walls — the capillary rise's meniscus
(Δx 0.0625 mm, w 0.5 mm, t = 0.0099 s) and the liquid-bridge settling (Δx 1.5 µm,
3.6 µs) — and it sank ~5 contact-line particles into the wall.  The fade keeps the
standoff fix (flat layer 1.01 Δx at 90°; sessile 0.95–1.07 Δx) but gives back part of
the angle correction at the contact line (60°: paper's method 61.0° without the fade,
68.5° with it, mirror 74.6°; R₀/Δx = 20, renormalised).  Applying the deficit to the
first row only instead compressed that row to 0.78 Δx and opened 1.78 Δx behind it.
Experimental: with the fade (and the clamp below) the capillary rise (Δx 0.0625 mm,
w 0.5 mm, renormalised, Eq. 24's 30°) still collapsed, later (t = 0.085 s of 0.3 s);
without the clamp it runs to 0.3 s (session 24; its column is 58 % short of Jurin's,
Eq. 24 wets too little on this wall as on the mirror one, and the deficit wall's table
starts at 40.8°).  A 150° flat layer without gravity leaves the wall (it stayed at
1.09 Δx without the fade).

The pressure force uses exactly this wall pressure, whatever the sign of p_a or p_b.
Until session 24 it clamped the deficit's wall pressure at min(mirror, p_o) (so that
the deficit "did not turn the wall into a suction cup"), but the PPE did not, and the
mismatch drove an odd–even ringing that grew with the drop.  The projection is
approximate (:mod:`isph.stability`, ``isph measure projection``): on a drop resting on
the deficit wall it has a mode at the drop's base that it nearly reverses (most negative
eigenvalue −0.12 / −0.60 / −0.92 at R₀/Δx 10 / 40 / 60 on the clamped runs; mirror wall
+0.003 at 10, −0.001 at 60), and the clamp, acting on alternate steps, fed it: a 110° drop (no
gravity, R₀/Δx 60) rang with its base rows at ±0.31 √(σ/ρR₀) (a sign flip every step),
its bulk at ∓0.14…0.20, a mean pressure rising by 110 σ/R₀ from the top to the base and
its first row at 1.30 Δx; it read 117.6° where it now reads 112.5°.  Neither half the
time step, the symmetric gradient nor a two-step average of the deficit stopped it;
without the clamp it dies out from the same state within 20 steps (|v| 0.31 → 0.008).
The clamp also lifted strongly dewetting drops off (s_ls/s_ll ≤ 0.28 at Bo 0.5,
:mod:`isph.wetting`); without it they stay on the wall.  The mode itself stays: its
eigenvalue goes on falling with the drop (−0.59 / −0.87 at R₀/Δx 40 / 60 relaxed without
the clamp) and passes −1 near R₀/Δx 80 (−1.03), where a 110° drop rings by itself.  So
without density relaxation the deficit wall serves 2D drops up to R₀/Δx ≈ 60 at h/Δx
3.75; check a larger scene with ``isph measure projection`` (most negative eigenvalue
> −1).  Its cause is the packing: the deficit wall packs the liquid above it densely
(kernel fill 1.06–1.14 over the lowest 8 Δx of the 110° drop at R₀/Δx 40 and 60,
1.09–1.17 at 80; mirror wall 0.92–1.02), which the divergence-free projection never
undoes.  With the one-sided density
relaxation below (α = 0.05) the fill there is 1.03–1.05, the most negative eigenvalue
−0.058 / −0.056 / −0.055 at R₀/Δx 40 / 60 / 80 (80: t = 2, no ringing), and the same
s_ls/s_ll (0.541) reads 107.21° / 107.86° / 108.09° / 107.97° at R₀/Δx 20 / 40 / 60 / 80
(t = 15 / 15 / 15 / 2) — 3–4° more wetting than without α, so the wetting table has
rows at α = 0.05 of their own (:mod:`isph.wetting`; a calibrated run uses the rows of
its α).

Projection: a full step, u^{n+1} = u** − Δt ∇p/ρ, so the PPE reads L(p) = ∇·u** / Δt,
∇·u_a = −(1/ρ_a) Σ m_b u_ab·∇_aW_ab (the argument ``dt_half`` of :meth:`PPE.assemble`
is that Δt).

Over-density (``numerics.density_relaxation`` α, default 0 = the paper's divergence-free
source): the projection keeps ∇·u = 0 but does not restore a number density that has
drifted, and a wetted slot packs its liquid 5–7 % denser than one particle per Δx^d
(capillary rise, calibrated wall; measured by :mod:`isph.measure.rise`'s ``slot_fill``),
which makes the column that much heavier.  With α > 0 each fluid row's source gains
α (φ_a − 1)_+ / Δt², φ_a = Σ_b V W_ab / (the full lattice's sum) its kernel fill: the
density-invariant source of ISPH (Shao & Lo 2003; combined with the divergence source
as in Hu & Adams 2007 and Asai et al. 2012), here one-sided — only an overfull kernel
is pushed out (a fraction α of its excess per step), so that free surfaces and contact
lines, where the kernel is cut (φ < 1), are left to the Nair–Tomar model as before.

The system is written as A p = b with A = −L (positive diagonal, negative
off-diagonals, symmetric for equal particle volumes) and solved with Jacobi-PCG
(numba, symmetric upper-triangle storage) warm-started from the last pressure, or
with scipy.

``numerics.preconditioner: amg`` with the numba solver: CG on the same matrix and the
same parallel mat-vec, preconditioned by one smoothed-aggregation AMG V-cycle (pyamg)
of an *auxiliary* matrix P — the PPE matrix's nearest-neighbour part.  P keeps the
pairs closer than ``AUX_RADIUS`` = 1.5 Δx (9 entries a row in 2D, ~19 in 3D, instead of
~170 / ~800), scales their coefficients by one global factor so that the off-diagonal
sum equals the full matrix's, and keeps each row's free-surface and wall part
D_a = A_aa + Σ_b A_ab.  P and A discretise the same operator with the same boundary
conditions, so they are spectrally equivalent and the iteration count stops growing
with N; a V-cycle on P costs about one mat-vec with A.  Measured (2D drop, N = 10⁵,
h/Δx = 3.75): 179 → 22 iterations.  pyamg builds the hierarchy; the cycle itself runs
compiled (:class:`isph.amg.VCycle`, pyamg's cycle operation for operation), and the
hierarchy is kept for ``AMG_REUSE_SOLVES`` solves — a kept hierarchy is the exact
V-cycle of a slightly older SPD matrix, so CG on the current matrix stays exact and only
its iteration count can grow (rebuilt sooner when it grows by ``AMG_REBUILD_GROWTH``;
a solve it cannot finish is continued with a fresh one; dropped after every output
frame so that resumed runs stay bitwise).  Both together: 1.5–1.8× faster solves
(benchmarks/amg_vcycle.py).  Below ~2·10⁴ fluid particles Jacobi's cheaper
iterations win (results/bench/README.md).

``numerics.preconditioner: deflation`` (:mod:`isph.deflation`): Jacobi-PCG deflated by
a coarse space of cell aggregates (side 2h): x₀ corrected by the coarse solve and every
search direction kept A-orthogonal to the aggregates' indicator vectors, with E = Zᵀ A Z
factored (banded Cholesky) every solve and the rows of A Z filled by the assembly.  The
iteration count stops growing with N (2D drop 14 at N 4·10³ and at 10⁵, where Jacobi
needs 35 / 165; 3D 8 → 13 from 10³ to 10⁵, Jacobi 9 → 33) at about Jacobi's cost per
iteration; in one run against AMG its step is 1.49× / 1.42× faster at 2D N 10⁵ / 10⁶
and 1.06× / 1.12× at 3D N 5·10⁴ / 10⁵ (benchmarks/ppe_deflation.py --variants
jacobi,deflation,amg).  Hence the default ``auto``: Jacobi until a solve needs more than
``AUTO_SWITCH_ITERATIONS``, deflated from the next assembly on; a Jacobi solve that
runs out of iterations is redone with AMG, and AMG serves the rest of the run.  The
deflated CG tests only true residuals (the start's recomputed after the coarse
correction), stops when it diverges, and a solve it cannot finish is redone with
Jacobi-PCG (``PPE.deflation_fallbacks``); deflation needs A Z consistent with A — off by
1e-6 relative, it diverges.
Models: ``nair_tomar`` (above), ``none`` (D = 0; pure Neumann, the mean pressure is
pinned to p_o), ``heuristic`` (particles with kernel sum below a threshold are set to
p_o, the approach the paper argues against; kept for comparison).
"""
import math

import numpy as np

from . import kernels
from ._numba import dual, njit, prange
from .amg import VCycle
from .deflation import (CODE_BITS, CODE_MASK, DEFLATION_CELL, CoarseSpace, aggregates, capacity,
                        NO_SLOT_TABLE, compact_row, reach, slot, slot_table)
from .deflation import band_solve as _band_solve
from .config import have_pyamg, ppe_option_error
from .forces import _NO_DEFICIT, kernel_fill
from .neighbors import min_image

MODES = {"nair_tomar": 0, "none": 1, "heuristic": 2}
# no A Z rows to fill (solves other than the deflated one)
_NO_AZ = (np.zeros(0, dtype=np.int32), np.zeros(0, dtype=np.int64),
          np.zeros(10, dtype=np.int64), np.zeros(1, dtype=np.int32),
          np.zeros((0, 1), dtype=np.int32), np.zeros((0, 1)), np.zeros(0, dtype=np.int32),
          np.zeros(0, dtype=np.int64))


class PressureSolveError(RuntimeError):
    """The PPE solve did not converge; carries the residual and iteration count."""

    def __init__(self, msg, residual, iterations):
        super().__init__(msg)
        self.residual = residual
        self.iterations = iterations


def lattice_offsets(dim, dx, h):
    """Offsets of a full square/cubic lattice neighbourhood within 2h (self excluded)."""
    n = int(math.ceil(2.0 * h / dx)) + 1
    r = np.arange(-n, n + 1) * dx
    grids = np.meshgrid(*([r] * dim), indexing="ij")
    pts = np.stack([g.ravel() for g in grids], axis=1)
    d = np.sqrt((pts ** 2).sum(1))
    keep = (d > 0) & (d < 2.0 * h)
    return pts[keep]


def kappa(dim, dx, h, rho, eps):
    """Kernel completion factor κ of Eq. 7 [1/(kg m^-3 · m^2)], by lattice summation."""
    if dim not in (2, 3) or not (dx > 0 and h > 0 and rho > 0):
        raise ValueError("kappa needs dim in (2, 3) and positive dx, h, rho")
    off = lattice_offsets(dim, dx, h)
    r = np.sqrt((off ** 2).sum(1))
    V = dx ** dim
    f = np.array([kernels.dw_over_r(ri, h, dim) for ri in r])
    return float(np.sum(V * (2.0 / rho) * r * r * f / (r * r + eps * eps)))


def lattice_kernel_sum(dim, dx, h):
    """Σ_b V_b W_ab over a full lattice, self included (≈ 1)."""
    off = lattice_offsets(dim, dx, h)
    r = np.sqrt((off ** 2).sum(1))
    V = dx ** dim
    return float(V * (kernels.w(0.0, h, dim) + sum(kernels.w(ri, h, dim) for ri in r)))


def _upper_scan(indptr, indices, nf, hptr, ibase, bad, top):
    """hptr = prefix sums of the number of fluid neighbours j > i of each fluid row i
    (the entries kept of the symmetric matrix); ibase[i] = where they start in
    ``indices`` if the row is partitioned (j < i, then fluid j > i, then j ≥ nf: see
    NeighborSearch), else bad[i] = True (the PPE then keeps its own index copy);
    top[i] = the largest of i and its fluid neighbours j > i."""
    for i in prange(nf):
        c = 0
        g = 0
        first = -1
        wrong = False
        mx = i
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            grp = 0 if j < i else (1 if j < nf else 2)
            if grp < g:
                wrong = True
            g = grp
            if grp == 1:
                c += 1
                mx = max(mx, j)
                if first < 0:
                    first = k
        top[i] = mx
        hptr[i + 1] = c
        ibase[i] = first if first >= 0 else indptr[i]
        bad[i] = wrong
    hptr[0] = 0
    for i in range(nf):
        hptr[i + 1] += hptr[i]


_UPPER = dual(_upper_scan)


def _assemble_impl(x, vel, kind, nf, indptr, indices, lengths, h, V, rho, eps2, kap, mode,
                   gw, fdef, p_o, dt_half, ksum_full, threshold, clip, hptr, hidx, hcoef, diag,
                   rhs, deficiency, flagged, buf, own, write_idx, agg, codes, grid, table, azc,
                   azv, azn, azbw, azt, azt_lo, azt_off, res, lut):
    """Each pair once, from the row of its lower index (a fluid–wall pair from the fluid
    row); the symmetric sums (Σc over fluid neighbours, the divergence, the heuristic
    elimination) go to both rows through the chunk buffers buf (chunks, nf, 3); the wall
    sums, which only the own row adds, to own (nf, 2).  With ``azc`` of nf rows, also the
    rows of A Z for the deflated solve (:mod:`isph.deflation`: agg, codes, grid, table
    from :func:`isph.deflation.aggregates`): row i's slots from its pairs j > i, and row
    j's from the same coefficient through chunk ch's buffer at the mirrored slot (the
    cell offset negated), so that no pair is evaluated twice; then each row adds the
    chunk buffers that hold it, in chunk order, and is compacted.  The buffers are the
    rows of azt (rows, slots): chunk ch's covers rows azt_lo[ch] ≤ j < azt_lo[ch] +
    azt_off[ch + 1] − azt_off[ch] (its first row to the largest neighbour of its rows) at
    azt_off[ch] + j − azt_lo[ch].  A pair's slot is lut[res[i], res[j]] where res has
    nf rows (:func:`isph.deflation.slot_table`), else :func:`isph.deflation.slot`.
    azbw[i] = the row's largest |agg(j) − agg(i)|."""
    d = x.shape[1]
    nchunk = buf.shape[0]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    cc = V * (2.0 / rho)
    use_def = fdef.shape[0] == nf and nf > 0
    do_az = azc.shape[0] == nf and nf > 0
    use_lut = res.shape[0] == nf
    gR, gn0, gn1, gn2 = grid[0], grid[1], grid[2], grid[3]
    gp0, gp1, gp2 = grid[4] != 0, grid[5] != 0, grid[6] != 0
    # heuristic flags first (kernel sum), so rows can eliminate flagged neighbours
    if mode == 2:
        w0 = kernels.w(0.0, h, d)
        for i in prange(nf):
            s = w0
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                r2 = 0.0
                for a in range(d):
                    dx = min_image(x[i, a] - x[j, a], lengths[a])
                    r2 += dx * dx
                s += kernels.w(math.sqrt(r2), h, d)
            flagged[i] = V * s < threshold * ksum_full
    nslot = azv.shape[1]
    for ch in prange(nchunk):
        bb = buf[ch]
        for i in range(nf):
            for a in range(3):
                bb[i, a] = 0.0
        tt = azt[azt_off[ch]:azt_off[ch + 1]]  # (0, 1) when there is no A Z to fill
        tlo = azt_lo[ch]
        if do_az:
            for r in range(tt.shape[0]):
                for sl in range(nslot):
                    tt[r, sl] = 0.0
        for i in range(ch * nf // nchunk, (ch + 1) * nf // nchunk):
            sum_f = 0.0
            sum_w = 0.0
            div = 0.0
            wall_rhs = 0.0
            elim = 0.0
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            xi2 = x[i, 2] if d == 3 else 0.0
            vi0 = vel[i, 0]
            vi1 = vel[i, 1]
            vi2 = vel[i, 2] if d == 3 else 0.0
            fi = mode == 2 and flagged[i]
            e0 = fdef[i, 0] if use_def else 0.0
            e1 = fdef[i, 1] if use_def else 0.0
            e2 = fdef[i, 2] if use_def else 0.0
            pos = hptr[i]
            cur = -1  # A Z: the slot being summed into acc (neighbours come cell by cell)
            acc = 0.0
            ci0 = ci1 = ci2 = 0
            ri = res[i] if use_lut else 0
            if do_az:
                ci0 = codes[i] & CODE_MASK
                ci1 = (codes[i] >> CODE_BITS) & CODE_MASK
                ci2 = codes[i] >> (2 * CODE_BITS)
                for sl in range(nslot):
                    azv[i, sl] = 0.0
            for k in range(indptr[i], indptr[i + 1]):
                j = indices[k]
                if j < i:
                    continue  # evaluated from row j
                dx0 = min_image(xi0 - x[j, 0], L0)
                dx1 = min_image(xi1 - x[j, 1], L1)
                dx2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
                r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2
                r = math.sqrt(r2)
                fr = kernels.dw_over_r(r, h, d)
                c = cc * r2 * fr / (r2 + eps2)
                udot = (vi0 - vel[j, 0]) * dx0 + (vi1 - vel[j, 1]) * dx1
                if d == 3:
                    udot += (vi2 - vel[j, 2]) * dx2
                dv = V * udot * fr  # the same from either side
                div -= dv
                if j < nf:
                    sum_f += c
                    bb[j, 0] += c
                    bb[j, 1] -= dv
                    fj = mode == 2 and flagged[j]
                    if fi or fj:
                        hcoef[pos] = 0.0
                        if fj:
                            elim += c * p_o
                        if fi:
                            bb[j, 2] += c * p_o
                    else:
                        hcoef[pos] = c
                    if do_az:
                        if use_lut:
                            sl = lut[ri, res[j]]
                        else:
                            sl = slot(ci0, ci1, ci2, codes[j], gR, gn0, gn1, gn2, gp0, gp1,
                                      gp2, d)
                        cij = hcoef[pos]
                        tt[j - tlo, nslot - 1 - sl] += cij  # row j's: the offset negated
                        if sl == cur:
                            acc += cij
                        else:
                            if cur >= 0:
                                azv[i, cur] += acc
                            cur = sl
                            acc = cij
                    if write_idx:
                        hidx[pos] = j
                    pos += 1
                else:
                    sum_w += c
                    # p_i - p_j = -rho (g - a_j + fdef_i).(r_j - r_i) = rho (...).r_ij
                    gdot = (gw[j, 0] + e0) * dx0 + (gw[j, 1] + e1) * dx1
                    if d == 3:
                        gdot += (gw[j, 2] + e2) * dx2
                    wall_rhs += c * rho * gdot
            bb[i, 0] += sum_f
            bb[i, 1] += div
            bb[i, 2] += elim
            own[i, 0] = sum_w
            own[i, 1] = wall_rhs
            if do_az and cur >= 0:
                azv[i, cur] += acc
    for i in prange(nf):
        sum_f = 0.0
        div = 0.0
        elim = 0.0
        sum_w = own[i, 0]
        wall_rhs = own[i, 1]
        for ch in range(nchunk):
            sum_f += buf[ch, i, 0]
            div += buf[ch, i, 1]
            elim += buf[ch, i, 2]
        # L(p)_i = diagL p_i - sum coef p_j + wall_rhs - D p_o   (wall_rhs: c (p_i - p_j) known)
        if mode == 0:
            D = kap - sum_f - sum_w
            if clip and D > 0.0:
                D = 0.0  # overfull kernel: no coupling to p_o of the wrong sign
            diagL = sum_f + D
        else:
            D = 0.0
            diagL = sum_f
        deficiency[i] = D
        if mode == 2 and flagged[i]:
            diag[i] = 1.0
            rhs[i] = p_o
        else:
            # A = -L :  -diagL p_i + sum coef p_j = -(div/dt_half) + wall_rhs - D p_o
            diag[i] = -diagL
            rhs[i] = -(div / dt_half) + wall_rhs - D * p_o - elim
        if do_az:
            for ch in range(nchunk):
                r = i - azt_lo[ch]
                if 0 <= r < azt_off[ch + 1] - azt_off[ch]:
                    for sl in range(nslot):
                        azv[i, sl] += azt[azt_off[ch] + r, sl]
            na, bwi = compact_row(codes, grid, table, i, agg[i], azc, azv, d)
            azn[i] = na
            azbw[i] = bwi
            azv[i, 0] += diag[i]


_ASSEMBLE = dual(_assemble_impl)


@njit
def _symv_chunk(ch, nchunk, nf, hptr, iarr, ibase, hcoef, xin, qc):
    """Upper-triangle product of rows in chunk ch into qc (nf,): qc_i += Σ_j a_ij x_j,
    qc_j += a_ij x_i (zeroed here).  Row i's columns: iarr[ibase[i]:], its values:
    hcoef[hptr[i]:hptr[i+1]]."""
    for i in range(nf):
        qc[i] = 0.0
    for i in range(ch * nf // nchunk, (ch + 1) * nf // nchunk):
        xi = xin[i]
        s = 0.0
        off = ibase[i] - hptr[i]
        for k in range(hptr[i], hptr[i + 1]):
            j = iarr[off + k]
            a = hcoef[k]
            s += a * xin[j]
            qc[j] += a * xi
        qc[i] += s


@njit
def _start_chunk(ch, nchunk, n, b, mb, diag, dinv):
    """Chunk ch of a CG start: b −= mb, the Jacobi weights dinv; returns its Σ b²."""
    s = 0.0
    for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
        b[i] -= mb
        dinv[i] = 1.0 / diag[i] if diag[i] != 0.0 else 1.0
        s += b[i] * b[i]
    return s


@njit
def _row_product(i, diag, v, qbuf):
    """(A v)_i: the diagonal term plus the chunk buffers of the symmetric mat-vec, summed
    in chunk order (thread-count independent)."""
    s = diag[i] * v[i]
    for c in range(qbuf.shape[0]):
        s += qbuf[c, i]
    return s


@njit
def _apply_chunk(ch, nchunk, n, diag, p, qbuf, q):
    """Chunk ch of q = A p from the mat-vec's chunk buffers; returns its Σ p·q."""
    s = 0.0
    for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
        qi = _row_product(i, diag, p, qbuf)
        q[i] = qi
        s += p[i] * qi
    return s


@njit
def _coarse_sum(cbuf, cv):
    """cv = Σ over the chunks of cbuf (chunks, nc), in chunk order."""
    for J in range(cv.shape[0]):
        s = 0.0
        for ch in range(cbuf.shape[0]):
            s += cbuf[ch, J]
        cv[J] = s


@njit
def _chunk_sum(part, col):
    """Σ over the chunks of part[:, col], in chunk order (thread-count independent)."""
    s = 0.0
    for ch in range(part.shape[0]):
        s += part[ch, col]
    return s


def _pcg_impl(diag, hptr, iarr, ibase, hcoef, nf, b, xv, tol, maxiter, project_mean, qbuf):
    """Jacobi-preconditioned CG on the symmetric matrix stored as its diagonal and
    strict upper triangle (hptr, columns iarr[ibase[i]:], hcoef: at most 6 bytes per
    matrix entry instead of 12, 4 when the columns are the neighbour list's own).  Per iteration four parallel regions: the
    chunked mat-vec (chunk buffers qbuf (chunks, nf)), its reduction with p·q, the update
    with ‖r‖² and r·z, the search direction.  Every sum runs over the fixed chunks and
    then in chunk order, so the result does not depend on the number of threads.
    Returns (iterations, relative residual); iterations < 0 flags a breakdown."""
    n = nf
    nchunk = qbuf.shape[0]
    dinv = np.empty(n)
    r = np.empty(n)
    q = np.empty(n)
    p = np.empty(n)
    part = np.zeros((nchunk, 2))
    mb = 0.0
    if project_mean:
        for i in range(n):
            mb += b[i]
        mb /= n
    for ch in prange(nchunk):
        part[ch, 0] = _start_chunk(ch, nchunk, n, b, mb, diag, dinv)
    bnorm = math.sqrt(_chunk_sum(part, 0))
    if bnorm == 0.0:
        for i in range(n):
            xv[i] = 0.0
        return 0, 0.0
    # r = b − A x ; p = z = D⁻¹ r
    for ch in prange(nchunk):
        _symv_chunk(ch, nchunk, n, hptr, iarr, ibase, hcoef, xv, qbuf[ch])
    for ch in prange(nchunk):
        s = 0.0
        t = 0.0
        for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            ri = b[i] - _row_product(i, diag, xv, qbuf)
            r[i] = ri
            p[i] = dinv[i] * ri
            s += ri * ri
            t += ri * p[i]
        part[ch, 0] = s
        part[ch, 1] = t
    rr = _chunk_sum(part, 0)
    rz = _chunk_sum(part, 1)
    res = math.sqrt(rr) / bnorm
    if res < tol:
        return 0, res
    it = 0
    while it < maxiter:
        it += 1
        for ch in prange(nchunk):
            _symv_chunk(ch, nchunk, n, hptr, iarr, ibase, hcoef, p, qbuf[ch])
        for ch in prange(nchunk):
            part[ch, 0] = _apply_chunk(ch, nchunk, n, diag, p, qbuf, q)
        pq = _chunk_sum(part, 0)
        if not pq > 0.0:
            return -it, res  # breakdown: A not positive definite along p (or NaN)
        alpha = rz / pq
        mr = 0.0
        if project_mean:
            for i in range(n):
                mr += r[i] - alpha * q[i]
            mr /= n
        for ch in prange(nchunk):
            s = 0.0
            t = 0.0
            for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
                xv[i] += alpha * p[i]
                ri = r[i] - alpha * q[i] - mr
                r[i] = ri
                s += ri * ri
                t += ri * dinv[i] * ri
            part[ch, 0] = s
            part[ch, 1] = t
        rr = _chunk_sum(part, 0)
        rz_new = _chunk_sum(part, 1)
        res = math.sqrt(rr) / bnorm
        if res < tol:
            return it, res
        beta = rz_new / rz
        rz = rz_new
        for i in prange(n):
            p[i] = dinv[i] * r[i] + beta * p[i]
    return it, res


_PCG = dual(_pcg_impl)


def _dpcg_impl(diag, hptr, iarr, ibase, hcoef, nf, b, xv, tol, maxiter, qbuf, agg, azc, azv,
               azn, lb, cbuf):
    """Deflated Jacobi-PCG (Saad et al. 2000; :mod:`isph.deflation`): the start corrected
    by the coarse solve, x ← x + Z E⁻¹ Zᵀ r (then r = b − A x by a second mat-vec), and
    every search direction p = z − Z E⁻¹ (A Z)ᵀ z.  The same matrix storage, chunks and fixed-order sums as :func:`_pcg_impl`;
    the coarse sums go through the chunk buffers cbuf (chunks, nc), the banded coarse
    solve runs serially.  Returns (iterations, relative residual); iterations < 0 flags
    a breakdown."""
    n = nf
    nchunk = qbuf.shape[0]
    nc = lb.shape[0]
    dinv = np.empty(n)
    r = np.empty(n)
    q = np.empty(n)
    p = np.zeros(n)  # β p with β = 0 on the first pass: must not be NaN garbage
    cv = np.empty(nc)
    part = np.zeros((nchunk, 2))
    for ch in prange(nchunk):
        part[ch, 0] = _start_chunk(ch, nchunk, n, b, 0.0, diag, dinv)
    bnorm = math.sqrt(_chunk_sum(part, 0))
    if bnorm == 0.0:
        for i in range(n):
            xv[i] = 0.0
        return 0, 0.0
    # r = b − A x, and Zᵀ r into the chunk buffers
    for ch in prange(nchunk):
        _symv_chunk(ch, nchunk, n, hptr, iarr, ibase, hcoef, xv, qbuf[ch])
    for ch in prange(nchunk):
        cb = cbuf[ch]
        for J in range(nc):
            cb[J] = 0.0
        for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            ri = b[i] - _row_product(i, diag, xv, qbuf)
            r[i] = ri
            cb[agg[i]] += ri
    # coarse correction of the start: y = E⁻¹ Zᵀ r, x += Z y, and r = b − A x again by a
    # mat-vec (not r −= (A Z) y: every residual CG tests is then b − A x itself, whatever
    # A Z is, so a wrong A Z could only slow the solve, never pass a wrong answer)
    _coarse_sum(cbuf, cv)
    _band_solve(lb, cv)
    for i in prange(n):
        xv[i] += cv[agg[i]]
    for ch in prange(nchunk):
        _symv_chunk(ch, nchunk, n, hptr, iarr, ibase, hcoef, xv, qbuf[ch])
    for ch in prange(nchunk):
        s = 0.0
        t = 0.0
        cb = cbuf[ch]
        for J in range(nc):
            cb[J] = 0.0
        for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
            ri = b[i] - _row_product(i, diag, xv, qbuf)
            r[i] = ri
            zi = dinv[i] * ri
            s += ri * ri
            t += ri * zi
            for k in range(azn[i]):
                cb[azc[i, k]] += azv[i, k] * zi  # (A Z)ᵀ z
        part[ch, 0] = s
        part[ch, 1] = t
    rr = _chunk_sum(part, 0)
    rz = _chunk_sum(part, 1)
    res = math.sqrt(rr) / bnorm
    if res < tol:
        return 0, res
    res0 = res
    beta = 0.0
    it = 0
    while True:
        # p = β p + z − Z μ,  μ = E⁻¹ (A Z)ᵀ z  (the sums of the last update pass)
        _coarse_sum(cbuf, cv)
        _band_solve(lb, cv)
        for i in prange(n):
            p[i] = dinv[i] * r[i] - cv[agg[i]] + beta * p[i]
        if it >= maxiter:
            break
        it += 1
        for ch in prange(nchunk):
            _symv_chunk(ch, nchunk, n, hptr, iarr, ibase, hcoef, p, qbuf[ch])
        for ch in prange(nchunk):
            part[ch, 0] = _apply_chunk(ch, nchunk, n, diag, p, qbuf, q)
        pq = _chunk_sum(part, 0)
        if not pq > 0.0:
            return -it, res  # breakdown: A not positive definite along p (or NaN)
        alpha = rz / pq
        for ch in prange(nchunk):
            s = 0.0
            t = 0.0
            cb = cbuf[ch]
            for J in range(nc):
                cb[J] = 0.0
            for i in range(ch * n // nchunk, (ch + 1) * n // nchunk):
                xv[i] += alpha * p[i]
                ri = r[i] - alpha * q[i]
                r[i] = ri
                zi = dinv[i] * ri
                s += ri * ri
                t += ri * zi
                for k in range(azn[i]):
                    cb[azc[i, k]] += azv[i, k] * zi
            part[ch, 0] = s
            part[ch, 1] = t
        rr = _chunk_sum(part, 0)
        rz_new = _chunk_sum(part, 1)
        res = math.sqrt(rr) / bnorm
        if res < tol:
            return it, res
        if not res < DPCG_DIVERGED * res0:
            return it, res  # diverging (A Z inconsistent with A): the caller falls back
        beta = rz_new / rz
        rz = rz_new
    return it, res


_DPCG = dual(_dpcg_impl)
# the deflated CG stops once its residual exceeds this multiple of its start's: measured,
# an A Z off A·Z by 1e-6 relative (tests/test_deflation.py) makes it diverge to 1e13
DPCG_DIVERGED = 1e4

def _no_az(nchunk):
    """The assembly's A Z arguments when it fills no A Z (solves other than the deflated
    one): empty rows, ``nchunk`` empty chunk buffers, no slot table."""
    return _NO_AZ + (np.zeros((0, 1)), np.zeros(nchunk, dtype=np.int64),
                     np.zeros(nchunk + 1, dtype=np.int64)) + NO_SLOT_TABLE


AUX_RADIUS = 1.5  # pairs kept in the auxiliary AMG matrix: r < AUX_RADIUS Δx


def _matvec_impl(diag, hptr, iarr, ibase, hcoef, nf, xin, qbuf, out):
    """out = A xin (diagonal + symmetric strict upper triangle), chunked like the PCG."""
    nchunk = qbuf.shape[0]
    for ch in prange(nchunk):
        _symv_chunk(ch, nchunk, nf, hptr, iarr, ibase, hcoef, xin, qbuf[ch])
    for i in prange(nf):
        out[i] = _row_product(i, diag, xin, qbuf)


_MATVEC = dual(_matvec_impl)


@njit
def _dot(a, b):
    """Serial dot product (fixed order: the result does not depend on threads)."""
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@njit
def _aux_entries(hptr, iarr, ibase, hcoef, nf, thr):
    """Strict-upper entries of A with |a| ≥ thr (rows, cols, vals) and, per row, the
    full and the kept off-diagonal sums."""
    cnt = 0
    for k in range(hptr[nf]):
        if abs(hcoef[k]) >= thr:
            cnt += 1
    rows = np.empty(cnt, np.int64)
    cols = np.empty(cnt, np.int64)
    vals = np.empty(cnt)
    full = np.zeros(nf)
    kept = np.zeros(nf)
    n = 0
    for i in range(nf):
        off = ibase[i] - hptr[i]
        for k in range(hptr[i], hptr[i + 1]):
            j = iarr[off + k]
            a = hcoef[k]
            full[i] += a
            full[j] += a
            if abs(a) >= thr:
                rows[n] = i
                cols[n] = j
                vals[n] = a
                n += 1
                kept[i] += a
                kept[j] += a
    return rows, cols, vals, full, kept

# numerics.preconditioner auto: switch Jacobi -> the deflated solve after a Jacobi solve
# needing more iterations than this.  Session 27 (benchmarks/ppe_deflation.py, the same
# drop stepped both ways in one process, 1 and 2 threads; results/bench/README.md):
# 2D drop N 1,004: Jacobi 19 iterations → deflated 12.8, step 0.86–0.90×; N 2,004
# 25.5 → 13.8, 0.96–1.02×; A/Δx 80 (N 4,004) 35.5 → 13.8, 1.17–1.20×; 3D N 992 9 → 8,
# 0.77–0.80×; N 9,952 16 → 12, 0.86–1.11× (this size scatters ±0.13× between runs);
# N 49,976 26.5 → 12.5, 1.19–1.21×.  The deflated step pays its A Z rows in the
# assembly (+1.3–1.7 bare pair loops a step) and the coarse solves, so it wins once
# Jacobi needs ~25 (2D) / ~16–20 (3D) iterations.
# (Until session 27 the switch went to AMG at 60 / 50; AMG is now the fallback for a
# Jacobi solve that runs out of iterations, and ``amg`` forces it.)
AUTO_SWITCH_ITERATIONS = {2: 25, 3: 20}


# the AMG hierarchy serves this many solves before it is rebuilt (sooner when a solve
# needs more than AMG_REBUILD_GROWTH × the iterations of its first solve, + 2).
# Measured (2 threads; solve ms a step, mean iterations, 40 / 20 steps): capillary rise
# at the paper's Δx, 15,440 fluid: 1 → 136 (20.9), 5 → 108 (21.2), 10 → 116 (21.9),
# 20 → 123 (22.9), 40 → 141 (25.7); 2D drop (scene file, Δx 0.0056, N = 80,168):
# 1 → 1061 (20.1), 5 → 827 (20.0), 10 → 829 (20.4), 20 → 889 (20.4)
AMG_REUSE_SOLVES = 5
AMG_REBUILD_GROWTH = 1.25


class _PyamgCycle:
    """pyamg's own cycle (``ml.aspreconditioner()``) behind VCycle's call signature: for
    a one-level "hierarchy" (a matrix below pyamg's coarse size, whose cycle is its
    direct coarse solve); benchmarks/amg_vcycle.py times it as the old preconditioner."""

    def __init__(self, ml):
        self.n = ml.levels[0].A.shape[0]
        self._M = ml.aspreconditioner(cycle="V")

    def __call__(self, r, out=None):
        z = self._M @ r
        if out is None:
            return z
        out[:] = z
        return out


def aux_cycle(P):
    """The AMG preconditioner of an auxiliary matrix P (:meth:`PPE.aux_matrix`): one
    V-cycle of pyamg's smoothed-aggregation hierarchy of P, compiled (:class:`VCycle`;
    a one-level hierarchy by pyamg's own cycle), and the hierarchy's number of levels.
    Also benchmarks/ppe_preconditioners.py."""
    import pyamg
    # weighting "local": the prolongation smoother's ω from row sums, not from a
    # spectral-radius estimate started at a random vector (pyamg's default draws from
    # numpy's global generator: the hierarchy, and so the bits of every solve, would
    # differ between runs and a resumed run would not be bitwise)
    ml = pyamg.smoothed_aggregation_solver(P, symmetry="symmetric",
                                           smooth=("jacobi", {"weighting": "local"}))
    return (VCycle(ml) if len(ml.levels) > 1 else _PyamgCycle(ml)), len(ml.levels)


SERIAL_NNZ = 200_000  # below this many matrix entries a serial solve beats thread wake-ups
CHUNKS = 4            # accumulation chunks above SERIAL_NNZ (fixed: thread-count independent)


def _chunks(nnz):
    return 1 if nnz < SERIAL_NNZ else CHUNKS


def _pcg(diag, hptr, iarr, ibase, hcoef, nf, b, xv, tol, maxiter, project_mean):
    nnz = 2 * int(hptr[nf])
    qbuf = np.empty((_chunks(nnz), nf))
    return _PCG(nnz, diag, hptr, iarr, ibase, hcoef, nf, b, xv, tol, maxiter, project_mean, qbuf,
                threshold=SERIAL_NNZ, units=lambda res: abs(res[0]) + 1)


class PPE:
    """Assembles and solves the PPE for one particle configuration."""

    def __init__(self, dim, dx, h, rho, eps, mode="nair_tomar", p_o=0.0, tol=1e-8,
                 maxiter=5000, solver="cg", preconditioner="jacobi", heuristic_threshold=0.9,
                 clip=True, matrix_dtype="float64", density_relaxation=0.0,
                 deflation_cell=DEFLATION_CELL):
        if mode not in MODES:
            raise ValueError(f"unknown free-surface model {mode!r}")
        msg = ppe_option_error(solver, preconditioner, mode)
        if msg:
            raise ValueError(f"numerics.preconditioner {msg}")
        self.dim, self.dx, self.h, self.rho, self.eps = dim, dx, h, rho, eps
        self.mode = mode
        self.p_o = float(p_o)
        self.tol, self.maxiter = float(tol), int(maxiter)
        self.solver, self.preconditioner = solver, preconditioner
        self.threshold = float(heuristic_threshold)
        self.clip = bool(clip)
        self.density_relaxation = float(density_relaxation)
        if not (math.isfinite(self.density_relaxation) and 0.0 <= self.density_relaxation <= 1.0):
            raise ValueError(f"numerics.density_relaxation must be in [0, 1], got "
                             f"{density_relaxation!r}")
        self.fill_max = None
        self.deflation_cell = float(deflation_cell)
        if not (math.isfinite(self.deflation_cell) and self.deflation_cell > 0.0):
            raise ValueError(f"deflation_cell must be a positive multiple of h, got "
                             f"{deflation_cell!r}")
        self.deflation_fallbacks = 0
        self._azv = np.empty((0, 0))
        self._azt = np.empty((0, 0))
        self._az = _no_az(1)
        self._top = np.zeros(0, dtype=np.int64)
        self.deflation_why = ""
        self.coarse = None
        # float32 storage of the off-diagonal coefficients is kept for the benchmark
        # (benchmarks/ppe_float32.py): it measured no faster (0.89-1.06x), so the engine
        # stores float64
        if matrix_dtype not in ("float64", "float32"):
            raise ValueError(f"matrix_dtype must be float64 or float32, got {matrix_dtype!r}")
        self.matrix_dtype = np.dtype(matrix_dtype)
        self.V = dx ** dim
        self.kappa = kappa(dim, dx, h, rho, eps)
        self.ksum_full = lattice_kernel_sum(dim, dx, h)
        self.last_iterations = 0
        self.last_residual = 0.0
        # numerics.preconditioner auto: Jacobi until a solve needs more than
        # AUTO_SWITCH_ITERATIONS[dim] iterations, deflated from then on; AMG from a
        # Jacobi solve that fails on (the fallback where Jacobi runs out of iterations)
        self.use_amg = False
        self.use_deflation = False
        self._amg_available = mode != "none" and have_pyamg()  # checked once
        self.last_preconditioner = "jacobi" if preconditioner == "auto" else preconditioner
        # the AMG hierarchy is kept over several solves (AMG_REUSE_SOLVES)
        self._vcycle = None
        self._vcycle_age = 0
        self._vcycle_it0 = 0
        self.amg_setups = 0
        self.aux_loose_rows = 0  # rows of the last auxiliary matrix given the floor
        self.deficiency = None
        self.flagged = None
        self._hptr = np.zeros(1, dtype=np.int64)
        self._ibase = np.zeros(0, dtype=np.int64)
        self._bad = np.zeros(0, dtype=np.bool_)
        self._hcoef = np.empty(0, dtype=self.matrix_dtype)
        self._hidx = np.empty(0, dtype=np.int32)

    def assemble(self, x, vel, kind, nf, indptr, indices, lengths, gw, dt_half, fdef=None,
                 fill=None):
        """Assemble A and b for fluid rows 0..nf−1 (Eqs. 5–7).  ``gw`` (N, 3): g − a_b per
        particle (the hydrostatic part of the wall pressure); ``fdef`` (nf, 3) or None:
        the wetting deficit each fluid particle's wall pressure also carries (module doc,
        ``numerics.wall_pressure: deficit``).  ``fill`` (nf,) or None: the kernel fill
        (:func:`isph.forces.kernel_fill`) at these positions, where the caller has it
        already (the a* pass computes it); else the density relaxation computes it."""
        if fdef is None:
            fdef = _NO_DEFICIT
        nnz = int(indptr[nf])
        if self._hptr.shape[0] != nf + 1:
            self._hptr = np.zeros(nf + 1, dtype=np.int64)
            self._ibase = np.zeros(nf, dtype=np.int64)
            self._bad = np.zeros(nf, dtype=np.bool_)
            self._top = np.zeros(nf, dtype=np.int64)
        hptr, ibase = self._hptr, self._ibase
        _UPPER(nnz, indptr, indices, nf, hptr, ibase, self._bad, self._top)
        nh = int(hptr[nf])
        own_idx = bool(self._bad.any())  # rows not partitioned: keep a column copy
        # the upper-triangle buffers are kept between steps (every entry is rewritten),
        # so a step never holds two of them
        if self._hcoef.shape[0] < nh:
            self._hcoef = None
            self._hcoef = np.empty(int(nh * 1.03) + 16, dtype=self.matrix_dtype)
        if own_idx and self._hidx.shape[0] < nh:
            self._hidx = None
            self._hidx = np.empty(int(nh * 1.03) + 16, dtype=np.int32)
        if not own_idx:
            self._hidx = np.empty(0, dtype=np.int32)
        self.hcoef = self._hcoef[:nh]
        self.hidx = self._hidx[:nh] if own_idx else self._hidx
        if own_idx:
            ibase[:] = hptr[:-1]
            self.iarr = self.hidx
        else:
            self.iarr = indices
        self.diag = np.zeros(nf)
        self.rhs = np.zeros(nf)
        self.deficiency = np.zeros(nf)
        self.flagged = np.zeros(nf, dtype=np.bool_)
        buf = np.empty((_chunks(nnz), nf, 3))
        own = np.empty((nf, 2))
        az = self._coarse_buffers(x, nf, lengths, buf.shape[0])
        _ASSEMBLE(
            nnz // 2, x, vel, kind, nf, indptr, indices, lengths, self.h, self.V, self.rho,
            self.eps ** 2, self.kappa, MODES[self.mode], gw, fdef, self.p_o, dt_half,
            self.ksum_full, self.threshold, self.clip, hptr, self.hidx, self.hcoef,
            self.diag, self.rhs, self.deficiency, self.flagged, buf, own, own_idx, *az)
        self.hptr, self.ibase, self.nf = hptr, ibase, nf
        self._az = az
        if self.density_relaxation > 0.0 and nf > 0:
            # over-density source (module doc): a fraction α of each row's excess kernel
            # fill is pushed out per step; under-full rows (free surface, contact lines)
            # are left to the divergence source and the Dirichlet model
            if fill is None:
                fill = kernel_fill(x, nf, indptr, indices, lengths, self.h, self.V,
                                   self.ksum_full)
            elif fill.shape != (nf,):
                raise ValueError(f"fill must have shape ({nf},), got {fill.shape}")
            excess = np.maximum(fill - 1.0, 0.0)
            if self.mode == "heuristic":
                excess[self.flagged] = 0.0
            self.rhs += self.density_relaxation * excess / (dt_half * dt_half)
            self.fill_max = float(fill.max())

    def matrix(self):
        """The assembled A as a scipy CSR matrix (for tests and the scipy solvers)."""
        import scipy.sparse as sp
        nf = self.nf
        cnt = np.diff(self.hptr)
        rows = np.repeat(np.arange(nf), cnt)
        pos = np.repeat(self.ibase - self.hptr[:-1], cnt) + np.arange(int(self.hptr[nf]))
        cols = np.asarray(self.iarr)[pos].astype(np.int64)
        U = sp.csr_matrix((self.hcoef, (rows, cols)), shape=(nf, nf))
        return (U + U.T + sp.diags(self.diag)).tocsr()

    def solve(self, p0):
        """Solve A p = b from the initial guess p0 (fluid part); returns p (nf,)."""
        nf = self.nf
        project = self.mode == "none"
        x = np.array(p0[:nf], dtype=np.float64)
        if project and nf:
            x -= x.mean()  # solve for the zero-mean deviation; the level is pinned to p_o
        b = self.rhs.copy()
        if self._deflates():
            x, it, res = self._solve_deflated(b, x)
        elif self.solver == "cg" and (self.preconditioner == "amg" or self.use_amg):
            x, it, res = self._solve_aux_amg(b, x)
            self.last_preconditioner = "amg"
        elif self.solver == "cg":
            x0 = x.copy() if self._auto_can_switch() else None
            it, res = _pcg(self.diag, self.hptr, self.iarr, self.ibase, self.hcoef, nf, b, x,
                           self.tol, self.maxiter, project)
            if it < 0:
                raise PressureSolveError(
                    f"PPE: CG breakdown (matrix not positive definite) after {-it} iterations, "
                    f"relative residual {res:.3e}", res, -it)
            self.last_preconditioner = "jacobi"
            if x0 is not None and not res < self.tol:
                # auto: Jacobi-PCG ran out of iterations; AMG from the same start, and AMG
                # from now on (the condition number does not fall back in one step)
                self.use_amg = True
                x, it2, res = self._solve_aux_amg(b, x0)
                it += it2
                self.last_preconditioner = "amg"
            elif (self.preconditioner == "auto" and not project
                  and it > AUTO_SWITCH_ITERATIONS[self.dim]):
                self.use_deflation = True  # from the next assembly on (this one converged)
            if project:
                x = x - x.mean() + self.p_o
        else:
            x, it, res = self._solve_scipy(b, x, project)
            self.last_preconditioner = ("jacobi" if self.preconditioner == "auto"
                                        else self.preconditioner)
        self.last_iterations, self.last_residual = int(it), float(res)
        if not res < self.tol:
            raise PressureSolveError(
                f"PPE did not converge: relative residual {res:.3e} > tol {self.tol:.1e} "
                f"after {it} iterations ({self.solver})", res, it)
        return x

    def _deflates(self):
        """Whether the next solve is the deflated one (its assembly then fills A Z)."""
        if self.solver != "cg" or self.mode == "none":
            return False
        return self.preconditioner == "deflation" or (
            self.preconditioner == "auto" and self.use_deflation and not self.use_amg)

    def _coarse_buffers(self, x, nf, lengths, nchunk):
        """(agg, codes, grid, table, azc, azv, azn, azbw, azt, azt_lo, azt_off, res, lut)
        for the assembly: the aggregates of this configuration, the A Z rows to fill and the
        assembly's ``nchunk`` chunk buffers of them (each from its first row to the
        largest neighbour of its rows, ``top`` of the upper scan) and the slot table
        (:func:`isph.deflation.slot_table`) when the solve will deflate, else empty
        arrays (the assembly then skips A Z)."""
        if not (nf > 0 and self._deflates()):
            return _no_az(nchunk)
        agg, nc, codes, grid, table = aggregates(x, nf, lengths, self.deflation_cell * self.h,
                                                 reach(self.deflation_cell))
        cap = capacity(self.dim, self.deflation_cell)
        if self._azv.shape != (nf, cap):
            self._azc = self._azv = None
            self._azc = np.empty((nf, cap), dtype=np.int32)
            self._azv = np.empty((nf, cap))
            self._azn = np.empty(nf, dtype=np.int32)
            self._azbw = np.empty(nf, dtype=np.int64)
        lo = np.arange(nchunk, dtype=np.int64) * nf // nchunk
        off = np.zeros(nchunk + 1, dtype=np.int64)
        for ch in range(nchunk):
            end = (ch + 1) * nf // nchunk
            off[ch + 1] = off[ch] + (int(self._top[lo[ch]:end].max()) + 1 - lo[ch]
                                     if end > lo[ch] else 0)
        if self._azt.shape[0] < off[-1] or self._azt.shape[1] != cap:
            self._azt = None
            self._azt = np.empty((int(off[-1] * 1.05) + 16, cap))
        self._nc = nc
        return (agg, codes, grid, table, self._azc, self._azv, self._azn, self._azbw,
                self._azt[:off[-1]], lo, off) + slot_table(codes, grid, self.dim)

    def _solve_deflated(self, b, x):
        """Deflated Jacobi-PCG (:mod:`isph.deflation`); Jacobi-PCG from the same start
        where the coarse space cannot serve this matrix or the deflated CG breaks down or
        does not converge (counted in ``deflation_fallbacks``, the reason in
        ``deflation_why``; the iterations add up)."""
        nf = self.nf
        nnz = 2 * int(self.hptr[nf])
        agg, _, _, _, azc, azv, azn, azbw = self._az[:8]
        if azc.shape[0] != nf:
            raise RuntimeError("PPE: deflated solve without its assembly (call assemble first)")
        cs = CoarseSpace(agg, self._nc, azc, azv, azn, int(azbw.max()) if nf else 0)
        self.coarse = cs
        it = 0
        if cs.ok:
            x0 = x.copy()
            qbuf = np.empty((_chunks(nnz), nf))
            cbuf = np.empty((qbuf.shape[0], cs.nc))
            it, res = _DPCG(nnz, self.diag, self.hptr, self.iarr, self.ibase, self.hcoef, nf,
                            b, x, self.tol, self.maxiter, qbuf, cs.agg, cs.azc, cs.azv,
                            cs.azn, cs.lb, cbuf, threshold=SERIAL_NNZ,
                            units=lambda res: abs(res[0]) + 2)
            self.last_preconditioner = "deflation"
            if it >= 0 and res < self.tol:
                return x, it, res
            why = (f"deflated CG {'broke down' if it < 0 else 'did not converge'} "
                   f"(relative residual {res:.3e} after {abs(it)} iterations)")
            x[:] = x0
            it = abs(it)
        else:
            why = cs.why
        # Jacobi-PCG from the same start where the coarse space cannot serve this matrix
        self.deflation_fallbacks += 1
        self.deflation_why = why
        it2, res = _pcg(self.diag, self.hptr, self.iarr, self.ibase, self.hcoef, nf, b, x,
                        self.tol, self.maxiter, False)
        self.last_preconditioner = "jacobi"
        it = it + it2 if it2 >= 0 else -(it - it2)
        if it < 0:
            raise PressureSolveError(
                f"PPE: CG breakdown (matrix not positive definite) after {-it} iterations, "
                f"relative residual {res:.3e}", res, -it)
        return x, it, res

    def _auto_can_switch(self):
        """``auto`` may move this solver to AMG: CG with a free surface and pyamg present."""
        return self.preconditioner == "auto" and not self.use_amg and self._amg_available

    def aux_matrix(self, radius=None):
        """The auxiliary matrix P of the AMG preconditioner (module docstring), CSR: the
        pairs closer than ``radius`` Δx (default ``AUX_RADIUS``; other radii for
        benchmarks/ppe_preconditioners.py)."""
        import scipy.sparse as sp
        nf = self.nf
        radius = AUX_RADIUS if radius is None else float(radius)
        if not (math.isfinite(radius) and radius > 0.0):
            raise ValueError(f"aux_matrix radius must be a positive number of dx, got {radius!r}")
        # |A_ab| of a fluid pair at distance r: V (2/ρ) |dW/dr| / r · r²/(r² + ε²)
        r = radius * self.dx
        thr = (self.V * (2.0 / self.rho) * abs(kernels.dw_over_r(r, self.h, self.dim))
               * r * r / (r * r + self.eps ** 2))
        rows, cols, vals, full, kept = _aux_entries(self.hptr, self.iarr, self.ibase,
                                                    self.hcoef, nf, thr)
        ks = kept.sum()
        c = full.sum() / ks if ks != 0.0 else 1.0
        # P's diagonal: the row's free-surface/wall part D_a = A_aa + Σ_b A_ab plus its
        # scaled kept coupling, but at least half its full coupling: a particle with no
        # (or few) neighbours inside AUX_RADIUS — a meniscus particle in a wall's
        # standoff gap, say — would otherwise give P a zero (or tiny) row, a singular P
        # and an indefinite V-cycle (CG breakdown in the capillary rise at Δx 0.0625 mm).
        # Rows with at least half the mean near share are unchanged (bitwise).
        dvals = (self.diag + full) + np.maximum(-(c * kept), -0.5 * full)
        U = sp.coo_matrix((c * vals, (rows, cols)), shape=(nf, nf)).tocsr()
        off = U + U.T
        # A group of particles coupled only among themselves within AUX_RADIUS and with
        # no free-surface or wall part in any row — a merged particle pair inside a void,
        # whose overfull kernels have no p_o coupling (kappa_clip) — is a component of P
        # with zero row sums: P singular, the V-cycle semi-definite, CG stalls (capillary
        # rise, paper Δx, w 0.5 mm, α = 0, step 866: residual 3e-3 after 5000 iterations
        # while Jacobi converged in 118).  Such a component's rows get the floor
        # 0.5 |full coupling| on their diagonal, which the rest of P already has where
        # it is larger (rows with an anchor in their component are unchanged, bitwise).
        from scipy.sparse.csgraph import connected_components
        ncomp, label = connected_components(off, directed=False)
        rowsum = dvals + c * kept
        anchored = np.zeros(ncomp, dtype=bool)
        anchored[label[rowsum > 1e-3 * dvals]] = True
        loose = ~anchored[label]
        dvals[loose] -= 0.5 * full[loose]
        self.aux_loose_rows = int(loose.sum())
        return (off + sp.diags(dvals)).tocsr()

    def _solve_aux_amg(self, b, x):
        """CG on A, preconditioned by an AMG V-cycle of :meth:`aux_matrix`'s hierarchy
        (a kept one, see :meth:`_amg_preconditioner`).  A solve that a kept hierarchy
        does not bring below the tolerance is continued once with a fresh one."""
        nf = self.nf
        bnorm = math.sqrt(_dot(b, b))
        if bnorm == 0.0:
            return np.zeros(nf), 0, 0.0
        nnz = 2 * int(self.hptr[nf])
        qbuf = np.empty((_chunks(nnz), nf))
        args = (self.diag, self.hptr, self.iarr, self.ibase, self.hcoef, nf)

        def A(v, out):
            _MATVEC(nnz, *args, v, qbuf, out, threshold=SERIAL_NNZ)
            return out
        M, fresh = self._amg_preconditioner()
        it, res = self._aux_cg(A, M, b, x, bnorm, self.maxiter)
        if not res < self.tol and not fresh:
            self._vcycle = None
            M, fresh = self._amg_preconditioner()
            it2, res = self._aux_cg(A, M, b, x, bnorm, self.maxiter)
            it += it2
            self._vcycle_it0 = it2
        elif fresh:
            self._vcycle_it0 = it
        elif it > AMG_REBUILD_GROWTH * self._vcycle_it0 + 2:
            self._vcycle = None  # rebuilt before the next solve
        return x, it, res

    def _aux_cg(self, A, M, b, x, bnorm, maxiter):
        """Preconditioned CG from x (updated in place).  Returns (iterations, residual)."""
        nf = self.nf
        q = np.empty(nf)
        r = b - A(x, q)
        res = math.sqrt(_dot(r, r)) / bnorm
        if res < self.tol:
            return 0, res
        z = M(r)
        p = z.copy()
        rz = _dot(r, z)
        it = 0
        while it < maxiter:
            it += 1
            A(p, q)
            pq = _dot(p, q)
            if not pq > 0.0:
                raise PressureSolveError(
                    f"PPE: CG breakdown (matrix not positive definite) after {it} "
                    f"iterations, relative residual {res:.3e}", res, it)
            alpha = rz / pq
            x += alpha * p
            r -= alpha * q
            res = math.sqrt(_dot(r, r)) / bnorm
            if res < self.tol:
                break
            z = M(r, z)
            rz_new = _dot(r, z)
            p *= rz_new / rz
            p += z
            rz = rz_new
        return it, res

    def reset_preconditioner(self):
        """Drop the kept AMG hierarchy: the next AMG solve builds a fresh one.  The time
        loop calls this after every frame it writes, so that a run resumed from a frame
        rebuilds where the uninterrupted run did (resumes stay bitwise)."""
        self._vcycle = None

    def _amg_preconditioner(self):
        """The V-cycle of the auxiliary matrix's hierarchy: the kept one, or a fresh one
        when there is none (none kept yet, or dropped: after a frame, or because its last
        solve needed more than ``AMG_REBUILD_GROWTH`` times the iterations of its first),
        the particle count changed, or it has served ``AMG_REUSE_SOLVES`` solves.  A kept hierarchy is
        the exact V-cycle of a slightly older (still symmetric positive-definite) matrix,
        so CG stays exact and only its iteration count can grow."""
        if (self._vcycle is None or self._vcycle.n != self.nf
                or self._vcycle_age >= AMG_REUSE_SOLVES):
            self._vcycle, _ = aux_cycle(self.aux_matrix())
            self._vcycle_age = 0
            self.amg_setups += 1
            fresh = True
        else:
            fresh = False
        self._vcycle_age += 1
        return self._vcycle, fresh

    def _solve_scipy(self, b, x0, project):
        import scipy.sparse.linalg as spla
        A = self.matrix()
        if project:
            b = b - b.mean()
        M = None
        if self.preconditioner in ("jacobi", "auto"):
            M = spla.LinearOperator(A.shape, matvec=lambda r: r / self.diag)
        elif self.preconditioner == "amg":
            import pyamg
            ml = pyamg.smoothed_aggregation_solver(A, symmetry="symmetric")
            M = ml.aspreconditioner()
        count = [0]

        def cb(_):
            count[0] += 1
        if self.solver == "scipy-minres":
            x, info = spla.minres(A, b, x0=x0, rtol=self.tol, maxiter=self.maxiter, M=M,
                                  callback=cb)
        else:
            fn = spla.cg if self.solver == "scipy-cg" else spla.bicgstab
            x, info = fn(A, b, x0=x0, rtol=self.tol, atol=0.0, maxiter=self.maxiter, M=M,
                         callback=cb)
        bn = np.linalg.norm(b)
        res = float(np.linalg.norm(b - A @ x) / bn) if bn > 0 else 0.0
        if info != 0 and res < self.tol:
            res = self.tol * 1.0001  # scipy reports failure; do not pass silently
        if project:
            x = x - x.mean() + self.p_o
        return x, count[0], res
