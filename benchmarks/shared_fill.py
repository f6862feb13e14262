"""The kernel fill computed once a step, in the a* pass (issue 7).

The density relaxation of the PPE (``numerics.density_relaxation`` > 0) and the particle
shifting (``numerics.shifting`` > 0) each read the kernel fill Σ_b V W_ab / ΣW_lattice
of every fluid particle at the step's positions.  Until session 17 each computed it
with a pass of its own over the neighbour list; the a* pass, which already sums the
kernel where it needs the fill weight, now hands it to both (``Simulation._fill``).  This
script steps a run's last frame both ways, alternately in one process:

* ``separate``: ``Simulation._fill = None`` — the PPE and the shifting compute the fill
  themselves (the code path before session 17, two extra pair loops a step);
* ``shared``: the engine's default.

    python benchmarks/shared_fill.py RUN.h5 [RUN2.h5 ...] --threads 1 --steps 8 \\
        --out results/bench/shared_fill.csv

Columns: those of :func:`isph.bench.compare_variants` (fastest step and phases [s]),
and on the ``shared`` row the largest position difference between the two after the
same steps over Δx (``dx_diff_over_dx``) and the pressure difference over the pressure
range (``dp_over_range``): round-off, since the two sum the same kernel values in a
different order.
"""
import argparse

from isph import bench
from isph._numba import set_threads
from isph.io import read_meta
from isph.run import simulation_from_run



def _from_run(path, shared):
    sim = simulation_from_run(path)
    if sim._fill is None:
        raise SystemExit(f"{path}: the run neither relaxes the density nor shifts; "
                         "nothing reads the fill")
    if not shared:
        sim._fill = None
    return sim


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", help="run files (.h5): step their last frame")
    p.add_argument("--steps", type=int, default=8)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default="results/bench/shared_fill.csv")
    a = p.parse_args(argv)
    if a.steps < 1:
        p.error("--steps must be ≥ 1")
    set_threads(a.threads)
    rows = []
    for path in a.runs:
        meta = read_meta(path)
        sims = {"separate": _from_run(path, False), "shared": _from_run(path, True)}
        label = f"{meta['scene']} t={sims['shared'].state.t:.4g}s"
        out = bench.compare_variants(label, sims, a.steps, column="fill")
        dxd, dp = bench.state_difference(sims["separate"], sims["shared"])
        out[1]["dx_diff_over_dx"] = dxd
        out[1]["dp_over_range"] = dp
        print(f"  after {a.steps + 2} steps each: |dx|/dx {dxd:.1e}, |dp|/range {dp:.1e}",
              flush=True)
        rows += out
    bench.write_benchmark(a.out, rows, a.threads)


if __name__ == "__main__":
    main()
