"""Old engine vs this one, step by step in ONE process (shared-machine noise cancels).

    python benchmarks/baseline_compare.py [--rev 78f9793] [--steps 6] [--out results/bench/baseline.csv]

The engine of git revision ``--rev`` (default: the last one before the kernel rewrite)
is extracted with ``git archive`` into a temporary package ``isph_base`` and imported
beside ``isph``.  For each case (the issue's 2D oscillating drop A/Δx = 80, h/Δx = 3.75
and a 3D drop at h/Δx = 3) both simulations are built from the same config and
advanced alternately, one step each; after every step the same bare pair loop
(:func:`isph.bench.ceiling`) is timed on each.  Reported per phase: median seconds per
step old and new, their ratio (the speed-up), and both as multiples of the ceiling.
The states are compared at the end (they agree to round-off, not bitwise: the
neighbour order and the summation order differ).
"""
from __future__ import annotations

import argparse
import csv
import importlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from isph import bench  # noqa: E402

CASES = {
    "drop2d": ("oscillating_drop", 2, 3.75, 0.025),   # A/Δx = 80
    "drop3d": ("oscillating_drop", 3, 3.0, 0.0375),   # ≈ 5×10⁴ particles
}


def load_base(rev, where):
    """Extract isph/ of ``rev`` as package isph_base under ``where``."""
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "isph"], check=True,
                         capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(where)], input=tar, check=True)
    os.rename(Path(where) / "isph", Path(where) / "isph_base")
    sys.path.insert(0, str(where))
    return importlib.import_module("isph_base")


def build(pkg, scene, dim, hr, dx, t_end=1.0):
    config = importlib.import_module(pkg + ".config")
    run = importlib.import_module(pkg + ".run")
    integ = importlib.import_module(pkg + ".integrator")
    over = {"dim": dim, "numerics.dx": dx, "numerics.h_ratio": hr, "numerics.t_end": t_end,
            "output.every": t_end, "output.progress": False}
    cfg = config.resolve({"scene": scene}, over)
    der, setup = run.build(cfg)
    return integ.Simulation(cfg, der, setup)


def record(sim):
    before = dict(sim.timings.seconds)
    sim.step(sim.time_step())
    rec = {k: sim.timings.seconds[k] - before[k] for k in bench.PHASES}
    rec["step"] = sum(rec.values())
    rec["ceiling"] = bench.ceiling(sim)
    rec["it"] = sim.ppe.last_iterations
    return rec


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rev", default="78f9793")
    p.add_argument("--steps", type=int, default=6)
    p.add_argument("--cases", default="drop2d,drop3d")
    p.add_argument("--dx3d", type=float, default=None, help="override Δx of the 3D case")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--out", default="results/bench/baseline.csv")
    a = p.parse_args(argv)
    from isph._numba import set_threads
    set_threads(a.threads)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        load_base(a.rev, tmp)
        for name in a.cases.split(","):
            scene, dim, hr, dx = CASES[name]
            if name == "drop3d" and a.dx3d:
                dx = a.dx3d
            sims = {"old": build("isph_base", scene, dim, hr, dx),
                    "new": build("isph", scene, dim, hr, dx)}
            recs = {k: [] for k in sims}
            for s in range(a.steps + 2):
                for k in (("old", "new") if s % 2 == 0 else ("new", "old")):
                    r = record(sims[k])
                    if s >= 2:  # two warm-up steps each (compilation, variant choice)
                        recs[k].append(r)
            xo, xn = sims["old"].state.x, sims["new"].state.x
            diff = float(np.abs(xo - xn).max() / max(np.abs(xo).max(), 1e-300))
            po, pn = sims["old"].state.p, sims["new"].state.p
            pdiff = float(np.abs(po - pn).max() / max(np.abs(po).max(), 1e-300))
            n = len(xo)
            for ph in bench.PHASES + ("step",):
                to = float(np.median([r[ph] for r in recs["old"]]))
                tn = float(np.median([r[ph] for r in recs["new"]]))
                ro = float(np.median([r[ph] / r["ceiling"] for r in recs["old"]]))
                rn = float(np.median([r[ph] / r["ceiling"] for r in recs["new"]]))
                rows.append({"case": name, "N": n, "phase": ph, "old_s": to, "new_s": tn,
                             "speedup": to / tn if tn > 0 else float("nan"),
                             "old_over_ceiling": ro, "new_over_ceiling": rn,
                             "ppe_it_old": float(np.mean([r["it"] for r in recs["old"]])),
                             "ppe_it_new": float(np.mean([r["it"] for r in recs["new"]])),
                             "x_rel_diff": diff, "p_rel_diff": pdiff,
                             "threads": a.threads, "load_avg": os.getloadavg()[0]})
                print(f"{name} N={n} {ph:13s} old {to:8.4f}s ({ro:6.2f}× ceil)  new {tn:8.4f}s "
                      f"({rn:6.2f}× ceil)  speed-up {to / tn:5.2f}×", flush=True)
            print(f"{name}: after {a.steps + 2} steps |Δx|/|x| = {diff:.2e}, |Δp|/|p| = {pdiff:.2e}, "
                  f"load {os.getloadavg()[0]:.1f}", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
