"""Static drop: centre pressure and the Young–Laplace jump (REFERENCES.md).

Compare ``centre_pressure(x, p).mean`` (with the virial pressure of Eqs. 22–23 removed)
with ``laplace_jump(sigma, R, dim)``; for a bubble in a periodic box of liquid,
``far_pressure`` with ``−laplace_jump``.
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


def hole_centre(x, period):
    """Centre of the hole that liquid particles ``x`` leave in a periodic box [m].

    The liquid fills the box minus the hole, so its first Fourier mode on each axis is
    minus the hole's: the hole's centre is the liquid's circular mean shifted by half a
    period (exact for any hole shape that is symmetric about its centre).

    Parameters
    ----------
    x : (N, d) array [m];  period : float [m], the box side (all axes periodic)
    """
    x = _check_positions(x, min_rows=2)
    L = float(_check_positive(period, "period"))
    a = 2.0 * np.pi * x / L
    s, c = np.sin(a).sum(axis=0), np.cos(a).sum(axis=0)
    if np.any(np.hypot(s, c) < 1e-9 * x.shape[0]):
        raise ValueError("the liquid is uniform along an axis: no hole to locate")
    hole = np.arctan2(s, c) / (2.0 * np.pi) * L + 0.5 * L  # half a period from the liquid
    return (hole + 0.5 * L) % L - 0.5 * L  # into [−L/2, L/2)


def far_pressure(x, p, period, radius, margin):
    """Mean pressure of the liquid farther than ``radius`` + ``margin`` from the hole [Pa].

    The bubble counterpart of :func:`centre_pressure`: the hole centre from
    :func:`hole_centre`, distances by the minimum image.  Returns :class:`CentrePressure`
    (``radius`` is the hole radius passed in).

    Parameters
    ----------
    x : (N, d) array [m];  p : (N,) array [Pa];  period : float [m]
    radius : float [m], the hole's radius;  margin : float [m], ≥ 0 (4h keeps the
        particles whose kernel touches the surface, and their neighbours', out)
    """
    x = _check_positions(x, min_rows=2)
    p = _check_finite(p, "p")
    if p.shape != (x.shape[0],):
        raise ValueError(f"p must have shape ({x.shape[0]},), got {p.shape}")
    L = float(_check_positive(period, "period"))
    R = float(_check_positive(radius, "radius"))
    m = float(_check_finite(margin, "margin"))
    if m < 0:
        raise ValueError(f"margin must be >= 0, got {margin!r}")
    d = x - hole_centre(x, L)
    d -= L * np.round(d / L)
    sel = np.sum(d * d, axis=1) > (R + m) ** 2
    n = int(np.count_nonzero(sel))
    if n < 2:
        raise ValueError(f"only {n} particle(s) farther than {R + m} from the hole: "
                         "enlarge the box or the margin")
    ps = p[sel]
    return CentrePressure(float(ps.mean()), float(ps.std(ddof=1) / np.sqrt(n)), n, R)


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
