"""Linear stability of the projection (isph/stability.py) and the bounded renormalised
pressure gradient (isph/forces.py: L_i = M_i⁻¹ · min(1, λ_min(M_i))).

The reference is the linear algebra itself: one projection maps the divergence it is
given to D u = T D u**, T = I − D G A⁻¹, and an eigenvalue of T below −1 is a mode that
flips sign and grows every step.  The state: Monaghan's σ = 0 elliptical drop (R/Δx = 20,
h/Δx = 3) at t = 0.0066, strongly stretched, where the plain renormalised gradient grew
an odd–even pressure oscillation (centre pressure +2,860 % at Δx = 0.025, −23 % or
+1.3 % at Δx = 0.05 depending on the output cadence).  Measured at this state:
most negative eigenvalue −0.756 (symmetric), −1.365 (plain M⁻¹), −0.726 (bounded).
"""
import numpy as np
import pytest

from isph import config
from isph.forces import _sym_lambda_min, renormalisation
from isph.integrator import Simulation
from isph.measure import METRICS
from isph.run import build, run
from isph.stability import projection_spectra, projection_spectrum


def _stretched_drop(t_stop=0.0066, dx=0.05):
    cfg = config.resolve({"scene": "elliptical_drop"},
                         {"numerics.dx": dx, "numerics.h_ratio": 3.0, "output.progress": False})
    der, setup = build(cfg)
    sim = Simulation(cfg, der, setup)
    while sim.state.t < t_stop - 1e-12:
        dt = sim.time_step()
        rem = t_stop - sim.state.t
        sim.step(rem / np.ceil(rem / dt - 1e-9))
    return sim


def test_lambda_min_closed_form_matches_numpy():
    rng = np.random.default_rng(3)
    for _ in range(500):
        a = rng.normal(size=(3, 3))
        m = a @ a.T + rng.uniform(0.0, 2.0) * np.eye(3)
        ref = np.linalg.eigvalsh(m)[0]
        got = _sym_lambda_min(m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2], 3)
        assert got == pytest.approx(ref, abs=1e-9 * np.abs(m).max())
        b = m[:2, :2]
        got2 = _sym_lambda_min(b[0, 0], b[0, 1], 0.0, b[1, 1], 0.0, 0.0, 2)
        assert got2 == pytest.approx(np.linalg.eigvalsh(b)[0], abs=1e-9 * np.abs(b).max())
    # repeated eigenvalues (the closed form's degenerate branches)
    for diag in ([1.0, 1.0, 1.0], [1.0, 1.0, 0.5], [2.0, 0.5, 0.5]):
        assert _sym_lambda_min(diag[0], 0, 0, diag[1], 0, diag[2], 3) == pytest.approx(min(diag))


def test_bound_scales_L_only_where_M_is_deficient():
    """Bulk particles keep M⁻¹ (on the lattice λ_min(M) = 0.9999, so L changes by 10⁻⁴);
    at the surface every eigenvalue of L ≤ 1, and L stays a scalar multiple of M⁻¹ (so
    the pressure virial stays isotropic)."""
    sim = _stretched_drop(t_stop=0.0)
    st, der = sim.state, sim.der
    args = (st.x, sim.nf, sim.indptr, sim.indices, sim.lengths, der.h, der.V)
    plain = renormalisation(*args, bound=False)[:, :2, :2]
    bounded = renormalisation(*args)[:, :2, :2]
    lam_plain = np.linalg.eigvalsh(plain)
    lam = np.linalg.eigvalsh(bounded)
    assert lam.max() <= 1.0 + 1e-12
    assert lam_plain.max() > 1.5          # the surface of the disc: M⁻¹ amplifies
    bulk = lam_plain.max(axis=1) <= 1.001
    assert bulk.sum() > 0.3 * sim.nf
    np.testing.assert_allclose(bounded[bulk], plain[bulk], rtol=1e-3, atol=1e-12)
    ratio = bounded[:, 0, 0] / plain[:, 0, 0]
    np.testing.assert_allclose(bounded, plain * ratio[:, None, None], rtol=1e-10, atol=1e-12)


@pytest.mark.slow
def test_plain_renormalisation_overcorrects_and_the_bound_does_not():
    """The one-projection divergence map at the stretched drop (≈ 30 s): the plain M⁻¹
    has an eigenvalue below −1 (measured −1.365), the symmetric form and the bounded L do
    not (−0.756, −0.726); no eigenvalue of either leaves the unit disc."""
    sim = _stretched_drop()
    sym, plain, bounded = projection_spectra(
        sim, [("symmetric", True), ("renormalised", False), ("renormalised", True)])
    assert plain["most_negative"] < -1.2
    for r in (sym, bounded):
        assert r["most_negative"] > -0.9
        assert r["radius"] < 1.0 + 1e-6


def test_projection_spectrum_input_checks():
    sim = _stretched_drop(t_stop=0.0, dx=0.2)
    with pytest.raises(ValueError, match="pressure_gradient"):
        projection_spectrum(sim, "upwind")
    r = projection_spectrum(sim)  # the run's own form, a few dozen unknowns
    assert r["n_fluid"] == sim.nf and r["radius"] < 1.0 + 1e-6


def test_bounded_renormalised_elliptical_drop_does_not_depend_on_the_output_cadence(tmp_path):
    """R/Δx = 20, h/Δx = 3, frames every 0.0025 s and every 0.00025 s.  The plain M⁻¹
    read −23.4 % and +1.3 % for the centre pressure; bounded: +2.30 % and +2.32 %,
    semi-axes −0.63 / −0.33 % (a) and +0.04 / +0.05 % (b).  Targets as the symmetric
    form's test (tests/test_engine.py): 1 % on the axes, 5 % on the pressure."""
    out = {}
    for every in (0.0025, 0.00025):
        cfg = config.resolve({"scene": "elliptical_drop"},
                             {"numerics.dx": 0.05, "numerics.h_ratio": 3.0,
                              "numerics.pressure_gradient": "renormalised",
                              "output.every": every, "output.progress": False})
        path = str(tmp_path / f"ell_{every}.h5")
        status, msg, _ = run(cfg, out=path, progress=False)
        assert status == "ok", msg
        out[every] = METRICS["ellipse"](path)
    for m in out.values():
        assert abs(m["a_error"]) < 0.01 and abs(m["b_error"]) < 0.01
        assert abs(m["p_centre_error"]) < 0.05
    assert abs(out[0.0025]["p_centre_error"] - out[0.00025]["p_centre_error"]) < 0.005
