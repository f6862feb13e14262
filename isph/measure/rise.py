"""Capillary rise in a 2D slot (paper §3.3, Table 1).

A slot of width w between two parallel plates (inner faces at x = x0 and x1 = x0 + w)
dips into a reservoir.  Three heights, all measured from the outer level (the flat
reservoir surface far from the plates):

* meniscus bottom h_b — the lowest point of the meniscus, at the slot centre.  Jurin's
  law for a slot (:func:`jurin_height`) predicts this one.
* mean column height h̄ — liquid area between the plates above the outer level divided
  by w; :func:`jurin_mean_height` predicts it, h̄ = h_b + A_men/w.  It is what a volume
  balance sees and what is least sensitive to single surface particles.
* contact-line height — the top of the liquid at the plates (reported, no reference).

The paper's Table 1 does not say which height it lists.
"""
from __future__ import annotations

import numpy as np

from isph.measure.oscillation import _check_finite, _check_positions, _check_positive


def _check_theta(theta_deg):
    t = float(_check_finite(theta_deg, "theta_deg"))
    if not 0.0 <= t <= 180.0:
        raise ValueError(f"theta_deg must be in [0, 180] degrees, got {theta_deg!r}")
    return t


def jurin_height(sigma, theta_deg, rho, g, width):
    """Jurin rise of the meniscus bottom in a 2D slot [m] (REFERENCES.md).

        h_b = 2 σ cos θ / (ρ g w)

    measured from the outer level to the *bottom* of the meniscus.  It follows from the
    pressure balance at the meniscus bottom: for a circular meniscus of radius
    R = w/(2 cos θ) the Laplace jump σ/R equals ρ g h_b.  Negative for θ > 90°
    (depression).

    Parameters
    ----------
    sigma : float [N/m];  theta_deg : float [deg] in [0, 180];  rho : float [kg/m³]
    g : float [m/s²];  width : float [m], slot width w
    """
    sigma = float(_check_positive(sigma, "sigma"))
    theta = _check_theta(theta_deg)
    rho = float(_check_positive(rho, "rho"))
    g = float(_check_positive(g, "g"))
    width = float(_check_positive(width, "width"))
    return 2.0 * sigma * np.cos(np.radians(theta)) / (rho * g * width)


def meniscus_area(theta_deg, width):
    """Liquid area [m²] (per unit depth) of a circular meniscus above its bottom, 2D slot.

        A_men = w R (1 − sin θ) − R² [(π/2 − θ) − sin θ cos θ],   R = w / (2 cos θ)

    (rectangle w × R(1 − sin θ) up to the contact line, minus the circular segment of
    half-angle π/2 − θ).  Signed: negative for θ > 90° (convex meniscus), 0 at θ = 90°.
    """
    theta = np.radians(_check_theta(theta_deg))
    width = float(_check_positive(width, "width"))
    c, s = np.cos(theta), np.sin(theta)
    if abs(c) < 1e-12:
        return 0.0
    R = width / (2.0 * c)
    return float(width * R * (1.0 - s) - R * R * ((0.5 * np.pi - theta) - s * c))


def jurin_mean_height(sigma, theta_deg, rho, g, width):
    """Mean column height in a 2D slot [m]: h̄ = h_b + A_men / w.

    h_b from :func:`jurin_height` (meniscus bottom), A_men from :func:`meniscus_area`:
    the liquid area between the plates above the outer level, divided by the width.
    This is the height that the area of the risen column gives.
    """
    h_b = jurin_height(sigma, theta_deg, rho, g, width)
    return h_b + meniscus_area(theta_deg, width) / float(width)


def _tops(x, dx):
    """Top of the liquid in vertical strips of width dx: (strip centres, max y + dx/2)."""
    k = np.floor(x[:, 0] / dx).astype(np.int64)
    order = np.argsort(k, kind="stable")
    k, y = k[order], x[order, 1]
    uniq, start = np.unique(k, return_index=True)
    top = np.maximum.reduceat(y, start) + 0.5 * dx
    return (uniq + 0.5) * dx, top


def rise_height(x_liquid, slot_x0, slot_x1, dx, outside=None, *, centre_halfwidth=1.5):
    """Heights of a capillary column in a 2D slot, relative to the outer level [m].

    1. Outer level: the liquid's top (highest particle + Δx/2) in vertical strips of
       width Δx, averaged over the strips in the ``outside`` x-ranges.
    2. Meniscus bottom: the same top, averaged over the strips within
       ``centre_halfwidth``·Δx of the slot centre (x0 + x1)/2.
    3. Mean column height: liquid area between the plates above the outer level, each
       particle a Δx × Δx cell (the part of its cell above the level counts), divided
       by w = x1 − x0; signed, so a depression (θ > 90°) gives the missing area
       below the level as a negative height.  The slot is assumed full of liquid below
       its lowest surface point.
    4. Contact line: the top in the strip next to each plate, averaged over both.

    Parameters
    ----------
    x_liquid : (N, 2) array [m], liquid particles (2D only; y vertical)
    slot_x0, slot_x1 : float [m], inner faces of the plates (x0 < x1)
    dx : float [m], particle spacing
    outside : sequence of (x_lo, x_hi) [m], optional
        The x-ranges that count as "outside", i.e. the reservoir surface far from the
        plates.  Default: everything farther than max(2w, 8Δx) from the slot on either
        side — pass it explicitly when the plates are thick or the domain is narrow.
    centre_halfwidth : float, half-width (in Δx) of the band averaged at the slot centre

    Returns
    -------
    dict with keys
        ``outer_level`` (absolute height [m]), ``outer_level_std`` (spread over the
        outside strips [m]), ``meniscus_bottom``, ``mean_column``, ``contact_line``
        (relative to the outer level [m]), ``width`` [m].
    """
    x = _check_positions(x_liquid, "x_liquid", min_rows=2)
    if x.shape[1] != 2:
        raise ValueError(f"x_liquid must be 2D (N, 2) for a slot, got shape {x.shape}")
    x0 = float(_check_finite(slot_x0, "slot_x0"))
    x1 = float(_check_finite(slot_x1, "slot_x1"))
    dx = float(_check_positive(dx, "dx"))
    w = x1 - x0
    if not w > 0:
        raise ValueError(f"slot_x1 must be greater than slot_x0, got width {w}")
    hw = float(_check_positive(centre_halfwidth, "centre_halfwidth"))
    if outside is None:
        margin = max(2.0 * w, 8.0 * dx)
        outside = [(-np.inf, x0 - margin), (x1 + margin, np.inf)]
    try:
        ranges = [(float(a), float(b)) for a, b in outside]
    except (TypeError, ValueError):
        raise ValueError(f"outside must be a sequence of (x_lo, x_hi) pairs, "
                         f"got {outside!r}") from None
    if not ranges or any(np.isnan(a) or np.isnan(b) or not a < b for a, b in ranges):
        raise ValueError(f"outside must hold (x_lo, x_hi) ranges with x_lo < x_hi, got {outside!r}")

    xs, top = _tops(x, dx)
    out = np.zeros(xs.size, dtype=bool)
    for a, b in ranges:
        out |= (xs >= a) & (xs <= b)
    if not out.any():
        raise ValueError(f"no liquid in the outside ranges {ranges}: cannot find the outer level")
    level = float(top[out].mean())
    level_std = float(top[out].std())

    xc = 0.5 * (x0 + x1)
    centre = np.abs(xs - xc) <= hw * dx
    if not centre.any():
        raise ValueError("no liquid at the slot centre")
    bottom = float(top[centre].mean()) - level

    # signed column height: liquid area above a reference y_ref, below which the slot is
    # full, minus the slot area between y_ref and the outer level
    inside = (x[:, 0] >= x0) & (x[:, 0] <= x1)
    slot_tops = top[(xs >= x0) & (xs <= x1)]
    y_ref = min(level, float(slot_tops.min())) - dx
    above = np.clip(x[inside, 1] + 0.5 * dx - y_ref, 0.0, dx)
    mean_column = float(above.sum() * dx / w) - (level - y_ref)

    walls = ((xs >= x0) & (xs <= x0 + dx)) | ((xs >= x1 - dx) & (xs <= x1))
    contact = float(top[walls].mean()) - level if walls.any() else float("nan")
    return {"outer_level": level, "outer_level_std": level_std, "meniscus_bottom": bottom,
            "mean_column": mean_column, "contact_line": contact, "width": w}
