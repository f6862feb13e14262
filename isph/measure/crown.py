r"""Splash-crown metrics (paper §3.4, Figs. 11–14).

Array-level functions on plain numpy arrays, SI units, z vertical, the impact axis the
vertical line through ``centre`` = (x_c, y_c).  Along periodic horizontal axes (period
``period``, the trough side L) horizontal offsets use the minimum image.

* :func:`cylindrical` — r, θ, z about the impact axis.
* :func:`section` — the particles of a vertical plane through the axis (a slab of
  half-width ``half_width``), with the signed in-plane coordinate s.
* :func:`base_radii` — inner, outer and mean radius of the crown wall at its base on one
  half-plane (Fig. 13a: r_in, r_out, r_mean).  The base is the height ``z_base`` (default
  in :func:`measure_crown`: 1.5 h_f, half a film thickness above the undisturbed film).
  Particles within ``band`` of it, ordered by s, are split into clusters wherever two
  consecutive ones are more than ``gap`` apart; the outermost cluster is the wall.
  r_out = its largest s + Δx/2, r_in = its smallest s − Δx/2.  While that cluster still
  reaches the axis (the drop has not drained into a lamella, no hollow at the base),
  r_in and r_mean are undefined (NaN).
* :func:`rim_position` — the top of the crown wall on a half-plane: the highest particle
  outward of r_in (Fig. 13a, red markers).
* :func:`rim_height_profile`, :func:`azimuthal_spectrum`, :func:`finger_count` — the rim
  height H(θ) (highest particle per azimuthal bin outward of the base), its one-sided
  Fourier amplitudes (A cos mθ → amplitude A at m), the dominant mode m ≥ ``m_min``
  (= number of fingers) and the number of crests of the low-passed profile.
* :func:`power_law_fit` — log–log least squares r_b/D = k t̂^n, t̂ = (t − t₀)V/D, with
  the standard error of n, a 95 % interval (Student t) and the spread of n over
  sub-windows (Fig. 13b; Yarin & Weiss 1995 predict n = 1/2, the paper fits 0.482).
* :func:`pick_surface_particles`, :func:`trajectory` — material points of the initial
  film surface and their radial, azimuthal and vertical displacement (Fig. 14).
* :func:`surface_mask` — free-surface particles by neighbour deficiency (Fig. 12 arrows).
* :func:`run_speed`, :func:`project_run` — particle-steps/s of a run and the projected
  cost (steps, wall time, memory) of the paper-resolution run.

:func:`measure_crown` applies them to a run file (``isph measure crown FILE``); the
``plot_*`` functions draw Figs. 11–14 (matplotlib imported on use).

Time origin: t₀ = gap/V, the moment the drop's lowest point would touch the undisturbed
film surface.
"""
from __future__ import annotations

import math

import numpy as np

# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------


def _arr(a, name, ndim=None, cols=None):
    try:
        a = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numeric") from None
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {a.shape}")
    if cols is not None and a.shape[-1] != cols:
        raise ValueError(f"{name} must have {cols} columns, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


def _pos(v, name):
    v = float(v)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    return v


def _offsets(x, centre, period):
    x = _arr(x, "x", ndim=2)
    if x.shape[1] != 3:
        raise ValueError(f"x must be (N, 3), got shape {x.shape}")
    c = _arr(centre, "centre", ndim=1, cols=2)
    d = x[:, :2] - c
    if period is not None:
        L = _pos(period, "period")
        d = d - L * np.floor(d / L + 0.5)
    return d, x[:, 2]


# --------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------


def cylindrical(x, centre, period=None):
    """(r, θ, z) of positions x (N, 3) about the vertical axis through centre (2,) [m].

    θ ∈ (−π, π] from the +x direction; minimum image when ``period`` (L) is given."""
    d, z = _offsets(x, centre, period)
    return np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0]), z


def section(x, centre, half_width, angle=0.0, period=None):
    """Vertical plane through the axis at azimuth ``angle`` [rad].

    Returns (mask, s, e): particles within ``half_width`` [m] of the plane, their signed
    in-plane coordinate s [m] (s > 0 on the θ = angle side) and the in-plane unit vector
    e (3,), so that the in-plane velocity is (v·e, v_z)."""
    half_width = _pos(half_width, "half_width")
    d, _ = _offsets(x, centre, period)
    e = np.array([math.cos(angle), math.sin(angle)])
    nrm = np.array([-e[1], e[0]])
    s = d @ e
    mask = np.abs(d @ nrm) < half_width
    return mask, s, np.array([e[0], e[1], 0.0])


def _clusters(s, gap):
    """Split sorted values s into runs whose consecutive gaps are <= gap: (start, stop)."""
    if len(s) == 0:
        return []
    breaks = np.nonzero(np.diff(s) > gap)[0]
    starts = np.concatenate([[0], breaks + 1])
    stops = np.concatenate([breaks + 1, [len(s)]])
    return list(zip(starts, stops))


def base_radii(s, z, z_base, dx, band=None, gap=None):
    """Crown wall at its base on one half-plane: (r_in, r_out, r_mean) [m].

    s: radial in-plane coordinates (≥ 0) of the section's fluid particles on one side;
    z: their heights; z_base: base height [m]; dx: particle spacing.  ``band``
    (half-width of the height band, default 0.75 Δx) and ``gap`` (largest spacing
    inside one cluster, default 2.5 Δx).  r_in = r_mean = NaN while the wall's cluster
    reaches the axis; all NaN when no particle is at the base height.
    """
    s = _arr(s, "s", ndim=1)
    z = _arr(z, "z", ndim=1)
    if s.shape != z.shape:
        raise ValueError("s and z must have the same length")
    dx = _pos(dx, "dx")
    band = 0.75 * dx if band is None else _pos(band, "band")
    gap = 2.5 * dx if gap is None else _pos(gap, "gap")
    sel = np.sort(s[np.abs(z - z_base) <= band])
    cl = _clusters(sel, gap)
    if not cl:
        return math.nan, math.nan, math.nan
    a, b = cl[-1]
    r_out = float(sel[b - 1] + 0.5 * dx)
    lo = float(sel[a])
    if lo <= gap:
        return math.nan, r_out, math.nan
    r_in = lo - 0.5 * dx
    return r_in, r_out, 0.5 * (r_in + r_out)


def rim_position(s, z, r_in, dx):
    """Top of the crown wall on one half-plane: (s, z) of the highest particle with
    s ≥ r_in − Δx.  NaN when r_in is undefined or no particle qualifies."""
    s = _arr(s, "s", ndim=1)
    z = _arr(z, "z", ndim=1)
    if not math.isfinite(r_in):
        return math.nan, math.nan
    m = s >= r_in - dx
    if not np.any(m):
        return math.nan, math.nan
    k = np.argmax(np.where(m, z, -np.inf))
    return float(s[k]), float(z[k])


# --------------------------------------------------------------------------------------
# fingers
# --------------------------------------------------------------------------------------


def rim_height_profile(r, theta, z, r_min, z_min, nbins=128):
    """Rim height H(θ) [m]: the highest particle per azimuthal bin among those with
    r ≥ r_min and z ≥ z_min.  Empty bins are filled by periodic linear interpolation;
    raises ValueError when fewer than half the bins hold a particle (no crown).
    Returns (θ bin centres, H)."""
    r = _arr(r, "r", ndim=1)
    theta = _arr(theta, "theta", ndim=1)
    z = _arr(z, "z", ndim=1)
    nbins = int(nbins)
    if nbins < 8:
        raise ValueError(f"nbins must be >= 8, got {nbins}")
    m = (r >= r_min) & (z >= z_min)
    k = np.floor((theta[m] + math.pi) / (2 * math.pi) * nbins).astype(int) % nbins
    H = np.full(nbins, -np.inf)
    np.maximum.at(H, k, z[m])
    centres = -math.pi + (np.arange(nbins) + 0.5) * 2 * math.pi / nbins
    ok = np.isfinite(H)
    if ok.sum() < nbins / 2:
        raise ValueError(f"rim height: only {int(ok.sum())} of {nbins} azimuthal bins hold "
                         "a crown particle")
    if not np.all(ok):
        H = np.interp(centres, centres[ok], H[ok], period=2 * math.pi)
    return centres, H


def azimuthal_spectrum(H):
    """One-sided amplitude spectrum of a periodic profile sampled on equal θ bins:
    A[m] for m = 0..n//2, normalised so that A cos(mθ) gives A[m] = A (A[0]: mean)."""
    H = _arr(H, "H", ndim=1)
    n = len(H)
    c = np.fft.rfft(H) / n
    A = 2.0 * np.abs(c)
    A[0] = abs(c[0])
    if n % 2 == 0:
        A[-1] = abs(c[-1])
    return A


def finger_count(H, m_min=2, m_max=None):
    """Number of fingers from the rim-height profile H(θ).

    Returns dict: ``mode`` (dominant m in [m_min, m_max] of :func:`azimuthal_spectrum`),
    its ``amplitude`` [m], ``relative_amplitude`` (amplitude / mean height),
    ``contrast`` (amplitude over the next-largest mode in range), the next ``modes``
    by amplitude, and ``crests``: local maxima of H low-passed to m ≤ 2·mode.
    """
    H = _arr(H, "H", ndim=1)
    A = azimuthal_spectrum(H)
    n_half = len(A) - 1
    m_max = n_half if m_max is None else min(int(m_max), n_half)
    if not 1 <= m_min <= m_max:
        raise ValueError(f"need 1 <= m_min <= m_max, got {m_min}, {m_max}")
    ms = np.arange(m_min, m_max + 1)
    order = ms[np.argsort(A[ms])[::-1]]
    mode = int(order[0])
    nxt = float(A[order[1]]) if len(order) > 1 else 0.0
    # crests of the low-passed profile
    c = np.fft.rfft(H)
    c[min(2 * mode, n_half) + 1:] = 0.0
    Hs = np.fft.irfft(c, len(H))
    crest = (Hs > np.roll(Hs, 1)) & (Hs >= np.roll(Hs, -1)) & (Hs > Hs.mean())
    return {"mode": mode, "amplitude": float(A[mode]),
            "relative_amplitude": float(A[mode] / A[0]) if A[0] > 0 else math.nan,
            "contrast": float(A[mode] / nxt) if nxt > 0 else math.inf,
            "modes": [int(m) for m in order[:5]], "crests": int(crest.sum())}


# --------------------------------------------------------------------------------------
# power law
# --------------------------------------------------------------------------------------


def power_law_fit(t_hat, y, t_min=None, t_max=None):
    """Least-squares fit of log y = log k + n log t̂ over t_min ≤ t̂ ≤ t_max.

    Returns dict: exponent n, its standard error (from the residuals), a 95 % interval
    (Student t), prefactor k, the points used, the rms log residual, and the spread of
    n over the first and last two thirds of the window (``exponent_windows``).
    Points with non-finite or non-positive values are dropped; needs ≥ 4 points."""
    from scipy import stats

    t_hat = np.asarray(t_hat, dtype=float)
    y = np.asarray(y, dtype=float)
    if t_hat.shape != y.shape or t_hat.ndim != 1:
        raise ValueError("t_hat and y must be 1-D arrays of equal length")
    m = np.isfinite(t_hat) & np.isfinite(y) & (t_hat > 0) & (y > 0)
    if t_min is not None:
        m &= t_hat >= t_min
    if t_max is not None:
        m &= t_hat <= t_max
    lt, ly = np.log(t_hat[m]), np.log(y[m])
    npts = len(lt)
    if npts < 4:
        raise ValueError(f"power-law fit needs at least 4 valid points, got {npts}")

    def fit(a, b):
        A = np.stack([np.ones_like(a), a], axis=1)
        coef, *_ = np.linalg.lstsq(A, b, rcond=None)
        res = b - A @ coef
        dof = len(a) - 2
        s2 = float(res @ res) / dof if dof > 0 else math.nan
        cov = s2 * np.linalg.inv(A.T @ A)
        return coef, math.sqrt(cov[1, 1]), res

    coef, se, res = fit(lt, ly)
    tq = float(stats.t.ppf(0.975, npts - 2))
    k3 = max(4, int(math.ceil(2 * npts / 3)))
    windows = [float(fit(lt[:k3], ly[:k3])[0][1]), float(fit(lt[-k3:], ly[-k3:])[0][1])]
    return {"exponent": float(coef[1]), "exponent_stderr": se,
            "exponent_ci95": [float(coef[1] - tq * se), float(coef[1] + tq * se)],
            "prefactor": float(math.exp(coef[0])), "n_points": npts,
            "t_hat_range": [float(t_hat[m].min()), float(t_hat[m].max())],
            "rms_log_residual": float(np.sqrt(np.mean(res ** 2))),
            "exponent_windows": windows}


# --------------------------------------------------------------------------------------
# material points, free surface
# --------------------------------------------------------------------------------------


def pick_surface_particles(x, fluid, centre, film_top, radii, dx, angle=0.0, period=None):
    """Indices of the fluid particles of the top film layer (film_top − Δx < z < film_top)
    nearest to the points at distance ``radii`` [m] from the axis at azimuth ``angle``."""
    x = _arr(x, "x", ndim=2)
    d, z = _offsets(x, centre, period)
    cand = np.nonzero(np.asarray(fluid, bool) & (z < film_top) & (z > film_top - dx))[0]
    if len(cand) == 0:
        raise ValueError("no fluid particle in the top film layer")
    e = np.array([math.cos(angle), math.sin(angle)])
    out = []
    for R in radii:
        k = np.argmin(((d[cand] - R * e) ** 2).sum(1))
        out.append(int(cand[k]))
    return out


def trajectory(xs, centre, period=None):
    """Displacements of one material point from positions xs (T, 3) over time.

    Returns dict of arrays: r, θ (unwrapped, relative to the start), z, and
    dr = r − r₀, dz = z − z₀ [m], dθ [rad]."""
    xs = _arr(xs, "xs", ndim=2)
    r, th, z = cylindrical(xs, centre, period)
    th = np.unwrap(th)
    return {"r": r, "theta": th, "z": z, "dr": r - r[0], "dtheta": th - th[0], "dz": z - z[0]}


def surface_mask(x, dx, evaluate=None, period=None, radius=math.sqrt(7.0), fraction=0.75):
    """Free-surface particles: fewer than ``fraction`` × the full-lattice number of
    neighbours within ``radius``·Δx (all particles counted, walls included, so the film
    bottom is not a surface).  The default radius √7 Δx lies midway between two shells
    of the cubic lattice (√6 and √8), so a mildly strained lattice keeps its count.  ``evaluate``: boolean mask of the particles to classify
    (default all); ``period``: L of the periodic x and y axes.  Returns a bool array."""
    from scipy.spatial import cKDTree

    x = _arr(x, "x", ndim=2)
    dx = _pos(dx, "dx")
    rad = radius * dx
    n = int(math.ceil(radius)) + 1
    g = np.arange(-n, n + 1)
    G = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    full = int(np.sum((G ** 2).sum(1) <= radius * radius)) - 1
    ev = np.ones(len(x), bool) if evaluate is None else np.asarray(evaluate, bool)
    y = x.copy()
    if period is not None:
        L = _pos(period, "period")
        y[:, :2] = np.mod(y[:, :2], L)
        zlo = y[:, 2].min()
        y[:, 2] -= zlo
        box = [L, L, 4.0 * (y[:, 2].max() + rad) + 1.0]
        tree = cKDTree(y, boxsize=box)
    else:
        tree = cKDTree(y)
    cnt = np.zeros(len(x), dtype=int)
    idx = np.nonzero(ev)[0]
    cnt[idx] = tree.query_ball_point(y[idx], rad + 1e-9 * dx, return_length=True) - 1
    return ev & (cnt < fraction * full)


# --------------------------------------------------------------------------------------
# run files
# --------------------------------------------------------------------------------------


def scene_geometry(cfg):
    """Geometry of a splash_crown run from its resolved (nested) config: D, V, Δx, L,
    centre, film thickness and top, gap, t₀ — as the scene built it."""
    from ..scenes.splash_crown import n_cells

    g, num = cfg["geometry"], cfg["numerics"]
    dx = float(num["dx"])
    L = n_cells(g["trough_width"], dx) * dx
    nz = int(math.floor(g["film_thickness"] / dx + 1e-9))
    gap = g.get("gap")
    gap = dx if gap is None else float(gap)
    V = float(cfg["initial"]["impact_velocity"])
    return {"D": float(g["drop_diameter"]), "V": V, "dx": dx, "L": L,
            "centre": [0.5 * L, 0.5 * L], "film_thickness": nz * dx, "film_top": nz * dx,
            "gap": gap, "t0": gap / V, "h": float(num["h_ratio"]) * dx}


def frame_metrics(x, fluid, geo, z_base, plane_angle=0.0, nbins=None):
    """Base radii and rim on both half-planes of the plane at ``plane_angle``, and the
    azimuthal finger analysis, for one frame (positions x, fluid mask)."""
    dx, L, c = geo["dx"], geo["L"], geo["centre"]
    xf = x[fluid]
    mask, s, _ = section(xf, c, dx, plane_angle, L)
    out = {}
    for side, sgn in (("pos", 1.0), ("neg", -1.0)):
        m = mask & (sgn * s > 0)
        ss, zz = sgn * s[m], xf[m, 2]
        r_in, r_out, r_mean = base_radii(ss, zz, z_base, dx)
        rim = rim_position(ss, zz, r_in, dx)
        out[side] = {"r_in": r_in, "r_out": r_out, "r_mean": r_mean,
                     "rim_r": rim[0], "rim_z": rim[1]}
    for k in ("r_in", "r_out", "r_mean", "rim_r", "rim_z"):
        v = [out["pos"][k], out["neg"][k]]
        out[k] = float(np.mean(v)) if all(math.isfinite(q) for q in v) else math.nan
    out["fingers"] = None
    r_in = np.nanmean([out["pos"]["r_in"], out["neg"]["r_in"]]) \
        if any(math.isfinite(out[s]["r_in"]) for s in ("pos", "neg")) else math.nan
    if math.isfinite(r_in):
        r, th, z = cylindrical(xf, c, L)
        if nbins is None:
            # about one particle spacing per bin along the rim, a power of two in
            # 128..512 (so that modes up to nbins/4 >= 32 are resolved)
            nb = 2 * math.pi * r_in / dx
            nbins = int(min(512, max(128, 2 ** round(math.log2(max(nb, 1.0))))))
        try:
            th_c, H = rim_height_profile(r, th, z, r_in - dx, z_base, nbins)
            fc = finger_count(H, m_min=2, m_max=nbins // 4)
            fc["nbins"] = nbins
            fc["mean_height"] = float(H.mean())
            fc["spectrum"] = [float(a) for a in azimuthal_spectrum(H)[: min(65, nbins // 2 + 1)]]
            out["fingers"] = fc
        except ValueError:
            pass
    return out


def _nan_to_none(o):
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _nan_to_none(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_nan_to_none(v) for v in o]
    if isinstance(o, np.generic):
        return _nan_to_none(o.item())
    return o


def _fit_window(t_hat, y, L, fit_range, t_min=0.1):
    """Default fit window: from t̂ = t_min (or the first defined value) to the frame of
    the largest radius while it stays below 0.45 L (then the crown meets the film wave
    of its periodic images)."""
    if fit_range is not None:
        return fit_range
    ok = np.isfinite(y) & (t_hat >= t_min) & (y < 0.45 * L)
    if ok.sum() < 4:
        raise ValueError(f"radius defined at {int(ok.sum())} usable frame(s), fewer than 4")
    k = int(np.argmax(np.where(ok, y, -np.inf)))
    return float(t_hat[ok].min()), float(t_hat[k])


def measure_crown(path, plane_angle=0.0, base_height=1.5, tracked_radii=(0.6, 0.9),
                  fit_range=None, min_points=5, every=1):
    """Crown metrics of a splash_crown run file (``isph measure crown FILE``).

    base_height: base level z_b in film thicknesses above the wall (1.5: half a film
    thickness above the undisturbed surface); tracked_radii: initial radii of the two
    material points of Fig. 14, in drop diameters, on the θ = plane_angle ray;
    fit_range: (t̂_min, t̂_max) of the power-law fits (default :func:`_fit_window`:
    t̂ ≥ 0.1 up to the largest radius below 0.45 L).  Each of r_mean, r_out and r_in is
    fitted over the frames where it is defined (``fits``); the headline ``fit`` is that
    of r_mean when it has at least ``min_points`` points, else that of r_out (r_in and
    r_mean need a hollow crown, which forms only once the drop has drained, t̂ ≳ 0.5),
    and says which in ``fit_on``; ``exponent_t0_zero`` / ``exponent_t0_double`` refit
    it with the time origin at release / at 2 gap/V (a systematic of the exponent).  Returns a JSON-able dict (NaN → null)."""
    from ..io import read_config, read_frames
    from ..kinds import FLUID
    from .core import measure_status

    cfg = read_config(path)
    if cfg.get("scene") != "splash_crown":
        raise ValueError(f"{path} is a {cfg.get('scene')!r} run, not splash_crown")
    geo = scene_geometry(cfg)
    D, V, dx, L, c = geo["D"], geo["V"], geo["dx"], geo["L"], geo["centre"]
    z_base = base_height * geo["film_thickness"]
    series = {k: [] for k in ("t", "t_hat", "r_in", "r_out", "r_mean", "rim_r", "rim_z",
                              "r_in_pos", "r_out_pos", "r_in_neg", "r_out_neg",
                              "fingers", "finger_rel_amplitude", "max_speed")}
    tracked_ids, track_x, last_fingers = None, [], None
    for fr in read_frames(path, every=every):
        fluid = fr.kind == FLUID
        if tracked_ids is None:
            radii = [q * D for q in tracked_radii]
            rows = pick_surface_particles(fr.x, fluid, c, geo["film_top"], radii, dx,
                                          plane_angle, L)
            tracked_ids = fr.id[rows].copy()
        if not np.array_equal(fr.id[rows], tracked_ids):  # particles were reordered
            rows = [int(np.nonzero(fr.id == i)[0][0]) for i in tracked_ids]
        track_x.append(fr.x[rows].copy())
        fm = frame_metrics(fr.x, fluid, geo, z_base, plane_angle)
        th = max(fr.t - geo["t0"], 0.0) * V / D
        series["t"].append(fr.t)
        series["t_hat"].append(th)
        for k in ("r_in", "r_out", "r_mean", "rim_r", "rim_z"):
            series[k].append(fm[k])
        for side in ("pos", "neg"):
            series[f"r_in_{side}"].append(fm[side]["r_in"])
            series[f"r_out_{side}"].append(fm[side]["r_out"])
        f = fm["fingers"]
        series["fingers"].append(f["mode"] if f else None)
        series["finger_rel_amplitude"].append(f["relative_amplitude"] if f else math.nan)
        series["max_speed"].append(float(np.linalg.norm(fr.v[fluid], axis=1).max()))
        if f:
            last_fingers = dict(f, t=fr.t, t_hat=th)
    if not series["t"]:
        raise ValueError(f"{path} holds no complete frame")
    t_hat = np.array(series["t_hat"])
    fits, errors = {}, {}
    for key in ("r_mean", "r_out", "r_in"):
        y = np.array(series[key], dtype=float)
        try:
            fits[key] = power_law_fit(t_hat, y / D, *_fit_window(t_hat, y, L, fit_range))
        except ValueError as e:
            errors[key] = str(e)
    fit_on = "r_mean" if "r_mean" in fits and fits["r_mean"]["n_points"] >= min_points \
        else ("r_out" if "r_out" in fits else None)
    fit = dict(fits[fit_on], fit_on=fit_on) if fit_on else None
    if fit is not None:
        for key in ("r_mean", "r_out", "r_in"):
            fit[f"exponent_{key}"] = fits[key]["exponent"] if key in fits else None
            fit[f"exponent_{key}_stderr"] = fits[key]["exponent_stderr"] if key in fits \
                else None
    if fit is not None:
        # the time origin is a systematic: t0 = gap/V (kinematic contact) by default;
        # refit the same frames with t0 = 0 (release; the kernels already overlap) and
        # t0 = 2 gap/V
        y = np.array(series[fit_on], dtype=float) / D
        t = np.array(series["t"])
        lo, hi = fit["t_hat_range"]
        for name, t0 in (("exponent_t0_zero", 0.0), ("exponent_t0_double", 2 * geo["t0"])):
            sh = (geo["t0"] - t0) * V / D
            fit[name] = power_law_fit((t - t0) * V / D, y, lo + sh - 1e-9,
                                      hi + sh + 1e-9)["exponent"]
    fit_error = None if fit else "; ".join(f"{k}: {v}" for k, v in errors.items())
    txs = np.array(track_x)  # (T, 2, 3)
    traj = {}
    for k, q in enumerate(tracked_radii):
        tr = trajectory(txs[:, k, :], c, L)
        traj[f"p{k + 1}"] = {"id": int(tracked_ids[k]), "r0_over_D": float(tr["r"][0] / D),
                             "dr": tr["dr"].tolist(), "dtheta": tr["dtheta"].tolist(),
                             "dz": tr["dz"].tolist()}
    out = {"D": D, "V": V, "dx": dx, "trough_width": L, "t0": geo["t0"], "z_base": z_base,
           "plane_angle": plane_angle, "series": series, "fit": fit, "fits": fits,
           "fit_error": fit_error,
           "fingers_last": last_fingers, "tracked": traj, **measure_status(path)}
    return _nan_to_none(out)


# --------------------------------------------------------------------------------------
# speed and the cost of the paper run
# --------------------------------------------------------------------------------------


def run_speed(timings, log, n_particles, n_fluid):
    """Speed of a run from its phase timings [s] (``Simulation.timings.seconds``, also in
    the JSON that ``isph run`` prints) and its per-step log (``read_meta(...)["log"]``).

    The initial projection (one neighbour build, force and PPE solve before step 1)
    counts as one step.  Returns steps, wall time (sum of phases) and its fraction per
    phase, particle-steps/s (all particles and fluid only), and the mean PPE iterations
    and neighbours (per fluid particle)."""
    steps = int(log["step"][-1]) if len(log.get("step", [])) else 0
    wall = float(sum(timings.values()))
    n_eff = steps + 1
    return {"steps": steps, "wall_s": wall, "s_per_step": wall / n_eff,
            "particles": int(n_particles), "fluid_particles": int(n_fluid),
            "particle_steps_per_s": n_particles * n_eff / wall if wall > 0 else math.nan,
            "fluid_particle_steps_per_s": n_fluid * n_eff / wall if wall > 0 else math.nan,
            "phase_fraction": {k: (v / wall if wall > 0 else math.nan)
                               for k, v in timings.items()},
            "phase_s_per_step": {k: v / n_eff for k, v in timings.items()},
            "ppe_iterations_mean": float(np.mean(log["ppe_iterations"])) if steps else math.nan,
            "neighbours_mean": float(np.mean(log["neighbours_mean"])) if steps else math.nan,
            "max_speed": float(np.max(log["max_speed"])) if steps else math.nan}


def project_run(bench, ref, target, threads=32, efficiency=(0.25, 0.75), rss_bench_mb=None,
                rss_base_mb=250.0, cpu_per_wall=None):
    """Cost of a long run (``target``) from a short run at its resolution (``bench``) and
    a complete run at another resolution (``ref``, for the time-step history).

    bench: :func:`run_speed` of the short run, plus ``bench["ppe_iterations_first"]``
    (its mean PPE iterations).  ref: dict with ``t`` and ``dt`` (per-step log), ``h``,
    ``ppe_iterations`` (per-step log).  target: dict with ``particles``,
    ``fluid_particles``, ``h``, ``t_end``.

    Model, stated so that it can be argued with:
    * steps: the reference's Δt(t), scaled by h_target/h_ref (the velocity limit of
      Eq. 10 dominates), up to t_end; beyond the reference's end at its last Δt;
    * time per fluid particle-step: the bench's, with the PPE-solve share scaled by the
      reference's mean PPE iterations over the mean of its first ``bench.steps``
      (the bench sees only the free fall before contact);
    * threads: perfect scaling divided by a parallel efficiency in ``efficiency``
      (not measured here — a 2-core machine; the PPE's CSR mat-vec is bound by memory
      bandwidth, so 25–75 % on 32 cores is assumed);
    * a shared machine: with ``cpu_per_wall`` (the bench's CPU time over its wall time,
      < 1 when other jobs took part of the core) the wall times are also given for a
      dedicated core (``*_dedicated``);
    * memory: the bench's peak RSS above ``rss_base_mb`` scaled by the number of
      neighbour pairs (the CSR list and PPE coefficients dominate), and an estimate
      from the arrays: 12 B per pair ×2 (old and new list coexist) + 400 B a particle.
    """
    t = np.asarray(ref["t"], float)
    dt = np.asarray(ref["dt"], float)
    scale = target["h"] / ref["h"]
    t_end = float(target["t_end"])
    m = t <= t_end
    steps = float(np.sum(m)) / scale
    if t_end > t[-1]:
        steps += (t_end - t[-1]) / (dt[-1] * scale)
    it = np.asarray(ref["ppe_iterations"], float)
    k = max(1, int(bench["steps"]))
    it_ratio = float(it.mean() / it[:k].mean()) if it[:k].mean() > 0 else 1.0
    ph = dict(bench["phase_s_per_step"])
    nf_b = bench["fluid_particles"]
    solve = ph.pop("ppe_solve", 0.0)
    out_s = ph.pop("output", 0.0)
    per_fp = (sum(ph.values()) + solve * it_ratio) / nf_b  # s per fluid particle-step
    s_step = per_fp * target["fluid_particles"]
    wall1 = steps * s_step
    pairs_b = bench["neighbours_mean"] * nf_b
    pairs_t = bench["neighbours_mean"] * target["fluid_particles"]
    mem_est = (2 * 12.0 * pairs_t + 400.0 * target["particles"]) / 2 ** 20 + rss_base_mb
    mem_rss = None
    if rss_bench_mb is not None:
        mem_rss = rss_base_mb + (rss_bench_mb - rss_base_mb) * pairs_t / pairs_b
    lo, hi = efficiency
    return {"particles": int(target["particles"]), "fluid_particles":
            int(target["fluid_particles"]), "steps": steps, "s_per_step_1thread": s_step,
            "s_per_fluid_particle_step": per_fp, "ppe_iteration_factor": it_ratio,
            "output_s_per_step_bench": out_s,
            "wall_s_1thread": wall1, "threads": int(threads),
            "efficiency_range": [lo, hi],
            "wall_s_threads": [wall1 / (threads * hi), wall1 / (threads * lo)],
            "neighbour_pairs": pairs_t, "memory_mb_estimate": mem_est,
            "memory_mb_from_bench_rss": mem_rss,
            "frame_mb": target["particles"] * (4 * 3 * 8 + 2 * 8 + 1 + 8) / 2 ** 20,
            "cpu_per_wall": cpu_per_wall,
            "wall_s_1thread_dedicated": wall1 * cpu_per_wall if cpu_per_wall else None,
            "wall_s_threads_dedicated": [wall1 * cpu_per_wall / (threads * hi),
                                         wall1 * cpu_per_wall / (threads * lo)]
            if cpu_per_wall else None}


# --------------------------------------------------------------------------------------
# figures (matplotlib on use)
# --------------------------------------------------------------------------------------


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_snapshots(frames, geo, path, vmax=None, max_points=60000, seed=0):
    """Fig. 11: for each frame a 3D view (subsampled fluid particles) and a top view,
    coloured by speed |v| [m/s]."""
    plt = _plt()
    n = len(frames)
    fig = plt.figure(figsize=(3.2 * n, 6.2))
    rng = np.random.default_rng(seed)
    vmax = vmax or 1.2 * geo["V"]
    c, L, D = geo["centre"], geo["L"], geo["D"]
    sc = None
    for k, fr in enumerate(frames):
        f = fr.kind == 0
        x = fr.x[f]
        d, z = _offsets(x, c, L)
        sp = np.linalg.norm(fr.v[f], axis=1)
        sel = np.arange(len(x))
        if len(sel) > max_points:
            sel = np.sort(rng.choice(len(x), max_points, replace=False))
        ax = fig.add_subplot(2, n, k + 1, projection="3d")
        o = np.argsort(-d[sel, 1])  # draw far particles first
        s = sel[o]
        sc = ax.scatter(d[s, 0] / D, d[s, 1] / D, z[s] / D, c=sp[s], s=0.3, cmap="viridis",
                        vmin=0, vmax=vmax, depthshade=False, linewidths=0)
        ax.set_xlim(-L / (2 * D), L / (2 * D))
        ax.set_ylim(-L / (2 * D), L / (2 * D))
        ax.set_zlim(0, 1.2)
        ax.set_box_aspect((L / D, L / D, 1.2))
        ax.view_init(elev=25, azim=-60)
        ax.set_title(f"t̂ = {(fr.t - geo['t0']) * geo['V'] / D:.2f}", fontsize=9)
        ax.tick_params(labelsize=6)
        ax2 = fig.add_subplot(2, n, n + k + 1)
        o = np.argsort(z)
        ax2.scatter(d[o, 0] / D, d[o, 1] / D, c=sp[o], s=0.2, cmap="viridis", vmin=0,
                    vmax=vmax, linewidths=0)
        ax2.set_aspect("equal")
        ax2.set_xlim(-L / (2 * D), L / (2 * D))
        ax2.set_ylim(-L / (2 * D), L / (2 * D))
        ax2.set_xlabel("x/D", fontsize=7)
        ax2.set_ylabel("y/D", fontsize=7)
        ax2.tick_params(labelsize=6)
    cb = fig.colorbar(sc, ax=fig.axes, shrink=0.6, pad=0.02)
    cb.set_label("|v| [m/s]")
    fig.suptitle("Drop impact on a film (top: 3D view, bottom: top view, highest on top)",
                 fontsize=10)
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_profiles(frames, geo, path, plane_angle=0.0, arrow_every=1):
    """Fig. 12: cross-section profiles (slab of half-width Δx) at several times, with
    the in-plane velocity direction of the free-surface particles as arrows."""
    plt = _plt()
    n = len(frames)
    D, dx, L, c = geo["D"], geo["dx"], geo["L"], geo["centre"]
    fig, axs = plt.subplots(n, 1, figsize=(8, 1.6 * n + 0.6), sharex=True, squeeze=False)
    for ax, fr in zip(axs[:, 0], frames):
        f = fr.kind == 0
        m, s, e = section(fr.x, c, dx, plane_angle, L)
        m &= f
        surf = surface_mask(fr.x, dx, evaluate=m, period=L)
        z = fr.x[:, 2]
        ax.scatter(s[m] / D, z[m] / D, s=1.5, c="tab:blue", linewidths=0)
        ms = np.nonzero(m & surf)[0][::arrow_every]
        u, w = fr.v[ms] @ e, fr.v[ms, 2]
        nrm = np.hypot(u, w)
        nrm[nrm == 0] = 1.0
        ax.quiver(s[ms] / D, z[ms] / D, u / nrm, w / nrm, color="0.5", angles="xy",
                  scale_units="xy", scale=25.0, width=0.0012, headwidth=4)
        ax.set_aspect("equal")
        ax.set_ylim(-0.02, 1.0)
        ax.set_ylabel("z/D", fontsize=8)
        ax.text(0.01, 0.85, f"t̂ = {(fr.t - geo['t0']) * geo['V'] / D:.2f}",
                transform=ax.transAxes, fontsize=8)
        ax.tick_params(labelsize=7)
    axs[-1, 0].set_xlabel("s/D (plane through the impact axis)")
    axs[-1, 0].set_xlim(-L / (2 * D), L / (2 * D))
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_evolution(res, path):
    """Fig. 13: (a) r_in, r_out, r_mean and the rim (r, z) against t̂ on the plane;
    (b) log–log r_mean/D against t̂ with the fit."""
    plt = _plt()
    D = res["D"]
    s = res["series"]

    def arr(k):
        return np.array([math.nan if v is None else v for v in s[k]], dtype=float)

    th = arr("t_hat")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for k, lab, st in (("r_in", "$r_{in}$", "v-"), ("r_out", "$r_{out}$", "^-"),
                       ("r_mean", "$r_{mean}$", "o-")):
        a.plot(th, arr(k) / D, st, ms=3, label=lab)
    a.plot(th, arr("rim_r") / D, "s", color="red", ms=4, label="rim radius")
    a.plot(th, arr("rim_z") / D, "s", color="red", mfc="none", ms=4, label="rim height z/D")
    a.set_xlabel("t̂ = tV/D")
    a.set_ylabel("r/D, z/D")
    a.legend(fontsize=8)
    a.set_title("(a) crown base on one vertical plane", fontsize=9)
    rm = arr("r_mean") / D
    ok = np.isfinite(rm) & (th > 0)
    b.loglog(th[ok], rm[ok], "o", ms=4, label="$r_{mean}/D$")
    fit = res.get("fit")
    if fit:
        tt = np.geomspace(*fit["t_hat_range"], 20)
        b.loglog(tt, fit["prefactor"] * tt ** fit["exponent"], "k-",
                 label=f"fit: n = {fit['exponent']:.3f} ± {fit['exponent_stderr']:.3f}")
        b.loglog(tt, fit["prefactor"] * tt ** 0.5 * (fit["t_hat_range"][0] ** (
            fit["exponent"] - 0.5)), "k:", label="slope 1/2 (Yarin & Weiss)")
    b.set_xlabel("t̂")
    b.set_ylabel("$r_b/D$")
    b.legend(fontsize=8)
    b.set_title("(b) base radius power law", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_trajectories(res, path):
    """Fig. 14: radial, azimuthal and vertical displacement of the two tracked points."""
    plt = _plt()
    D = res["D"]
    th = np.array(res["series"]["t_hat"])
    fig, axs = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    for k, p in res["tracked"].items():
        lab = f"particle {k[1:]} (r₀ = {p['r0_over_D']:.2f} D)"
        axs[0].plot(th, np.array(p["dr"]) / D, label=lab)
        axs[1].plot(th, np.degrees(p["dtheta"]), label=lab)
        axs[2].plot(th, np.array(p["dz"]) / D, label=lab)
    axs[0].set_ylabel("Δr/D")
    axs[1].set_ylabel("Δθ [deg]")
    axs[2].set_ylabel("Δz/D")
    axs[2].set_xlabel("t̂ = tV/D")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
