"""Capillary rise in a 2D slot (paper §3.3, Table 1).

A slot of width w between two parallel plates (inner faces at x = x0 and x1 = x0 + w)
dips into a reservoir.  Three heights, all measured from the outer level (the flat
reservoir surface far from the plates):

* meniscus bottom h_b — the lowest point of the meniscus, at the slot centre.  Jurin's
  law for a slot (:func:`jurin_height`) predicts this one.
* mean column height h̄ — the liquid surface's mean height across the slot (the strip
  tops averaged over the slot width); :func:`jurin_mean_height` predicts it,
  h̄ = h_b + A_men/w.  It averages over the surface particles, while the bottom is one
  strip of them.
* area height — liquid area between the plates above the outer level divided by w
  (each particle a Δx × Δx cell).  Equal to h̄ only where the column holds one particle
  per Δx²: a wetted slot crowds its liquid (``slot_fill`` 1.05–1.07 at w/Δx = 16–8 with
  the calibrated wall), and the area height then reads high by that factor — it was the
  primary height until session 9.
* contact-line height — the top of the liquid at the plates (reported, no reference).

The paper's Table 1 does not say which height it lists.

The meniscus (:func:`meniscus_fit`).  At rest the meniscus is a circular arc whose
curvature k balances the hydrostatic suction at its bottom, σ k = ρ g h_b, and which
meets the plates at θ, k = 2 cos θ / w.  A circle fitted to the strip tops therefore
splits a height error into its two causes: the apparent angle θ_m = arccos(k w/2) (the
wetting) and the tension σ_m = ρ g h_b / k that the meniscus actually exerts (the
surface tension at this curvature), with h_b / h_Jurin = (σ_m/σ)(cos θ_m / cos θ)
exactly.  A meniscus that is not in Young–Laplace balance with the pressure below it —
a column held by something else than its surface, e.g. a liquid that has jammed —
shows it as σ_m ≠ σ.

The outer level.  Liquid wets the plates' outer faces too, so the reservoir surface
beside the plates is an outer meniscus that decays as exp(−d/l_c) with the distance d
from each outer face (l_c = √(σ/ρg)); in a periodic box of 10 l_c the mean surface
height over the middle half of the reservoir still stands 0.03–0.04 mm (≈ 3 % of the
outer meniscus) above the far-field level — 0.7–1.4 % of Jurin's height at w = 0.5–1 mm.
:func:`outer_level_fit` fits the far-field level z∞ and the tail amplitude A of
z = z∞ + A [exp(−d₁/l_c) + exp(−d₂/l_c)] (the linearised meniscus, d₁, d₂ the distances
to the two outer faces around the period) to the strip tops at least 2 l_c from both
faces, where the linearisation is good to ≈ 0.5 % of the local tail height.
"""
from __future__ import annotations

import math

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


def tail_fit_min_span(capillary_length, min_distance=None):
    """Shortest reservoir [m] whose far-field level :func:`outer_level_fit` fits:
    2 ``min_distance`` (default 2 l_c) + 2 l_c, i.e. 6 l_c by default."""
    dmin = 2.0 * capillary_length if min_distance is None else min_distance
    return 2.0 * dmin + 2.0 * capillary_length


def outer_level_fit(xs, top, face_lo, face_hi, period, capillary_length, *, min_distance=None):
    """Far-field level of a periodic reservoir between two plates' outer faces [m].

    The strips between the right plate's outer face ``face_hi`` and the left plate's
    outer face ``face_lo`` + ``period`` (around the period) are fitted by least squares
    with z = z∞ + A [exp(−d₁/l_c) + exp(−d₂/l_c)], d₁ = distance to ``face_hi``, d₂ to
    the other face, using the strips with min(d₁, d₂) ≥ ``min_distance`` (default 2 l_c).
    The reservoir's free length (span) must leave at least 2 l_c of strips between the
    two excluded bands (span ≥ 2·min_distance + 2 l_c, i.e. 6 l_c by default): in a
    narrower box the two tails overlap everywhere and z∞ would be an extrapolation
    (a 6 mm box, span 2.7 l_c, put it 1 mm below the liquid) — a ValueError.

    Parameters
    ----------
    xs, top : arrays [m], strip centres and liquid tops (:func:`_tops`)
    face_lo, face_hi : float [m], outer faces of the left and right plate (face_lo < face_hi)
    period : float [m], periodic length in x;  capillary_length : float [m], l_c

    Returns
    -------
    dict: ``level`` z∞ [m], ``amplitude`` A [m], ``residual_std`` [m] (spread of the tops
    about the fit), ``n_strips`` used, ``min_distance`` [m]
    """
    xs = np.asarray(xs, dtype=np.float64)
    top = np.asarray(top, dtype=np.float64)
    lc = float(_check_positive(capillary_length, "capillary_length"))
    period = float(_check_positive(period, "period"))
    lo, hi = float(_check_finite(face_lo, "face_lo")), float(_check_finite(face_hi, "face_hi"))
    span = period - (hi - lo)
    if not (hi > lo and span > 0):
        raise ValueError(f"need face_lo < face_hi and face_hi - face_lo < period, got "
                         f"{face_lo!r}, {face_hi!r}, {period!r}")
    dmin = 2.0 * lc if min_distance is None else float(
        _check_positive(min_distance, "min_distance"))
    need = tail_fit_min_span(lc, dmin)
    if span < need:
        raise ValueError(f"the reservoir between the plates ({span:.4g} m) is shorter than "
                         f"2 min_distance + 2 l_c = {need:.4g} m: its far-field "
                         "level cannot be fitted (outer level)")
    d1 = np.mod(xs - hi, period)
    d2 = span - d1
    use = (d1 < span) & (np.minimum(d1, d2) >= dmin)
    if np.count_nonzero(use) < 3:
        raise ValueError(f"only {np.count_nonzero(use)} liquid strips at least {dmin} m from "
                         "both plates: cannot fit the outer level")
    basis = np.exp(-d1[use] / lc) + np.exp(-d2[use] / lc)
    B = np.column_stack([np.ones(basis.size), basis])
    coef, *_ = np.linalg.lstsq(B, top[use], rcond=None)
    res = top[use] - B @ coef
    return {"level": float(coef[0]), "amplitude": float(coef[1]),
            "residual_std": float(res.std()), "n_strips": int(np.count_nonzero(use)),
            "min_distance": dmin}


def meniscus_fit(xs, top, slot_x0, slot_x1, dx, margin=1.0):
    """Circular arc through the meniscus strip tops, centre on the slot axis.

    Fits y = y₀ + (1 − √(1 − k² u²))/k, u = x − (x₀ + x₁)/2, to the strip tops inside
    the slot farther than ``margin``·Δx from both plates (the strips at the plates hold
    the contact line's own structure), by least squares in (y₀, k).  k > 0 is a concave
    (wetting) meniscus, k < 0 a convex one; |k| < 2/w, so that the arc spans the slot.

    Parameters
    ----------
    xs, top : (n,) arrays [m], strip centres and liquid tops (as from the strip scan of
        :func:`rise_height`; any strips, those outside the slot are ignored)
    slot_x0, slot_x1 : float [m], the plates' inner faces;  dx : float [m]
    margin : float ≥ 0, strips to leave out next to each plate [Δx]

    Returns
    -------
    dict: ``bottom`` y₀ [m] (absolute), ``curvature`` k [1/m], ``radius`` 1/k [m]
    (signed; inf for a flat meniscus), ``theta_deg`` arccos(k w/2) [deg], ``rms`` of the
    residuals [m], ``n`` strips fitted, ``at_bound``: |k| reached 2/w — the tops are no
    arc that spans the slot (a moving or pinned meniscus), θ and k mean nothing then.
    """
    from scipy.optimize import least_squares

    xs = np.asarray(_check_finite(xs, "xs"), dtype=float).ravel()
    top = np.asarray(_check_finite(top, "top"), dtype=float).ravel()
    if xs.shape != top.shape:
        raise ValueError(f"xs and top must have the same length, got {xs.size} and {top.size}")
    x0 = float(_check_finite(slot_x0, "slot_x0"))
    x1 = float(_check_finite(slot_x1, "slot_x1"))
    dx = float(_check_positive(dx, "dx"))
    m = float(_check_finite(margin, "margin"))
    if m < 0:
        raise ValueError(f"margin must be >= 0, got {margin!r}")
    w = x1 - x0
    if not w > 0:
        raise ValueError(f"slot_x1 must be greater than slot_x0, got width {w}")
    u = xs - 0.5 * (x0 + x1)
    sel = np.abs(u) < 0.5 * w - m * dx
    if np.count_nonzero(sel) < 4:
        raise ValueError(f"only {np.count_nonzero(sel)} strip(s) inside the slot {m} dx clear "
                         "of the plates: need 4 to fit a meniscus")
    u, y = u[sel], top[sel]
    base = float(y.min())  # fit heights above the lowest top: well scaled, whatever y is
    y = y - base
    kmax = 2.0 / w * (1.0 - 1e-9)

    def arc(q):
        y0, k = q
        ku2 = (k * u) ** 2
        # (1 − √(1 − k²u²))/k = k u² / (1 + √(1 − k²u²)): smooth through k = 0
        return y0 + k * u * u / (1.0 + np.sqrt(np.maximum(1.0 - ku2, 0.0))) - y

    sol = least_squares(arc, [0.0, 0.0], bounds=([-np.inf, -kmax], [np.inf, kmax]),
                        x_scale=[dx, 1.0 / w], ftol=1e-12, xtol=1e-12, gtol=1e-12)
    y0, k = float(sol.x[0]) + base, float(sol.x[1])
    return {"bottom": y0, "curvature": k, "radius": 1.0 / k if k != 0 else float("inf"),
            "theta_deg": float(np.degrees(np.arccos(np.clip(0.5 * k * w, -1.0, 1.0)))),
            "rms": float(np.sqrt(np.mean(sol.fun ** 2))), "n": int(u.size),
            "at_bound": bool(abs(k) >= kmax * (1.0 - 1e-6))}


def outer_contact(x_liquid, face_lo, face_hi, dx, level, capillary_length):
    """The outer menisci: where the reservoir meets the plates' outer faces.

    The contact line on the outer face of a single vertical plate stands
    h_c = l_c √(2 (1 − sin θ)) above the far-field level (σ κ = ρ g z integrated once
    along the 2D meniscus, exact; Landau & Lifshitz, Fluid Mechanics §61, problem 1, with
    a² = 2 l_c²), independent of the slot: an apparent contact angle of the
    vertical wall, θ = arcsin(1 − h_c²/2l_c²) (θ > 90° for h_c < 0).  h_c is the liquid's
    top (highest particle + Δx/2) in the strip of width Δx outside each face, above
    ``level``, averaged over both faces.  Returns (h_c [m], θ [deg]; None where h_c >
    √2 l_c or no liquid touches a face).
    """
    x = _check_positions(x_liquid, "x_liquid", min_rows=2)
    dx = float(_check_positive(dx, "dx"))
    lc = float(_check_positive(capillary_length, "capillary_length"))
    lo, hi = float(_check_finite(face_lo, "face_lo")), float(_check_finite(face_hi, "face_hi"))
    tops = []
    for a, b in ((lo - dx, lo), (hi, hi + dx)):
        sel = (x[:, 0] > a) & (x[:, 0] < b)
        if not sel.any():
            return None, None
        tops.append(float(x[sel, 1].max()) + 0.5 * dx - float(level))
    hc = float(np.mean(tops))
    s = 1.0 - hc * hc / (2.0 * lc * lc)
    if s < -1.0:
        return hc, None
    th = float(np.degrees(np.arcsin(s)))
    return hc, (th if hc >= 0 else 180.0 - th)


def rise_height(x_liquid, slot_x0, slot_x1, dx, outside=None, *, centre_halfwidth=1.5,
                tail=None):
    """Heights of a capillary column in a 2D slot, relative to the outer level [m].

    1. Outer level: the liquid's top (highest particle + Δx/2) in vertical strips of
       width Δx, averaged over the strips in the ``outside`` x-ranges; or, with
       ``tail``, the far-field level fitted by :func:`outer_level_fit` (the plates'
       outer menisci removed).
    2. Meniscus bottom: the same top, averaged over the strips within
       ``centre_halfwidth``·Δx of the slot centre (x0 + x1)/2.
    3. Mean column height: the mean over the strips inside the slot of their top,
       minus the outer level (signed: negative for a depression).
    3'. Area height: liquid area between the plates above the outer level, each
       particle a Δx × Δx cell (the part of its cell above the level counts), divided
       by w = x1 − x0; signed, so a depression (θ > 90°) gives the missing area
       below the level as a negative height.  The slot is assumed full of liquid below
       its lowest surface point.  Slot fill: particles per Δx² in the column between
       the outer level and the meniscus bottom (2Δx clear of both; None when that band is
       thinner than 4Δx), 1 for the lattice.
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
    tail : dict, optional
        ``face_lo``, ``face_hi``, ``period``, ``capillary_length`` (and optionally
        ``min_distance``) for :func:`outer_level_fit`; the heights are then measured from
        the fitted far-field level.

    Returns
    -------
    dict with keys
        ``outer_level`` (absolute height [m]), ``outer_level_std`` (spread over the
        outside strips, or about the tail fit [m]), ``outer_level_mean`` (the mean
        over the ``outside`` strips [m]), ``tail_amplitude`` (A [m], None without
        ``tail``), ``meniscus_bottom``, ``mean_column``, ``area_height``,
        ``contact_line`` (relative to the outer level [m]), ``slot_fill`` (-),
        ``width`` [m].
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
    level_mean = float(top[out].mean())
    level, level_std, amplitude = level_mean, float(top[out].std()), None
    if tail is not None:
        fit = outer_level_fit(xs, top, **tail)
        level, level_std, amplitude = fit["level"], fit["residual_std"], fit["amplitude"]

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
    area_height = float(above.sum() * dx / w) - (level - y_ref)
    mean_column = float(slot_tops.mean()) - level
    lo, hi = level + 2.0 * dx, float(slot_tops.min()) - 2.0 * dx
    fill = None
    if hi - lo >= 4.0 * dx:
        band = inside & (x[:, 1] >= lo) & (x[:, 1] < hi)
        fill = float(np.count_nonzero(band) * dx * dx / (w * (hi - lo)))

    walls = ((xs >= x0) & (xs <= x0 + dx)) | ((xs >= x1 - dx) & (xs <= x1))
    contact = float(top[walls].mean()) - level if walls.any() else float("nan")
    return {"outer_level": level, "outer_level_std": level_std, "outer_level_mean": level_mean,
            "tail_amplitude": amplitude, "meniscus_bottom": bottom,
            "mean_column": mean_column, "area_height": area_height, "slot_fill": fill,
            "contact_line": contact, "width": w}


def relaxation_fit(runs, t0=0.0):
    """Joint relaxation fit of capillary columns of one setting started at different
    heights: e_k(t) = e_eq + A_k exp(−(t − t0)/τ) for t ≥ t0, one e_eq and τ for all runs.

    ``runs``: [(t [s], e)] with e the height error h/h_Jurin − 1 of each frame.  A
    column free to move approaches its equilibrium viscously, Δh ∝ exp(−t/τ) with
    τ ≈ 12 μ h/(ρ g w²) in a no-slip slot; a column held by a yield stress does not (τ
    runs away, the residual grows).  Returns dict e_eq, e_eq_se, tau_s, tau_se_s (standard
    errors from the Jacobian, scaled by the residual), rms_residual, t0.  An estimate of
    where the runs are heading, not a measurement of where they are.
    """
    from scipy.optimize import least_squares

    t0 = float(t0)
    data = []
    for t, e in runs:
        t, e = np.asarray(t, float), np.asarray(e, float)
        if t.shape != e.shape or t.ndim != 1:
            raise ValueError("each run must be two 1-D arrays of equal length (t, e)")
        _check_finite(t, "t")
        _check_finite(e, "e")
        keep = t >= t0
        if keep.sum() < 3:
            raise ValueError(f"fewer than 3 frames at t >= t0 = {t0} s in a run")
        data.append((t[keep] - t0, e[keep]))
    if len(data) < 1:
        raise ValueError("no runs")

    def resid(p):
        tau = math.exp(p[1])
        return np.concatenate([p[0] + a * np.exp(-t / tau) - e
                               for (t, e), a in zip(data, p[2:])])

    span = max(t[-1] for t, _ in data)
    p0 = [np.mean([e[-1] for _, e in data]), math.log(max(span, 1e-9) / 2)]
    p0 += [e[0] - e[-1] for _, e in data]
    r = least_squares(resid, p0)
    dof = max(1, len(r.fun) - len(r.x))
    s2 = float(r.fun @ r.fun) / dof
    cov = np.linalg.pinv(r.jac.T @ r.jac) * s2
    tau = math.exp(r.x[1])
    return {"e_eq": float(r.x[0]), "e_eq_se": float(math.sqrt(cov[0, 0])),
            "tau_s": tau, "tau_se_s": float(tau * math.sqrt(cov[1, 1])),
            "rms_residual": float(math.sqrt(s2)), "t0": t0}

