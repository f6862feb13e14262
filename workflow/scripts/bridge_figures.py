"""Figures of one search: the k-section history against the references, and for a
sub-critical and a super-critical run Fig. 15 (snapshots), Fig. 16 (pressure on the
axial section just before rupture) and Fig. 17 (relative velocity and gap vs time)."""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

sm = snakemake  # noqa: F821
out = dict(zip([f"{f}.{e}" for f in ("search", "fig15", "fig16", "fig17") for e in ("png", "pdf")],
               sm.output))
with open(sm.input.bracket) as fh:
    br = json.load(fh)
runs = []
for f in sm.input.runs:
    with open(f) as fh:
        runs.append(json.load(fh))
runs.sort(key=lambda d: d["approach_velocity"])
refs = sm.params.references
col = {"agglomerated": "tab:blue", "ruptured": "tab:red", "undecided": "0.5"}
mark = {"agglomerated": "o", "ruptured": "x", "undecided": "s"}


def save(fig, name):
    fig.savefig(out[f"{name}.png"], dpi=130)
    fig.savefig(out[f"{name}.pdf"])
    plt.close(fig)


# --- search history
fig, ax = plt.subplots(figsize=(6.4, 4.2))
tab = pd.read_csv(sm.input.bracket.replace("bracket.json", "runs.csv"))
rtab = pd.read_csv(sm.input.bracket.replace("bracket.json", "rounds.csv"))
for _, r in tab.iterrows():
    x = -0.7 if r["round"] == "showcase" else float(r["round"])
    ax.scatter([x], [r["velocity"]], c=col.get(r["outcome"], "k"), marker=mark.get(r["outcome"], "."),
               s=50, zorder=3)
for _, r in rtab.iterrows():
    if np.isfinite(r["lo"]) and np.isfinite(r["hi"]):
        ax.plot([r["round"] + 0.25] * 2, [r["lo"], r["hi"]], color="k", lw=3, alpha=0.4)
for name, v, ls in (("paper 1.1", refs["paper"], "-"), ("Kan et al. 2015: 2.6", refs["kan2015"], "--"),
                    ("Ennis Eq. 30 (paper): 0.16", refs["ennis_paper"], ":"),
                    (f"Ennis Eq. 30 here: {br['ennis_here']:.2f}", br["ennis_here"], "-.")):
    ax.axhline(v, color="0.3", ls=ls, lw=1, label=name)
ax.set_yscale("log")
ax.set_xlabel("round (showcase runs at -0.7)")
ax.set_xticks(range(len(rtab)))
ax.set_ylabel("approach velocity [m/s]")
ax.set_title(f"v_c in [{br['lo']}, {br['hi']}] m/s  (dx = {br['dx'] * 1e6:g} um)", fontsize=9)
ax.scatter([], [], c=col["agglomerated"], marker="o", label="agglomerated")
ax.scatter([], [], c=col["ruptured"], marker="x", label="ruptured")
ax.legend(fontsize=7, loc="center right")
fig.tight_layout()
save(fig, "search")

agg = [d for d in runs if d["outcome"] == "agglomerated"]
rup = [d for d in runs if d["outcome"] == "ruptured"]
pick = []
if agg:
    pick.append(agg[-1])                       # the fastest agglomeration
if rup:
    pick.append(rup[-1])                       # the fastest rupture (showcase 5 m/s)

# --- Fig. 17
fig, axes = plt.subplots(1, max(1, len(pick)), figsize=(5.2 * max(1, len(pick)), 3.6),
                         squeeze=False)
for ax, d in zip(axes[0], pick):
    s = d["series"]
    t = np.array(s["t"]) * 1e6
    R = d["geometry"]["R"]
    ax.plot(t, s["u"], color="tab:blue")
    ax.set_xlabel("t [us]")
    ax.set_ylabel("relative velocity [m/s]", color="tab:blue")
    a2 = ax.twinx()
    a2.plot(t, (np.array(s["d"]) - 2 * R) * 1e6, color="tab:red")
    a2.set_ylabel("surface gap d - 2R [um]", color="tab:red")
    if np.isfinite(d["t_rupture"] or np.nan):
        ax.axvline(d["t_rupture"] * 1e6, color="k", ls=":", lw=1)
    ax.set_title(f"v = {d['approach_velocity']:g} m/s: {d['outcome']}", fontsize=9)
if not pick:
    axes[0][0].text(0.5, 0.5, "no decided run", ha="center")
fig.tight_layout()
save(fig, "fig17")

# --- Fig. 15
ncol = max([len(d["snapshots"]) for d in pick] + [1])
fig, axes = plt.subplots(max(1, len(pick)), ncol, figsize=(2.2 * ncol, 2.4 * max(1, len(pick))),
                         squeeze=False)
for i, d in enumerate(pick):
    dx = d["dx"]
    R = d["geometry"]["R"]
    for j in range(ncol):
        ax = axes[i][j]
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        if j >= len(d["snapshots"]):
            ax.axis("off")
            continue
        sn = d["snapshots"][j]
        x = np.array(sn["x"]) * dx * 1e6
        c = np.array(sn["centres"]) * 1e6
        if len(x):
            ax.scatter(x[:, 0], x[:, 2], s=2, c="tab:blue")
        for cc in c:
            ax.add_patch(plt.Circle((cc[0], cc[2]), R * 1e6, color="0.7"))
        mid = c.mean(0)
        ax.set_xlim(mid[0] - 40, mid[0] + 40)
        ax.set_ylim(-25, 25)
        ax.set_title(f"{sn['t'] * 1e6:.1f} us", fontsize=7)
    axes[i][0].set_ylabel(f"{d['approach_velocity']:g} m/s", fontsize=8)
fig.tight_layout()
save(fig, "fig15")

# --- Fig. 16
fig, ax = plt.subplots(figsize=(5.0, 3.4))
d = next((d for d in reversed(rup) if d.get("pressure_before_rupture")), None)
if d is not None:
    pb = d["pressure_before_rupture"]
    sec = pb["axial_section"]
    sc = ax.scatter(np.array(sec["s"]) * 1e6, np.array(sec["z"]) * 1e6, c=sec["p"], s=25,
                    cmap="viridis")
    fig.colorbar(sc, ax=ax, label="p [Pa]")
    ax.set_aspect("equal")
    ax.set_xlabel("axial position from mid-plane [um]")
    ax.set_ylabel("z [um]")
    ax.set_title(f"v = {d['approach_velocity']:g} m/s, t = {pb['t'] * 1e6:.1f} us: "
                 f"mid {pb['p_mid_mean']:.0f} Pa, ends {pb['p_ends_mean']:.0f} Pa", fontsize=8)
else:
    ax.text(0.5, 0.5, "no ruptured run", ha="center", transform=ax.transAxes)
fig.tight_layout()
save(fig, "fig16")
