"""Projected particle count, memory and wall time of the paper-resolution splash run,
from a short run at the paper's resolution and the preview's time-step history."""
import contextlib
import csv
import json
import os

import h5py

from isph import config
from isph.io import read_config, read_meta
from isph.kinds import FLUID
from isph.measure.crown import project_run, run_speed
from isph.run import build

sm = snakemake  # noqa: F821 (injected by Snakemake)
with open(sm.log[0], "w") as log, contextlib.redirect_stderr(log):
    run = json.load(open(sm.input.bench_run))
    meta = read_meta(sm.input.bench_h5)
    with h5py.File(sm.input.bench_h5, "r") as f:
        kind = f["frames"][sorted(f["frames"])[0]]["kind"][()]
    bench = run_speed(run["timings_s"], meta["log"], len(kind), int((kind == FLUID).sum()))
    rcfg = read_config(sm.input.ref_h5)
    rlog = read_meta(sm.input.ref_h5)["log"]
    ref = {"t": rlog["t"], "dt": rlog["dt"], "ppe_iterations": rlog["ppe_iterations"],
           "h": rcfg["numerics"]["dx"] * rcfg["numerics"]["h_ratio"]}
    cfg = config.load(sm.input.scene, dict(sm.params.sets))
    der, setup = build(cfg)
    target = {"particles": len(setup.x), "fluid_particles": int((setup.kind == FLUID).sum()),
              "h": der.h, "t_end": cfg["numerics.t_end"]}
    # the bench job's Snakemake benchmark: peak RSS, and CPU time / wall time (a shared
    # machine gives a job less than its core)
    rss = cpu_per_wall = None
    if os.path.exists(sm.params.bench_rss):
        with open(sm.params.bench_rss) as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))

        def num(k):
            try:
                return float(rows[0][k])
            except (IndexError, KeyError, TypeError, ValueError):
                return None
        rss = num("max_rss")
        cpu, wall = num("cpu_time"), num("s")
        if cpu and wall:
            cpu_per_wall = min(1.0, cpu / wall)
    pr = project_run(bench, ref, target, threads=int(sm.params.threads), rss_bench_mb=rss,
                     cpu_per_wall=cpu_per_wall)
    out = {"bench": bench, "bench_max_rss_mb": rss, "projection": pr,
           "target_config": {"dx": der.dx, "h": der.h, "t_end": target["t_end"],
                             "trough_width": cfg["geometry.trough_width"]},
           "reference": {"h": ref["h"], "steps": len(ref["t"]), "t_end": float(ref["t"][-1])}}
    json.dump(out, open(sm.output.json, "w"), indent=1, allow_nan=False)
    h = 3600.0
    lo, hi = pr["wall_s_threads"]
    with open(sm.output.md, "w") as fh:
        fh.write(
            "# Splash crown at the paper's resolution: projected cost\n\n"
            f"- particles: {pr['particles']:,} ({pr['fluid_particles']:,} fluid)\n"
            f"- bench (paper dx, small trough): {bench['particles']:,} particles, "
            f"{bench['steps']} steps, {bench['particle_steps_per_s']:.3g} particle-steps/s "
            f"({bench['fluid_particle_steps_per_s']:.3g} fluid), 1 thread, "
            f"{bench['neighbours_mean']:.0f} neighbours a fluid particle\n"
            f"- steps to t_end = {target['t_end'] * 1e3:g} ms: {pr['steps']:.0f} "
            f"(preview's Δt history × h ratio)\n"
            f"- time a step, 1 thread: {pr['s_per_step_1thread']:.0f} s "
            f"(PPE share × {pr['ppe_iteration_factor']:.2f} for the impact)\n"
            f"- wall time, 1 thread: {pr['wall_s_1thread'] / h:.0f} h; "
            f"{pr['threads']} threads at {pr['efficiency_range'][1]:.0%}–"
            f"{pr['efficiency_range'][0]:.0%} efficiency: {lo / h:.1f}–{hi / h:.1f} h\n"
            + (f"- the bench job had {cpu_per_wall:.0%} of its core (CPU/wall); on a "
               f"dedicated core: {pr['wall_s_1thread_dedicated'] / h:.0f} h on 1 thread, "
               f"{pr['wall_s_threads_dedicated'][0] / h:.1f}–"
               f"{pr['wall_s_threads_dedicated'][1] / h:.1f} h on {pr['threads']}\n"
               if cpu_per_wall else "")
            + f"- memory: {pr['memory_mb_estimate'] / 1024:.1f} GiB (array estimate)"
            + (f", {pr['memory_mb_from_bench_rss'] / 1024:.1f} GiB (bench peak RSS scaled)"
               if pr["memory_mb_from_bench_rss"] else "")
            + f"; one frame {pr['frame_mb']:.0f} MiB on disk\n")
    print(out, file=log)
