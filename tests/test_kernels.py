"""Wendland C2 kernel properties in 2D and 3D (cf. PySPH base/tests/test_kernel.py)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from isph import kernels
from isph.pressure import lattice_kernel_sum


@pytest.mark.parametrize("dim", [2, 3])
def test_normalised(dim):
    h = 0.7
    area = 2 * math.pi if dim == 2 else 4 * math.pi
    integral = quad(lambda r: area * r ** (dim - 1) * kernels.w(r, h, dim), 0, 2 * h)[0]
    assert integral == pytest.approx(1.0, abs=1e-10)


@pytest.mark.parametrize("dim", [2, 3])
def test_positive_compact_and_gradient_sign(dim):
    h = 1.3
    r = np.linspace(0, 3 * h, 301)
    w = kernels.kernel(r, h, dim)
    assert np.all(w >= 0)
    assert np.all(w[r >= 2 * h] == 0)
    g = kernels.kernel_gradient_factor(r[1:], h, dim)
    assert np.all(g[r[1:] < 2 * h] < 0)  # W decreases monotonically inside the support


@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_matches_finite_difference(dim):
    h = 0.9
    for r in [0.1, 0.5, 1.0, 1.7]:
        fd = (kernels.w(r + 1e-6, h, dim) - kernels.w(r - 1e-6, h, dim)) / 2e-6
        assert kernels.dw_over_r(r, h, dim) * r == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize("dim", [2, 3])
def test_lattice_partition_of_unity_converges(dim):
    # Σ V W over a full lattice → 1 as h/Δx grows.  Measured: 2D 1.0e-2, 1.2e-3, 1.6e-4,
    # 5.7e-5 and 3D 9.5e-3, 5.5e-4, 5.2e-5, 1.8e-5 at h/Δx = 1.3, 2, 3, 3.75.
    err = [abs(lattice_kernel_sum(dim, 1.0, hr) - 1.0) for hr in (1.3, 2.0, 3.0, 3.75)]
    assert all(a > b for a, b in zip(err, err[1:]))
    assert err[0] < 1.2e-2 and err[2] < 2e-4


def test_bad_input():
    with pytest.raises(ValueError):
        kernels.kernel([0.1], -1.0, 2)
    with pytest.raises(ValueError):
        kernels.kernel([0.1], 1.0, 4)
    with pytest.raises(ValueError):
        kernels.kernel([np.nan], 1.0, 2)
