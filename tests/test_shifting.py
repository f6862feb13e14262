"""Fickian particle shifting (isph/shifting.py): what it moves and what it must not."""
import math

import numpy as np
import pytest

from isph import neighbors, shifting
from isph.kinds import FLUID, WALL
from isph.pressure import lattice_kernel_sum

DX, H = 1.0, 3.5  # h/Δx of the capillary rise
KSUM = lattice_kernel_sum(2, DX, H)
A = 0.5


def _lattice(n):
    g = (np.arange(n) + 0.5) * DX
    return np.array(np.meshgrid(g, g, indexing="ij")).reshape(2, -1).T


def _shift(x, v=None, periodic=True, n=40, kind=None, nf=None):
    if periodic:
        box = neighbors.Box([0, 0], [n * DX, n * DX], [True, True], 2)
    else:
        box = neighbors.Box([-10 * n, -10 * n], [10 * n, 10 * n], [False, False], 2)
    kind = np.full(len(x), FLUID, np.int8) if kind is None else kind
    nf = len(x) if nf is None else nf
    ip, ind = neighbors.build_neighbors(x, kind == FLUID, box, 2 * H)
    v = np.zeros_like(x) if v is None else v
    return shifting.shift(x, v, kind, nf, ip, ind, box.lengths, H, DX, A, KSUM)


def test_lattice_is_left_alone_and_a_displaced_particle_returns():
    """A periodic lattice has ∇C = 0.  One particle moved by δ: ∇C_i ≈ V W''(0) δ (the
    partition of unity less its own site), so δr_i ≈ −A h² V |W''(0)| δ = −A·35/(4π)
    (Δx/h)² δ; Lind's tensile term (R = 0.2) only adds to it."""
    x = _lattice(40)
    dr, du = _shift(x)
    assert np.abs(dr).max() < 1e-12 and np.abs(du).max() == 0.0
    i = 40 * 20 + 20
    delta = np.array([0.2, 0.1]) * DX
    x[i] += delta
    dr, _ = _shift(x)
    rate = A * 35.0 / (4.0 * math.pi) * (DX / H) ** 2
    cos = -dr[i] @ delta / (np.linalg.norm(dr[i]) * np.linalg.norm(delta))
    assert cos > 0.999
    assert rate <= np.linalg.norm(dr[i]) / np.linalg.norm(delta) < 1.3 * rate


def test_close_pair_is_pushed_apart_symmetrically():
    x = _lattice(40)
    i = 40 * 20 + 20
    x[i, 1] -= 0.45 * DX          # i and its lower neighbour 0.1 Δx apart
    x[i - 1, 1] += 0.45 * DX
    dr, _ = _shift(x)
    np.testing.assert_allclose(dr[i], -dr[i - 1], atol=1e-14)
    assert dr[i, 1] > 0.02 * 0.1 * DX      # separation grows (measured 6 % a step each)
    assert abs(dr[i, 0]) < 1e-12


def _disordered_block(n=40, seed=1):
    rng = np.random.default_rng(seed)
    x = _lattice(n) + rng.uniform(-0.1, 0.1, (n * n, 2)) * DX
    return x


def test_free_surface_particles_move_only_along_the_surface():
    """A block of disordered liquid with a free top: the surface layer (2h deep) is
    shifted along the surface, not out of it.  Without the near-surface rule the cut
    kernels' ∇C push the rows 3–6 Δx deep outwards by +0.029 Δx a step on average
    (1.8 × the bulk's rms shift, measured); the fill-gradient normal keeps their
    tangential part (with ∇C's own direction as the normal nothing would be left)."""
    n = 40
    x = _disordered_block(n)
    dr, _ = _shift(x, periodic=False)
    mid = (x[:, 0] > 10) & (x[:, 0] < 30)
    bulk = mid & (x[:, 1] > 12) & (x[:, 1] < 28)
    rms = np.sqrt((dr[bulk] ** 2).sum(1).mean())
    layer = mid & (x[:, 1] > n - 8)
    assert abs(dr[layer, 1].mean()) < 0.1 * rms
    top = mid & (x[:, 1] > n - 1.2)
    assert np.sqrt((dr[top, 0] ** 2).mean()) > 0.3 * rms
    # on a perfect lattice block nothing moves normal to the surface at all (away from
    # the corners, whose fill tilts the normal: 1e-8 Δx at x = 10.5 Δx)
    xl = _lattice(n)
    drl, _ = _shift(xl, periodic=False)
    assert np.abs(drl[(xl[:, 0] > 15) & (xl[:, 0] < 25), 1]).max() < 1e-12


def test_velocity_follows_the_shift_to_first_order():
    """u = G x: the Taylor correction (∇u)δr equals G δr up to the plain SPH gradient's
    error M − I (≈ 0.6 % for ±0.1 Δx disorder, measured)."""
    x = _disordered_block()
    G = np.array([[0.3, -0.2], [0.1, 0.5]])
    dr, du = _shift(x, v=x @ G.T, periodic=False)
    inner = np.all((x > 10) & (x < 30), axis=1)
    ref = dr[inner] @ G.T
    assert np.abs(du[inner] - ref).max() < 0.02 * np.abs(ref).max()


def test_wall_lattice_counts_as_concentration():
    """Liquid resting on a wall lattice at the lattice spacing is not pulled into it nor
    pushed off: the wall fills the kernel like liquid."""
    x = _lattice(40)
    kind = np.where(x[:, 1] < 4 * DX, WALL, FLUID).astype(np.int8)
    order = np.argsort(kind != FLUID, kind="stable")   # fluid rows first
    x, kind = x[order], kind[order]
    nf = int(np.sum(kind == FLUID))
    dr, _ = _shift(x, kind=kind, nf=nf)
    assert np.abs(dr).max() < 1e-12


def test_bad_input():
    x = _lattice(16)
    box = neighbors.Box([0, 0], [16.0, 16.0], [True, True], 2)
    kind = np.full(len(x), FLUID, np.int8)
    ip, ind = neighbors.build_neighbors(x, kind == FLUID, box, 2 * H)
    v = np.zeros_like(x)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="coefficient"):
            shifting.shift(x, v, kind, len(x), ip, ind, box.lengths, H, DX, bad, KSUM)
    with pytest.raises(ValueError, match="dx"):
        shifting.shift(x, v, kind, len(x), ip, ind, box.lengths, H, -DX, A, KSUM)
    kind[0] = WALL
    with pytest.raises(ValueError, match="fluid"):
        shifting.shift(x, v, kind, len(x), ip, ind, box.lengths, H, DX, A, KSUM)
    from isph import config
    with pytest.raises(ValueError, match="numerics.shifting"):
        config.resolve({"scene": "oscillating_drop", "numerics": {"shifting": -0.1}})


def test_contact_line_region_is_not_shifted():
    """A disordered liquid block on a wall lattice, free on top and at the sides: where
    the liquid is near a free surface and within 2h of the wall (the contact lines) the
    shift is zero — a shift along the surface there would move the contact line (2D
    sessile 60°: 69.6° instead of 59.5°, see isph/shifting.py); beside the wall under
    the middle of the block the liquid is shifted as in the bulk.  Only a close pair's
    own part acts there."""
    n = 40
    x = _disordered_block(n)
    wall = np.array([[(i + 0.5) * DX - 10 * DX, -(k + 0.5) * DX]
                     for i in range(n + 20) for k in range(4)])
    xs = np.vstack([x, wall])
    kind = np.r_[np.full(len(x), FLUID), np.full(len(wall), WALL)].astype(np.int8)
    dr, _ = _shift(xs, periodic=False, kind=kind, nf=len(x))
    low = x[:, 1] < 2 * H - DX       # within 2h of the wall lattice (top row at −Δx/2)
    corner = low & ((x[:, 0] < H) | (x[:, 0] > n * DX - H))   # within h of a side
    assert corner.sum() > 20 and np.abs(dr[corner]).max() == 0.0
    under = low & (x[:, 0] > 15) & (x[:, 0] < 25)
    assert np.sqrt((dr[under] ** 2).sum(1).mean()) > 1e-3 * DX
    # a close pair there is still pushed apart, equal and opposite (its centre stays)
    i, j = np.argsort(np.where(corner, x[:, 0] + x[:, 1], np.inf))[:2]
    xs[j] = xs[i] + [0.1 * DX, 0.0]
    dr, _ = _shift(xs, periodic=False, kind=kind, nf=len(x))
    np.testing.assert_allclose(dr[i], -dr[j], atol=1e-14)
    assert dr[j, 0] > 0.02 * 0.1 * DX and np.abs(np.delete(dr, [i, j], 0)[corner[
        np.setdiff1d(np.arange(len(x)), [i, j])]]).max() < 1e-3 * DX


def test_displaced_particle_returns_in_3d():
    """3D: the restoring rate is A h² V |W''(0)| = A·105/(16π) (Δx/h)³ (Wendland C2), and
    the velocity follows the shift of a linear field."""
    n, h = 16, 3.0
    g = (np.arange(n) + 0.5) * DX
    x = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    i = (n * n + n + 1) * (n // 2)
    delta = np.array([0.1, -0.2, 0.15]) * DX
    x[i] += delta
    box = neighbors.Box([0, 0, 0], [n * DX] * 3, [True] * 3, 3)
    kind = np.full(len(x), FLUID, np.int8)
    ip, ind = neighbors.build_neighbors(x, kind == FLUID, box, 2 * h)
    G = np.array([[0.3, -0.2, 0.1], [0.1, 0.5, -0.4], [0.2, 0.0, -0.8]])
    v = x @ G.T   # a linear field (the periodic wrap's jump lies beyond i's kernel)
    dr, du = shifting.shift(x, v, kind, len(x), ip, ind, box.lengths, h, DX, A,
                            lattice_kernel_sum(3, DX, h))
    np.testing.assert_allclose(du[i], G @ dr[i], rtol=0.02)
    rate = A * 105.0 / (16.0 * math.pi) * (DX / h) ** 3
    cos = -dr[i] @ delta / (np.linalg.norm(dr[i]) * np.linalg.norm(delta))
    assert cos > 0.999
    assert rate <= np.linalg.norm(dr[i]) / np.linalg.norm(delta) < 1.3 * rate


# ------------------------------------------------------------------ in the engine
from test_capillary_physics import _run  # noqa: E402  (the same small runs)


@pytest.mark.slow
@pytest.mark.parametrize("theta", [60.0, 90.0])
def test_shifting_leaves_the_calibrated_contact_angle(tmp_path, theta):
    """The calibrated 2D sessile drop of tests/test_capillary_physics.py (R₀/Δx 10, h/Δx
    3) with Lind's A = 0.5: cap-fit angle still within 3° of θ.  Measured 58.97° / 89.34°
    (unshifted 59.47° / 90.09°; with the projected shift in the contact-line region
    instead of the close-pair part, 67.4° / 90.5°)."""
    from isph.measure import METRICS
    p = _run(tmp_path, f"ses{theta:g}", {"scene": "sessile_drop",
                                          "wall": {"contact_angle_deg": theta,
                                                   "wetting_model": "calibrated"}},
             **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 8.0,
                "output.every": 0.2, "numerics.pressure_gradient": "renormalised",
                "numerics.shifting": 0.5})
    r = METRICS["contact_angle"](p)
    assert not r["detached"]
    assert abs(r["angle_capfit_late_mean"] - theta) < 3.0


@pytest.mark.slow
def test_shifting_leaves_the_drop_period(tmp_path):
    """The renormalised 2D drop of tests/test_capillary_physics.py (A/Δx 40, h/Δx 3.75)
    with A = 0.1: period still within 2 % of Eq. 26 (measured +0.08 %, unshifted +0.20 %;
    with A = 0.5 it reads +1.80 %, against the nonlinear period of this ellipse +0.83 %
    (unshifted −0.76 %): stronger shifting stiffens the drop a little)."""
    from isph.measure import METRICS
    p = _run(tmp_path, "osc40", {"scene": "oscillating_drop"},
             **{"numerics.dx": 0.05, "numerics.t_end": 6.6, "output.every": 0.04,
                "numerics.pressure_gradient": "renormalised", "numerics.shifting": 0.1})
    r = METRICS["oscillation"](p)
    assert r["overdamped"] is False and r["n_periods"] >= 2.5
    assert abs(r["period_error"]) < 0.02


def test_resume_with_shifting_is_bitwise(tmp_path):
    """Shifting keeps no state between steps: a run resumed from a frame ends bitwise
    where the uninterrupted one does, and its log carries the shift sizes."""
    from test_io import resume_from_second_frame

    from isph import config
    from isph.io import read_meta
    from isph.run import run
    raw = {"scene": "oscillating_drop", "dim": 2,
           "numerics": {"dx": 0.2, "h_ratio": 3.0, "t_end": 0.6, "shifting": 0.5},
           "output": {"every": 0.15, "progress": False}}
    cfg = config.resolve(raw)
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    assert run(cfg, out=str(a), progress=False)[0] == "ok"
    fa, fb = resume_from_second_frame(cfg, a, b)
    assert fa.step == fb.step
    for k in ("x", "v", "p"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k
    la, lb = read_meta(a)["log"], read_meta(b)["log"]
    assert np.array_equal(la["shift_max"], lb["shift_max"])
    assert 0 < la["shift_max"].max() <= shifting.CAP * cfg["numerics.dx"] * (1 + 1e-12)


def test_phase_timings_count_the_shift_once():
    """With shifting on, the phase timers cover disjoint intervals of a step (they
    double-counted the shift under "forces" until session 16): their sum cannot exceed
    the step's own wall time."""
    import time

    from isph.bench import simulation
    sim = simulation("oscillating_drop", {"numerics.dx": 0.1, "numerics.h_ratio": 3.0,
                                          "numerics.shifting": 0.5})
    sim.step(sim.time_step())
    before = dict(sim.timings.seconds)
    t0 = time.perf_counter()
    for _ in range(3):
        sim.step(sim.time_step())
    wall = time.perf_counter() - t0
    spent = {k: sim.timings.seconds[k] - before[k] for k in before}
    assert spent["shifting"] > 0.0
    assert sum(spent.values()) <= wall


def test_the_fill_is_computed_once_a_step(monkeypatch):
    """The PPE's density relaxation and the shifting read the kernel fill that the a*
    pass computed (session 17) instead of a pass each: no kernel_fill pass runs in a
    step, and the run matches the one with the two passes (Simulation._fill = None) to
    rounding — the same kernel values summed in another order."""
    from isph import forces as forces_mod
    from isph import pressure as pressure_mod
    from isph.bench import simulation
    over = {"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.shifting": 0.5,
            "numerics.density_relaxation": 0.05}
    shared, separate = (simulation("sessile_drop", over) for _ in range(2))
    assert shared._fill is not None and shared.nf > 100
    separate._fill = None
    calls = []
    real = forces_mod.kernel_fill

    def counting(*a, **k):
        calls.append(1)
        return real(*a, **k)
    monkeypatch.setattr(forces_mod, "kernel_fill", counting)
    monkeypatch.setattr(pressure_mod, "kernel_fill", counting)
    for _ in range(4):
        shared.step(shared.time_step())
    assert calls == []
    for _ in range(4):
        separate.step(separate.time_step())
    assert len(calls) == 8  # the PPE's and the shifting's, each step
    dx = over["numerics.dx"]
    assert np.abs(shared.state.x - separate.state.x).max() < 1e-9 * dx
    assert np.ptp(shared.state.p) > 0
    assert np.abs(shared.state.p - separate.state.p).max() < 1e-8 * np.ptp(shared.state.p)
