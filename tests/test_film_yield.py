"""Does the pairwise-force liquid flow under a small stress?  (benchmarks/film_flow.py)

A liquid has no yield stress: a film on a wall under a tangential gravity g_x must flow,
reaching Nusselt's mean velocity U_N = g_x H²/(3ν) (times the SPH wall's slip factor,
1.58 at H/Δx 8 without the pair force).  The film here: the capillary-rise liquid
(ρ 1000 kg/m³, σ 0.01419 N/m, μ 0.005 Pa s), H = 0.5 mm at Δx = 0.0625 mm (8 particles
deep), periodic in x, renormalised pressure force, calibrated 30° wall, from the lattice
at rest, g_x = 1 m/s²: wall stress τ_w = ρ g_x H = 0.5 Pa = 0.0022 σ/Δx.  At t = 0.1 s
(2 H²/ν) the film must be moving at ≥ 0.8 U_N (a liquid; the arrested film reads ≈ 0).

Measured (session 13; t = 0.15 s): h/Δx 3.75 → 1.17 U_N; h/Δx 3.5 (the paper's capillary
rise) → −0.005 U_N (it does not flow below 0.0022–0.0044 σ/Δx, and neither does a relaxed
disordered start, 0.01 U_N; Eq. 24's weaker wall lets go between 0.0011 and 0.0022 σ/Δx),
h/Δx 3.0 → 0.52 U_N.  That yield is why a capillary column at h/Δx 3.5 stops wherever it
arrives (README).  With ``wall.adhesion: smooth`` (the wall's tangential force from the
continuum of its cells, isph/forces.py; session 14) the h/Δx 3.5 film flows: 0.99 U_N at
0.15 s, and 0.84 U_N at a tenth of the stress.  About 8 s a run on one core.
"""
import pytest

from isph import config
from isph.io import read_frames
from isph.run import run

H, RHO, MU, SIGMA, GX = 0.5e-3, 1000.0, 0.005, 0.01419, 1.0


def _film_velocity(tmp_path, h_ratio, adhesion="lattice"):
    cfg = config.resolve({"scene": "hydrostatic_tank", "dim": 2}, {
        "numerics.dx": 6.25e-5, "numerics.h_ratio": h_ratio, "geometry.periodic_x": True,
        "geometry.width": 2.5e-3, "geometry.depth": H, "gravity": [GX, -9.81],
        "fluid.sigma": SIGMA, "fluid.mu": MU, "fluid.rho": RHO,
        "numerics.pressure_gradient": "renormalised", "wall.wetting_model": "calibrated",
        "wall.contact_angle_deg": 30.0, "wall.adhesion": adhesion,
        "numerics.t_end": 0.1, "output.every": 0.01,
        "output.progress": False})
    path = tmp_path / f"film{h_ratio}_{adhesion}.h5"
    status = run(cfg, out=str(path), progress=False)[0]
    assert status == "ok"
    last = list(read_frames(str(path)))[-1]
    u = last.v[last.kind == 0, 0].mean()
    return u / (GX * H * H / (3.0 * MU / RHO))


def test_film_flows_under_a_small_wall_stress_at_h375(tmp_path):
    assert _film_velocity(tmp_path, 3.75) > 0.8


@pytest.mark.xfail(strict=True, reason="at h/dx 3.5 the calibrated 30 deg wall holds the "
                   "film: U/U_N -0.005 at 0.0022 sigma/dx (flows at 0.0044: 1.29); README")
def test_film_flows_under_a_small_wall_stress_at_h35(tmp_path):
    assert _film_velocity(tmp_path, 3.5) > 0.8


def test_film_flows_at_h35_on_the_smooth_wall(tmp_path):
    """The grip is the wall lattice's: the same film on wall.adhesion smooth flows."""
    assert _film_velocity(tmp_path, 3.5, "smooth") > 0.8
