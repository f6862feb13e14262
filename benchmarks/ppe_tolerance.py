"""PPE tolerance against accuracy (issue 7: chart speed against accuracy).

``numerics.ppe_tol`` is the relative residual ‖b − Ap‖/‖b‖ the pressure solve stops at
(default 1e-8).  A looser tolerance takes fewer CG iterations a step but leaves a
divergence error in every projection.  This script measures both sides, on one thread:

* ``validation`` rows: each validation scene run to its end at each tolerance of
  ``--tols`` — the 2D oscillating drop (A/Δx 40, h/Δx 3.75: period against Eq. 26 and the
  nonlinear reference, decay against Lamb), the 2D static drop (L/Δx 32, slab σ: Laplace
  jump), the calibrated 60° sessile drop (R₀/Δx 10, h/Δx 3: cap-fit angle) and
  the 3D drop (A/Δx 20, h/Δx 3: period against Eq. 27; ``--cases ...,drop3d_a20``) — with
  the run's wall time, PPE solve time, mean / largest iterations a step, and the median
  kernel fill of the liquid at the end (1 = one particle per Δx^d: the compression a
  divergence error leaves behind);
* ``step`` rows: the issue's 3D drop (h/Δx 3, N ≈ 5·10⁴) and 2D drop (A/Δx 80) stepped
  from one state at every tolerance, alternately in one process
  (:func:`isph.bench.compare_variants`, fastest of ``--steps``): seconds a step, PPE
  iterations.

    python benchmarks/ppe_tolerance.py --threads 1 [--tols 1e-8,1e-6,1e-5,1e-4,1e-3] \\
        [--step-tols ...] [--parts validation,step] \\
        [--cases drop2d_a40,laplace2d,sessile60,drop3d_a20] --out results/bench/ppe_tolerance.csv

writes the CSV and ``ppe_tolerance.png`` beside it (metric change against iterations).
Each validation run is 5–60 s on one core (the 3D drop ≈ 5 min).
"""
import argparse
import math
import os
import sys
import time

import numpy as np

from isph import bench, config
from isph._numba import set_threads
from isph.forces import kernel_fill
from isph.io import read_meta
from isph.measure import METRICS
from isph.run import run

SCENES = "config/scenes"
RENORM = {"numerics.pressure_gradient": "renormalised"}
# name: (scene file, overrides, metric, metric keys reported)
VALIDATION = {
    "drop2d_a40": ("oscillating_drop.yaml", dict(RENORM), "oscillation",
                   ("period_error", "period_error_nonlinear", "decay_ratio")),
    "laplace2d": ("static_drop.yaml", dict(RENORM, **{"numerics.t_end": 10.0,
                                                      "fluid.sigma_model": "slab"}),
                  "laplace", ("error",)),
    "sessile60": ("sessile_drop.yaml",
                  dict(RENORM, **{"wall.contact_angle_deg": 60.0,
                                  "wall.wetting_model": "calibrated", "numerics.dx": 0.1,
                                  "numerics.h_ratio": 3.0, "numerics.t_end": 8.0,
                                  "output.every": 0.2}),
                  "contact_angle", ("angle_capfit_late_mean",)),
    "drop3d_a20": ("oscillating_drop_3d.yaml", dict(RENORM), "oscillation",
                   ("period_error", "period_error_nonlinear", "decay_ratio")),
}
STEP_CASES = {"drop3d": 50_000, "drop2d": 4_000}


def parse_tols(text, name="--tols"):
    """'1e-8,1e-6' -> [1e-8, 1e-6]; ValueError naming the option ``name`` and a bad
    entry (each must lie in (0, 1))."""
    out = []
    for s in text.split(","):
        try:
            v = float(s)
        except ValueError:
            raise ValueError(f"{name}: {s!r} is not a number") from None
        if not 0.0 < v < 1.0:
            raise ValueError(f"{name}: {s!r} must lie in (0, 1)")
        out.append(v)
    return out


def _median_fill(sim):
    d = sim.der
    f = kernel_fill(sim.state.x, sim.nf, sim.indptr, sim.indices, sim.lengths, d.h, d.V,
                    sim.ppe.ksum_full)
    return float(np.median(f))


def validation_row(name, tol, tmp):
    scene, over, metric, keys = VALIDATION[name]
    cfg = config.load(os.path.join(SCENES, scene),
                      dict(over, **{"numerics.ppe_tol": tol, "output.progress": False}))
    path = os.path.join(tmp, f"{name}_{tol:.0e}.h5")
    t0 = time.perf_counter()
    status, msg, sim = run(cfg, out=path, progress=False)
    wall = time.perf_counter() - t0
    row = {"part": "validation", "case": name, "ppe_tol": tol, "status": status,
           "N": len(sim.state.x), "n_fluid": sim.nf, "steps": sim.state.step,
           "wall_s": wall, "ppe_solve_s": sim.timings.seconds["ppe_solve"]}
    its = np.asarray(read_meta(path)["log"]["ppe_iterations"], dtype=float)
    row["ppe_iterations"] = float(its.mean()) if its.size else math.nan
    row["ppe_iterations_max"] = float(its.max()) if its.size else math.nan
    row["fill_median"] = _median_fill(sim)
    if status == "ok":
        r = METRICS[metric](path)
        for k in keys:
            row[k] = r.get(k)
        if metric == "oscillation" and r.get("period_err") is not None:
            row["period_error_unc"] = r["period_err"] / r["period_exact"]  # the fit's
    os.remove(path)
    print(", ".join(f"{k} {v:.5g}" if isinstance(v, float) else f"{k} {v}"
                    for k, v in row.items()), flush=True)
    return row


def step_rows(case, n, tols, steps):
    c = bench.CASES[case]
    bench._warm_compile(c)
    dx = bench._dx_for(c, n)
    sims = {f"{t:.0e}": bench.simulation(c["scene"], dict(bench.case_overrides(c, dx),
                                                          **{"numerics.ppe_tol": t}))
            for t in tols}
    rows = bench.compare_variants(f"{case} N~{n}", sims, steps, column="ppe_tol")
    ref = sims[f"{tols[0]:.0e}"]
    for row in rows:
        row["part"] = "step"
        row["ppe_tol"] = float(row["ppe_tol"])
        sim = sims[f"{row['ppe_tol']:.0e}"]
        row["dx_vs_first_over_dx"], row["dp_vs_first_over_range"] = \
            bench.state_difference(ref, sim)
    return rows


def figure(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    val = [r for r in rows if r["part"] == "validation" and r.get("status") == "ok"]
    stp = [r for r in rows if r["part"] == "step"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, (_, _, _, keys) in VALIDATION.items():
        rr = sorted((r for r in val if r["case"] == name), key=lambda r: -r["ppe_tol"])
        if not rr:
            continue
        k = keys[0]
        ref = rr[-1][k]  # the tightest tolerance
        scale = 1.0 if k.startswith("angle") else 100.0
        unit = "°" if k.startswith("angle") else " %-pts"
        yerr = ([r.get("period_error_unc", math.nan) * scale for r in rr]
                if k == "period_error" else None)
        ax[0].errorbar([r["ppe_tol"] for r in rr], [(r[k] - ref) * scale for r in rr],
                       yerr=yerr, fmt="o-", capsize=3, label=f"{name}: {k} ({unit.strip()})")
    ax[0].set_xscale("log")
    ax[0].axhline(0.0, color="k", lw=0.6)
    ax[0].set_xlabel("numerics.ppe_tol (relative residual)")
    ax[0].set_ylabel("change against the tightest tolerance")
    ax[0].set_title("validation numbers (bars: the period fit's own uncertainty)")
    ax[0].legend(fontsize=7)
    for case in sorted({r["case"] for r in stp}):
        rr = sorted((r for r in stp if r["case"] == case), key=lambda r: -r["ppe_tol"])
        ax[1].semilogx([r["ppe_tol"] for r in rr], [r["step_vs_first"] for r in rr], "s-",
                       label=f"{case}: step / step at {rr[-1]['ppe_tol']:.0e}")
        ax[1].semilogx([r["ppe_tol"] for r in rr],
                       [r["ppe_iterations"] / rr[-1]["ppe_iterations"] for r in rr], "s:",
                       label=f"{case}: PPE iterations (relative)")
    ax[1].set_xlabel("numerics.ppe_tol (relative residual)")
    ax[1].set_ylabel("relative to the tightest tolerance")
    ax[1].set_title("cost, one thread, same state")
    if stp:
        ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tols", default="1e-8,1e-6,1e-5,1e-4,1e-3")
    p.add_argument("--step-tols", default="1e-8,1e-6,1e-5,1e-4,1e-3",
                   help="tolerances of the step part (a 3D drop of 5·10⁴ each, ≈ 0.5 GB)")
    p.add_argument("--parts", default="validation,step")
    p.add_argument("--cases", default="drop2d_a40,laplace2d,sessile60",
                   help=f"validation scenes (of {', '.join(VALIDATION)})")
    p.add_argument("--steps", type=int, default=4)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--tmp", default="/tmp", help="folder for the validation run files")
    p.add_argument("--out", default="results/bench/ppe_tolerance.csv")
    p.add_argument("--merge", nargs="+", metavar="CSV",
                   help="run nothing: join these earlier outputs into --out and plot them (a "
                        "row of a later file replaces the same part, case and tolerance)")
    a = p.parse_args(argv)
    if a.merge:
        keyed = {}  # (part, case, tolerance): a later file's row replaces an earlier one
        for path in a.merge:
            for r in bench.read_rows(path):
                keyed[(r["part"], r["case"], r["ppe_tol"])] = r
        rows = list(keyed.values())
        bench.write_rows(a.out, rows)
        figure(os.path.splitext(a.out)[0] + ".png", rows)
        print(f"wrote {a.out}", file=sys.stderr)
        return 0
    try:
        tols = sorted(parse_tols(a.tols))
        step_tols = sorted(parse_tols(a.step_tols, "--step-tols"))
    except ValueError as e:
        p.error(str(e))
    names = [n.strip() for n in a.cases.split(",") if n.strip()]
    bad = [n for n in names if n not in VALIDATION]
    if bad:
        p.error(f"--cases: unknown {bad} (known: {', '.join(VALIDATION)})")
    parts = set(a.parts.split(","))
    if not parts <= {"validation", "step"}:
        p.error(f"--parts: unknown {sorted(parts - {'validation', 'step'})}")
    if a.steps < 1:
        p.error("--steps must be ≥ 1")
    set_threads(a.threads)
    rows = []
    if "validation" in parts:
        for name in names:
            for tol in tols:
                rows.append(validation_row(name, tol, a.tmp))
    if "step" in parts:
        for case, n in STEP_CASES.items():
            rows += step_rows(case, n, step_tols, a.steps)
    bench.write_benchmark(a.out, rows, a.threads)
    figure(os.path.splitext(a.out)[0] + ".png", rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
