"""isph.measure.fluctuation: Ê′ of paper Eq. 28 on synthetic velocity fields."""
import numpy as np
import pytest
from scipy import integrate

from isph.measure.fluctuation import fluctuation_energy, smoothed_velocity, wendland_c2

RHO = 1000.0


def square_lattice(n, dx, dim):
    g = (np.arange(n) + 0.5) * dx
    return np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)


@pytest.mark.parametrize("dim", [2, 3])
def test_wendland_normalised_nonnegative_compact(dim):
    h = 0.37
    shell = (lambda r: 2 * np.pi * r) if dim == 2 else (lambda r: 4 * np.pi * r * r)
    total, _ = integrate.quad(lambda r: shell(r) * wendland_c2(r, h, dim), 0, 2 * h)
    assert total == pytest.approx(1.0, rel=1e-10)
    r = np.linspace(0, 3 * h, 301)
    w = wendland_c2(r, h, dim)
    assert np.all(w >= 0) and np.all(w[r >= 2 * h] == 0) and np.all(np.diff(w) <= 0)
    # value at the origin: α_d (q = 0)
    alpha = 7 / (4 * np.pi * h**2) if dim == 2 else 21 / (16 * np.pi * h**3)
    assert wendland_c2(0.0, h, dim) == pytest.approx(alpha)


@pytest.mark.parametrize("dim", [2, 3])
def test_wendland_matches_the_engine_kernel(dim):
    """The post-processing copy must be the engine's kernel (isph.kernels, numba)."""
    pytest.importorskip("numba")
    from isph.kernels import kernel
    r = np.linspace(0, 2.2, 45)
    np.testing.assert_allclose(wendland_c2(r, 1.1, dim), kernel(r, 1.1, dim), rtol=1e-13, atol=0)


def naive_smoothed(x, v, vol, h, dim, L):
    """Readable O(N²) reference with minimum-image periodicity of box L (all axes)."""
    ubar = np.zeros_like(v)
    for a in range(len(x)):
        d = x - x[a]
        d -= L * np.round(d / L)
        r = np.linalg.norm(d, axis=1)
        ubar[a] = np.sum((wendland_c2(r, h, dim) * vol)[:, None] * v, axis=0)
    return ubar


@pytest.mark.parametrize("dim", [2, 3])
def test_smoothed_velocity_matches_brute_force(dim):
    rng = np.random.default_rng(dim)
    L, n = 1.0, 300 if dim == 2 else 400
    x = rng.random((n, dim)) * L
    v = rng.standard_normal((n, dim))
    dx = L / n ** (1 / dim)
    h = 1.3 * dx
    ubar = smoothed_velocity(x, v, RHO * dx**dim, RHO, h, dim, box=L)
    np.testing.assert_allclose(ubar, naive_smoothed(x, v, dx**dim, h, dim, L), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("dim,hr", [(2, 1.25), (2, 3.75), (3, 2.0)])
def test_uniform_translation_gives_zero(dim, hr):
    """u = const: ū_a = u Σ_b W_ab V_b = u (1 + ε_lattice); Ê′ = ε²/(1+ε)², tiny.

    Periodic box: every particle is interior.  Without periodicity the free-surface
    particles miss neighbours (Eq. 28 has no Shepard correction) and Ê′ is not small;
    restricting the sums to particles > 2h from the boundary, or Shepard-normalising,
    brings it back to ≈ 0.
    """
    dx, n = 0.01, (24 if dim == 2 else 12)
    x = square_lattice(n, dx, dim)
    v = np.tile(np.array([0.3, -0.2, 0.1][:dim]), (len(x), 1))
    h = hr * dx
    m = RHO * dx**dim
    periodic = fluctuation_energy(x, v, m, RHO, h, dim, box=n * dx)
    assert periodic < 1e-3
    open_e = fluctuation_energy(x, v, m, RHO, h, dim)
    assert open_e > 1e-3 and open_e > 10 * periodic
    inner = np.all((x > 2 * h) & (x < n * dx - 2 * h), axis=1)
    assert inner.any()
    assert fluctuation_energy(x, v, m, RHO, h, dim, mask=inner) < 1e-3
    assert fluctuation_energy(x, v, m, RHO, h, dim, shepard=True) < 1e-20


@pytest.mark.parametrize("hr", [2.0, 3.75])
def test_random_velocity_field_gives_large_value(hr):
    """i.i.d. zero-mean velocities on a periodic lattice.  With w_b = W_0b V (lattice
    weights about one particle), E[Σ|u − ū|²]/E[Σ|ū|²] = Σ_b (δ_0b − w_b)² / Σ_b w_b²
    (the same for every particle).  Measured within 10 % (sampling: 1600 particles)."""
    dx, n, dim = 0.01, 40, 2
    h = hr * dx
    x = square_lattice(n, dx, dim)
    rng = np.random.default_rng(11)
    v = rng.uniform(-1.0, 1.0, x.shape)
    E = fluctuation_energy(x, v, RHO * dx * dx, RHO, h, dim, box=n * dx)
    # expectation from the lattice weights, computed by brute force about particle 0
    d = x - x[0]
    d -= n * dx * np.round(d / (n * dx))
    w = wendland_c2(np.linalg.norm(d, axis=1), h, dim) * dx * dx
    delta = np.zeros_like(w)
    delta[0] = 1.0
    expected = np.sum((delta - w) ** 2) / np.sum(w**2)
    assert expected > 5
    assert E == pytest.approx(expected, rel=0.1)
    # more neighbours → smoother mean flow → larger Ê′ (paper Fig. 5 trend)
    assert E > 5


def test_partially_periodic_box():
    """Periodic in x only (box entry 0 = open): rows away from the top/bottom are interior."""
    dx, n = 0.01, 24
    x = square_lattice(n, dx, 2)
    v = np.tile([1.0, 0.0], (len(x), 1))
    h = 2 * dx
    mid = (x[:, 1] > 2 * h) & (x[:, 1] < n * dx - 2 * h)
    e = fluctuation_energy(x, v, RHO * dx * dx, RHO, h, 2, box=[n * dx, 0.0], mask=mid)
    assert e < 1e-4
    assert fluctuation_energy(x, v, RHO * dx * dx, RHO, h, 2, box=[n * dx, 0.0]) > 1e-3


def test_bad_input_names_the_argument():
    dx = 0.01
    x = square_lattice(10, dx, 2)
    v = np.ones_like(x)
    m = RHO * dx * dx
    with pytest.raises(ValueError, match="v"):
        fluctuation_energy(x, v[:-1], m, RHO, 2 * dx, 2)
    with pytest.raises(ValueError, match="x"):
        fluctuation_energy(np.where(x > 0.05, np.nan, x), v, m, RHO, 2 * dx, 2)
    with pytest.raises(ValueError, match="h"):
        fluctuation_energy(x, v, m, RHO, -dx, 2)
    with pytest.raises(ValueError, match="dim"):
        fluctuation_energy(x, v, m, RHO, 2 * dx, 3)
    with pytest.raises(ValueError, match="rho"):
        fluctuation_energy(x, v, m, np.full(5, RHO), 2 * dx, 2)
    with pytest.raises(ValueError, match="m"):
        fluctuation_energy(x, v, 0.0, RHO, 2 * dx, 2)
    with pytest.raises(ValueError, match="box"):
        fluctuation_energy(x, v, m, RHO, 2 * dx, 2, box=[0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="box"):
        fluctuation_energy(x, v, m, RHO, 4 * dx, 2, box=0.1)   # smaller than 4h
    with pytest.raises(ValueError, match="mean-flow"):
        fluctuation_energy(x, np.zeros_like(x), m, RHO, 2 * dx, 2)
    with pytest.raises(ValueError, match="mask"):
        fluctuation_energy(x, v, m, RHO, 2 * dx, 2, mask=np.ones(3, bool))
