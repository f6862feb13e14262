"""Before/after of the compiled AMG V-cycle and of keeping the AMG hierarchy over several
solves (issue 7; isph/amg.py, isph/pressure.py).  Same process, same scene; each variant
runs the same steps from the same start, variants alternate over ``--reps`` repetitions
and the fastest repetition counts.

    python benchmarks/amg_vcycle.py --threads 2 --out results/bench/amg_vcycle.csv

Variants (all numerics.preconditioner: amg, CG on the full PPE matrix):
``pyamg``         what the engine did until this change: a fresh smoothed-aggregation
                  hierarchy every solve, applied by ``ml.aspreconditioner()``;
``vcycle``        the same hierarchy every solve, applied by isph.amg.VCycle;
``vcycle_keep``   VCycle, the hierarchy kept for AMG_REUSE_SOLVES solves (the engine now).
The runs agree to the solver tolerance (positions after the last step compared).
"""
import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from isph import pressure
from isph.bench import CASES as BENCH_CASES, _dx_for, simulation, write_rows

ROOT = Path(__file__).resolve().parents[1]

CASES = {
    # capillary rise at the paper's resolution: Δx 0.03125 mm, h/Δx 3.5, w 0.5 mm, the
    # calibrated wall, renormalised, density_relaxation 0.05 (22,132 particles, 15,440 fluid)
    "rise_w0.5_paper": (str(ROOT / "config/scenes/capillary_rise.yaml"),
                        {"initial.column_height": 4.6e-3,
                         "numerics.pressure_gradient": "renormalised",
                         "wall.wetting_model": "calibrated",
                         "numerics.density_relaxation": 0.05}, 30),
    # 2D oscillating drop, h/Δx 3.75, ~10⁵ particles (AMG territory for `auto`)
    "drop2d_1e5": ("oscillating_drop", {"numerics.dx": _dx_for(BENCH_CASES["drop2d"], 100_000),
                                        "numerics.h_ratio": 3.75}, 6),
}


VARIANTS = {"pyamg": (pressure._PyamgCycle, 1), "vcycle": (pressure.VCycle, 1),
            "vcycle_keep": (pressure.VCycle, pressure.AMG_REUSE_SOLVES)}


def run_variant(scene, over, steps, variant):
    cls, keep = VARIANTS[variant]
    pressure.VCycle, pressure.AMG_REUSE_SOLVES = cls, keep
    over = dict(over, **{"numerics.preconditioner": "amg"})
    sim = simulation(scene, over)
    sim.step(sim.time_step())  # sized, compiled
    t_solve0, setups0 = sim.timings.seconds["ppe_solve"], sim.ppe.amg_setups
    its = []
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.time_step())
        its.append(sim.ppe.last_iterations)
    wall = time.perf_counter() - t0
    return {"step_s": wall / steps,
            "solve_s": (sim.timings.seconds["ppe_solve"] - t_solve0) / steps,
            "iterations": float(np.mean(its)), "setups": sim.ppe.amg_setups - setups0,
            "N": len(sim.state.x), "n_fluid": sim.nf}, sim.state.x[: sim.nf].copy()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--reps", type=int, default=2)
    p.add_argument("--cases", default=",".join(CASES))
    p.add_argument("--out", default="results/bench/amg_vcycle.csv")
    a = p.parse_args(argv)
    from isph._numba import set_threads
    set_threads(a.threads)
    orig = pressure.VCycle, pressure.AMG_REUSE_SOLVES
    rows = []
    for name in a.cases.split(","):
        scene, over, steps = CASES[name]
        best, xs = {}, {}
        for rep in range(a.reps):
            for v in VARIANTS:
                r, x = run_variant(scene, over, steps, v)
                xs[v] = x
                if v not in best or r["step_s"] < best[v]["step_s"]:
                    best[v] = r
        pressure.VCycle, pressure.AMG_REUSE_SOLVES = orig
        for v, r in best.items():
            dev = float(np.abs(xs[v] - xs["pyamg"]).max())
            row = {"case": name, "variant": v, "threads": a.threads, "steps": steps, **r,
                   "solve_speedup": best["pyamg"]["solve_s"] / r["solve_s"],
                   "step_speedup": best["pyamg"]["step_s"] / r["step_s"],
                   "max_position_diff_m": dev, "load_avg": os.getloadavg()[0]}
            rows.append(row)
            print(f"{name:16s} {v:12s} step {r['step_s'] * 1e3:7.1f} ms  solve "
                  f"{r['solve_s'] * 1e3:7.1f} ms ({row['solve_speedup']:.2f}x)  it "
                  f"{r['iterations']:.1f}  setups {r['setups']}  |dx| {dev:.1e}", flush=True)
        write_rows(a.out, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
