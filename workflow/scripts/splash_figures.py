"""Figs. 11-14 of a splash run: snapshots, cross-sections, crown evolution, trajectories."""
import contextlib
import json

import numpy as np

from isph.io import read_config, read_frames
from isph.measure import crown

sm = snakemake  # noqa: F821 (injected by Snakemake)
with open(sm.log[0], "w") as log, contextlib.redirect_stderr(log):
    res = json.load(open(sm.input.crown))
    geo = crown.scene_geometry(read_config(sm.input.h5))
    n = len(res["series"]["t"])
    k = min(int(sm.params.frames), max(n - 1, 1))
    pick = set(np.unique(np.linspace(1 if n > 1 else 0, n - 1, k).round().astype(int)).tolist())
    frames = [fr for i, fr in enumerate(read_frames(sm.input.h5)) if i in pick]
    crown.plot_snapshots(frames, geo, sm.output.snapshots)
    crown.plot_profiles(frames, geo, sm.output.profiles, plane_angle=sm.params.plane_angle)
    crown.plot_evolution(res, sm.output.evolution)
    crown.plot_trajectories(res, sm.output.trajectories)
    print(f"figures of frames {sorted(pick)} of {n}", file=log)
