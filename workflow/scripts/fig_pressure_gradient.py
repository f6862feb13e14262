"""Pressure-force comparison figure (isph.plots.fig_pressure_gradient)."""
from pathlib import Path

import pandas as pd

from isph import plots

sm = snakemake  # noqa: F821 (injected by Snakemake)
plots.save(plots.fig_pressure_gradient(pd.read_csv(sm.input.table)), sm.output.png,
           sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
