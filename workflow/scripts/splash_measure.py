"""Crown metrics of one splash run -> crown.json (isph.measure.crown.measure_crown)."""
import contextlib
import json

from isph.measure.crown import measure_crown

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params.measure
with open(sm.log[0], "w") as log, contextlib.redirect_stderr(log):
    res = measure_crown(sm.input.h5, plane_angle=float(p["plane_angle"]),
                        base_height=float(p["base_height"]),
                        tracked_radii=tuple(p["tracked_radii"]))
    with open(sm.output.json, "w") as fh:
        json.dump(res, fh, indent=1, allow_nan=False)
    fit = res["fit"] or {}
    print(f"{sm.input.h5}: status {res['status']}, exponent {fit.get('exponent')} "
          f"± {fit.get('exponent_stderr')}, fingers {(res['fingers_last'] or {}).get('mode')}",
          file=log)
