"""Engine-check figure: elliptical drop and hydrostatic tank (isph.plots.fig_engine)."""
from pathlib import Path

import pandas as pd

from isph._numba import set_threads
from isph.aggregate import load_study
from isph.plots import fig_engine, save

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
ell, ell_rec = load_study(sm.input.ell, sm.input.ell_json)
ell_h5 = {Path(p).stem: p for p in sm.input.ell_h5}
hyd = pd.read_csv(sm.input.hyd[0]) if sm.input.hyd else None
hyd_h5 = {Path(p).stem: p for p in sm.input.hyd_h5}
save(fig_engine(ell, ell_rec, ell_h5, hyd, hyd_h5), sm.output.png, sm.output.pdf)
Path(sm.log[0]).write_text(f"{sm.output.png}\n")
