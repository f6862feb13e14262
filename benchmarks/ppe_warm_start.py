"""PPE warm start: the last pressure (the engine's) against a linear extrapolation from
the last two, p⁰ = 2pⁿ − pⁿ⁻¹ (issue 7: fewer CG iterations?).

Both runs take the same steps from the same start (3 steps in, so that there is a
previous pressure); Jacobi-PCG to the engine's tolerance (1e-8).  Reported per case: the
mean iterations over the steps after the first, and how far the two runs' states drift
apart (they solve to the same tolerance, so only by it).

    python benchmarks/ppe_warm_start.py [--cases drop2d_a80,drop3d] [--steps 20]

Iteration counts do not depend on the machine's load.
"""
import argparse
import sys

import numpy as np

from isph._numba import set_threads
from isph.bench import simulation, write_rows

CASES = {
    "drop2d_a80": ("oscillating_drop", {"numerics.dx": 0.025, "numerics.h_ratio": 3.75}),
    "drop3d": ("oscillating_drop", {"dim": 3, "numerics.dx": 0.06, "numerics.h_ratio": 3.0}),
}


def run(name, mode, steps):
    scene, over = CASES[name]
    sim = simulation(scene, dict(over, **{"numerics.preconditioner": "jacobi"}))
    for _ in range(3):
        sim.step(sim.time_step())
    solve = sim.ppe.solve
    prev = {"p": None}
    its = []

    def solve_from(p0):
        p0 = np.array(p0, dtype=float)
        if mode == "extrapolated" and prev["p"] is not None:
            p0[: sim.nf] = 2.0 * p0[: sim.nf] - prev["p"][: sim.nf]
        x = solve(p0)
        its.append(sim.ppe.last_iterations)
        prev["p"] = sim.state.p.copy()
        return x

    sim.ppe.solve = solve_from
    for _ in range(steps):
        sim.step(sim.time_step())
    return sim, its


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="drop2d_a80")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="results/bench/ppe_warm_start.csv")
    a = ap.parse_args(argv)
    set_threads(a.threads)
    rows = []
    for name in a.cases.split(","):
        last, it_last = run(name, "last", a.steps)
        ext, it_ext = run(name, "extrapolated", a.steps)
        row = {"case": name, "N": last.nf, "steps": a.steps,
               "iterations_last": float(np.mean(it_last[1:])),
               "iterations_extrapolated": float(np.mean(it_ext[1:])),
               "dx_between_runs_over_dx": float(np.abs(last.state.x - ext.state.x).max()
                                                / last.der.dx),
               "dp_between_runs_over_range": float(np.abs(last.state.p - ext.state.p).max()
                                                   / np.ptp(last.state.p))}
        row["ratio"] = row["iterations_extrapolated"] / row["iterations_last"]
        rows.append(row)
        print(", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                        for k, v in row.items()), flush=True)
    write_rows(a.out, rows)
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
