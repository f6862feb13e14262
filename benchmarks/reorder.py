"""Particle order in memory and the cost of a step (issue 7; ``numerics.reorder``).

Two measurements, each in one process with its variants stepped alternately (a busy
machine slows all alike; the fastest step of each is reported):

* ``--cases``: a drop as the scene builds it (lattice order), the same drop with its
  particles shuffled (the limit of a run that has mixed its liquid and never sorted), and
  sorted along the Morton curve of :mod:`isph.ordering` (what ``numerics.reorder`` holds
  after every frame).
* ``--run FILE.h5 ...``: the last frame of a run, stepped in the order an unsorted run
  holds at that point (id order: the scene's initial order, moved by the flow) and
  sorted — what the sort buys on that run's own flow.

    python benchmarks/reorder.py --threads 1 --out results/bench/reorder.csv
    python benchmarks/reorder.py --threads 1 --cases none --run RUN.h5 --out F.csv

Columns: ``step_s`` and per-phase seconds (fastest of ``--steps``), ``ceiling_s`` (the
bare pair loop over the same list, :func:`isph.bench.ceiling`), ``step_vs_first`` (this
order's step over the first order's of the same case), ``particle_steps_per_s``.
"""
import argparse

import numpy as np

from isph import bench, config, ordering
from isph._numba import set_threads
from isph.integrator import Simulation
from isph.io import read_meta
from isph.kinds import FLUID
from isph.run import build, simulation_from_run

CASES = {"drop3d": 50_000, "drop2d": 100_000}


def _drop(case, n, order):
    c = bench.CASES[case]
    cfg = config.resolve({"scene": c["scene"]},
                         dict(bench.case_overrides(c, bench._dx_for(c, n)),
                              **{"output.progress": False}))
    der, setup = build(cfg)
    nf = int(np.sum(setup.kind == FLUID))
    if order == "shuffled":
        perm = np.random.default_rng(0).permutation(nf)
    elif order == "sorted":
        perm = ordering.locality_order(setup.x[:nf], der.h, np.arange(nf))
    else:
        perm = np.arange(nf)
    setup.x[:nf] = setup.x[:nf][perm]
    setup.v[:nf] = setup.v[:nf][perm]
    return Simulation(cfg, der, setup)


def _from_run(path, order):
    """A Simulation at the last frame of ``path`` (unsorted, or sorted as on resume)."""
    return simulation_from_run(path, {"numerics.reorder": order == "sorted"})


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cases", default=",".join(f"{c}:{n}" for c, n in CASES.items()),
                   help="case:N,... (isph.bench cases) or 'none'")
    p.add_argument("--run", nargs="*", default=[], help="run files: step their last frame")
    p.add_argument("--steps", type=int, default=4)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default="results/bench/reorder.csv")
    a = p.parse_args(argv)
    if a.steps < 1:
        p.error("--steps must be ≥ 1")
    try:
        cases = bench.parse_cases(a.cases, CASES)
    except ValueError as e:
        p.error(f"--cases: {e}")
    set_threads(a.threads)
    rows = []
    for case, n in cases:
        bench._warm_compile(bench.CASES[case])
        sims = {o: _drop(case, n, o) for o in ("lattice", "shuffled", "sorted")}
        rows += bench.compare_variants(f"{case} N~{n}", sims, a.steps, column="order")
    for path in a.run:
        meta = read_meta(path)
        sims = {o: _from_run(path, o) for o in ("id_order", "sorted")}
        rows += bench.compare_variants(f"{meta['scene']} t={sims['sorted'].state.t:.4g}s",
                                        sims, a.steps, column="order")
    bench.write_benchmark(a.out, rows, a.threads)


if __name__ == "__main__":
    main()
