"""Table 1 of the paper (CSV + Markdown) and its chart (isph.plots.table1)."""
from pathlib import Path

import pandas as pd

from isph import plots
from isph._numba import set_threads
from isph.aggregate import to_markdown

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
t1 = plots.table1(pd.read_csv(sm.input.table))
t1.to_csv(sm.output.csv, index=False, float_format="%.4g")
Path(sm.output.md).write_text(
    f"# Table 1: capillary rise in a 2D slot, θ = 30° ({sm.wildcards.suite})\n\n"
    "Heights in mm above the outer level (the reservoir's far-field level with its outer\n"
    "menisci fitted out where the reservoir spans at least 6 l_c, else the mean reservoir\n"
    "surface: rise.outer_level_method in the study's table): Jurin's law for the meniscus\n"
    "bottom and for the mean column\n"
    "height (meniscus area included), this run's SPH values (sph_mean = the surface's mean\n"
    "height across the slot; sph_area = liquid area / w, high by slot_fill, the column's\n"
    "particles per dx²), and the paper's.\n\n"
    + to_markdown(t1, floatfmt="{:.3g}"))
plots.save(plots.fig_table1(t1), sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.csv}\n")
