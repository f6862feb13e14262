"""Fluctuation kinetic energy of the particle velocities (paper Eq. 28, Fig. 5).

Post-processing on plain arrays with scipy's cKDTree — not a hot loop, so no numba.
The Wendland C2 kernel below is a plain-numpy copy for post-processing; it uses the
paper's convention q = r/h with support q ≤ 2.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from isph.measure.oscillation import _check_dim, _check_finite, _check_positions, _check_positive


def wendland_c2(r, h, dim):
    """Wendland C2 kernel W(r, h) [1/m^d], support r ≤ 2h (Wendland 1995).

    q = r/h;  W = α_d (1 − q/2)⁴ (2q + 1) for q ≤ 2, else 0;
    α_2 = 7/(4π h²),  α_3 = 21/(16π h³)   (∫ W dᵈr = 1).

    Parameters
    ----------
    r : array [m], distances ≥ 0;  h : float [m], smoothing length;  dim : 2 or 3
    """
    dim = _check_dim(dim)
    h = float(_check_positive(h, "h"))
    r = np.asarray(r, dtype=float)
    q = r / h
    alpha = 7.0 / (4.0 * np.pi * h * h) if dim == 2 else 21.0 / (16.0 * np.pi * h**3)
    w = np.clip(1.0 - 0.5 * q, 0.0, None)
    return alpha * w**4 * (2.0 * q + 1.0)


def kernel_pairs(x, h, boxsize=None, vol=None, max_pairs=4_000_000):
    """Yield (i, j, r) arrays of all pairs with r ≤ 2h, a particle with itself included.

    Pairs are produced in chunks of query particles so that a chunk holds about
    ``max_pairs`` pairs (estimated from the particle volumes ``vol``; all particles if
    omitted), which keeps memory bounded for large 3D frames with h/Δx ≈ 3.75.
    ``x`` must already be wrapped into the periodic ``boxsize`` (cKDTree convention).
    """
    n, d = x.shape
    tree = cKDTree(x, boxsize=boxsize)
    if vol is None:
        chunk = n
    else:
        ball = np.pi * (2.0 * h) ** 2 if d == 2 else 4.0 / 3.0 * np.pi * (2.0 * h) ** 3
        per = max(1.0, ball / float(np.min(vol)))
        chunk = int(max(1, min(n, max_pairs // per)))
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        sub = cKDTree(x[lo:hi], boxsize=boxsize)
        pairs = sub.sparse_distance_matrix(tree, 2.0 * h, output_type="ndarray")
        yield pairs["i"].astype(np.intp) + lo, pairs["j"].astype(np.intp), pairs["v"]


def _per_particle(value, n, name):
    a = _check_positive(value, name)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or an (N,) array with N = {n}, "
                         f"got shape {a.shape}")
    return a


def _check_box(box, x):
    """Periodic box lengths for cKDTree: entry L > 0 periodic, 0 or inf not periodic.

    Returns (boxsize array for cKDTree or None, positions wrapped into [0, L))."""
    if box is None:
        return None, x
    b = np.asarray(box, dtype=float)
    d = x.shape[1]
    if b.ndim == 0:
        b = np.full(d, float(b))
    if b.shape != (d,):
        raise ValueError(f"box must be a scalar or a length-{d} sequence, got shape {b.shape}")
    if np.any(np.isnan(b)) or np.any(b < 0):
        raise ValueError(f"box lengths must be >= 0 (0 or inf: not periodic), got {box!r}")
    b = np.where(np.isinf(b), 0.0, b)
    per = b > 0
    x = x.copy()
    x[:, per] = np.mod(x[:, per], b[per])
    # np.mod can return L itself for tiny negative inputs
    x[:, per] = np.where(x[:, per] >= b[per], 0.0, x[:, per])
    return b, x


def smoothed_velocity(x, v, m, rho, h, dim, box=None, *, shepard=False):
    """Kernel-averaged ("mean flow") velocity ū_a = Σ_b u_b W_ab m_b/ρ_b [m/s].

    The sum runs over all neighbours b within 2h, a itself included (Monaghan 1989,
    XSPH).  With ``shepard=True`` it is divided by Σ_b W_ab m_b/ρ_b, which removes the
    kernel deficiency at a free surface (not in the paper's Eq. 28).

    Parameters as in :func:`fluctuation_energy`.  Returns an (N, d) array.
    """
    x = _check_positions(x)
    n, d = x.shape
    dim = _check_dim(dim)
    if d != dim:
        raise ValueError(f"x has {d} columns but dim = {dim}")
    v = _check_finite(v, "v")
    if v.shape != x.shape:
        raise ValueError(f"v must have the shape of x {x.shape}, got {v.shape}")
    vol = _per_particle(m, n, "m") / _per_particle(rho, n, "rho")
    h = float(_check_positive(h, "h"))
    boxsize, xw = _check_box(box, x)
    if boxsize is not None and np.any(boxsize[boxsize > 0] <= 4.0 * h):
        raise ValueError(f"periodic box lengths must exceed the kernel diameter 4h = {4 * h}, "
                         f"got {box!r}")
    ubar = np.zeros_like(v)
    wsum = np.zeros(n)
    for i, j, r in kernel_pairs(xw, h, boxsize, vol):
        wv = wendland_c2(r, h, dim) * vol[j]
        wsum += np.bincount(i, weights=wv, minlength=n)
        for k in range(d):
            ubar[:, k] += np.bincount(i, weights=wv * v[j, k], minlength=n)
    if shepard:
        ubar = ubar / wsum[:, None]
    return ubar


def fluctuation_energy(x, v, m, rho, h, dim, box=None, *, shepard=False, mask=None):
    """Normalised fluctuation kinetic energy Ê′ (paper Eq. 28), dimensionless.

        Ê′ = Σ_a |u_a − ū_a|² / Σ_a |ū_a|²,     ū_a = Σ_b u_b W_ab m_b/ρ_b

    with b over the neighbours of a within 2h, a included, and W the Wendland C2 kernel
    (:func:`wendland_c2`).  Large Ê′ (≳ 1): particle velocities carry much more energy
    than the kernel-smoothed mean flow (the paper's h/Δx = 3.75); small Ê′: the particles
    move with the mean flow ("crystallised", h/Δx = 1.25).

    Parameters
    ----------
    x : (N, d) array [m] positions;  v : (N, d) array [m/s] velocities
    m : float or (N,) [kg] masses;  rho : float or (N,) [kg/m³] densities
    h : float [m] smoothing length (support 2h);  dim : 2 or 3 (must equal d)
    box : None, float or length-d sequence [m], optional — periodic box lengths for
        cKDTree's ``boxsize`` (0 or inf: that axis is not periodic); positions on
        periodic axes are wrapped into [0, L)
    shepard : bool — normalise ū_a by Σ_b W_ab m_b/ρ_b (not in the paper; removes the
        free-surface kernel deficiency, under which even a uniform translation gives
        Ê′ > 0 near the surface)
    mask : (N,) bool array, optional — the particles a included in both sums over a
        (e.g. interior particles); neighbours b are always all particles

    Raises ValueError if Σ_a |ū_a|² = 0 (no mean flow: Ê′ undefined).
    """
    ubar = smoothed_velocity(x, v, m, rho, h, dim, box, shepard=shepard)
    v = np.asarray(v, dtype=float)
    sel = slice(None)
    if mask is not None:
        sel = np.asarray(mask)
        if sel.dtype != bool or sel.shape != (v.shape[0],):
            raise ValueError(f"mask must be a boolean (N,) array with N = {v.shape[0]}")
        if not sel.any():
            raise ValueError("mask selects no particles")
    num = np.sum((v[sel] - ubar[sel]) ** 2)
    den = np.sum(ubar[sel] ** 2)
    if not den > 0:
        raise ValueError("the mean-flow kinetic energy Σ|ū_a|² is zero: Ê′ is undefined")
    return float(num / den)
