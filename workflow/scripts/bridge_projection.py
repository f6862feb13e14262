"""Projected cost of the resolution study: a short bench run at each dx (1 thread,
its own process for the memory high-water mark) gives seconds per step, particles
and the time step; the reference search (results/bridge/search/runs.csv) gives the
number of runs and steps, which are scaled by the time-step ratio (same runs, same
rounds: the projection assumes the search takes as many runs at every dx)."""
import json
import subprocess
import sys

import pandas as pd
from bridge_config import _yaml

sm = snakemake  # noqa: F821
BENCH = r"""
import json, resource, sys, time
from isph import config
from isph.config import parse_set
from isph.run import build
from isph.integrator import Simulation
from isph._numba import set_threads
set_threads(1)
cfg = config.load(sys.argv[1], parse_set(sys.argv[3:]))
t0 = time.perf_counter(); der, setup = build(cfg); t_build = time.perf_counter() - t0
sim = Simulation(cfg, der, setup)
sim.step(sim.time_step())                       # compile / warm up
n = int(sys.argv[2]); t0 = time.perf_counter(); dts = []
for _ in range(n):
    dt = sim.time_step(); sim.step(dt); dts.append(dt)
wall = (time.perf_counter() - t0) / n
print(json.dumps({"s_per_step": wall, "dt": sum(dts) / n, "n": len(setup.x), "n_fluid": sim.nf,
                  "n_solid_full_shell": setup.info["n_solid_full_shell"], "build_s": t_build,
                  "phases": {k: v / (n + 1) for k, v in sim.timings.seconds.items()},
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""
try:
    ref = pd.read_csv(sm.params.reference)
except FileNotFoundError:
    raise SystemExit(f"bridge_convergence_projection: {sm.params.reference} is missing; "
                     "run the `bridge` target first") from None
ref = ref[ref["round"].astype(str) != "showcase"]
with open(sm.log[0], "w") as log:
    res = {}
    for name, s in sm.params.searches.items():
        sets = {**sm.params.sets, **s["set"], "numerics.dx": s["dx"],
                "initial.approach_velocity": 1.0}
        args = [f"{k}={_yaml(v)}" for k, v in sets.items()]
        out = subprocess.run([sys.executable, "-c", BENCH, sm.input.scene, str(sm.params.steps),
                              *args], capture_output=True, text=True)
        print(name, out.stderr[-2000:], file=log, flush=True)
        if out.returncode:
            raise SystemExit(f"bench {name} failed (exit {out.returncode}), see {sm.log[0]}")
        res[name] = {"dx": s["dx"], **json.loads(out.stdout.strip().splitlines()[-1])}
    base = min(res.values(), key=lambda r: -r["dx"])       # the coarsest
    n_runs = len(ref)
    steps_ref = float(ref["steps"].sum())
    for r in res.values():
        r["steps_per_search"] = steps_ref * base["dt"] / r["dt"]
        r["runs_per_search"] = n_runs
        r["cpu_h_per_search"] = r["steps_per_search"] * r["s_per_step"] / 3600
        r["wall_h_on_2_cores"] = r["cpu_h_per_search"] / 2       # 2 runs in parallel
        r["cost_vs_coarsest"] = r["cpu_h_per_search"] / base["cpu_h_per_search"]
    with open(sm.output.json, "w") as fh:
        json.dump({"reference_runs": n_runs, "reference_steps": steps_ref, "searches": res},
                  fh, indent=1)
    lines = ["| search | dx [um] | particles | fluid | s/step (1 thread) | dt [s] | steps/search "
             "| CPU h/search | wall h on 2 cores | RSS MB |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in res.items():
        lines.append(f"| {name} | {r['dx'] * 1e6:g} | {r['n']} | {r['n_fluid']} | "
                     f"{r['s_per_step']:.3f} | {r['dt']:.2e} | {r['steps_per_search']:.0f} | "
                     f"{r['cpu_h_per_search']:.2f} | {r['wall_h_on_2_cores']:.2f} | {r['rss_mb']:.0f} |")
    with open(sm.output.md, "w") as fh:
        fh.write("# Resolution study of the bridge search: projected cost\n\n"
                 f"Reference: the dx = {base['dx'] * 1e6:g} um search, {n_runs} runs, "
                 f"{steps_ref:.0f} steps in all; steps scale with the time-step ratio.\n\n"
                 + "\n".join(lines) + "\n")
