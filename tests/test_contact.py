"""Sphere–sphere contact: damping from restitution, contact time, binary collisions."""
import math

import numpy as np
import pytest

from isph.contact import (contact_dt, contact_forces, contact_time, damping_ratio,
                          overlaps, stiffness_for)
from isph.rigid import (RigidBodies, angular_momentum, drift, kick, linear_momentum,
                        solid_sphere)


def two_spheres(dim, m, R, gap, v, fixed=(False, False), offset=0.0):
    """Bodies of one particle each at their centres; analytic mass/inertia."""
    x = np.zeros((2, dim))
    x[1, 0] = R[0] + R[1] + gap
    x[1, 1] = offset
    inertia = [0.4 * m[0] * R[0] ** 2, 0.4 * m[1] * R[1] ** 2]
    b = RigidBodies.from_particles(x, np.array([0, 1]), 1.0, mass=m, inertia=inertia,
                                   radius=R, fixed=np.array(fixed))
    b.v[:] = v
    return b


def collide(b, k, e, dt, predict=False, max_steps=100000):
    """Kick–drift–kick until the pair separates; returns the largest overlap and the
    largest momentum deviation seen."""
    F, T = contact_forces(b, k, e)
    p0 = linear_momentum(b).sum(0)
    touched = False
    dmax = 0.0
    dp = 0.0
    for _ in range(max_steps):
        kick(b, F, T, 0.5 * dt)
        drift(b, dt)
        if predict:
            F, T = contact_forces(b, k, e, velocity=b.v + F / b.mass[:, None] * (0.5 * dt))
        else:
            F, T = contact_forces(b, k, e)
        kick(b, F, T, 0.5 * dt)
        ov = overlaps(b)[0, 1]
        dmax = max(dmax, ov)
        touched |= ov > 0
        dp = max(dp, np.abs(linear_momentum(b).sum(0) - p0).max())
        if touched and ov < 0:
            return dmax, dp
    raise AssertionError("no separation")


def exact_outgoing(m1, m2, v1, v2, e):
    v1p = (m1 * v1 + m2 * v2 - m2 * e * (v1 - v2)) / (m1 + m2)
    v2p = (m1 * v1 + m2 * v2 + m1 * e * (v1 - v2)) / (m1 + m2)
    return v1p, v2p


def test_damping_ratio_gives_restitution():
    assert damping_ratio(1.0) == 0.0
    for e in (0.9, 0.5, 0.1, 1e-3):
        z = damping_ratio(e)
        assert 0 < z < 1
        assert math.exp(-z * math.pi / math.sqrt(1 - z * z)) == pytest.approx(e, rel=1e-12)


def test_stiffness_and_contact_time():
    k = stiffness_for(2.0, 3.0, 1e-3)
    assert k == pytest.approx(3.0 * 4.0 / 1e-6, rel=1e-15)
    assert contact_time(k, 3.0) == pytest.approx(math.pi * math.sqrt(3.0 / k), rel=1e-15)
    assert contact_time(k, 3.0) == pytest.approx(math.pi * 1e-3 / 2.0, rel=1e-14)
    z = damping_ratio(0.5)
    assert contact_time(k, 3.0, 0.5) == pytest.approx(
        math.pi / math.sqrt(k / 3.0 * (1 - z * z)), rel=1e-15)
    assert contact_dt(k, 3.0) == pytest.approx(contact_time(k, 3.0) / 20, rel=1e-15)
    assert contact_dt(k, 3.0, 0.5, 50) == pytest.approx(contact_time(k, 3.0, 0.5) / 50, rel=1e-15)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("e,steps", [(1.0, 50), (0.5, 1000)])
def test_head_on_collision(dim, e, steps):
    """Unequal spheres in vacuum: outgoing velocities to 1e-3 relative (measured 2e-5 at
    e = 1, 3e-4 at e = 0.5 with these Δt), momentum conserved to round-off, overlap ≤ δ_max."""
    R = 25e-6
    m1, _ = solid_sphere(R, 2500.0, dim)
    m2 = 0.4 * m1
    v1, v2 = 1.2, -0.3
    v = np.zeros((2, dim))
    v[:, 0] = v1, v2
    b = two_spheres(dim, [m1, m2], [R, R], 0.3e-6, v)
    m_eff = m1 * m2 / (m1 + m2)
    d_max = 0.01 * R
    k = stiffness_for(v1 - v2, m_eff, d_max)
    dt = contact_time(k, m_eff, e) / steps
    assert dt <= contact_dt(k, m_eff, e, 50)
    dmax, dp = collide(b, k, e, dt)
    v1p, v2p = exact_outgoing(m1, m2, v1, v2, e)
    assert b.v[0, 0] == pytest.approx(v1p, rel=1e-3)
    assert b.v[1, 0] == pytest.approx(v2p, rel=1e-3)
    assert np.all(b.v[:, 1:] == 0)
    assert dp <= 1e-14 * (m1 * abs(v1) + m2 * abs(v2))
    assert dmax <= d_max * (1 + 1e-3)
    if e == 1.0:
        assert dmax == pytest.approx(d_max, rel=1e-3)


def test_predicted_velocity_is_second_order():
    """Dashpot fed v_{n+1} ≈ v_{n+½} + F Δt/(2M): e = 0.5 to 1e-3 with only 50 steps/contact
    (measured 7.4e-4; 1.4e-2 without the prediction)."""
    R = 1e-3
    v = np.array([[1.0, 0.0, 0.0], [-0.5, 0.0, 0.0]])
    b = two_spheres(3, [3.0, 1.0], [R, R], 1e-6, v)
    k = stiffness_for(1.5, 0.75, 0.01 * R)
    collide(b, k, 0.5, contact_time(k, 0.75, 0.5) / 50, predict=True)
    v1p, v2p = exact_outgoing(3.0, 1.0, 1.0, -0.5, 0.5)
    assert b.v[0, 0] == pytest.approx(v1p, rel=1e-3)
    assert b.v[1, 0] == pytest.approx(v2p, rel=1e-3)


def test_bounce_off_fixed_sphere():
    """A fixed body acts as infinite mass: v' = −e v."""
    R = 1e-3
    v = np.array([[0.0, 0.0], [-2.0, 0.0]])
    b = two_spheres(2, [1.0, 0.5], [2 * R, R], 1e-6, v, fixed=(True, False))
    k = stiffness_for(2.0, 0.5, 0.01 * R)
    collide(b, k, 0.5, contact_time(k, 0.5, 0.5) / 1000)
    assert b.v[1, 0] == pytest.approx(1.0, rel=1e-3)
    assert np.all(b.v[0] == 0) and np.all(b.com[0] == 0)


def test_oblique_collision_central_forces():
    """Off-centre impact: forces along the line of centres, zero torque, spins untouched,
    total angular momentum about the origin conserved."""
    R = 1e-3
    v = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    b = two_spheres(3, [1.0, 2.0], [R, R], 1e-6, v, offset=0.8 * R)
    b.com[1, 0] = 2.2 * R
    k = stiffness_for(2.0, 2 / 3, 0.01 * R)
    L0 = angular_momentum(b).sum(0)
    dt = contact_time(k, 2 / 3) / 100
    collide(b, k, 1.0, dt)
    assert np.all(b.omega == 0)
    np.testing.assert_allclose(angular_momentum(b).sum(0), L0, rtol=0,
                               atol=1e-12 * np.abs(L0).max())
    assert abs(b.v[0, 1]) > 0.1                               # deflected
    ke = 0.5 * (b.mass * (b.v ** 2).sum(1)).sum()
    assert ke == pytest.approx(0.5 * (1.0 + 2.0), rel=1e-3)   # elastic


def test_no_force_without_contact():
    R = 1e-3
    v = np.zeros((2, 3))
    b = two_spheres(3, [1.0, 1.0], [R, R], 1e-6, v)
    F, T = contact_forces(b, 1e3, 0.5)
    assert np.all(F == 0) and np.all(T == 0)
    b.com[1, 0] = 1.5 * R                                     # overlapping, but radius 0
    b.radius[1] = 0.0
    F, _ = contact_forces(b, 1e3, 0.5)
    assert np.all(F == 0)
    assert np.all(np.isneginf(overlaps(b)))


def test_contact_validation():
    b = two_spheres(3, [1.0, 1.0], [1.0, 1.0], 0.1, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="restitution"):
        contact_forces(b, 1.0, 0.0)
    with pytest.raises(ValueError, match="restitution"):
        damping_ratio(1.5)
    with pytest.raises(ValueError, match="k"):
        contact_forces(b, -1.0, 1.0)
    with pytest.raises(ValueError, match="velocity"):
        contact_forces(b, 1.0, 1.0, velocity=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="bodies"):
        contact_forces(None, 1.0, 1.0)
    with pytest.raises(ValueError, match="max_overlap"):
        stiffness_for(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="m_eff"):
        contact_time(1.0, float("inf"))
    with pytest.raises(ValueError, match="steps_per_contact"):
        contact_dt(1.0, 1.0, 1.0, 0)
