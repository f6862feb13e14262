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
