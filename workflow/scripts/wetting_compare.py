"""Regenerated wetting table and its comparison with the shipped one (wetting.smk)."""
import math
import sys
from pathlib import Path

from isph import wetting as wet

sm = snakemake  # noqa: F821  (injected by Snakemake)


def fmt(v):
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.1f}"


with open(sm.log[0], "w") as log:
    sys.stderr = log
    shipped = {wet.row_key(r): r for r in wet.read_table()}
    rows = [r for path in sm.input for r in wet.read_table(path)]
    Path(sm.output.table).unlink(missing_ok=True)
    wet.write_rows(rows, sm.output.table)
    lines = ["# Wetting calibration: regenerated vs shipped (isph/data/wetting_calibration.csv)",
             "", "Macroscopic angle [deg] of the relaxed sessile drop, late mean (cap fit; with "
             "gravity, Bo > 0, the Young–Laplace profile fit).", "",
             "| dim | h/Δx | pressure gradient | wall | α | s_ls/s_ll | R₀/Δx | Bo | status | "
             "shipped | now | difference |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=wet.row_key):
        old = shipped.get(wet.row_key(r), {})
        a0, a1 = old.get("angle_capfit"), r.get("angle_capfit")
        diff = a1 - a0 if a0 is not None and a1 is not None else None
        lines.append(f"| {r['dim']} | {r['h_ratio']:g} | {r['pressure_gradient']} | "
                     f"{r['wall_pressure']} | {r['density_relaxation']:g} | {r['ratio']:g} | "
                     f"{r['radius_dx']} | {r['bond']:g} | "
                     f"{r['status']} | {fmt(a0)} | {fmt(a1)} | "
                     f"{'—' if diff is None else f'{diff:+.1f}'} |")
    Path(sm.output.md).write_text("\n".join(lines) + "\n")
