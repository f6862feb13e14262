"""Tidy table of one study's suite: one row per run (isph.aggregate.tidy_table)."""
import json
from pathlib import Path

from isph._numba import set_threads
from isph.aggregate import read_benchmark, tidy_table, to_markdown

sm = snakemake  # noqa: F821 (injected by Snakemake)
set_threads(sm.threads)
study, suite = sm.wildcards.study, sm.wildcards.suite
runs = sm.params.runs
records = {r: json.loads(Path(p).read_text()) for r, p in zip(runs, sm.input.measures)}
bench = {r: read_benchmark(p) for r, p in zip(runs, sm.input.benchmarks)}
df = tidy_table(study, suite, runs, records, bench, columns=sm.params.columns,
                stability_tol=sm.params.stability_tol)
df.to_csv(sm.output.csv, index=False, float_format="%.6g")
head = [c for c in df.columns if c in ("run", "case", "resolution") or
        (c in runs[next(iter(runs))]["set"] and df[c].nunique() > 1)]
cols = head + ["measured", "reference", "error", "wall_s", "steps", "status", "class"]
Path(sm.output.md).write_text(f"# {study} ({suite})\n\n" + to_markdown(df, cols))
Path(sm.log[0]).write_text(f"{len(df)} runs -> {sm.output.csv}\n")
