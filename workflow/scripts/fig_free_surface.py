"""Heuristic free surface vs Nair-Tomar, side by side (isph.plots.fig_free_surface)."""
from pathlib import Path

import pandas as pd

from isph import plots
from isph._numba import set_threads

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
fig = plots.fig_free_surface(pd.read_csv(sm.input.ell), {Path(p).stem: p for p in sm.input.ell_h5},
                             pd.read_csv(sm.input.drop), {Path(p).stem: p for p in sm.input.drop_h5})
plots.save(fig, sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
