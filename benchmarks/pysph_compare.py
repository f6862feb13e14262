"""isph against PySPH on Monaghan's elliptical drop (t = 0.0075 s), in one run.

    python benchmarks/pysph_compare.py --pysph-python /path/to/venv/bin/python \\
        [--schemes iisph] [--nx 20,30,40] [--isph-dx 0.1,0.07,0.05,0.035,0.025] \\
        [--isph-h-ratio 1.3,3] [--threads 1] \\
        [--out results/bench/pysph.csv] [--figure results/bench/pysph.png]

PySPH lives in its own virtual environment outside the repository (shared/PEERS.md);
it is never a project dependency.  ``--pysph-venv DIR`` makes the script install it
there itself where DIR holds no PySPH yet (``python3 -m venv DIR``, ``DIR/bin/pip install
pysph==1.0b2``: builds from source, a few minutes, needs the package registry) and use
it; ``--pysph-python`` names the interpreter of an existing one instead.  Each PySPH run is
``pysph run elliptical_drop --scheme S --openmp --tf 0.0075 --nx NX -d DIR`` with
OMP_NUM_THREADS = --threads (Δx = 1/NX, h = 1.3Δx, Gaussian kernel; PySPH 1.0b2's
elliptical_drop offers ``wcsph`` and ``iisph`` only, so iisph is its incompressible
scheme here); its final output file is read back with PySPH's own loader (in its
interpreter) and measured here exactly like an isph run:

* semi-axes from the particle extent, a = ½(max x − min x) + ½Δx and likewise b (y),
  against the exact ODE solution (isph.scenes.elliptical_drop.exact) at the run's
  final time; the error is max(|a/a_ex − 1|, |b/b_ex − 1|) (``semi_axis_error``);
* wall time of the time loop: PySPH's own "Run took" (excludes its compilation), isph's
  sum of phase timings (the first run of each configuration is a warm-up so that numba
  compiles from its cache, as PySPH's extension build is excluded);
* particle-steps per second = N × steps / time.

The isph runs are ``isph run config/scenes/elliptical_drop.yaml`` at h/Δx in
--isph-h-ratio and Δx in --isph-dx.  Summary rows: for each code/scheme the wall time of
its cheapest run within 1 % (for b alone and for max(a, b); flagged as an upper bound
when that is the code's cheapest run), and the ratio of PySPH's to isph's.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

T_END = 0.0075
TARGET = 0.01

_LOADER = r"""
import json, sys, glob, os
import numpy as np
from pysph.solver.utils import load, get_files
files = get_files(sys.argv[1])
d = load(files[-1])
pa = d['arrays']['fluid']
sd = d['solver_data']
np.savez(sys.argv[2], x=pa.x, y=pa.y, t=sd['t'], it=sd.get('count', -1), n=pa.get_number_of_particles())
"""


def _metrics(x, y, t, dx):
    from isph.scenes.elliptical_drop import exact
    ex = exact(float(t), 1.0, 100.0, 1.0)
    xc, yc = x - x.mean(), y - y.mean()
    a = 0.5 * (xc.max() - xc.min()) + 0.5 * dx
    b = 0.5 * (yc.max() - yc.min()) + 0.5 * dx
    ea, eb = a / ex["a"] - 1.0, b / ex["b"] - 1.0
    return {"t": float(t), "a": a, "b": b, "a_error": ea, "b_error": eb,
            "semi_axis_error": max(abs(ea), abs(eb))}


PYSPH_REQUIREMENT = "pysph==1.0b2"  # the version of the anchors (shared/PEERS.md)


def pysph_python(venv, run=subprocess.run):
    """The interpreter of the PySPH virtual environment at ``venv``; creates it and
    installs PYSPH_REQUIREMENT where it cannot import pysph yet.  The environment must
    lie outside this repository (PySPH is never a project dependency).  ``run``:
    subprocess.run (a test replaces it)."""
    venv = Path(venv).expanduser().resolve()
    if venv == ROOT or ROOT in venv.parents:
        raise ValueError(f"--pysph-venv {venv} lies inside the repository {ROOT}; "
                         f"PySPH must live outside it")
    py = venv / "bin" / "python"
    if py.exists() and run([str(py), "-c", "import pysph"], capture_output=True).returncode == 0:
        return str(py)
    print(f"installing {PYSPH_REQUIREMENT} into {venv} (builds from source, minutes)",
          flush=True)
    for cmd in ([sys.executable, "-m", "venv", str(venv)],
                [str(py), "-m", "pip", "install", "-q", PYSPH_REQUIREMENT]):
        r = run(cmd)
        if r.returncode != 0:
            raise RuntimeError(f"PySPH install failed ({' '.join(cmd)}: exit {r.returncode})")
    if run([str(py), "-c", "import pysph"], capture_output=True).returncode != 0:
        raise RuntimeError(f"{py} still cannot import pysph after the install")
    return str(py)


def run_pysph(py, scheme, nx, threads, work):
    out = Path(work) / f"pysph_{scheme}_{nx}"
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    pysph = str(Path(py).parent / "pysph")
    cmd = [pysph, "run", "elliptical_drop", "--scheme", scheme, "--openmp", "--tf", str(T_END),
           "--nx", str(nx), "-d", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=work)
    log = r.stdout + r.stderr
    m = re.search(r"Run took:\s*([0-9.eE+-]+)\s*secs", log)
    if r.returncode != 0 or not m:
        return {"code": "pysph", "scheme": scheme, "nx": nx, "status": "failed",
                "message": log[-400:].replace("\n", " ")}
    npz = out / "final.npz"
    subprocess.run([py, "-c", _LOADER, str(out), str(npz)], check=True, capture_output=True)
    d = np.load(npz)
    dx = 1.0 / nx
    steps = int(d["it"]) if int(d["it"]) > 0 else None
    row = {"code": "pysph", "scheme": scheme, "nx": nx, "h_ratio": float("nan"), "dx": dx,
           "N": int(d["n"]), "steps": steps, "time_s": float(m.group(1)), "status": "ok"}
    row.update(_metrics(d["x"], d["y"], d["t"], dx))
    return row


def run_isph(dx, hr, threads, work):
    out = Path(work) / f"isph_{hr}_{dx}.h5"
    cmd = [sys.executable, "-m", "isph.cli", "run", str(ROOT / "config/scenes/elliptical_drop.yaml"),
           "--set", f"numerics.dx={dx}", "--set", f"numerics.h_ratio={hr}",
           "--set", f"output.every={T_END}", "-o", str(out), "--threads", str(threads), "-q"]
    res = None
    for _ in range(2):  # first: warm-up (numba cache), second: timed
        if out.exists():
            out.unlink()
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        if r.returncode != 0:
            return {"code": "isph", "scheme": f"isph h/dx={hr}", "dx": dx, "status": "failed",
                    "message": r.stderr[-400:].replace("\n", " ")}
        res = json.loads(r.stdout.strip().splitlines()[-1])
    from isph.io import read_last_frame
    fr = read_last_frame(out)
    x = fr.x[fr.kind == 0]
    row = {"code": "isph", "scheme": f"isph h/dx={hr:g}", "nx": round(1.0 / dx), "h_ratio": hr,
           "dx": dx, "N": len(x), "steps": res["steps"],
           "time_s": float(sum(v for k, v in res["timings_s"].items() if k != "output")),
           "status": res["status"]}
    row.update(_metrics(x[:, 0], x[:, 1], fr.t, dx))
    return row


def time_to_target(rows, key="semi_axis_error", target=TARGET):
    """(seconds, is_upper_bound): the wall time of the cheapest run whose |rows[key]| is
    at most target (convergence in Δx is not monotone, so no interpolation), and whether
    that run is the code's cheapest of all (then the true time to target may be less);
    (None, False) if no run reaches it."""
    ok = [r["time_s"] for r in rows if r.get("status") == "ok" and abs(r[key]) <= target]
    if not ok:
        return None, False
    allt = [r["time_s"] for r in rows if r.get("status") == "ok"]
    return min(ok), min(ok) == min(allt)


def summarise(rows):
    """Per code/scheme: time to 1 % error of the major semi-axis b (extent; what PySPH's
    example reports) and of max(|a|, |b|) errors; plus the PySPH-fastest / isph-fastest
    ratios."""
    summary = []
    for key in sorted({(r["code"], r["scheme"]) for r in rows}):
        rr = [r for r in rows if (r["code"], r["scheme"]) == key]
        tb, bb = time_to_target(rr, "b_error")
        tm, bm = time_to_target(rr, "semi_axis_error")
        summary.append({"code": key[0], "scheme": key[1], "time_to_1pct_b_s": tb,
                        "b_upper_bound": bb, "time_to_1pct_max_s": tm, "max_upper_bound": bm})
    ratios = {}
    for m in ("time_to_1pct_b_s", "time_to_1pct_max_s"):
        best = {c: min((s[m] for s in summary if s["code"] == c and s[m]), default=None)
                for c in ("isph", "pysph")}
        ratios[m] = best["pysph"] / best["isph"] if best["isph"] and best["pysph"] else None
    return summary, ratios


def figure(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for key in sorted({(r["code"], r["scheme"]) for r in rows if r.get("status") == "ok"}):
        rr = sorted((r for r in rows if (r["code"], r["scheme"]) == key and r.get("status") == "ok"),
                    key=lambda r: r["N"])
        style = "o-" if key[0] == "isph" else "s--"
        label = key[1] if key[0] == "isph" else f"PySPH {key[1]}"
        ax[0].loglog([r["time_s"] for r in rr], [r["semi_axis_error"] for r in rr], style,
                     label=label + " max(a,b)")
        ax[0].loglog([r["time_s"] for r in rr], [abs(r["b_error"]) for r in rr], style,
                     alpha=0.4, label=label + " b")
        ax[1].loglog([r["N"] for r in rr], [r["N"] * r["steps"] / r["time_s"] for r in rr],
                     style, label=label)
    ax[0].axhline(TARGET, color="k", lw=0.8, ls=":")
    ax[0].set_xlabel("wall time of the time loop [s]")
    ax[0].set_ylabel("semi-axis error at t = 0.0075 s")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("particles N")
    ax[1].set_ylabel("particle-steps per second")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--pysph-python", default="", help="python of the PySPH venv ('' = skip PySPH)")
    p.add_argument("--pysph-venv", default="",
                   help="a PySPH venv outside the repository, created and installed where "
                        "missing (instead of --pysph-python)")
    p.add_argument("--schemes", default="iisph")
    p.add_argument("--nx", default="20,30,40")
    p.add_argument("--isph-dx", default="0.1,0.07,0.05,0.035,0.025")
    p.add_argument("--isph-h-ratio", default="1.3,3")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default="results/bench/pysph.csv")
    p.add_argument("--figure", default="results/bench/pysph.png")
    p.add_argument("--from-csv", default=None, nargs="+",
                   help="re-summarise earlier --out CSVs (merged) instead of running")
    a = p.parse_args(argv)
    if a.pysph_venv and a.pysph_python:
        p.error("give --pysph-python or --pysph-venv, not both")
    if a.pysph_venv and not a.from_csv:
        try:
            a.pysph_python = pysph_python(a.pysph_venv)
        except ValueError as e:
            p.error(str(e))
    if a.from_csv:
        rows = []
        for path in a.from_csv:
            with open(path) as fh:
                rows += [{k: _num(v) for k, v in r.items()} for r in csv.DictReader(fh)]
        return _finish(a, rows)
    jobs = [("isph", float(hr), float(dx)) for hr in a.isph_h_ratio.split(",")
            for dx in a.isph_dx.split(",")]
    if a.pysph_python:
        jobs += [("pysph", scheme, int(nx)) for scheme in a.schemes.split(",")
                 for nx in a.nx.split(",")]
    # interleave the two codes, small runs first, so that a drifting machine load hits
    # both alike
    size = {j: (2.0 / j[2] if j[0] == "isph" else 2.0 * j[2]) for j in jobs}
    jobs.sort(key=lambda j: (size[j], j[0]))
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for code, var, res in jobs:
            if code == "isph":
                rows.append(run_isph(res, var, a.threads, work))
            else:
                rows.append(run_pysph(a.pysph_python, var, res, a.threads, work))
            rows[-1]["load_avg"] = os.getloadavg()[0]
            print(json.dumps(rows[-1]), flush=True)
    return _finish(a, rows)


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return v
    return int(f) if f.is_integer() and "." not in v and "e" not in v.lower() else f


def _finish(a, rows):
    summary, ratios = summarise(rows)
    for srow in summary:
        print(f"time to 1 % error: {srow['code']:5s} {srow['scheme']:14s} "
              f"b {srow['time_to_1pct_b_s']} (upper bound {srow['b_upper_bound']})  "
              f"max(a,b) {srow['time_to_1pct_max_s']} (upper bound {srow['max_upper_bound']})")
    for m, v in ratios.items():
        print(f"PySPH fastest / isph fastest, {m}: {v}")
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    for r in rows:
        if r.get("steps") and r.get("time_s"):
            r["particle_steps_per_s"] = r["N"] * r["steps"] / r["time_s"]
    if "particle_steps_per_s" not in keys:
        keys.append("particle_steps_per_s")
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(out.with_name(out.stem + "_summary.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(summary[0]))
        w.writeheader()
        w.writerows(summary)
        for m, v in ratios.items():
            fh.write(f"# pysph_fastest_over_isph_fastest {m} = {v}\n")
    figure(a.figure, rows)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
