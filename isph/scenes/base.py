"""What every scene builder returns, and lattice helpers shared by the scenes."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kinds import FLUID
from ..neighbors import Box


@dataclass
class Setup:
    """Initial particles of a scene (fluid first is enforced by :meth:`ordered`)."""

    x: np.ndarray
    v: np.ndarray
    kind: np.ndarray
    box: Box
    body: np.ndarray | None = None  # rigid-body index per particle (-1: none)
    bodies: object = None  # isph.rigid.RigidBodies or None
    info: dict = field(default_factory=dict)  # reference values for measurements

    def ordered(self):
        order = np.argsort(self.kind != FLUID, kind="stable")
        self.x = np.ascontiguousarray(self.x[order], dtype=np.float64)
        self.v = np.ascontiguousarray(self.v[order], dtype=np.float64)
        self.kind = np.ascontiguousarray(self.kind[order], dtype=np.int8)
        if self.body is not None:
            self.body = np.ascontiguousarray(self.body[order])
        self.order = order
        return self


def lattice(lo, hi, dx):
    """Square/cubic lattice points with spacing dx at cell centres of [lo, hi)."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    axes = []
    for a, b in zip(lo, hi):
        n = int(np.floor((b - a) / dx + 1e-9))
        axes.append(a + (np.arange(n) + 0.5) * dx)
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def centred_lattice(radius, dx, dim):
    """Lattice symmetric about the origin covering a ball of ``radius`` (+1 dx)."""
    n = int(np.ceil(radius / dx)) + 1
    r = (np.arange(-n, n) + 0.5) * dx
    grids = np.meshgrid(*([r] * dim), indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def wall_layers(h, dx):
    """Number of wall layers that fill a kernel of support 2h."""
    return int(np.ceil(2.0 * h / dx))
