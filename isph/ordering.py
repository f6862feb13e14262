r"""Particle order for memory locality (``numerics.reorder``).

Every pair loop gathers the positions, velocities and pressures of a row's neighbours;
when neighbours in space are neighbours in memory those gathers hit the cache.  Scenes
start in lattice order, which is local, but flow mixes particles, and a mixed order
makes every gather a cache miss (``benchmarks/reorder.py`` measures a shuffled drop and
the last frames of runs against the sorted order; results/bench/README.md).

:func:`locality_order` sorts the fluid particles along a Z-order (Morton) curve through
cells of edge h, ties (particles of one cell) by their id.  The key depends only on the
positions and the ids, so a run resumed from a frame re-sorts its particles exactly as
the uninterrupted run did at that frame, and continues bit for bit.  The integrator
applies it at every output frame (``Simulation._reorder``); frames are written in id
order whatever the particles' order in memory, so files do not change.

Only fluid rows move: walls and rigid-body particles stay where the scene put them
(their indices are held by :mod:`isph.rigid`), and fluid stays first.
"""
from __future__ import annotations

import numpy as np

_BITS = {2: 31, 3: 21}  # bits per axis of the Morton key (int64)


def morton_keys(x, edge):
    """Z-order key (int64) of the cell of edge ``edge`` [m] holding each point of x (n, d);
    cells are counted from the points' own lower corner."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] not in _BITS:
        raise ValueError("x must be (n, 2) or (n, 3)")
    if not (np.isfinite(edge) and edge > 0):
        raise ValueError(f"edge must be a finite length > 0, got {edge!r}")
    d = x.shape[1]
    bits = _BITS[d]
    if len(x) == 0:
        return np.zeros(0, dtype=np.int64)
    if not np.all(np.isfinite(x)):
        raise ValueError("non-finite position")
    q = np.floor((x - x.min(axis=0)) / edge).astype(np.int64)
    if q.max() >= 1 << bits:
        raise ValueError(f"domain spans more than 2^{bits} cells of edge {edge:g} m")
    key = np.zeros(len(x), dtype=np.int64)
    for b in range(int(q.max()).bit_length()):
        for k in range(d):
            key |= ((q[:, k] >> b) & 1) << (d * b + k)
    return key


def locality_order(x, edge, ids):
    """Permutation of the rows of x (n, d) along the Morton curve of cells of edge ``edge``
    [m], rows of one cell by ``ids`` (n,) (unique integers: the order is then unique)."""
    ids = np.asarray(ids)
    if ids.shape != (len(x),):
        raise ValueError("ids must be (n,)")
    return np.lexsort((ids, morton_keys(x, edge)))
