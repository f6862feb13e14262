r"""Wetting of the discrete wall: the strength ratio s_ls/s_ll that gives a contact angle.

``wall.wetting_model: eq24`` (default, the paper) sets s_ls = s_ll (1 + cos θ)/2.  That is
Young–Dupré for a liquid and a solid that are continua of the same density, touching:
work of adhesion W = 2σ s_ls/s_ll, σ(1 + cos θ) = W.  The engine's wall is neither: the
wall particles carry the liquid's PPE pressure (≈ −P_v, mirror wall) but only s_ls of its
cohesion, so the liquid's first row stands off (1.1 Δx at 30°, 2.1 Δx at 90°), and the
gap's kernel deficiency lowers the pressure along the wetted wall (a partial Dirichlet
layer, like a thin vapour film).  A relaxed sessile drop then meets the wall at Eq. 24's
angle only within ≈ h of the contact line (the paper's six-particle method reads 28° /
59° / 95° for 30° / 60° / 90° at R₀/Δx = 10), while the drop outside the force range —
the macroscopic angle, the one in Young's force balance and in Jurin's law — is a
circular cap meeting the wall at 53° / 90° / 126° (circle fit; R₀/Δx = 20: 56° / 89° /
125°).  Measured on a relaxed flat film (2D, h/Δx 3.75, renormalised), the pair
adhesion Σ φ_ls per area is 1.80 σ at 30° and 0.64 σ at 90° against Eq. 24's 1.87 σ and
1.00 σ: the standoff explains part of the loss, the pressure layer the rest.

``wall.wetting_model: calibrated`` inverts the measured relation instead: the table
``isph/data/wetting_calibration.csv`` holds, per (dim, h/Δx, pressure gradient, wall
pressure, density relaxation) and strength ratio s_ls/s_ll, the macroscopic angle of a
relaxed sessile drop (semicircle of R₀/Δx = 20 in 2D relaxed to t = 15 without gravity
on a wall 8 R₀ wide, circle fit :func:`isph.measure.contact_angle.contact_angle_capfit`
averaged over t ≥ 11.25).  The ratio for a requested θ is interpolated linearly in cos θ between
tabulated rows (which must be monotone); a θ outside the tabulated range is an error.
This is a calibration on the sessile drop itself: the sessile angle at the calibration
resolution is met by construction and is *not* a validation.  The independent checks are
the sessile drop at other resolutions and the capillary rise (Jurin: a force balance on
the wetting tension σ cos θ, a different geometry).

Measured (2D, renormalised, mirror wall; the table):

    s_ls/s_ll       0.5    0.6    0.7    0.8    0.9    0.95   1.0    1.04   1.05   1.08
    h/Δx 3.0       123.6  110.7   96.0   81.7   63.5   52.5   39.1          26.8
    h/Δx 3.5       124.5  110.5   96.1   80.7   63.5   53.0*  40.8*  32.5*         22.1*
    h/Δx 3.75      124.5  110.5   96.1   81.2   63.4   53.0   40.6*  31.3*         20.0*
    Eq. 24         90.0   78.5   66.4   53.1   36.9   25.8    0

(* R₀/Δx = 40.)  The relation does not depend on h/Δx between 3 and 3.75 (the ratio for
60°–120° agrees to 0.004).  Resolution: at R₀/Δx = 10 / 20 / 40 the same ratio gives the
same angle within 1–2° down to ≈ 40° (ratio 1.0, h/Δx 3.75: 40.8° at R₀/Δx 20, 40.6°
at 40; h/Δx 3.5: 40.0°, 40.8°); below, the cap is
thinner than two force ranges and the circle fit reads low at R₀/Δx = 20 (1.04: 29.1°
interpolated at R₀/Δx = 20 against 32.5° at 40, h/Δx 3.5), hence the R₀/Δx = 40 rows
for ratios ≥ 1 at h/Δx 3.75 and ≥ 0.95 at 3.5 (h/Δx 3.0: R₀/Δx 20 only, its 30° is ≈ 3°
low).  A wall narrower than the spreading drop pins it (1.1 read 24.5° on a 4.9 R₀
wall, 7.0° on an 8 R₀ one); rows are measured on 8 R₀.  Fluid particles
enter the wall's top row at the contact line from ratio ≈ 0.93 on (4–10 at R₀/Δx = 20;
`n_below_wall`): the soft core of the cosine force is all that holds a contact-line
particle whose PPE pressure is ≈ p_o.

3D (h/Δx 3, renormalised, mirror wall; hemisphere of R₀/Δx = 10 relaxed to t = 8 on a
square wall 5 R₀ wide, ≈ 2 min each on one core; ratios ≥ 1 at R₀/Δx = 20, 32–44 min):

    s_ls/s_ll   0.6    0.7    0.8    0.85   0.9    0.925  0.95   0.975  1.0*   1.025* 1.05*  1.075*
    cap fit    115.2  100.3   87.2   78.6   69.5   63.7   57.9   51.5   45.4   38.0   29.9   17.3
    Eq. 24      78.5   66.4   53.1   45.6   36.9   31.8   25.8   18.2    0

(* R₀/Δx = 20; 0.5 detaches; the 0.6 drop still rocks, ± 4.6°.)  The same picture as in
2D, ≈ 5° less wetting at a given ratio: Eq. 24's 60° (0.75) gives a cap of 94.6° at R₀/Δx
8, 93.5° at 16.  Below ≈ 45° the 3D cap at R₀/Δx 10 is thinner than the kernel (30°:
0.45 R₀ = 4.5 Δx against 2h = 6 Δx), hence the R₀/Δx = 20 rows; where the two sizes meet
they agree (1.0: 44.7° at R₀/Δx 10, the row this one replaced; 45.4° at 20).  Those drops
spread past their final angle and recoil (1.05: 26.2° at t = 2, 29.9 ± 0.06° for t ≥ 6),
so their angle is reached by a receding contact line.  In 3D the contact line sinks into
the wall lattice's hollows from ≈ 0.94 (60°) on: 84–140 of 1,088 liquid particles more
than Δx/2 below the wall plane at R₀/Δx 8 (44–68 at 16; 264–340 at 16 for 30°, 1.05);
none at 0.78 (90°).

Dewetting angles need gravity (as in the paper's §3.2) and a wall that holds the drop.
The mirror wall lets a drop go below s_ls/s_ll ≈ 0.5 (≈ 125°; at ρgR₀²/σ = 0.5 too:
0.4, 0.3, 0.2 lift off), the deficit wall (``numerics.wall_pressure: deficit``) keeps its
first row closer (1.0–1.3 Δx) and holds it down to 0.25 with gravity.  Rows measured with
gravity carry its Bond number ρgR₀²/σ in ``bond``, and their angle is the Young–Laplace
profile fit's (:func:`isph.measure.contact_angle.contact_angle_gravity_fit`; a circle
fit reads a 150° drop at Bo 0.5 as 129°).  Deficit wall, 2D, h/Δx 3.75, renormalised
(R₀/Δx 20, t = 15; late mean and sd):

    s_ls/s_ll   0.25*  0.26*  0.27*  0.28*  0.3*   0.35*  0.4*   0.5    0.6    0.7    0.8    0.9    1.0
    angle       157.6  154.2  151.4  148.9  144.7  136.5  128.7  114.9  103.1   90.0   76.1   59.9   40.8
    sd            7.2    5.9    4.5    2.9    2.0    0.9    0.5    0.4    0.3    0.2    0.2    0.1    0.1

(* at Bo 0.5.)  Below 0.3 the drop rocks on the wall (late sd 3–7°) but stays on it.  The
profile fit's angle hardly depends on the gravity: 0.3 reads 144.7° at Bo 0.5 and
145.7 ± 1.1° at Bo 1.0 (the mirror wall's 0.5: 124.5° without gravity, the table, and
125.0° at Bo 0.5).  These rows were remeasured in session 24, when the pressure force's
clamp of the deficit wall pressure went (:mod:`isph.pressure`): with it 0.3 read 147.6°
and 0.28, 0.27, 0.25 lifted off (the first row jumped to 2.85 Δx off the wall
particles), so 150° was out of reach; rows from 0.35 to 1.0 moved by 0.9° or less.
Density relaxation (``numerics.density_relaxation`` α, :mod:`isph.pressure`) is part of a
calibration's identity (column ``density_relaxation``, a key of :data:`KEYS`): a calibrated
run uses only the rows measured at its own α, and an α without rows is refused naming the
key.  On the deficit wall α matters: it takes out the dense packing above the wall (kernel
fill 1.06–1.14 → 1.03–1.05) that lets the projection's base mode pass −1 near R₀/Δx 80,
and the same ratio wets more: by ≤ 1.3° from 1.0 to 0.7 (40–90°), 2.3–2.6° at 0.6–0.5,
4–9° from 0.4 to 0.25 (at α = 0: 128.7° → 157.6°; the α = 0 drops there rock, sd
0.5–7°, these 0.4–2.4°).  Deficit wall with α = 0.05 (same runs, session 25):

    s_ls/s_ll   0.2*   0.22*  0.24*  0.25*  0.26*  0.27*  0.28*  0.3*   0.35*  0.4*   0.5    0.6    0.7    0.8    0.9    1.0    1.04†  1.08†
    angle       166.4  157.7  151.1  148.9  146.9  145.0  142.9  139.3  131.4  124.7  112.3  100.8   88.7   75.5   60.0   39.9   32.6   23.9
    sd            5.0    4.3    1.4    2.4    1.2    0.6    1.1    0.6    0.6    0.4    0.3    0.4    0.3    0.2    0.1    0.2    0.02   0.2

(* at Bo 0.5; below 0.24 the drop rocks, sd 4–5°.  † R₀/Δx 40, as the mirror wall's
rows below 40°.)  Calibrated from these rows, finer drops hold
their angle (the validation, README): 110° (no gravity) / 120° / 140° / 150° (Bo 0.5)
read 110.0 / 120.2 / 140.7 / 152.4° at R₀/Δx 40 and 110.6 / 120.4 / 140.6 / 152.7° at
60, 120° 120.85° at 80, 30° 30.0 / 32.7° at 40 / 60 (still spreading at t = 15; a 20°
cap recedes only to 22.9°: hysteresis, as on the mirror wall but weaker).  Without α,
from the α = 0 rows: 112.2 / 122.6 / 142.0 / 151.8° and 112.5 / 123.7 / 142.5 /
152.1°.  On the mirror wall α = 0.05 moves the angle by 0.6° or less (h/Δx 3.5, the
capillary rise's and the slot plug's setting; 0.5 / 0.7 / 0.9 / 1.0 / 1.08: 124.1 /
95.9 / 63.3 / 41.2 / 22.7° against 124.5 / 96.1 / 63.5 / 40.8 / 22.1° at α = 0; 30° takes
s_ls/s_ll 1.0523 against 1.0510), and by 0.5° or less at h/Δx 3.75 (session 26; the
pipeline's h/Δx 3.75 rise cases and the slot plug's mirror rows there run with α 0.05):
0.5 / 0.7 / 0.9 / 1.0 / 1.04 / 1.08: 124.3 / 96.1 / 63.5 / 40.6 / 31.2 / 20.5° against
124.5 / 96.1 / 63.4 / 40.6 / 31.3 / 20.0°; 30° takes 1.0451 against 1.0454.

Rows are written by

    python -m isph.wetting --dim 2 --h-ratio 3.75 --pressure-gradient renormalised \
        --ratios 0.5,0.6,0.7,0.8,0.9,0.95 --jobs 2 --write
    python -m isph.wetting --dim 2 --h-ratio 3.75 --pressure-gradient renormalised \
        --ratios 1.0,1.04,1.08 --radius-dx 40 --jobs 2 --write

    python -m isph.wetting --dim 3 --h-ratio 3 --pressure-gradient renormalised \
        --ratios 0.5,0.6,0.7,0.8,0.85,0.9,0.925,0.95,0.975 --jobs 2 --write
    python -m isph.wetting --dim 3 --h-ratio 3 --pressure-gradient renormalised \
        --ratios 1.0,1.025,1.05,1.075 --radius-dx 20 --jobs 2 --write

    python -m isph.wetting --dim 2 --h-ratio 3.75 --wall-pressure deficit \
        --ratios 0.5,0.6,0.7,0.8,0.9,1.0 --write
    python -m isph.wetting --dim 2 --h-ratio 3.75 --wall-pressure deficit --bond 0.5 \
        --ratios 0.25,0.26,0.27,0.28,0.3,0.35,0.4 --write

    python -m isph.wetting --dim 2 --h-ratio 3.75 --wall-pressure deficit \
        --density-relaxation 0.05 --ratios 0.5,0.6,0.7,0.8,0.9,1.0 --write
    python -m isph.wetting --dim 2 --h-ratio 3.75 --wall-pressure deficit \
        --density-relaxation 0.05 --bond 0.5 \
        --ratios 0.2,0.22,0.24,0.25,0.26,0.27,0.28,0.3,0.35,0.4 --write
    python -m isph.wetting --dim 2 --h-ratio 3.75 --wall-pressure deficit \
        --density-relaxation 0.05 --ratios 1.04,1.08 --radius-dx 40 --jobs 2 --write
    python -m isph.wetting --dim 2 --h-ratio 3.5 --density-relaxation 0.05 \
        --ratios 0.5,0.6,0.7,0.8,0.9 --write
    python -m isph.wetting --dim 2 --h-ratio 3.5 --density-relaxation 0.05 \
        --ratios 0.95,1.0,1.04,1.08 --radius-dx 40 --write
    python -m isph.wetting --dim 2 --h-ratio 3.75 --density-relaxation 0.05 \
        --ratios 0.4,0.5,0.6,0.7,0.8,0.9,0.95 --jobs 2 --write
    python -m isph.wetting --dim 2 --h-ratio 3.75 --density-relaxation 0.05 \
        --ratios 1.0,1.04,1.08 --radius-dx 40 --jobs 2 --write

(one sessile run per ratio; 2D ≈ 25 s each on one core at R₀/Δx = 20, ≈ 5 min at 40;
``--keep DIR`` keeps the run files);
``snakemake --cores 2 wetting_calibration`` reruns every row of the shipped table and
compares (workflow/rules/wetting.smk).
"""
from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import tables
from .config import ConfigError

TABLE = Path(__file__).with_name("data") / "wetting_calibration.csv"
#: a calibration's identity: the settings that change the angle a strength ratio gives
KEYS = ("dim", "h_ratio", "pressure_gradient", "wall_pressure", "density_relaxation")
#: the table's columns (density_relaxation last: tables written before it read as α = 0)
FIELDS = ("dim", "h_ratio", "pressure_gradient", "wall_pressure", "ratio", "angle_capfit",
          "angle_capfit_sd", "angle_paper", "standoff", "radius_dx", "t_end", "status",
          "wall_s", "bond", "density_relaxation")
#: the sessile run of a calibration row (units: R₀ = 1, ρ = σ = 1, μ = 0.05)
#: wall_width: the wall's extent [R₀], wide enough for the base of a 15° cap (2D: 6.0 R₀)
RUN = {2: {"radius_dx": 20, "t_end": 15.0, "every": 0.25, "wall_width": 8.0},
       3: {"radius_dx": 10, "t_end": 8.0, "every": 0.25, "wall_width": 5.0}}


class WettingCalibrationMissing(ConfigError):
    """No (or too little) tabulated wetting for the requested combination or angle."""


def _check(dim, h_ratio, pressure_gradient, wall_pressure, density_relaxation=0.0):
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    if not (isinstance(h_ratio, (int, float)) and math.isfinite(h_ratio) and h_ratio > 0):
        raise ValueError(f"h_ratio must be a positive number, got {h_ratio!r}")
    if pressure_gradient not in ("symmetric", "renormalised"):
        raise ValueError(f"pressure_gradient must be 'symmetric' or 'renormalised', "
                         f"got {pressure_gradient!r}")
    if wall_pressure not in ("mirror", "deficit"):
        raise ValueError(f"wall_pressure must be 'mirror' or 'deficit', got {wall_pressure!r}")
    if not (isinstance(density_relaxation, (int, float)) and math.isfinite(density_relaxation)
            and 0.0 <= density_relaxation <= 1.0):
        raise ValueError(f"density_relaxation must be a number in [0, 1], "
                         f"got {density_relaxation!r}")


def read_table(path=TABLE):
    """Rows of the table as dicts (numbers converted; a row without ``bond`` or
    ``density_relaxation``, as written before those columns existed, was measured without
    gravity and without density relaxation: 0)."""
    rows = tables.read_rows(path, FIELDS, text=("pressure_gradient", "wall_pressure", "status"),
                            ints=("dim", "radius_dx"))
    for r in rows:
        r["bond"] = r["bond"] or 0.0
        r["density_relaxation"] = r["density_relaxation"] or 0.0
    return rows


def _same(r, dim, h_ratio, pressure_gradient, wall_pressure, density_relaxation):
    return (r["dim"] == dim and r["pressure_gradient"] == pressure_gradient
            and r["wall_pressure"] == wall_pressure
            and math.isclose(r["h_ratio"], h_ratio, rel_tol=0, abs_tol=1e-9)
            and math.isclose(r["density_relaxation"], density_relaxation, rel_tol=0,
                             abs_tol=1e-9))


def _usable_rows(dim, h_ratio, pressure_gradient, wall_pressure, path, density_relaxation=0.0):
    """The combination's rows that ended 'ok' with an angle, sorted by ratio; raises if
    fewer than two."""
    _check(dim, h_ratio, pressure_gradient, wall_pressure, density_relaxation)
    table = read_table(path)
    rows = [r for r in table
            if _same(r, dim, h_ratio, pressure_gradient, wall_pressure, density_relaxation)
            and r["status"] == "ok" and r["angle_capfit"] is not None]
    if len(rows) < 2:
        have = sorted({tuple(r[k] for k in KEYS) for r in table})
        raise WettingCalibrationMissing(
            f"config key 'wall.wetting_model': no wetting calibration for dim={dim}, "
            f"numerics.h_ratio={h_ratio}, numerics.pressure_gradient={pressure_gradient}, "
            f"numerics.wall_pressure={wall_pressure}, numerics.density_relaxation="
            f"{density_relaxation} (tabulated {KEYS}: {have}); compute it with "
            f"`python -m isph.wetting --dim {dim} --h-ratio {h_ratio} --pressure-gradient "
            f"{pressure_gradient} --wall-pressure {wall_pressure} --density-relaxation "
            f"{density_relaxation} --ratios ... --write` or use wall.wetting_model: eq24")
    return sorted(rows, key=lambda r: r["ratio"])


def curve(dim, h_ratio, pressure_gradient, wall_pressure, path=TABLE, density_relaxation=0.0):
    """(ratios, cos θ_macro) of the usable rows, sorted by ratio; raises if none."""
    rows = _usable_rows(dim, h_ratio, pressure_gradient, wall_pressure, path,
                        density_relaxation)
    return (np.array([r["ratio"] for r in rows]),
            np.cos(np.radians([r["angle_capfit"] for r in rows])))


def ratio_for_angle(theta_deg, dim, h_ratio, pressure_gradient, wall_pressure, path=TABLE,
                    gravity=None, density_relaxation=0.0):
    """s_ls/s_ll whose relaxed sessile drop meets the wall at θ (its macroscopic angle:
    circle fit, or the Young–Laplace fit for rows measured under gravity), by linear
    interpolation in cos θ of the tabulated rows.  ``gravity`` (the run's vector, if
    given): an angle whose rows needed gravity to keep the drop on the wall (``bond`` >
    0) is refused for a run without any.  ``density_relaxation``: the run's α
    (``numerics.density_relaxation``); only rows measured at that α are used."""
    if not (isinstance(theta_deg, (int, float)) and math.isfinite(theta_deg)
            and 0.0 < theta_deg < 180.0):
        raise ValueError(f"contact angle must be in (0, 180) degrees, got {theta_deg!r}")
    rows = _usable_rows(dim, h_ratio, pressure_gradient, wall_pressure, path,
                        density_relaxation)
    ratio = np.array([r["ratio"] for r in rows])
    c = np.cos(np.radians([r["angle_capfit"] for r in rows]))
    if np.any(np.diff(c) <= 0):
        raise WettingCalibrationMissing(
            "config key 'wall.wetting_model': the tabulated angles are not monotone in the "
            f"strength ratio (ratios {ratio.tolist()}, angles "
            f"{np.round(np.degrees(np.arccos(c)), 2).tolist()}); remeasure the rows")
    want = math.cos(math.radians(theta_deg))
    if not c[0] <= want <= c[-1]:
        lo, hi = np.degrees(np.arccos(c[-1])), np.degrees(np.arccos(c[0]))
        raise WettingCalibrationMissing(
            f"config key 'wall.contact_angle_deg': {theta_deg}° is outside the calibrated "
            f"range {lo:.1f}°–{hi:.1f}° (strength ratios {ratio[0]:g}–{ratio[-1]:g}) for "
            f"dim={dim}, h/Δx={h_ratio}, {pressure_gradient}, {wall_pressure}, "
            f"density_relaxation {density_relaxation:g}; extend the "
            "table with `python -m isph.wetting ... --ratios ...` or use wetting_model: eq24")
    if gravity is not None and not np.any(np.asarray(gravity, dtype=float)):
        k = int(np.clip(np.searchsorted(c, want), 1, len(c) - 1))
        bond = np.array([r["bond"] for r in rows[k - 1:k + 1]])
        if np.any(bond > 0):
            raise WettingCalibrationMissing(
                f"config key 'gravity': {theta_deg}° on the {wall_pressure} wall is calibrated "
                f"with gravity (Bond number rho g R0^2/sigma = {bond.max():g}): without it "
                "the drop leaves the wall; set gravity into the wall (e.g. gravity: [0, "
                f"-{bond.max():g}] for the sessile scene's rho = sigma = R0 = 1)")
    return float(np.interp(want, c, ratio))


def _check_bond(bond):
    if not (isinstance(bond, (int, float)) and math.isfinite(bond) and 0.0 <= bond <= 2.0):
        raise ValueError(f"bond (ρ g R₀²/σ) must be a number in [0, 2], got {bond!r}")
    return float(bond)


def sessile_config(dim, h_ratio, pressure_gradient, wall_pressure, ratio, radius_dx=None,
                   t_end=None, overrides=None, bond=0.0, density_relaxation=0.0):
    """The calibration's sessile run as a resolved Config (``overrides``: dotted keys set
    on top, e.g. another ``wall.adhesion``; benchmarks/sessile_adhesion.py).  ``bond``:
    the Bond number ρgR₀²/σ of a gravity into the wall (0: none), for ratios whose drop
    leaves the wall without it.  ``density_relaxation``: ``numerics.density_relaxation``."""
    from . import config as _config
    _check(dim, h_ratio, pressure_gradient, wall_pressure, density_relaxation)
    bond = _check_bond(bond)
    d = RUN[dim]
    n = int(radius_dx if radius_dx is not None else d["radius_dx"])
    raw = {"scene": "sessile_drop", "dim": dim,
           "geometry": {"radius": 1.0, "wall_width": d["wall_width"]},
           "numerics": {"dx": 1.0 / n, "h_ratio": float(h_ratio),
                        "t_end": float(t_end if t_end is not None else d["t_end"]),
                        "pressure_gradient": pressure_gradient, "wall_pressure": wall_pressure,
                        "density_relaxation": float(density_relaxation)},
           "fluid": {"rho": 1.0, "sigma": 1.0, "mu": 0.05},
           "wall": {"strength_ratio": float(ratio)},
           "output": {"every": d["every"], "progress": False}}
    if bond:
        raw["gravity"] = [0.0] * (dim - 1) + [-bond]  # R₀ = ρ = σ = 1: g = Bo
    return _config.resolve(raw, overrides)


def measure_row(dim, h_ratio, pressure_gradient, wall_pressure, ratio, radius_dx=None,
                t_end=None, overrides=None, bond=0.0, keep=None, density_relaxation=0.0):
    """Run one calibration drop; the table row (status 'ok', or why not).  ``overrides``,
    ``bond``: as for :func:`sessile_config`; ``keep``: a folder to keep the run file in
    (``sessile_`` + :func:`row_name` + ``.h5``; default: a temporary file, deleted).
    With gravity the row's macroscopic angle (``angle_capfit``) is the Young–Laplace
    profile fit's
    (:func:`isph.measure.contact_angle.contact_angle_gravity_fit`), not the circle's."""
    from .measure.capillary import measure_contact_angle
    from .run import run
    cfg = sessile_config(dim, h_ratio, pressure_gradient, wall_pressure, ratio, radius_dx, t_end,
                         overrides, bond, density_relaxation)
    row = {"dim": dim, "h_ratio": float(h_ratio), "pressure_gradient": pressure_gradient,
           "wall_pressure": wall_pressure, "ratio": float(ratio),
           "radius_dx": int(round(1.0 / cfg["numerics.dx"])), "t_end": cfg["numerics.t_end"],
           "bond": float(bond), "density_relaxation": float(density_relaxation)}
    name = f"sessile_{row_name(row)}.h5"
    if keep is not None:
        os.makedirs(keep, exist_ok=True)
    with (tempfile.TemporaryDirectory() if keep is None
          else contextlib.nullcontext(keep)) as folder:
        out = os.path.join(folder, name)
        t0 = time.perf_counter()
        status, message, _ = run(cfg, out=out, progress=False)
        row["wall_s"] = round(time.perf_counter() - t0, 1)
        m = measure_contact_angle(out) if status == "ok" else {}
    if status != "ok":
        row["status"] = status
    elif m.get("detached") or m.get("angle_macro_late_mean") is None:
        row["status"] = "detached" if m.get("detached") else "no_angle"
    else:
        row["status"] = "ok"
    # the macroscopic angle: the cap fit's, or with gravity the Young–Laplace fit's
    row["angle_capfit"] = m.get("angle_macro_late_mean")
    row["angle_capfit_sd"] = m.get("angle_macro_late_std")
    row["angle_paper"] = m.get("angle_paper_late_mean")
    row["standoff"] = m.get("wall_standoff")
    return row


def row_name(r):
    """A row's run as a file-name stem, every setting that makes the run in it:
    ``d{dim}_hr{h/Δx}_{gradient}_{wall}_r{ratio}_n{R₀/Δx}_t{t_end}_bo{Bond}_a{α}`` (the
    kept run files, the ``wetting_calibration`` rule's row files)."""
    return (f"d{int(r['dim'])}_hr{float(r['h_ratio']):g}_{r['pressure_gradient']}"
            f"_{r['wall_pressure']}_r{float(r['ratio']):g}_n{int(r['radius_dx'])}"
            f"_t{float(r['t_end']):g}_bo{float(r['bond']):g}"
            f"_a{float(r.get('density_relaxation') or 0.0):g}")


def row_key(r):
    """A table row's identity, also its sort order: combination and strength ratio."""
    return (r["dim"], r["pressure_gradient"], r["wall_pressure"], round(r["h_ratio"], 9),
            round(r.get("density_relaxation") or 0.0, 9), round(r["ratio"], 9))


def write_rows(new, path=TABLE):
    """Insert or replace rows (same :func:`row_key`) in the table."""
    fresh = {row_key(r) for r in new}
    rows = [r for r in read_table(path) if row_key(r) not in fresh] + list(new)
    rows.sort(key=row_key)
    tables.write_rows(path, rows, FIELDS)


def _one(args):
    import numba
    numba.set_num_threads(1)
    return measure_row(*args)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m isph.wetting",
                                 description="Macroscopic contact angle of relaxed sessile "
                                             "drops against the strength ratio s_ls/s_ll "
                                             "(wall.wetting_model: calibrated).")
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--h-ratio", type=float, default=3.75)
    ap.add_argument("--pressure-gradient", default="renormalised",
                    choices=("symmetric", "renormalised"))
    ap.add_argument("--wall-pressure", default="mirror", choices=("mirror", "deficit"))
    ap.add_argument("--ratios", required=True, help="comma-separated s_ls/s_ll values")
    ap.add_argument("--radius-dx", type=int, default=None, help="R₀/Δx of the drop")
    ap.add_argument("--t-end", type=float, default=None)
    ap.add_argument("--bond", type=float, default=0.0,
                    help="Bond number ρgR₀²/σ of a gravity into the wall (default 0: none); "
                         "the angle is then the Young–Laplace profile fit's")
    ap.add_argument("--density-relaxation", type=float, default=0.0,
                    help="numerics.density_relaxation α of the runs (default 0)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once (one thread each)")
    ap.add_argument("--write", action="store_true", help="write the rows into the table")
    ap.add_argument("--table", default=str(TABLE), help="table path (default: %(default)s)")
    ap.add_argument("--keep", default=None, metavar="DIR",
                    help="keep each run's file in DIR (default: deleted after measuring)")
    a = ap.parse_args(argv)
    try:
        ratios = [float(s) for s in a.ratios.split(",") if s.strip()]
    except ValueError:
        ap.error(f"--ratios: comma-separated numbers needed, got {a.ratios!r}")
    if not ratios or any(not (0 < r <= 2) for r in ratios):
        ap.error("--ratios: values in (0, 2] needed")
    try:
        _check_bond(a.bond)
    except ValueError as e:
        ap.error(f"--bond: {e}")
    try:
        _check(a.dim, a.h_ratio, a.pressure_gradient, a.wall_pressure, a.density_relaxation)
    except ValueError as e:
        ap.error(str(e))
    jobs = [(a.dim, a.h_ratio, a.pressure_gradient, a.wall_pressure, r, a.radius_dx, a.t_end,
             None, a.bond, a.keep, a.density_relaxation) for r in ratios]
    def collect(results):
        rows = []
        for row in results:
            rows.append(row)
            print(", ".join(f"{k}={row.get(k)}" for k in FIELDS), flush=True)
        return rows
    if a.jobs > 1:
        from multiprocessing import get_context
        with get_context("spawn").Pool(a.jobs) as pool:
            rows = collect(pool.imap(_one, jobs))
    else:
        rows = collect(measure_row(*j) for j in jobs)
    if a.write:
        write_rows(rows, a.table)
        print(f"written: {a.table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
