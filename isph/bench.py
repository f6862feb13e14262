"""Benchmark: particle-steps per second by phase, against a bare pair-loop ceiling.

``python -m isph.bench [--quick] [--out results/bench/core.csv]`` runs, for 2D
(h/Δx = 3.75) and 3D (h/Δx = 3), a free drop with surface tension at several N, each
size in its own subprocess (so peak RSS is per size), and writes one CSV row per size:
N, neighbours per particle, seconds per step by phase, PPE iterations per step,
particle-steps/s, the time of one bare numba pair loop over the same CSR neighbour list
(one SPH divergence evaluation, the "ceiling") and each phase as a multiple of it,
peak RSS and memory per particle.  Not a test: numbers depend on the machine; compare
ratios measured in one run.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ._numba import pnjit, prange


@pnjit
def bare_divergence(x, v, indptr, indices, h, V, out):
    """The ceiling: one pass computing ∇·u over the CSR list (Wendland C2, 3 loads/pair)."""
    n, d = x.shape
    for i in prange(n):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            r2 = 0.0
            ud = 0.0
            for a in range(d):
                dx = x[i, a] - x[j, a]
                r2 += dx * dx
                ud += (v[i, a] - v[j, a]) * dx
            q = math.sqrt(r2) / h
            if q < 2.0:
                t = 1.0 - 0.5 * q
                s += ud * t * t * t
        out[i] = -V * s


def _rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def one(dim, n_target, h_ratio, steps, threads):
    """Run one size in this process; returns a dict (printed as JSON by the child)."""
    from . import config
    from ._numba import set_threads
    from .integrator import Simulation
    from .run import build
    set_threads(threads)
    base_rss = _rss_mb()
    R = 1.0
    # Δx from the target particle count of a disc / ball of radius R
    vol = math.pi * R * R if dim == 2 else 4.0 / 3.0 * math.pi * R ** 3
    dx = (vol / n_target) ** (1.0 / dim)
    raw = {"scene": "static_drop" if _has_scene("static_drop") else "elliptical_drop"}
    over = {"dim": dim, "numerics.dx": dx, "numerics.h_ratio": h_ratio,
            "numerics.t_end": 1.0, "output.every": 1.0, "output.progress": False}
    if raw["scene"] == "static_drop":
        over.update({"fluid.rho": 1.0, "fluid.mu": 0.01, "fluid.sigma": 1.0})
    else:
        over.update({"initial.strain_rate": 1.0})
    cfg = config.resolve(raw, over)
    der, setup = build(cfg)
    sim = Simulation(cfg, der, setup)
    dt = sim.time_step()
    sim.step(dt)  # warm-up (compilation)
    for k in sim.timings.seconds:
        sim.timings.seconds[k] = 0.0
    it = []
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(sim.time_step())
        it.append(sim.ppe.last_iterations)
    wall = time.perf_counter() - t0
    n = len(sim.state.x)
    nf = sim.nf
    out = np.empty(nf)
    x, v = sim.state.x[:nf].copy(), sim.state.v[:nf].copy()
    ip = sim.indptr[: nf + 1].copy()
    ind = sim.indices[: ip[-1]].copy()
    bare_divergence(x, v, ip, ind, der.h, der.V, out)
    reps = 5
    t1 = time.perf_counter()
    for _ in range(reps):
        bare_divergence(x, v, ip, ind, der.h, der.V, out)
    ceiling = (time.perf_counter() - t1) / reps
    row = {"dim": dim, "h_ratio": h_ratio, "threads": threads, "N": n, "n_fluid": nf,
           "neighbours": float(ip[-1] / nf), "steps": steps, "wall_per_step": wall / steps,
           "particle_steps_per_s": n * steps / wall, "ppe_iterations": float(np.mean(it)),
           "ceiling_s": ceiling, "step_over_ceiling": wall / steps / ceiling,
           "peak_rss_mb": _rss_mb(), "base_rss_mb": base_rss}
    row["bytes_per_particle"] = (row["peak_rss_mb"] - base_rss) * 1024 * 1024 / n
    for k, s in sim.timings.seconds.items():
        row[f"{k}_s"] = s / steps
        row[f"{k}_over_ceiling"] = s / steps / ceiling
    return row


def _has_scene(name):
    from .scenes import SCENES
    return name in SCENES


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m isph.bench", description=__doc__)
    p.add_argument("--out", default="results/bench/core.csv")
    p.add_argument("--quick", action="store_true", help="small sizes only")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--steps", type=int, default=5)
    p.add_argument("--child", nargs=3, metavar=("DIM", "N", "HR"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        dim, n, hr = int(a.child[0]), int(a.child[1]), float(a.child[2])
        print("ROW " + json.dumps(one(dim, n, hr, a.steps, a.threads)))
        return 0
    sizes = {2: [1000, 10000, 100000], 3: [1000, 10000, 50000]}
    if a.quick:
        sizes = {2: [1000, 4000], 3: [1000, 4000]}
    hrs = {2: 3.75, 3: 3.0}
    rows = []
    for dim in (2, 3):
        for n in sizes[dim]:
            cmd = [sys.executable, "-m", "isph.bench", "--child", str(dim), str(n), str(hrs[dim]),
                   "--steps", str(a.steps), "--threads", str(a.threads)]
            r = subprocess.run(cmd, capture_output=True, text=True)
            line = [ln for ln in r.stdout.splitlines() if ln.startswith("ROW ")]
            if r.returncode != 0 or not line:
                print(r.stderr, file=sys.stderr)
                raise SystemExit(f"benchmark child failed: {' '.join(cmd)}")
            row = json.loads(line[0][4:])
            rows.append(row)
            print(f"{dim}D N={row['N']:>7d} nb={row['neighbours']:6.1f} "
                  f"step={row['wall_per_step']:.4f}s ({row['step_over_ceiling']:.1f}× ceiling) "
                  f"{row['particle_steps_per_s']:.3g} p-steps/s  ppe_it={row['ppe_iterations']:.0f} "
                  f"mem={row['bytes_per_particle'] / 1024:.2f} KB/p", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    keys = list(rows[0].keys())
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    for dim in (2, 3):
        rr = [r for r in rows if r["dim"] == dim]
        if len(rr) > 1:
            slope = np.polyfit(np.log([r["N"] for r in rr]), np.log([r["wall_per_step"] for r in rr]), 1)[0]
            print(f"{dim}D log-log slope of time per step vs N: {slope:.3f}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
