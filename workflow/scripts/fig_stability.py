"""Stability map: h/dx x dt safety factor, classes from status and diagnostics."""
from pathlib import Path

import pandas as pd

from isph import plots
from isph._numba import set_threads

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
plots.save(plots.fig_stability(pd.read_csv(sm.input.table)), sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
