"""initial.packing relaxed (isph/packing.py): same particles, same region, no lattice."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from isph import config, packing
from isph.config import ConfigError
from isph.kinds import FLUID
from isph.neighbors import Box
from isph.run import build

DX = 1e-4


def _cfg(**over):
    base = {"numerics.dx": DX, "numerics.h_ratio": 3.5, "geometry.width": 2.4e-3,
            "geometry.depth": 1.2e-3, "fluid.sigma": 0.01419, "gravity": [0.0, -9.81],
            "numerics.t_end": 1e-3, "output.every": 1e-3, "output.progress": False}
    base.update(over)
    return config.resolve({"scene": "hydrostatic_tank", "dim": 2}, base)


def _psi4(x, lo, hi):
    """Square-lattice bond order of the four nearest neighbours (1 on the lattice), mean
    over the particles more than 2 dx inside [lo, hi]."""
    inner = np.all((x > lo + 2 * DX) & (x < hi - 2 * DX), axis=1)
    d, j = cKDTree(x).query(x[inner], k=5)
    rel = x[j[:, 1:]] - x[inner][:, None, :]
    ang = np.arctan2(rel[..., 1], rel[..., 0])
    return float(np.abs(np.exp(4j * ang).mean(axis=1)).mean())


@pytest.mark.parametrize("periodic", [False, True])
def test_relaxed_keeps_particles_and_region_and_loses_the_lattice(periodic):
    lat = build(_cfg(**{"geometry.periodic_x": periodic}))[1]
    der, rel = build(_cfg(**{"geometry.periodic_x": periodic, "initial.packing": "relaxed"}))
    nf = int(np.sum(lat.kind == FLUID))
    # same particles, kinds and walls; only the liquid moved
    assert np.array_equal(lat.kind, rel.kind)
    np.testing.assert_array_equal(lat.x[nf:], rel.x[nf:])
    xl, xr = lat.x[:nf], rel.x[:nf]
    assert np.abs(xr - xl).max() > 0.3 * DX
    # the region: inside the lattice's cells, 0.5 dx margin, away from the walls
    lo, hi = xl.min(axis=0) - 0.5 * DX, xl.max(axis=0) + 0.5 * DX
    assert np.all(xr >= lo - 1e-12) and np.all(xr <= hi + 1e-12)
    assert cKDTree(rel.x[nf:]).query(xr)[0].min() > 0.3 * DX
    # no close pairs; the bulk kernel fill is the lattice's to 0.1 % (measured 0.01 %)
    box = rel.box
    if periodic:
        L = box.lengths[0]
        img = np.concatenate([xr, xr + [L, 0.0], xr - [L, 0.0]])
    else:
        img = xr
    assert cKDTree(img).query(xr, k=2)[0][:, 1].min() > 0.6 * DX
    info = rel.info["packing"]
    assert abs(info["fill_min"] - 1.0) < 1e-3 and abs(info["fill_max"] - 1.0) < 1e-3
    assert info["shift_last_dx"] < 0.02
    # the lattice's square order is gone (lattice: 1; measured 0.64 relaxed)
    assert _psi4(xl, lo, hi) > 0.99 and _psi4(xr, lo, hi) < 0.8


def test_relaxed_is_reproducible_per_seed():
    a = build(_cfg(**{"initial.packing": "relaxed", "initial.seed": 3}))[1].x
    b = build(_cfg(**{"initial.packing": "relaxed", "initial.seed": 3}))[1].x
    c = build(_cfg(**{"initial.packing": "relaxed", "initial.seed": 4}))[1].x
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 0.1 * DX


def test_free_surface_shell_is_the_missing_lattice_neighbourhood():
    """A 6×4 block of liquid on a wall row below it: the shell is every lattice point
    within 2h of the liquid that is neither liquid nor wall (brute force)."""
    h = 1.5
    fluid = np.array([[i + 0.5, j + 0.5] for i in range(6) for j in range(4)], dtype=float)
    wall = np.array([[i + 0.5, -j - 0.5] for i in range(-5, 11) for j in range(3)], dtype=float)
    box = Box([-20.0, -20.0], [20.0, 20.0], [False, False], 2)
    shell = packing.free_surface_shell(fluid, wall, 1.0, h, box)
    want = set()
    for i in range(-10, 16):
        for j in range(-10, 14):
            p = np.array([i + 0.5, j + 0.5])
            if np.min(np.hypot(*(fluid - p).T)) > 2 * h + 1e-9:
                continue
            if np.min(np.hypot(*(fluid - p).T)) < 0.5 or np.min(np.hypot(*(wall - p).T)) < 0.5:
                continue
            want.add((i, j))
    got = {(int(np.floor(a)), int(np.floor(b))) for a, b in shell}
    assert got == want and len(shell) == len(want)


def test_free_surface_shell_wraps_a_periodic_axis():
    h = 1.5
    fluid = np.array([[i + 0.5, j + 0.5] for i in range(8) for j in range(3)], dtype=float)
    box = Box([0.0, -20.0], [8.0, 20.0], [True, False], 2)
    shell = packing.free_surface_shell(fluid, np.empty((0, 2)), 1.0, h, box)
    # a full periodic strip: the shell is 3 rows above and 3 below, 8 wide, inside [0, 8)
    assert len(shell) == 48
    assert shell[:, 0].min() > 0 and shell[:, 0].max() < 8
    assert set(np.round(shell[:, 1] - 0.5).astype(int)) == {-3, -2, -1, 3, 4, 5}


def test_off_lattice_liquid_is_refused():
    fluid = np.array([[0.5, 0.5], [1.5, 0.5], [2.2, 0.5]])
    box = Box([-20.0, -20.0], [20.0, 20.0], [False, False], 2)
    with pytest.raises(ValueError, match="one lattice"):
        packing.free_surface_shell(fluid, np.empty((0, 2)), 1.0, 1.5, box)


@pytest.mark.parametrize("key,value", [("initial.packing", "random"), ("initial.seed", -1),
                                       ("initial.seed", 1.5)])
def test_bad_packing_keys_name_the_key(key, value):
    with pytest.raises(ConfigError, match=key):
        _cfg(**{key: value})


def test_relaxed_in_3d_keeps_a_cube_of_liquid_uniform():
    """8³ particles of a static cube, no walls: the shell surrounds it on all six faces."""
    cfg = config.resolve({"scene": "static_drop", "dim": 3}, {
        "numerics.dx": 0.1, "numerics.h_ratio": 3.0, "geometry.side": 0.8, "fluid.sigma": 1.0,
        "numerics.t_end": 0.1, "output.every": 0.1, "initial.packing": "relaxed"})
    lat = config.resolve({"scene": "static_drop", "dim": 3}, {
        "numerics.dx": 0.1, "numerics.h_ratio": 3.0, "geometry.side": 0.8, "fluid.sigma": 1.0,
        "numerics.t_end": 0.1, "output.every": 0.1})
    rel = build(cfg)[1]
    xl, xr, info = build(lat)[1].x, rel.x, rel.info["packing"]
    assert xr.shape == xl.shape == (512, 3)
    assert np.abs(xr - xl).max() > 0.03
    lo, hi = xl.min(axis=0) - 0.05, xl.max(axis=0) + 0.05
    assert np.all(xr >= lo - 1e-12) and np.all(xr <= hi + 1e-12)
    assert cKDTree(xr).query(xr, k=2)[0][:, 1].min() > 0.06
    assert abs(info["fill_min"] - 1.0) < 1e-3 and abs(info["fill_max"] - 1.0) < 1e-3
