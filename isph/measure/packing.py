"""Particle packing: close pairs, the first sign of SPH's pairing (tensile) instability.

A well-behaved ISPH run keeps every particle about Δx from its nearest neighbour.  Under
negative gauge pressure (a liquid column held up by capillarity, say) particle pairs can
close in: the Wendland kernel's gradient vanishes at r = 0, so the pressure force of a
pair weakens as it closes, and a pair that has merged leaves a hole — voids open in the
liquid, and a merged pair can blow up (observed: capillary rise at the paper's Δx,
w = 0.5 mm; README, issue 3).  ``isph measure packing FILE`` reports per frame the
smallest nearest-neighbour distance of a fluid particle (in Δx) and how many fluid
particles have a neighbour closer than ``CLOSE`` Δx, and of those how many have a wall
or solid particle as that neighbour (liquid pressed into a wall).
"""
import numpy as np

from ..kinds import FLUID

CLOSE = 0.5  # a neighbour nearer than this many Δx counts as a close pair


def nearest_neighbours(x, lengths):
    """(distance, index) of each particle's nearest other particle; axes with
    ``lengths > 0`` are periodic with that length."""
    from scipy.spatial import cKDTree
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or len(x) < 2:
        raise ValueError("nearest_neighbours needs an (n, dim) array with n >= 2")
    lengths = np.asarray(lengths, dtype=np.float64)[: x.shape[1]]
    per = lengths > 0
    box = None
    y = x
    if np.any(per):
        # cKDTree's periodic box covers every axis: a non-periodic one, shifted to
        # [0, span], gets the length 3 span + 1, so that its wrap (≥ 2 span + 1) never
        # brings two particles closer than they are
        span = np.ptp(x, axis=0)
        box = np.where(per, lengths, 3.0 * span + 1.0)
        y = np.where(per, np.mod(x, np.where(per, lengths, 1.0)), x - x.min(axis=0))
    d, i = cKDTree(y, boxsize=box).query(y, k=2)
    return d[:, 1], i[:, 1]


def packing_stats(x, kind, dx, lengths, close=CLOSE):
    """Close-pair statistics of one frame (see the module docstring)."""
    if not (np.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be positive and finite, got {dx!r}")
    d, j = nearest_neighbours(x, lengths)
    fl = kind == FLUID
    dn = d[fl] / dx
    near = dn < close
    return {"min_nn": float(dn.min()), "median_nn": float(np.median(dn)),
            "n_close": int(near.sum()),
            "n_close_wall": int(np.sum(near & (kind[j[fl]] != FLUID))),
            "n_fluid": int(fl.sum())}


def measure_packing(path):
    """Per frame: min / median nearest-neighbour distance of fluid particles [Δx], the
    number of fluid particles with a neighbour closer than CLOSE Δx (and with a wall or
    solid one); the worst frame's values."""
    from .capillary import _load, _periodic_box
    cfg, der, frames = _load(path)
    lengths = _periodic_box(cfg)
    rows = [packing_stats(fr.x, fr.kind, der.dx, lengths) for fr in frames]
    out = {"close_threshold_dx": CLOSE, "t": [float(fr.t) for fr in frames]}
    for k in ("min_nn", "median_nn", "n_close", "n_close_wall"):
        out[k] = [r[k] for r in rows]
    out["min_nn_min"] = min(out["min_nn"])
    out["n_close_max"] = max(out["n_close"])
    out["n_fluid"] = rows[0]["n_fluid"]
    return out
