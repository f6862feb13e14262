"""Core benchmark: seconds per step by phase, against a bare pair-loop ceiling.

    python -m isph.bench [--quick] [--out-dir results/bench] [--parts core,scaling,threads]

Parts (each size runs in its own subprocess, so its memory high-water mark is its own):

``core``     the issue's two cases: the 2D oscillating drop at A/Δx = 80, h/Δx = 3.75
             and a 3D oscillating drop at h/Δx = 3 with ~5×10⁴ particles.
``scaling``  N = 10³ … 10⁶ (2D and 3D; 3D 10⁶ peaks at ≈ 8 GiB) of the same drops; log–log
             slope of the time per step (and per phase) against N.
``threads``  1 → 2 numba threads, *interleaved step by step in one process* (the kernels'
             results do not depend on the thread count, so the run is the same run), so
             that a busy machine slows both alike.

Per step the phases come from ``Simulation.timings``; right after each step a bare pair
loop (∇·u over the same CSR list, Wendland C2, serial or parallel by the same rule as
the kernels) is timed three times: the *ceiling*.  ``*_over_ceiling`` is the fastest
step's phase over the fastest ceiling (noise on a shared machine only adds time), and
``*_over_ceiling_med`` the median over steps of phase / adjacent ceiling.  Memory: the
kernels are compiled (serial and parallel variants) on a tiny drop first, then the
process's RSS high-water mark is reset; bytes per particle = (high-water mark during
scene build and steps − RSS before) / N.

Files (results/bench/ by default): ``core.csv``, ``scaling.csv``, ``scaling_fit.csv``,
``threads.csv`` and ``bench.png``.  Not a test: numbers depend on the machine; compare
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

from . import _numba
from ._numba import dual, prange

PHASES = ("neighbours", "forces", "ppe_assemble", "ppe_solve", "integrate")


def _bare_divergence_impl(x, v, indptr, indices, h, V, out):
    """The ceiling: one pass computing ∇·u over the CSR list (Wendland C2, 3 loads/pair),
    rows 0 … len(indptr) − 2 (the fluid rows; walls have none)."""
    d = x.shape[1]
    for i in prange(indptr.shape[0] - 1):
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


_BARE = dual(_bare_divergence_impl)
bare_divergence = _BARE[1]  # kept for callers of the old name


def ceiling(sim, out=None):
    """Seconds of one bare pair loop over the fluid rows of ``sim``'s current list."""
    nf = sim.nf
    st = sim.state
    ip = sim.indptr[: nf + 1]
    if out is None:
        out = np.empty(nf)
    t0 = time.perf_counter()
    _BARE(int(ip[nf]), st.x, st.v, ip, sim.indices, sim.der.h, sim.der.V, out)
    return time.perf_counter() - t0


# --------------------------------------------------------------------------- memory
def _rss_bytes():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _reset_hwm():
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _hwm_bytes():
    try:
        with open("/proc/self/status") as fh:
            for ln in fh:
                if ln.startswith("VmHWM:"):
                    return int(ln.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


# ---------------------------------------------------------------------------- cases
CASES = {
    # the 2D case: oscillating drop, A/Δx = 80, h/Δx = 3.75
    "drop2d": dict(scene="oscillating_drop", dim=2, h_ratio=3.75),
    # 3D oscillating drop (prolate spheroid A = 2, B = 1.6), h/Δx = 3
    "drop3d": dict(scene="oscillating_drop", dim=3, h_ratio=3.0),
}


def _dx_for(case, n_target):
    """Δx giving about n_target particles in the drop (A = 2, B = 1.6)."""
    a, b = 1.0, 0.8
    vol = math.pi * a * b if case["dim"] == 2 else 4.0 / 3.0 * math.pi * a * b * b
    return (vol / n_target) ** (1.0 / case["dim"])


PRECONDITIONER = "auto"  # numerics.preconditioner of the benchmarked runs (--preconditioner)


def simulation(scene, over):
    """A Simulation of ``scene`` — a scene name (its DEFAULTS, not its YAML) or a scene
    file (``*.yaml``) — with the overrides ``over`` (flat dotted keys), progress bar off;
    for benchmarks (also benchmarks/*.py)."""
    from . import config
    from .integrator import Simulation
    from .run import build
    over = dict(over, **{"output.progress": False})
    if str(scene).endswith(".yaml"):
        cfg = config.load(str(scene), over)
    else:
        cfg = config.resolve({"scene": scene}, over)
    der, setup = build(cfg)
    return Simulation(cfg, der, setup)


def case_overrides(case, dx, t_end=1.0):
    """The config overrides of a benchmark case (a CASES entry) at spacing dx [m]."""
    return {"dim": case["dim"], "numerics.dx": dx, "numerics.h_ratio": case["h_ratio"],
            "numerics.t_end": t_end, "output.every": t_end,
            "numerics.preconditioner": PRECONDITIONER}


def _sim(case, dx, t_end=1.0):
    return simulation(case["scene"], case_overrides(case, dx, t_end))


def _warm_compile(case):
    """Compile every kernel variant (serial and parallel) on a tiny drop."""
    from . import pressure
    sim = _sim(case, _dx_for(case, 600))
    saved = (_numba.PARALLEL_MIN_WORK, pressure.SERIAL_NNZ)
    try:
        for thr in (0, 10 ** 12):
            _numba.PARALLEL_MIN_WORK = thr
            pressure.SERIAL_NNZ = thr
            sim.nsearch.parallel = thr == 0
            sim.step(sim.time_step())
            ceiling(sim)
    finally:
        _numba.PARALLEL_MIN_WORK, pressure.SERIAL_NNZ = saved


def _step_record(sim):
    before = dict(sim.timings.seconds)
    t0 = time.perf_counter()
    sim.step(sim.time_step())
    wall = time.perf_counter() - t0
    # every phase the timers know (shifting too, where a run shifts), PHASES at least
    rec = {k: sim.timings.seconds.get(k, 0.0) - before.get(k, 0.0)
           for k in dict.fromkeys(PHASES + tuple(sim.timings.seconds))}
    rec["step"] = wall
    rec["ceiling"] = min(ceiling(sim) for _ in range(3))
    rec["it"] = sim.ppe.last_iterations
    rec["amg"] = 1.0 if sim.ppe.last_preconditioner == "amg" else 0.0
    rec["deflated"] = 1.0 if sim.ppe.last_preconditioner == "deflation" else 0.0
    return rec


def _summary(recs):
    """Median seconds; ``*_over_ceiling``: min(phase)/min(ceiling) over the steps (the
    least-disturbed estimate of each on a shared machine); ``*_over_ceiling_med``: the
    median over steps of phase / adjacent ceiling."""
    row = {}
    cmin = min(r["ceiling"] for r in recs)
    for k in PHASES + ("step",):
        row[f"{k}_s"] = float(np.median([r[k] for r in recs]))
        row[f"{k}_min_s"] = float(min(r[k] for r in recs))
        row[f"{k}_over_ceiling"] = float(min(r[k] for r in recs) / cmin)
        row[f"{k}_over_ceiling_med"] = float(np.median([r[k] / r["ceiling"] for r in recs]))
    row["ceiling_s"] = float(np.median([r["ceiling"] for r in recs]))
    row["ceiling_min_s"] = float(cmin)
    row["ppe_iterations"] = float(np.mean([r["it"] for r in recs]))
    row["amg_fraction"] = float(np.mean([r["amg"] for r in recs]))  # steps solved with AMG
    row["deflated_fraction"] = float(np.mean([r["deflated"] for r in recs]))
    return row


def one(case_name, n_target, steps, threads, mode="plain"):
    """One size in this process; returns a dict (printed as JSON by the child)."""
    from ._numba import set_threads
    case = CASES[case_name]
    nt = set_threads(threads)
    _warm_compile(case)
    base = _rss_bytes()
    hwm_ok = _reset_hwm()
    t_setup = time.perf_counter()
    sim = _sim(case, _dx_for(case, n_target))
    t_setup = time.perf_counter() - t_setup
    for _ in range(2):  # neighbour buffers sized, serial/parallel costs learnt
        sim.step(sim.time_step())
    n, nf = len(sim.state.x), sim.nf
    row = {"case": case_name, "preconditioner": PRECONDITIONER, "dim": case["dim"],
           "h_ratio": case["h_ratio"], "N": n,
           "n_fluid": nf, "neighbours": float(sim.indptr[nf] / nf), "steps": steps,
           "load_avg": os.getloadavg()[0], "setup_s": t_setup}
    if mode == "threads":
        _numba.FORCE = "parallel"  # measure the parallel variants themselves
        recs = {1: [], nt: []}
        for s in range(steps):
            for k in ((1, nt) if s % 2 == 0 else (nt, 1)):
                set_threads(k)
                recs[k].append(_step_record(sim))
        s1, s2 = _summary(recs[1]), _summary(recs[nt])
        row["threads"] = nt
        for k in PHASES + ("step", "ceiling"):  # fastest step of each thread count
            a1, a2 = s1[f"{k}_min_s"], s2[f"{k}_min_s"]
            row[f"{k}_s_1"] = a1
            row[f"{k}_s_{nt}"] = a2
            row[f"{k}_speedup"] = a1 / a2 if a2 > 0 else float("nan")
            row[f"{k}_speedup_med"] = (s1[f"{k}_s" if k != "ceiling" else "ceiling_s"]
                                       / s2[f"{k}_s" if k != "ceiling" else "ceiling_s"])
    else:
        recs = [_step_record(sim) for _ in range(steps)]
        row["threads"] = nt
        row.update(_summary(recs))
        row["particle_steps_per_s"] = n / row["step_s"]
    peak = _hwm_bytes()
    row["mem_reset"] = hwm_ok
    row["peak_rss_mb"] = peak / 2 ** 20
    row["bytes_per_particle"] = (peak - base) / n
    row["list_bytes_per_particle"] = (sim.nsearch.nbytes() + sim.ppe._hcoef.nbytes
                                      + sim.ppe._hidx.nbytes) / n
    return row


# -------------------------------------------------------------------------- driver
PLANS = {
    "core": {"drop2d": [4000], "drop3d": [50_000]},  # A/Δx = 80 ↔ N ≈ 4,020 in 2D
    "scaling": {"drop2d": [1000, 10_000, 100_000, 1_000_000],
                "drop3d": [1000, 10_000, 50_000, 100_000, 1_000_000]},
    "threads": {"drop2d": [20_000], "drop3d": [10_000, 50_000]},  # 5e4: the 3D case
}
QUICK = {
    "core": {"drop2d": [4000], "drop3d": [4000]},
    "scaling": {"drop2d": [1000, 4000, 16_000], "drop3d": [1000, 4000]},
    "threads": {"drop2d": [16_000]},
}


def _child(case, n, steps, threads, mode):
    cmd = [sys.executable, "-m", "isph.bench", "--child", case, str(n), mode,
           "--steps", str(steps), "--threads", str(threads), "--preconditioner", PRECONDITIONER]
    r = subprocess.run(cmd, capture_output=True, text=True)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("ROW ")]
    if r.returncode != 0 or not line:
        sys.stderr.write(r.stderr)
        raise SystemExit(f"benchmark child failed: {' '.join(cmd)}")
    return json.loads(line[0][4:])


def parse_cases(text, default_n):
    """``case:N,...`` (CASES names; N defaults to ``default_n[case]``) or 'none' -> a
    list of (case, N); ValueError naming an unknown case or a bad N."""
    if text == "none":
        return []
    out = []
    for item in text.split(","):
        case, _, n = item.strip().partition(":")
        if case not in CASES:
            raise ValueError(f"unknown case {case!r} (known: {', '.join(CASES)})")
        try:
            n = int(n) if n else int(default_n[case])
        except (ValueError, KeyError):
            raise ValueError(f"case {case!r}: N must be an integer, got {n!r}") from None
        if n < 1:
            raise ValueError(f"case {case!r}: N must be >= 1, got {n}")
        out.append((case, n))
    return out


def state_difference(a, b):
    """(largest position difference / Δx, largest pressure difference / pressure range)
    between two Simulations of the same particles, matched by id (round-off checks)."""
    oa, ob = np.argsort(a.state.id), np.argsort(b.state.id)
    dxd = np.max(np.abs(a.state.x[oa] - b.state.x[ob])) / a.der.dx
    pr = np.ptp(a.state.p)
    dp = np.max(np.abs(a.state.p[oa] - b.state.p[ob])) / (pr if pr > 0 else 1.0)
    return float(dxd), float(dp)


def compare_variants(label, sims, steps, column="variant", stat="min"):
    """Step the simulations ``sims`` (name -> Simulation) alternately, ``steps`` timed
    steps each after two untimed ones (buffers sized, serial/parallel costs learnt), the
    order reversed every other round so that neither variant always runs second; one
    row per variant: the fastest (``stat`` "min": a busy machine slows all alike) or the
    mean (``stat`` "mean": for variants whose steps differ by design, e.g. a neighbour
    search every few steps) step and phases [s], the ceiling, ``step_vs_first`` (over
    the first variant's step), the mean PPE iterations, particle-steps per second.  Used
    by benchmarks/*.py."""
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps!r}")
    if stat not in ("min", "mean"):
        raise ValueError(f"stat must be 'min' or 'mean', got {stat!r}")
    agg = min if stat == "min" else (lambda v: float(np.mean(list(v))))
    for sim in sims.values():
        for _ in range(2):
            sim.step(sim.time_step())
    recs = {k: [] for k in sims}
    names = list(sims)
    for s in range(steps):
        for k in (names if s % 2 == 0 else names[::-1]):
            recs[k].append(_step_record(sims[k]))
    rows = []
    first = agg(r["step"] for r in recs[names[0]])
    for k in names:
        r = recs[k]
        sim = sims[k]
        row = {"case": label, column: k, "N": len(sim.state.x), "n_fluid": sim.nf,
               "neighbours": float(sim.indptr[sim.nf] / max(sim.nf, 1)), "steps": steps,
               "stat": stat}
        for ph in r[0]:  # PHASES, any other phase that took time, step, ceiling
            if ph not in ("it", "amg", "deflated", "output") and (ph in PHASES or max(x[ph] for x in r) > 0):
                row[f"{ph}_s"] = float(agg(x[ph] for x in r))
        row["step_vs_first"] = row["step_s"] / first
        row["ppe_iterations"] = float(np.mean([x["it"] for x in r]))
        row["particle_steps_per_s"] = row["N"] / row["step_s"]
        rows.append(row)
        print(f"{label:28s} {k:12s} step {row['step_s']:.4f} s ({row['step_vs_first']:.3f}x) "
              f"ceiling {row['ceiling_s'] * 1e3:.2f} ms  it {row['ppe_iterations']:.1f}",
              flush=True)
    return rows


def write_benchmark(path, rows, threads):
    """A benchmark script's rows, each with its thread count, to ``path`` (CSV), and a
    line naming the file on stderr."""
    for r in rows:
        r["threads"] = threads
    write_rows(path, rows)
    print(f"wrote {path}", file=sys.stderr)


def write_rows(path, rows):
    """Rows (dicts) to a CSV file, columns in order of first appearance; creates the
    folder (also used by benchmarks/*.py)."""
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    os.makedirs(os.path.dirname(str(path)) or ".", exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def read_rows(path):
    """The rows of a CSV that :func:`write_rows` wrote: numbers as floats, empty cells as
    NaN, anything else (case names, statuses) as text (benchmarks/ppe_tolerance.py
    --merge)."""
    out = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v) if v != "" else math.nan
                except ValueError:
                    row[k] = v
            out.append(row)
    return out


def fit_slopes(rows):
    """Log–log slope of seconds per step (and per phase) against N, per case."""
    out = []
    for case in sorted({r["case"] for r in rows}):
        rr = sorted((r for r in rows if r["case"] == case), key=lambda r: r["N"])
        if len(rr) < 2:
            continue
        lnN = np.log([r["N"] for r in rr])
        fit = {"case": case, "N_min": rr[0]["N"], "N_max": rr[-1]["N"]}
        for k in ("step", "ceiling") + PHASES:
            y = [r[f"{k}_s"] for r in rr]
            fit[f"{k}_slope"] = float(np.polyfit(lnN, np.log(np.maximum(y, 1e-9)), 1)[0])
        fit["kb_per_particle_at_N_max"] = rr[-1]["bytes_per_particle"] / 1024
        out.append(fit)
    return out


def figure(path, core, scaling, fits):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for case, mk in (("drop2d", "o"), ("drop3d", "s")):
        rr = sorted((r for r in scaling if r["case"] == case), key=lambda r: r["N"])
        if not rr:
            continue
        N = [r["N"] for r in rr]
        sl = next((f["step_slope"] for f in fits if f["case"] == case), float("nan"))
        ax[0].loglog(N, [r["step_s"] for r in rr], mk + "-", label=f"{case} step (slope {sl:.2f})")
        ax[0].loglog(N, [r["ceiling_s"] for r in rr], mk + ":", color="gray",
                     label=f"{case} bare pair loop")
    ax[0].set_xlabel("particles N")
    ax[0].set_ylabel("seconds per step")
    ax[0].legend(fontsize=8)
    ax[0].set_title("scaling")
    labels = [f"{r['case']}\nN={r['N']}" for r in core]
    bottom = np.zeros(len(core))
    for k in PHASES:
        vals = np.array([r[f"{k}_over_ceiling"] for r in core])
        ax[1].bar(labels, vals, bottom=bottom, label=k)
        bottom += vals
    ax[1].axhline(4.0, color="k", ls="--", lw=0.8, label="target 4×")
    ax[1].set_ylabel("step time / bare pair loop")
    ax[1].set_title("phases: fastest step / fastest bare pair loop")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


WORKFLOW_DEFAULTS = {  # the `bench:` config section of workflow/rules/bench.smk
    "threads": 2,
    "compare_threads": 1,
    "steps": 5,
    "max_n": None,
    "baseline_rev": "78f9793",
    "pysph_python": None,
    "pysph_venv": "~/.cache/isph/pysph-1.0b2",
    "pysph_schemes": ["iisph"],
    "pysph_nx": [20, 30, 40],
    "isph_dx": [0.1, 0.07, 0.05, 0.035, 0.025],
    "isph_h_ratio": [1.3, 3.0],
    "runtime": 120,
    "mem_mb": 16000,
}


def workflow_config(given):
    """The `bench:` section merged over WORKFLOW_DEFAULTS; unknown keys raise."""
    given = given or {}
    if not isinstance(given, dict):
        raise ValueError("config 'bench' must be a mapping")
    unknown = sorted(set(given) - set(WORKFLOW_DEFAULTS))
    if unknown:
        raise ValueError(f"unknown bench config key(s): {', '.join(unknown)}")
    out = dict(WORKFLOW_DEFAULTS, **given)
    for k in ("threads", "compare_threads", "steps"):
        if not (isinstance(out[k], int) and out[k] >= 1):
            raise ValueError(f"bench.{k} must be an integer >= 1")
    return out


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m isph.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out-dir", default="results/bench")
    p.add_argument("--quick", action="store_true", help="small sizes only")
    p.add_argument("--parts", default="core,scaling,threads")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--steps", type=int, default=5)
    p.add_argument("--max-n", type=int, default=None, help="skip sizes above this N")
    p.add_argument("--cases", default=None,
                   help=f"comma-separated subset of {', '.join(CASES)} (default: all)")
    p.add_argument("--preconditioner", choices=("auto", "jacobi", "deflation", "amg"),
                   default="auto",
                   help="numerics.preconditioner of the PPE (auto: the engine's default, "
                        "jacobi until a solve needs many iterations, then deflation; amg: "
                        "auxiliary-matrix AMG)")
    p.add_argument("--child", nargs=3, metavar=("CASE", "N", "MODE"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    global PRECONDITIONER
    PRECONDITIONER = a.preconditioner
    if a.child:
        print("ROW " + json.dumps(one(a.child[0], int(a.child[1]), a.steps, a.threads,
                                      a.child[2])))
        return 0
    plans = QUICK if a.quick else PLANS
    cases = None if a.cases is None else a.cases.split(",")
    if cases is not None and not set(cases) <= set(CASES):
        p.error(f"--cases: unknown {', '.join(sorted(set(cases) - set(CASES)))} "
                f"(known: {', '.join(CASES)})")
    out = Path(a.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for part in a.parts.split(","):
        rows = []
        for case, sizes in plans[part].items():
            if cases is not None and case not in cases:
                continue
            for n in sizes:
                if a.max_n and n > a.max_n:
                    continue
                steps = a.steps if n < 500_000 else max(2, a.steps // 2)
                row = _child(case, n, steps, a.threads, "threads" if part == "threads" else "plain")
                rows.append(row)
                write_rows(out / f"{part}.csv", rows)  # after every size: a killed run keeps its rows
                if part == "threads":
                    print(f"[threads] {case} N={row['N']:>8d}  1→{row['threads']} threads: step "
                          f"{row['step_speedup']:.2f}×  ceiling {row['ceiling_speedup']:.2f}×  "
                          f"(load {row['load_avg']:.1f})", flush=True)
                else:
                    print(f"[{part}] {case} N={row['N']:>8d} nb={row['neighbours']:5.0f} "
                          f"step={row['step_s']:.4g}s = {row['step_over_ceiling']:.2f}× ceiling "
                          f"(nb {row['neighbours_over_ceiling']:.2f} forces "
                          f"{row['forces_over_ceiling']:.2f} asm {row['ppe_assemble_over_ceiling']:.2f}"
                          f" solve {row['ppe_solve_over_ceiling']:.2f}, it {row['ppe_iterations']:.0f})"
                          f"  {row['particle_steps_per_s']:.3g} p-steps/s  "
                          f"{row['bytes_per_particle'] / 1024:.2f} KB/p  (load {row['load_avg']:.1f})",
                          flush=True)
        results[part] = rows
        write_rows(out / f"{part}.csv", rows)
    if "scaling" in results:
        fits = fit_slopes(results["scaling"])
        write_rows(out / "scaling_fit.csv", fits)
        for f in fits:
            print(f"[scaling] {f['case']}: slope {f['step_slope']:.3f} (ceiling "
                  f"{f['ceiling_slope']:.3f}, solve {f['ppe_solve_slope']:.3f}) for N "
                  f"{f['N_min']}…{f['N_max']}")
    if "core" in results or "scaling" in results:
        fits = fit_slopes(results.get("scaling", []))
        figure(out / "bench.png", results.get("core", []), results.get("scaling", []), fits)
    print(f"wrote {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
