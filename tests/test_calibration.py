"""Relaxed-slab surface-tension factor χ (isph/calibration.py, fluid.sigma_model: slab).

References: the mechanical surface tension of a flat slab (Kirkwood–Buff pair sum,
isph.measure.capillary.slab_surface_tension); the table is written by
``python -m isph.calibration ... --write`` and one entry is re-measured here.
"""
import math

import pytest

from isph import calibration, capillary, config
from isph.config import ConfigError
from isph.setup import derive


def _cfg(**over):
    raw = {"scene": "oscillating_drop", "fluid": {"sigma": 1.0}}
    return config.resolve(raw, over)


def test_table_covers_the_validated_settings():
    rows = calibration.read_table()
    have = {(r["dim"], r["h_ratio"], r["pressure_gradient"]) for r in rows}
    for key in [(2, 3.75, "symmetric"), (2, 3.75, "renormalised"), (3, 3.0, "symmetric"),
                (3, 3.0, "renormalised")]:
        assert key in have, key
    for r in rows:
        # symmetric: the pressure's own stress (−0.48 σ 2D, −0.61 σ 3D) halves σ;
        # renormalised: the pair part alone, within 6 % of the lattice's σ
        if r["pressure_gradient"] == "symmetric":
            assert 0.3 < r["chi"] < 0.6, r
        else:
            assert 0.9 < r["chi"] < 1.06, r
        assert r["chi_sd"] >= 0.0 and r["n_frames"] >= 3


@pytest.mark.xfail(strict=True, reason="no longer true with the bounded renormalised form: "
                   "its rows read χ = 0.953-1.046 (2D 1.020 / 0.953 / 1.017 / 1.019 at h/Δx "
                   "2.75 / 3 / 3.25 / 3.75, 3D 1.046); the plain M⁻¹'s were 0.845-0.900")
def test_relaxed_interface_carries_less_than_the_lattice_sigma():
    for r in calibration.read_table():
        assert r["chi"] < 1.0, r


def test_missing_combination_is_a_config_error_naming_the_key():
    with pytest.raises(ConfigError, match="fluid.sigma_model"):
        calibration.lookup(2, 1.9, "symmetric")
    cfg = _cfg(**{"fluid.sigma_model": "slab", "numerics.h_ratio": 1.9})
    with pytest.raises(ConfigError, match="python -m isph.calibration"):
        derive(cfg)


@pytest.mark.parametrize("args, msg", [((4, 3.0, "symmetric"), "dim"),
                                       ((2, -1.0, "symmetric"), "h_ratio"),
                                       ((2, float("nan"), "symmetric"), "h_ratio"),
                                       ((2, 3.0, "upwind"), "pressure_gradient")])
def test_bad_lookup_inputs(args, msg):
    with pytest.raises(ValueError, match=msg):
        calibration.lookup(*args)


def test_unknown_sigma_model_is_rejected():
    with pytest.raises(ConfigError, match="fluid.sigma_model"):
        _cfg(**{"fluid.sigma_model": "lattice"})


@pytest.mark.parametrize("pg", ["symmetric", "renormalised"])
def test_slab_model_divides_sigma_by_chi(pg):
    kb = derive(_cfg(**{"numerics.pressure_gradient": pg}))
    sl = derive(_cfg(**{"numerics.pressure_gradient": pg, "fluid.sigma_model": "slab"}))
    chi = calibration.lookup(2, kb.h / kb.dx, pg)
    assert kb.chi == 1.0 and sl.chi == chi
    assert sl.s_ll == pytest.approx(kb.s_ll / chi, rel=1e-12)
    assert sl.p_virial == pytest.approx(kb.p_virial / chi, rel=1e-12)
    assert sl.s_ls / sl.s_ll == pytest.approx(kb.s_ls / kb.s_ll, rel=1e-12)  # θ unchanged
    assert sl.sigma == kb.sigma  # references (Eqs. 26–27, Young–Laplace) use the asked σ
    assert capillary.sigma_from_strength(sl.s_ll, 2, sl.dx, sl.h) == pytest.approx(1.0 / chi)


def test_slab_model_without_surface_tension_is_inert():
    cfg = config.resolve({"scene": "elliptical_drop"}, {"fluid.sigma_model": "slab",
                                                       "numerics.h_ratio": 1.9})
    d = derive(cfg)  # σ = 0: no lookup, no error
    assert d.s_ll == 0.0 and d.chi == 1.0


def test_write_row_inserts_and_replaces(tmp_path):
    path = tmp_path / "t.csv"
    row = {"dim": 2, "h_ratio": 3.0, "pressure_gradient": "symmetric", "rows": 32,
           "t_end": 10.0, "chi": 0.5, "chi_sd": 0.01, "chi_spread": None, "sigma_pair": 1.0,
           "sigma_pressure": -0.5, "n_frames": 21, "wall_s": 1.0}
    calibration.write_row(row, path)
    calibration.write_row({**row, "chi": 0.6}, path)
    calibration.write_row({**row, "pressure_gradient": "renormalised", "chi": 0.8}, path)
    rows = calibration.read_table(path)
    assert len(rows) == 2
    assert calibration.lookup(2, 3.0, "symmetric", path) == 0.6
    assert calibration.lookup(2, 3.0, "renormalised", path) == 0.8


def test_slab_needs_a_bulk():
    with pytest.raises(ValueError, match="rows"):
        calibration.slab_config(2, 3.75, "symmetric", rows=12)


@pytest.mark.slow
def test_relaxed_slab_reproduces_the_tabulated_chi():
    """Re-measure one entry (2D, h/Δx = 3, symmetric, 32 rows) to t = 5 instead of 10
    (≈ 30 s).  Tolerance 0.02: the late mean moves by ≤ 0.004 between t = 10 and 20 and
    the frame-to-frame sd is ≤ 0.01 (measured, 32 rows); the slab-size spread (≈ 0.02)
    is not at stake since the row count is the table's."""
    r = calibration.measure_slab(2, 3.0, "symmetric", rows=32, t_end=5.0)
    chi = calibration.lookup(2, 3.0, "symmetric")
    assert r["sigma_pressure"] < -0.4  # the symmetric pressure force's negative tension
    assert abs(r["chi"] - chi) < 0.02, (r["chi"], chi)
    assert math.isclose(r["chi"], r["sigma_pair"] + r["sigma_pressure"], rel_tol=1e-12)


def test_cli_reports_a_missing_calibration_as_a_config_error(tmp_path, capsys):
    from pathlib import Path
    from isph import cli
    yaml = Path(__file__).resolve().parents[1] / "config" / "scenes" / "oscillating_drop.yaml"
    out = tmp_path / "x.h5"
    rc = cli.main(["run", str(yaml), "--set", "fluid.sigma_model=slab", "--set",
                   "numerics.h_ratio=1.9", "-o", str(out), "--quiet"])
    assert rc == 2
    assert "fluid.sigma_model" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("key, value", [("numerics.free_surface", "heuristic"),
                                        ("numerics.kappa_clip", False),
                                        ("numerics.eps_factor", 0.05)])
def test_slab_model_refuses_settings_it_was_not_measured_with(key, value):
    cfg = _cfg(**{"fluid.sigma_model": "slab", key: value})
    with pytest.raises(ConfigError, match=key):
        derive(cfg)
