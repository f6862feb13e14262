"""PPE operator (Eqs. 5–7): completion factor, matrix properties, manufactured solution."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from isph.neighbors import Box, build_neighbors
from isph.pressure import PPE, PressureSolveError, kappa, lattice_offsets
from isph.scenes.base import centred_lattice


def _disc(dim, R, dx, hr, move=None, **kw):
    """The PPE of a disc (ball) of radius R on a lattice; ``move(x)`` may displace its
    particles (in place) before the neighbour search."""
    x = centred_lattice(R, dx, dim)
    x = x[(x ** 2).sum(1) < R * R]
    if move is not None:
        move(x)
    n = len(x)
    h = hr * dx
    box = Box([-2 * R] * dim, [2 * R] * dim, [False] * dim, dim)
    ip, ind = build_neighbors(x, np.ones(n, bool), box, 2 * h)
    ppe = PPE(dim, dx, h, 1.0, 0.01 * h, tol=1e-12, **kw)
    ppe.assemble(x, np.zeros_like(x), np.zeros(n, np.int8), n, ip, ind, box.lengths,
                 np.zeros_like(x), 1.0)
    return x, ppe


@pytest.mark.parametrize("dim", [2, 3])
def test_kappa_is_full_lattice_row_sum(dim):
    # interior lattice particles have no deficiency: D = κ − Σ c = 0 to round-off
    x, ppe = _disc(dim, 1.0, 0.1 if dim == 2 else 0.08, 2.0)
    r = np.sqrt((x ** 2).sum(1))
    interior = r < 1.0 - 4.0 * ppe.h
    assert interior.sum() > 0
    assert np.abs(ppe.deficiency[interior]).max() < 1e-10 * abs(ppe.kappa)
    # and surface particles are deficient (couple to p_o)
    assert ppe.deficiency[r > 1.0 - ppe.dx].max() < -0.15 * abs(ppe.kappa)  # measured ≤ −0.198κ (3D)


def test_kappa_scaling():
    # κ ∝ 1/(ρ dx²) at fixed h/dx (dimensional analysis)
    k1 = kappa(2, 1.0, 3.0, 1.0, 0.03)
    k2 = kappa(2, 0.5, 1.5, 2.0, 0.015)
    assert k2 == pytest.approx(k1 * 4 / 2, rel=1e-12)
    assert len(lattice_offsets(2, 1.0, 1.0)) == 8  # r < 2h = 2: 4 at Δx, 4 at √2 Δx


@pytest.mark.parametrize("clip", [True, False])
def test_matrix_symmetric_positive_definite(clip):
    x, ppe = _disc(2, 1.0, 0.1, 2.5, clip=clip)
    A = ppe.matrix()
    assert abs(A - A.T).max() < 1e-10 * abs(A).max()
    lam = spla.eigsh(A, k=1, which="SA", return_eigenvectors=False)[0]
    assert lam > 0


def _mms_error(dim, dx, hr):
    x, ppe = _disc(dim, 1.0, dx, hr)
    ppe.rhs[:] = -1.0  # A = −L, so L(p) = ∇·(∇p/ρ) = 1
    p = ppe.solve(np.zeros(len(x)))
    pex = ((x ** 2).sum(1) - 1.0) / (2 * dim)  # p = (r² − R²)/(2d), p(R) = p_o = 0
    return np.abs(p - pex).max() / np.abs(pex).max()


def test_manufactured_poisson_disc_converges():
    """Uniform source in a disc with the κ free surface: exact p is quadratic in r.

    Measured (h/Δx = 3): error 0.268, 0.128, 0.059 at R/Δx = 10, 20, 40, i.e. first
    order — the p_o ghosts sit up to 2h outside the surface, an O(h/R) error inherent
    to the model.  The test demands order ≥ 0.9 and the R/Δx = 40 error ≤ 0.065.
    """
    e = [_mms_error(2, dx, 3.0) for dx in (0.1, 0.05, 0.025)]
    order = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all(order > 0.9), (e, order)
    assert e[-1] < 0.065, e


def test_manufactured_poisson_ball_3d():
    # measured 0.180, 0.086 at R/Δx = 10, 20 (h/Δx = 2)
    e = [_mms_error(3, dx, 2.0) for dx in (0.1, 0.05)]
    assert np.log2(e[0] / e[1]) > 0.9, e
    assert e[1] < 0.095, e


def test_solvers_agree():
    x, ppe = _disc(2, 1.0, 0.1, 2.5)
    ppe.rhs[:] = -1.0
    p_cg = ppe.solve(np.zeros(len(x)))
    for solver, pre in [("scipy-cg", "jacobi"), ("scipy-bicgstab", "jacobi"), ("scipy-cg", "amg")]:
        ppe.solver, ppe.preconditioner = solver, pre
        p = ppe.solve(np.zeros(len(x)))
        assert np.abs(p - p_cg).max() < 1e-8 * np.abs(p_cg).max()


def test_failed_solve_raises_with_residual():
    x, ppe = _disc(2, 1.0, 0.1, 2.5)
    ppe.rhs[:] = -1.0
    ppe.maxiter = 2
    with pytest.raises(PressureSolveError, match="residual") as ei:
        ppe.solve(np.zeros(len(x)))
    assert ei.value.residual > ppe.tol and ei.value.iterations == 2


@pytest.mark.parametrize("dim, dx", [(2, 0.02), (3, 0.1)])
def test_aux_amg_solves_the_same_system_in_fewer_iterations(dim, dx):
    """CG preconditioned by AMG on the nearest-neighbour matrix (numerics.preconditioner:
    amg) converges to the Jacobi-PCG solution of the *full* matrix.  On a disc of 7,860
    particles (h/Δx = 3) it needs 3× fewer iterations (measured 80 → 26); in 3D the
    Jacobi count is small already and AMG does not pay at this size (a ball of 4,224:
    16 → 25), so there only the solution is checked."""
    x, ppe = _disc(dim, 1.0, dx, 3.0)
    ppe.tol = 1e-10
    ppe.rhs[:] = -1.0 + 0.5 * x[:, 0]
    p_j = ppe.solve(np.zeros(len(x)))
    it_j = ppe.last_iterations
    ppe.preconditioner = "amg"
    p_a = ppe.solve(np.zeros(len(x)))
    it_a = ppe.last_iterations
    assert np.array_equal(ppe.solve(np.zeros(len(x))), p_a)  # deterministic (resume)
    A = ppe.matrix()
    assert np.linalg.norm(ppe.rhs - A @ p_a) < 1e-10 * np.linalg.norm(ppe.rhs)
    assert np.abs(p_a - p_j).max() < 1e-7 * np.abs(p_j).max()
    if dim == 2:
        assert it_a < 0.4 * it_j, (it_a, it_j)
    P = ppe.aux_matrix()  # same boundary part, same off-diagonal total, ≤ 2·9 / 2·27 a row
    assert abs(P.sum() - A.sum()) < 1e-9 * abs(A.diagonal().sum())
    assert P.nnz / P.shape[0] < (10 if dim == 2 else 28)


def _reassemble(ppe, x):
    """Assemble the disc's PPE again (the deflated solve needs its assembly's A Z)."""
    n = len(x)
    box = Box([-2.0] * x.shape[1], [2.0] * x.shape[1], [False] * x.shape[1], x.shape[1])
    ip, ind = build_neighbors(x, np.ones(n, bool), box, 2 * ppe.h)
    rhs = ppe.rhs.copy()
    ppe.assemble(x, np.zeros_like(x), np.zeros(n, np.int8), n, ip, ind, box.lengths,
                 np.zeros_like(x), 1.0)
    ppe.rhs[:] = rhs


def test_auto_switches_to_deflation_after_a_slow_jacobi_solve(monkeypatch):
    """numerics.preconditioner auto: Jacobi while its solves need at most
    AUTO_SWITCH_ITERATIONS[dim] iterations, the deflated solve from the assembly after
    one that needed more, with the same solution.  The disc's Jacobi solve needs 80
    iterations (measured); the threshold is set at and just below that."""
    from isph import pressure
    x, ppe = _disc(2, 1.0, 0.02, 3.0, preconditioner="auto")
    ppe.tol = 1e-10
    ppe.rhs[:] = -1.0 + 0.5 * x[:, 0]
    monkeypatch.setitem(pressure.AUTO_SWITCH_ITERATIONS, 2, 10_000)  # first: Jacobi's count
    p_j = ppe.solve(np.zeros(len(x)))
    it_j = ppe.last_iterations
    assert not ppe.use_deflation
    monkeypatch.setitem(pressure.AUTO_SWITCH_ITERATIONS, 2, it_j)
    assert np.array_equal(ppe.solve(np.zeros(len(x))), p_j)
    assert ppe.last_preconditioner == "jacobi" and not ppe.use_deflation  # not more: stays
    monkeypatch.setitem(pressure.AUTO_SWITCH_ITERATIONS, 2, it_j - 1)
    assert np.array_equal(ppe.solve(np.zeros(len(x))), p_j)  # this solve: still Jacobi
    assert ppe.use_deflation and not ppe.use_amg
    _reassemble(ppe, x)
    p_d = ppe.solve(np.zeros(len(x)))
    assert ppe.last_preconditioner == "deflation" and ppe.last_iterations < 0.4 * it_j
    assert np.abs(p_d - p_j).max() < 1e-7 * np.abs(p_j).max()


def test_auto_falls_back_to_amg_when_jacobi_runs_out():
    """auto: a Jacobi solve that hits ppe_maxiter is redone with AMG from the same start
    (iterations add up); jacobi alone raises."""
    x, ppe = _disc(2, 1.0, 0.02, 3.0, preconditioner="jacobi")
    ppe.tol, ppe.maxiter = 1e-10, 40
    ppe.rhs[:] = -1.0
    with pytest.raises(PressureSolveError):
        ppe.solve(np.zeros(len(x)))
    ppe.preconditioner = "auto"
    p = ppe.solve(np.zeros(len(x)))
    assert ppe.use_amg and ppe.last_preconditioner == "amg"
    assert 40 < ppe.last_iterations < 80 and ppe.last_residual < 1e-10
    A = ppe.matrix()
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)


def test_auto_stays_jacobi_without_a_free_surface():
    x, ppe = _disc(2, 1.0, 0.05, 3.0, preconditioner="auto", mode="none")
    assert not ppe._auto_can_switch()


def test_aux_amg_failure_raises():
    x, ppe = _disc(2, 1.0, 0.05, 3.0, preconditioner="amg")
    ppe.rhs[:] = -1.0
    ppe.maxiter = 2
    with pytest.raises(PressureSolveError, match="residual"):
        ppe.solve(np.zeros(len(x)))


@pytest.mark.parametrize("over, match", [
    ({"numerics.preconditioner": "none"}, "numerics.preconditioner"),
    ({"numerics.preconditioner": "amg", "numerics.free_surface": "none"}, "numerics.preconditioner"),
])
def test_preconditioner_combinations_rejected(over, match):
    from isph import config
    with pytest.raises(config.ConfigError, match=match):
        config.resolve({"scene": "elliptical_drop"}, over)


def test_aux_matrix_stays_definite_where_no_near_neighbour_is_kept(monkeypatch):
    """A particle with no neighbour inside AUX_RADIUS and no free-surface part (a meniscus
    particle in a wall's standoff gap) gave the auxiliary matrix a zero row: P singular, the
    V-cycle indefinite, CG breakdown (capillary rise, Δx 0.0625 mm, t = 0.0104 s).  With
    AUX_RADIUS below the spacing every row is such a row: P must still be positive
    definite (its diagonal at least half the row's full coupling) and the AMG-CG solve
    must converge to the Jacobi solution."""
    from isph import pressure
    x, ppe = _disc(2, 1.0, 0.05, 3.0, preconditioner="amg")
    ppe.tol = 1e-10
    ppe.rhs[:] = -1.0 + 0.5 * x[:, 0]
    monkeypatch.setattr(pressure, "AUX_RADIUS", 0.5)
    P = ppe.aux_matrix()
    assert P.nnz == P.shape[0]  # nothing kept: diagonal only
    A = ppe.matrix()
    full = np.asarray(A.sum(axis=1)).ravel() - A.diagonal()  # Σ_b A_ab (negative)
    assert np.all(P.diagonal() >= 0.5 * np.abs(full) - 1e-12 * A.diagonal())
    assert P.diagonal().min() > 0
    p = ppe.solve(np.zeros(len(x)))
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)


def test_density_relaxation_pushes_out_only_an_overfull_kernel():
    """numerics.density_relaxation α: a disc packed at 0.95 Δx (kernel fill in its bulk
    ≈ 1/0.95² = 1.108) gains α (φ − 1)/Δt² in the source of exactly its overfull rows,
    φ the kernel sum computed here directly; the rows near the free surface, where the
    kernel is cut (φ ≤ 1), keep the divergence-free source."""
    from isph import kernels
    dim, dx, hr, R, dt = 2, 0.1, 3.0, 1.6, 0.01
    h = hr * dx
    x = centred_lattice(R, dx, dim)
    x = x[(x ** 2).sum(1) < R * R]
    x *= 0.95
    inner = (x ** 2).sum(1) < (0.95 * R - 2 * h) ** 2     # full kernel support
    n = len(x)
    box = Box([-2 * R] * dim, [2 * R] * dim, [False] * dim, dim)
    ip, ind = build_neighbors(x, np.ones(n, bool), box, 2 * h)
    rng = np.random.default_rng(3)
    vel = 0.01 * rng.standard_normal(x.shape)
    b = {}
    for a in (0.0, 0.1):
        ppe = PPE(dim, dx, h, 1.0, 0.01 * h, density_relaxation=a)
        ppe.assemble(x, vel, np.zeros(n, np.int8), n, ip, ind, box.lengths,
                     np.zeros_like(x), dt)
        b[a] = ppe.rhs.copy()
    r = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    w = np.vectorize(lambda q: kernels.w(q, h, dim))(r)
    phi = dx ** dim * w.sum(1) / ppe.ksum_full
    expected = 0.1 * np.maximum(phi - 1.0, 0.0) / dt ** 2
    assert np.allclose(b[0.1] - b[0.0], expected, rtol=1e-10, atol=1e-9)
    assert phi[inner].min() > 1.05 and (b[0.1] - b[0.0])[inner].min() > 0
    surface = (x ** 2).sum(1) > (0.95 * R - 0.5 * h) ** 2
    assert phi[surface].max() < 1.0 and np.all(b[0.1][surface] == b[0.0][surface])
    assert ppe.fill_max == pytest.approx(phi.max())
    with pytest.raises(ValueError, match="density_relaxation"):
        PPE(dim, dx, h, 1.0, 0.01 * h, density_relaxation=-0.1)


def test_aux_matrix_anchors_a_pair_coupled_only_to_itself(monkeypatch):
    """A merged particle pair whose two rows keep only each other within AUX_RADIUS and
    have no free-surface part (overfull kernels: no p_o coupling) made the auxiliary
    matrix singular — a zero-row-sum 2×2 block — and the AMG-CG solve stalled (capillary
    rise at the paper's Δx: residual 3e-3 after 5000 iterations, Jacobi 118).  Here an
    interior particle is moved to 0.2 Δx from its neighbour and AUX_RADIUS set to 0.5 Δx,
    so that this pair is P's only kept coupling: P must be positive definite and AMG must
    converge to the Jacobi solution."""
    from isph import pressure
    dx = 0.05
    pair = []

    def move(x):
        i = int(np.argmin((x ** 2).sum(1)))
        j = int(np.argmin(((x - x[i] - [dx, 0.0]) ** 2).sum(1)))
        x[j] = x[i] + [0.2 * dx, 0.0]
        pair.extend((i, j))
    x, ppe = _disc(2, 1.0, dx, 3.0, move=move, preconditioner="amg")
    i, j = pair
    n = len(x)
    ppe.tol = 1e-10
    ppe.rhs[:] = -1.0 + 0.5 * x[:, 0]
    D = np.asarray(ppe.matrix().sum(1)).ravel()  # each row's free-surface (p_o) part
    assert abs(D[i]) < 1e-9 * ppe.diag[i] and abs(D[j]) < 1e-9 * ppe.diag[j]  # no p_o part
    monkeypatch.setattr(pressure, "AUX_RADIUS", 0.5)
    P = ppe.aux_matrix()
    assert ppe.aux_loose_rows == 2
    assert np.linalg.eigvalsh(P.toarray()).min() > 1e-6 * P.diagonal().max()
    p = ppe.solve(np.zeros(n))
    A = ppe.matrix()
    assert np.linalg.norm(ppe.rhs - A @ p) < 1e-10 * np.linalg.norm(ppe.rhs)
    ppe.preconditioner = "jacobi"
    p_j = ppe.solve(np.zeros(n))
    assert np.abs(p - p_j).max() < 1e-7 * np.abs(p_j).max()


@pytest.mark.parametrize("dim, dx", [(2, 0.05), (3, 0.1)])
def test_float32_matrix_solves_to_its_rounding(dim, dx):
    """PPE(matrix_dtype="float32") (benchmarks/ppe_float32.py; not an engine option)
    stores the off-diagonal coefficients rounded to 2⁻²⁴ ≈ 6e-8 relative: the disc's
    pressure differs from the float64 matrix's (so the storage is really float32) by no
    more than 16× that rounding (measured: 7.4e-8 in 2D, 8.6e-8 in 3D), in the same
    number of iterations."""
    x, a = _disc(dim, 1.0, dx, 3.0)
    x, b = _disc(dim, 1.0, dx, 3.0, matrix_dtype="float32")
    assert a.hcoef.dtype == np.float64 and b.hcoef.dtype == np.float32
    a.rhs[:] = -1.0
    b.rhs[:] = -1.0
    p64, p32 = a.solve(np.zeros(len(x))), b.solve(np.zeros(len(x)))
    diff = np.abs(p32 - p64).max() / np.abs(p64).max()
    assert 1e-10 < diff < 1e-6
    assert abs(a.last_iterations - b.last_iterations) <= 1

