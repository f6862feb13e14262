"""isph measure projection: the extreme eigenvalues of one step's projection map T
(isph.stability) for run files of any size."""
import numpy as np
import pytest

from isph.measure import METRICS
from isph.run import simulation_from_run
from isph.stability import projection_extremes, projection_spectrum
from test_capillary_physics import _run  # (a config run that must end "ok"; its file path)

RATIO_110 = 0.5412  # s_ls/s_ll of a 110° drop on the deficit wall (the table, R₀/Δx 20)


def _sessile(tmp_path, wall_pressure):
    """A 110° drop of R₀/Δx 10 (158 fluid particles), 2 s of relaxation (≈ 2 s)."""
    return _run(tmp_path, f"s_{wall_pressure}", {"scene": "sessile_drop"},
                **{"numerics.dx": 0.1, "numerics.t_end": 2.0, "output.every": 0.5,
                   "numerics.pressure_gradient": "renormalised",
                   "numerics.wall_pressure": wall_pressure,
                   "wall.strength_ratio": RATIO_110})


def test_arpack_extremes_match_the_dense_spectrum(tmp_path):
    """The sparse operator's extreme eigenvalues (ARPACK) equal those of the dense T of
    :func:`isph.stability.projection_spectrum` at the same state (158 fluid particles)."""
    path = _sessile(tmp_path, "deficit")
    dense = projection_spectrum(simulation_from_run(path))
    ext = projection_extremes(simulation_from_run(path), k=4)
    assert ext["n_fluid"] == dense["n_fluid"] == 158
    assert ext["most_negative"] == pytest.approx(dense["most_negative"], abs=1e-6)
    assert ext["radius"] == pytest.approx(dense["radius"], abs=1e-6)
    w = np.sort(dense["eigenvalues"].real)[:4]
    np.testing.assert_allclose(ext["eig_smallest_real"], w, atol=1e-6)


def test_free_drop_projection_grows_and_reverses_nothing(tmp_path):
    """Square drop relaxing without walls (2D, Δx 0.1, 256 particles).  An exact
    projection has T = 0; SPH's leaves modes the compact A does not see near +1, which is
    harmless (isph.stability).  Here no eigenvalue lies beyond 1 (measured radius
    0.999999: nothing grows) and none below −0.05 (measured −0.0095), far from the −1 of
    an odd–even mode."""
    path = _run(tmp_path, "free", {"scene": "static_drop"},
                **{"numerics.dx": 0.1, "numerics.t_end": 0.5, "output.every": 0.25})
    spec = METRICS["projection"](path)
    assert spec["mode_wall_distance_dx"] is None and spec["n_fluid"] == 256
    assert spec["radius"] < 1.0 + 1e-6
    assert spec["most_negative"] > -0.05


def test_deficit_wall_projection_reverses_a_base_mode_the_mirror_wall_does_not(tmp_path):
    """The deficit wall's known over-correction (isph.pressure): at R₀/Δx 10 its most
    negative eigenvalue is −0.12, in a mode at the drop's base (−0.60 / −0.92 at R₀/Δx
    40 / 60, README); the mirror wall's drop reverses nothing (+0.003).  The bounds
    separate the two by half the measured gap."""
    mirror = METRICS["projection"](_sessile(tmp_path, "mirror"))
    deficit = METRICS["projection"](_sessile(tmp_path, "deficit"))
    assert mirror["most_negative"] > -0.02
    assert deficit["most_negative"] < -0.05
    assert deficit["mode_wall_distance_dx"] < 10.0  # within the drop's lower part (R₀ = 10 Δx)


def test_projection_needs_a_free_surface_model(tmp_path):
    path = _run(tmp_path, "none", {"scene": "static_drop"},
                **{"numerics.dx": 0.2, "numerics.t_end": 0.1, "output.every": 0.1})
    sim = simulation_from_run(path, {"numerics.free_surface": "none"})
    with pytest.raises(ValueError, match="free_surface"):
        projection_extremes(sim)
