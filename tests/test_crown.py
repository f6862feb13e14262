"""Splash crown: the analysis on synthetic crowns of known shape, and a tiny scene."""
import math

import numpy as np
import pytest

from isph import config
from isph.kinds import FLUID, WALL
from isph.measure import crown

DX = 1e-4
HF = 4 * DX


def synthetic_crown(R_in, R_out, H0, A, m, L=8e-3, phase=0.3, interior=0.5 * HF):
    """Lattice particles: an interior layer (r < R_in), a crown wall (R_in ≤ r ≤ R_out) of
    height H0 + A cos(m(θ − phase)), and the film outside; the impact axis at L/2."""
    n = int(round(L / DX))
    ax = (np.arange(n) + 0.5) * DX
    zmax = H0 + abs(A) + DX
    az = (np.arange(int(zmax / DX) + 1) + 0.5) * DX
    X, Y, Z = np.meshgrid(ax, ax, az, indexing="ij")
    x = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    c = 0.5 * L
    r = np.hypot(x[:, 0] - c, x[:, 1] - c)
    th = np.arctan2(x[:, 1] - c, x[:, 0] - c)
    top = np.where(r < R_in, interior,
                   np.where(r <= R_out, H0 + A * np.cos(m * (th - phase)), HF))
    return x[x[:, 2] < top], [c, c], L


def test_cylindrical_minimum_image():
    L = 1.0
    x = np.array([[0.95, 0.5, 0.1], [0.5, 0.02, 0.2]])
    r, th, z = crown.cylindrical(x, [0.05, 0.5], period=L)
    assert r[0] == pytest.approx(0.1)
    assert th[0] == pytest.approx(math.pi)
    r, th, z = crown.cylindrical(x, [0.5, 0.98], period=L)
    assert r[1] == pytest.approx(0.04) and th[1] == pytest.approx(math.pi / 2)
    assert z.tolist() == [0.1, 0.2]


def test_base_radii_and_rim_of_synthetic_crown():
    R_in, R_out, H0 = 2.0e-3, 2.4e-3, 1.2e-3
    x, c, L = synthetic_crown(R_in, R_out, H0, 0.0, 20)
    mask, s, e = crown.section(x, c, DX, 0.0, L)
    z_base = 1.5 * HF
    for sgn in (1.0, -1.0):
        m = mask & (sgn * s > 0)
        r_in, r_out, r_mean = crown.base_radii(sgn * s[m], x[m, 2], z_base, DX)
        assert abs(r_in - R_in) <= DX and abs(r_out - R_out) <= DX
        assert r_mean == pytest.approx(0.5 * (r_in + r_out))
        rs, rz = crown.rim_position(sgn * s[m], x[m, 2], r_in, DX)
        assert R_in - DX <= rs <= R_out and abs(rz - H0) <= DX
    fm = crown.frame_metrics(x, np.ones(len(x), bool),
                             {"dx": DX, "L": L, "centre": c}, z_base, 0.0)
    assert abs(fm["r_in"] - R_in) <= DX and abs(fm["r_out"] - R_out) <= DX


def test_base_radii_undefined_inner_radius_while_filled():
    # no hollow: the interior is as high as the base level -> r_in undefined, r_out known
    x, c, L = synthetic_crown(2.0e-3, 2.4e-3, 1.2e-3, 0.0, 0, interior=1.0e-3)
    mask, s, _ = crown.section(x, c, DX, 0.0, L)
    m = mask & (s > 0)
    r_in, r_out, r_mean = crown.base_radii(s[m], x[m, 2], 1.5 * HF, DX)
    assert math.isnan(r_in) and math.isnan(r_mean) and abs(r_out - 2.4e-3) <= DX
    assert all(math.isnan(v) for v in crown.base_radii(s[m], x[m, 2], 1.0, DX))


@pytest.mark.parametrize("m", [7, 20])
def test_finger_count_of_synthetic_crown(m):
    R_in, R_out = 2.5e-3, 2.8e-3
    x, c, L = synthetic_crown(R_in, R_out, 1.0e-3, 2.5e-4, m)
    fm = crown.frame_metrics(x, np.ones(len(x), bool), {"dx": DX, "L": L, "centre": c},
                             1.5 * HF, 0.0)
    f = fm["fingers"]
    assert f["mode"] == m and f["crests"] == m
    assert f["amplitude"] == pytest.approx(2.5e-4, rel=0.25)
    assert f["contrast"] > 3


def test_spectrum_normalisation_and_interpolated_bins():
    th = -math.pi + (np.arange(128) + 0.5) * 2 * math.pi / 128
    H = 2.0 + 0.3 * np.cos(20 * th) + 0.1 * np.sin(3 * th)
    A = crown.azimuthal_spectrum(H)
    assert A[0] == pytest.approx(2.0) and A[20] == pytest.approx(0.3)
    assert A[3] == pytest.approx(0.1)
    f = crown.finger_count(H)
    assert f["mode"] == 20 and f["modes"][1] == 3
    # a profile with a few empty bins is interpolated; too sparse a rim is refused
    r = np.full(200, 1.0)
    t = np.linspace(-math.pi, math.pi, 200, endpoint=False)
    _, Hp = crown.rim_height_profile(r, t, 1 + 0.1 * np.cos(5 * t), 0.5, 0.0, nbins=256)
    assert np.all(np.isfinite(Hp)) and crown.finger_count(Hp)["mode"] == 5
    with pytest.raises(ValueError):
        crown.rim_height_profile(r[:10], t[:10], np.ones(10), 0.5, 0.0, nbins=128)


def test_power_law_fit():
    t = np.geomspace(0.2, 3.0, 20)
    exact = crown.power_law_fit(t, 0.9 * t ** 0.5)
    assert exact["exponent"] == pytest.approx(0.5, abs=1e-12)
    assert exact["prefactor"] == pytest.approx(0.9) and exact["exponent_stderr"] < 1e-10
    rng = np.random.default_rng(1)
    y = 0.9 * t ** 0.5 * np.exp(0.02 * rng.standard_normal(len(t)))
    fit = crown.power_law_fit(np.r_[t, np.nan, -1.0], np.r_[y, 1.0, 1.0], t_min=0.2)
    assert fit["n_points"] == 20
    assert abs(fit["exponent"] - 0.5) < 3 * fit["exponent_stderr"]
    lo, hi = fit["exponent_ci95"]
    assert lo < fit["exponent"] < hi and 0.001 < fit["exponent_stderr"] < 0.02
    with pytest.raises(ValueError):
        crown.power_law_fit(t[:3], y[:3])


def test_surface_mask_of_a_block():
    n = 12
    g = (np.arange(n) + 0.5) * DX
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    s = crown.surface_mask(x, DX)
    inner = np.all((x > 3 * DX) & (x < (n - 3) * DX), axis=1)
    assert not s[inner].any()
    corner = np.all(x < DX, axis=1)
    assert s[corner].all()
    # periodic in x, y: a slab has surfaces only at its top and bottom
    sp = crown.surface_mask(x, DX, period=n * DX)
    mid = (x[:, 2] > 3 * DX) & (x[:, 2] < (n - 3) * DX)
    assert not sp[mid].any() and sp[x[:, 2] < DX].all()


def test_tracked_particles_and_trajectory():
    x, c, L = synthetic_crown(2.0e-3, 2.4e-3, 1.2e-3, 0.0, 0)
    ids = crown.pick_surface_particles(x, np.ones(len(x), bool), c, HF, [3.0e-3, 3.5e-3],
                                       DX, 0.0, L)
    for i, R in zip(ids, (3.0e-3, 3.5e-3)):
        assert abs(x[i, 0] - c[0] - R) <= DX and abs(x[i, 1] - c[1]) <= DX
        assert HF - DX < x[i, 2] < HF
    t = np.linspace(0, 1, 11)
    xs = np.stack([c[0] + (1 + t) * 1e-3 * np.cos(3 * t), c[1] + (1 + t) * 1e-3 *
                   np.sin(3 * t), 0.1 + t], axis=1)
    tr = crown.trajectory(xs, c, L)
    assert np.allclose(tr["dr"], t * 1e-3) and np.allclose(tr["dtheta"], 3 * t)
    assert np.allclose(tr["dz"], t)


TINY = {"scene": "splash_crown",
        "numerics": {"dx": 3.0e-4, "h_ratio": 1.5, "t_end": 1.0e-5, "ppe_tol": 1.0e-6},
        "geometry": {"film_thickness": 6.0e-4, "trough_width": 6.0e-3},
        "output": {"every": 1.0e-5, "progress": False}}


def test_scene_build_and_one_step(tmp_path):
    from isph.run import build, run

    cfg = config.resolve(TINY)
    der, s = build(cfg)
    info = s.info
    f, w = s.kind == FLUID, s.kind == WALL
    assert info["wall_layers"] == math.ceil(2 * der.h / der.dx) == 3
    assert w.sum() == 20 * 20 * 3 and info["n_film"] == 20 * 20 * 2
    assert f.sum() == info["n_drop"] + info["n_film"]
    assert info["n_drop"] == pytest.approx(math.pi / 6 * 10 ** 3, rel=0.1)
    assert s.box.periodic.tolist() == [True, True, False]
    assert np.all(s.x[w, 2] < 0) and np.all(s.x[w, 2] > -3 * der.dx)
    drop = s.v[:, 2] < 0
    assert np.allclose(s.v[drop, 2], -1.8) and drop.sum() == info["n_drop"]
    # the drop starts one gap (dx) above the film, and is centred on the trough axis
    assert s.x[drop, 2].min() - 0.5 * der.dx >= info["film_top"] + der.dx - 1e-12
    assert np.allclose(s.x[drop, :2].mean(0), info["centre"])
    assert info["weber"] == pytest.approx(985 * 1.8 ** 2 * 3e-3 / 0.03505)
    out = tmp_path / "tiny.h5"
    status, msg, sim = run(cfg, out=str(out), progress=False)
    assert status == "ok" and sim.state.step >= 1
    res = crown.measure_crown(str(out))
    assert res["status"] == "ok" and len(res["series"]["t"]) == 2
    assert res["fit"] is None and "fewer than 4" in res["fit_error"]
    assert set(res["tracked"]) == {"p1", "p2"}


def test_scene_rejects_unresolved_film():
    bad = dict(TINY, geometry={"film_thickness": 4.0e-4, "trough_width": 6.0e-3})
    with pytest.raises(config.ConfigError, match="film_thickness"):
        config.resolve(bad)


def test_run_speed_and_projection():
    timings = {"neighbours": 4.0, "forces": 2.0, "ppe_assemble": 1.0, "ppe_solve": 2.0,
               "integrate": 0.5, "output": 0.5}
    log = {"step": np.arange(1, 10), "ppe_iterations": np.full(9, 20.0),
           "neighbours_mean": np.full(9, 100.0), "max_speed": np.linspace(1, 2, 9)}
    sp = crown.run_speed(timings, log, 1000, 600)
    assert sp["steps"] == 9 and sp["wall_s"] == 10.0
    assert sp["particle_steps_per_s"] == pytest.approx(1000.0)  # 10 steps incl. the first
    assert sp["phase_fraction"]["neighbours"] == pytest.approx(0.4)
    ref = {"t": np.arange(1, 101) * 1e-5, "dt": np.full(100, 1e-5), "h": 2e-4,
           "ppe_iterations": np.r_[np.full(10, 10.0), np.full(90, 30.0)]}
    target = {"particles": 10000, "fluid_particles": 6000, "h": 1e-4, "t_end": 2e-3}
    pr = crown.project_run(sp, ref, target, threads=10, efficiency=(0.5, 1.0))
    # 100 steps to 1 ms and 100 more to 2 ms at the last dt, both doubled by h ratio
    assert pr["steps"] == pytest.approx(400.0)
    # PPE solve share × (mean 28 / first 9 steps' mean 10), per fluid particle-step
    per_fp = (0.4 + 0.2 + 0.1 + 0.05 + 0.2 * 2.8) / 600
    assert pr["s_per_fluid_particle_step"] == pytest.approx(per_fp)
    assert pr["wall_s_1thread"] == pytest.approx(400 * per_fp * 6000)
    assert pr["wall_s_threads"] == pytest.approx([pr["wall_s_1thread"] / 10,
                                                  pr["wall_s_1thread"] / 5])
