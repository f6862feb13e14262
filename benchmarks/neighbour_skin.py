"""Verlet skin of the neighbour list (``numerics.neighbour_skin``, issue 7): the cost of a
step with the list searched every step against a list searched to 2h + skin only when a
particle has moved skin/2, and filtered to 2h every step (isph/neighbors.py,
``SkinNeighborSearch``).

For each case the variants (skin 0 = search every step, and the skins of ``--skins``, in
h) start from the same state and are stepped alternately in one process,
``--steps`` timed steps each; since a skin list's steps differ by design (a search every
few steps), the **mean** step and phases over the timed steps are reported, not the
fastest (so run it on a quiet machine), with the searches per step, the bytes a particle
holds in neighbour lists, and after the last step the largest position difference
against skin 0 over Δx (round-off: the same pairs, summed in another order).

    python benchmarks/neighbour_skin.py --threads 1 --steps 16 \\
        --out results/bench/neighbour_skin.csv
    python benchmarks/neighbour_skin.py --cases none --run RUN.h5 --steps 16 --out F.csv

``--cases``: isph.bench cases as case:N (default drop3d:50000, drop2d:100000);
``--run``: also the last frame of each run file given.
"""
import argparse

from isph import bench
from isph._numba import set_threads
from isph.io import read_meta
from isph.neighbors import SkinNeighborSearch
from isph.run import simulation_from_run

CASES = {"drop3d": 50_000, "drop2d": 100_000}


def _drop(case, n, skin):
    c = bench.CASES[case]
    over = dict(bench.case_overrides(c, bench._dx_for(c, n)),
                **{"numerics.neighbour_skin": skin})
    return bench.simulation(c["scene"], over)


def _from_run(path, skin):
    return simulation_from_run(path, {"numerics.neighbour_skin": skin})


def _compare(label, sims, steps):
    searched0 = {k: getattr(s.nsearch, "searches", 0) for k, s in sims.items()}
    rows = bench.compare_variants(label, sims, steps, column="skin_h", stat="mean")
    for row in rows:
        sim = sims[row["skin_h"]]
        ns = sim.nsearch
        # searches during the 2 untimed + the timed steps (1 a step without a skin)
        row["searches_per_step"] = ((ns.searches - searched0[row["skin_h"]]) / (steps + 2)
                                    if isinstance(ns, SkinNeighborSearch) else 1.0)
        row["list_bytes_per_particle"] = ns.nbytes() / len(sim.state.x)
        row["dx_diff_over_dx"] = bench.state_difference(sims["0"], sim)[0]
        print(f"  skin {row['skin_h']} h: {row['searches_per_step']:.3f} searches a step, "
              f"neighbours {row['neighbours_s']:.4f} s, lists "
              f"{row['list_bytes_per_particle']:.0f} B/particle, |dx| vs skin 0 "
              f"{row['dx_diff_over_dx']:.1e} dx", flush=True)
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cases", default=",".join(f"{c}:{n}" for c, n in CASES.items()),
                   help="case:N,... (isph.bench cases) or 'none'")
    p.add_argument("--run", nargs="*", default=[], help="run files: step their last frame")
    p.add_argument("--skins", default="0.1,0.2,0.3", help="skins to compare with 0, in h")
    p.add_argument("--steps", type=int, default=16)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default="results/bench/neighbour_skin.csv")
    a = p.parse_args(argv)
    if a.steps < 1:
        p.error("--steps must be ≥ 1")
    try:
        skins = ["0"] + [str(float(s)) for s in a.skins.split(",") if s.strip()]
    except ValueError:
        p.error(f"--skins must be numbers, got {a.skins!r}")
    try:
        cases = bench.parse_cases(a.cases, CASES)
    except ValueError as e:
        p.error(f"--cases: {e}")
    set_threads(a.threads)
    rows = []
    for case, n in cases:
        bench._warm_compile(bench.CASES[case])
        sims = {s: _drop(case, n, float(s)) for s in skins}
        rows += _compare(f"{case} N~{n}", sims, a.steps)
    for path in a.run:
        meta = read_meta(path)
        sims = {s: _from_run(path, float(s)) for s in skins}
        rows += _compare(f"{meta['scene']} t={sims['0'].state.t:.4g}s", sims, a.steps)
    bench.write_benchmark(a.out, rows, a.threads)


if __name__ == "__main__":
    main()
