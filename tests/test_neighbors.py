"""Cell-list neighbour search against brute force (cf. PySPH base/tests/test_nnps.py)."""
import numpy as np
import pytest

from isph.neighbors import Box, brute_force_neighbors, build_neighbors


def _compare(x, need, box, cut):
    ip, ind = build_neighbors(x, need, box, cut)
    ref = brute_force_neighbors(x, need, box, cut)
    for i in range(len(x)):
        row = ind[ip[i]:ip[i + 1]].tolist()
        assert len(row) == len(set(row)), "duplicate neighbour"
        assert set(row) == ref[i]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_random_points(dim, periodic):
    rng = np.random.default_rng(1)
    x = rng.random((800, dim))
    need = rng.random(800) < 0.7
    box = Box([0] * dim, [1] * dim, [periodic] * dim, dim)
    _compare(x, need, box, 0.23)


def test_mixed_periodic_and_narrow_box():
    # periodic box only 2.2 cut-offs long: fewer than 3 cells, duplicates must be removed
    rng = np.random.default_rng(2)
    x = rng.random((400, 2)) * [0.44, 1.0]
    box = Box([0, 0], [0.44, 1.0], [True, False], 2)
    _compare(x, np.ones(400, bool), box, 0.2)


def test_too_small_periodic_box_rejected():
    x = np.zeros((3, 2))
    box = Box([0, 0], [0.3, 1.0], [True, False], 2)
    with pytest.raises(ValueError, match="periodic"):
        build_neighbors(x, np.ones(3, bool), box, 0.2)


def _partitioned(ip, ind, nsplit, rows):
    """Each row: j < i, then i < j < nsplit, then j ≥ nsplit (the PPE reuses the columns)."""
    for i in rows:
        grp = [0 if j < i else (1 if j < nsplit else 2) for j in ind[ip[i]:ip[i + 1]]]
        if grp != sorted(grp):
            return False
    return True


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_skin_list_gives_the_exact_pairs_while_particles_move(dim, periodic):
    """numerics.neighbour_skin: over 12 small random moves the skin list, searched only
    when a particle has moved skin/2, filters to exactly the pairs closer than the
    cut-off (brute force), rows partitioned as the PPE needs; it searches fewer times
    than it builds, and a move past skin/2 triggers a search."""
    from isph.neighbors import SkinNeighborSearch
    rng = np.random.default_rng(3 + dim)
    n, cut, skin = 700, 0.2, 0.04
    x = rng.random((n, dim))
    need = rng.random(n) < 0.8
    nsplit = 500
    box = Box([0] * dim, [1] * dim, [periodic] * dim, dim)
    sk = SkinNeighborSearch(box, cut, skin, nsplit=nsplit)
    for step in range(12):
        if step:
            x = x + rng.normal(0, 0.002, x.shape)  # 0.002·√d a step: a search every few
            if periodic:
                x %= 1.0
            else:
                x = np.clip(x, 0.0, 1.0)
        ip, ind = sk.build(x, need)
        ref = brute_force_neighbors(x, need, box, cut)
        for i in range(n):
            row = ind[ip[i]:ip[i + 1]].tolist()
            assert len(row) == len(set(row)) and set(row) == ref[i], (step, i)
        assert _partitioned(ip, ind, nsplit, range(n))
    assert 1 < sk.searches < 12
    before = sk.searches
    sk.build(x, need)
    assert sk.searches == before  # nothing moved
    y = x.copy()
    y[0, 0] += 1.2 * skin if x[0, 0] < 0.5 else -1.2 * skin  # > skin/2 from where it was searched
    ip, ind = sk.build(y, need)
    assert sk.searches == before + 1 and sk.last_searched
    sk.invalidate()
    sk.build(y, need)
    assert sk.searches == before + 2


def test_skin_list_rejects_a_bad_skin():
    from isph.neighbors import SkinNeighborSearch
    box = Box([0, 0], [1, 1], [False, False], 2)
    for bad in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="skin"):
            SkinNeighborSearch(box, 0.2, bad)


def test_a_run_with_a_skin_list_matches_and_resumes_bitwise(tmp_path):
    """A drop run with numerics.neighbour_skin ends where the one searching every step
    does, to round-off (the same pairs, summed in another order), with fewer searches
    than steps; resumed from a frame it ends bitwise where the uninterrupted run does
    (the list is searched again at every frame, as a resumed run searches there; on this
    small drop the rows' order would match without that too, so the last check is that
    the list at the end of a run was searched at its last frame's positions)."""
    from test_io import resume_from_second_frame

    from isph import config
    from isph.io import read_frames
    from isph.run import build, run
    from isph.integrator import Simulation
    raw = {"scene": "oscillating_drop", "dim": 2,
           "numerics": {"dx": 0.2, "h_ratio": 3.0, "t_end": 0.6, "neighbour_skin": 0.3,
                        "reorder": False},  # (a sort at a frame would search anyway)
           "output": {"every": 0.15, "progress": False}}
    cfg = config.resolve(raw)
    a, b, c = tmp_path / "a.h5", tmp_path / "b.h5", tmp_path / "c.h5"
    assert run(cfg, out=str(a), progress=False)[0] == "ok"
    raw0 = dict(raw, numerics=dict(raw["numerics"], neighbour_skin=0.0))
    assert run(config.resolve(raw0), out=str(c), progress=False)[0] == "ok"
    fa, fc = list(read_frames(a))[-1], list(read_frames(c))[-1]
    assert fa.step == fc.step and fa.step > 10
    assert np.abs(fa.x - fc.x).max() < 1e-10 * 0.2
    fa2, fb = resume_from_second_frame(cfg, a, b)
    assert fa2.step == fb.step
    for k in ("x", "v", "p"):
        assert np.array_equal(getattr(fa2, k), getattr(fb, k)), k
    der, setup = build(cfg)
    sim = Simulation(cfg, der, setup)
    for _ in range(10):
        sim.step(sim.time_step())
    assert sim.nsearch.searches < 10
    status, _, sim = run(cfg, out=str(tmp_path / "d.h5"), progress=False)
    assert status == "ok" and np.array_equal(sim.nsearch._xref, sim.state.x)


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan")])
def test_neighbour_skin_key_is_checked(bad):
    from isph import config
    with pytest.raises(config.ConfigError, match="neighbour_skin"):
        config.resolve({"scene": "oscillating_drop", "numerics": {"neighbour_skin": bad}})
