"""Measure one run: metrics and diagnostics -> one JSON (isph.aggregate.measure_run)."""
import contextlib
import json

from isph._numba import set_threads
from isph.aggregate import measure_run

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
with open(sm.log[0], "w") as log, contextlib.redirect_stderr(log):
    rec = measure_run(sm.input.h5, metrics=sm.params.metrics,
                      diagnostics=sm.params.diagnostics)
    with open(sm.output.json, "w") as fh:
        json.dump(rec, fh, indent=1, sort_keys=True, allow_nan=False)
    print(f"{sm.input.h5}: status {rec['status']['status']}", file=log)
