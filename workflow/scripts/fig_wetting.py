"""Wetting-calibration figure (isph.plots.fig_wetting)."""
from pathlib import Path

import pandas as pd

from isph import plots, wetting

sm = snakemake  # noqa: F821 (injected by Snakemake)
fig = plots.fig_wetting(pd.read_csv(sm.input.table), wetting.read_table(sm.input.calibration))
plots.save(fig, sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
