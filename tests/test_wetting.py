"""Wetting calibration (isph/wetting.py, wall.wetting_model: calibrated) and the film scene.

References: Eq. 24 (the default); the table's inversion is checked against hand-made
tables; the physics checks (an independent resolution, the capillary rise) are in
tests/test_capillary_physics.py.
"""
import math

import numpy as np
import pytest

from isph import capillary, config, wetting
from isph.config import ConfigError
from isph.scenes import get_scene
from isph.setup import derive, strength_ratio

KEY = dict(dim=2, h_ratio=3.75, pressure_gradient="renormalised", wall_pressure="mirror")


def _table(tmp_path, pairs, status="ok", **column):
    """A hand-made table of KEY's combination: rows (ratio, angle) of ``pairs``; each
    keyword a column with one value per row (e.g. ``bond=[0.5, 0.0]``)."""
    rows = [dict(KEY, ratio=r, angle_capfit=a, angle_capfit_sd=0.5, angle_paper=None,
                 standoff=1.2, radius_dx=20, t_end=15.0, status=status, wall_s=1.0,
                 **{k: v[i] for k, v in column.items()})
            for i, (r, a) in enumerate(pairs)]
    p = tmp_path / "wet.csv"
    wetting.write_rows(rows, p)
    return p


def test_ratio_interpolates_in_cos_theta(tmp_path):
    p = _table(tmp_path, [(0.5, 120.0), (0.75, 90.0), (1.0, 50.0)])
    assert wetting.ratio_for_angle(90.0, **KEY, path=p) == pytest.approx(0.75)
    # between 90° and 50°: linear in cos θ
    want = 0.75 + 0.25 * (math.cos(math.radians(70)) - 0.0) / math.cos(math.radians(50))
    assert wetting.ratio_for_angle(70.0, **KEY, path=p) == pytest.approx(want, rel=1e-12)


def test_write_rows_replaces_the_same_ratio_and_keeps_the_others(tmp_path):
    p = _table(tmp_path, [(0.5, 120.0), (1.0, 50.0)])
    _table(tmp_path, [(0.5, 118.0)])  # same file: merges
    rows = {r["ratio"]: r["angle_capfit"] for r in wetting.read_table(p)}
    assert rows == {0.5: 118.0, 1.0: 50.0}


@pytest.mark.parametrize("theta", [30.0, 150.0])
def test_angle_outside_the_table_is_an_error(tmp_path, theta):
    p = _table(tmp_path, [(0.5, 120.0), (0.75, 90.0), (1.0, 50.0)])
    with pytest.raises(wetting.WettingCalibrationMissing, match="wall.contact_angle_deg"):
        wetting.ratio_for_angle(theta, **KEY, path=p)


def test_non_monotone_table_is_an_error(tmp_path):
    p = _table(tmp_path, [(0.5, 120.0), (0.75, 80.0), (1.0, 90.0)])
    with pytest.raises(wetting.WettingCalibrationMissing, match="monotone"):
        wetting.ratio_for_angle(100.0, **KEY, path=p)


def test_missing_combination_names_the_key(tmp_path):
    p = _table(tmp_path, [(0.5, 120.0), (1.0, 50.0)])
    with pytest.raises(wetting.WettingCalibrationMissing, match="wall.wetting_model"):
        wetting.ratio_for_angle(90.0, **dict(KEY, h_ratio=2.0), path=p)
    # rows that did not end 'ok' do not count
    q = _table(tmp_path, [(0.5, 120.0), (1.0, 50.0)], status="detached")
    with pytest.raises(wetting.WettingCalibrationMissing):
        wetting.ratio_for_angle(90.0, **KEY, path=q)


@pytest.mark.parametrize("theta", [0.0, 180.0, float("nan"), 200.0])
def test_bad_angle(tmp_path, theta):
    p = _table(tmp_path, [(0.5, 120.0), (1.0, 50.0)])
    with pytest.raises(ValueError, match="contact angle"):
        wetting.ratio_for_angle(theta, **KEY, path=p)


def test_default_is_eq24_and_strength_ratio_overrides():
    cfg = config.resolve({"scene": "sessile_drop", "wall": {"contact_angle_deg": 60.0}})
    assert strength_ratio(cfg) == pytest.approx(0.75)
    der = derive(cfg)
    assert der.s_ls == pytest.approx(capillary.solid_strength(der.s_ll, 60.0))
    cfg = config.resolve({"scene": "sessile_drop", "wall": {"strength_ratio": 1.05}})
    assert derive(cfg).s_ls == pytest.approx(1.05 * derive(cfg).s_ll)


def test_strength_ratio_conflicts_with_the_calibrated_model():
    with pytest.raises(ConfigError, match="wall.strength_ratio"):
        config.resolve({"scene": "sessile_drop",
                        "wall": {"strength_ratio": 0.8, "wetting_model": "calibrated"}})


@pytest.mark.parametrize("v", [0.0, -0.1, 2.5, float("nan")])
def test_bad_strength_ratio(v):
    with pytest.raises(ConfigError, match="wall.strength_ratio"):
        config.resolve({"scene": "sessile_drop", "wall": {"strength_ratio": v}})


def test_shipped_table_is_monotone_and_gives_more_wetting_for_smaller_angles():
    """Every shipped combination inverts, and the calibrated ratio exceeds Eq. 24's
    (the discrete wall wets less than Eq. 24 assumes: measured cap-fit angles 53–126°
    for Eq.-24 angles 30–90°, module doc)."""
    combos = {tuple(r[k] for k in wetting.KEYS) for r in wetting.read_table()}
    assert combos, "no shipped wetting table"
    for combo in combos:
        kw = dict(zip(wetting.KEYS, combo))
        ratio, c = wetting.curve(**kw)
        assert np.all(np.diff(c) > 0), combo
        th = 90.0
        if c[0] <= 0.0 <= c[-1]:
            assert wetting.ratio_for_angle(th, **kw) > capillary.solid_strength(1.0, th)


def test_shipped_table_covers_the_issue_angles_on_the_renormalised_mirror_wall():
    """Issue 3's sessile angles: 30°, 60°, 90° (2D, h/Δx 3.75, and 3D, h/Δx 3); each
    ratio lies between the tabulated rows that bracket it (none extrapolated)."""
    for dim, h in ((2, 3.75), (3, 3.0)):
        kw = dict(dim=dim, h_ratio=h, pressure_gradient="renormalised", wall_pressure="mirror")
        ratio, c = wetting.curve(**kw)
        for th in (30.0, 60.0, 90.0):
            r = wetting.ratio_for_angle(th, **kw)
            k = np.searchsorted(c, math.cos(math.radians(th)))
            assert 0 < k < len(c) and ratio[k - 1] <= r <= ratio[k], (dim, th)


def test_film_scene_is_a_periodic_layer_on_the_wall():
    cfg = config.resolve({"scene": "sessile_drop", "geometry": {"shape": "film"}})
    der = derive(cfg)
    s = get_scene("sessile_drop").build(cfg, der)
    fluid = s.kind == 0
    assert s.box.periodic[0] and not s.box.periodic[1]
    assert s.x[fluid, 1].min() == pytest.approx(0.5 * der.dx)
    assert s.x[~fluid, 1].max() == pytest.approx(-0.5 * der.dx)
    P = s.info["period"]
    assert P > 4 * der.h
    # the lattice tiles the period: columns at (k + 1/2) Δx, k < P/Δx
    cols = np.unique(np.round(s.x[fluid, 0] / der.dx - 0.5).astype(int))
    assert cols.min() == 0 and cols.max() == round(P / der.dx) - 1


def test_film_scene_rejects_a_film_without_bulk():
    with pytest.raises(ConfigError, match="geometry.radius"):
        cfg = config.resolve({"scene": "sessile_drop",
                              "geometry": {"shape": "film", "radius": 0.3}})
        get_scene("sessile_drop").build(cfg, derive(cfg))


def test_rows_without_a_bond_column_read_as_no_gravity(tmp_path):
    p = tmp_path / "old.csv"
    p.write_text("dim,h_ratio,pressure_gradient,wall_pressure,ratio,angle_capfit,"
                 "angle_capfit_sd,angle_paper,standoff,radius_dx,t_end,status,wall_s\n"
                 "2,3.75,renormalised,mirror,0.5,124.5,0.5,,2.1,20,15,ok,25\n")
    (row,) = wetting.read_table(p)
    assert row["bond"] == 0.0 and row["angle_capfit"] == 124.5
    assert row["density_relaxation"] == 0.0


def test_calibration_run_with_gravity_into_the_wall():
    cfg = wetting.sessile_config(2, 3.75, "renormalised", "mirror", 0.3, bond=0.5)
    assert list(cfg["gravity"]) == [0.0, -0.5]
    assert cfg["fluid.rho"] == 1.0 and cfg["fluid.sigma"] == 1.0  # g = Bo for R₀ = 1
    cfg3 = wetting.sessile_config(3, 3.0, "renormalised", "mirror", 0.6, bond=0.1)
    assert list(cfg3["gravity"]) == [0.0, 0.0, -0.1]
    assert list(wetting.sessile_config(2, 3.75, "renormalised", "mirror", 0.6)["gravity"]) \
        == [0.0, 0.0]
    for bad in (-0.1, float("nan"), 5.0, "0.5"):
        with pytest.raises(ValueError, match="bond"):
            wetting.sessile_config(2, 3.75, "renormalised", "mirror", 0.3, bond=bad)
    with pytest.raises(SystemExit):
        wetting.main(["--ratios", "0.3", "--bond", "-1"])
    for bad in ("1.0,x", "-1", "nan"):
        with pytest.raises(SystemExit):
            wetting.main(["--ratios", bad])
    for bad in ("-0.1", "nan", "2"):
        with pytest.raises(SystemExit):
            wetting.main(["--ratios", "0.3", "--density-relaxation", bad])


def test_angle_calibrated_under_gravity_needs_gravity(tmp_path):
    p = _table(tmp_path, [(0.3, 147.0), (0.4, 130.0), (0.5, 115.0), (0.7, 90.0)],
               bond=[0.5, 0.5, 0.0, 0.0])
    # between gravity rows, or a gravity row and a plain one: refused without gravity
    for theta in (140.0, 120.0):
        with pytest.raises(wetting.WettingCalibrationMissing, match="'gravity'"):
            wetting.ratio_for_angle(theta, **KEY, path=p, gravity=[0.0, 0.0])
        r = wetting.ratio_for_angle(theta, **KEY, path=p, gravity=[0.0, -0.5])
        assert 0.3 < r < 0.5
    # plain rows only: no gravity needed; no gravity given: no check
    assert wetting.ratio_for_angle(100.0, **KEY, path=p, gravity=[0.0, 0.0]) > 0.5
    assert wetting.ratio_for_angle(140.0, **KEY, path=p) == pytest.approx(
        wetting.ratio_for_angle(140.0, **KEY, path=p, gravity=[0.0, -0.5]))


def test_calibration_run_files_are_kept_on_request(tmp_path):
    keep = tmp_path / "runs"
    table = tmp_path / "wet.csv"
    wetting.main(["--ratios", "0.9", "--radius-dx", "5", "--t-end", "0.25", "--keep",
                  str(keep), "--write", "--table", str(table)])
    (f,) = keep.glob("*.h5")
    assert f.name == "sessile_d2_hr3.75_renormalised_mirror_r0.9_n5_t0.25_bo0_a0.h5"
    from isph.io import read_last_frame
    assert read_last_frame(f).t == pytest.approx(0.25)
    (row,) = wetting.read_table(table)
    assert row["ratio"] == 0.9 and row["radius_dx"] == 5


def test_density_relaxation_selects_its_own_rows(tmp_path):
    """α (``numerics.density_relaxation``) is part of a calibration's identity: rows at
    α = 0.05 are used for a run at 0.05 only, and an α without rows is refused naming the
    key (on the deficit wall α = 0.05 moves the angle by 3–4°, session 24)."""
    p = _table(tmp_path, [(0.5, 120.0), (1.0, 60.0), (0.5, 110.0), (1.0, 50.0)],
               density_relaxation=[0.0, 0.0, 0.05, 0.05])
    assert len(wetting.read_table(p)) == 4  # same ratio, other α: both rows kept
    assert wetting.ratio_for_angle(90.0, **KEY, path=p) == pytest.approx(0.75)
    a = wetting.ratio_for_angle(110.0, **KEY, path=p, density_relaxation=0.05)
    assert a == pytest.approx(0.5)
    with pytest.raises(wetting.WettingCalibrationMissing, match="density_relaxation"):
        wetting.ratio_for_angle(90.0, **KEY, path=p, density_relaxation=0.1)
    with pytest.raises(ValueError, match="density_relaxation"):
        wetting.ratio_for_angle(90.0, **KEY, path=p, density_relaxation=-0.1)


def test_calibrated_run_uses_the_rows_of_its_density_relaxation():
    """The shipped deficit-wall rows at α = 0.05 wet more than those at α = 0 for the same
    ratio (0.5: 112.3° against 114.9°, session 25), so a calibrated 120° takes a smaller
    s_ls/s_ll with α; an α that is not tabulated is a configuration error naming the key."""
    raw = {"scene": "sessile_drop", "gravity": [0.0, -0.5],
           "wall": {"contact_angle_deg": 120.0, "wetting_model": "calibrated"},
           "numerics": {"pressure_gradient": "renormalised", "wall_pressure": "deficit",
                        "density_relaxation": 0.0}}
    r0 = strength_ratio(config.resolve(raw))
    raw["numerics"]["density_relaxation"] = 0.05
    r5 = strength_ratio(config.resolve(raw))
    assert 0.4 < r0 < 0.5  # the α = 0 bound of the test this one replaced
    assert 0.4 < r5 < r0 - 0.01
    raw["numerics"]["density_relaxation"] = 0.1
    with pytest.raises(ConfigError, match="numerics.density_relaxation"):
        derive(config.resolve(raw))
    mirror = {"scene": "sessile_drop", "wall": {"contact_angle_deg": 30.0,
                                                "wetting_model": "calibrated"},
              "numerics": {"pressure_gradient": "renormalised", "h_ratio": 3.5,
                           "density_relaxation": 0.05}}
    assert strength_ratio(config.resolve(mirror)) > 1.0
