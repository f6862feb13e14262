"""Bridge metrics of one run -> v{v}.bridge.json (isph.measure.bridge.measure_bridge),
with the run's status and phase timings (isph run JSON) attached."""
import contextlib
import json
import os

from isph.measure.bridge import measure_bridge

sm = snakemake  # noqa: F821 (injected by Snakemake)
with open(sm.log[0], "w") as log, contextlib.redirect_stderr(log):
    res = measure_bridge(sm.input.h5)
    with open(sm.input.run) as fh:
        text = fh.read().strip().splitlines()
    res["run"] = json.loads(text[-1]) if text else {}
    res["wall_s"] = float(sum(res["run"].get("timings_s", {}).values()))
    with open(sm.output.json, "w") as fh:
        json.dump(res, fh, allow_nan=True)
    xdmf = sm.input.h5[:-3] + ".xdmf"
    if not sm.config.get("bridge", {}).get("keep_runs", False) and os.path.exists(xdmf):
        os.remove(xdmf)        # the .h5 it points into is a temp() output, deleted next
    print(f"{sm.input.h5}: v = {res['approach_velocity']} m/s, {res['outcome']}, "
          f"t_rupture {res['t_rupture']}, {res['steps']} steps, {res['wall_s']:.0f} s", file=log)
