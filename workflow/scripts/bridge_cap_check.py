"""The wall cap against a full shell: the same run (one velocity, coarse dx) with the
scene's cap and with cap_half_angle_deg = 180; outcome, rupture time, gap and velocity at
the end, particle counts and wall time side by side."""
import json
import os
import time

import pandas as pd

from isph import config
from isph.measure.bridge import measure_bridge
from isph.run import run

sm = snakemake  # noqa: F821
c = sm.params.check
rows = []
with open(sm.log[0], "w") as log:
    for ang in c["cap_half_angle_deg"]:
        sets = {**sm.params.sets, "numerics.dx": c["dx"], "initial.approach_velocity": c["velocity"],
                "geometry.cap_half_angle_deg": float(ang), "output.progress": False}
        cfg0 = config.load(sm.input.scene, sets)
        te = sm.params.t_end
        sets["numerics.t_end"] = float(f"{cfg0['initial.settle_time'] + te['base'] + te['distance'] / c['velocity']:.4g}")
        cfg = config.load(sm.input.scene, sets)
        h5 = sm.output.json.replace(".json", f"_cap{ang:g}.h5")
        t0 = time.perf_counter()
        status, msg, sim = run(cfg, out=h5, progress=False)
        wall = time.perf_counter() - t0
        d = measure_bridge(h5)
        for ext in (".h5", ".xdmf"):              # ~100 MB each; the numbers are kept below
            if os.path.exists(h5[:-3] + ext):
                os.remove(h5[:-3] + ext)
        s = d["series"]
        rows.append({"cap_half_angle_deg": ang, "status": status, "outcome": d["outcome"],
                     "t_rupture": d["t_rupture"], "t_outcome": d["t_outcome"],
                     "min_gap": d["min_gap"], "u_end": s["u"][-1] if s["u"] else None,
                     "u_after_bounce_max": max(s["u"]) if s["u"] else None,
                     "n_fluid": d["particles"]["fluid"], "n_solid": d["particles"]["solid"],
                     "steps": d["steps"], "wall_s": wall,
                     "s_per_step": wall / max(1, d["steps"]), "cap_ok": d["cap_ok"],
                     "cap_reach_deg": max(d["cap_reach_deg"])})
        print(json.dumps(rows[-1]), msg, file=log, flush=True)
pd.DataFrame(rows).to_csv(sm.output.csv, index=False)
a, b = rows[0], rows[-1]
with open(sm.output.json, "w") as fh:
    json.dump({"rows": rows, "same_outcome": a["outcome"] == b["outcome"],
               "t_rupture_diff": (a["t_rupture"] - b["t_rupture"]) if a["t_rupture"] == a["t_rupture"] else None,
               "cost_ratio_full_over_cap": b["wall_s"] / a["wall_s"],
               "solid_ratio_full_over_cap": b["n_solid"] / a["n_solid"]}, fh, indent=1)
