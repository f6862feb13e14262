"""Rigid bodies: mass properties, kick–drift–kick motion, force reduction, generators."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from isph import rigid
from isph.rigid import (RigidBodies, angular_momentum, count_full_shell, drift,
                        kinetic_energy, kick, particle_mass_properties, particle_state,
                        solid_sphere, sphere_shell_lattice, sum_forces)


# ----------------------------------------------------------------------------- helpers
def asymmetric_body(seed=1):
    """A lopsided 3D cloud of point masses (no symmetry, distinct principal moments)."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(12, 3)) * [1.0, 2.0, 0.5] + [0.3, -0.2, 1.0]
    m = rng.uniform(0.5, 2.0, size=12)
    return x, m


def kdk(bodies, force, torque, dt, nsteps):
    for _ in range(nsteps):
        kick(bodies, force, torque, 0.5 * dt)
        drift(bodies, dt)
        kick(bodies, force, torque, 0.5 * dt)


def naive_sum_forces(com, body_of, f, x):
    """Readable reference for Eq. (2)."""
    nb, d = com.shape
    F = np.zeros((nb, d))
    T = np.zeros((nb, 3))
    for p in range(len(f)):
        b = body_of[p]
        F[b] += f[p]
        r3 = np.zeros(3)
        f3 = np.zeros(3)
        r3[:d] = x[p] - com[b]
        f3[:d] = f[p]
        T[b] += np.cross(r3, f3)
    return F, T


def world_inertia(bodies):
    R = rigid.rotation_matrices(bodies.q)
    return np.einsum("bij,bjk,blk->bil", R, bodies.inertia_body, R)


# ----------------------------------------------------------------------------- mass properties
def test_solid_sphere_exact():
    m, I = solid_sphere(2.0, 3.0, 3)
    assert m == pytest.approx(4 / 3 * math.pi * 8 * 3, rel=1e-15)
    assert I == pytest.approx(0.4 * m * 4, rel=1e-15)
    m, I = solid_sphere(2.0, 3.0, 2)
    assert m == pytest.approx(math.pi * 4 * 3, rel=1e-15)
    assert I == pytest.approx(0.5 * m * 4, rel=1e-15)


@pytest.mark.parametrize("dim,n", [(2, 8), (2, 16), (2, 32), (3, 8), (3, 16)])
def test_lattice_ball_inertia_approaches_solid(dim, n):
    """I/(M R²) of a lattice-filled ball → 2/5 (3D), 1/2 (2D); error measured ≲ 0.2 dx/R,
    bound 0.3 dx/R (staircase surface)."""
    R = 1.0
    dx = R / n
    x = sphere_shell_lattice(np.zeros(dim), R, dx, R, dim)
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), dx ** dim)
    ratio = b.inertia_body[0, 2, 2] / (b.mass[0] * R * R)
    exact = 0.4 if dim == 3 else 0.5
    assert abs(ratio / exact - 1) < 0.3 * dx / R
    assert np.abs(b.com).max() < 1e-12                  # symmetric lattice
    if dim == 3:                                        # cubic symmetry: isotropic
        assert np.all(b.q == [1.0, 0.0, 0.0, 0.0])


def test_from_particles_principal_frame_reproduces_world_tensor():
    x, m = asymmetric_body()
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), m)
    M, I, c = particle_mass_properties(x, np.zeros(len(x), dtype=int), m)
    assert b.mass[0] == pytest.approx(m.sum(), rel=1e-14)
    np.testing.assert_allclose(b.com[0], (m[:, None] * x).sum(0) / m.sum(), rtol=1e-14)
    np.testing.assert_allclose(world_inertia(b)[0], I[0], rtol=0, atol=1e-12 * np.trace(I[0]))
    xs, vs = particle_state(b)
    np.testing.assert_allclose(xs, x, rtol=0, atol=1e-13)
    assert np.all(vs == 0)


def test_analytic_override_for_cap():
    """A sphere modelled by a cap of particles carries the full ball's mass and inertia."""
    R, rho = 25e-6, 2500.0
    x = sphere_shell_lattice([1e-4, 0, 0], R, 0.75e-6, 4.5e-6, 3, cap_axis=[1, 0, 0],
                             cap_half_angle_deg=40)
    M, I = solid_sphere(R, rho, 3)
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), 1.0, mass=[M], inertia=[I],
                                   com=[[1e-4, 0, 0]], radius=[R])
    assert b.mass[0] == M and np.all(np.diag(b.inertia_body[0]) == I)
    assert np.all(b.com[0] == [1e-4, 0, 0]) and np.all(b.q[0] == [1, 0, 0, 0])
    np.testing.assert_allclose(particle_state(b)[0], x, rtol=0, atol=1e-20)


def test_two_bodies_and_non_body_particles():
    x = np.array([[0.0, 0.0], [5.0, 5.0], [1.0, 0.0], [-1.0, 0.0], [10.0, 0.0], [12.0, 0.0]])
    bid = np.array([0, -1, 0, 0, 1, 1])
    b = RigidBodies.from_particles(x, bid, 2.0)
    assert b.nb == 2 and b.dim == 2
    np.testing.assert_array_equal(b.pid, [0, 2, 3, 4, 5])
    np.testing.assert_array_equal(b.body_ptr, [0, 3, 5])
    np.testing.assert_allclose(b.com, [[0, 0], [11, 0]])
    np.testing.assert_allclose(b.inertia_body[:, 2, 2], [4.0, 4.0])


# ----------------------------------------------------------------------------- motion
def test_free_rotation_conserves_L_and_energy():
    """Torque-free asymmetric top, 4000 steps of ω Δt ≈ 0.004: world L to round-off
    (1e-11 relative; measured 2e-12), kinetic energy to 3e-7 (measured 6e-8: the bounded
    O(Δt²) error of the splitting)."""
    x, m = asymmetric_body()
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), m)
    b.omega[0] = [0.3, 1.5, -0.7]
    b.v[0] = [0.1, 0.0, -0.2]
    L0 = angular_momentum(b)[0]
    E0 = kinetic_energy(b)[0]
    z = np.zeros((1, 3))
    dt = 2e-3
    errE = 0.0
    for _ in range(40):
        kdk(b, z, z, dt, 100)
        errE = max(errE, abs(kinetic_energy(b)[0] / E0 - 1))
        Lw = world_inertia(b)[0] @ b.omega[0] + b.mass[0] * np.cross(b.com[0], b.v[0])
        assert np.linalg.norm(Lw - L0) < 1e-11 * np.linalg.norm(L0)
    assert errE < 3e-7
    assert abs(np.linalg.norm(b.q[0]) - 1) < 1e-14


def _euler_reference(Ib, q0, w0, T):
    """Free rigid body: ω̇_b = I⁻¹(−ω_b × I ω_b), q̇ = ½ q ⊗ (0, ω_b), tight RK45."""
    def rhs(t, y):
        q, wb = y[:4], y[4:]
        dw = -np.cross(wb, Ib * wb) / Ib
        w, vx, vy, vz = q
        ox, oy, oz = wb
        dq = 0.5 * np.array([-vx * ox - vy * oy - vz * oz,
                             w * ox + vy * oz - vz * oy,
                             w * oy - vx * oz + vz * ox,
                             w * oz + vx * oy - vy * ox])
        return np.concatenate([dq, dw])
    sol = solve_ivp(rhs, (0, T), np.concatenate([q0, w0]), rtol=1e-12, atol=1e-12,
                    method="DOP853")
    q = sol.y[:4, -1] / np.linalg.norm(sol.y[:4, -1])
    R = rigid.rotation_matrices(q[None])[0]
    return q, R @ sol.y[4:, -1]


def test_free_rotation_matches_euler_equations():
    """Against a tight ODE solution of Euler's equations (with the gyroscopic term):
    second order (error ÷4 when Δt ÷2), at Δt = 2e-3, T = 4 measured 6e-7, bound 5e-6."""
    x, m = asymmetric_body(3)
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), m)
    b.omega[0] = [0.4, 1.2, -0.9]
    R0 = rigid.rotation_matrices(b.q)[0]
    wb0 = R0.T @ b.omega[0]
    z = np.zeros((1, 3))
    dt, n = 2e-3, 2000
    q_ref, w_ref = _euler_reference(np.diag(b.inertia_body[0]).copy(), b.q[0].copy(), wb0, n * dt)
    kdk(b, z, z, dt, n)
    err_w = np.linalg.norm(b.omega[0] - w_ref) / np.linalg.norm(w_ref)
    err_R = np.abs(rigid.rotation_matrices(b.q)[0] - rigid.rotation_matrices(q_ref[None])[0]).max()
    assert err_w < 5e-6 and err_R < 5e-6
    # the gyroscopic term acts: ω is far from constant
    assert np.linalg.norm(b.omega[0] - R0 @ wb0) > 0.5


@pytest.mark.parametrize("dim", [2, 3])
def test_constant_force_follows_parabola(dim):
    """KDK is exact for constant acceleration: com = c0 + v0 t + ½ a t²."""
    x = sphere_shell_lattice(np.ones(dim), 1.0, 0.25, 1.0, dim)
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), 0.5)
    v0 = np.arange(1.0, dim + 1)
    b.v[0] = v0
    F = np.array([[3.0, -2.0, 1.0][:dim]])
    a = F[0] / b.mass[0]
    c0 = b.com[0].copy()
    dt, n = 1e-3, 500
    kdk(b, F, np.zeros((1, 3)), dt, n)
    t = n * dt
    np.testing.assert_allclose(b.com[0], c0 + v0 * t + 0.5 * a * t * t, rtol=1e-12)
    np.testing.assert_allclose(b.v[0], v0 + a * t, rtol=1e-12)


def test_constant_torque_2d_exact():
    """2D: θ(t) = ½ (T/I) t², ω = (T/I) t, exactly (KDK, constant torque)."""
    x = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -2.0]])
    b = RigidBodies.from_particles(x, np.zeros(4, dtype=int), 1.0)
    T = np.array([[0.0, 0.0, 0.7]])
    alpha = 0.7 / b.inertia_body[0, 2, 2]
    dt, n = 1e-2, 300
    kdk(b, np.zeros((1, 2)), T, dt, n)
    t = n * dt
    theta = 2 * math.atan2(b.q[0, 3], b.q[0, 0])
    assert b.omega[0, 2] == pytest.approx(alpha * t, rel=1e-12)
    ref = (0.5 * alpha * t * t + math.pi) % (2 * math.pi) - math.pi
    assert theta == pytest.approx(ref, abs=1e-10)
    xs, _ = particle_state(b)
    assert np.all(b.q[0, 1:3] == 0)
    c, s = math.cos(theta), math.sin(theta)
    np.testing.assert_allclose(xs, x @ np.array([[c, s], [-s, c]]), atol=1e-12)


def test_particle_state_is_rigid_motion():
    x, m = asymmetric_body(5)
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), m)
    b.omega[0] = [0.5, -0.2, 0.9]
    b.v[0] = [1.0, 2.0, 3.0]
    x0, v0 = particle_state(b)
    dt = 1e-6
    drift(b, dt)
    x1, _ = particle_state(b)
    np.testing.assert_allclose((x1 - x0) / dt, v0, rtol=0, atol=1e-5)
    d0 = np.linalg.norm(x0[:, None] - x0[None], axis=-1)
    kdk(b, np.zeros((1, 3)), np.zeros((1, 3)), 0.1, 50)
    x2, _ = particle_state(b)
    np.testing.assert_allclose(np.linalg.norm(x2[:, None] - x2[None], axis=-1), d0, atol=1e-12)


def test_fixed_body_stays_put():
    x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                  [5.0, 0.0, 0.0], [5.0, 0.0, 1.0], [5.0, 1.0, 0.0]])
    b = RigidBodies.from_particles(x, np.array([0, 0, 0, 1, 1, 1]), 1.0,
                                   fixed=np.array([True, False]))
    c0 = b.com.copy()
    kdk(b, np.ones((2, 3)), np.ones((2, 3)), 0.1, 10)
    assert np.all(b.com[0] == c0[0]) and np.all(b.v[0] == 0) and np.all(b.omega[0] == 0)
    assert np.all(b.com[1] != c0[1])


# ----------------------------------------------------------------------------- forces
def test_sum_forces_couple():
    """Equal and opposite forces ±f at ±r: F = 0, T = 2 r × f."""
    x = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, -0.5, 0.0]])
    b = RigidBodies.from_particles(x, np.zeros(4, dtype=int), 1.0)
    f = np.array([[0.0, 2.0, 1.0], [0.0, -2.0, -1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    xs, _ = particle_state(b)
    F, T = sum_forces(b, f, xs)
    np.testing.assert_allclose(F, 0, atol=1e-15)
    np.testing.assert_allclose(T[0], 2 * np.cross([1.0, 0, 0], [0, 2.0, 1.0]), atol=1e-14)


@pytest.mark.parametrize("dim", [2, 3])
def test_sum_forces_against_naive(dim):
    rng = np.random.default_rng(dim)
    n = 200
    x = rng.normal(size=(n, dim)) * 3
    bid = rng.integers(-1, 4, size=n)
    b = RigidBodies.from_particles(x, bid, rng.uniform(1, 2, n))
    b.omega[:, 2] = 0.3
    if dim == 3:
        b.omega[:, 0] = -0.1
    drift(b, 0.7)
    xs, _ = particle_state(b)
    f = rng.normal(size=(b.n_particles, dim))
    F, T = sum_forces(b, f, xs)
    Fr, Tr = naive_sum_forces(b.com, b.body_of, f, xs)
    np.testing.assert_allclose(F, Fr, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(T, Tr, rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------------------- restart
def test_serialisation_roundtrip_bitwise():
    x, m = asymmetric_body(7)
    b = RigidBodies.from_particles(x, np.zeros(len(x), dtype=int), m, radius=[0.5])
    b.omega[0] = [0.3, 0.2, 0.1]
    b.v[0] = [1.0, 0.0, 0.0]
    z = np.zeros((1, 3))
    kdk(b, z, z, 0.01, 10)
    arrs = b.to_arrays()
    c = RigidBodies.from_arrays(arrs)
    for k, a in arrs.items():
        assert getattr(c, k).dtype == a.dtype and np.array_equal(getattr(c, k), a)
    kdk(b, z, z, 0.01, 20)
    kdk(c, z, z, 0.01, 20)
    for k in arrs:
        assert np.array_equal(getattr(b, k), getattr(c, k)), k
    with pytest.raises(ValueError, match="unknown"):
        RigidBodies.from_arrays(dict(arrs, extra=np.zeros(1)))


# ----------------------------------------------------------------------------- validation
def test_validation_errors():
    x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    bid = np.zeros(4, dtype=int)
    with pytest.raises(ValueError, match="body_id"):
        RigidBodies.from_particles(x, np.full(4, -1), 1.0)
    with pytest.raises(ValueError, match="body_id"):
        RigidBodies.from_particles(x, np.array([0, 0, 2, 2]), 1.0)
    with pytest.raises(ValueError, match="particle_mass"):
        RigidBodies.from_particles(x, bid, -1.0)
    with pytest.raises(ValueError, match="together"):
        RigidBodies.from_particles(x, bid, 1.0, mass=[1.0])
    with pytest.raises(ValueError, match="singular"):
        RigidBodies.from_particles(x[:2], bid[:2], 1.0)
    b = RigidBodies.from_particles(x, bid, 1.0)
    with pytest.raises(ValueError, match="force"):
        kick(b, np.zeros((1, 2)), np.zeros((1, 3)), 0.1)
    with pytest.raises(ValueError, match="torque"):
        kick(b, np.zeros((1, 3)), np.zeros((2, 3)), 0.1)
    with pytest.raises(ValueError, match="dt_half"):
        kick(b, np.zeros((1, 3)), np.zeros((1, 3)), float("nan"))
    with pytest.raises(ValueError, match="dt"):
        drift(b, None)
    with pytest.raises(ValueError, match="f_particles"):
        sum_forces(b, np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="dim"):
        particle_state(b, 2)
    with pytest.raises(ValueError, match="bodies"):
        drift("not bodies", 0.1)
    bad = b.to_arrays()
    bad["q"] = bad["q"] * 2
    with pytest.raises(ValueError, match="q must be unit"):
        RigidBodies.from_arrays(bad)
    with pytest.raises(ValueError, match="density"):
        solid_sphere(1.0, 0.0, 3)
    with pytest.raises(ValueError, match="dim"):
        solid_sphere(1.0, 1.0, 1)


# ----------------------------------------------------------------------------- generators
def _brute_force_shell(center, R, dx, t, dim, axis=None, alpha=None):
    """Independent count: loop over every integer cell of a generous box."""
    n = int(R / dx) + 3
    count = 0
    cos_a = None if alpha is None else math.cos(math.radians(alpha))
    a = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
    for idx in (np.array(i) for i in np.ndindex(*(2 * n,) * dim)):
        r = (idx - n + 0.5) * dx
        rr = math.sqrt(float(r @ r))
        if R - t <= rr < R and (a is None or r @ a >= rr * cos_a):
            count += 1
    return count


@pytest.mark.parametrize("dim", [2, 3])
def test_shell_lattice_points_and_count(dim):
    c = np.array([0.3, -1.0, 2.0][:dim])
    R, dx, t = 1.0, 0.13, 0.4
    p = sphere_shell_lattice(c, R, dx, t, dim)
    r = np.linalg.norm(p - c, axis=1)
    assert np.all(r >= R - t) and np.all(r < R)
    assert len(p) == _brute_force_shell(c, R, dx, t, dim)
    assert len(p) == count_full_shell(c, R, dx, t, dim)
    # symmetric about the centre, on a lattice of spacing dx
    rel = np.round((p - c) / dx * 2).astype(int)            # odd integers
    assert set(map(tuple, rel)) == set(map(tuple, -rel))
    frac = (p - c) / dx - 0.5
    np.testing.assert_allclose(frac, np.round(frac), atol=1e-9)
    cap = sphere_shell_lattice(c, R, dx, t, dim, cap_axis=np.ones(dim), cap_half_angle_deg=50)
    assert len(cap) == _brute_force_shell(c, R, dx, t, dim, np.ones(dim), 50)


@pytest.mark.parametrize("dim,alpha", [(3, 30), (3, 60), (3, 120), (2, 45), (2, 100)])
def test_cap_reduces_by_solid_angle(dim, alpha):
    R, dx, t = 1.0, 0.04, 0.2
    c = np.zeros(dim)
    full = count_full_shell(c, R, dx, t, dim)
    cap = len(sphere_shell_lattice(c, R, dx, t, dim, cap_axis=np.eye(dim)[0],
                                   cap_half_angle_deg=alpha))
    a = math.radians(alpha)
    expect = (1 - math.cos(a)) / 2 if dim == 3 else a / math.pi
    assert cap / full == pytest.approx(expect, rel=0.05)


def test_shell_validation():
    with pytest.raises(ValueError, match="thickness"):
        sphere_shell_lattice([0, 0], 1.0, 0.1, 2.0, 2)
    with pytest.raises(ValueError, match="dx"):
        sphere_shell_lattice([0, 0], 1.0, 0.0, 0.5, 2)
    with pytest.raises(ValueError, match="center"):
        sphere_shell_lattice([0, 0], 1.0, 0.1, 0.5, 3)
    with pytest.raises(ValueError, match="together"):
        sphere_shell_lattice([0, 0], 1.0, 0.1, 0.5, 2, cap_axis=[1, 0])
    with pytest.raises(ValueError, match="cap_half_angle_deg"):
        sphere_shell_lattice([0, 0], 1.0, 0.1, 0.5, 2, cap_axis=[1, 0], cap_half_angle_deg=0)
