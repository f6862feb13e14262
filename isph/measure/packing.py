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


def nearest_neighbours(x, lo, lengths):
    """(distance, index) of each particle's nearest other particle; axes with
    ``lengths > 0`` are periodic with that length (positions wrapped from ``lo``)."""
    from scipy.spatial import cKDTree
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or len(x) < 2:
        raise ValueError("nearest_neighbours needs an (n, dim) array with n >= 2")
    lengths = np.asarray(lengths, dtype=np.float64)[: x.shape[1]]
    lo = np.asarray(lo, dtype=np.float64)[: x.shape[1]]
    per = lengths > 0
    y = x - lo
    box = None
    if np.any(per):
        # cKDTree's periodic box needs every axis: a non-periodic one gets a length far
        # beyond the points' extent, so that its wrap never brings two particles closer
        span = np.ptp(y, axis=0) + 1.0
        big = 4.0 * (np.abs(y).max(axis=0) + span)
        box = np.where(per, lengths, big)
        y = np.where(per, np.mod(y, np.where(per, lengths, 1.0)), y + 0.5 * big)
    tree = cKDTree(y, boxsize=box)
    d, i = tree.query(y, k=2)
    return d[:, 1], i[:, 1]


def packing_stats(x, kind, dx, lo, lengths, close=CLOSE):
    """Close-pair statistics of one frame (see the module docstring)."""
    if not (np.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be positive and finite, got {dx!r}")
    d, j = nearest_neighbours(x, lo, lengths)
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
    from .capillary import _load
    from ..run import build
    cfg, der, frames = _load(path)
    _, setup = build(cfg)
    lo, lengths = setup.box.lo, setup.box.lengths
    rows = [packing_stats(fr.x, fr.kind, der.dx, lo, lengths) for fr in frames]
    out = {"close_threshold_dx": CLOSE, "t": [float(fr.t) for fr in frames]}
    for k in ("min_nn", "median_nn", "n_close", "n_close_wall"):
        out[k] = [r[k] for r in rows]
    out["min_nn_min"] = min(out["min_nn"])
    out["n_close_max"] = max(out["n_close"])
    out["n_fluid"] = rows[0]["n_fluid"]
    return out
