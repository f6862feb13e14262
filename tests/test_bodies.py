"""Rigid bodies in the time loop (isph.bodies): momentum exchange with the fluid,
collisions in vacuum, launch schedule and bitwise restart.

References: Nair & Pöschel (2018) §2.2 — wall particles of rigid bodies conserve linear
and angular momentum by the force balance across the solid–liquid interface; binary
collision of spheres with normal restitution e: v₁' = (m₁v₁ + m₂v₂ − m₂e(v₁ − v₂))/(m₁+m₂).
"""
import math
import shutil

import h5py
import numpy as np
import pytest

from isph import config, contact
from isph.bodies import BodySystem, total_angular_momentum, total_momentum
from isph.integrator import Simulation
from isph.io import read_frames
from isph.kinds import FLUID, SOLID
from isph.neighbors import Box
from isph.rigid import RigidBodies, linear_momentum, solid_sphere, sphere_shell_lattice
from isph.run import build, run
from isph.scenes.base import Setup
from isph.setup import derive


def box_sim(**over):
    raw = {"scene": "sphere_in_box", "dim": 2,
           "geometry": {"box": 0.036, "radius": 0.006},
           "initial": {"velocity": [0.01, 0.005], "omega": [0.0, 0.0, 2.0]},
           "output": {"progress": False}}
    cfg = config.resolve(raw, over)
    der, setup = build(cfg)
    return Simulation(cfg, der, setup), der


def test_linear_momentum_periodic_box():
    """Free disc in a closed periodic box (no free surface, no gravity, viscous): fluid +
    disc momentum stays M v₀ to round-off over 120 steps although the disc hands most of
    it to the fluid (measured drift 1e-15 relative).  (Pair forces are exercised in the
    free drop below: with numerics.free_surface none the pairwise-force fluid blows up
    in this periodic box even with the disc at rest — an engine issue, not the bodies.)"""
    sim, der = box_sim()
    P0 = total_momentum(sim.state, sim.nf, der.m, sim.bodies)
    assert np.allclose(P0, sim.bodies.rb.mass[0] * np.array([0.01, 0.005]), rtol=1e-14)
    drift = 0.0
    for _ in range(120):
        sim.step(sim.time_step())
        P = total_momentum(sim.state, sim.nf, der.m, sim.bodies)
        drift = max(drift, float(np.abs(P - P0).max() / np.linalg.norm(P0)))
    v = sim.bodies.rb.v[0]
    assert v[0] < 0.008           # momentum really went into the fluid
    assert drift < 1e-12, drift


def test_angular_momentum_free_drop():
    """Spinning, translating disc in a free inviscid drop with wetting pair forces (no
    periodic images; μ = 0 as the Morris viscous pair force is not central).  The
    integrator's pressure is a full-step projection, so a pressure force of step n acts
    at the positions of step n+1: per step L changes by exactly E = −½Δt² Σ v^{n+½} ×
    F_p^n (fluid particles and bodies).  Checked to round-off per step (measured 1.6e-20
    of L₀ = 2.6e-5), and the accumulated E stays small (measured 1e-3 L₀ after 100
    steps; 3.5e-6 L₀ without pair forces).  Linear momentum to round-off."""
    raw = {"scene": "sphere_in_box", "dim": 2,
           "geometry": {"drop_radius": 0.02, "radius": 0.008},
           "numerics": {"free_surface": "nair_tomar"},
           "fluid": {"mu": 0.0, "sigma": 0.01}, "wall": {"contact_angle_deg": 60.0},
           "initial": {"velocity": [0.01, 0.005], "omega": [0.0, 0.0, 2.0]},
           "output": {"progress": False}}
    cfg = config.resolve(raw)
    der, setup = build(cfg)
    sim = Simulation(cfg, der, setup)
    st, B, nf, m = sim.state, sim.bodies, sim.nf, der.m

    def Lz():
        return total_angular_momentum(st.x[:nf], st.v[:nf], m, B)[2]
    L0 = Lz()
    worst = 0.0
    for _ in range(60):
        dt = sim.time_step()
        x0, c0 = st.x[:nf].copy(), B.rb.com.copy()
        ap, Fp = (st.a - st.a_star)[:nf].copy(), B.force_p.copy()
        La = Lz()
        sim.step(dt)
        vh, vb = (st.x[:nf] - x0) / dt, (B.rb.com - c0) / dt
        E = -0.5 * dt * dt * (m * np.sum(vh[:, 0] * ap[:, 1] - vh[:, 1] * ap[:, 0])
                              + np.sum(vb[:, 0] * Fp[:, 1] - vb[:, 1] * Fp[:, 0]))
        worst = max(worst, abs(Lz() - La - E))
    assert worst < 1e-13 * abs(L0), worst / abs(L0)
    assert abs(Lz() - L0) < 1e-2 * abs(L0)
    P = total_momentum(st, nf, m, B)
    assert np.allclose(P, B.rb.mass[0] * np.array([0.01, 0.005]), rtol=1e-12, atol=0)


@pytest.mark.slow
def test_wall_acceleration_modes():
    """A neutrally buoyant disc: the default wall Neumann acceleration (non-pressure
    body force) is stable and within 10 % of gw = g (measured 0.00397 vs 0.00372 m/s
    after 100 steps); the full acceleration, whose added-mass pressure reaction is fed
    back one step late, blows up within 10 steps (see isph.bodies)."""
    vs = {}
    for mode in ("nonpressure", "none", "full"):
        sim, der = box_sim(**{"solid.density": 1000.0, "solid.wall_acceleration": mode})
        for _ in range(100):
            sim.step(sim.time_step())
            if not np.all(np.isfinite(sim.state.v)) or np.abs(sim.bodies.rb.v).max() > 1.0:
                break
        vs[mode] = sim.bodies.rb.v[0].copy()
    assert np.all(np.abs(vs["nonpressure"] - vs["none"]) < 0.1 * np.abs(vs["none"])), vs
    assert 0.002 < vs["nonpressure"][0] < 0.006
    assert np.abs(vs["full"]).max() > 1.0, vs            # went unstable


def two_spheres_in_vacuum(e, spc, dim=3):
    """Two spheres of wall particles (masses M, 2M), no fluid, run by the Simulation."""
    cfg = config.resolve({"scene": "sphere_in_box", "dim": dim,
                          "numerics": {"dx": 2.5e-6, "free_surface": "nair_tomar",
                                       "t_end": 4e-6},
                          "output": {"every": 4e-6, "progress": False}})
    der = derive(cfg)
    R = 10e-6
    c = np.zeros((2, dim))
    c[0, 0], c[1, 0] = -R - 1e-6, R + 1e-6
    xs = [sphere_shell_lattice(ci, R, der.dx, der.dx, dim) for ci in c]
    x = np.concatenate(xs)
    body = np.concatenate([np.full(len(a), b) for b, a in enumerate(xs)])
    M, I = solid_sphere(R, 2500.0, dim)
    rb = RigidBodies.from_particles(x, body, der.m, mass=[M, 2 * M], inertia=[I, 2 * I],
                                    com=c, radius=[R, R])
    rb.v[:, 0] = [3.0, -1.0]
    k = contact.stiffness_for(4.0, 2 * M / 3, 0.01 * R)
    bs = BodySystem(rb, restitution=e, stiffness=k, steps_per_contact=spc, h=der.h)
    kind = np.full(len(x), SOLID, dtype=np.int8)
    box = Box([-1e-3] * dim, [1e-3] * dim, [False] * dim, dim)
    sim = Simulation(cfg, der, Setup(x, np.zeros_like(x), kind, box, body=body, bodies=bs))
    status, _ = sim.run(progress=False)
    assert status == "ok"
    return bs, M


@pytest.mark.parametrize("e, spc, tol", [(1.0, 50, 1e-5), (0.5, 50, 1e-3), (1.0, 20, 1e-4),
                                         (0.5, 20, 5e-3)])
def test_restitution_in_vacuum(e, spc, tol):
    """Head-on collision through Simulation + BodySystem (Δt from dt_limit, dashpot fed
    the predicted velocity): outgoing velocities match the exact binary collision.
    Measured error / approach speed: e=1: 1.8e-6 (t_c/Δt=50), 3.4e-5 (20);
    e=0.5: 4.1e-4 (50), 3.2e-3 (20).  Momentum to round-off."""
    bs, M = two_spheres_in_vacuum(e, spc)
    m1, m2, u1, u2 = M, 2 * M, 3.0, -1.0
    ex1 = (m1 * u1 + m2 * u2 - m2 * e * (u1 - u2)) / (m1 + m2)
    ex2 = (m1 * u1 + m2 * u2 + m1 * e * (u1 - u2)) / (m1 + m2)
    v = bs.rb.v[:, 0]
    assert abs(v[0] - ex1) < tol * 4.0 and abs(v[1] - ex2) < tol * 4.0, (v, ex1, ex2)
    assert abs(linear_momentum(bs.rb).sum(0)[0] - (m1 * u1 + m2 * u2)) < 1e-13 * M
    assert np.all(np.abs(bs.rb.v[:, 1:]) < 1e-12)


def test_dt_limit_shrinks_to_contact_time():
    R, M = 1.0, 1.0
    x = np.array([[-1.5, 0.0], [1.5, 0.0]])
    rb = RigidBodies.from_particles(x, np.array([0, 1]), 1.0, mass=[M, M],
                                    inertia=[0.5, 0.5], com=x, radius=[R, R])
    rb.v[:, 0] = [1.0, -1.0]
    bs = BodySystem(rb, stiffness=100.0, steps_per_contact=20)
    dtc = contact.contact_dt(100.0, 0.5, 1.0, 20)
    assert bs.dt_limit() == pytest.approx(0.5 * 1.0 / 2.0)   # half of gap/approach speed
    rb.com[:, 0] = [-0.99, 0.99]
    assert bs.dt_limit() == dtc                             # touching
    rb.v[:, 0] = [-1.0, 1.0]
    rb.com[:, 0] = [-1.01, 1.01]
    assert bs.dt_limit() == math.inf                        # apart and separating


def test_release_launches_bodies_with_their_fluid():
    """Held bodies do not move; at release_time they get launch_v and the fluid listed in
    ``carry`` takes the rigid velocity of its body."""
    x = np.array([[0.0, 0.0], [0.1, 0.0], [1.0, 0.0], [2.0, 0.0]])
    kind = np.array([FLUID, FLUID, SOLID, SOLID], dtype=np.int8)
    body = np.array([-1, -1, 0, 0])
    rb = RigidBodies.from_particles(x, body, 1.0, mass=[2.0], inertia=[1.0],
                                    com=[[1.5, 0.0]], radius=[0.5])
    bs = BodySystem(rb, release_time=1.0, launch_v=[[2.0, 0.0]],
                    launch_omega=[[0.0, 0.0, 1.0]], carry=np.array([0, -1, -1, -1]))

    class S:
        pass
    st = S()
    st.x, st.v, st.t, st.kind = x.copy(), np.zeros_like(x), 0.0, kind
    st.a_star = np.zeros_like(x)
    zero = np.zeros_like(x)
    for t in (0.0, 0.5):
        st.t = t
        bs.kick_drift(0.5, st, st.v)
        bs.finish_step(0.5, st, zero + 1.0, zero)       # a force on the held body
    assert np.all(bs.rb.com == [[1.5, 0.0]]) and bs.released
    assert np.allclose(bs.rb.v, [[2.0, 0.0]]) and bs.rb.omega[0, 2] == 1.0
    assert np.allclose(st.v[0], [2.0, -1.5])           # v + ω × (x − c), x − c = (−1.5, 0)
    assert np.all(st.v[1] == 0.0)
    assert np.allclose(st.v[2:], [[2.0, -0.5], [2.0, 0.5]])


def test_restart_is_bitwise(tmp_path):
    """A run resumed from a frame ends bitwise identical to the uninterrupted run
    (bodies: RigidBodies.to_arrays + stored forces + flags)."""
    raw = {"scene": "sphere_in_box", "dim": 2,
           "geometry": {"box": 0.030, "radius": 0.006},
           "initial": {"velocity": [0.01, 0.005], "omega": [0.0, 0.0, 2.0]},
           "numerics": {"t_end": 0.15}, "output": {"every": 0.05, "progress": False}}
    cfg = config.resolve(raw)
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    status, _, _ = run(cfg, out=str(a), progress=False)
    assert status == "ok"
    shutil.copy(a, b)
    with h5py.File(b, "r+") as f:
        for n in sorted(f["frames"])[2:]:
            del f["frames"][n]
    status, _, _ = run(cfg, out=str(b), resume=True, progress=False)
    assert status == "ok"
    fa, fb = list(read_frames(a))[-1], list(read_frames(b))[-1]
    assert fa.step == fb.step and fa.t == fb.t
    for k in ("x", "v", "p", "a"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k
    for k in ("com", "q", "v", "omega", "force", "torque", "force_p", "torque_p"):
        assert np.array_equal(fa.bodies[k], fb.bodies[k]), k
    assert "trace_t" in fa.bodies and np.all(np.diff(fa.bodies["trace_t"]) > 0)


def test_validation():
    x = np.array([[0.0, 0.0], [1.0, 0.0]])
    rb = RigidBodies.from_particles(x, np.array([0, 0]), 1.0)
    with pytest.raises(ValueError):
        BodySystem(rb, restitution=0.0)
    with pytest.raises(ValueError):
        BodySystem(rb, launch_v=[[1.0, 0.0, 0.0]])
    with pytest.raises(ValueError):
        BodySystem(rb, wall_acceleration="half")
    with pytest.raises(ValueError):
        BodySystem(rb, carry=np.array([0, 3]))
    with pytest.raises(ValueError):
        BodySystem("not bodies")
