"""The compiled AMG V-cycle (isph/amg.py) and the PPE's kept AMG hierarchy."""
import numpy as np
import pytest

pyamg = pytest.importorskip("pyamg")

from isph import pressure  # noqa: E402
from isph.amg import VCycle  # noqa: E402
from test_pressure import _disc  # noqa: E402  (tests/ is on sys.path under pytest)


def _disc_ppe(dim=2, dx=0.02, jitter=0.0, seed=0, **kw):
    """The AMG PPE of a disc (ball) of radius 1 (tests/test_pressure.py's ``_disc``,
    h/Δx 3), optionally jittered by ``jitter`` Δx, with a right-hand side set."""
    def move(x):
        x += jitter * dx * np.random.default_rng(seed).uniform(-1, 1, x.shape)
    x, ppe = _disc(dim, 1.0, dx, 3.0, move=move if jitter else None,
                   preconditioner="amg", **kw)
    ppe.tol = 1e-10
    ppe.rhs[:] = -1.0 + 0.5 * x[:, 0]
    return x, ppe


def _hierarchy(P):
    return pyamg.smoothed_aggregation_solver(P, symmetry="symmetric",
                                             smooth=("jacobi", {"weighting": "local"}))


@pytest.mark.parametrize("dim, dx", [(2, 0.02), (3, 0.1)])
def test_vcycle_is_pyamgs_cycle(dim, dx):
    """VCycle applies pyamg's own V-cycle (symmetric Gauss–Seidel smoothing, pinv coarse
    solve) to rounding: same hierarchy, same operations, other summation order only in
    the coarse dense product."""
    _, ppe = _disc_ppe(dim, dx)
    ml = _hierarchy(ppe.aux_matrix())
    assert len(ml.levels) >= 2
    M = ml.aspreconditioner(cycle="V")
    V = VCycle(ml)
    rng = np.random.default_rng(1)
    for _ in range(3):
        r = rng.standard_normal(ppe.nf)
        z_ref, z = M @ r, V(r)
        assert np.abs(z - z_ref).max() < 1e-12 * np.abs(z_ref).max()
    out = np.empty(ppe.nf)
    assert V(r, out) is out and np.array_equal(out, V(r))  # in place, deterministic
    with pytest.raises(ValueError, match="shape"):
        V(np.ones(ppe.nf + 1))


def test_vcycle_is_symmetric_positive_definite():
    """CG needs a symmetric positive-definite preconditioner: u·Mv = v·Mu and v·Mv > 0."""
    _, ppe = _disc_ppe()
    V = VCycle(_hierarchy(ppe.aux_matrix()))
    rng = np.random.default_rng(2)
    u, v = rng.standard_normal((2, ppe.nf))
    a, b = u @ V(v), v @ V(u)
    assert abs(a - b) < 1e-11 * (abs(a) + abs(b))
    assert v @ V(v) > 0 and u @ V(u) > 0


def test_kept_hierarchy_serves_a_moved_configuration(monkeypatch):
    """A hierarchy built for one particle configuration preconditions the next one: the
    solve converges to the same tolerance (CG on the *current* matrix), needs at most a
    few more iterations than a fresh hierarchy, and no setup is done.  After
    AMG_REUSE_SOLVES solves, after reset_preconditioner() and when the particle count
    changes a fresh one is built."""
    monkeypatch.setattr(pressure, "AMG_REUSE_SOLVES", 3)
    x0, ppe = _disc_ppe()
    ppe.solve(np.zeros(ppe.nf))
    assert ppe.amg_setups == 1
    kept = ppe._vcycle
    _, moved = _disc_ppe(jitter=0.1)          # the same particles, moved by ≤ 0.1 Δx
    fresh_it = (moved.solve(np.zeros(moved.nf)), moved.last_iterations)[1]
    for k in ("diag", "hptr", "iarr", "ibase", "hcoef", "rhs"):  # same PPE object, new matrix
        setattr(ppe, k, getattr(moved, k))
    p = ppe.solve(np.zeros(ppe.nf))
    assert ppe._vcycle is kept and ppe.amg_setups == 1
    A = moved.matrix()
    assert np.linalg.norm(moved.rhs - A @ p) < 1e-10 * np.linalg.norm(moved.rhs)
    assert ppe.last_iterations <= fresh_it + 3, (fresh_it, ppe.last_iterations)
    ppe.solve(np.zeros(ppe.nf))                # third solve on this hierarchy
    assert ppe.amg_setups == 1
    ppe.solve(np.zeros(ppe.nf))                # fourth: rebuilt (AMG_REUSE_SOLVES = 3)
    assert ppe.amg_setups == 2 and ppe._vcycle is not kept
    ppe.reset_preconditioner()
    ppe.solve(np.zeros(ppe.nf))
    assert ppe.amg_setups == 3
    _, other = _disc_ppe(dx=0.025)             # another particle count
    other._vcycle = ppe._vcycle
    other.solve(np.zeros(other.nf))
    assert other._vcycle is not ppe._vcycle and other.amg_setups == 1


def test_a_poor_kept_hierarchy_is_replaced_not_trusted():
    """A kept hierarchy that fails to bring a solve below the tolerance within
    ppe_maxiter (here: one of an unrelated matrix, a 1D Laplacian) is replaced by a fresh
    one and the solve continued; the iterations add up and the answer is converged."""
    import scipy.sparse as sp
    _, ppe = _disc_ppe()
    ppe.solve(np.zeros(ppe.nf))
    fresh_it = ppe.last_iterations
    n = ppe.nf
    lap = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    ppe._vcycle = VCycle(_hierarchy(lap))
    ppe._vcycle_age = 1
    ppe.maxiter = fresh_it + 2
    p = ppe.solve(np.zeros(n))
    assert ppe.amg_setups == 2
    assert ppe.last_iterations > fresh_it + 2 and ppe.last_residual < ppe.tol
    A = ppe.matrix()
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)


def test_growing_iterations_trigger_a_rebuild():
    """A kept hierarchy whose solve needs more than AMG_REBUILD_GROWTH × its first
    solve's iterations (+ 2) is rebuilt before the next solve."""
    _, ppe = _disc_ppe()
    ppe.solve(np.zeros(ppe.nf))
    ppe._vcycle_it0 = 1                       # as if its first solve had needed 1
    ppe.solve(np.zeros(ppe.nf) + 1.0)         # needs more than 1.25 · 1 + 2: dropped
    assert ppe.amg_setups == 1 and ppe._vcycle is None
    ppe.solve(np.zeros(ppe.nf))
    assert ppe.amg_setups == 2 and ppe._vcycle is not None


def test_a_one_level_hierarchy_uses_pyamgs_direct_solve():
    """A matrix below pyamg's coarse size gives a one-level "hierarchy": no V-cycle to
    compile, pyamg's direct coarse solve preconditions (CG then converges at once)."""
    _, ppe = _disc_ppe(dx=0.7)
    assert ppe.nf <= 10
    p = ppe.solve(np.zeros(ppe.nf))
    assert isinstance(ppe._vcycle, pressure._PyamgCycle) and ppe.last_iterations <= 2
    A = ppe.matrix()
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)
