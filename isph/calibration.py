r"""Surface tension of the discrete interface: the relaxed-slab calibration.

``fluid.sigma_model: kirkwood_buff`` (default, the paper's Eqs. 20–21) sets s_ll from σ
with λ of the Kirkwood–Buff integral over a *lattice* half-space.  The interface that
the engine then relaxes to is not that lattice, and with the symmetric pressure force
(Eq. 3) the PPE pressure that holds the cohesion adds a stress of its own: the surface
tension the liquid actually has is χ σ with χ ≠ 1.

``fluid.sigma_model: slab`` divides the requested σ by the tabulated χ of the run's
(dim, h/Δx, pressure gradient) before Eqs. 20–21, so the relaxed flat interface carries
the σ that was asked for.  χ is the *mechanical* surface tension of a relaxed periodic
slab,

    χ σ = (1/2A) Σ_pairs (z_ab f_ab,z − x_ab,∥·f_ab,∥/(d − 1)) ,

summed over every pair term the engine applies — the cosine force and the SPH pressure
force written as a pair force (:func:`isph.measure.capillary.slab_surface_tension`) —
and averaged over the second half of the run.  Nothing in χ is fitted to a drop: drop
periods, Laplace jumps and capillary rise stay independent checks.  s_ls keeps its
ratio to s_ll (Eq. 24), P_v is that of the new s_ll.

Measured (table below; 2D 32 rows to t = 10, 3D 14 rows to t = 6):

    2D symmetric     h/Δx 2.5 0.449 | 2.75 0.552 | 3.0 0.475 | 3.25 0.534 | 3.5 0.498 | 3.75 0.545
    2D renormalised  h/Δx            2.75 1.020 | 3.0 0.953 | 3.25 1.017 |            3.75 1.019
    3D (h/Δx 3)      symmetric 0.434, renormalised 1.046

The pressure part is −0.48 σ (2D) and −0.61 σ (3D) at every h/Δx with the symmetric
form and 0 with the renormalised one; the pair part moves with h/Δx (2D: 0.93–1.03 σ
symmetric, 0.95–1.02 σ renormalised; 3D 1.05 σ either) as the relaxed surface layer fits
the cut-off.  (The renormalised rows before the eigenvalue bound of
:func:`isph.forces.renormalisation` were 0.86–0.90 in 2D and 0.845 in 3D: the unbounded
M⁻¹ opened the outer layers to ≈ 1.2 Δx.)
Slab size: 24 / 32 / 48 rows give 0.539 / 0.545 / 0.564 (symmetric) and 1.020 / 1.019 /
1.028 (renormalised) at h/Δx = 3.75 — ``chi_spread`` 0.013 and 0.004.

What it buys (2D oscillating drop, h/Δx = 3.75, period error against Eq. 26,
Kirkwood–Buff → slab): symmetric +51 % → +12.4 % (A/Δx = 20), +38 % → +5.0 % (40);
renormalised +5.8 % → +6.5 % (20), +0.2 % → +1.8 % (40) — with χ ≈ 1 a 2 % correction.
Static drop (L/Δx = 32): Laplace jump symmetric −56 % → −20 %, renormalised +6.0 % →
+2.8 %.  What is left for the symmetric form is the curved interface relaxing
differently from the flat one and, for Δp, the virial term: P_v is 25× Δp there, so
0.3 % in P_v is 8 % in Δp.

The table ``isph/data/sigma_calibration.csv`` is written by

    python -m isph.calibration --dim 2 --h-ratio 3.75 --pressure-gradient renormalised --write

(one relaxed-slab run: 35–80 s in 2D, 5–6 min in 3D on one core).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import tables
from .config import ConfigError

TABLE = Path(__file__).with_name("data") / "sigma_calibration.csv"
#: relaxed-slab run per dimension: rows through the thickness (= rows along the period),
#: end time and sampling interval (units: slab thickness 1, ρ = σ = 1, μ = 0.05)
SLAB = {2: {"rows": 32, "t_end": 10.0, "every": 0.25},
        3: {"rows": 14, "t_end": 6.0, "every": 0.5}}
FIELDS = ("dim", "h_ratio", "pressure_gradient", "rows", "t_end", "chi", "chi_sd",
          "chi_spread", "sigma_pair", "sigma_pressure", "n_frames", "wall_s")


#: the settings every tabulated χ was measured with (besides dim, h/Δx, pressure gradient)
MEASURED_WITH = {"numerics.free_surface": "nair_tomar", "numerics.kappa_clip": True,
                 "numerics.eps_factor": 0.01}


class CalibrationMissing(ConfigError):
    """No tabulated χ for the requested (dim, h/Δx, pressure gradient)."""


def check_settings(cfg):
    """ConfigError if the run differs from the slab runs in a setting that changes the
    relaxed interface (the table would then be silently wrong)."""
    for key, want in MEASURED_WITH.items():
        if cfg[key] != want:
            raise ConfigError(f"config key 'fluid.sigma_model': slab χ is tabulated for "
                              f"{key}={want!r} only (this run: {cfg[key]!r}); measure it with "
                              f"those settings or use fluid.sigma_model: kirkwood_buff")


def _check(dim, h_ratio, pressure_gradient):
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    if not (isinstance(h_ratio, (int, float)) and math.isfinite(h_ratio) and h_ratio > 0):
        raise ValueError(f"h_ratio must be a positive number, got {h_ratio!r}")
    if pressure_gradient not in ("symmetric", "renormalised"):
        raise ValueError(f"pressure_gradient must be 'symmetric' or 'renormalised', "
                         f"got {pressure_gradient!r}")


def read_table(path=TABLE):
    """Rows of the calibration table as dicts (numbers converted)."""
    return tables.read_rows(path, FIELDS, text=("pressure_gradient",),
                            ints=("dim", "rows", "n_frames"))


def _is_row(r, dim, h_ratio, pressure_gradient):
    """Whether table row r is the one of (dim, h/Δx, pressure gradient)."""
    return (r["dim"] == dim and r["pressure_gradient"] == pressure_gradient
            and math.isclose(r["h_ratio"], h_ratio, rel_tol=0, abs_tol=1e-9))


def lookup(dim, h_ratio, pressure_gradient, path=TABLE):
    """χ = σ_relaxed / σ_set for the combination; raises :class:`CalibrationMissing`."""
    _check(dim, h_ratio, pressure_gradient)
    rows = read_table(path)
    for r in rows:
        if _is_row(r, dim, h_ratio, pressure_gradient):
            return float(r["chi"])
    have = sorted({(r["dim"], r["h_ratio"], r["pressure_gradient"]) for r in rows})
    raise CalibrationMissing(
        f"config key 'fluid.sigma_model': no slab calibration for dim={dim}, "
        f"numerics.h_ratio={h_ratio}, numerics.pressure_gradient={pressure_gradient} "
        f"(tabulated: {have}); compute it with `python -m isph.calibration --dim {dim} "
        f"--h-ratio {h_ratio} --pressure-gradient {pressure_gradient} --write` or use "
        f"fluid.sigma_model: kirkwood_buff")


def slab_config(dim, h_ratio, pressure_gradient, rows=None, t_end=None, every=None):
    """The relaxed-slab run as a resolved Config (σ by Kirkwood–Buff, so χ is measured)."""
    from . import config as _config
    _check(dim, h_ratio, pressure_gradient)
    d = SLAB[dim]
    rows = int(rows if rows is not None else d["rows"])
    if rows < math.ceil(4 * h_ratio):
        raise ValueError(f"rows={rows}: the slab must be at least 4h = {4 * h_ratio:g} rows "
                         f"thick to have a bulk between its two surfaces")
    raw = {"scene": "static_drop", "dim": dim,
           "geometry": {"shape": "slab", "side": 1.0},
           "numerics": {"dx": 1.0 / rows, "h_ratio": float(h_ratio),
                        "t_end": float(t_end if t_end is not None else d["t_end"]),
                        "pressure_gradient": pressure_gradient},
           "fluid": {"rho": 1.0, "sigma": 1.0, "mu": 0.05, "sigma_model": "kirkwood_buff"},
           "output": {"every": float(every if every is not None else d["every"]),
                      "progress": False}}
    return _config.resolve(raw)


def measure_slab(dim, h_ratio, pressure_gradient, rows=None, t_end=None, every=None,
                 threads=None):
    """Run the relaxed slab and return χ (mean over the second half), its frame-to-frame
    standard deviation, the pair and pressure parts, frames used and wall time [s]."""
    from .io import read_frames
    from .measure.capillary import slab_surface_tension
    from .run import run
    cfg = slab_config(dim, h_ratio, pressure_gradient, rows, t_end, every)
    if threads:
        import numba
        numba.set_num_threads(int(threads))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "slab.h5")
        t0 = time.perf_counter()
        status, message, sim = run(cfg, out=out, progress=False)
        wall = time.perf_counter() - t0
        if status != "ok":
            raise RuntimeError(f"calibration slab run ended '{status}': {message}")
        der, period = sim.der, float(sim.box.lengths[0])
        rows_ = []
        for fr in read_frames(out):
            f = fr.kind == 0
            s = slab_surface_tension(fr.x[f], fr.p_raw[f] - cfg["numerics.p_ambient"], period,
                                     der, pressure_gradient)
            rows_.append((fr.t, s["pair"], s["pressure"]))
    v = np.array(rows_)
    late = v[v[:, 0] >= 0.5 * v[-1, 0]]
    tot = (late[:, 1] + late[:, 2]) / cfg["fluid.sigma"]
    return {"dim": dim, "h_ratio": float(h_ratio), "pressure_gradient": pressure_gradient,
            "rows": int(round(1.0 / cfg["numerics.dx"])), "t_end": cfg["numerics.t_end"],
            "chi": float(tot.mean()), "chi_sd": float(tot.std(ddof=1)) if len(tot) > 1 else 0.0,
            "chi_spread": None,
            "sigma_pair": float(late[:, 1].mean()), "sigma_pressure": float(late[:, 2].mean()),
            "n_frames": int(len(late)), "wall_s": round(wall, 1)}


def write_row(row, path=TABLE):
    """Insert or replace the row of (dim, h_ratio, pressure_gradient) in the table."""
    rows = [r for r in read_table(path)
            if not _is_row(r, row["dim"], row["h_ratio"], row["pressure_gradient"])]
    rows.append(row)
    rows.sort(key=lambda r: (r["dim"], r["pressure_gradient"], r["h_ratio"]))
    tables.write_rows(path, rows, FIELDS)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m isph.calibration",
                                 description="Relaxed-slab surface-tension factor χ "
                                             "(fluid.sigma_model: slab).")
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--h-ratio", type=float, default=3.75)
    ap.add_argument("--pressure-gradient", default="symmetric",
                    choices=("symmetric", "renormalised"))
    ap.add_argument("--rows", type=int, default=None, help="rows through the slab")
    ap.add_argument("--t-end", type=float, default=None)
    ap.add_argument("--spread", type=str, default=None,
                    help="comma-separated row counts: χ at each, the spread (max − min)/2 "
                         "goes to chi_spread")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--write", action="store_true", help="write the row into the table")
    ap.add_argument("--table", default=str(TABLE), help="table path (default: %(default)s)")
    a = ap.parse_args(argv)
    row = measure_slab(a.dim, a.h_ratio, a.pressure_gradient, a.rows, a.t_end,
                       threads=a.threads)
    print(", ".join(f"{k}={row[k]}" for k in FIELDS), flush=True)
    if a.spread:
        chis = [row["chi"]]
        for n in (int(s) for s in a.spread.split(",") if s.strip()):
            r = measure_slab(a.dim, a.h_ratio, a.pressure_gradient, n, a.t_end,
                             threads=a.threads)
            print(f"rows={n}: chi={r['chi']:.4f} (sd {r['chi_sd']:.4f}, {r['wall_s']} s)",
                  flush=True)
            chis.append(r["chi"])
        row["chi_spread"] = 0.5 * (max(chis) - min(chis))
        print(f"chi_spread={row['chi_spread']:.4f}")
    if a.write:
        write_row(row, a.table)
        print(f"written: {a.table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
