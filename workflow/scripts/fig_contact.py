"""Figs. 7 and 8 of the paper from the sessile-drop study (isph.plots)."""
from pathlib import Path

from isph import plots
from isph._numba import set_threads
from isph.aggregate import load_study

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
df, records = load_study(sm.input.table, sm.input.records)
if sm.wildcards.figure == "fig7_profiles":
    fig = plots.fig7_profiles(df, records, {Path(p).stem: p for p in sm.input.h5})
else:
    fig = plots.fig8_angle_time(df, records)
plots.save(fig, sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
