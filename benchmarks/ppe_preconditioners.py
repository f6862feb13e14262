"""Preconditioners of the PPE's conjugate gradients side by side, setup counted (issue 7).

    python benchmarks/ppe_preconditioners.py --threads 1,2 --reps 5 \
        --out results/bench/ppe_preconditioners.csv

Each case is stepped ``--warm`` steps (Jacobi) and its last PPE — the assembled matrix,
right-hand side and the warm start the engine gave it (the previous step's pressure) —
is solved again to the engine's tolerance (``numerics.ppe_tol``, 1e-8) by CG with

``jacobi``      the diagonal: the engine's Jacobi-PCG (``isph.pressure._pcg``, its
                parallel mat-vec and updates);
``ic0_rR``      incomplete Cholesky IC(0) of the auxiliary matrix P at radius R Δx (the
                PPE matrix's pairs closer than R Δx, rescaled as for the AMG:
                ``PPE.aux_matrix(radius=R)``): the factor L has P's lower pattern, no
                fill, and L Lᵀ = P on that pattern; applied as two triangular solves
                (serial).  At R ≥ 2h/Δx P is the PPE matrix itself;
``amg``         one smoothed-aggregation V-cycle of P at R = 1.5 (the engine's
                ``numerics.preconditioner: amg``; pyamg setup, compiled cycle);

the three through the same CG (``PPE._aux_cg``; the engine's parallel mat-vec) except
Jacobi, which runs the engine's own fused loop.  Variants alternate over ``--reps``
repetitions; the fastest repetition counts.  ``setup_s`` = building P + factorising it
(or pyamg's hierarchy); ``per_solve_s`` = solve + setup / ``AMG_REUSE_SOLVES`` (the engine
keeps an AMG hierarchy for that many solves; a kept IC factor would be kept alike).

The figure (``--figure``, default beside ``--out``; ``--from-csv`` redraws it): time per
solve against Jacobi's for each case and thread count, the CG iterations on each bar.

Also per case: the mat-vec alone (``matvec_s``), one reading pass over as many bytes
as the mat-vec's matrix arrays (``stream_s``: the matrix-streaming floor of an iteration
on this machine at this thread count) and the bare pair loop of isph.bench (``ceiling_s``,
the issue's unit; ``solve_over_ceiling``), all fastest of 5 × ``--reps``.  On more than
one thread the engine's parallel kernels run (``isph._numba.FORCE``); the IC(0) solves
and the V-cycle are serial.

IC(0) is here, not in the engine: it did not pay (results/bench/README.md).
"""
import argparse
import math
import os
import sys
import time

import numpy as np

from isph import bench, pressure
from isph._numba import njit, prange

DEFAULT_N = {"drop3d": 50_000, "drop2d": 4000}
# radii (Δx) of the IC(0) variants per dimension; at h/Δx 3.75 (2D) 7.6 Δx > 2h keeps
# every pair (IC(0) of the PPE matrix itself); in 3D that factorisation is ~N·400² work
RADII = {2: (1.5, 2.5, 4.5, 7.6), 3: (1.5, 2.5)}


@njit(cache=False)
def ic0(indptr, indices, data, n):
    """IC(0) of the symmetric CSR matrix (indptr, indices, data) (n × n, columns sorted
    in each row): the lower factor L with the matrix's lower pattern, as CSR (lp, li, lv)
    with each row's diagonal entry last, and the number of pivots that came out ≤ 0 (set
    to the matrix's own diagonal entry instead; 0 for an M-matrix)."""
    cnt = 0
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] <= i:
                cnt += 1
    lp = np.zeros(n + 1, np.int64)
    li = np.empty(cnt, np.int64)
    lv = np.empty(cnt)
    c = 0
    for i in range(n):
        has_diag = False
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if j <= i:
                li[c] = j
                lv[c] = data[k]
                has_diag = has_diag or j == i
                c += 1
        if not has_diag:
            raise ValueError("ic0: a row without its diagonal entry")
        lp[i + 1] = c
    fixed = 0
    for i in range(n):
        a, b = lp[i], lp[i + 1]
        for kk in range(a, b - 1):
            k = li[kk]
            # L_ik = (A_ik − Σ_{j<k} L_ij L_kj) / L_kk over the common pattern of rows i, k
            s = 0.0
            p1, p2, e2 = a, lp[k], lp[k + 1] - 1
            while p1 < kk and p2 < e2:
                c1, c2 = li[p1], li[p2]
                if c1 == c2:
                    s += lv[p1] * lv[p2]
                    p1 += 1
                    p2 += 1
                elif c1 < c2:
                    p1 += 1
                else:
                    p2 += 1
            lv[kk] = (lv[kk] - s) / lv[lp[k + 1] - 1]
        d = lv[b - 1]
        for kk in range(a, b - 1):
            d -= lv[kk] * lv[kk]
        if not d > 0.0:
            d = lv[b - 1]
            fixed += 1
        lv[b - 1] = math.sqrt(d)
    return lp, li, lv, fixed


@njit(cache=False)
def ic0_apply(lp, li, lv, r, z):
    """z = (L Lᵀ)⁻¹ r: forward solve L y = r, then backward Lᵀ z = y (column sweep)."""
    n = lp.shape[0] - 1
    for i in range(n):
        s = r[i]
        for k in range(lp[i], lp[i + 1] - 1):
            s -= lv[k] * z[li[k]]
        z[i] = s / lv[lp[i + 1] - 1]
    for i in range(n - 1, -1, -1):
        zi = z[i] / lv[lp[i + 1] - 1]
        z[i] = zi
        for k in range(lp[i], lp[i + 1] - 1):
            z[li[k]] -= lv[k] * zi
    return z


class IC0:
    """IC(0) of a symmetric positive-definite scipy sparse matrix as a preconditioner
    ``M(r, out=None)`` for ``PPE._aux_cg``."""

    def __init__(self, P):
        P = P.tocsr()
        P.sort_indices()
        self.n = P.shape[0]
        self.lp, self.li, self.lv, self.fixed_pivots = ic0(
            P.indptr.astype(np.int64), P.indices.astype(np.int64),
            np.asarray(P.data, np.float64), self.n)

    def __call__(self, r, out=None):
        if out is None:
            out = np.empty_like(r)
        return ic0_apply(self.lp, self.li, self.lv, r, out)


@njit(fastmath=True, cache=False)
def _sum(a):
    """Σ a; fastmath lets the sum vectorise, so that the pass is bound by memory, not by
    the adds' latency (a loop over range(lo, hi) did not vectorise: 1.7× slower)."""
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i]
    return s


@njit(parallel=True, cache=False)
def _pstream(a, nchunk):
    part = np.zeros(nchunk)
    n = a.shape[0]
    for ch in prange(nchunk):
        part[ch] = _sum(a[ch * n // nchunk:(ch + 1) * n // nchunk])
    return part.sum()


def _stream(a, nchunk):
    """Sum of a (one reading pass), in nchunk parallel parts (one: serial)."""
    return _sum(a) if nchunk == 1 else _pstream(a, nchunk)


def _stream_seconds(nbytes, nchunk, reps):
    """Fastest of ``reps`` reading passes over an array of ``nbytes`` (freed after)."""
    blob = np.ones(nbytes // 8)
    _stream(blob, nchunk)
    return _best(lambda: _stream(blob, nchunk), reps)


def capture(case, n, warm):
    """A Jacobi-solved Simulation of ``case`` (isph.bench.CASES) with about n particles
    after ``warm`` steps, and the warm start its last solve was given."""
    sim = bench.simulation(bench.CASES[case]["scene"],
                           dict(bench.case_overrides(bench.CASES[case],
                                                     bench._dx_for(bench.CASES[case], n)),
                                **{"numerics.preconditioner": "jacobi"}))
    got = {}
    orig = sim.ppe.solve

    def solve(p0):
        got["p0"] = np.array(p0[: sim.nf], dtype=np.float64)
        return orig(p0)
    sim.ppe.solve = solve
    for _ in range(warm):
        sim.step(sim.time_step())
    sim.ppe.solve = orig
    return sim, got["p0"]


def _best(f, reps):
    best = math.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def run_case(case, n, warm, reps, radii, threads):
    sim, p0 = capture(case, n, warm)
    ppe, nf = sim.ppe, sim.nf
    b = ppe.rhs.copy()
    bnorm = math.sqrt(pressure._dot(b, b))
    nnz = 2 * int(ppe.hptr[nf])
    qbuf = np.empty((pressure._chunks(nnz), nf))
    args = (ppe.diag, ppe.hptr, ppe.iarr, ppe.ibase, ppe.hcoef, nf)

    def A(v, out):
        pressure._MATVEC(nnz, *args, v, qbuf, out, threshold=pressure.SERIAL_NNZ)
        return out

    base = {"case": case, "dim": sim.dim, "N": len(sim.state.x), "n_fluid": nf,
            "neighbours": float(sim.indptr[nf] / nf), "threads": threads,
            "tol": ppe.tol, "load_avg": os.getloadavg()[0]}
    q = np.empty(nf)
    A(p0, q)
    matvec = _best(lambda: A(p0, q), 5 * reps)
    mbytes = ppe.hcoef.nbytes + int(ppe.hptr[nf]) * np.dtype(ppe.iarr.dtype).itemsize
    stream = _stream_seconds(mbytes, max(threads, 1), 5 * reps)
    bench.ceiling(sim)
    ceil = min(bench.ceiling(sim) for _ in range(5 * reps))

    # setups: building P and factorising it (or pyamg's hierarchy), fastest of reps
    def setup(rad, factor):
        t_aux = t_fac = math.inf
        for _ in range(reps):
            t0 = time.perf_counter()
            P = ppe.aux_matrix(radius=rad)
            t1 = time.perf_counter()
            M = factor(P)
            t_aux, t_fac = min(t_aux, t1 - t0), min(t_fac, time.perf_counter() - t1)
        return dict(M=M, aux_radius=rad, aux_nnz_per_row=P.nnz / nf, aux_s=t_aux,
                    factor_s=t_fac)

    pre = {}
    for rad in radii:
        v = pre[f"ic0_r{rad:g}"] = setup(rad, IC0)
        v["fixed_pivots"] = v["M"].fixed_pivots
    if pressure.have_pyamg():
        levels = []

        def hierarchy(P):  # the engine's AMG preconditioner of P
            M, n = pressure.aux_cycle(P)
            levels.append(n)
            return M
        pre["amg"] = setup(pressure.AUX_RADIUS, hierarchy)
        pre["amg"]["levels"] = levels[-1]
    for v in pre.values():
        r = np.random.default_rng(0).standard_normal(nf)
        z = np.empty(nf)
        v["M"](r, z)
        v["apply_s"] = _best(lambda: v["M"](r, z), 5 * reps)

    best, out = {}, {}
    names = ["jacobi"] + list(pre)
    for _ in range(reps):
        for name in names:
            x = p0.copy()
            if name == "jacobi":
                bb = b.copy()
                t0 = time.perf_counter()
                it, res = pressure._pcg(*args, bb, x, ppe.tol, ppe.maxiter, False)
            else:
                t0 = time.perf_counter()
                it, res = ppe._aux_cg(A, pre[name]["M"], b, x, bnorm, ppe.maxiter)
            dt = time.perf_counter() - t0
            if dt < best.get(name, math.inf):
                best[name] = dt
            out[name] = (x, it, res)
    xj = out["jacobi"][0]
    span = float(xj.max() - xj.min()) or 1.0
    rows = []
    for name in names:
        x, it, res = out[name]
        v = pre.get(name, {})
        t_setup = v.get("aux_s", 0.0) + v.get("factor_s", 0.0)
        row = dict(base, variant=name, aux_radius=v.get("aux_radius", ""),
                   aux_nnz_per_row=v.get("aux_nnz_per_row", ""), iterations=int(it),
                   residual=float(res), converged=bool(res < ppe.tol),
                   setup_s=t_setup, aux_s=v.get("aux_s", ""), factor_s=v.get("factor_s", ""),
                   apply_s=v.get("apply_s", ""), solve_s=best[name],
                   per_solve_s=best[name] + t_setup / pressure.AMG_REUSE_SOLVES,
                   iteration_s=best[name] / max(int(it), 1),
                   fixed_pivots=v.get("fixed_pivots", ""), amg_levels=v.get("levels", ""),
                   dp_over_range=float(np.abs(x - xj).max() / span),
                   matvec_s=matvec, stream_s=stream, matrix_bytes=mbytes,
                   ceiling_s=ceil, solve_over_ceiling=best[name] / ceil)
        rows.append(row)
    jac = rows[0]["per_solve_s"]
    for row in rows:
        row["per_solve_over_jacobi"] = row["per_solve_s"] / jac
    return rows


def figure(path, rows):
    """Per-solve time against Jacobi's (setup share included) for each case and thread
    count, one bar per preconditioner, its CG iterations on top."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    def key(r):
        return r["case"], int(r["N"]), int(r["threads"])
    groups = list(dict.fromkeys(key(r) for r in rows))
    # Jacobi, IC(0) by radius, AMG: one colour each throughout
    variants = sorted({r["variant"] for r in rows},
                      key=lambda v: (v != "jacobi", v == "amg",
                                     float(v[5:]) if v.startswith("ic0_r") else 0.0))
    colour = {v: plt.get_cmap("tab10")(k) for k, v in enumerate(variants)}
    fig, ax = plt.subplots(figsize=(max(6.0, 1.7 * len(groups)), 4.2))
    seen = set()
    for gi, g in enumerate(groups):
        here = sorted((r for r in rows if key(r) == g), key=lambda r: variants.index(r["variant"]))
        width = 0.8 / len(here)
        for k, r in enumerate(here):
            x = gi - 0.4 + (k + 0.5) * width
            y = float(r["per_solve_over_jacobi"])
            v = r["variant"]
            ax.bar(x, y, width, color=colour[v], label=None if v in seen else v)
            seen.add(v)
            ax.text(x, y, f"{int(r['iterations'])}", ha="center", va="bottom", fontsize=7)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    ax.yaxis.set_minor_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    ax.tick_params(axis="y", which="minor", labelsize=7)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels([f"{c} N = {n:,}\n{t} thread{'s' if t > 1 else ''}"
                        for c, n, t in groups], fontsize=8)
    ax.set_ylabel("time per solve / Jacobi's\n(setup / 5 included)")
    ax.set_title("PPE preconditioners: CG on one assembled system (on each bar: "
                 "iterations to 1e-8)", fontsize=10)
    handles = dict(zip(*ax.get_legend_handles_labels()[::-1]))
    ax.legend([handles[v] for v in variants], variants, fontsize=8, ncol=len(variants),
              loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _compile():
    """Compile (or load) the kernels, so that no timing includes it."""
    import scipy.sparse as sp
    M = IC0(sp.csr_matrix(np.array([[2.0, -1.0], [-1.0, 2.0]])))
    M(np.ones(2))
    _stream(np.ones(4), 2)


def parse_radii(text):
    try:
        out = [float(v) for v in text.split(",")]
    except ValueError:
        out = []
    if not out or not all(math.isfinite(v) and v > 0 for v in out):
        raise ValueError(f"--radii must be a comma-separated list of positive numbers of "
                         f"dx, got {text!r}")
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--threads", default="1", help="numba thread counts, e.g. 1,2 (each "
                   "case is run at each, in this order)")
    p.add_argument("--cases", default="drop3d:50000,drop2d:4000,drop2d:100000",
                   help="case:N,... (isph.bench.CASES; N = particles)")
    p.add_argument("--radii", default="", help="IC(0) radii in dx (default: per dimension, "
                   "2D 1.5,2.5,4.5,7.6; 3D 1.5,2.5)")
    p.add_argument("--warm", type=int, default=3, help="steps before the captured solve")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--out", default="results/bench/ppe_preconditioners.csv")
    p.add_argument("--figure", default=None, help="bar chart (default: --out with .png)")
    p.add_argument("--from-csv", default=None,
                   help="draw the figure of an earlier --out instead of running")
    a = p.parse_args(argv)
    fig_path = a.figure or os.path.splitext(a.out)[0] + ".png"
    if a.from_csv:
        figure(fig_path, bench.read_rows(a.from_csv))
        return 0
    try:
        cases = bench.parse_cases(a.cases, DEFAULT_N)
        radii = parse_radii(a.radii) if a.radii else None
    except ValueError as e:
        p.error(str(e))
    try:
        threads = [int(v) for v in a.threads.split(",")]
    except ValueError:
        threads = []
    if not threads or min(threads) < 1:
        p.error(f"--threads must be a comma-separated list of integers >= 1, got {a.threads!r}")
    if a.warm < 1 or a.reps < 1:
        p.error("--warm and --reps must be at least 1")
    from isph import _numba
    _compile()
    rows = []
    for nt in threads:
        nt = _numba.set_threads(nt)
        # the parallel kernels themselves on more than one thread (not the adaptive
        # serial/parallel choice, which learns from the calls it times)
        _numba.FORCE = "parallel" if nt > 1 else None
        for case, n in cases:
            rad = radii or RADII[bench.CASES[case]["dim"]]
            for row in run_case(case, n, a.warm, a.reps, rad, nt):
                rows.append(row)
                print(f"{nt} thr {case:7s} N={row['N']:>8d} {row['variant']:9s} it "
                      f"{row['iterations']:4d} solve {row['solve_s']:.4f} s setup "
                      f"{row['setup_s']:.4f} s per solve {row['per_solve_over_jacobi']:.3f}x "
                      f"jacobi", flush=True)
            bench.write_rows(a.out, rows)  # after each case: a killed run keeps what it did
    figure(fig_path, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
