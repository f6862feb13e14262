"""Static-drop figure: Δp against Young-Laplace (isph.plots.fig_laplace)."""
from pathlib import Path

from isph import plots
from isph._numba import set_threads
from isph.aggregate import load_study

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
df, records = load_study(sm.input.table, sm.input.records)
plots.save(plots.fig_laplace(df, records), sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
