"""Capillary scenes: geometry, lattice, references and config checks (no time stepping).

References: paper §3.1–3.3; REFERENCES.md (Rayleigh, Young–Laplace, Jurin).
"""
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from isph import config
from isph.kinds import FLUID, WALL
from isph.run import build
from isph.scenes import capillary_rise, oscillating_drop, sessile_drop

SCENES = Path(__file__).resolve().parents[1] / "config" / "scenes"
YAMLS = ["oscillating_drop", "oscillating_drop_3d", "static_drop", "static_drop_3d",
         "sessile_drop", "sessile_drop_3d", "capillary_rise"]


def _build(raw, **over):
    cfg = config.resolve(raw, over)
    der, setup = build(cfg)
    return cfg, der, setup


def _min_distance(x, box):
    per = box.periodic[: x.shape[1]]
    if np.any(per):
        L = box.lengths[: x.shape[1]].copy()
        xw = x - box.lo[: x.shape[1]]
        xw[:, per] = np.mod(xw[:, per], L[per])
        xw[:, ~per] -= xw[:, ~per].min(0)
        L[~per] = xw[:, ~per].max(0) + 10.0
        tree = cKDTree(xw, boxsize=L)
    else:
        xw = x
        tree = cKDTree(x)
    d, _ = tree.query(xw, k=2)
    return d[:, 1].min()


@pytest.mark.parametrize("name", YAMLS)
def test_yaml_builds_on_lattice(name):
    """Every scene file resolves, builds, puts fluid first and never doubles a particle."""
    cfg = config.load(SCENES / f"{name}.yaml")
    # coarser copies of the 3D / large scenes keep this fast; geometry is the same
    over = {}
    if cfg["dim"] == 3 or name == "capillary_rise":
        over["numerics.dx"] = 2.0 * cfg["numerics.dx"]
        if name == "capillary_rise":
            over["numerics.dx"] = 6.25e-5
    cfg = config.load(SCENES / f"{name}.yaml", over)
    der, s = build(cfg)
    nf = int(np.sum(s.kind == FLUID))
    assert nf > 100
    assert np.all(s.kind[:nf] == FLUID)
    assert _min_distance(s.x, s.box) > 0.99 * der.dx
    assert np.all(s.v == 0.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_oscillating_drop_geometry(dim):
    """Semi-axes A/2 and B/2 (axis *lengths* read as diameters); R of equal area/volume."""
    cfg, der, s = _build({"scene": "oscillating_drop", "dim": dim}, **{"numerics.dx": 0.05})
    x = s.x
    ext = 0.5 * (x.max(0) - x.min(0)) + 0.5 * der.dx
    assert ext[0] == pytest.approx(1.0, abs=0.5 * der.dx)
    assert np.allclose(ext[1:], 0.8, atol=0.5 * der.dx)
    R = s.info["R"]
    R_exact = math.sqrt(0.8) if dim == 2 else 0.64 ** (1 / 3)
    assert R == pytest.approx(R_exact, rel=0.01)  # lattice staircase, 1 % at A/dx = 40
    assert abs(x.mean(0)).max() < 1e-12  # centred


def test_rayleigh_reference_numbers():
    """Eq. 26: T = 2π√(ρR³/(6σ)); Eq. 27: T = π√(ρR³/(2σ)); Lamb 4ν/R², 5ν/R²."""
    e2 = oscillating_drop.exact(1.0, 1.0, 1.0, 0.01, 2)
    e3 = oscillating_drop.exact(1.0, 1.0, 1.0, 0.01, 3)
    assert e2["period"] == pytest.approx(2 * math.pi / math.sqrt(6))
    assert e3["period"] == pytest.approx(math.pi / math.sqrt(2))
    assert e2["decay_rate"] == pytest.approx(0.04)
    assert e3["decay_rate"] == pytest.approx(0.05)
    assert oscillating_drop.exact(1.0, 1.0, 1.0, 0.0, 2)["decay_rate"] == 0.0


def test_oscillating_drop_config_checks():
    with pytest.raises(config.ConfigError, match="geometry.minor"):
        config.resolve({"scene": "oscillating_drop", "geometry": {"major": 1.0, "minor": 1.5}})
    with pytest.raises(config.ConfigError, match="fluid.sigma"):
        config.resolve({"scene": "oscillating_drop", "fluid": {"sigma": 0.0}})


@pytest.mark.parametrize("dim", [2, 3])
def test_static_drop_square_and_slab(dim):
    cfg, der, s = _build({"scene": "static_drop", "dim": dim},
                         **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0})
    n = round(1.6 / 0.1)
    assert len(s.x) == n ** dim
    R = s.info["R"]
    assert R == pytest.approx(1.6 * (1 / math.pi if dim == 2 else 3 / (4 * math.pi)) ** (1 / dim))
    assert s.info["dp"] == pytest.approx((dim - 1) * 1.0 / R)
    cfg, der, s = _build({"scene": "static_drop", "dim": dim, "geometry": {"shape": "slab"}},
                         **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0})
    assert list(s.box.periodic[:dim]) == [True] * (dim - 1) + [False]
    assert s.box.lengths[0] == pytest.approx(1.6)
    assert _min_distance(s.x, s.box) > 0.99 * der.dx  # images tile the period exactly


@pytest.mark.parametrize("dim", [2, 3])
def test_static_drop_bubble(dim):
    """A square/cube hole of side L in a periodic box of side L + 16h (auto) or
    geometry.box: the images tile, the hole holds the missing volume, the reference is
    the liquid's suction −(d − 1)σ/R."""
    dx, hr, L = 0.1, 3.0, 0.8
    cfg, der, s = _build({"scene": "static_drop", "dim": dim, "geometry": {"shape": "bubble",
                                                                         "side": L}},
                         **{"numerics.dx": dx, "numerics.h_ratio": hr})
    B = round((L + 16 * hr * dx) / dx) * dx
    assert list(s.box.periodic[:dim]) == [True] * dim
    assert s.box.lengths[0] == pytest.approx(B)
    assert len(s.x) == round((B / dx) ** dim - (L / dx) ** dim)
    assert not np.any(np.all(np.abs(s.x) < 0.5 * L, axis=1))          # the hole is empty
    assert _min_distance(s.x, s.box) > 0.99 * dx
    R = s.info["R"]
    assert R == pytest.approx(L * (1 / math.pi if dim == 2 else 3 / (4 * math.pi)) ** (1 / dim))
    assert s.info["dp"] == pytest.approx(-(dim - 1) * 1.0 / R)
    _, _, s = _build({"scene": "static_drop", "dim": dim,
                      "geometry": {"shape": "bubble", "side": L, "box": 8.0}},
                     **{"numerics.dx": dx, "numerics.h_ratio": hr})
    assert s.box.lengths[0] == pytest.approx(8.0)


@pytest.mark.parametrize("theta0", [35.0, 140.0])
def test_sessile_initial_cap_angle(theta0):
    """geometry.initial_angle_deg: a cap meeting the wall at θ₀ with the semicircle's
    area (to the lattice's resolution), on a wall wide enough for it."""
    R0, dx = 1.0, 0.05
    cfg, der, s = _build({"scene": "sessile_drop", "geometry": {"initial_angle_deg": theta0}},
                         **{"numerics.dx": dx, "numerics.h_ratio": 3.0})
    f = s.kind == FLUID
    assert np.count_nonzero(f) * dx * dx == pytest.approx(0.5 * math.pi * R0 ** 2, rel=0.03)
    cap = sessile_drop.exact(0.5 * math.pi * R0 ** 2, theta0, 2)
    widest = cap["base"] if theta0 <= 90.0 else cap["radius"]   # past 90° the equator
    assert s.x[f, 0].max() == pytest.approx(widest, abs=dx)
    assert s.x[f, 1].max() == pytest.approx(cap["height"], abs=dx)
    base = s.x[f & (s.x[:, 1] < dx), 0].max()                    # the row on the wall
    assert base == pytest.approx(cap["base"], abs=dx)
    assert s.x[~f, 0].max() > widest + 2 * der.h
    with pytest.raises(config.ConfigError, match="initial_angle_deg"):
        _build({"scene": "sessile_drop", "geometry": {"initial_angle_deg": 200.0}})
    with pytest.raises(config.ConfigError, match="initial_angle_deg"):
        _build({"scene": "sessile_drop", "geometry": {"initial_angle_deg": 40.0, "shape": "film"}})


def test_static_drop_bubble_bad_input():
    with pytest.raises(config.ConfigError, match="geometry.box"):
        _build({"scene": "static_drop", "geometry": {"box": 5.0}}, **{"numerics.dx": 0.1})
    with pytest.raises(config.ConfigError, match="geometry.box"):    # box − hole < 8h
        _build({"scene": "static_drop", "geometry": {"shape": "bubble", "side": 0.8, "box": 2.0}},
               **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0})
    with pytest.raises(config.ConfigError, match="geometry.side"):   # hole of one cell
        _build({"scene": "static_drop", "geometry": {"shape": "bubble", "side": 0.15}},
               **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0})


@pytest.mark.parametrize("theta", [30.0, 60.0, 90.0, 150.0])
@pytest.mark.parametrize("dim", [2, 3])
def test_sessile_cap_reference(theta, dim):
    """Equilibrium cap of the drop's area/volume: cap_volume(R, θ) gives it back; at 90°
    the cap is the initial semicircle/hemisphere."""
    vol = math.pi / 2 if dim == 2 else 2 * math.pi / 3  # R0 = 1
    ex = sessile_drop.exact(vol, theta, dim)
    th = math.radians(theta)
    assert sessile_drop.cap_volume(ex["radius"], th, dim) == pytest.approx(vol)
    assert ex["base"] == pytest.approx(ex["radius"] * math.sin(th))
    if theta == 90.0:
        assert ex["radius"] == pytest.approx(1.0)
        assert ex["height"] == pytest.approx(1.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_sessile_wall_fills_kernel_and_base(dim):
    dx = 0.1
    cfg, der, s = _build({"scene": "sessile_drop", "dim": dim},
                         **{"numerics.dx": dx, "numerics.h_ratio": 3.0,
                            "wall.contact_angle_deg": 30.0})
    wall = s.x[s.kind == WALL]
    fluid = s.x[s.kind == FLUID]
    assert wall[:, -1].max() == pytest.approx(-0.5 * dx)
    assert -wall[:, -1].min() + 0.5 * dx >= 2.0 * der.h  # kernel support filled
    assert fluid[:, -1].min() == pytest.approx(0.5 * dx)
    half = wall[:, 0].max() + 0.5 * dx
    assert half >= 1.5 * s.info["base"]  # the spread drop stays on the wall
    assert np.all(np.linalg.norm(fluid, axis=1) < 1.0)


def test_capillary_rise_layout_and_liquid():
    """Plates thick enough for the kernel; the chosen liquid reproduces the paper's
    analytical 5.01 mm at w = 0.50 mm; l_c ≈ 1.2 mm."""
    cfg, der, s = _build({"scene": "capillary_rise"}, **{"numerics.dx": 6.25e-5})
    lay = capillary_rise.layout(cfg, der)
    assert lay["plate_thickness"] >= 2.0 * der.h
    assert lay["capillary_length"] == pytest.approx(1.2027e-3, rel=1e-3)
    assert lay["jurin"] == pytest.approx(5.01e-3, abs=0.005e-3)
    ex = capillary_rise.exact(0.01419, 30.0, 1000.0, 9.81, 1.0e-3)
    assert ex["height_bottom"] == pytest.approx(2.505e-3, rel=1e-3)
    assert ex["height_mean"] > ex["height_bottom"]  # θ < 90°: meniscus adds liquid
    fluid = s.x[s.kind == FLUID]
    w, t = lay["width"], lay["plate_thickness"]
    in_plate = ((np.abs(fluid[:, 0]) > 0.5 * w) & (np.abs(fluid[:, 0]) < 0.5 * w + t)
                & (fluid[:, 1] > 1e-3 - 5e-4))
    assert not np.any(in_plate)
    assert fluid[:, 1].max() < 1e-3  # flat start
    assert s.box.periodic[0] and not s.box.periodic[1]


def test_capillary_rise_initial_column_and_checks():
    cfg, der, s = _build({"scene": "capillary_rise", "initial": {"column_height": 1e-3}},
                         **{"numerics.dx": 6.25e-5})
    fluid = s.x[s.kind == FLUID]
    top_in = fluid[np.abs(fluid[:, 0]) < 2.5e-4, 1].max()
    assert top_in == pytest.approx(2e-3 - 0.5 * 6.25e-5)
    with pytest.raises(config.ConfigError, match="whole number"):
        config.resolve({"scene": "capillary_rise", "geometry": {"width": 5.1e-4}},
                       {"numerics.dx": 6.25e-5})
    with pytest.raises(config.ConfigError, match="immersion"):
        config.resolve({"scene": "capillary_rise", "geometry": {"immersion": 1e-3}})
    with pytest.raises(config.ConfigError, match="gravity"):
        config.resolve({"scene": "capillary_rise", "gravity": [0.0, 0.0]})
