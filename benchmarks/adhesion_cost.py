"""What a wall adhesion costs: the non-pressure pair pass (a*) of the capillary rise's
first state with ``wall.adhesion`` lattice, smooth (3 × 3 and 4 × 4 cell points) and
normal, alternating in one process, fastest of ``--reps``.

    python benchmarks/adhesion_cost.py [--dx 6.25e-5] [--threads 1] [--reps 5]
"""
import argparse
import time
from pathlib import Path

import yaml

from isph import config
from isph._numba import set_threads
from isph.integrator import Simulation
from isph.run import build

SCENE = Path(__file__).resolve().parents[1] / "config" / "scenes" / "capillary_rise.yaml"
VARIANTS = {"lattice": {}, "smooth3": {"wall.adhesion": "smooth"},
            "smooth4": {"wall.adhesion": "smooth", "wall.adhesion_points": 4},
            "normal": {"wall.adhesion": "normal"}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=6.25e-5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--reps", type=int, default=5)
    a = ap.parse_args(argv)
    set_threads(a.threads)
    raw = yaml.safe_load(SCENE.read_text())
    base = {"numerics.pressure_gradient": "renormalised", "wall.wetting_model": "calibrated",
            "numerics.dx": a.dx, "initial.column_height": 4.0e-3, "output.progress": False}
    sims = {}
    for name, over in VARIANTS.items():
        cfg = config.resolve(raw, dict(base, **over))
        sims[name] = Simulation(cfg, *build(cfg))
    best = dict.fromkeys(sims, float("inf"))
    for _ in range(a.reps):
        for name, sim in sims.items():
            t0 = time.perf_counter()
            sim._a_star(sim.state.v)
            best[name] = min(best[name], time.perf_counter() - t0)
    s = sims["lattice"]
    print(f"N {len(s.state.x)} ({s.nf} liquid), {a.threads} thread(s): " + ", ".join(
        f"{k} {v * 1e3:.1f} ms ({v / best['lattice']:.2f}x)" for k, v in best.items()))


if __name__ == "__main__":
    main()
