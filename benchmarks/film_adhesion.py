"""Adhesion of a relaxed liquid film on the wall against Eq. 24's continuum value.

Young–Dupré: σ(1 + cos θ) = W, the work of adhesion per unit wall area.  Eq. 24 assumes
W = 2σ s_ls/s_ll (continuum liquid and solid of equal density, touching).  For the
discrete wall W_pair = −(1/P) Σ_{liquid a, wall b} φ_ls(r_ab), φ the potential of the
cosine force (φ' = −F, φ(2h) = 0), summed over a relaxed film (late frames, t ≥ 5).
The film:

    isph run config/scenes/sessile_drop.yaml --set geometry.shape=film \
        --set wall.contact_angle_deg=THETA --set numerics.pressure_gradient=renormalised \
        --set output.every=0.5 --set numerics.t_end=10 -q -o fTHETA.h5
    python benchmarks/film_adhesion.py f30.h5 f90.h5

Measured (2D, R₀/Δx = 20, h/Δx = 3.75): 30°: W_pair = 1.80 σ (Eq. 24: 1.87 σ), first row
1.11 Δx from the wall particles; 90°: 0.64 σ (1.00 σ), 2.15 Δx.  The cohesion across a
bulk plane of the same films is 1.94–1.96 σ (2σ in the continuum).
"""
import math
import sys

import numpy as np
from scipy.spatial import cKDTree

from isph.measure.capillary import _load


def phi_unit(r, h):
    """Potential of F = cos(3πr/(4h)) (unit strength): −(4h/3π)(1 + sin(3πr/(4h)))."""
    return np.where(r < 2 * h, -(4 * h / (3 * math.pi)) * (1 + np.sin(0.75 * math.pi * r / h)),
                    0.0)


def _cross(a, b, period, h):
    span = 1e3 * (np.ptp(np.concatenate([a[:, 1], b[:, 1]])) + 4 * h)
    ta = cKDTree(a + [0, span / 2], boxsize=[period, span])
    tb = cKDTree(b + [0, span / 2], boxsize=[period, span])
    return ta.sparse_distance_matrix(tb, 2 * h, output_type="ndarray")["v"]


def film(path, t_from=5.0):
    cfg, der, frames = _load(path)
    w0 = frames[0].x[frames[0].kind != 0]
    period = float(np.ptp(w0[:, 0]) + der.dx)
    h = der.h
    rows = []
    for fr in frames:
        if fr.t < t_from:
            continue
        f = fr.kind == 0
        xf, xw = fr.x[f].copy(), fr.x[~f].copy()
        lo = xw[:, 0].min() - 0.5 * der.dx
        xf[:, 0] = np.mod(xf[:, 0] - lo, period)
        xw[:, 0] = np.mod(xw[:, 0] - lo, period)
        w_ls = -np.sum(phi_unit(_cross(xf, xw, period, h), h)) / period * der.s_ls
        c = 0.5 * (xf[:, 1].min() + xf[:, 1].max())
        w_ll = -np.sum(phi_unit(_cross(xf[xf[:, 1] < c], xf[xf[:, 1] >= c], period, h), h)
                       ) / period * der.s_ll
        first = np.sort(xf[:, 1])[: int(round(period / der.dx))].mean() + 0.5 * der.dx
        rows.append((w_ls, w_ll, first / der.dx))
    if not rows:
        raise ValueError(f"{path}: no frame at t >= {t_from}")
    w_ls, w_ll, first = np.mean(rows, axis=0)
    return {"theta": cfg["wall.contact_angle_deg"], "ratio": der.s_ls / der.s_ll,
            "W_pair": w_ls, "W_eq24": 2 * cfg["fluid.sigma"] * der.s_ls / der.s_ll,
            "W_cohesion": w_ll, "first_row_dx": first, "sigma": cfg["fluid.sigma"]}


if __name__ == "__main__":
    for p in sys.argv[1:]:
        r = film(p)
        c = max(-1.0, min(1.0, r["W_pair"] / r["sigma"] - 1.0))
        print(f"{p}: θ {r['theta']:g}, s_ls/s_ll {r['ratio']:.4f}: W_pair {r['W_pair']:.4f} "
              f"(Eq. 24: {r['W_eq24']:.4f}), cohesion {r['W_cohesion']:.4f} (2σ = "
              f"{2 * r['sigma']:.3f}), first row {r['first_row_dx']:.3f} Δx from the wall "
              f"particles; Young–Dupré with W_pair: {math.degrees(math.acos(c)):.1f}°")
