"""One-row table of a splash run: particles, speed by phase, exponent, fingers."""
import contextlib
import json

import h5py
import pandas as pd

from isph.io import read_meta
from isph.kinds import FLUID
from isph.measure.crown import run_speed

sm = snakemake  # noqa: F821 (injected by Snakemake)
with open(sm.log[0], "w") as log, contextlib.redirect_stderr(log):
    res = json.load(open(sm.input.crown))
    run = json.load(open(sm.input.run))
    meta = read_meta(sm.input.h5)
    with h5py.File(sm.input.h5, "r") as f:
        kind = f["frames"][sorted(f["frames"])[0]]["kind"][()]
    sp = run_speed(run["timings_s"], meta["log"], len(kind), int((kind == FLUID).sum()))
    fit = res["fit"] or {}
    fl = res["fingers_last"] or {}
    row = {"variant": sm.wildcards.variant, "status": res["status"], "dx_m": res["dx"],
           "trough_width_m": res["trough_width"], "particles": sp["particles"],
           "fluid_particles": sp["fluid_particles"], "steps": sp["steps"],
           "t_end_s": run["t"], "t_hat_end": res["series"]["t_hat"][-1],
           "wall_s": round(sp["wall_s"], 1),
           "particle_steps_per_s": round(sp["particle_steps_per_s"]),
           "fluid_particle_steps_per_s": round(sp["fluid_particle_steps_per_s"]),
           "ppe_iterations_mean": round(sp["ppe_iterations_mean"], 1),
           "neighbours_mean": round(sp["neighbours_mean"], 1),
           "max_speed_m_s": round(sp["max_speed"], 3),
           **{f"frac_{k}": round(v, 3) for k, v in sp["phase_fraction"].items()},
           "exponent": fit.get("exponent"), "exponent_stderr": fit.get("exponent_stderr"),
           "exponent_ci95": fit.get("exponent_ci95"),
           "exponent_windows": fit.get("exponent_windows"), "fit_on": fit.get("fit_on"),
           "exponent_t0_zero": fit.get("exponent_t0_zero"),
           "exponent_t0_double": fit.get("exponent_t0_double"),
           "exponent_r_out": fit.get("exponent_r_out"),
           "exponent_r_in": fit.get("exponent_r_in"),
           "prefactor_k": fit.get("prefactor"), "fit_points": fit.get("n_points"),
           "fit_t_hat_range": fit.get("t_hat_range"), "fit_error": res["fit_error"],
           "fingers_mode": fl.get("mode"), "fingers_crests": fl.get("crests"),
           "fingers_rel_amplitude": fl.get("relative_amplitude"),
           "fingers_next_modes": fl.get("modes"), "fingers_t_hat": fl.get("t_hat")}
    df = pd.DataFrame([row])
    df.to_csv(sm.output.csv, index=False)
    with open(sm.output.md, "w") as fh:
        fh.write(f"# Splash crown, variant {sm.wildcards.variant}\n\n| quantity | value |\n"
                 "|---|---|\n")
        for k, v in row.items():
            fh.write(f"| {k} | {v} |\n")
    print(row, file=log)
