"""Pairwise-force capillarity end to end: small runs against the paper's references.

CI-sized versions of the studies of paper §3.1–3.3 (each ≤ ~60 s on one core).  The
full-resolution runs are the Snakemake pipeline's; the numbers quoted below come from
runs made with the YAML files in config/scenes (see the commit that added this file).

What holds, and is asserted:
* the virial pressure of Eqs. 22–23 (sign and size): a flat slab's bulk ISPH pressure is
  −P_v within 1 % (measured +0.6 % at Δx = 0.05, h/Δx = 3.75; −0.65 % at Δx = 0.1,
  h/Δx = 3, the CI case);
* λ of Eqs. 20–21: the pair-force stress of the simulated slab gives σ within 5 %
  (measured 1.037 σ at h/Δx = 3.75, 0.961 σ at h/Δx = 3);
* a drop oscillates at h/Δx = 3.75 and over-damps at h/Δx = 1.25 (paper Fig. 4c).

What does not hold, and is marked ``xfail(strict=True)`` so that a fix shows up: the
*effective* surface tension is ≈ 0.5 σ.  The ISPH pressure in the liquid is
≈ −P_v ≈ 6.4 σ/(2h) (it holds the cohesion of the pair force), and the symmetric SPH
pressure force of Eq. 3, −m Σ (p_a + p_b)/ρ² ∇W, is then a repulsive pair force
∝ p W′(r); in the surface layer it is anisotropic and contributes a *negative* surface
tension, −0.48 σ on the 2D slab, −0.61 σ on the 3D slab (uniform-pressure estimate
−2P∫r²W dr = −0.68 σ in 2D, for any h/Δx and Δx).  Consequences measured: 2D drop
period +55 % (A/Δx = 20), +42 % (A/Δx = 40), ≈ +54 % from the half-cycles at A/Δx = 80
(too damped for a full period) against Eq. 26 — σ from the period 0.42–0.49 σ; 3D drop
+83 % (A/Δx = 20, h/Δx = 3; 0.30 σ); 2D static-drop Laplace jump −57 % (0.43 σ/R).
Refining Δx does not remove it, nor does Δt (period within 2 % for Δt × 1, ½, ¼).
(The 3D static drop at R/Δx = 7.4, h/Δx = 3 happens to give 2σ/R within 1.4 %.)
"""

import numpy as np
import pytest

from isph import config
from isph.measure import METRICS
from isph.run import run

pytestmark = pytest.mark.slow


def _run(tmp_path, name, raw, **over):
    cfg = config.resolve(raw, over)
    path = str(tmp_path / f"{name}.h5")
    status, msg, sim = run(cfg, out=path, progress=False)
    assert status == "ok", msg
    return path


@pytest.fixture(scope="module")
def slab(tmp_path_factory):
    """Flat slab, 2D, 32 × 32 particles at h/Δx = 3 (≈ 10 s).  32 rows leave a bulk
    farther than 2h from both surfaces (16 rows gave +1.9 %: the layers overlap)."""
    return _run(tmp_path_factory.mktemp("slab"), "slab",
                {"scene": "static_drop", "geometry": {"shape": "slab", "side": 3.2}},
                **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 2.0,
                   "output.every": 0.1})


def test_virial_pressure_on_a_flat_slab(slab):
    """Bulk p_ISPH − p_o = −P_v (Eqs. 22–23, n² and the sign of the cohesive pair force):
    the slab has no curvature, so any Δp is an error of the virial term."""
    r = METRICS["laplace"](slab)
    assert r["p_virial"] < 0  # cohesive
    assert abs(r["virial_error"]) < 0.01


def test_lambda_on_the_simulated_slab(slab):
    """Kirkwood–Buff λ (Eqs. 20–21) on the relaxed particle configuration: the pair-force
    stress alone gives σ within 5 % (lattice slab: 0.98 σ at h/Δx = 3)."""
    r = METRICS["laplace"](slab)
    assert r["sigma_pair"] == pytest.approx(1.0, abs=0.05)
    assert r["sigma_pressure"] < 0  # the SPH pressure term lowers σ (module doc)


@pytest.mark.xfail(strict=True, reason="symmetric SPH pressure force with p ≈ −P_v adds "
                   "≈ −0.48σ (slab); mechanical σ = 0.56σ (h/Δx = 3.75), 0.48σ (h/Δx = 3)")
def test_mechanical_surface_tension_is_sigma(slab):
    r = METRICS["laplace"](slab)
    assert r["sigma_mechanical"] == pytest.approx(1.0, abs=0.05)


@pytest.fixture(scope="module")
def drop20(tmp_path_factory):
    """2D oscillating drop at A/Δx = 20, h/Δx = 3.75, two Eq.-26 periods… (≈ 10 s)."""
    return _run(tmp_path_factory.mktemp("osc"), "osc20", {"scene": "oscillating_drop"},
                **{"numerics.dx": 0.1, "numerics.t_end": 6.6, "output.every": 0.04})


def test_drop_oscillates_at_high_smoothing_resolution(drop20):
    r = METRICS["oscillation"](drop20)
    assert r["overdamped"] is False
    assert r["period"] is not None and r["n_periods"] >= 1.5
    assert r["period_err"] < 0.02 * r["period"]  # the period itself is well measured


@pytest.mark.xfail(strict=True, reason="effective σ ≈ 0.42σ at A/Δx = 20: period +55 % "
                   "(+42 % at A/Δx = 40); see module doc")
def test_drop_period_matches_rayleigh(drop20):
    """Eq. 26 within 10 % at A/Δx = 20: the paper shows A/Δx = 40…160 alike (Fig. 4a), and
    our A/Δx = 20 → 40 change of the period is 7 %, so a resolution error beyond 10 % at
    A/Δx = 20 would be the model's, not the discretisation's."""
    r = METRICS["oscillation"](drop20)
    assert abs(r["period_error"]) < 0.10


def test_drop_overdamps_at_low_smoothing_resolution(tmp_path):
    """Paper Fig. 4c: below h/Δx ≈ 2.75 the drop 'damps within the first oscillation'."""
    p = _run(tmp_path, "osc_h125", {"scene": "oscillating_drop"},
             **{"numerics.dx": 0.1, "numerics.h_ratio": 1.25, "numerics.t_end": 6.6,
                "output.every": 0.04})
    r = METRICS["oscillation"](p)
    assert r["overdamped"] is True
    assert r["period"] is None


@pytest.mark.xfail(strict=True, reason="Laplace jump −57 % at A/Δx = 40 (0.43σ/R), same "
                   "cause as the period; see module doc")
def test_static_drop_laplace_jump(tmp_path):
    p = _run(tmp_path, "static", {"scene": "static_drop"},
             **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 6.0})
    r = METRICS["laplace"](p)
    assert abs(r["error"]) < 0.05


@pytest.fixture(scope="module")
def sessile(tmp_path_factory):
    """2D sessile drops, R₀/Δx = 10, h/Δx = 3, at 30°, 60° and 90° (≈ 5 s each)."""
    d = tmp_path_factory.mktemp("sessile")
    return {th: _run(d, f"ses{th:g}", {"scene": "sessile_drop",
                                       "wall": {"contact_angle_deg": th}},
                     **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 6.0,
                        "output.every": 0.2})
            for th in (30.0, 60.0, 90.0)}


def test_sessile_drop_wetting_orders_the_angles(sessile):
    """Eq. 24's s_ls controls the wetting in the right direction: the drop stays on the wall
    and a more wetting wall gives a smaller angle, by either method."""
    r = {th: METRICS["contact_angle"](p) for th, p in sessile.items()}
    for th in r:
        assert not r[th]["detached"]
        assert r[th]["angle_capfit"] is not None and r[th]["angle_paper_late_mean"] is not None
    for key in ("angle_capfit", "angle_paper_late_mean"):
        assert r[30.0][key] < r[60.0][key] < r[90.0][key]


def test_sessile_drop_paper_method_at_ci_resolution(sessile):
    """Paper §3.2 target, the paper's six-particle method (late mean): within 3° of Eq. 24
    at 30° and 60° at this resolution (measured 30.6° ± 2.1°, 62.0° ± 1.7°).  Not a
    converged result: at R₀/Δx = 20, h/Δx = 3.75 the same method reads 41.3° and 70.3°
    (+11°), and the global shape (cap fit) says 58° and 92° here."""
    for th in (30.0, 60.0):
        r = METRICS["contact_angle"](sessile[th])
        assert abs(r["error_late_deg"]) < 3.0


@pytest.mark.xfail(strict=True, reason="90° reads 101° (paper's method; 104° at R₀/Δx = 20) "
                   "and the drop's shape is not the Eq.-24 cap: cap fit 92° at 60°, 138° at 90° "
                   "(the wall's pressure holds the liquid ≈ 0.7Δx off the wall; σ_lv ≈ 0.5σ)")
def test_sessile_drop_shape_matches_eq24(sessile):
    r60 = METRICS["contact_angle"](sessile[60.0])
    r90 = METRICS["contact_angle"](sessile[90.0])
    assert abs(r90["error_late_deg"]) < 3.0
    assert abs(r60["angle_capfit_late_mean"] - 60.0) < 3.0


# ---------------------------------------------------------------- numerics.wall_pressure: deficit
# The mirror wall (Neumann ∂p/∂n = ρ g·n) pushes with the liquid's full pressure but pulls
# with s_ls only; the first rows lift off until the kernel deficiency of the gap lowers their
# pressure (isph/pressure.py).  With the wetting deficit in the Neumann condition (faded out
# where the kernel is not full: contact lines, menisci) they stay at the lattice spacing.
# Measured (2D, R₀/Δx = 20, h/Δx = 3.75, t = 15, renormalised; mirror → deficit): 60°:
# paper's method 74.6° → 68.5°, cap fit 88.8° → 83.1°, standoff 1.51 → 0.95 Δx; 90°:
# 95.5° → 99.2°, 125.9° → 115.3°, 2.13 → 1.07 Δx; 30°: 43.6°, 53.8°, 0.99 Δx (5 particles
# sink into the wall's top row at 30°, none at 60° and 90°).  Without the fade the angles
# read 40.3° / 61.0° / 83.0° but the time step collapsed in the capillary rise (Δx 0.0625 mm)
# and in the liquid-bridge settling.


# ---------------------------------------------------------------- wall.wetting_model: calibrated
# The macroscopic angle (circle fit) of a relaxed drop against s_ls/s_ll is tabulated at
# R₀/Δx = 20 (isph/wetting.py); here it is used at R₀/Δx = 10 and h/Δx = 3, half the
# calibration's resolution: an independent check that the relation is a property of the
# wall, not of the drop's size.  Measured (t = 8): see the test.


@pytest.mark.parametrize("theta", [60.0, 90.0])
def test_calibrated_wetting_gives_the_macroscopic_angle_at_another_resolution(tmp_path, theta):
    """Cap-fit angle within 3° of θ (the issue's sessile target) with the calibrated
    s_ls/s_ll (60°: 0.917, 90°: 0.742 against Eq. 24's 0.75 and 0.5); Eq. 24 gives 90° and
    126° at this size.  Measured 59.5 ± 0.5° and 90.1 ± 0.7° (late mean ± sd, t = 6–8,
    R₀/Δx = 10, ≈ 6 s each)."""
    p = _run(tmp_path, f"cal{theta:g}", {"scene": "sessile_drop",
                                          "wall": {"contact_angle_deg": theta,
                                                   "wetting_model": "calibrated"}},
             **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 8.0,
                "output.every": 0.2, "numerics.pressure_gradient": "renormalised"})
    r = METRICS["contact_angle"](p)
    assert not r["detached"]
    assert abs(r["angle_capfit_late_mean"] - theta) < 3.0


@pytest.mark.parametrize("theta0", [35.0, 140.0])
def test_calibrated_wetting_has_no_contact_angle_hysteresis(tmp_path, theta0):
    """The same 60° drop started as a flat (35°, it must recede) or a tall (140°, it must
    advance) cap of the semicircle's area ends within 3° of 60° too: the wall does not pin
    the contact line (hysteresis would leave the receding drop below 60° and the
    advancing one above).  Measured 60.9° (from 35°) and 59.0° (from 140°) against 59.5°
    from the semicircle; with numerics.shifting 0.5: 59.3° / 59.1°."""
    p = _run(tmp_path, f"hyst{theta0:g}", {"scene": "sessile_drop",
                                            "wall": {"contact_angle_deg": 60.0,
                                                     "wetting_model": "calibrated"},
                                            "geometry": {"initial_angle_deg": theta0}},
             **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 8.0,
                "output.every": 0.2, "numerics.pressure_gradient": "renormalised"})
    r = METRICS["contact_angle"](p)
    assert not r["detached"]
    assert abs(r["angle_capfit_late_mean"] - 60.0) < 3.0


@pytest.mark.parametrize("alpha", [0.0, 0.05])
def test_calibrated_dewetting_angle_under_gravity(tmp_path, alpha):
    """Dewetting on the deficit wall: the table's rows above 115° were measured at
    ρgR₀²/σ = 0.5 (without gravity those drops leave the wall) and their angle is the
    Young–Laplace profile fit's.  At R₀/Δx = 10, half the calibration's size, the 120°
    drop (s_ls/s_ll 0.461) reads 117.4 ± 1.8° by that fit (late mean ± sd, t = 7.5–10,
    ≈ 10 s; 117.1 ± 1.3° with the table before session 24), where the circle fit reads
    104.6°: gravity flattens it; the 3° target is the issue's.  With density relaxation
    0.05 (the table's α = 0.05 rows, s_ls/s_ll 0.437): 120.04 ± 2.77°, circle fit 106.8°
    (session 25).  Without gravity the same request is a configuration error."""
    raw = {"scene": "sessile_drop", "gravity": [0.0, -0.5],
           "wall": {"contact_angle_deg": 120.0, "wetting_model": "calibrated"}}
    over = {"numerics.dx": 0.1, "numerics.t_end": 10.0, "output.every": 0.2,
            "numerics.pressure_gradient": "renormalised", "numerics.wall_pressure": "deficit",
            "numerics.density_relaxation": alpha}
    p = _run(tmp_path, "dewet120", raw, **over)
    r = METRICS["contact_angle"](p)
    assert not r["detached"]
    assert abs(r["angle_macro_late_mean"] - 120.0) < 3.0
    assert r["angle_macro_late_mean"] == r["angle_gravity_fit_late_mean"]
    assert r["angle_capfit_late_mean"] < 120.0 - 9.0
    with pytest.raises(config.ConfigError, match="'gravity'"):
        _run(tmp_path, "dewet120_nog", dict(raw, gravity=[0.0, 0.0]), **over)


def test_deficit_wall_holds_a_strongly_dewetting_drop(tmp_path):
    """The deficit table's s_ls/s_ll 0.28 row at Bo 0.5 (R₀/Δx 20, t = 15, ≈ 20 s): the
    drop stays on the wall, its first row within 1.3 Δx of the wall particles, at
    148.9 ± 2.9° (profile fit, late mean ± sd).  Until session 24 the pressure force
    clamped the deficit's wall pressure at min(mirror, p_o) (the PPE did not) and this
    drop lifted off (first row 2.85 Δx off the wall).  The bounds: on the wall (not
    detached, standoff < 1.6 Δx, half-way to the lifted 2.85 Δx) and dewetting beyond
    the 0.3 row's 144.7° less its sd."""
    from isph import wetting
    cfg = wetting.sessile_config(2, 3.75, "renormalised", "deficit", 0.28, bond=0.5)
    path = str(tmp_path / "dewet028.h5")
    status, msg, _ = run(cfg, out=path, progress=False)
    assert status == "ok", msg
    r = METRICS["contact_angle"](path)
    assert not r["detached"] and r["wall_standoff"] < 1.6
    assert r["angle_gravity_fit_late_mean"] > 142.7


# 3D: the table's rows are hemispheres at R₀/Δx = 10 (h/Δx 3, t = 8, wall 5 R₀); here at
# R₀/Δx = 8 (1,088 particles, ≈ 20 s each).  Eq. 24 at this size: 60° reads 94.6° (cap fit).


@pytest.fixture(scope="module")
def calibrated_3d(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cal3d")
    out = {}
    for theta in (60.0, 90.0):
        p = _run(tmp, f"cal3d_{theta:g}", {"scene": "sessile_drop", "dim": 3,
                                           "wall": {"contact_angle_deg": theta,
                                                    "wetting_model": "calibrated"}},
                 **{"numerics.dx": 0.125, "numerics.h_ratio": 3.0, "numerics.t_end": 8.0,
                    "output.every": 0.25, "numerics.pressure_gradient": "renormalised"})
        out[theta] = METRICS["contact_angle"](p)
    return out


@pytest.mark.parametrize("theta", [60.0, 90.0])
def test_calibrated_wetting_3d_gives_the_macroscopic_angle(calibrated_3d, theta):
    """3D sessile drop (the issue's 3D rows are 30° and 60°; 30° needs a cap taller than
    the force range, R₀/Δx ≳ 16, ≈ 9 min: run by the wetting paper suite, 29.15° at
    R₀/Δx 16, README): cap fit within 3° of θ with the 3D
    calibration (s_ls/s_ll 0.941 for 60°, 0.778 for 90°; Eq. 24: 0.75, 0.5).  Measured
    57.5 ± 2.0° and 90.4 ± 1.1° (late mean ± sd)."""
    r = calibrated_3d[theta]
    assert not r["detached"]
    assert abs(r["angle_capfit_late_mean"] - theta) < 3.0


@pytest.mark.xfail(strict=True, reason="3D, s_ls/s_ll 0.941 (60°): 84–140 of 1,088 liquid "
                   "particles sink between the wall particles (more than Δx/2 below the wall "
                   "plane); at 90° (0.778) none do.  A short-range wall repulsion is untried.")
def test_calibrated_wetting_3d_keeps_the_liquid_out_of_the_wall(calibrated_3d):
    assert calibrated_3d[60.0]["n_below_wall_max"] == 0
    assert calibrated_3d[90.0]["n_below_wall_max"] == 0


def _sessile90(tmp_path, name, **over):
    return _run(tmp_path, name, {"scene": "sessile_drop", "wall": {"contact_angle_deg": 90.0}},
                **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 6.0,
                   "output.every": 0.2, "numerics.pressure_gradient": "renormalised", **over})


def test_deficit_wall_pressure_keeps_the_liquid_at_the_lattice_spacing(tmp_path):
    """90° sessile drop, R₀/Δx = 10 (≈ 10 s for both): the first row rests within 0.3 Δx of
    the lattice spacing (measured 1.20 Δx; mirror wall 1.89 Δx) and the drop's shape moves
    toward Eq. 24 (cap fit 108.4°; mirror 122.4°)."""
    mirror = METRICS["contact_angle"](_sessile90(tmp_path, "s90_mirror"))
    deficit = METRICS["contact_angle"](_sessile90(tmp_path, "s90_def",
                                                  **{"numerics.wall_pressure": "deficit"}))
    assert mirror["wall_standoff"] > 1.6
    assert abs(deficit["wall_standoff"] - 1.0) < 0.3
    assert not deficit["detached"] and deficit["n_below_wall_max"] == 0
    assert deficit["angle_capfit_late_mean"] < mirror["angle_capfit_late_mean"] - 8.0


def test_deficit_wall_pressure_is_stable_in_the_bridge_settling(tmp_path):
    """Liquid-bridge scene, Δx = 1.5 µm, 12 µs of settling (≈ 20 s): without the fade at
    free surfaces the time step collapsed at 3.6 µs."""
    cfg = config.resolve({"scene": "liquid_bridge"},
                         {"numerics.dx": 1.5e-6, "geometry.gap": 1.6e-5,
                          "initial.settle_time": 1.0e-5, "numerics.t_end": 1.2e-5,
                          "output.every": 2e-6, "numerics.pressure_gradient": "renormalised",
                          "numerics.wall_pressure": "deficit"})
    status, msg, _ = run(cfg, out=None, progress=False)
    assert status == "ok", msg


def test_deficit_wall_pressure_is_the_mirror_without_surface_tension(tmp_path):
    """With s_ll = s_ls = 0 the deficit vanishes: a hydrostatic tank runs to the same state
    (the wall pressure clamp at p_o never acts on a column under gravity)."""
    out = {}
    for wp in ("mirror", "deficit"):
        cfg = config.resolve({"scene": "hydrostatic_tank"},
                             {"gravity": [0.0, -9.81], "numerics.t_end": 0.05, "fluid.mu": 0.5,
                              "output.every": 0.05, "numerics.wall_pressure": wp})
        status, msg, sim = run(cfg, out=None, progress=False)
        assert status == "ok", msg
        out[wp] = sim.state
    np.testing.assert_array_equal(out["mirror"].x, out["deficit"].x)
    np.testing.assert_array_equal(out["mirror"].p, out["deficit"].p)


@pytest.fixture(scope="module")
def rise(tmp_path_factory):
    """Capillary rise, w = 1 mm at Δx = 0.125 mm (8 particles across), h/Δx = 3.5, a
    narrow periodic domain (6 mm) and 0.06 s (≈ 20 s)."""
    return _run(tmp_path_factory.mktemp("rise"), "rise", {"scene": "capillary_rise"},
                **{"numerics.dx": 1.25e-4, "geometry.width": 1.0e-3, "geometry.depth": 1.0e-3,
                   "geometry.immersion": 5.0e-4, "geometry.domain_width": 6.0e-3,
                   "numerics.t_end": 0.06, "output.every": 0.005})


def test_capillary_rise_liquid_climbs(rise):
    r = METRICS["rise"](rise)
    assert 0.1e-3 < r["height_mean"] < r["jurin_mean"]
    assert r["height_contact"] > r["height_bottom"]  # θ < 90°: concave meniscus


@pytest.mark.xfail(strict=True, reason="rise −56 % here (1.14 mm vs 2.59 mm; Eq. 24's wall, "
                   "symmetric pressure force), −69 % at Δx = 0.0625 mm (0.79 mm, an earlier "
                   "session's area height): "
                   "σ_eff cos θ_eff ≈ 0.3–0.45 σ cos θ (module doc)")
def test_capillary_rise_matches_jurin(rise):
    """Paper §3.3 target: within 3 % of Jurin with the meniscus correction."""
    r = METRICS["rise"](rise)
    assert abs(r["error"]) < 0.03


# ---------------------------------------------------------------- renormalised pressure force
# numerics.pressure_gradient = renormalised (isph/forces.py): the pressure pair forces'
# virial is isotropic, so the pressure adds no surface tension, and with the bounded
# L = M⁻¹ · min(1, λ_min(M)) (tests/test_stability.py) the relaxed slab's surface layers
# stay close to the lattice: the Kirkwood–Buff σ of Eqs. 20–21 comes out 1.02 σ on the
# 2D slab (h/Δx = 3.75; 0.95–1.02 at 2.75–3.25) and 1.05 σ in 3D (h/Δx = 3).  (The plain
# M⁻¹ opened those layers to ≈ 1.2 Δx and gave 0.86–0.90 σ, and was unstable.)  Measured
# drop period errors against Eq. 26, h/Δx = 3.75, Kirkwood–Buff s_ll: +5.8 % (A/Δx = 20),
# +0.2 ± 1.5 % (A/Δx = 40); 3D +6.4 % (A/Δx = 20, h/Δx = 3); static-drop Laplace jump
# +6.0 % at L/Δx = 32 (+2.8 % with fluid.sigma_model: slab).

RENORM = {"numerics.pressure_gradient": "renormalised"}


@pytest.fixture(scope="module")
def slab_renorm(tmp_path_factory):
    """The flat slab of :func:`slab` with the renormalised pressure force (≈ 10 s)."""
    return _run(tmp_path_factory.mktemp("slab_r"), "slab_r",
                {"scene": "static_drop", "geometry": {"shape": "slab", "side": 3.2}},
                **{"numerics.dx": 0.1, "numerics.h_ratio": 3.0, "numerics.t_end": 2.0,
                   "output.every": 0.1}, **RENORM)


def test_renormalised_pressure_force_carries_no_surface_tension(slab_renorm):
    """Virial of the renormalised pressure pair forces is −Σ V p I: its σ is zero up to
    round-off (symmetric form: −0.48 σ), the bulk pressure is still −P_v (1 %), and the
    mechanical σ is the pair force's, within 10 % of σ (measured 0.960 σ at this short
    t = 2; the calibration's t = 10 slab at h/Δx = 3: 0.953 σ; plain M⁻¹: 0.80 σ)."""
    r = METRICS["laplace"](slab_renorm)
    assert abs(r["sigma_pressure"]) < 1e-9
    assert abs(r["virial_error"]) < 0.01
    assert r["sigma_mechanical"] == pytest.approx(1.0, abs=0.10)


@pytest.fixture(scope="module")
def drop20_renorm(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("osc_r"), "osc20_r", {"scene": "oscillating_drop"},
                **{"numerics.dx": 0.1, "numerics.t_end": 6.6, "output.every": 0.04}, **RENORM)


def test_renormalised_pressure_force_restores_sigma(drop20, drop20_renorm):
    """Same drop, both forms: the renormalised period error is under a fifth of the
    symmetric one and within 10 % (measured +5.8 % against +51 %; σ from the period
    0.89 σ vs 0.44 σ)."""
    sym = METRICS["oscillation"](drop20)
    ren = METRICS["oscillation"](drop20_renorm)
    assert ren["overdamped"] is False and ren["n_periods"] >= 1.5
    assert abs(ren["period_error"]) < abs(sym["period_error"]) / 5.0
    assert abs(ren["period_error"]) < 0.10
    assert ren["sigma_measured"] > 0.85


def test_renormalised_drop_period_within_two_percent_at_a40(tmp_path):
    """The issue's target (2D drop, A/Δx = 40, h/Δx = 3.75: period within 2 % of Eq. 26)
    with the paper's own s_ll (Kirkwood–Buff) — measured +0.20 % ± 0.73 % (≈ 20 s); against
    the nonlinear period of this initial ellipse (isph.drop_reference: 1.0096 × Eq. 26)
    −0.76 %; a damped sine fitted to the whole record reads +0.79 ± 0.44 % (session 21).
    Not a converged value: A/Δx = 80 reads +3.8 ± 0.8 % (+3.2 ± 0.3 % in session 6;
    README, issue-3 table)."""
    p = _run(tmp_path, "osc40_r", {"scene": "oscillating_drop"},
             **{"numerics.dx": 0.05, "numerics.t_end": 6.6, "output.every": 0.04}, **RENORM)
    r = METRICS["oscillation"](p)
    assert r["overdamped"] is False and r["n_periods"] >= 2.5
    assert abs(r["period_error"]) < 0.02
    assert abs(r["period_error_nonlinear"]) < 0.02
    # a damped sine fitted to the whole record: +0.79 ± 0.44 %, decay 49x Lamb's
    assert abs(r["period_fit_error"]) < 0.02


def test_renormalised_static_drop_laplace_jump(tmp_path):
    """Young–Laplace within 5 % (issue target) at L/Δx = 32, h/Δx = 3.75, with s_ll from
    the relaxed slab (χ = 1.019): measured +2.8 % (Kirkwood–Buff s_ll: +6.0 %; symmetric
    form −20 % / −56 %) (≈ 30 s)."""
    p = _run(tmp_path, "static_rs", {"scene": "static_drop"},
             **{"numerics.t_end": 10.0, "fluid.sigma_model": "slab"}, **RENORM)
    r = METRICS["laplace"](p)
    assert abs(r["error"]) < 0.05


# ---------------------------------------------------------------- fluid.sigma_model: slab
# s_ll from σ/χ, χ the mechanical σ of the relaxed flat slab (isph/calibration.py; 2D,
# h/Δx = 3.75: 0.545 symmetric, 1.019 renormalised).  Measured period errors against
# Eq. 26 (2D, h/Δx = 3.75; Kirkwood–Buff → slab): symmetric +51 % → +12.4 % (A/Δx = 20),
# +38 % → +5.0 % (40); renormalised +5.8 % → +6.5 % (20), +0.2 % → +1.8 % (40): for the
# renormalised form χ ≈ 1 and the slab model is a 2 % correction; what is left at
# A/Δx = 20 is resolution (the drop's interface is 5 kernel radii across).

SLAB = {"fluid.sigma_model": "slab"}


@pytest.fixture(scope="module")
def drop20_slab(tmp_path_factory):
    d = tmp_path_factory.mktemp("osc_s")
    return {pg: _run(d, f"osc20_{pg}", {"scene": "oscillating_drop"},
                     **{"numerics.dx": 0.1, "numerics.t_end": 6.6, "output.every": 0.04,
                        "numerics.pressure_gradient": pg}, **SLAB)
            for pg in ("symmetric", "renormalised")}


def test_slab_sigma_model_removes_most_of_the_period_error(drop20, drop20_renorm, drop20_slab):
    """Same drops with s_ll from σ/χ: the symmetric period error falls to under a third
    (measured +51 % → +12.4 %, σ from the period 0.79 σ); the renormalised one, whose χ
    is 1.02, moves by less than 2 % (+5.8 % → +6.5 %, σ 0.88 σ: the xfail below)."""
    sym, ren = METRICS["oscillation"](drop20), METRICS["oscillation"](drop20_renorm)
    s_sym = METRICS["oscillation"](drop20_slab["symmetric"])
    s_ren = METRICS["oscillation"](drop20_slab["renormalised"])
    for r in (s_sym, s_ren):
        assert r["overdamped"] is False and r["n_periods"] >= 1.5
    assert abs(s_sym["period_error"]) < abs(sym["period_error"]) / 3.0
    assert abs(s_ren["period_error"] - ren["period_error"]) < 0.02
    assert abs(s_sym["sigma_ratio"] - 1.0) < 0.25


@pytest.mark.xfail(strict=True, reason="bounded renormalised form: χ = 1.02, so the slab model "
                   "no longer halves the period error (+5.8 % → +6.5 %) and σ from the period "
                   "is 0.88 σ, not within 10 % (the plain M⁻¹ of session 5: +10.8 % → +4.9 %, "
                   "0.91 σ)")
def test_slab_sigma_model_halves_the_renormalised_period_error(drop20_renorm, drop20_slab):
    ren = METRICS["oscillation"](drop20_renorm)
    s_ren = METRICS["oscillation"](drop20_slab["renormalised"])
    assert abs(s_ren["period_error"]) < abs(ren["period_error"]) / 2.0
    assert abs(s_ren["sigma_ratio"] - 1.0) < 0.10


@pytest.mark.xfail(strict=True, reason="renormalised, A/Δx = 20: period +5.8 % (KB), +6.5 % "
                   "(slab): resolution — +0.2 % / +1.8 % at A/Δx = 40; see the comment above")
def test_drop_period_within_two_percent_at_a20(drop20_slab, drop20_renorm):
    for p in (drop20_slab["renormalised"], drop20_renorm):
        assert abs(METRICS["oscillation"](p)["period_error"]) < 0.02
