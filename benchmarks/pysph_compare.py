"""isph against PySPH on Monaghan's elliptical drop (t = 0.0075 s), in one run.

    python benchmarks/pysph_compare.py --pysph-python /path/to/venv/bin/python \\
        [--schemes iisph] [--nx 20,30,40] [--isph-dx 0.1,0.07,0.05,0.035,0.025] \\
        [--isph-h-ratio 1.3,3] [--threads 1] \\
        [--out results/bench/pysph.csv] [--figure results/bench/pysph.png]

PySPH lives in its own virtual environment outside the repository (shared/PEERS.md);
it is never a project dependency.  Each PySPH run is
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
--isph-h-ratio and Δx in --isph-dx.  Summary rows: for each code/scheme the wall time
to reach 1 % semi-axis error (log–log interpolation between resolutions) and the ratio
of PySPH's fastest incompressible scheme to isph's fastest setting.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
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
    from isph.io import read_frames
    fr = list(read_frames(out))[-1]
    x = fr.x[fr.kind == 0]
    row = {"code": "isph", "scheme": f"isph h/dx={hr:g}", "nx": round(1.0 / dx), "h_ratio": hr,
           "dx": dx, "N": len(x), "steps": res["steps"],
           "time_s": float(sum(v for k, v in res["timings_s"].items() if k != "output")),
           "status": res["status"]}
    row.update(_metrics(x[:, 0], x[:, 1], fr.t, dx))
    return row


def time_to_target(rows, key="semi_axis_error", target=TARGET):
    """Wall time at |rows[key]| = target, interpolated log–log between the two
    resolutions that bracket it (the fastest run below target if none brackets;
    None if never reached)."""
    pts = sorted(((abs(r[key]), r["time_s"]) for r in rows if r.get("status") == "ok"),
                 key=lambda p: -p[0])
    for (e1, t1), (e2, t2) in zip(pts, pts[1:]):
        if e1 >= target >= e2 and e1 > 0 and e2 > 0:
            if e1 == e2:
                return t1
            f = (math.log(target) - math.log(e1)) / (math.log(e2) - math.log(e1))
            return math.exp(math.log(t1) + f * (math.log(t2) - math.log(t1)))
    ok = [t for e, t in pts if e <= target]
    return min(ok) if ok else None


def summarise(rows):
    """Per code/scheme: time to 1 % error of the major semi-axis b (extent; what PySPH's
    example reports) and of max(|a|, |b|) errors; plus the PySPH-fastest / isph-fastest
    ratios and particle-steps/s at the largest common N."""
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
        print(f"time to 1 % error: {srow['code']:5s} {srow['scheme']:14s} b {srow['time_to_1pct_b_s']}"
              f"  max(a,b) {srow['time_to_1pct_max_s']}")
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
