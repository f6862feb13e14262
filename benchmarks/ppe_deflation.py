"""Deflated PPE solve against Jacobi-PCG (and AMG), step by step in one process (issue 7).

For each case and size simulations of the same drop are built, one solving with
``numerics.preconditioner: jacobi`` and one with ``deflation`` (isph/deflation.py)
(``--variants`` adds ``amg``, the auxiliary-matrix AMG), and stepped alternately (2 warm-up steps each, then ``--steps`` timed steps each, per
thread count); every timed step is followed by the bare pair loop on the same
neighbour list (the ceiling, ``isph.bench.ceiling``).  Reported per case, size and
thread count: the fastest of each phase for both, their mean CG iterations, the step
ratio (jacobi / deflation; amg / deflation with AMG), the steps in ceilings, the coarse space (aggregates,
bandwidth of E, bytes a particle of A Z) and how far the two runs' states drifted
apart (they solve to the same tolerance, so by that much).  With several thread counts
the parallel variants are forced above one thread, as in ``isph.bench --parts threads``.

    python benchmarks/ppe_deflation.py [--cases "drop2d:4000,100000;drop3d:10000,50000"]
        [--threads 1,2] [--steps 4] [--variants jacobi,deflation[,amg]]
        [--out results/bench/ppe_deflation.csv]
"""
import argparse
import os
import sys
import time

import numpy as np

from isph import _numba, bench
from isph._numba import set_threads

PHASES = ("neighbours", "forces", "ppe_assemble", "ppe_solve")
DEFAULT = "drop2d:1000,2000,4000,20000,100000;drop3d:1000,10000,50000,100000"


def parse(text):
    out = []
    for part in text.split(";"):
        name, sizes = part.split(":")
        if name not in bench.CASES:
            raise SystemExit(f"--cases: unknown case {name!r} (one of {sorted(bench.CASES)})")
        out += [(name, int(n)) for n in sizes.split(",")]
    return out


def one(name, n, threads, steps, variants=("jacobi", "deflation")):
    case = bench.CASES[name]
    set_threads(max(threads))
    bench._warm_compile(case)
    sims = {}
    for pc in variants:
        bench.PRECONDITIONER = pc
        sims[pc] = bench._sim(case, bench._dx_for(case, n))
        for _ in range(2):
            sims[pc].step(sims[pc].time_step())
    rows = []
    for t in threads:
        set_threads(t)
        _numba.FORCE = "parallel" if t > 1 else None
        rec = {pc: [] for pc in sims}
        for s in range(steps):
            for pc in (list(sims) if s % 2 == 0 else list(sims)[::-1]):
                rec[pc].append(bench._step_record(sims[pc]))
        _numba.FORCE = None
        a, b = sims["jacobi"], sims["deflation"]
        cs = b.ppe.coarse
        row = {"case": name, "dim": case["dim"], "h_ratio": case["h_ratio"], "N": len(a.state.x),
               "n_fluid": a.nf, "neighbours": float(a.indptr[a.nf] / a.nf), "threads": t,
               "steps": steps, "load_avg": os.getloadavg()[0]}
        for pc, rs in rec.items():
            for k in PHASES + ("step", "ceiling"):
                row[f"{k}_s_{pc}"] = float(min(r[k] for r in rs))
            row[f"iterations_{pc}"] = float(np.mean([r["it"] for r in rs]))
            row[f"step_over_ceiling_{pc}"] = row[f"step_s_{pc}"] / row[f"ceiling_s_{pc}"]
        row["step_ratio"] = row["step_s_jacobi"] / row["step_s_deflation"]
        row["solve_ratio"] = row["ppe_solve_s_jacobi"] / row["ppe_solve_s_deflation"]
        if "amg" in sims:
            row["step_ratio_amg"] = row["step_s_amg"] / row["step_s_deflation"]
            row["solve_ratio_amg"] = row["ppe_solve_s_amg"] / row["ppe_solve_s_deflation"]
        row["aggregates"] = cs.nc
        row["coarse_bandwidth"] = cs.bw
        row["az_bytes_per_particle"] = (cs.azc.nbytes + cs.azv.nbytes + cs.azn.nbytes) / b.nf
        # the assembly's chunk buffers of A Z (kept between steps)
        row["az_buffer_bytes_per_particle"] = b.ppe._azt.nbytes / b.nf
        row["fallbacks"] = b.ppe.deflation_fallbacks
        row["dx_between_runs_over_dx"] = float(np.abs(a.state.x - b.state.x).max() / a.der.dx)
        row["dp_between_runs_over_range"] = float(np.abs(a.state.p - b.state.p).max()
                                                  / max(np.ptp(a.state.p), 1e-300))
        rows.append(row)
        print(f"{name} N {row['N']} threads {t}: step {row['step_s_jacobi']:.4f} → "
              f"{row['step_s_deflation']:.4f} s ({row['step_ratio']:.2f}×), iterations "
              f"{row['iterations_jacobi']:.1f} → {row['iterations_deflation']:.1f}, "
              f"solve {row['solve_ratio']:.2f}×"
              + (f"; amg step {row['step_s_amg']:.4f} s ({row['step_ratio_amg']:.2f}× "
                 f"deflation's), iterations {row['iterations_amg']:.1f}" if "amg" in sims
                 else ""), flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=DEFAULT, help="case:N,N;case:N (isph.bench cases)")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--variants", default="jacobi,deflation",
                    help="jacobi,deflation (both required), optionally amg")
    ap.add_argument("--out", default="results/bench/ppe_deflation.csv")
    a = ap.parse_args(argv)
    threads = [int(t) for t in a.threads.split(",")]
    if a.steps < 1 or min(threads) < 1:
        raise SystemExit("--steps and --threads must be ≥ 1")
    variants = tuple(a.variants.split(","))
    if not {"jacobi", "deflation"} <= set(variants) <= {"jacobi", "deflation", "amg"}:
        raise SystemExit(f"--variants: jacobi and deflation, optionally amg; got {a.variants!r}")
    rows = []
    t0 = time.perf_counter()
    for name, n in parse(a.cases):
        rows += one(name, n, threads, a.steps, variants)
    bench.write_rows(a.out, rows)
    print(f"wrote {a.out} ({len(rows)} rows, {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    sys.exit(main())
