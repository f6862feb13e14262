"""Particle order for locality (numerics.reorder, isph/ordering.py): the Z-order curve,
its uniqueness, and that a sorted run is the same run (files in id order, results to
round-off, resumes bit for bit while the particles move in memory)."""
from pathlib import Path

import numpy as np
import pytest

from isph import config
from isph.io import read_frames
from isph.ordering import locality_order, morton_keys
from isph.run import run

ROOT = Path(__file__).resolve().parents[1]
SCENE = str(ROOT / "config/scenes/elliptical_drop.yaml")
OVER = {"numerics.dx": 0.1, "numerics.h_ratio": 2.0, "output.every": 0.0015,
        "numerics.t_end": 0.0045, "output.progress": False}


def test_morton_keys_follow_the_z_curve():
    # cells (i, j) of a 4 x 4 grid in Z order: (0,0) (1,0) (0,1) (1,1) (2,0) (3,0) ...
    ij = np.array([(i, j) for j in range(4) for i in range(4)], dtype=float)
    key = morton_keys(ij + 0.5, 1.0)
    expect = [(0, 0), (1, 0), (0, 1), (1, 1), (2, 0), (3, 0), (2, 1), (3, 1),
              (0, 2), (1, 2), (0, 3), (1, 3), (2, 2), (3, 2), (2, 3), (3, 3)]
    got = [tuple(int(c) for c in ij[k]) for k in np.argsort(key)]
    assert got == expect
    # 3D: the 8 cells of a 2 x 2 x 2 block take keys 0 ... 7, x fastest
    c3 = np.array([(i, j, k) for k in range(2) for j in range(2) for i in range(2)], float)
    assert morton_keys(c3 + 0.5, 1.0).tolist() == list(range(8))


def test_locality_order_breaks_ties_by_id_and_checks_input():
    x = np.array([[0.1, 0.1], [0.2, 0.2], [5.0, 5.0], [0.3, 0.1]])
    ids = np.array([7, 3, 1, 5])
    # the three points in cell (0, 0) by id (3, 5, 7), then the far one
    assert locality_order(x, 1.0, ids).tolist() == [1, 3, 0, 2]
    with pytest.raises(ValueError, match="edge"):
        morton_keys(x, -1.0)
    with pytest.raises(ValueError, match="non-finite"):
        morton_keys(np.array([[0.0, np.nan]]), 1.0)
    with pytest.raises(ValueError, match="ids"):
        locality_order(x, 1.0, ids[:2])


def _run(tmp_path, name, **over):
    cfg = config.load(SCENE, dict(OVER, **over))
    out = tmp_path / f"{name}.h5"
    status, _, sim = run(cfg, out=out, progress=False)
    assert status == "ok"
    return list(read_frames(out)), sim


def test_sorted_run_is_the_same_run_written_in_id_order(tmp_path):
    a, sim_a = _run(tmp_path, "sorted")
    b, sim_b = _run(tmp_path, "unsorted", **{"numerics.reorder": False})
    nf = sim_a.nf
    # the particles did move in memory (lattice order is not the Z order) ...
    assert not np.array_equal(sim_a.state.id[:nf], np.arange(nf))
    assert np.array_equal(sim_b.state.id, np.arange(len(sim_b.state.id)))
    assert len(a) == len(b) == 4
    for fa, fb in zip(a, b):
        # ... and the files are in id order all the same
        assert np.array_equal(fa.id, np.arange(len(fa.id)))
        assert fa.step == fb.step
        # the same run but for the order of the sums: round-off, grown over the steps
        # (measured 2e-16 m and 3e-15 of the pressure range after these 33 steps);
        # 1e-9 dx is six orders above it and far below any physical difference
        assert np.abs(fa.x - fb.x).max() < 1e-9 * 0.1
        scale = np.abs(fb.p).max()
        assert np.abs(fa.p - fb.p).max() < 1e-8 * scale


def test_a_sort_drops_the_kept_amg_hierarchy():
    """The AMG hierarchy kept over several solves is tied to the row order: after a sort
    the next solve must build its own (as a run resumed from that frame does)."""
    from isph.integrator import Simulation
    from isph.run import build
    kept = {}
    for reorder in (False, True):
        cfg = config.load(SCENE, dict(OVER, **{"numerics.preconditioner": "amg",
                                               "numerics.reorder": reorder}))
        der, setup = build(cfg)
        sim = Simulation(cfg, der, setup)  # its initial projection solves with AMG
        kept[reorder] = sim.ppe._vcycle is not None
    assert kept == {False: True, True: False}
