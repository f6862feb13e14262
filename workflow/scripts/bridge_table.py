"""Tables of one search: runs.csv (every run), rounds.csv (the bracket after each round),
bracket.csv/.json (final bracket against the paper, Kan et al. 2015 and Ennis Eq. 30)."""
import json
import math
from pathlib import Path

import pandas as pd

from isph import config as _config
from isph.scenes.liquid_bridge import ennis_critical_velocity, layout
from isph.setup import derive

sm = snakemake  # noqa: F821
s, refs = sm.params.search, sm.params.references
rounds = []
for f in sm.input.rounds:
    with open(f) as fh:
        rounds.append(json.load(fh))
round_of = {}
for rd in rounds:
    for v in rd["velocities"]:
        round_of.setdefault(f"{v:.4f}", rd["round"])
def bench(v):
    """Wall and CPU seconds of the run job from its Snakemake benchmark file, if any."""
    p = Path(f"results/benchmarks/bridge/{sm.wildcards.search}/v{v}.run.tsv")
    if not p.exists():
        return {}
    b = pd.read_csv(p, sep="\t").iloc[-1]
    return {"job_wall_s": float(b["s"]), "job_cpu_s": float(b.get("cpu_time", float("nan"))),
            "job_max_rss_mb": float(b["max_rss"])}


rows = []
for f in sm.input.runs:
    with open(f) as fh:
        d = json.load(fh)
    v = f"{d['approach_velocity']:.4f}"
    rows.append({"velocity": d["approach_velocity"], "round": round_of.get(v, "showcase"),
                 "outcome": d["outcome"], "status": d["status"], "t_rupture": d["t_rupture"],
                 "rupture_mode": d.get("rupture_mode"),
                 "free_fraction_at_rupture": d.get("free_fraction_at_rupture"),
                 "contact_at_launch": d.get("contact_at_launch"),
                 "contact_min": d.get("contact_min"),
                 "wall_standoff_launch": d.get("wall_standoff_launch"),
                 "t_bridge": d["t_bridge"], "t_separate": d["t_separate"],
                 "min_gap": d["min_gap"], "t_end": d["t_end"], "steps": d["steps"],
                 "dt_mean": d.get("dt_mean"), "wall_s": d.get("wall_s"),
                 "n_fluid": d["particles"]["fluid"], "n_solid": d["particles"]["solid"],
                 "n_solid_full_shell": d["particles"]["solid_full_shell"],
                 "cap_ok": d["cap_ok"], "outcome_consistent": d["outcome_consistent"],
                 **bench(v),
                 **{f"t_{k}": v for k, v in d.get("run", {}).get("timings_s", {}).items()}})
runs = pd.DataFrame(rows).sort_values("velocity")
runs.to_csv(sm.output.runs, index=False)
rtab = pd.DataFrame([{"round": rd["round"], "velocities": " ".join(f"{v:g}" for v in rd["velocities"]),
                      "lo": rd["lo"], "hi": rd["hi"], "width": rd["width"],
                      "converged": rd["converged"], "monotone": rd["monotone"]} for rd in rounds])
rtab.to_csv(sm.output.rounds, index=False)

cfg = _config.load(sm.params.scene, dict(sm.params.sets))
der = derive(cfg)
L = layout(cfg.values, der.h, der.dx)
from isph.rigid import solid_sphere  # noqa: E402
M, _ = solid_sphere(L["R"], cfg["solid.density"], 3)
ya = cfg["geometry.asperity_height"]
ennis = ennis_critical_velocity(der.mu, L["R"], M, cfg["solid.restitution"], L["H"], ya)
last = rounds[-1]
lo, hi = last["lo"], last["hi"]
fin = lo is not None and hi is not None
out = {"search": sm.wildcards.search, "dx": s["dx"], "lo": lo, "hi": hi,
       "v_c": 0.5 * (lo + hi) if fin else None, "width": last["width"],
       "tolerance": s["tolerance"], "converged": last["converged"], "monotone": last["monotone"],
       "rounds": len(rounds), "runs": int(len(runs)),
       "wall_s_total": float(runs["wall_s"].sum()),
       "cpu_s_total": float(runs["job_cpu_s"].sum()) if "job_cpu_s" in runs else None,
       "wall_s_search": float(runs[runs["round"] != "showcase"]["wall_s"].sum()),
       "contact_angle_deg": cfg["wall.contact_angle_deg"],
       "paper": refs["paper"], "kan2015": refs["kan2015"], "ennis_paper": refs["ennis_paper"],
       "ennis_here": ennis, "ennis_y": L["H"], "ennis_y_a": ya,
       "ennis_ln_y_over_ya": math.log(L["H"] / ya), "sphere_mass": M}
with open(sm.output.json, "w") as fh:
    json.dump(out, fh, indent=1)
pd.DataFrame([out]).to_csv(sm.output.bracket, index=False)
with open(sm.log[0], "w") as log:
    print(json.dumps(out), file=log)
