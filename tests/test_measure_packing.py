"""isph measure packing: close pairs (the pairing instability's first sign)."""
import numpy as np
import pytest

from isph.kinds import FLUID
from isph.measure.packing import nearest_neighbours, packing_stats


def _lattice(n, dx):
    g = (np.arange(n) + 0.5) * dx
    return np.array(np.meshgrid(g, g, indexing="ij")).reshape(2, -1).T


def test_lattice_has_no_close_pair_and_one_injected_pair_is_found():
    dx = 0.1
    x = _lattice(10, dx)
    kind = np.full(len(x), FLUID, np.int8)
    s = packing_stats(x, kind, dx, [0, 0])
    assert s["n_close"] == 0 and s["min_nn"] == pytest.approx(1.0) and s["median_nn"] == pytest.approx(1.0)
    x[0] = x[1] + [0.0, 0.2 * dx]            # a pair 0.2 Δx apart (x[0] leaves its site)
    s = packing_stats(x, kind, dx, [0, 0])
    assert s["n_close"] == 2 and s["min_nn"] == pytest.approx(0.2)
    kind[1] = 1                               # its partner a wall particle: counted as such
    s = packing_stats(x, kind, dx, [0, 0])
    assert s["n_close"] == 1 and s["n_close_wall"] == 1 and s["n_fluid"] == len(x) - 1


def test_close_pair_across_a_periodic_edge():
    """Two particles 0.3 Δx apart across the periodic x edge: found only when the axis
    is periodic; a non-periodic y axis never wraps."""
    dx = 0.1
    x = np.array([[0.01, 0.5], [0.99, 0.5], [0.5, 0.02], [0.5, 0.98]])
    kind = np.zeros(4, np.int8)
    d, j = nearest_neighbours(x, [1.0, 0.0])
    assert d[0] == pytest.approx(0.02) and j[0] == 1
    assert d[2] > 0.4                        # the y pair is 0.96 apart, no wrap in y
    assert packing_stats(x, kind, dx, [0, 0])["n_close"] == 0
    assert packing_stats(x, kind, dx, [1.0, 0])["n_close"] == 2


def test_bad_spacing_raises():
    with pytest.raises(ValueError, match="dx"):
        packing_stats(np.zeros((3, 2)) + np.arange(3)[:, None], np.zeros(3, np.int8), -0.1,
                      [0, 0])


def test_measure_packing_of_a_calm_drop(tmp_path):
    """A short 2D drop run keeps its particles apart: no close pair in any frame (the
    metric reads the run file's config, box and frames)."""
    from isph import config
    from isph.measure import METRICS
    from isph.run import run
    cfg = config.resolve({"scene": "oscillating_drop", "dim": 2,
                          "numerics": {"dx": 0.2, "h_ratio": 3.0, "t_end": 0.3},
                          "output": {"every": 0.1, "progress": False}})
    out = tmp_path / "d.h5"
    assert run(cfg, out=str(out), progress=False)[0] == "ok"
    r = METRICS["packing"](str(out))
    assert len(r["t"]) == 4 and r["n_close_max"] == 0
    assert 0.6 < r["min_nn_min"] <= 1.0 + 1e-9 and r["n_fluid"] > 50
