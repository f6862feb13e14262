r"""Coarse space of the deflated PPE solve (``numerics.preconditioner: deflation``).

The PPE matrix A (:mod:`isph.pressure`) is a wide-stencil Laplacian: every particle is
coupled to the ~170 (2D) / ~800 (3D) neighbours inside 2h.  Jacobi-PCG removes its
particle-scale error in a few iterations; what it is slow on are the smooth, long
modes, whose count grows with the size of the liquid in kernels (L/h)^d — hence
Jacobi's iterations grow with N (2D drop: 38 at N 4·10³, 179 at 10⁵).  Deflation
(Nicolaides 1987; Saad, Yeung, Erhel & Guyomarc'h 2000; Tang, Nabben, Vuik & Erlangga
2009) takes those modes out of CG: with a coarse space Z (nf × nc) of piecewise-constant
vectors, one per *aggregate*, E = Zᵀ A Z (nc × nc) and

    x₀ ← x₀ + Z E⁻¹ Zᵀ (b − A x₀)               (then Zᵀ r₀ = 0)
    p  = z − Z E⁻¹ (A Z)ᵀ z ,   z = D⁻¹ r         (every search direction),

CG runs in the A-orthogonal complement of span(Z), and its rate is set by the condition
number there, which for aggregates of a fixed size in kernels no longer grows with N.

Aggregates are the occupied cells of a grid of side ``cell`` · h (default 2h) over the
fluid, numbered lexicographically with the periodic axes and then the axis of fewest
cells varying fastest, so that E is banded (bandwidth ≈ the cells of one plane) and its Cholesky factor is
computed and applied in compiled loops (``band_cholesky``, ``band_solve``; no LAPACK,
so the result does not depend on a BLAS's threads).  Along a periodic axis the grid has
a whole number of cells per period (side ≥ ``cell`` · h), so a cell's neighbours are
its adjacent cells through the boundary too.

A Z is stored row by row in (2R + 1)^d slots, R = ⌈2h/side⌉ (27 in 3D at side 2h): the
assembly adds each pair's coefficient to the slot of the neighbour's cell offset (no
search), then :func:`compact_row` turns the slots into the row's (aggregate, value)
entries.  The assembly (:func:`isph.pressure._assemble_impl`) fills it: each row from
its pairs j > i as it stores them, and row j from the same coefficient at the mirrored
slot (the offset negated: (2R + 1)^d − 1 − s) through the assembling chunk's buffer,
which each row adds in chunk order before it is compacted (session 27 evaluated the
pairs j < i a second time in row i instead; the buffers made the A Z part of the
assembly 1.6× cheaper, results/bench/README.md).  A pair's slot comes from a table of
the cells' residues mod 2R + 1 (:func:`slot_table`; 0.45 → 0.39 s of the 3D drop's
deflated assembly at N 5·10⁴ on one thread) where every periodic axis has a multiple of
2R + 1 cells, else from unpacking the cell codes (:func:`slot`); both together took A Z's
share of the assembly from 1.45 to 0.57 bare pair loops (3D drop, N 5·10⁴–10⁵, one
thread).  Deflation needs A Z consistent with A: off by 1e-6 relative, the deflated CG
diverges (the solve then falls back to Jacobi-PCG, :mod:`isph.pressure`).

Measured on one assembled PPE (session 27, a scratch prototype; tol 1e-8, warm start
as in a run): 2D drop A/Δx 80 38 → 15 iterations, 2D N 10⁵ 179 → 15, 3D drop N 5·10⁴
27 → 13, at side 2h (side h: 8 / 8 / 8, but its coarse problem is 4–8× larger and its
band 2–4× wider).  Steps, one process: benchmarks/ppe_deflation.py,
results/bench/README.md.
"""
import math

import numpy as np

from ._numba import njit

DEFLATION_CELL = 2.0  # aggregate cell side in units of h


def reach(cell):
    """How many cells of side cell·h a 2h-neighbour can lie away along an axis."""
    return max(1, int(math.ceil(2.0 / cell - 1e-12)))


def capacity(dim, cell):
    """Slots of a row of A Z: the (2R + 1)^d cells within reach R of a particle's own."""
    return (2 * reach(cell) + 1) ** dim


def aggregates(x, nf, lengths, side, R):
    """The aggregates of the fluid particles x[:nf]: the occupied cells of side ``side``
    (along a periodic axis: the largest whole number of cells per period with side ≥
    ``side``), numbered lexicographically — periodic axes fastest, then the axis of
    fewest cells — so that E is banded.  Returns (agg (nf,) int32, nc, codes (nf,) int64:
    each particle's cell packed ``CODE_BITS`` bits an axis, grid (10,) int64 = [R, n₀,
    n₁, n₂, periodic₀…₂, stride₀…₂], table: the aggregate of each cell of the grid, −1
    where unoccupied)."""
    if not (math.isfinite(side) and side > 0.0):
        raise ValueError(f"aggregate cell side must be positive, got {side!r}")
    xf = np.asarray(x[:nf])
    d = xf.shape[1]
    cells = np.zeros((nf, 3), dtype=np.int64)
    grid = np.zeros(10, dtype=np.int64)
    grid[0] = R
    grid[1:4] = 1
    if nf == 0:
        return (np.zeros(0, dtype=np.int32), 0, np.zeros(0, dtype=np.int64), grid,
                np.full(1, -1, dtype=np.int32))
    lo = xf.min(axis=0)
    periodic = np.zeros(3, dtype=bool)
    for a in range(d):
        L = float(lengths[a]) if a < len(lengths) else 0.0
        if L > 0.0:
            n = max(1, int(math.floor(L / side)))
            c = np.floor((xf[:, a] - lo[a]) / (L / n)).astype(np.int64) % n
            periodic[a] = True
        else:
            c = np.floor((xf[:, a] - lo[a]) / side).astype(np.int64)
            n = int(c.max()) + 1
        if n > CODE_MASK:
            raise ValueError(f"deflation: {n} aggregate cells along axis {a} (at most "
                             f"{CODE_MASK})")
        cells[:, a] = c
        grid[1 + a] = n
    ncell = grid[1:4]
    # fastest-varying: the periodic axes (their wrap-around pairs then stay inside the
    # band), then the axis of fewest cells; the band of E is about the cells of a plane
    order = np.lexsort((ncell, ~periodic))
    stride = np.zeros(3, dtype=np.int64)
    m = 1
    for a in order:
        stride[a] = m
        m *= int(ncell[a])
    grid[4:7] = periodic
    grid[7:10] = stride
    key = cells @ stride
    occupied, agg = np.unique(key, return_inverse=True)
    table = np.full(m, -1, dtype=np.int32)
    table[occupied] = np.arange(len(occupied), dtype=np.int32)
    codes = cells[:, 0] | (cells[:, 1] << CODE_BITS) | (cells[:, 2] << (2 * CODE_BITS))
    return agg.astype(np.int32).ravel(), len(occupied), codes, grid, table


CODE_BITS = 21  # bits per axis of a particle's packed cell code
CODE_MASK = (1 << CODE_BITS) - 1


@njit(inline="always")
def slot(ci0, ci1, ci2, cj, R, n0, n1, n2, p0, p1, p2, dim):
    """The slot of a row's A Z entry for a neighbour of packed cell code cj, the row's
    own cell (ci0, ci1, ci2): the neighbour cell's offset from the row's, each axis in
    [−R, R] (through a periodic boundary the nearest image; clamped there, which only a
    pair within rounding of 2h apart could need — its coefficient is ~1e-40)."""
    w = 2 * R + 1
    o0 = (cj & CODE_MASK) - ci0
    o1 = ((cj >> CODE_BITS) & CODE_MASK) - ci1
    if p0:
        o0 = (o0 + R) % n0 - R
    if p1:
        o1 = (o1 + R) % n1 - R
    s = (min(max(o0, -R), R) + R) + w * (min(max(o1, -R), R) + R)
    if dim == 3:
        o2 = (cj >> (2 * CODE_BITS)) - ci2
        if p2:
            o2 = (o2 + R) % n2 - R
        s += w * w * (min(max(o2, -R), R) + R)
    return s


NO_SLOT_TABLE = (np.zeros(0, dtype=np.int32), np.zeros((1, 1), dtype=np.int32))  # use slot()


def slot_table(codes, grid, dim):
    """A cheaper :func:`slot` where it gives the same slots: with w = 2R + 1, a cell
    offset o ∈ [−R, R] along an axis is fixed by the cells' residues mod w, so slot =
    lut[res[i], res[j]], res[k] = Σ_a (c_a mod w) w^a (one gather and one lookup a pair
    instead of unpacking the code).  Valid when every periodic axis has a multiple of w
    cells (the residues then agree through the boundary); returns (res (nf,) int32, lut
    (w^d, w^d) int32), or empty arrays where it does not apply (the assembly then calls
    :func:`slot`).  Pairs further than R cells apart along an axis — only a pair within
    rounding of 2h, coefficient ~1e-40 — get another slot than :func:`slot`'s clamp."""
    R = int(grid[0])
    w = 2 * R + 1
    for a in range(dim):
        if grid[4 + a] and int(grid[1 + a]) % w != 0:
            return NO_SLOT_TABLE
    codes = np.asarray(codes, dtype=np.int64)
    res = np.zeros(codes.shape[0], dtype=np.int64)
    m = 1
    for a in range(dim):
        c = (codes >> (a * CODE_BITS)) & CODE_MASK
        res += (c % w) * m
        m *= w
    S = m
    mi = np.array([[(r // w ** a) % w for a in range(dim)] for r in range(S)])  # (S, dim)
    o = (mi[None, :, :] - mi[:, None, :] + R) % w - R  # o[ri, rj, a]: offset of j's cell
    lut = ((o + R) * (w ** np.arange(dim))).sum(axis=2)
    return res.astype(np.int32), lut.astype(np.int32)


@njit
def compact_row(codes, grid, table, i, ai, azc, azv, dim):
    """Turn row i's slots (azv[i, s], s = cell offset) into its entries: its own
    aggregate first, then the other occupied cells with a nonzero sum.  Returns the
    entry count and the row's largest |aggregate − ai|."""
    R = grid[0]
    w = 2 * R + 1
    centre = 0
    m = 1
    for a in range(dim):
        centre += R * m
        m *= w
    nslot = m
    # in place: the centre's value swapped into slot 0 (and slot 0's into the centre's
    # place), then entry n is written only after slot n has been read (n ≤ s)
    v0 = azv[i, 0]
    azv[i, 0] = azv[i, centre]
    azv[i, centre] = v0
    azc[i, 0] = ai
    n = 1
    bw = 0
    for s in range(1, nslot):
        v = azv[i, s]
        if v == 0.0:
            continue
        sid = 0 if s == centre else s  # the cell offset this slot holds
        key = 0
        t = sid
        for a in range(dim):
            o = t % w - R
            t //= w
            c = ((codes[i] >> (a * CODE_BITS)) & CODE_MASK) + o
            na = grid[1 + a]
            if grid[4 + a]:
                c %= na
            elif c < 0 or c >= na:
                key = -1
                break
            key += c * grid[7 + a]
        if key < 0:
            continue
        aj = table[key]
        if aj < 0:
            continue
        azc[i, n] = aj
        azv[i, n] = v
        n += 1
        bw = max(bw, abs(aj - ai))
    return n, bw


@njit
def coarse_band(agg, azc, azv, azn, nc, bw):
    """E = Zᵀ (A Z) in lower band storage: ab[j, k] = E[j + k, j], k = 0..bw."""
    ab = np.zeros((nc, bw + 1))
    for i in range(agg.shape[0]):
        ai = agg[i]
        for s in range(azn[i]):
            aj = azc[i, s]
            if aj <= ai:
                ab[aj, ai - aj] += azv[i, s]
    return ab


@njit
def band_cholesky(ab):
    """In place: ab (lower band of an SPD matrix, ab[j, k] = E[j+k, j]) → its Cholesky
    factor in the same layout (ab[j, k] = L[j+k, j]).  Returns False if a pivot is not
    positive (E not positive definite)."""
    n, w = ab.shape
    bw = w - 1
    for j in range(n):
        s = ab[j, 0]
        for k in range(max(0, j - bw), j):
            v = ab[k, j - k]
            s -= v * v
        if not s > 0.0:
            return False
        ljj = math.sqrt(s)
        ab[j, 0] = ljj
        for i in range(j + 1, min(n, j + bw + 1)):
            s = ab[j, i - j]
            for k in range(max(0, i - bw), j):
                s -= ab[k, i - k] * ab[k, j - k]
            ab[j, i - j] = s / ljj
    return True


@njit
def band_solve(lb, v):
    """v ← E⁻¹ v in place, lb the factor from :func:`band_cholesky`."""
    n, w = lb.shape
    bw = w - 1
    for i in range(n):  # L y = v
        s = v[i]
        for k in range(max(0, i - bw), i):
            s -= lb[k, i - k] * v[k]
        v[i] = s / lb[i, 0]
    for i in range(n - 1, -1, -1):  # Lᵀ x = y
        s = v[i]
        for k in range(i + 1, min(n, i + bw + 1)):
            s -= lb[i, k - i] * v[k]
        v[i] = s / lb[i, 0]


class CoarseSpace:
    """Z (the aggregates ``agg``, ``nc`` of them), the rows of A Z (``azc``, ``azv``,
    ``azn``: filled by the PPE assembly) and the banded Cholesky factor ``lb`` of E =
    Zᵀ A Z (``bw``: its bandwidth).  ``ok`` is False (with ``why``) when it cannot
    serve: E not positive definite."""

    def __init__(self, agg, nc, azc, azv, azn, bw):
        self.agg, self.nc, self.azc, self.azv, self.azn = agg, int(nc), azc, azv, azn
        self.bw = int(bw)
        self.ok, self.why = True, ""
        self.lb = coarse_band(agg, azc, azv, azn, self.nc, self.bw)
        if not band_cholesky(self.lb):
            self.ok, self.why = False, "E = Zᵀ A Z is not positive definite"

    @property
    def nbytes(self):
        return (self.azc.nbytes + self.azv.nbytes + self.azn.nbytes + self.agg.nbytes
                + self.lb.nbytes)
