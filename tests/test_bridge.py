"""Liquid bridge (paper §4): sessile-cap geometry, bridge connectivity, outcome rules,
k-section and Richardson helpers, the scene, a tiny end-to-end run and the workflow DAG.

References: Ennis et al. (1991) Eq. 30, v_c = (3πμR²/(2M))(1 + 1/e) ln(y/y_a) (the
paper quotes 0.16 m/s); spherical-cap volume 4/3πr³ − lens(R, r, δ) with
δ² = R² + r² − 2Rr cos θ.
"""
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from isph import config
from isph.io import read_frames
from isph.kinds import FLUID, SOLID
from isph.measure.bridge import (_Rules, bracket_of, bridge_state, measure_bridge,
                                 next_round, richardson, richardson_interval, rupture_mode)
from isph.rigid import solid_sphere
from isph.run import build, run
from isph.scenes.liquid_bridge import (cap_particles, drop_volume, ennis_critical_velocity,
                                       layout, lens_volume, sessile_cap)

REPO = Path(__file__).resolve().parents[1]
R = 25e-6


def test_lens_volume_limits():
    assert lens_volume(1.0, 0.5, 2.0) == 0.0
    assert lens_volume(1.0, 0.5, 0.2) == pytest.approx(4 / 3 * math.pi * 0.125)
    # two equal balls touching at half overlap: cap formula 2·πh²(3r − h)/3, h = r − d/2
    r, d = 1.0, 1.0
    hcap = r - d / 2
    assert lens_volume(r, r, d) == pytest.approx(2 * math.pi * hcap ** 2 * (3 * r - hcap) / 3)


@pytest.mark.parametrize("theta", [30.0, 60.0, 90.0, 120.0])
def test_sessile_cap_volume_and_angle(theta):
    V = 536e-18
    r, d, H, beta = sessile_cap(R, V, theta)
    assert drop_volume(R, r, theta) == pytest.approx(V, rel=1e-10)
    # angle between the outward normals at the contact line is θ
    P = R * np.array([math.cos(beta), math.sin(beta)])
    ns, nl = P / R, (P - [d, 0.0]) / r
    assert math.degrees(math.acos(np.dot(ns, nl))) == pytest.approx(theta, abs=1e-8)
    assert H == pytest.approx(d + r - R)
    if theta == 90.0:     # nearly a hemisphere (7 % smaller r: the sphere is convex)
        assert r == pytest.approx((3 * V / (2 * math.pi)) ** (1 / 3), rel=0.1)


def test_cap_particles_hold_the_liquid_mass():
    dx = 1.5e-6
    x, r, d, H, beta = cap_particles(np.zeros(3), [1.0, 0, 0], R, 536e-18, 90.0, dx)
    assert len(x) == round(536e-18 / dx ** 3)
    dist = np.linalg.norm(x, axis=1)
    assert dist.min() >= R                        # outside the solid
    assert np.all(x[:, 0] > 0)                    # on the facing side
    # on the sphere's cell-centred lattice (same as the wall shell)
    k = x / dx - 0.5
    assert np.allclose(k, np.round(k), atol=1e-6)


def test_ennis_eq30():
    """v_c = 9μ/(8Rρ_s) (1 + 1/e) ln(y/y_a) for a solid sphere: 0.036 ln(y/y_a) m/s here;
    the default y = drop height (θ = 90°) and y_a = 0.06 µm give ≈ 0.17 m/s, the
    paper's 0.16 m/s."""
    M, _ = solid_sphere(R, 2500.0, 3)
    v = ennis_critical_velocity(1e-3, R, M, 1.0, 1.0, 1.0 / math.e)
    assert v == pytest.approx(9e-3 / (8 * R * 2500.0) * 2.0, rel=1e-12)
    cfg = config.load(REPO / "config/scenes/liquid_bridge.yaml")
    L = layout(cfg.values, 4.5e-6, 1.5e-6)
    ve = ennis_critical_velocity(1e-3, R, M, 1.0, L["H"], cfg["geometry.asperity_height"])
    assert 0.14 < ve < 0.19


def test_bridge_state_connectivity():
    c = np.array([[-30e-6, 0, 0], [30e-6, 0, 0]])
    dx = 1.5e-6
    chain = np.array([[x, 0.0, 0.0] for x in np.arange(-5.5e-6, 5.6e-6, dx)])
    st = bridge_state(chain, c, R, 1.5 * dx)
    assert st["bridged"] and st["n_components"] == 1 and st["n_bridge"] == len(chain)
    broken = chain[np.abs(chain[:, 0]) > 1.0e-6]          # a gap of ≥ 2 dx in the middle
    st = bridge_state(broken, c, R, 1.5 * dx)
    assert not st["bridged"] and st["n_components"] == 2
    assert st["wet_a"] + st["wet_b"] == len(broken)
    assert st["free"] == 0
    # liquid resting 2 dx off both surfaces (as on the wall particles): a bridge only
    # for a reach that covers the standoff (the scene's default R + h, h = 3 dx)
    off = chain[np.abs(chain[:, 0]) < 5.5e-6 - 2 * dx + 1e-12]
    assert not bridge_state(off, c, R, 1.5 * dx)["bridged"]
    assert bridge_state(off, c, R, 1.5 * dx, reach=R + 3 * dx)["bridged"]


def test_rupture_mode_detachment():
    """A free ring between the spheres: no component wets both, most liquid is free,
    and with hardly any liquid left on the solids the break is a detachment."""
    c = np.array([[-30e-6, 0, 0], [30e-6, 0, 0]])
    dx = 1.5e-6
    ang = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    ring = np.c_[np.zeros_like(ang), 20e-6 * np.cos(ang), 20e-6 * np.sin(ang)]
    drop_a = np.array([[-30e-6 + R + 0.5 * dx, 0.0, 0.0]])      # one left on sphere A
    st = bridge_state(np.vstack([ring, drop_a]), c, R, 1.5 * dx, reach=R + 4.5e-6)
    assert not st["bridged"] and st["free"] == len(ring) and st["wet_a"] == 1
    assert st["contact_a"] == 1 and st["contact_b"] == 0
    assert rupture_mode(st["contact_a"] + st["contact_b"], contact_launch=200) == "detachment"
    assert rupture_mode(120, contact_launch=200) == "pinch-off"


def test_outcome_rules():
    r = _Rules(rupture_hold=1.0, u_tol=0.01)
    r.kin(0.0, 60.0, -1.0)
    r.bridge(0.0, False)                   # not yet bridged: nothing happens
    r.bridge(1.0, True)
    r.kin(2.0, 50.0, 0.5)                  # bounced
    r.bridge(3.0, False)
    r.bridge(3.5, True)                    # transient: reset
    r.bridge(4.0, False)
    r.bridge(4.5, False)
    assert r.outcome == 0                  # held only 0.5
    r.bridge(5.0, False)
    assert r.outcome == 2 and r.t_rupture == 4.0
    a = _Rules(rupture_hold=1.0, u_tol=0.01)
    a.bridge(1.0, True)
    a.kin(2.0, 50.0, -0.3)
    a.kin(3.0, 50.0, 0.2)                  # separating
    a.kin(4.0, 52.0, -0.005)               # within tolerance
    assert a.outcome == 0
    a.kin(5.0, 52.0, -0.05)                # recaptured with the bridge intact
    assert a.outcome == 1 and a.t_outcome == 5.0
    f = _Rules(rupture_hold=1.0, u_tol=0.01)
    f.kin(0.0, 60.0, -1.0)                 # approaching
    f.bridge(1.0, True)                    # the drops touch ...
    for t in (2.0, 3.0, 4.0):
        f.kin(t, 59.0 - t, -1.0)
        f.bridge(t, False)                 # ... and unlink again before the collision
    assert f.outcome == 0                  # not a rupture: the spheres never rebounded
    f.kin(5.0, 50.0, 0.5)                  # rebound
    f.bridge(5.0, False)
    f.bridge(6.5, False)
    assert f.outcome == 2 and f.t_rupture == 5.0


def test_k_section_helpers():
    res = {0.1: "agglomerated", 1.0: "ruptured"}
    v, lo, hi, conv = next_round(res, 2, 0.05)
    assert (lo, hi, conv) == (0.1, 1.0, False) and v == pytest.approx([0.4, 0.7])
    res.update({0.4: "agglomerated", 0.7: "ruptured"})
    v, lo, hi, _ = next_round(res, 2, 0.05)
    assert (lo, hi) == (0.4, 0.7) and v == pytest.approx([0.5, 0.6])
    assert next_round({0.4: "agglomerated", 0.44: "ruptured"}, 2, 0.05)[3]
    v, lo, hi, _ = next_round({0.5: "agglomerated"}, 2, 0.05)
    assert v == [1.0, 2.0] and math.isinf(hi)
    assert next_round({0.5: "ruptured"}, 2, 0.05)[0] == [0.125, 0.25]
    assert next_round({0.5: "ruptured"}, 2, 0.05, v_min=0.2)[0] == [0.2, 0.25]  # floor
    assert next_round({0.1: "ruptured"}, 2, 0.05, v_min=0.1)[0] == []       # at the floor
    # not monotone: v_c is the upper edge of the agglomeration region
    assert bracket_of({0.2: "ruptured", 0.3: "agglomerated", 0.1: "agglomerated"}) == \
        (0.3, math.inf, False)
    assert bracket_of({0.1: "ruptured", 0.2: "ruptured", 0.3: "agglomerated",
                       1.0: "ruptured"}) == (0.3, 1.0, False)     # the dx = 1 um map
    assert bracket_of({0.1: "agglomerated", 0.3: "ruptured"}) == (0.1, 0.3, True)
    with pytest.raises(ValueError):
        next_round({}, 2, 0.05)


def test_richardson_recovers_the_limit():
    dx = np.array([1.5, 1.0, 0.75])
    f = 1.3 + 0.4 * dx ** 1.7
    f0, p = richardson(dx, f)
    assert f0 == pytest.approx(1.3, abs=1e-8) and p == pytest.approx(1.7, abs=1e-6)
    assert math.isnan(richardson(dx, [1.0, 2.0, 1.5])[0])     # not monotone


def test_scene_models_only_the_cap():
    cfg = config.load(REPO / "config/scenes/liquid_bridge.yaml",
                      {"numerics.dx": 2.5e-6, "initial.approach_velocity": 2.0})
    der, setup = build(cfg)
    info, b = setup.info, setup.bodies
    nf = info["n_fluid"]
    assert np.all(setup.kind[:nf] == FLUID) and np.all(setup.kind[nf:] == SOLID)
    assert np.array_equal(b.rb.pid, np.arange(nf, len(setup.x)))   # ordering kept
    assert nf == 2 * round(536e-18 / der.dx ** 3)
    # a 70° cap keeps (1 − cos 70°)/2 = 33 % of the shell (lattice: within a few %)
    frac = (1 - math.cos(math.radians(70.0))) / 2
    assert info["n_solid"] / info["n_solid_full_shell"] == pytest.approx(frac, rel=0.06)
    M, I = solid_sphere(R, 2500.0, 3)
    assert np.allclose(b.rb.mass, M) and np.allclose(b.rb.com[:, 1:], 0.0)
    assert np.allclose(np.einsum("bii->bi", b.rb.inertia_body), I)
    assert np.all(b.rb.fixed) and not b.released            # held while settling
    carry = b.carry[:nf]
    assert np.all(setup.x[:nf][carry == 0, 0] < 0) and np.all(setup.x[:nf][carry == 1, 0] > 0)
    # the drops start more than the pair-force range 2h apart
    xa = setup.x[:nf][carry == 0, 0].max()
    xb = setup.x[:nf][carry == 1, 0].min()
    assert xb - xa > 2 * der.h


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A small, fast, super-critical collision (dx = 2.5 µm, v = 5 m/s; the kernel
    reaches 2h/R = 34° here, so a 75° cap)."""
    out = tmp_path_factory.mktemp("bridge") / "run.h5"
    cfg = config.load(REPO / "config/scenes/liquid_bridge.yaml",
                      {"numerics.dx": 2.5e-6, "initial.approach_velocity": 5.0,
                       "initial.settle_time": 1.0e-6, "numerics.t_end": 4.0e-5,
                       "output.every": 1.0e-6, "monitor.linger": 1.0e-6,
                       "geometry.cap_half_angle_deg": 75.0,
                       "output.progress": False})
    status, message, sim = run(cfg, out=str(out), progress=False)
    return out, status, message, sim


def test_tiny_collision_end_to_end(tiny_run):
    out, status, message, sim = tiny_run
    assert status == "ok" and message.startswith("stopped early: ruptured"), message
    frames = list(read_frames(out))
    c0 = frames[0].bodies["com"]
    held = [f for f in frames if f.t < 1.0e-6 - 1e-12]
    assert all(np.array_equal(f.bodies["com"], c0) for f in held)     # held while settling
    m = measure_bridge(out)
    assert m["outcome"] == "ruptured" and m["outcome_consistent"]
    assert m["t_bridge"] < m["t_rupture"] < m["t_end"]
    assert m["min_gap"] < 0.05 * R                                    # they collided
    t, u = np.array(m["series"]["t"]), np.array(m["series"]["u"])
    assert np.all(u[t < 1.0e-6 - 1e-12] == 0.0)                       # held
    assert u[t >= 1.0e-6][0] == pytest.approx(-5.0, rel=0.02)         # launched
    assert u.max() > 2.0                                              # bounced
    assert m["pressure_before_rupture"] is not None and m["snapshots"]
    assert m["cap_ok"]
    # a 5 m/s collision breaks the neck: the drops stay on their spheres
    assert m["rupture_mode"] == "pinch-off" and m["free_fraction_at_rupture"] < 0.5
    assert m["contact_at_launch"] > 0 and 0.0 < m["wall_standoff_launch"] < 3.0
    frac = (1 - math.cos(math.radians(75.0))) / 2
    assert m["particles"]["solid"] / m["particles"]["solid_full_shell"] == \
        pytest.approx(frac, rel=0.06)
    json.dumps(m)                                                      # JSON-able


def test_measure_cli(tiny_run):
    out = tiny_run[0]
    p = subprocess.run([sys.executable, "-m", "isph.cli", "measure", "bridge", str(out),
                        "--json"], capture_output=True, text=True, cwd=REPO)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["outcome"] == "ruptured" and len(d["series"]["t"]) > 10


def test_tiny_collision_restart_is_bitwise(tiny_run, tmp_path):
    """Resumed from a frame after the launch, the run stops at the same step with the
    same bodies, fluid and monitor state (held/released flags, outcome times)."""
    import h5py
    out, status, message, sim = tiny_run
    b = tmp_path / "resumed.h5"
    shutil.copy(out, b)
    with h5py.File(b, "r+") as f:
        names = sorted(f["frames"])
        for n in names[4:]:                         # keep t = 0 … 3 µs (launch at 1 µs)
            del f["frames"][n]
    cfg = config.load(REPO / "config/scenes/liquid_bridge.yaml",
                      {"numerics.dx": 2.5e-6, "initial.approach_velocity": 5.0,
                       "initial.settle_time": 1.0e-6, "numerics.t_end": 4.0e-5,
                       "output.every": 1.0e-6, "monitor.linger": 1.0e-6,
                       "geometry.cap_half_angle_deg": 75.0, "output.progress": False})
    status2, message2, _ = run(cfg, out=str(b), resume=True, progress=False)
    assert (status2, message2) == (status, message)
    fa, fb = list(read_frames(out))[-1], list(read_frames(b))[-1]
    assert fa.step == fb.step
    for k in ("x", "v", "p"):
        assert np.array_equal(getattr(fa, k), getattr(fb, k)), k
    for k in fa.bodies:
        if not k.startswith("trace_"):
            a, c = np.asarray(fa.bodies[k]), np.asarray(fb.bodies[k])
            nan = np.issubdtype(a.dtype, np.floating)
            assert np.array_equal(a, c, equal_nan=nan), k


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake not installed")
def test_workflow_dry_run():
    """bridge_quick's DAG (runs → measure → round checkpoint → table → figures)."""
    p = subprocess.run(["snakemake", "-n", "-F", "--cores", "2", "bridge_quick", "bridge"],
                       capture_output=True, text=True, cwd=REPO, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    for rule in ("bridge_run", "bridge_measure", "bridge_round", "bridge_table",
                 "bridge_figures"):
        assert rule in p.stdout


def test_richardson_interval_contains_the_limit():
    """Brackets around f = 2 + 3 dx²: the interval of the limit contains 2 and the
    mid-point estimate; narrower brackets give a narrower interval."""
    dx = np.array([2.0, 1.5, 1.0])
    f = 2.0 + 3.0 * dx ** 2
    wide = richardson_interval(dx, f - 0.2, f + 0.2)
    tight = richardson_interval(dx, f - 0.02, f + 0.02)
    assert wide[0] <= 2.0 <= wide[1]
    assert tight[0] <= 2.0 <= tight[1]
    assert tight[1] - tight[0] < wide[1] - wide[0]
    assert tight[2] <= 2.0 <= tight[3]


def _round(tmp_path, runs, search=None):
    """Run workflow/scripts/bridge_round.py on run summaries (round 0, verify)."""
    import runpy
    import sys
    import types
    scripts = str(REPO / "workflow" / "scripts")
    if scripts not in sys.path:
        sys.path.insert(0, scripts)
    files = []
    for i, d in enumerate(runs):
        f = tmp_path / f"run{i}.json"
        f.write_text(json.dumps({"t_rupture": math.nan, "steps": 1, "t_end": 1.0,
                                 "min_gap": 0.0, **d}))
        files.append(str(f))
    s = {"verify": True, "bracket": [0.1, 0.5], "k": 2, "tolerance": 0.05,
         "v_min": 0.05, "v_max": 10.0, "max_rounds": 8, **(search or {})}
    out = tmp_path / "round0.json"
    sm = types.SimpleNamespace(params=types.SimpleNamespace(search=s),
                               wildcards=types.SimpleNamespace(r="0"),
                               input=types.SimpleNamespace(runs=files, prev=[]),
                               output=types.SimpleNamespace(json=str(out)),
                               log=[str(tmp_path / "round0.log")])
    runpy.run_path(str(REPO / "workflow" / "scripts" / "bridge_round.py"),
                   init_globals={"snakemake": sm})
    return json.loads(out.read_text())


def test_round_leaves_out_an_unstable_undecided_run(tmp_path):
    """A run that stopped unstable before any outcome is not an agglomeration (it used to
    count as one: 'undecided' = no rupture seen); one that reached t_end bridged is."""
    r = _round(tmp_path, [
        {"approach_velocity": 0.3, "outcome": "agglomerated", "status": "ok"},
        {"approach_velocity": 0.7, "outcome": "undecided", "status": "unstable"},
        {"approach_velocity": 1.0, "outcome": "ruptured", "status": "ok"}])
    assert (r["lo"], r["hi"]) == (0.3, 1.0)
    r = _round(tmp_path, [
        {"approach_velocity": 0.3, "outcome": "agglomerated", "status": "ok"},
        {"approach_velocity": 0.7, "outcome": "undecided", "status": "ok"},
        {"approach_velocity": 1.0, "outcome": "ruptured", "status": "ok"}])
    assert (r["lo"], r["hi"]) == (0.7, 1.0)
