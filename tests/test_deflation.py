"""The deflated PPE solve (isph/deflation.py, numerics.preconditioner: deflation)."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from isph import _numba, config
from isph.deflation import (CoarseSpace, aggregates, band_cholesky, band_solve, slot,
                             slot_table)
from isph.neighbors import Box, build_neighbors
from isph.pressure import PPE
from isph.scenes.base import centred_lattice


def _assembled(x, box, dx, hr, jitter=0.0, seed=0, **kw):
    """The PPE of particles x (all fluid) in box, assembled for the deflated solve."""
    rng = np.random.default_rng(seed)
    x = x + jitter * dx * rng.uniform(-1, 1, x.shape)
    if np.any(box.lengths > 0):
        from isph.neighbors import wrap_positions
        wrap_positions(x, box.lo, box.lengths)
    n, dim = x.shape
    h = hr * dx
    ip, ind = build_neighbors(x, np.ones(n, bool), box, 2 * h)
    ppe = PPE(dim, dx, h, 1.0, 0.01 * h, tol=1e-10, preconditioner="deflation", **kw)
    ppe.assemble(x, np.zeros_like(x), np.zeros(n, np.int8), n, ip, ind, box.lengths,
                 np.zeros_like(x), 1.0)
    ppe.rhs[:] = np.sin(3.0 * x[:, 0]) + x[:, 1] - 0.5
    return x, ppe


def _ball(dim, R, dx, hr, **kw):
    x = centred_lattice(R, dx, dim)
    x = x[(x ** 2).sum(1) < R * R]
    box = Box([-2 * R] * dim, [2 * R] * dim, [False] * dim, dim)
    return _assembled(x, box, dx, hr, jitter=0.1, **kw)


def _shuffled_ball(dim, R, dx, hr):
    """A ball whose rows are in random order: the assembly's chunk buffers of A Z then
    span nearly all rows (with the Morton order of a run they span a few chunks)."""
    x = centred_lattice(R, dx, dim)
    x = x[(x ** 2).sum(1) < R * R]
    x = x[np.random.default_rng(1).permutation(len(x))]
    box = Box([-2 * R] * dim, [2 * R] * dim, [False] * dim, dim)
    return _assembled(x, box, dx, hr, jitter=0.1)


def _slab(width, dx, hr):
    """A liquid slab periodic in x (width ``width``), free surfaces at y = ±0.5."""
    nx, ny = int(round(width / dx)), int(round(1.0 / dx))
    gx, gy = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx - 0.5,
                         indexing="ij")
    x = np.stack([gx.ravel(), gy.ravel()], 1)
    box = Box([0.0, -2.0], [width, 2.0], [True, False], 2)
    return _assembled(x, box, dx, hr, jitter=0.2)


def _az_dense(ppe):
    agg, _, _, _, azc, azv, azn, _ = ppe._az[:8]
    out = np.zeros((ppe.nf, ppe._nc))
    for i in range(ppe.nf):
        for s in range(azn[i]):
            out[i, azc[i, s]] += azv[i, s]
    return agg, out


CASES = {
    "disc 2D": lambda: _ball(2, 1.0, 0.05, 3.0),
    "ball 3D": lambda: _ball(3, 1.0, 0.125, 2.0),
    "heuristic 2D": lambda: _ball(2, 1.0, 0.05, 3.0, mode="heuristic"),
    "ball 3D, rows shuffled": lambda: _shuffled_ball(3, 1.0, 0.125, 2.0),
    "periodic slab, 5 cells a period": lambda: _slab(1.6, 0.05, 3.0),
    "periodic slab, 2 cells a period": lambda: _slab(0.7, 0.05, 3.0),
    "periodic slab, 6 cells a period (slot table)": lambda: _slab(1.85, 0.05, 3.0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_assembly_fills_a_times_z(case):
    """The rows of A Z that the assembly fills equal the assembled matrix times the
    aggregates' indicator vectors (round-off), through periodic boundaries too (a period
    of 2 cells: both images of the other cell are one slot's)."""
    x, ppe = CASES[case]()
    A = ppe.matrix()
    agg, AZ = _az_dense(ppe)
    Z = sp.csr_matrix((np.ones(ppe.nf), (np.arange(ppe.nf), agg)), shape=AZ.shape)
    ref = (A @ Z).toarray()
    assert ppe._nc > 1
    assert np.abs(AZ - ref).max() < 1e-12 * np.abs(ref).max()
    lo, off = ppe._az[9:11]
    res = ppe._az[11]  # the slot table serves every case but a period of 5 or 2 cells
    assert (res.shape[0] == ppe.nf) == ("5 cells" not in case and "2 cells" not in case)
    if ppe.dim == 3:  # several chunks: rows j get their pairs j < i from other chunks' buffers
        assert len(lo) > 1
        if "shuffled" in case:  # the first chunk's buffer then spans nearly every row
            assert off[1] - off[0] > 0.9 * ppe.nf
    if ppe.mode == "heuristic":
        assert ppe.flagged.any()


@pytest.mark.parametrize("case", ["disc 2D", "ball 3D", "periodic slab, 5 cells a period"])
def test_deflated_solve_matches_a_direct_solve_in_fewer_iterations(case):
    """The deflated solve reaches the direct solution (to its tolerance × the condition
    number's share) in fewer iterations than Jacobi-PCG on the same system."""
    x, ppe = CASES[case]()
    A = ppe.matrix().tocsc()
    ref = spla.spsolve(A, ppe.rhs)
    p = ppe.solve(np.zeros(ppe.nf))
    assert ppe.last_preconditioner == "deflation" and ppe.deflation_fallbacks == 0
    it_d = ppe.last_iterations
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)
    assert np.abs(p - ref).max() < 1e-7 * np.abs(ref).max()
    ppe.preconditioner = "jacobi"
    ppe.solve(np.zeros(ppe.nf))
    assert it_d < 0.75 * ppe.last_iterations


def test_deflated_iterations_do_not_grow_with_the_drop():
    """Jacobi-PCG needs more iterations as the disc grows in kernels (its slow modes are
    the long ones); the deflated solve, whose aggregates are a fixed number of kernels
    wide, does not (measured, tol 1e-10 from zero: Jacobi 46 → 86, deflated 20 → 20 from
    R/Δx 20 to 40)."""
    its = {}
    for R in (1.0, 2.0):
        x, ppe = _ball(2, R, 0.05, 3.0)
        ppe.solve(np.zeros(ppe.nf))
        d = ppe.last_iterations
        ppe.preconditioner = "jacobi"
        ppe.solve(np.zeros(ppe.nf))
        its[R] = (d, ppe.last_iterations)
    assert its[2.0][1] > 1.5 * its[1.0][1]  # Jacobi grows
    assert its[2.0][0] <= its[1.0][0] + 2  # deflated does not


def test_deflated_solve_does_not_depend_on_threads(monkeypatch):
    """Serial and parallel variants give the same bits (fixed chunks, fixed-order sums)."""
    import numba
    x, ppe = _ball(2, 1.5, 0.02, 3.0)
    assert 2 * ppe.hptr[-1] > 200_000  # large enough for the chunked variant
    out = []
    for force in ("serial", "parallel"):
        monkeypatch.setattr(_numba, "FORCE", force)
        out.append(ppe.solve(np.zeros(ppe.nf)))
    assert np.array_equal(out[0], out[1])
    assert numba.get_num_threads() >= 1


def test_band_cholesky_solves_and_refuses_an_indefinite_matrix():
    rng = np.random.default_rng(1)
    n, bw = 40, 5
    M = np.zeros((n, n))
    for k in range(1, bw + 1):
        v = rng.uniform(-1, 0, n - k)
        M += np.diag(v, k) + np.diag(v, -k)
    M += np.diag(np.abs(M).sum(1) + 0.1)
    ab = np.array([[M[j + k, j] if j + k < n else 0.0 for k in range(bw + 1)]
                   for j in range(n)])
    assert band_cholesky(ab)
    b = rng.standard_normal(n)
    v = b.copy()
    band_solve(ab, v)
    assert np.abs(v - np.linalg.solve(M, b)).max() < 1e-12 * np.abs(v).max()
    bad = np.array([[1.0, 2.0], [1.0, 0.0]])  # E = [[1, 2], [2, 1]]
    assert not band_cholesky(bad)


def test_coarse_space_that_cannot_serve_falls_back_to_jacobi(monkeypatch):
    """A coarse matrix that is not positive definite makes that solve Jacobi-PCG, counted
    with its reason; the answer is the same system's."""
    agg = np.array([0, 1], dtype=np.int32)
    azc = np.array([[0, 1], [1, 0]], dtype=np.int32)
    azv = np.array([[1.0, 2.0], [1.0, 2.0]])
    cs = CoarseSpace(agg, 2, azc, azv, np.array([2, 2], dtype=np.int32), 1)
    assert not cs.ok and "not positive definite" in cs.why
    from isph import pressure

    class Refuse(CoarseSpace):
        def __init__(self, *a):
            super().__init__(*a)
            self.ok, self.why = False, "refused by the test"
    x, ppe = _ball(2, 1.0, 0.05, 3.0)
    p_d = ppe.solve(np.zeros(ppe.nf))
    monkeypatch.setattr(pressure, "CoarseSpace", Refuse)
    p_j = ppe.solve(np.zeros(ppe.nf))
    assert ppe.last_preconditioner == "jacobi" and ppe.deflation_fallbacks == 1
    assert ppe.deflation_why == "refused by the test"
    assert np.abs(p_j - p_d).max() < 1e-7 * np.abs(p_d).max()


def test_aggregates_tile_a_period_with_whole_cells():
    """Along a periodic axis the cells are L/n wide with n = ⌊L/side⌋, so none is
    narrower than side; the numbering puts the periodic axis fastest."""
    rng = np.random.default_rng(2)
    x = np.stack([rng.uniform(0, 1.7, 500), rng.uniform(0, 3.0, 500)], 1)
    agg, nc, codes, grid, table = aggregates(x, 500, np.array([1.7, 0.0]), 0.5, 1)
    assert grid[1] == 3 and grid[4] == 1 and grid[5] == 0
    assert grid[7] == 1 and grid[8] == 3  # periodic axis fastest
    cx = codes & ((1 << 21) - 1)
    assert np.array_equal(cx, np.floor((x[:, 0] - x[:, 0].min()) / (1.7 / 3)).astype(int) % 3)
    assert nc == len(np.unique(agg)) == (table >= 0).sum()


def test_config_refuses_deflation_where_it_cannot_run():
    base = {"scene": "oscillating_drop", "dim": 2, "numerics": {"dx": 0.2, "h_ratio": 3.0}}
    for over, text in (({"solver": "scipy-cg"}, "only available with numerics.solver: cg"),
                       ({"free_surface": "none"}, "needs a free surface")):
        raw = {**base, "numerics": {**base["numerics"], "preconditioner": "deflation",
                                    **over}}
        with pytest.raises(config.ConfigError, match="numerics.preconditioner"):
            config.resolve(raw)
        with pytest.raises(config.ConfigError, match=text):
            config.resolve(raw)


@pytest.mark.parametrize("preconditioner", ["jacobi", "deflation"])
def test_a_nan_right_hand_side_stops_at_once(preconditioner):
    """A NaN in the system is a breakdown at the first iteration (``not p·Ap > 0``),
    not ppe_maxiter iterations of NaN.  Deflated: the deflated CG breaks down at its
    first, then the Jacobi-PCG it falls back to at its own first (the counts add up)."""
    from isph.pressure import PressureSolveError
    x, ppe = _ball(2, 1.0, 0.05, 3.0)
    ppe.preconditioner = preconditioner
    ppe.rhs[3] = np.nan
    with pytest.raises(PressureSolveError, match="breakdown") as e:
        ppe.solve(np.zeros(ppe.nf))
    its = e.value.iterations
    if preconditioner == "deflation":
        assert ppe.deflation_fallbacks == 1
        assert "broke down" in ppe.deflation_why and "after 1 iterations" in ppe.deflation_why
        its -= 1  # the deflated CG's one iteration; what is left is Jacobi's
    assert its <= 1


def test_a_wrong_a_z_falls_back_instead_of_passing_a_wrong_answer():
    """Every residual the deflated CG tests is b − A x itself (the start's is recomputed
    by a mat-vec after the coarse correction).  An A Z inconsistent with A — here off by
    1e-6 relative, which makes the deflated CG diverge (measured: to 1e13 in 5000
    iterations) — is stopped early (``DPCG_DIVERGED``) and the solve redone with
    Jacobi-PCG from the same start, counted with its reason; the answer solves A p = b."""
    x, ppe = _ball(2, 1.0, 0.05, 3.0)
    A = ppe.matrix()
    ppe._az[5][:, 0] *= 1.0 + 1e-6  # A Z no longer quite A times Z
    p = ppe.solve(np.zeros(ppe.nf))
    assert ppe.last_preconditioner == "jacobi" and ppe.deflation_fallbacks == 1
    assert "did not converge" in ppe.deflation_why
    assert ppe.last_iterations < 500
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)


@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, False),
                                      (True, True, True)])
def test_slot_table_gives_the_slots_of_slot(periodic):
    """lut[res[i], res[j]] = slot(i, j) for every pair of cells at most R = 1 apart along
    each axis (through a periodic boundary too, with a multiple of 3 cells a period)."""
    rng = np.random.default_rng(3)
    n = np.array([6, 9, 12])  # multiples of 3: the table applies on periodic axes
    cells = np.stack([rng.integers(0, n[a], 400) for a in range(3)], 1)
    codes = cells[:, 0] | (cells[:, 1] << 21) | (cells[:, 2] << 42)
    grid = np.array([1, *n, *periodic, 1, 6, 54], dtype=np.int64)
    res, lut = slot_table(codes, grid, 3)
    assert res.shape == (400,) and lut.shape == (27, 27)
    checked = 0
    for i in range(400):
        for j in range(400):
            o = cells[j] - cells[i]
            o = np.where(periodic, (o + 1) % n - 1, o)
            if np.all(np.abs(o) <= 1):
                c = cells[i]
                assert lut[res[i], res[j]] == slot(c[0], c[1], c[2], codes[j], 1, *n,
                                                   *periodic, 3)
                checked += 1
    assert checked > 400
    grid[1 + 0], grid[4] = 7, True  # a periodic axis of 7 cells: no table
    assert slot_table(codes, grid, 3)[0].shape == (0,)
