"""Gravity-driven liquid film on a wall: does the pairwise-force liquid flow at all?

A film of depth H = 0.5 mm on a flat wall, periodic in x (2.5 mm), free surface on top,
the capillary-rise liquid (ρ 1000 kg/m³, σ 0.01419 N/m, μ 0.005 Pa s; h/Δx 3.5,
renormalised pressure force, calibrated 30° wall), gravity (g_x, −9.81) m/s², from the
lattice at rest.  Reference: Nusselt's steady film, mean velocity U_N = g_x H²/(3ν)
(no slip at the wall face y = 0, no shear at the free surface), reached after a few
H²/ν = 0.05 s.  The wall shear stress that drives it is τ_w = ρ g_x H (0.5 Pa per m/s²).

The question is the capillary rise's (README, session 12): a column that stops wherever it
arrives.  A film that does not flow under a wall stress τ_w has a yield stress above τ_w.

    python benchmarks/film_flow.py [--out results/diagnostics/film_flow.csv] [--only WALL]

Writes one row per case: Δx, h/Δx, wall model, σ, g_x, τ_w [Pa], τ_w/(σ/Δx), start, U/U_N
at t = 0.15 s and its mean over t ≥ 0.1 s.  Starts: ``lattice`` (the scene's), ``relaxed``
(``initial.packing: relaxed``, a disordered packing of the same particles,
isph/packing.py) and ``sheared`` (the h/Δx 3.5 g_x = 5 film's last frame, put at rest: a
liquid that shear has disordered).  The h/Δx and wall rows ask whether the yield belongs
to the bulk liquid or to its grip on the wall lattice (``calibrated_normal``: the
calibrated wall with ``wall.adhesion: normal``, its pair force on the liquid projected on
the wall normal; ``calibrated_smooth``: ``wall.adhesion: smooth``, its tangential part
from the wall as the continuum of its cells).  About 10 minutes on one core;
``--only WALL`` runs one wall's rows and merges them into ``--out``.
"""
import argparse
import csv
import os
import tempfile

import numpy as np

from isph import config
from isph._numba import set_threads
from isph.integrator import Simulation, State
from isph.io import RunFile, read_frames, read_last_frame
from isph.run import build, run

H, RHO, MU, SIGMA = 0.5e-3, 1000.0, 0.005, 0.01419
# (dx [m], sigma [N/m], g_x [m/s^2], h/dx, wall.wetting_model, start)
CAL, EQ24, CAL_NORMAL, CAL_SMOOTH = ("calibrated", "eq24", "calibrated_normal",
                                     "calibrated_smooth")
ADHESION = {CAL_NORMAL: "normal", CAL_SMOOTH: "smooth"}
CASES = [(6.25e-5, 0.0, 1.0, 3.5, CAL, "lattice"),
         (6.25e-5, SIGMA, 1.0, 3.5, CAL, "lattice"), (6.25e-5, SIGMA, 2.0, 3.5, CAL, "lattice"),
         (6.25e-5, SIGMA, 5.0, 3.5, CAL, "lattice"),
         (1.25e-4, SIGMA, 1.0, 3.5, CAL, "lattice"), (3.125e-5, SIGMA, 1.0, 3.5, CAL, "lattice"),
         (6.25e-5, SIGMA, 1.0, 3.5, CAL, "sheared"), (6.25e-5, SIGMA, 1.0, 3.5, CAL, "relaxed"),
         # the wall: Eq. 24's weaker wall (s_ls/s_ll 0.933 against the calibrated 1.051)
         (6.25e-5, SIGMA, 1.0, 3.5, EQ24, "lattice"), (6.25e-5, SIGMA, 0.5, 3.5, EQ24, "lattice"),
         # h/dx: the calibrated wall at 3.0 and 3.75
         (6.25e-5, SIGMA, 1.0, 3.0, CAL, "lattice"), (6.25e-5, SIGMA, 1.0, 3.75, CAL, "lattice"),
         (6.25e-5, SIGMA, 0.25, 3.75, CAL, "lattice"), (6.25e-5, SIGMA, 1.0, 3.75, CAL, "relaxed"),
         (3.125e-5, SIGMA, 1.0, 3.75, CAL, "lattice"),
         # the calibrated wall with wall.adhesion: normal (no tangential grip; the film
         # slides as a plug) at a tenth of the smallest stress above
         (6.25e-5, SIGMA, 0.1, 3.5, CAL_NORMAL, "lattice"),
         # h/dx at a quarter of the smallest stress: Eq. 24's wall, and the calibrated at 0.1
         (6.25e-5, SIGMA, 0.25, 3.25, EQ24, "lattice"),
         (6.25e-5, SIGMA, 0.25, 3.75, EQ24, "lattice"),
         (6.25e-5, SIGMA, 0.25, 4.0, EQ24, "lattice"),
         (6.25e-5, SIGMA, 0.25, 4.25, EQ24, "lattice"),
         (6.25e-5, SIGMA, 0.1, 3.75, CAL, "lattice"),
         # the calibrated wall with wall.adhesion: smooth (each wall particle's force
         # averaged over 3 x 3 points of its cell): the paper's h/dx 3.5, which grips
         (6.25e-5, SIGMA, 1.0, 3.5, CAL_SMOOTH, "lattice"),
         (6.25e-5, SIGMA, 0.25, 3.5, CAL_SMOOTH, "lattice"),
         (6.25e-5, SIGMA, 0.1, 3.5, CAL_SMOOTH, "lattice"),
         (6.25e-5, SIGMA, 0.1, 3.75, CAL_SMOOTH, "lattice")]


def film_config(dx, sigma, gx, h_ratio=3.5, wetting=CAL, packing="lattice"):
    """The film scene (hydrostatic_tank, periodic in x) for one case."""
    return config.resolve({"scene": "hydrostatic_tank", "dim": 2}, {
        "numerics.dx": dx, "numerics.h_ratio": h_ratio, "geometry.periodic_x": True,
        "geometry.width": 2.5e-3, "geometry.depth": H, "gravity": [gx, -9.81],
        "fluid.sigma": sigma, "fluid.mu": MU, "fluid.rho": RHO,
        "numerics.pressure_gradient": "renormalised",
        "wall.wetting_model": CAL if wetting in ADHESION else wetting,
        "wall.adhesion": ADHESION.get(wetting, "lattice"),
        "wall.contact_angle_deg": 30.0, "numerics.t_end": 0.15, "output.every": 0.005,
        "initial.packing": packing, "output.progress": False})


def readings(path):
    """One read of a run file: (t, mean x-velocity of the liquid) per frame, and for the
    last frame the mean x-velocity of the liquid's lowest eighth of depth over that of its
    top eighth (1 for a plug, < 1 for a sheared film; Nusselt's no-slip parabola: 0.12)."""
    frames = list(read_frames(path))
    t = np.array([fr.t for fr in frames])
    u = np.array([fr.v[fr.kind == 0, 0].mean() for fr in frames])
    last = frames[-1]
    y, ux = last.x[last.kind == 0, 1], last.v[last.kind == 0, 0]
    top = y.max()
    return t, u, float(ux[y < top / 8].mean() / ux[y > 7 * top / 8].mean())


def run_film(cfg, path, start_from=None):
    """Run the film into ``path``, from the lattice or, with ``start_from``, from that run
    file's last frame put at rest.  Returns (status, t, u, wall/top velocity ratio)."""
    if start_from is None:
        status = run(cfg, out=path, progress=False)[0]
    else:
        der, setup = build(cfg)
        fr = read_last_frame(start_from)
        zero = np.zeros_like(fr.x)
        state = State(t=0.0, step=0, x=fr.x, v=zero.copy(), a=zero.copy(), p=fr.p_raw,
                      kind=fr.kind, id=fr.id, dt=0.0, a_star_max=0.0, a_star=zero.copy())
        w = RunFile(path, cfg, cfg["scene"], cfg["dim"])
        status, message = Simulation(cfg, der, setup, writer=w, state=state).run(progress=False)
        w.finish(status, message)
    return (status, *readings(path))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/diagnostics/film_flow.csv")
    ap.add_argument("--only", default=None, help="run only the cases of this wall (e.g. "
                    "calibrated_smooth) and merge their rows into --out")
    args = ap.parse_args(argv)
    set_threads(1)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        sheared = os.path.join(tmp, "film_sheared_source.h5")
        for dx, sigma, gx, hr, wet, start in CASES:
            if args.only is not None and wet != args.only:
                continue
            path = os.path.join(tmp, f"film_{dx}_{sigma}_{gx}_{hr}_{wet}_{start}.h5")
            if (dx, sigma, gx, hr, wet, start) == (6.25e-5, SIGMA, 5.0, 3.5, CAL, "lattice"):
                path = sheared
            cfg = film_config(dx, sigma, gx, hr, wet, "relaxed" if start == "relaxed" else
                              "lattice")
            status, t, u, wall_top = run_film(cfg, path,
                                              sheared if start == "sheared" else None)
            un = gx * H * H / (3.0 * MU / RHO)
            tau = RHO * gx * H
            row = {"dx_m": dx, "h_ratio": hr, "wall": wet, "sigma_N_per_m": sigma, "g_x": gx,
                   "tau_wall_Pa": tau, "tau_over_sigma_per_dx": tau / (SIGMA / dx),
                   "start": start, "status": status,
                   "U_over_Nusselt_last": u[-1] / un,
                   "U_over_Nusselt_late_mean": u[t >= 0.1].mean() / un,
                   "u_wall_over_top": wall_top}
            rows.append(row)
            print(", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                            for k, v in row.items()), flush=True)
    if args.only is not None and os.path.exists(args.out):
        with open(args.out, newline="") as fh:
            old = list(csv.DictReader(fh))
        rows = [r for r in old if r["wall"] != args.only] + rows
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
