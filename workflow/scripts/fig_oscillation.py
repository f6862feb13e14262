"""Figs. 2-5 of the paper from the oscillating-drop studies (isph.plots.fig2...fig5) and
the period convergence (isph.plots.fig_period_convergence) and the decay of the mode-2
signal (isph.plots.fig_drop_decay) of drop_3d and drop_convergence;
each figure function gets (table, records) of each of its studies, in order."""
from pathlib import Path

from isph import plots
from isph._numba import set_threads
from isph.aggregate import load_study

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
FIGURES = {"fig2_radii": plots.fig2_radii, "fig3_sigma": plots.fig3_sigma,
           "fig4_resolution": plots.fig4_resolution, "fig5_fluctuation": plots.fig5_fluctuation,
           "drop3d_convergence": plots.fig_period_convergence,
           "drop2d_convergence": plots.fig_period_convergence,
           "drop3d_decay": plots.fig_drop_decay, "drop2d_decay": plots.fig_drop_decay}
studies = [load_study(t, [r for r in sm.input.records if f"/{Path(t).stem}/" in r])
           for t in sm.input.tables]
args = [x for table_and_records in studies for x in table_and_records]
plots.save(FIGURES[sm.wildcards.figure](*args), sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
