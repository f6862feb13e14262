"""Cell-linked neighbour search producing a CSR neighbour list.

The list is rebuilt every step (it doubles as the sparsity pattern of the pressure
matrix).  Cells have edge ≥ 2h; along a periodic axis the minimum-image convention is
used, and the number of cells is ≥ 1 with duplicate neighbour cells removed, so boxes
down to 2·(2h) wide are handled.  Rows are built only for particles with
``need_row[i]`` (fluid and rigid-body particles; static walls need none); every
particle can appear as a neighbour.  Each row is written only by its own iteration of
a ``prange`` loop (count pass, prefix sum, fill pass), so there are no races.
"""
import math

import numpy as np

from ._numba import njit, pnjit, prange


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


@njit
def _grid(x, lo, hi, lengths, cutoff, d):
    gl = np.zeros(3)
    nc = np.ones(3, dtype=np.int64)
    cs = np.ones(3)
    for k in range(d):
        if lengths[k] > 0.0:
            gl[k] = lo[k]
            nc[k] = max(1, int(math.floor(lengths[k] / cutoff)))
            cs[k] = lengths[k] / nc[k]
        else:
            mn = x[0, k]
            mx = x[0, k]
            for i in range(x.shape[0]):
                mn = min(mn, x[i, k])
                mx = max(mx, x[i, k])
            gl[k] = mn
            nc[k] = max(1, int(math.floor((mx - mn) / cutoff)) + 1)
            cs[k] = cutoff
    return gl, nc, cs


@njit
def _cell_of(x, i, gl, nc, cs, d):
    c = 0
    stride = 1
    for k in range(d):
        ic = int(math.floor((x[i, k] - gl[k]) / cs[k]))
        if ic < 0:
            ic = 0
        if ic >= nc[k]:
            ic = nc[k] - 1
        c += ic * stride
        stride *= nc[k]
    return c


@njit
def _sort_cells(x, gl, nc, cs, d):
    n = x.shape[0]
    ncell = 1
    for k in range(d):
        ncell *= nc[k]
    cell = np.empty(n, dtype=np.int64)
    count = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        c = _cell_of(x, i, gl, nc, cs, d)
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    start = count.copy()
    order = np.empty(n, dtype=np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return cell, start, order


@njit
def _axis_offsets(nck, periodic):
    # unique neighbour-cell offsets along one axis
    if periodic and nck < 3:
        out = np.arange(nck)  # visit every cell once (absolute later handled by wrap)
        return out, True
    return np.array([-1, 0, 1]), False


@njit
def _visit(i, x, gl, nc, cs, lengths, d, cut2, start, order, out, pos, write):
    """Count (write=False) or store (write=True) the neighbours of particle i."""
    ci = np.zeros(3, dtype=np.int64)
    for k in range(d):
        v = int(math.floor((x[i, k] - gl[k]) / cs[k]))
        ci[k] = min(max(v, 0), nc[k] - 1)
    offs0, abs0 = _axis_offsets(nc[0], lengths[0] > 0.0)
    offs1, abs1 = _axis_offsets(nc[1] if d > 1 else 1, lengths[1] > 0.0 if d > 1 else False)
    if d == 3:
        offs2, abs2 = _axis_offsets(nc[2], lengths[2] > 0.0)
    else:
        offs2 = np.zeros(1, dtype=np.int64)
        abs2 = True
    cnt = 0
    for o2 in offs2:
        if d == 3:
            c2 = o2 if abs2 else ci[2] + o2
            if lengths[2] > 0.0:
                c2 = c2 % nc[2]
            elif c2 < 0 or c2 >= nc[2]:
                continue
        else:
            c2 = 0
        for o1 in offs1:
            c1 = o1 if abs1 else ci[1] + o1
            if lengths[1] > 0.0:
                c1 = c1 % nc[1]
            elif c1 < 0 or c1 >= nc[1]:
                continue
            for o0 in offs0:
                c0 = o0 if abs0 else ci[0] + o0
                if lengths[0] > 0.0:
                    c0 = c0 % nc[0]
                elif c0 < 0 or c0 >= nc[0]:
                    continue
                c = c0 + nc[0] * (c1 + nc[1] * c2)
                for s in range(start[c], start[c + 1]):
                    j = order[s]
                    if j == i:
                        continue
                    r2 = 0.0
                    for k in range(d):
                        dx = min_image(x[i, k] - x[j, k], lengths[k])
                        r2 += dx * dx
                    if r2 < cut2:
                        if write:
                            out[pos + cnt] = j
                        cnt += 1
    return cnt


@pnjit
def _build(x, need_row, lo, hi, lengths, cutoff):
    n, d = x.shape
    gl, nc, cs = _grid(x, lo, hi, lengths, cutoff, d)
    cell, start, order = _sort_cells(x, gl, nc, cs, d)
    cut2 = cutoff * cutoff
    counts = np.zeros(n, dtype=np.int64)
    dummy = np.zeros(1, dtype=np.int32)
    for i in prange(n):
        if need_row[i]:
            counts[i] = _visit(i, x, gl, nc, cs, lengths, d, cut2, start, order, dummy, 0, False)
    indptr = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        indptr[i + 1] = indptr[i] + counts[i]
    indices = np.empty(indptr[n], dtype=np.int32)
    for i in prange(n):
        if need_row[i]:
            _visit(i, x, gl, nc, cs, lengths, d, cut2, start, order, indices, indptr[i], True)
    return indptr, indices


def build_neighbors(x, need_row, box, cutoff):
    """CSR neighbour list (indptr int64 (N+1,), indices int32) of all pairs closer than
    ``cutoff`` [m], rows only where ``need_row``.  Self is excluded."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != box.dim:
        raise ValueError(f"x must be (N, {box.dim})")
    if not np.isfinite(cutoff) or cutoff <= 0:
        raise ValueError("cutoff must be > 0")
    L = box.lengths
    if np.any(L[: box.dim][box.periodic[: box.dim]] < 2 * cutoff):
        raise ValueError("a periodic box must be at least twice the kernel support (4h) long")
    if len(x) == 0:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int32)
    need = np.ascontiguousarray(need_row, dtype=np.bool_)
    return _build(x, need, box.lo, box.hi, L, float(cutoff))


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
