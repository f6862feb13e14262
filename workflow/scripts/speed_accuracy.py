"""Speed vs accuracy of every study: charts (isph.plots.fig_speed_accuracy) and the
table of the cheapest setting meeting each target (isph.aggregate.speed_summary)."""
from pathlib import Path

import pandas as pd

from isph import plots
from isph._numba import set_threads
from isph.aggregate import speed_summary, to_markdown

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
tables = {s: pd.read_csv(p) for s, p in zip(sm.params.studies, sm.input.tables)}
for (study, df), png, pdf in zip(tables.items(), sm.output.png, sm.output.pdf):
    plots.save(plots.fig_speed_accuracy(df, study, sm.params.targets[study]), png, pdf)
summary = speed_summary(tables, sm.params.targets)
summary.to_csv(sm.output.csv, index=False, float_format="%.6g")
Path(sm.output.md).write_text(
    f"# Speed vs accuracy ({sm.wildcards.suite}): cheapest setting meeting each target\n\n"
    + to_markdown(summary))
Path(sm.log[0]).write_text(f"{len(summary)} studies\n")
