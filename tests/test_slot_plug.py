"""The slot plug (isph/scenes/slot_plug.py) and `isph measure plug`: geometry, bad input,
and the metric on synthetic run files whose answer is known (no time stepping)."""
import math

import numpy as np
import pytest

from isph import config
from isph.config import ConfigError
from isph.kinds import FLUID
from isph.measure.capillary import measure_plug
from isph.run import build
from isph.scenes.slot_plug import end_depth

from test_capillary_metrics import write_run

SCENE = "config/scenes/slot_plug.yaml"
SCRIPT = "benchmarks/slot_plug.py"   # for the ``script`` fixture (tests/conftest.py)


def _cfg(**over):
    return config.resolve({"scene": "slot_plug"}, over)


def test_ends_are_arcs_at_the_set_angle():
    dx = 6.25e-5
    cfg = _cfg(**{"geometry.width": 24 * dx, "wall.contact_angle_deg": 45.0})
    der, setup = build(cfg)
    x = setup.x[setup.kind == FLUID]
    w = 24 * dx
    ell = setup.info["plug_length"]
    assert ell == pytest.approx(2 * w + 8 * der.h)
    assert np.all(np.abs(x[:, 0]) < 0.5 * w)
    # area: the rectangle less two circular segments of half-angle 90° − θ
    R = 0.5 * w / math.cos(math.radians(45.0))
    a = math.radians(90.0 - 45.0)
    segment = R * R * (a - math.sin(a) * math.cos(a))
    assert len(x) * dx * dx == pytest.approx(w * ell - 2 * segment, rel=0.01)
    # the middle strip's lowest particle sits one sag above the plug's bottom contact line
    mid = np.abs(x[:, 0]) < dx
    assert x[mid, 1].min() == pytest.approx(end_depth(45.0, w), abs=dx)
    assert end_depth(90.0, w) == 0.0 and end_depth(120.0, w) < 0


@pytest.mark.parametrize("over, key", [
    ({"gravity": [0.0, -9.81]}, "'gravity'"),
    ({"geometry.width": 5.1e-4}, "'geometry.width'"),
    ({"fluid.sigma": 0.0}, "'fluid.sigma'"),
    ({"initial.ends": "round"}, "'initial.ends'"),
])
def test_bad_input_names_the_key(over, key):
    with pytest.raises(ConfigError, match=key):
        _cfg(**over)


def test_measure_plug_on_a_synthetic_plug(tmp_path):
    """Arc ends cut at 45°, a centreline pressure of −2σ cos 50°/w (half that across the
    rest of the width), a uniform speed and three particles pushed into the right plate:
    the metric reads them back."""
    dx = 6.25e-5
    w = 24 * dx
    cfg = _cfg(**{"geometry.width": w, "wall.contact_angle_deg": 45.0,
                  "numerics.t_end": 0.01, "output.every": 0.0025})
    der, setup = build(cfg)
    kind = setup.kind
    f = kind == FLUID
    sigma = der.sigma
    # each strip's end particles moved onto the 45° arcs (a lattice cut is a staircase,
    # which the fit reads 2–5° off at 24 Δx)
    R = 0.5 * w / math.cos(math.radians(45.0))
    sag, ell = end_depth(45.0, w), setup.info["plug_length"]
    for c in np.unique(np.round(setup.x[f, 0] / dx - 0.5)):
        col = np.flatnonzero(f & (np.round(setup.x[:, 0] / dx - 0.5) == c))
        u = (c + 0.5) * dx
        z = R - math.sqrt(R * R - u * u)
        setup.x[col[np.argmax(setup.x[col, 1])], 1] = ell - sag + z - 0.5 * dx
        setup.x[col[np.argmin(setup.x[col, 1])], 1] = sag - z + 0.5 * dx
    p_in = -2.0 * sigma * math.cos(math.radians(50.0)) / w
    frames = []
    for k, t in enumerate((0.0, 0.0025, 0.005, 0.0075, 0.01)):
        x = setup.x.copy()
        v = np.zeros_like(x)
        v[f, 0] = 0.01
        # the centreline (|x| < Δx) at p_in, the rest of the width at p_in/2
        p = np.where(f, np.where(np.abs(x[:, 0]) < dx, p_in, 0.5 * p_in)
                     + (1e-3 if k % 2 else -1e-3), 0.0)
        if t >= 0.0075:  # three particles near the bottom contact line into the plate
            rows = np.flatnonzero(f & (x[:, 1] > 1.5 * dx) & (x[:, 1] < 5.0 * dx)
                                  & (x[:, 0] > 0.5 * w - dx))
            x[rows, 0] = 0.5 * w + 0.6 * dx
        frames.append((t, x, v, p, kind))
    path = str(tmp_path / "plug.h5")
    write_run(path, cfg, frames)
    r = measure_plug(path)
    assert r["suction"] == pytest.approx(p_in, rel=1e-9)  # ±1e-3 Pa alternate, 2 late frames
    # full lattice rows of 24 between the ends, 2 of them on the centreline
    assert r["suction_mean"] == pytest.approx(p_in * (0.5 + 1.0 / 24.0), rel=1e-9)
    assert r["suction_jurin"] == pytest.approx(-2 * sigma * math.cos(math.radians(45)) / w)
    assert r["jurin_ratio"] == pytest.approx(math.cos(math.radians(50.0))
                                             / math.cos(math.radians(45.0)), rel=1e-9)
    assert r["theta_top_deg"] == pytest.approx(45.0, abs=0.01)
    assert r["theta_bottom_deg"] == pytest.approx(45.0, abs=0.01)
    assert r["curvature"] == pytest.approx(1.0 / R, rel=1e-3)
    assert r["sigma_implied"] == pytest.approx(-p_in / r["curvature"])
    assert r["in_wall"] == 3.0 and r["in_wall_depth_max"] == pytest.approx(0.6)
    assert r["speed_mean"] == pytest.approx(0.01)
    assert r["capillary_number"] == pytest.approx(der.mu * 0.01 / sigma)


def _initial_state_file(path, cfg):
    """A run file holding only the scene's initial state."""
    _, setup = build(cfg)
    write_run(str(path), cfg, [(0.0, setup.x, np.zeros_like(setup.x), np.zeros(len(setup.x)),
                                setup.kind)])
    return str(path)


def test_measure_plug_refuses_another_scene_and_a_short_plug(tmp_path):
    drop = _initial_state_file(tmp_path / "drop.h5", config.resolve({"scene": "static_drop"}, {}))
    with pytest.raises(ValueError, match="slot_plug"):
        measure_plug(drop)
    dx = 6.25e-5
    short = _initial_state_file(tmp_path / "short.h5", _cfg(**{"geometry.width": 16 * dx,
                                                               "geometry.plug_length": 20 * dx}))
    with pytest.raises(ValueError, match="geometry.plug_length"):
        measure_plug(short)


def test_slot_suction_deficit_shrinks_with_the_slot_width(tmp_path):
    """The slot meniscus's centreline suction, 8 and 16 Δx wide (h/Δx 3.5, calibrated
    30°, 0.02 s): below Jurin's −2σ cos θ/w in both — the deficit that sets the capillary
    rise's height in narrow slots (README, results/diagnostics/slot_plug.csv: 0.74 and
    0.92 of Jurin at 0.08 s) — and smaller in the wider slot.  Not a validation: it pins
    the measured trend so that a change to the wall or the free surface that moves it
    shows."""
    from isph.run import run
    ratios = {}
    for n in (8, 16):
        cfg = config.load(SCENE, {"geometry.width": n * 6.25e-5, "numerics.t_end": 0.02,
                                  "output.every": 0.0025, "output.progress": False})
        out = str(tmp_path / f"plug{n}.h5")
        assert run(cfg, out=out, progress=False)[0] == "ok"
        ratios[n] = measure_plug(out)["jurin_ratio"]
    assert 0.6 < ratios[8] < 0.85 and 0.8 < ratios[16] < 1.0
    assert ratios[16] > ratios[8] + 0.08


@pytest.mark.parametrize("alpha", [0.05, 0.0])
def test_measure_plug_leaves_out_a_short_step_frame_under_density_relaxation(tmp_path, alpha):
    """Under numerics.density_relaxation the source scales as 1/Δt², so a frame after a
    step cut short to land on it reads another pressure: it is left out (and counted);
    without the relaxation every late frame counts."""
    from isph.io import Frame, RunFile
    dx = 6.25e-5
    cfg = _cfg(**{"geometry.width": 16 * dx, "numerics.density_relaxation": alpha})
    der, setup = build(cfg)
    f = setup.kind == FLUID
    w = RunFile(str(tmp_path / "p.h5"), cfg, cfg["scene"], cfg["dim"])
    for k, (t, dt, p_in) in enumerate([(0.0, 1e-4, 0.0), (0.05, 1e-4, -20.0),
                                       (0.08, 1e-4, -20.0), (0.09, 4e-5, -5.0),
                                       (0.1, 1e-4, -20.0)]):
        p = np.where(f, p_in, 0.0)
        w.write_frame(Frame(t=t, step=k, dt=dt, x=setup.x, v=np.zeros_like(setup.x), p=p,
                            p_raw=p, kind=setup.kind, id=np.arange(len(p)),
                            a=np.zeros_like(setup.x), a_star=np.zeros_like(setup.x)))
    w.finish("ok")
    r = measure_plug(str(tmp_path / "p.h5"))
    if alpha > 0:
        assert r["frames_short_step"] == 1 and r["frames_used"] == 2
        assert r["suction"] == pytest.approx(-20.0)
    else:
        assert r["frames_short_step"] == 0 and r["frames_used"] == 3
        assert r["suction"] == pytest.approx(-15.0)


def test_plug_table_keys_its_rows_by_the_wall_pressure(tmp_path, script):
    """benchmarks/slot_plug.py's CSV: rows written before the wall_pressure column read
    as the mirror wall; a deficit-wall row of the same (Δx, w/Δx, h/Δx, adhesion) is a row
    of its own, and a row of the same key replaces the old one."""
    import csv
    path = tmp_path / "plug.csv"
    old = ("dx", "w_dx", "h_ratio", "adhesion", "rise_ratio")
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(old)
        wr.writerow(("6.25e-05", "16", "3.75", "lattice", "0.95"))

    def row(wp, ratio):
        r = dict.fromkeys(script.FIELDS)
        r.update(dx=6.25e-5, w_dx=16, h_ratio=3.75, adhesion="lattice", wall_pressure=wp,
                 rise_ratio=ratio)
        return r

    script.merge(path, [row("deficit", 0.98)])
    rows = script._read(path)
    assert sorted((r["wall_pressure"], float(r["rise_ratio"])) for r in rows) == [
        ("deficit", 0.98), ("mirror", 0.95)]
    script.merge(path, [row("deficit", 0.97)])
    assert sorted(float(r["rise_ratio"]) for r in script._read(path)) == [0.95, 0.97]
    with pytest.raises(ConfigError, match="numerics.wall_pressure"):
        script.main(["--wall-pressure", "deficet", "--widths", "8",
                     "-o", str(tmp_path / "x.csv")])
