"""Resolution study: v_c (bracket mid-point) at three or more dx, Richardson
extrapolation to dx -> 0 from the three finest (isph.measure.bridge.richardson), table +
figure of all."""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from isph.measure.bridge import richardson, richardson_interval  # noqa: E402

sm = snakemake  # noqa: F821
rows = []
for f in sm.input.brackets:
    with open(f) as fh:
        rows.append(json.load(fh))
tab = pd.DataFrame(rows).sort_values("dx", ascending=False)
fine = tab.tail(3)  # the three finest (bridge_config requires at least three searches)
v0, p = richardson(fine["dx"].values, fine["v_c"].values)
# error bar: the limit over every combination of bracket ends / mid-points
v0_lo, v0_hi, p_lo, p_hi = richardson_interval(fine["dx"].values, fine["lo"].values,
                                               fine["hi"].values)
refs = sm.params.references
res = {"dx": tab["dx"].tolist(), "v_c": tab["v_c"].tolist(), "lo": tab["lo"].tolist(),
       "hi": tab["hi"].tolist(), "v_c_extrapolated": v0, "order": p,
       "v_c_extrapolated_lo": v0_lo, "v_c_extrapolated_hi": v0_hi, "order_lo": p_lo,
       "order_hi": p_hi, **refs}
tab.assign(v_c_extrapolated=v0, order=p, v_c_extrapolated_lo=v0_lo,
           v_c_extrapolated_hi=v0_hi, order_lo=p_lo, order_hi=p_hi).to_csv(sm.output.csv,
                                                                            index=False)
with open(sm.output.json, "w") as fh:
    json.dump(res, fh, indent=1)
fig, ax = plt.subplots(figsize=(5, 3.6))
dx = tab["dx"].values * 1e6
ax.errorbar(dx, tab["v_c"], yerr=[tab["v_c"] - tab["lo"], tab["hi"] - tab["v_c"]], fmt="o",
            capsize=3, label="search bracket")
if np.isfinite(v0):
    yerr = ([[v0 - v0_lo], [v0_hi - v0]] if np.isfinite(v0_lo) else None)
    ax.errorbar([0], [v0], yerr=yerr, fmt="k*", ms=10, capsize=3,
                label=f"Richardson {v0:.2f} m/s [{v0_lo:.2f}, {v0_hi:.2f}] (p = {p:.2f})")
else:
    ax.set_title("no Richardson limit: v_c does not converge monotonically over the three "
                 "finest dx", fontsize=8)
for name, v, ls in (("paper", refs["paper"], "-"), ("Kan et al.", refs["kan2015"], "--"),
                    ("Ennis (paper)", refs["ennis_paper"], ":")):
    ax.axhline(v, color="0.4", ls=ls, lw=1, label=f"{name} {v} m/s")
ax.set_xlabel("particle spacing dx [um]")
ax.set_ylabel("critical velocity [m/s]")
ax.set_xlim(left=-0.05)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(sm.output.png, dpi=130)
fig.savefig(sm.output.pdf)
with open(sm.log[0], "w") as log:
    print(json.dumps(res), file=log)
