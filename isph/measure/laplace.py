"""Static drop: centre pressure and the Young–Laplace jump (REFERENCES.md).

Compare ``centre_pressure(x, p).mean`` (with the virial pressure of Eqs. 22–23 removed)
with ``laplace_jump(sigma, R, dim)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isph.measure.oscillation import (_check_dim, _check_finite, _check_positions,
                                      _check_positive, _scalar)


@dataclass(frozen=True)
class CentrePressure:
    """Mean pressure near a drop's centre [Pa], its standard error [Pa], the number of
    particles averaged and the drop radius used [m]."""

    mean: float
    stderr: float
    n: int
    radius: float


def centre_pressure(x, p, radius_fraction=0.5, *, radius=None):
    """Mean pressure of the particles within ``radius_fraction``·R of the centroid [Pa].

    R is the drop radius from the second moment about the centroid c, exact for a
    uniform disc / ball: R = √(2⟨|x − c|²⟩) in 2D, √(5⟨|x − c|²⟩/3) in 3D — for a
    circular drop this is the equivalent radius.  Pass ``radius`` to override it.

    Returns :class:`CentrePressure` with the standard error std/√n (ddof = 1).  SPH
    pressure noise is correlated over ~2h, so the error is a lower bound.

    Parameters
    ----------
    x : (N, d) array [m];  p : (N,) array [Pa]
    radius_fraction : float in (0, 1]
    radius : float [m], optional
    """
    x = _check_positions(x, min_rows=2)
    p = _check_finite(p, "p")
    if p.shape != (x.shape[0],):
        raise ValueError(f"p must have shape ({x.shape[0]},), got {p.shape}")
    f = float(_check_positive(radius_fraction, "radius_fraction"))
    if f > 1.0:
        raise ValueError(f"radius_fraction must be in (0, 1], got {radius_fraction!r}")
    c = x.mean(axis=0)
    r2 = np.sum((x - c) ** 2, axis=1)
    if radius is None:
        R = np.sqrt(2.0 * r2.mean()) if x.shape[1] == 2 else np.sqrt(5.0 * r2.mean() / 3.0)
    else:
        R = float(_check_positive(radius, "radius"))
    sel = r2 < (f * R) ** 2
    n = int(np.count_nonzero(sel))
    if n < 2:
        raise ValueError(f"only {n} particle(s) within {f} R of the centroid: "
                         "increase radius_fraction")
    ps = p[sel]
    return CentrePressure(float(ps.mean()), float(ps.std(ddof=1) / np.sqrt(n)), n, float(R))


def laplace_jump(sigma, R, dim):
    """Young–Laplace pressure jump across a drop surface [Pa].

    2D (cylinder): Δp = σ/R;  3D (sphere): Δp = 2σ/R.

    Parameters
    ----------
    sigma : float [N/m];  R : float [m];  dim : 2 or 3
    """
    dim = _check_dim(dim)
    sigma = _check_positive(sigma, "sigma")
    R = _check_positive(R, "R")
    return _scalar((1.0 if dim == 2 else 2.0) * sigma / R)
