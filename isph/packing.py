r"""Initial particle packing: the scene's lattice, or a relaxed disordered packing.

``initial.packing: lattice`` (default) starts the liquid on the scene's square/cubic
lattice.  ``initial.packing: relaxed`` replaces it, before the first step, by a
disordered packing of the same particles (same count, same mass, same region):

1. every liquid particle is displaced at random, uniformly in ±``JITTER`` Δx along each
   axis (``initial.seed``; the same seed gives the same start bit for bit);
2. the liquid is relaxed by ``RELAX_ITERATIONS`` steps of the Fickian shift of
   :mod:`isph.shifting` (δr = −A h² ∇C, A = ``RELAX_COEFFICIENT``, capped at 0.1 Δx a
   step) with walls and solids held fixed and a fixed shell of lattice points where the
   liquid has a free surface, 2h thick, that is removed afterwards — the liquid keeps
   its region and its surface, and its spacing relaxes to uniform (kernel fill, shell
   included, within 0.02 % of the lattice's on the film of benchmarks/film_flow.py)
   without the lattice's order (square bond order ψ₄ 0.64 against 1).

What it is for.  It separates what the lattice's order does from what the method does.
Session 12 found that the pairwise force of Eqs. 11–12 holds a lattice-started liquid
still: a film of the capillary-rise liquid on a wall does not flow under a wall stress
below (0.0022–0.0044) σ/Δx at h/Δx 3.5 (``benchmarks/film_flow.py``), and a capillary
column stops wherever it arrives.  Started from this relaxed packing the same film does
not flow either (0.01 U_N against −0.005 from the lattice; 1.21 against 1.16 U_N at
h/Δx 3.75, where both flow): the yield is not the lattice's order but the smoothing
resolution's and the wall's (README, session 13).

Velocities stay with their particles (a particle moves less than ≈ Δx), so a scene's
initial velocity field is sampled at the lattice point the particle came from: an error
of order Δx |∇u|.  Cost: ``RELAX_ITERATIONS`` neighbour searches and shift passes over
the liquid (seconds at 10⁴ particles).
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from . import shifting
from .forces import kernel_fill
from .kinds import FLUID, WALL
from .neighbors import NeighborSearch, wrap_positions
from .pressure import lattice_kernel_sum

JITTER = 0.4  # random displacement per axis, in Δx
RELAX_ITERATIONS = 100
RELAX_COEFFICIENT = 0.5  # A of the relaxation shift (D = A h²)


def free_surface_shell(fluid, fixed, dx, h, box):
    """Lattice points within 2h of the liquid (same lattice as ``fluid``, which must sit on
    one square/cubic lattice of spacing ``dx``) that are neither liquid nor within 0.5 Δx of
    a ``fixed`` (wall or solid) particle: the liquid's missing neighbourhood at its free
    surface.  Periodic axes of ``box`` are wrapped; points outside a bounded axis dropped.
    Returns (M, d).  Works on an occupancy grid of the liquid's bounding box (a binary
    dilation by the 2h ball), so memory goes with the box, not with N × the ball."""
    d = fluid.shape[1]
    if len(fluid) == 0:
        return np.empty((0, d))
    origin = fluid[0]
    idx = np.rint((fluid - origin) / dx).astype(np.int64)
    if np.max(np.abs(origin + idx * dx - fluid)) > 1e-6 * dx:
        raise ValueError("initial.packing relaxed needs the scene's liquid on one lattice of "
                         "spacing numerics.dx")
    n = int(np.ceil(2.0 * h / dx))
    L = box.lengths[:d]
    per = box.periodic[:d]
    period = np.where(per, np.rint(L / dx).astype(np.int64), 0)
    if np.any(per & (np.abs(L / dx - period) > 1e-6 * np.maximum(period, 1))):
        raise ValueError("initial.packing relaxed needs periodic lengths that are whole "
                         "numbers of numerics.dx")
    # grid: a whole period on periodic axes, the bounding box ± n cells on bounded ones
    base = np.where(per, 0, idx.min(axis=0) - n)
    idx = idx - base
    for k in range(d):
        if per[k]:
            idx[:, k] %= period[k]
    shape = tuple(int(period[k]) if per[k] else int(idx[:, k].max()) + n + 1
                  for k in range(d))
    occ = np.zeros(shape, dtype=bool)
    occ[tuple(idx.T)] = True
    pads = [(n, n) if per[k] else (0, 0) for k in range(d)]
    ball = np.stack(np.meshgrid(*([np.arange(-n, n + 1)] * d), indexing="ij"), axis=-1)
    ball = (ball ** 2).sum(axis=-1) * dx * dx <= (2.0 * h) ** 2
    grown = ndimage.binary_dilation(np.pad(occ, pads, mode="wrap"), structure=ball)
    grown = grown[tuple(slice(a, a + m) for (a, _), m in zip(pads, shape))]
    pts = origin + (np.argwhere(grown & ~occ) + base) * dx
    wrap_positions(pts, box.lo[:d].copy(), box.lengths[:d].copy())
    inside = np.ones(len(pts), dtype=bool)
    for k in range(d):
        if not per[k]:
            inside &= (pts[:, k] >= box.lo[k]) & (pts[:, k] <= box.hi[k])
    pts = pts[inside]
    if len(fixed) and len(pts):
        imgs = fixed
        for k in range(d):  # periodic images of the fixed particles
            if per[k]:
                e = np.zeros(d)
                e[k] = L[k]
                imgs = np.concatenate([imgs - e, imgs, imgs + e])
        dist, _ = cKDTree(imgs).query(pts, k=1)
        pts = pts[dist >= 0.5 * dx]
    return pts


def relax(setup, der, seed=0, iterations=RELAX_ITERATIONS, jitter=JITTER,
          coefficient=RELAX_COEFFICIENT):
    """Replace the liquid of ``setup`` (fluid rows first, :meth:`Setup.ordered`) by a relaxed
    disordered packing in place (module docstring).  Returns a dict of diagnostics: the
    last step's largest shift [Δx], the smallest and largest kernel fill of the relaxed
    liquid (shell included) and the shell's point count."""
    if not 0.0 <= jitter < 0.5:
        raise ValueError(f"jitter must be in [0, 0.5) dx, got {jitter!r}")
    if int(iterations) < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations!r}")
    kind = setup.kind
    nf = int(np.sum(kind == FLUID))
    if nf == 0 or not np.all(kind[:nf] == FLUID):
        raise ValueError("relax needs the liquid in the first rows (Setup.ordered())")
    d = der.dim
    dx, h = der.dx, der.h
    box = setup.box
    fluid = setup.x[:nf].copy()
    fixed = setup.x[nf:]
    shell = free_surface_shell(fluid, fixed, dx, h, box)
    rng = np.random.default_rng(seed)
    fluid += rng.uniform(-jitter * dx, jitter * dx, size=fluid.shape)
    lo, L = box.lo[:d].copy(), box.lengths[:d].copy()
    wrap_positions(fluid, lo, L)
    x = np.concatenate([fluid, fixed, shell])
    k = np.concatenate([kind, np.full(len(shell), WALL, dtype=np.int8)])
    need = k == FLUID
    ns = NeighborSearch(box, 2.0 * h, nsplit=nf)
    ksum = lattice_kernel_sum(d, dx, h)
    zero = np.zeros_like(x)
    last = 0.0
    for _ in range(int(iterations)):
        indptr, indices = ns.build(x, need)
        dr, _du = shifting.shift(x, zero, k, nf, indptr, indices, box.lengths, h, dx,
                                 coefficient, ksum)
        x[:nf] += dr
        wrap_positions(x[:nf], lo, L)
        last = float(np.max(np.linalg.norm(dr, axis=1))) / dx
    indptr, indices = ns.build(x, need)
    fill = kernel_fill(x, nf, indptr, indices, box.lengths, h, dx ** d, ksum)
    setup.x[:nf] = x[:nf]
    return {"shift_last_dx": last, "fill_min": float(fill.min()), "fill_max": float(fill.max()),
            "shell": len(shell)}
