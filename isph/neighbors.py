"""Cell-linked neighbour search producing a CSR neighbour list.

The list is rebuilt every step (it doubles as the sparsity pattern of the pressure
matrix); :class:`SkinNeighborSearch` (``numerics.neighbour_skin``) instead searches to
a cut-off plus a skin only when a particle has moved half the skin, and filters that
list every step.  Algorithm:

1. Cells of edge ≥ cutoff/m (``m = SUBDIV``, default 2, i.e. edge ≈ h) on the
   particles' bounding box (non-periodic axes) or the period (periodic axes); a
   particle's neighbours lie in the (2m+1)^d cells around its own.
2. A counting sort by cell gives ``order``, and a cell-sorted, structure-of-arrays copy
   of the positions ``xs`` (periodic axes wrapped into the box).  The cells of one x-row
   of the stencil are contiguous in ``xs``, so a particle scans (2m+1)^(d-1) contiguous
   runs (a periodic wrap splits a run in two, each with a constant image shift: no
   per-pair minimum image).  Runs depend only on the cell, so they are computed once
   per cell, not per particle.
3. Count pass (a branch-free, vectorisable loop), prefix sum, fill pass.  The work is
   split into chunks of equal particle count in sorted order; each row is written only
   by its own chunk, so there are no races.

Candidates per neighbour: (2m+1)^d/m^d over the ball volume, 6.4 → 3.7 in 3D and
2.9 → 2.0 in 2D for m = 1 → 2.  Along a periodic axis shorter than 2m+1 cells every
cell is visited once and that axis uses the minimum image per pair (slow path), so
boxes down to 2 cut-offs wide are handled.  Rows are built only for particles with
``need_row[i]`` (fluid and rigid-body particles; static walls need none); every
particle can appear as a neighbour.  Within a row, neighbours come in cell-sorted order.

Two compiled variants (serial and ``parallel=True``, :class:`isph._numba.Dual`): serial
below ``SERIAL_PAIRS`` expected pairs, else whichever has been faster lately (the list
is the same either way).
:class:`NeighborSearch` keeps the output buffers between steps, so that a rebuild does
not hold two lists at once.
"""
import math

import numpy as np

from ._numba import dual, njit, prange

SUBDIV = 2              # cells per cut-off length (stencil of (2·SUBDIV+1)^d cells)
SERIAL_PAIRS = 300_000  # below this many expected pairs, build serially
_CHUNKS_PER_THREAD = 4  # work chunks per thread (load balance)
_SLACK = 1.03          # list capacity over the current pair count (regrown when exceeded)


class Box:
    """Domain description for the neighbour search.

    lo, hi: (3,) arrays [m]; periodic: (3,) bool.  Non-periodic axes only bound the
    domain (a particle outside it is an instability); the grid on those axes covers
    the particles' bounding box.  In 2D the third axis is unused.
    """

    def __init__(self, lo, hi, periodic, dim):
        self.dim = int(dim)
        self.lo = np.zeros(3)
        self.hi = np.zeros(3)
        self.periodic = np.zeros(3, dtype=np.bool_)
        self.lo[:dim] = lo
        self.hi[:dim] = hi
        self.periodic[:dim] = periodic
        if np.any(self.hi[:dim] <= self.lo[:dim]):
            raise ValueError("domain hi must exceed lo on every axis")

    @property
    def lengths(self):
        """(3,) period lengths, 0 on non-periodic axes (used for minimum image)."""
        return np.where(self.periodic, self.hi - self.lo, 0.0)


@njit
def min_image(dx, length):
    if length > 0.0:
        dx -= length * math.floor(dx / length + 0.5)
    return dx


@njit
def wrap_positions(x, lo, lengths):
    """Wrap positions into [lo, lo+L) along periodic axes, in place."""
    n, d = x.shape
    for i in range(n):
        for k in range(d):
            if lengths[k] > 0.0:
                x[i, k] = lo[k] + (x[i, k] - lo[k]) % lengths[k]


# --------------------------------------------------------------------------- grid
@njit
def _grid(x, lo, lengths, cutoff, m):
    """Grid origin gl, cell counts nc and edges cs (each (3,)); edges ≥ cutoff/m."""
    n, d = x.shape
    gl = np.zeros(3)
    nc = np.ones(3, dtype=np.int64)
    cs = np.ones(3)
    edge = cutoff / m * (1.0 + 1e-12)  # a pair at r < cutoff is never > m cells apart
    for k in range(d):
        if lengths[k] > 0.0:
            gl[k] = lo[k]
            nc[k] = max(1, int(math.floor(lengths[k] / edge)))
            cs[k] = lengths[k] / nc[k]
        else:
            mn = x[0, k]
            mx = x[0, k]
            for i in range(n):
                mn = min(mn, x[i, k])
                mx = max(mx, x[i, k])
            gl[k] = mn
            nc[k] = max(1, int(math.floor((mx - mn) / edge)) + 1)
            cs[k] = edge
    return gl, nc, cs


@njit
def _sort(x, gl, nc, cs, lengths):
    """Counting sort by cell.  Returns start (ncell+1,), order (n,), cell of each sorted
    slot (n,), and xs (d, n): sorted positions, periodic axes wrapped into the box."""
    n, d = x.shape
    ncell = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, dtype=np.int64)
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        c = 0
        stride = 1
        for k in range(d):
            xk = x[i, k]
            if lengths[k] > 0.0:
                xk = gl[k] + (xk - gl[k]) % lengths[k]
            ic = int(math.floor((xk - gl[k]) / cs[k]))
            ic = min(max(ic, 0), nc[k] - 1)
            c += ic * stride
            stride *= nc[k]
        cell[i] = c
        start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    scell = np.empty(n, dtype=np.int64)
    xs = np.empty((d, n))
    for i in range(n):
        c = cell[i]
        s = fill[c]
        fill[c] += 1
        order[s] = i
        scell[s] = c
        for k in range(d):
            xk = x[i, k]
            if lengths[k] > 0.0:
                xk = gl[k] + (xk - gl[k]) % lengths[k]
            xs[k, s] = xk
    return start, order, scell, xs


@njit
def _axis_cells(ci, nck, Lk, m, cells, shifts, offs):
    """Stencil cells along one axis for own cell ci: fills cells, shifts (image shift
    added to a candidate's coordinate) and offs (offset from ci; 0 on a minimum-image
    axis, i.e. no pruning); returns (count, minimum-image flag)."""
    if Lk > 0.0:
        if nck < 2 * m + 1:
            for c in range(nck):
                cells[c] = c
                shifts[c] = 0.0
                offs[c] = 0
            return nck, True
        for o in range(2 * m + 1):
            c = ci + o - m
            sh = 0.0
            if c < 0:
                c += nck
                sh = -Lk
            elif c >= nck:
                c -= nck
                sh = Lk
            cells[o] = c
            shifts[o] = sh
            offs[o] = o - m
        return 2 * m + 1, False
    cnt = 0
    for o in range(2 * m + 1):
        c = ci + o - m
        if 0 <= c < nck:
            cells[cnt] = c
            shifts[cnt] = 0.0
            offs[cnt] = o - m
            cnt += 1
    return cnt, False


@njit
def _stencil(c, nc, lengths, d, m, st):
    """Per-cell stencil along each axis into st = (cells, shifts, offs, ncount, mi)."""
    cells, shifts, offs, ncount, mi = st
    c0 = c % nc[0]
    c1 = (c // nc[0]) % nc[1]
    c2 = c // (nc[0] * nc[1])
    ncount[0], mi[0] = _axis_cells(c0, nc[0], lengths[0], m, cells[0], shifts[0], offs[0])
    ncount[1], mi[1] = _axis_cells(c1, nc[1], lengths[1], m, cells[1], shifts[1], offs[1])
    if d == 3:
        ncount[2], mi[2] = _axis_cells(c2, nc[2], lengths[2], m, cells[2], shifts[2], offs[2])
    else:
        ncount[2] = 1
        mi[2] = False
        cells[2, 0] = 0
        shifts[2, 0] = 0.0
        offs[2, 0] = 0
    return c0, c1, c2


@njit
def _runs(s, xs, ci, gl, cs, nc, d, cut2, start, st, dm2, segi, segf):
    """Contiguous runs of sorted slots that particle s must scan: the stencil cells
    whose nearest point is closer than the cut-off (per-particle pruning), with
    consecutive x-cells of equal image shift merged.  Returns the number of runs."""
    cells, shifts, offs, ncount, mi = st
    for k in range(3):
        if k >= d:
            dm2[k, 0] = 0.0
            continue
        # position inside the own cell: [0, cs)
        f = xs[k, s] - (gl[k] + ci[k] * cs[k])
        f = min(max(f, 0.0), cs[k])
        for e in range(ncount[k]):
            o = offs[k, e]
            if o > 0:
                g = (o - 1) * cs[k] + (cs[k] - f)
            elif o < 0:
                g = (-o - 1) * cs[k] + f
            else:
                g = 0.0
            dm2[k, e] = g * g
    lim = cut2 * (1.0 + 1e-9)  # conservative against rounding of the cell bounds
    nseg = 0
    nx = nc[0]
    for b in range(ncount[2]):
        rb = lim - dm2[2, b]
        if rb <= 0.0:
            continue
        for a in range(ncount[1]):
            rem = rb - dm2[1, a]
            if rem <= 0.0:
                continue
            base = nx * (cells[1, a] + nc[1] * cells[2, b])
            k = 0
            n0 = ncount[0]
            while k < n0:
                if dm2[0, k] >= rem:
                    k += 1
                    continue
                e = k
                while (e + 1 < n0 and dm2[0, e + 1] < rem and cells[0, e + 1] == cells[0, e] + 1
                       and shifts[0, e + 1] == shifts[0, k]):
                    e += 1
                lo_s = start[base + cells[0, k]]
                hi_s = start[base + cells[0, e] + 1]
                if hi_s > lo_s:
                    segi[nseg, 0] = lo_s
                    segi[nseg, 1] = hi_s
                    segf[nseg, 0] = shifts[0, k]
                    segf[nseg, 1] = shifts[1, a]
                    segf[nseg, 2] = shifts[2, b]
                    nseg += 1
                k = e + 1
    return nseg


# ----------------------------------------------------------------- row kernels
@njit
def _row_count(s, xs, d, cut2, segi, segf, nseg):
    """Number of neighbours of sorted slot s over the runs (fast path, self excluded)."""
    cnt = 0
    x0 = xs[0, s]
    x1 = xs[1, s]
    x2 = xs[2, s] if d == 3 else 0.0
    for g in range(nseg):
        a = segi[g, 0]
        b = segi[g, 1]
        # (x_i − x_j) − shift: exactly antisymmetric in i, j, so the list is symmetric
        h0 = segf[g, 0]
        h1 = segf[g, 1]
        if d == 3:
            h2 = segf[g, 2]
            for t in range(a, b):
                dx = (x0 - xs[0, t]) - h0
                dy = (x1 - xs[1, t]) - h1
                dz = (x2 - xs[2, t]) - h2
                cnt += dx * dx + dy * dy + dz * dz < cut2
        else:
            for t in range(a, b):
                dx = (x0 - xs[0, t]) - h0
                dy = (x1 - xs[1, t]) - h1
                cnt += dx * dx + dy * dy < cut2
    return cnt - 1  # self: own cell, zero shift, visited once


@njit
def _row_fill(s, xs, d, cut2, segi, segf, nseg, order, out, pos, mask, buf):
    """Store the neighbours of sorted slot s at out[pos:] (fast path): per run a
    vectorisable mask, then a branch-free compaction into buf."""
    w = 0
    x0 = xs[0, s]
    x1 = xs[1, s]
    x2 = xs[2, s] if d == 3 else 0.0
    for g in range(nseg):
        a = segi[g, 0]
        b = segi[g, 1]
        # (x_i − x_j) − shift: exactly antisymmetric in i, j, so the list is symmetric
        h0 = segf[g, 0]
        h1 = segf[g, 1]
        if d == 3:
            h2 = segf[g, 2]
            for t in range(a, b):
                dx = (x0 - xs[0, t]) - h0
                dy = (x1 - xs[1, t]) - h1
                dz = (x2 - xs[2, t]) - h2
                mask[t - a] = dx * dx + dy * dy + dz * dz < cut2
        else:
            for t in range(a, b):
                dx = (x0 - xs[0, t]) - h0
                dy = (x1 - xs[1, t]) - h1
                mask[t - a] = dx * dx + dy * dy < cut2
        if a <= s < b and segf[g, 0] == 0.0 and segf[g, 1] == 0.0 and segf[g, 2] == 0.0:
            mask[s - a] = 0
        for q in range(b - a):
            buf[w] = a + q
            w += mask[q]
    return w


@njit
def _emit(buf, w, order, i, nsplit, out, pos):
    """Write the w neighbours (sorted slots in buf) of particle i to out[pos:], in three
    groups, each in cell order: j < i, then i < j < nsplit, then j ≥ nsplit (j > i).
    Returns the group starts (relative to pos)."""
    c = 0
    for q in range(w):
        j = order[buf[q]]
        if j < i:
            out[pos + c] = j
            c += 1
    s1 = c
    for q in range(w):
        j = order[buf[q]]
        if i < j < nsplit:
            out[pos + c] = j
            c += 1
    s2 = c
    for q in range(w):
        j = order[buf[q]]
        if j > i and j >= nsplit:
            out[pos + c] = j
            c += 1
    return s1, s2


@njit
def _row_slow(s, xs, d, cut2, segi, segf, nseg, mi, lengths, buf, write):
    """Count, or store in buf (sorted slots), the neighbours of sorted slot s when an axis
    needs the per-pair minimum image (periodic axis shorter than the stencil)."""
    cnt = 0
    for g in range(nseg):
        for t in range(segi[g, 0], segi[g, 1]):
            if t == s:
                continue
            r2 = 0.0
            for k in range(d):
                dx = xs[k, s] - xs[k, t]
                if mi[k]:
                    dx -= lengths[k] * math.floor(dx / lengths[k] + 0.5)
                else:
                    dx -= segf[g, k]
                r2 += dx * dx
            if r2 < cut2:
                if write:
                    buf[cnt] = t
                cnt += 1
    return cnt


def _pass_impl(xs, order, scell, start, need, gl, cs, nc, lengths, m, cut2, nchunk, counts,
               indptr, out, write, nsplit, split):
    d, n = xs.shape
    w = 2 * m + 1
    nmax = 2 * w ** (d - 1)
    for ch in prange(nchunk):
        s0 = ch * n // nchunk
        s1 = (ch + 1) * n // nchunk
        segi = np.empty((nmax, 2), dtype=np.int64)
        segf = np.empty((nmax, 3))
        st = (np.zeros((3, w), dtype=np.int64), np.zeros((3, w)), np.zeros((3, w), dtype=np.int64),
              np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.bool_))
        dm2 = np.zeros((3, w))
        ci = np.zeros(3, dtype=np.int64)
        mask = np.empty(256, dtype=np.uint8)
        buf = np.empty(1024, dtype=np.int64)
        cur = -1
        slow = False
        for s in range(s0, s1):
            i = order[s]
            if not need[i]:
                continue
            c = scell[s]
            if c != cur:
                ci[0], ci[1], ci[2] = _stencil(c, nc, lengths, d, m, st)
                slow = st[4][0] or st[4][1] or st[4][2]
                cur = c
            nseg = _runs(s, xs, ci, gl, cs, nc, d, cut2, start, st, dm2, segi, segf)
            if write:
                cand = 0
                longest = 0
                for g in range(nseg):
                    ln = segi[g, 1] - segi[g, 0]
                    cand += ln
                    longest = max(longest, ln)
                if longest > mask.shape[0]:
                    mask = np.empty(2 * longest, dtype=np.uint8)
                if cand + 1 > buf.shape[0]:
                    buf = np.empty(2 * cand + 1, dtype=np.int64)
                if slow:
                    cnt = _row_slow(s, xs, d, cut2, segi, segf, nseg, st[4], lengths, buf, True)
                else:
                    cnt = _row_fill(s, xs, d, cut2, segi, segf, nseg, order, out, indptr[i],
                                    mask, buf)
                split[i, 0], split[i, 1] = _emit(buf, cnt, order, i, nsplit, out, indptr[i])
            elif slow:
                counts[i] = _row_slow(s, xs, d, cut2, segi, segf, nseg, st[4], lengths, buf,
                                      False)
            else:
                counts[i] = _row_count(s, xs, d, cut2, segi, segf, nseg)


_PASS = dual(_pass_impl)
_pass_serial, _pass_parallel = _PASS[0], _PASS[1]



@njit
def _prefix(counts, indptr):
    n = counts.shape[0]
    indptr[0] = 0
    for i in range(n):
        indptr[i + 1] = indptr[i] + counts[i]
    return indptr[n]


class NeighborSearch:
    """Reusable neighbour search for one box and cut-off; keeps its buffers.

    ``build(x, need_row)`` returns (indptr int64 (N+1,), indices int32 (nnz,)); both are
    views of buffers that the next ``build`` overwrites.  ``subdiv``: cells per cut-off
    (stencil (2·subdiv+1)^d).  ``parallel``: None (adaptive), True or False.
    Each row is partitioned: neighbours j < i, then i < j < ``nsplit``, then j ≥ nsplit
    (default nsplit = N), each group in cell order; ``split[i]`` holds the starts of the
    second and third group relative to indptr[i].  With nsplit = the fluid count, the
    fluid neighbours j > i of a fluid row (the strict upper triangle of the pressure
    matrix) are contiguous, so the PPE stores no index array of its own.
    """

    def __init__(self, box, cutoff, subdiv=SUBDIV, parallel=None, nsplit=None):
        if not np.isfinite(cutoff) or cutoff <= 0:
            raise ValueError("cutoff must be > 0")
        if int(subdiv) < 1:
            raise ValueError("subdiv must be ≥ 1")
        L = box.lengths
        if np.any(L[: box.dim][box.periodic[: box.dim]] < 2 * cutoff):
            raise ValueError("a periodic box must be at least twice the kernel support (4h) long")
        self.box, self.cutoff, self.m, self.parallel = box, float(cutoff), int(subdiv), parallel
        self.nsplit = nsplit
        self.lengths = L
        self._indices = np.zeros(0, dtype=np.int32)
        self._indptr = np.zeros(1, dtype=np.int64)
        self._counts = np.zeros(0, dtype=np.int64)
        self.last_nnz = None

    def nbytes(self):
        """Bytes held by the list's buffers."""
        return (self._indices.nbytes + self._indptr.nbytes + self._counts.nbytes
                + (self.split.nbytes if hasattr(self, "split") else 0))

    keeps_list = False  # each build searches afresh (see SkinNeighborSearch)

    def invalidate(self):
        """Nothing is kept between builds (the interface of :class:`SkinNeighborSearch`)."""

    def build(self, x, need_row):
        box = self.box
        x = np.ascontiguousarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != box.dim:
            raise ValueError(f"x must be (N, {box.dim})")
        n = len(x)
        if n == 0:
            return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int32)
        need = np.ascontiguousarray(need_row, dtype=np.bool_)
        if need.shape != (n,):
            raise ValueError("need_row must be (N,)")
        if self._counts.shape[0] != n:
            self._counts = np.zeros(n, dtype=np.int64)
            self._indptr = np.zeros(n + 1, dtype=np.int64)
            self.split = np.zeros((n, 2), dtype=np.int32)
        nsplit = n if self.nsplit is None else int(self.nsplit)
        counts, indptr = self._counts, self._indptr
        counts[:] = 0
        gl, nc, cs = _grid(x, box.lo, self.lengths, self.cutoff, self.m)
        start, order, scell, xs = _sort(x, gl, nc, cs, self.lengths)
        est = self.last_nnz
        if est is None:
            est = _estimate_pairs(start, n, box.dim, self.m)
        if self.parallel is None:
            k = _PASS.choose(est, SERIAL_PAIRS)
        else:
            k = 1 if self.parallel else 0
        nchunk = _CHUNKS_PER_THREAD * _threads() if k == 1 else 1  # integers: any chunking
        cut2 = self.cutoff * self.cutoff
        _PASS.run(k, est, xs, order, scell, start, need, gl, cs, nc, self.lengths, self.m,
                  cut2, nchunk, counts, indptr, self._indices, False, nsplit, self.split)
        nnz = _prefix(counts, indptr)
        if self._indices.shape[0] < nnz:
            self._indices = None  # free the old list before allocating the new
            self._indices = np.empty(int(nnz * _SLACK) + 16, dtype=np.int32)
        _PASS.run(k, est, xs, order, scell, start, need, gl, cs, nc, self.lengths, self.m,
                  cut2, nchunk, counts, indptr, self._indices, True, nsplit, self.split)
        self.last_nnz = int(nnz)
        return indptr, self._indices[:nnz]


# --------------------------------------------------------------------------- skin
@njit
def _max_displacement(x, xref, lengths):
    """Largest |x_i − xref_i| over all particles (minimum image on periodic axes)."""
    n, d = x.shape
    best = 0.0
    for i in range(n):
        r2 = 0.0
        for k in range(d):
            t = min_image(x[i, k] - xref[i, k], lengths[k])
            r2 += t * t
        if r2 > best:
            best = r2
    return math.sqrt(best)


def _filter_impl(x, sptr, sind, lengths, cut2, bounds, cnt, out):
    """Keep the entries of the skin list (sptr, sind) closer than √cut2, in the list's
    order.  Rows come in chunks bounds[c]:bounds[c+1]; chunk c stores its kept entries
    contiguously from out[sptr[bounds[c]]] (a branch-free store; it never passes the
    chunk's own end in the skin list, so chunks write disjoint slices), and each row's
    count goes to cnt[i].  :func:`_close_gaps` then moves the chunks together."""
    d = x.shape[1]
    L0, L1, L2 = lengths[0], lengths[1], lengths[2]
    for ch in prange(bounds.shape[0] - 1):
        c = sptr[bounds[ch]]
        for i in range(bounds[ch], bounds[ch + 1]):
            c0 = c
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            xi2 = x[i, 2] if d == 3 else 0.0
            for k in range(sptr[i], sptr[i + 1]):
                j = sind[k]
                t0 = min_image(xi0 - x[j, 0], L0)
                t1 = min_image(xi1 - x[j, 1], L1)
                t2 = min_image(xi2 - x[j, 2], L2) if d == 3 else 0.0
                out[c] = j
                c += t0 * t0 + t1 * t1 + t2 * t2 < cut2
            cnt[i] = c - c0


_FILTER = dual(_filter_impl)


@njit
def _close_gaps(sptr, bounds, indptr, out):
    """Move chunk c's entries from out[sptr[bounds[c]]:] to out[indptr[bounds[c]]:], in
    chunk order: a destination never lies right of its source, nor past the next chunk's
    source, so nothing is overwritten before it is moved."""
    for ch in range(bounds.shape[0] - 1):
        src = sptr[bounds[ch]]
        dst = indptr[bounds[ch]]
        if src != dst:
            for k in range(indptr[bounds[ch + 1]] - dst):
                out[dst + k] = out[src + k]


class SkinNeighborSearch:
    """A Verlet list: the neighbours within ``cutoff + skin`` are searched only when some
    particle has moved more than skin/2 since the last search (then no pair can have
    crossed into the cut-off unseen); every ``build`` filters that list down to the pairs
    closer than ``cutoff`` (the exact list :class:`NeighborSearch` would give, the same
    pairs in each row's order of the last search, so each row keeps its partition: the
    PPE reuses its columns).  ``build(x, need_row)`` returns (indptr, indices) as
    :class:`NeighborSearch` does.  ``invalidate()`` forces a search at the next build
    (after a reordering of the rows, or at an output frame, so that a run resumed there
    searches at the same positions).  ``searches``: the searches so far.

    ``keeps_list``: True — a build may reuse an earlier search, so a caller that needs
    the list searched at the current positions (an output frame) invalidates first.

    Costs (3D drop, h/Δx 3, N = 49,976, 1 thread, session 17): a search with skin 0.2h
    1.3× the exact one, the filter ≈ 0.3 of an exact search."""

    keeps_list = True

    def __init__(self, box, cutoff, skin, subdiv=SUBDIV, parallel=None, nsplit=None):
        if not (np.isfinite(skin) and skin > 0):
            raise ValueError(f"skin must be finite and > 0, got {skin!r}")
        self.search = NeighborSearch(box, float(cutoff) + float(skin), subdiv=subdiv,
                                     parallel=parallel, nsplit=nsplit)
        self.box, self.cutoff, self.skin = box, float(cutoff), float(skin)
        self.lengths = box.lengths
        self._xref = None
        self._need = None
        self._sptr = self._sind = None
        self._indptr = np.zeros(1, dtype=np.int64)
        self._indices = np.zeros(0, dtype=np.int32)
        self._cnt = np.zeros(0, dtype=np.int64)
        self.searches = 0
        self.last_searched = False

    @property
    def parallel(self):
        return self.search.parallel

    @parallel.setter
    def parallel(self, value):
        self.search.parallel = value

    def nbytes(self):
        """Bytes held by the lists (the skin list and the exact one)."""
        return (self.search.nbytes() + self._indices.nbytes + self._indptr.nbytes
                + self._cnt.nbytes)

    def invalidate(self):
        self._xref = None

    def build(self, x, need_row):
        x = np.ascontiguousarray(x, dtype=np.float64)
        need = np.ascontiguousarray(need_row, dtype=np.bool_)
        n = len(x)
        # (a NaN displacement counts as stale: the search then sees the NaN)
        stale = (self._xref is None or self._xref.shape != x.shape
                 or not np.array_equal(need, self._need)
                 or not _max_displacement(x, self._xref, self.lengths) <= 0.5 * self.skin)
        self.last_searched = bool(stale)
        if stale:
            self._sptr, self._sind = self.search.build(x, need)
            self._xref = x.copy()
            self._need = need.copy()
            self.searches += 1
        if n == 0:
            return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int32)
        sptr, sind = self._sptr, self._sind
        snnz = int(sptr[n])
        if self._indices.shape[0] < snnz:  # filtered in place, chunk by chunk
            self._indices = None
            self._indices = np.empty(int(snnz * _SLACK) + 16, dtype=np.int32)
        if self._cnt.shape[0] != n:
            self._cnt = np.zeros(n, dtype=np.int64)
            self._indptr = np.zeros(n + 1, dtype=np.int64)
        if stale:  # row chunks of about equal entry counts (fluid rows come first)
            nchunk = _CHUNKS_PER_THREAD * _threads()
            self._bounds = np.searchsorted(
                sptr, np.linspace(0, snnz, nchunk + 1), side="left").astype(np.int64)
            self._bounds[0], self._bounds[-1] = 0, n
        _FILTER(snnz, x, sptr, sind, self.lengths, self.cutoff * self.cutoff, self._bounds,
                self._cnt, self._indices)
        nnz = _prefix(self._cnt, self._indptr)
        _close_gaps(sptr, self._bounds, self._indptr, self._indices)
        return self._indptr, self._indices[:nnz]


@njit
def _estimate_pairs(start, n, d, m):
    """Pairs expected from the mean occupancy of the occupied cells (first build only)."""
    occ = 0
    for c in range(start.shape[0] - 1):
        if start[c + 1] > start[c]:
            occ += 1
    ball = math.pi * m * m if d == 2 else 4.0 / 3.0 * math.pi * m ** 3
    return int(n * (n / max(occ, 1)) * ball)


def _threads():
    import numba
    return numba.get_num_threads()


def build_neighbors(x, need_row, box, cutoff, subdiv=SUBDIV):
    """CSR neighbour list (indptr int64 (N+1,), indices int32) of all pairs closer than
    ``cutoff`` [m], rows only where ``need_row``.  Self is excluded.  Fresh arrays."""
    ns = NeighborSearch(box, cutoff, subdiv=subdiv)
    ip, ind = ns.build(x, need_row)
    return ip.copy(), ind.copy()


def brute_force_neighbors(x, need_row, box, cutoff):
    """Slow, readable reference (for tests)."""
    n, d = x.shape
    L = box.lengths[:d]
    rows = []
    for i in range(n):
        if not need_row[i]:
            rows.append(set())
            continue
        dx = x[i] - x
        for k in range(d):
            if L[k] > 0:
                dx[:, k] -= L[k] * np.floor(dx[:, k] / L[k] + 0.5)
        r2 = (dx ** 2).sum(1)
        js = set(np.nonzero(r2 < cutoff ** 2)[0].tolist()) - {i}
        rows.append(js)
    return rows
