"""File-level capillary metrics (`isph measure oscillation|fluctuation|contact_angle|rise|
laplace`) on synthetic run files whose answer is known, plus the Kirkwood–Buff λ check on
a lattice slab.  No time stepping: fast.
"""
import json
import math

import numpy as np
import pytest

from isph import config
from isph.cli import main
from isph.io import Frame, RunFile
from isph.kinds import FLUID, WALL
from isph.measure import METRICS
from isph.measure.capillary import slab_surface_tension
from isph.run import build
from isph.scenes.base import centred_lattice
from isph.setup import derive

KEYS = {
    "oscillation": ["period", "period_exact", "period_error", "sigma_measured", "overdamped",
                    "period_err", "decay_rate", "decay_rate_exact", "R"],
    "contact_angle": ["angle_paper", "angle_capfit", "angle_expected", "error_deg",
                      "error_capfit_deg", "angle_paper_late_mean", "n_below_wall", "wall_gap",
                      "detached", "wall_standoff"],
    "rise": ["height_bottom", "height_mean", "jurin_bottom", "jurin_mean", "error",
             "error_bottom", "outer_level", "paper_analytic", "paper_sph"],
    "laplace": ["dp", "dp_exact", "error", "p_centre_raw", "p_virial", "p_virial_implied",
                "sigma_implied"],
    "fluctuation": ["t", "fluctuation", "fluctuation_mean"],
}


def write_run(path, cfg, frames):
    """frames: list of (t, x, v, p_phys, kind); p_raw = p_phys − P_v on the fluid."""
    der = derive(cfg)
    w = RunFile(path, cfg, cfg["scene"], cfg["dim"])
    for k, (t, x, v, p, kind) in enumerate(frames):
        p_raw = p.copy()
        p_raw[kind == FLUID] -= der.p_virial
        w.write_frame(Frame(t=t, step=k, dt=0.01, x=x, v=v, p=p, p_raw=p_raw, kind=kind,
                            id=np.arange(len(x)), a=np.zeros_like(x), a_star=np.zeros_like(x)))
    w.finish("ok")
    return der


def test_metrics_registered():
    for name in KEYS:
        assert name in METRICS


def _ellipse_frames(cfg, T, gamma, eps, n=240, t_end=7.0):
    """A lattice disc stretched area-preservingly: a_x/R = 1 + ε e^{−γt} cos(2πt/T)."""
    der = derive(cfg)
    R = 0.9
    x0 = centred_lattice(R, der.dx, 2)
    x0 = x0[(x0 ** 2).sum(1) < R * R]
    kind = np.full(len(x0), FLUID, dtype=np.int8)
    out = []
    for t in np.linspace(0.0, t_end, n):
        s = 1.0 + eps * math.exp(-gamma * t) * math.cos(2 * math.pi * t / T)
        x = x0 * np.array([s, 1.0 / s])
        out.append((t, x, np.zeros_like(x), np.zeros(len(x)), kind))
    return out


def test_oscillation_metric_recovers_period_sigma_and_decay(tmp_path):
    cfg = config.resolve({"scene": "oscillating_drop"}, {"numerics.dx": 0.05})
    T, gamma = 2.5, 0.15
    path = str(tmp_path / "osc.h5")
    write_run(path, cfg, _ellipse_frames(cfg, T, gamma, 0.1))
    r = METRICS["oscillation"](path)
    for k in KEYS["oscillation"] + ["period_halfcycle"]:
        assert k in r
    assert r["period"] == pytest.approx(T, rel=0.005)
    assert not r["overdamped"]
    # σ from Eq. 26 inverted with the particles' equal-area radius
    R = r["R"]
    assert r["sigma_measured"] == pytest.approx(2 * math.pi ** 2 * R ** 3 / (3 * T ** 2), rel=0.01)
    assert r["period_error"] == pytest.approx(T / r["period_exact"] - 1, abs=0.01)
    # the nonlinear reference of the paper's initial ellipse (A/B = 2.0/1.6)
    assert r["period_nonlinear"] == pytest.approx(1.009623 * r["period_exact"], rel=1e-5)
    assert r["period_error_nonlinear"] == pytest.approx(r["period"] / r["period_nonlinear"] - 1,
                                                        rel=1e-12)
    # envelope of a_x − a_y ≈ 2εR e^{−γt} (to O(ε²)): rate within 10 %
    assert r["decay_rate"] == pytest.approx(gamma, rel=0.1)
    assert r["decay_rate_exact"] == pytest.approx(4 * 0.001 / R ** 2, rel=1e-9)
    # the damped-sine fit reads the same record: period and rate of the one damped mode
    assert r["period_fit"] == pytest.approx(T, rel=0.005) and r["period_fit_err"] > 0
    assert r["period_fit_error"] == pytest.approx(r["period_fit"] / r["period_exact"] - 1,
                                                  rel=1e-12)
    assert r["decay_rate_fit"] == pytest.approx(gamma, rel=0.05)
    assert r["period_undamped_fit"] == pytest.approx(
        2 * math.pi / math.hypot(2 * math.pi / r["period_fit"], r["decay_rate_fit"]), rel=1e-9)
    assert r["fit_message"] == ""
    # and so does the viscous + dry-friction fit (its period is the undamped one,
    # 2π/√(ω² + γ²)); its γ and x_c trade against each other on the record's second
    # harmonic (a_x − a_y is not exactly a damped cosine): measured γ 0.119 ± 0.036,
    # x_c/R 0.0024 ± 0.0028, so both are checked within two of their errors
    assert r["period_friction_fit"] == pytest.approx(
        2 * math.pi / math.hypot(2 * math.pi / T, gamma), rel=0.005)
    assert abs(r["friction_fit_rate"] - gamma) < 2 * r["friction_fit_rate_err"]
    assert abs(r["friction_fit_band"]) < 2 * r["friction_fit_band_err"]
    assert r["friction_fit_arrest_time"] is None
    assert r["friction_fit_message"] == ""


def test_oscillation_metric_overdamped(tmp_path):
    """A drop that relaxes without overshoot: no period is invented."""
    cfg = config.resolve({"scene": "oscillating_drop"}, {"numerics.dx": 0.05})
    frames = _ellipse_frames(cfg, 1e9, 0.0, 0.1, n=60)  # cos ≈ 1: stays stretched…
    for k, (t, x, v, p, kind) in enumerate(frames):  # …then decays monotonically
        s = 1.0 + 0.1 * math.exp(-2.0 * t)
        c = centred_lattice(0.9, 0.05, 2)
        c = c[(c ** 2).sum(1) < 0.81]
        frames[k] = (t, c * np.array([s, 1 / s]), v, p, kind)
    path = str(tmp_path / "od.h5")
    write_run(path, cfg, frames)
    r = METRICS["oscillation"](path)
    assert r["overdamped"] is True
    assert r["period"] is None and r["sigma_measured"] is None
    assert r["period_message"]
    assert r["period_fit"] is None and r["decay_rate_fit"] is None and r["fit_message"]
    assert r["period_friction_fit"] is None and r["friction_fit_message"]
    json.dumps(r)  # no NaN sneaks into the JSON


def test_laplace_metric(tmp_path):
    cfg = config.resolve({"scene": "static_drop"}, {"numerics.dx": 0.05})
    der, s = build(cfg)
    R = s.info["R"]
    frames = []
    for t in np.linspace(0, 10, 21):
        p = np.full(len(s.x), 1.0 / R)  # physical pressure σ/R everywhere inside
        frames.append((t, s.x, np.zeros_like(s.x), p, s.kind))
    path = str(tmp_path / "lap.h5")
    write_run(path, cfg, frames)
    r = METRICS["laplace"](path)
    assert r["dp_exact"] == pytest.approx(1.0 / R)
    assert r["error"] == pytest.approx(0.0, abs=1e-12)
    assert r["p_virial_implied"] == pytest.approx(der.p_virial)
    assert r["p_centre_raw"] == pytest.approx(1.0 / R - der.p_virial)
    assert r["sigma_implied"] == pytest.approx(1.0)


def test_laplace_metric_of_a_bubble(tmp_path):
    """Liquid at the physical pressure −σ/R beyond 2h of the hole and +5 nearer (the
    surface layer): the metric reads −σ/R from the far liquid only, σ_implied = σ."""
    cfg = config.resolve({"scene": "static_drop", "geometry": {"shape": "bubble", "side": 0.8}},
                         {"numerics.dx": 0.05, "numerics.h_ratio": 3.0})
    der, s = build(cfg)
    R = s.info["R"]
    r = np.sqrt(np.sum(s.x ** 2, axis=1))
    p = np.where(r > R + 2.0 * der.h, -1.0 / R, 5.0)
    path = str(tmp_path / "bub.h5")
    write_run(path, cfg, [(t, s.x, np.zeros_like(s.x), p, s.kind) for t in np.linspace(0, 10, 11)])
    m = METRICS["laplace"](path)
    assert m["R"] == pytest.approx(R)
    assert m["dp_exact"] == pytest.approx(-1.0 / R)
    assert m["error"] == pytest.approx(0.0, abs=1e-12)
    assert m["sigma_implied"] == pytest.approx(1.0)
    assert m["p_virial_implied"] == pytest.approx(der.p_virial)


@pytest.mark.parametrize("hr", [3.0, 3.75])
def test_kirkwood_buff_lambda_on_a_lattice_slab(hr):
    """σ of Eqs. 20–21 (λ by quadrature) against the pair-force stress summed over a
    perfect lattice slab: they agree within 3 % (measured 0.981 at h/Δx = 3, 1.021 at
    3.75: the lattice sum vs the continuum integral).  With zero ISPH pressure the SPH
    pressure term adds nothing."""
    cfg = config.resolve({"scene": "static_drop", "geometry": {"shape": "slab"}},
                         {"numerics.dx": 0.05, "numerics.h_ratio": hr})
    der, s = build(cfg)
    st = slab_surface_tension(s.x, np.zeros(len(s.x)), float(s.box.lengths[0]), der)
    assert st["pair"] == pytest.approx(1.0, abs=0.03)
    assert st["pressure"] == 0.0


def test_slab_pressure_contribution_sign():
    """A uniform ISPH pressure P up to a sharp surface makes the symmetric SPH pressure
    force a repulsive pair force: it *lowers* σ, by 2P∫r²W dr ≈ 0.21 P h in 2D
    (Wendland C2; lattice sum within 10 %)."""
    cfg = config.resolve({"scene": "static_drop", "geometry": {"shape": "slab"}},
                         {"numerics.dx": 0.05, "numerics.h_ratio": 3.0})
    der, s = build(cfg)
    P = 10.0
    st = slab_surface_tension(s.x, np.full(len(s.x), P), float(s.box.lengths[0]), der)
    assert st["pressure"] == pytest.approx(-0.2122 * P * der.h, rel=0.1)


def _cap(theta_deg, R, dx, dim):
    """Lattice points inside a circular/spherical cap of contact angle θ on z = 0."""
    th = math.radians(theta_deg)
    zc = -R * math.cos(th)
    x = centred_lattice(R + abs(zc), dx, dim)
    x = x[x[:, -1] > 0]
    c = np.zeros(dim)
    c[-1] = zc
    return x[np.linalg.norm(x - c, axis=1) < R]


@pytest.mark.parametrize("theta", [60.0, 120.0])
def test_contact_angle_metric_on_a_cap(tmp_path, theta):
    """Cap fit within 3° (module doc: ≈ 0.5Δx/(R sin θ) rad); the paper's six-particle
    line is the array function's, unchanged (on a staircase it is off by up to ~15°:
    104.7° for this 120° cap, 2D, R = 24Δx)."""
    from isph.measure.contact_angle import contact_angle_paper
    cfg = config.resolve({"scene": "sessile_drop", "wall": {"contact_angle_deg": theta}},
                         {"numerics.dx": 0.05})
    der, s = build(cfg)
    cap = _cap(theta, 1.2, der.dx, 2)
    wall = s.x[s.kind == WALL]
    x = np.concatenate([cap, wall])
    kind = np.concatenate([np.full(len(cap), FLUID), np.full(len(wall), WALL)]).astype(np.int8)
    frames = [(t, x, np.zeros_like(x), np.zeros(len(x)), kind) for t in (0.0, 1.0, 2.0)]
    path = str(tmp_path / "cap.h5")
    write_run(path, cfg, frames)
    r = METRICS["contact_angle"](path)
    assert r["angle_expected"] == theta
    assert r["angle_capfit"] == pytest.approx(theta, abs=3.0)
    assert r["angle_paper"] == pytest.approx(contact_angle_paper(cap, 0.0, der.dx, der.h).angle)
    assert r["error_deg"] == pytest.approx(r["angle_paper"] - theta)
    assert r["n_below_wall"] == 0 and not r["detached"]
    assert r["wall_gap"] == pytest.approx(0.0, abs=1e-12)
    assert r["wall_standoff"] == pytest.approx(1.0, abs=1e-9)     # lattice: first row at Δx


def test_wall_standoff_of_a_lifted_drop(tmp_path):
    """The same cap lifted 0.7 Δx off the wall lattice: its first row rests 1.7 Δx from
    the nearest wall particle."""
    cfg = config.resolve({"scene": "sessile_drop", "wall": {"contact_angle_deg": 90.0}},
                         {"numerics.dx": 0.05})
    der, s = build(cfg)
    cap = _cap(90.0, 1.2, der.dx, 2) + np.array([0.0, 0.7 * der.dx])
    wall = s.x[s.kind == WALL]
    x = np.concatenate([cap, wall])
    kind = np.concatenate([np.full(len(cap), FLUID), np.full(len(wall), WALL)]).astype(np.int8)
    path = str(tmp_path / "lifted.h5")
    write_run(path, cfg, [(t, x, np.zeros_like(x), np.zeros(len(x)), kind) for t in (0.0, 1.0)])
    assert METRICS["contact_angle"](path)["wall_standoff"] == pytest.approx(1.7, abs=1e-9)


def test_rise_metric_on_a_flat_column(tmp_path):
    """Reservoir at y = D' and a flat column 2 mm higher in the slot: both heights 2 mm
    (± Δx/2, the strip tops), compared with Jurin for the configured liquid."""
    dx = 6.25e-5
    cfg = config.resolve({"scene": "capillary_rise", "initial": {"column_height": 2e-3}},
                         {"numerics.dx": dx})
    der, s = build(cfg)
    path = str(tmp_path / "rise.h5")
    write_run(path, cfg, [(t, s.x, np.zeros_like(s.x), np.zeros(len(s.x)), s.kind)
                          for t in (0.0, 0.1)])
    r = METRICS["rise"](path)
    assert r["outer_level"] == pytest.approx(1e-3, abs=1e-9)
    assert r["height_bottom"] == pytest.approx(2e-3, abs=1e-9)
    assert r["height_mean"] == pytest.approx(2e-3, abs=1e-9)
    assert r["jurin_bottom"] == pytest.approx(5.0108e-3, rel=1e-3)
    assert r["error"] == pytest.approx(2e-3 / r["jurin_mean"] - 1)
    assert r["paper_analytic"] == pytest.approx(5.01e-3)
    assert r["paper_sph"] == pytest.approx(5.12e-3)
    # 8 strips across the slot: too few to fit a meniscus (MENISCUS_MIN_STRIPS)
    assert r["meniscus_theta_deg"] is None and r["sigma_meniscus"] is None
    assert r["meniscus_theta_series_deg"] == [None, None]
    assert r["sigma_meniscus_ratio_series"] == [None, None]
    # the flat reservoir meets the plates' outer faces at its own level: 90°
    assert r["outer_contact_height"] == pytest.approx(0.0, abs=1e-9)
    assert r["outer_theta_deg"] == pytest.approx(90.0, abs=1e-3)
    assert r["in_plates"] == 0.0 and r["in_plates_depth_max"] == 0.0


def test_rise_metric_counts_liquid_inside_the_plates(tmp_path):
    """Two liquid particles moved into the right plate, 0.6 Δx and 2 Δx past its inner
    face (the plate is 7 Δx thick at h/Δx 3.5), in the last frame only: in_plates is the
    late mean per frame (late: t ≥ 0.75 t_last, the last of frames 0, 0.05, 0.1 — one
    frame), depth the deepest."""
    dx = 6.25e-5
    cfg = config.resolve({"scene": "capillary_rise", "initial": {"column_height": 2e-3}},
                         {"numerics.dx": dx})
    der, s = build(cfg)
    w = cfg["geometry.width"]
    x1 = s.x.copy()
    rows = np.flatnonzero((s.kind == FLUID) & (np.abs(s.x[:, 0]) < 0.5 * w))[:2]
    x1[rows, 0] = 0.5 * w + np.array([0.6, 2.0]) * dx
    x1[rows, 1] = 2.5e-3
    frames = [(0.0, s.x, np.zeros_like(s.x), np.zeros(len(s.x)), s.kind),
              (0.05, s.x, np.zeros_like(s.x), np.zeros(len(s.x)), s.kind),
              (0.1, x1, np.zeros_like(x1), np.zeros(len(x1)), s.kind)]
    path = str(tmp_path / "rise.h5")
    write_run(path, cfg, frames)
    r = METRICS["rise"](path)
    assert r["in_plates"] == 2.0
    assert r["in_plates_depth_max"] == pytest.approx(2.0)


def _meniscus_run(path, thetas, hb=1.8e-3):
    """A rise file whose frames (t = 0, 0.1, ...) hold a column whose strips end exactly
    on a circular meniscus of thetas[k] (paper Δx, w = 16 Δx), its bottom hb above the
    reservoir; returns (der, curvature of the last frame's arc)."""
    dx = 3.125e-5
    cfg = config.resolve({"scene": "capillary_rise", "initial": {"column_height": 2e-3}},
                         {"numerics.dx": dx})
    der, s = build(cfg)
    w, level = 5e-4, 1e-3
    slot = (s.kind == FLUID) & (np.abs(s.x[:, 0]) < 0.5 * w)
    keep = ~slot
    frames = []
    for n, theta in enumerate(thetas):
        k = 2.0 * np.cos(np.radians(theta)) / w
        cols = []
        for xc in np.unique(s.x[slot, 0]):
            top = level + hb + k * xc ** 2 / (1.0 + np.sqrt(1.0 - (k * xc) ** 2))
            ys = np.arange(s.x[slot, 1].min(), top - 0.5 * dx, dx)
            cols.append(np.column_stack([np.full(ys.size + 1, xc), np.r_[ys, top - 0.5 * dx]]))
        x = np.vstack([s.x[keep]] + cols)
        kind = np.r_[s.kind[keep], np.full(len(x) - np.count_nonzero(keep), FLUID, dtype=np.int8)]
        frames.append((0.1 * n, x, np.zeros_like(x), np.zeros(len(x)), kind))
    write_run(path, cfg, frames)
    return der, k


def test_rise_metric_splits_a_meniscus_into_angle_and_tension(tmp_path):
    """A column whose strips end exactly on a circular meniscus of 35° (paper Δx, w = 16
    Δx), its bottom 1.8 mm above the reservoir: the fit returns 35° and the tension
    σ_m = ρ g h_b / k of that arc, and error_bottom = (σ_m/σ)(cos θ_m/cos θ) − 1."""
    dx, hb, theta = 3.125e-5, 1.8e-3, 35.0
    path = str(tmp_path / "men.h5")
    der, k = _meniscus_run(path, [theta, theta], hb)
    r = METRICS["rise"](path)
    assert r["height_bottom"] == pytest.approx(hb, abs=0.5 * dx)   # the centre strips' top
    assert r["meniscus_theta_deg"] == pytest.approx(theta, abs=1e-3)
    assert r["meniscus_radius"] == pytest.approx(1.0 / k, rel=1e-5)
    assert r["sigma_meniscus"] == pytest.approx(der.rho * 9.81 * hb / k, rel=1e-6)
    assert r["sigma_meniscus_ratio"] == pytest.approx(r["sigma_meniscus"] / der.sigma)
    lo, hi = r["meniscus_theta_range_deg"]
    assert lo == pytest.approx(theta, abs=1e-3) and hi == pytest.approx(theta, abs=1e-3)
    predicted = r["sigma_meniscus_ratio"] * np.cos(np.radians(r["meniscus_theta_deg"])) \
        / np.cos(np.radians(30.0)) - 1.0
    assert r["error_bottom"] == pytest.approx(predicted, abs=0.5 * dx / r["jurin_bottom"])


def test_rise_metric_fits_each_frame_meniscus_on_its_own(tmp_path):
    """Frames whose menisci are arcs of 35°, 45° and 30° with the same bottom: the series
    read each frame's angle and tension ρ g h_b / k (∝ 1/cos θ), while the late-frame
    keys read the last frame only (late: t ≥ 0.75 t_last)."""
    hb, thetas = 1.8e-3, [35.0, 45.0, 30.0]
    path = str(tmp_path / "men3.h5")
    der, _ = _meniscus_run(path, thetas, hb)
    r = METRICS["rise"](path)
    assert r["meniscus_theta_series_deg"] == pytest.approx(thetas, abs=1e-3)
    w = 5e-4
    sig = [der.rho * 9.81 * hb * w / (2.0 * np.cos(np.radians(t))) / der.sigma for t in thetas]
    assert r["sigma_meniscus_ratio_series"] == pytest.approx(sig, rel=1e-3)
    assert r["meniscus_theta_deg"] == pytest.approx(30.0, abs=1e-3)


def test_fluctuation_metric_matches_array_function(tmp_path):
    from isph.measure.fluctuation import fluctuation_energy
    cfg = config.resolve({"scene": "oscillating_drop"}, {"numerics.dx": 0.1})
    der, s = build(cfg)
    rng = np.random.default_rng(1)
    frames = []
    for t in (0.0, 0.5, 1.0):
        v = t * (np.column_stack([-s.x[:, 0], s.x[:, 1]]) + 0.3 * rng.normal(size=s.x.shape))
        frames.append((t, s.x, v, np.zeros(len(s.x)), s.kind))
    path = str(tmp_path / "fl.h5")
    write_run(path, cfg, frames)
    r = METRICS["fluctuation"](path)
    assert r["fluctuation"][0] is None  # at rest: Ê′ undefined, not 0
    ref = fluctuation_energy(s.x, frames[2][2], der.m, der.rho, der.h, 2)
    assert r["fluctuation"][2] == pytest.approx(ref)


def test_cli_measure_json(tmp_path, capsys):
    cfg = config.resolve({"scene": "oscillating_drop"}, {"numerics.dx": 0.05})
    path = str(tmp_path / "osc.h5")
    write_run(path, cfg, _ellipse_frames(cfg, 2.5, 0.1, 0.1, n=120))
    assert main(["measure", "oscillation", path, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["period"] == pytest.approx(2.5, rel=0.01)
