"""The AMG V-cycle of the PPE preconditioner, compiled.

pyamg builds the smoothed-aggregation hierarchy of the auxiliary matrix (setup:
``pyamg.smoothed_aggregation_solver``, see :mod:`isph.pressure`); this module applies it.
``ml.aspreconditioner()`` runs each V-cycle as Python calls per level and per smoothing
sweep (about 25 calls a cycle for five levels) and computes two residual norms of the
fine level that a preconditioner does not need (it is ``ml.solve(b, maxiter=1)``); on
the capillary rise at the paper's Δx (15,440 fluid particles, 2D) that is 2.4–3.5 ms a
cycle, more than the mat-vec with the full PPE matrix it preconditions (1.9–3.8 ms; five
timings each, 2 threads).  :class:`VCycle` copies the hierarchy's CSR arrays once and
runs the same cycle in one compiled call (1.4 ms there):

    for each level l < L−1:  x_l = 0; symmetric Gauss–Seidel on A_l x_l = b_l
                             (a forward then a backward sweep); b_{l+1} = R_l (b_l − A_l x_l)
    coarsest level:          x_{L−1} = pinv(A_{L−1}) b_{L−1}
    for each level l < L−1, coarse to fine:  x_l += P_l x_{l+1}; symmetric Gauss–Seidel

which is pyamg's V-cycle with its default smoothers (``block_gauss_seidel``, sweep
``symmetric``, one iteration, 1×1 blocks) and its ``pinv`` coarse solver, operation for
operation (but that each level's A is stored as its diagonal and its off-diagonal part,
so a sweep tests no entry for j = i, and the residual adds the diagonal term first):
tests/test_amg.py checks it against ``ml.aspreconditioner()`` to rounding.
A symmetric smoother before and after makes the cycle a symmetric positive-definite
operator, as CG needs.  The sweeps are sequential (Gauss–Seidel), so the cycle runs on
one thread; it is cheap beside the parallel mat-vec with the full matrix.
"""
import numpy as np

from ._numba import njit


def _csr_parts(M):
    M = M.tocsr()
    return (np.asarray(M.indptr, np.int64), np.asarray(M.indices, np.int32),
            np.asarray(M.data, np.float64))


def _split_diagonal(M):
    """(diagonal (n,), M without its diagonal entries): the diagonal as pyamg's
    Gauss–Seidel sums it (every stored entry with j = i), the other entries in their
    storage order, so that a sweep needs no test per entry."""
    p, ind, val = _csr_parts(M)
    n = len(p) - 1
    rows = np.repeat(np.arange(n), np.diff(p))
    on = ind == rows
    diag = np.zeros(n)
    np.add.at(diag, rows[on], val[on])
    ptr = np.concatenate([[0], np.cumsum(np.bincount(rows[~on], minlength=n))])
    return diag, (ptr.astype(np.int64), ind[~on], val[~on])


class VCycle:
    """One V-cycle of a pyamg multilevel hierarchy as a compiled preconditioner.

    ``ml``: a ``pyamg.MultilevelSolver`` with at least two levels, built with pyamg's
    default smoothers (symmetric Gauss–Seidel) — the only cycle this class runs."""

    def __init__(self, ml):
        levels = ml.levels
        if len(levels) < 2:
            raise ValueError("VCycle needs a hierarchy of at least two levels")
        nlev = len(levels)
        sizes = np.array([lv.A.shape[0] for lv in levels], np.int64)
        self.n = int(sizes[0])
        # per level l: vector offset; A_l, and for l < L−1 also P_l and R_l, concatenated
        self.voff = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)

        def pack(parts):
            ptr_off, nz_off, ptrs, inds, vals = [0], [0], [], [], []
            for p, i, v in parts:
                ptrs.append(p)
                inds.append(i)
                vals.append(v)
                ptr_off.append(ptr_off[-1] + len(p))
                nz_off.append(nz_off[-1] + len(v))
            return (np.array(ptr_off, np.int64), np.array(nz_off, np.int64),
                    np.concatenate(ptrs), np.concatenate(inds), np.concatenate(vals))

        # A_l as its diagonal and its off-diagonal part (branch-free sweeps: 0.72–0.80×
        # the cycle's time on a paper-Δx rise hierarchy, session 17); int32 columns
        split = [_split_diagonal(lv.A) for lv in levels]
        self.diag = np.concatenate([d for d, _ in split])
        self.A = pack([o for _, o in split])
        self.P = pack([_csr_parts(lv.P) for lv in levels[:-1]])
        self.R = pack([_csr_parts(lv.R) for lv in levels[:-1]])
        self.cinv = np.ascontiguousarray(np.linalg.pinv(levels[-1].A.toarray()), np.float64)
        self.nlev = nlev
        total = int(self.voff[-1])
        self._x = np.empty(total)
        self._b = np.empty(total)
        self._res = np.empty(total)

    def __call__(self, r, out=None):
        """z = M r (one V-cycle from a zero start)."""
        r = np.ascontiguousarray(r, np.float64)
        if r.shape != (self.n,):
            raise ValueError(f"V-cycle of a {self.n}-row hierarchy applied to shape {r.shape}")
        if out is None:
            out = np.empty(self.n)
        _vcycle(self.nlev, self.voff, *self.A, self.diag, *self.P, *self.R, self.cinv,
                self._x, self._b, self._res, r, out)
        return out


@njit
def _gs_sweep(indptr, indices, data, po, zo, vo, diag, x, b, n, forward):
    """One Gauss–Seidel sweep over the rows of a level (pyamg's amg_core.gauss_seidel:
    x_i = (b_i − Σ_{j≠i} a_ij x_j) / a_ii, rows with a zero diagonal left alone); the
    level's off-diagonal part in CSR, its diagonal in diag[vo:]."""
    for k in range(n):
        i = k if forward else n - 1 - k
        s = 0.0
        for jj in range(indptr[po + i], indptr[po + i + 1]):
            s += data[zo + jj] * x[vo + indices[zo + jj]]
        d = diag[vo + i]
        if d != 0.0:
            x[vo + i] = (b[vo + i] - s) / d


@njit
def _row_dot(indptr, indices, data, po, zo, i, x, xo):
    """Row i of a packed CSR matrix (pointer / entry offsets po, zo) times the vector
    x[xo:], summed in the row's storage order (as scipy's CSR product)."""
    s = 0.0
    for jj in range(indptr[po + i], indptr[po + i + 1]):
        s += data[zo + jj] * x[xo + indices[zo + jj]]
    return s


@njit
def _vcycle(nlev, voff,
            a_po, a_zo, a_ptr, a_ind, a_val, a_diag,
            p_po, p_zo, p_ptr, p_ind, p_val,
            r_po, r_zo, r_ptr, r_ind, r_val,
            cinv, x, b, res, rin, out):
    n0 = voff[1] - voff[0]
    for i in range(n0):
        b[i] = rin[i]
    # down: presmooth, restrict the residual
    for lv in range(nlev - 1):
        vo = voff[lv]
        n = voff[lv + 1] - vo
        po, zo = a_po[lv], a_zo[lv]
        for i in range(n):
            x[vo + i] = 0.0
        _gs_sweep(a_ptr, a_ind, a_val, po, zo, vo, a_diag, x, b, n, True)
        _gs_sweep(a_ptr, a_ind, a_val, po, zo, vo, a_diag, x, b, n, False)
        for i in range(n):
            res[vo + i] = b[vo + i] - (a_diag[vo + i] * x[vo + i]
                                       + _row_dot(a_ptr, a_ind, a_val, po, zo, i, x, vo))
        vc = voff[lv + 1]
        nc = voff[lv + 2] - vc
        po, zo = r_po[lv], r_zo[lv]
        for i in range(nc):
            b[vc + i] = _row_dot(r_ptr, r_ind, r_val, po, zo, i, res, vo)
    # coarsest: the pseudo-inverse
    vc = voff[nlev - 1]
    nc = voff[nlev] - vc
    for i in range(nc):
        s = 0.0
        for j in range(nc):
            s += cinv[i, j] * b[vc + j]
        x[vc + i] = s
    # up: prolongate the correction, postsmooth
    for lv in range(nlev - 2, -1, -1):
        vo = voff[lv]
        n = voff[lv + 1] - vo
        vc = voff[lv + 1]
        po, zo = p_po[lv], p_zo[lv]
        for i in range(n):
            x[vo + i] += _row_dot(p_ptr, p_ind, p_val, po, zo, i, x, vc)
        po, zo = a_po[lv], a_zo[lv]
        _gs_sweep(a_ptr, a_ind, a_val, po, zo, vo, a_diag, x, b, n, True)
        _gs_sweep(a_ptr, a_ind, a_val, po, zo, vo, a_diag, x, b, n, False)
    for i in range(n0):
        out[i] = x[i]
