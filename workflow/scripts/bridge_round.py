"""One round of the k-section search -> round{r}.json (bracket, next velocities).

Outcomes so far (this round's runs and every earlier round's) give the bracket [lo, hi]
(isph.measure.bridge.next_round); ``undecided`` runs that reached t_end count as
agglomerated (no rupture seen); ``undecided`` runs that stopped unstable (or on a failed
pressure solve) and ``no_bridge`` runs (the drops fell apart) are left out — an
instability is not an agglomeration.  An outcome decided before an instability stands.  With ``verify: false`` round 0 assumes lo agglomerates
and hi ruptures.  The round is final when hi − lo < tolerance, max_rounds is reached, or the search would
have to go below v_min (above v_max), or when no run is decided (every run ended
``no_bridge`` or unstable: the bracket is then empty).
"""
import json
import math

from bridge_config import vname

from isph.measure.bridge import bracket_of, next_round

sm = snakemake  # noqa: F821
s = sm.params.search
r = int(sm.wildcards.r)
prev = {"results": {}, "assumed": {}, "runs": {}}
if r > 0:
    with open(sm.input.prev[0]) as fh:
        prev = json.load(fh)
results, assumed, runs = dict(prev["results"]), dict(prev["assumed"]), dict(prev["runs"])
if r == 0 and not s["verify"]:
    assumed = {vname(s["bracket"][0]): "agglomerated", vname(s["bracket"][1]): "ruptured"}
velocities = []
for f in sm.input.runs:
    with open(f) as fh:
        d = json.load(fh)
    v = vname(d["approach_velocity"])
    velocities.append(float(v))
    results[v] = d["outcome"]
    runs[v] = {"round": r, "outcome": d["outcome"], "t_rupture": d["t_rupture"],
               "steps": d["steps"], "t_end": d["t_end"], "wall_s": d.get("wall_s"),
               "status": d["status"], "min_gap": d["min_gap"]}
failed = {v for v, rr in runs.items()
          if rr.get("status", "ok") != "ok" and rr["outcome"] == "undecided"}
decided = {float(v): ("agglomerated" if o == "undecided" else o)
           for v, o in {**assumed, **results}.items()
           if o in ("agglomerated", "ruptured", "undecided") and v not in failed}
if decided:
    nxt, lo, hi, converged = next_round(decided, int(s["k"]), float(s["tolerance"]),
                                        v_min=float(s["v_min"]), v_max=float(s["v_max"]))
else:
    # no run decided (every run no_bridge / unstable): the search ends here, reported
    # with an empty bracket, and the pipeline goes on
    nxt, lo, hi, converged = [], math.nan, math.nan, False
nxt = [round(v, 4) for v in nxt if vname(v) not in results]
final = converged or r + 1 >= int(s["max_rounds"]) or not nxt
out = {"round": r, "velocities": velocities, "results": results, "assumed": assumed,
       "runs": runs, "lo": lo if math.isfinite(lo) else None,
       "hi": hi if math.isfinite(hi) else None,
       "width": hi - lo if math.isfinite(hi - lo) else None, "converged": converged,
       "monotone": bracket_of(decided)[2], "final": final, "next": [] if final else nxt}
with open(sm.output.json, "w") as fh:
    json.dump(out, fh, indent=1)
with open(sm.log[0], "w") as log:
    print(f"round {r}: ran {velocities}; bracket [{lo}, {hi}]; "
          f"{'final' if final else f'next {nxt}'}", file=log)
