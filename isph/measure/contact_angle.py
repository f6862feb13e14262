"""Free-surface particles and the contact angle of a sessile drop (paper §3.2, Figs. 7–8).

Two measurements of the apparent contact angle θ, measured inside the liquid (0–180°),
on a flat wall at height ``wall_level`` (the last coordinate is vertical):

* :func:`contact_angle_paper` — the paper's method: free-surface particles by a kernel
  sum, the six closest to the contact point, a straight line through them.  Local: it
  sees the angle within a few Δx of the contact line.
* :func:`contact_angle_capfit` — a circle (2D) / sphere (3D) fitted to the free surface
  above 2Δx over the wall, θ from the cap geometry.  Global: it assumes the drop is a
  spherical cap (Bond number ≪ 1, at rest).
* :func:`contact_angle_gravity_fit` — for a drop under gravity: the Young–Laplace
  outline (:func:`sessile_profile`, planar in 2D, axisymmetric in 3D) fitted to the same
  free-surface particles.  Global like the cap fit, without its Bond-number error (a
  150° drop at ρgR₀²/σ = 0.5: cap fit 129°).

Only liquid particles are passed in.  For the contact angle the kernel sum of a lattice
wall filling the half-space below ``wall_level`` is added (:func:`wall_kernel_sum`), as if
wall particles were present; otherwise the liquid row on the wall would count as free
surface, and the six particles nearest the contact point would partly lie along the wall.

Discretisation errors (measured on synthetic drops, see tests/test_measure_contact.py):

* the paper's line is exact when the surface particles near the contact point are
  collinear; on a lattice-filled (staircase) surface the six points span ≈ 5Δx and a
  one-Δx step tilts the line by up to atan(1/5) ≈ 11°, independent of the drop size;
  and on a curved cap the line follows the tangent at the middle of the fitted arc,
  s̄ ≈ 3Δx from the contact line, so it reads low by ≈ s̄/R rad (≈ 5° for R = 36Δx).
* the cap fit averages over the whole surface: errors ≈ 0.5Δx/(R sin θ) rad or less.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import optimize as _optimize

from isph.measure.fluctuation import kernel_pairs, wendland_c2
from isph.measure.oscillation import _check_finite, _check_positions, _check_positive


# --------------------------------------------------------------------------------------
# free-surface particles
# --------------------------------------------------------------------------------------
@lru_cache(maxsize=64)
def _lattice_sums(dim, h_over_dx):
    """Kernel sums Σ_b V W on a unit lattice: (full, first row of a flat surface, second row)."""
    n = int(np.ceil(2.0 * h_over_dx))
    g = np.arange(-n, n + 1, dtype=float)
    grid = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    w = wendland_c2(np.linalg.norm(grid, axis=1), h_over_dx, dim)
    up = grid[:, -1]
    return float(w.sum()), float(w[up <= 0].sum()), float(w[up <= 1].sum())


@lru_cache(maxsize=64)
def _wall_table(dim, h_over_dx):
    """Kernel sum of a lattice wall filling z < 0 seen from height z above it, unit Δx.

    Row sums ρ(δ) = Σ_i W(|(i, δ)|) over the in-plane lattice offsets i, summed over wall
    rows at depths δ = z + m + 1/2, m = 0, 1, …; tabulated on z ∈ [−1/2, 2h/Δx].
    Exact for lattice-aligned positions, smooth in between.
    """
    n = int(np.ceil(2.0 * h_over_dx))
    g = np.arange(-n, n + 1, dtype=float)
    plane = np.stack(np.meshgrid(*[g] * (dim - 1), indexing="ij"), axis=-1).reshape(-1, dim - 1)
    rho2 = np.sum(plane**2, axis=1)
    zs = -0.5 + np.arange(int(np.ceil((2.0 * h_over_dx + 0.5) * 64)) + 1) / 64.0  # hits z = k + 1/2
    depths = zs[:, None] + np.arange(n + 1)[None, :] + 0.5
    r = np.sqrt(rho2[None, None, :] + depths[:, :, None] ** 2)
    return zs, wendland_c2(r, h_over_dx, dim).sum(axis=(1, 2))


def wall_kernel_sum(z, dx, h, dim):
    """Σ_b V_b W_ab of a flat lattice wall (spacing Δx) below a particle at height z [m]
    above the wall plane; dimensionless.  Wall particle rows sit at −Δx/2, −3Δx/2, …"""
    zs, table = _wall_table(int(dim), float(h) / float(dx))
    return np.interp(np.asarray(z, dtype=float) / dx, zs, table, right=0.0)


def default_surface_threshold(dim, dx, h):
    """Default threshold of :func:`surface_particles`, as a fraction of the full sum.

    Midway between the kernel sums of the first and the second particle row below a flat
    free surface of a square/cubic lattice, each divided by the full-lattice sum: the
    criterion then picks a one-particle-thick layer.  For Wendland C2 it is about 0.81
    at h/Δx = 2, 0.73 at 3, 0.69 at 3.75 (rows: 0.69/0.93, 0.62/0.83, 0.60/0.77).
    """
    full, row0, row1 = _lattice_sums(int(dim), float(h) / float(dx))
    return 0.5 * (row0 + row1) / full


def kernel_sum(x, dx, h):
    """Σ_b V_b W_ab over the given particles (b = a included), V_b = Δx^d; dimensionless."""
    x = _check_positions(x)
    dx = float(_check_positive(dx, "dx"))
    h = float(_check_positive(h, "h"))
    n, d = x.shape
    vol = np.full(n, dx**d)
    out = np.zeros(n)
    for i, j, r in kernel_pairs(x, h, None, vol):
        out += np.bincount(i, weights=wendland_c2(r, h, d) * vol[j], minlength=n)
    return out


def surface_particles(x, dx, h, threshold=None, wall_level=None):
    """Boolean mask of free-surface particles by a kernel-sum criterion.

    Particle a is at the surface if  S_a = Σ_b V_b W_ab  <  threshold · S_full,
    with V_b = Δx^d, the sum over the given particles only (a included, Wendland C2 of
    support 2h), and S_full the same sum over a complete square/cubic lattice of spacing
    Δx (≈ 1).  Missing neighbours — gas, or a wall not passed in — lower S_a.

    Parameters
    ----------
    x : (N, d) array [m];  dx : float [m] particle spacing;  h : float [m] smoothing length
    threshold : float in (0, 1), optional
        Fraction of S_full.  Default :func:`default_surface_threshold`: midway between
        the first and second row of a flat lattice surface (≈ 0.69 at h/Δx = 3.75,
        0.81 at h/Δx = 2), so that a layer about one particle thick is selected.  Larger
        values select a thicker layer.
    wall_level : float [m], optional
        Height of a flat wall below the particles.  If given, the kernel sum of a
        lattice wall filling the half-space below it (:func:`wall_kernel_sum`) is added,
        as if wall particles had been passed in, so the liquid row on the wall is not
        flagged.  Default: liquid particles only.
    """
    x = _check_positions(x)
    dx = float(_check_positive(dx, "dx"))
    h = float(_check_positive(h, "h"))
    d = x.shape[1]
    if threshold is None:
        threshold = default_surface_threshold(d, dx, h)
    threshold = float(_check_finite(threshold, "threshold"))
    if not 0.0 < threshold < 1.0:
        raise ValueError(f"threshold must be in (0, 1), got {threshold!r}")
    full = _lattice_sums(d, h / dx)[0]
    S = kernel_sum(x, dx, h)
    if wall_level is not None:
        wall = float(_check_finite(wall_level, "wall_level"))
        S = S + wall_kernel_sum(x[:, -1] - wall, dx, h, d)
    return S < threshold * full


# --------------------------------------------------------------------------------------
# contact angle
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ContactAngle:
    """Apparent contact angle [degrees], measured inside the liquid.

    angle : the mean over ``angles``
    angles : per contact point — (left, right) in 2D with side='both', (one,) otherwise
    contact_points : (k, 2) array — (x, wall_level) in 2D; (r_c, wall_level) in the r–z
        half-plane in 3D
    n_fit : particles used in each line fit
    """

    angle: float
    angles: tuple
    contact_points: np.ndarray
    n_fit: int


def _check_wall_inputs(x_liquid, wall_level, dx, h):
    x = _check_positions(x_liquid, "x_liquid", min_rows=3)
    wall = float(_check_finite(wall_level, "wall_level"))
    dx = float(_check_positive(dx, "dx"))
    h = float(_check_positive(h, "h"))
    z = x[:, -1] - wall
    if np.min(z) < -0.5 * dx:
        raise ValueError(f"x_liquid has particles more than dx/2 below wall_level = {wall} "
                         f"(lowest at {wall + np.min(z)}): wrong wall_level or vertical axis?")
    return x, wall, dx, h, z


def _surface_mask(surface, x, dx, h, threshold, wall):
    if surface is None:
        return surface_particles(x, dx, h, threshold, wall_level=wall)
    m = np.asarray(surface)
    if m.dtype != bool or m.shape != (x.shape[0],):
        raise ValueError(f"surface must be a boolean mask of shape ({x.shape[0]},), got "
                         f"{m.dtype} {m.shape}")
    return m


def _line_direction(p, origin):
    """Unit direction of the total-least-squares line through p, pointing away from origin."""
    c = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - c, full_matrices=False)
    d = vt[0]
    if np.dot(d, c - origin) < 0:
        d = -d
    return d


def _angle_deg(d_in_liquid, d_up):
    """Angle between the wall direction into the liquid and the surface line [deg]."""
    return float(np.clip(np.degrees(np.arctan2(d_up, d_in_liquid)), 0.0, 180.0))


def contact_angle_paper(x_liquid, wall_level, dx, h, side="both", *, n_fit=6, threshold=None,
                        wall_band=1.0, surface=None):
    """Contact angle by the paper's method (§3.2) [degrees].

    1. Free-surface particles by :func:`surface_particles` (``threshold``) with the
       wall's kernel sum added (``wall_level``), or the given ``surface`` mask.
    2. Contact point, where the free surface meets the wall plane; the wall row is the
       liquid within ``wall_band``·Δx of the wall:
       2D — the ends of the wall row, x_min − Δx/2 and x_max + Δx/2;
       3D — the ring of radius r_c = Δx √(n_wall/π) (area of the n_wall particles in the
       wall row, one per Δx²) about the drop's vertical axis through its centroid.
    3. The ``n_fit`` = 6 surface particles closest to the contact point (3D: in the r–z
       half-plane, r the distance from the axis, and 6 per Δx of ring circumference,
       n_fit·round(2π r_c/Δx) particles), and a straight line through them by total least
       squares (orientation-independent, so θ near 90° is as good as any).
    4. θ = angle between the wall, pointing into the liquid, and that line, pointing away
       from the contact point: 0° (wetting) … 180° (non-wetting).

    Parameters
    ----------
    x_liquid : (N, d) array [m], liquid particles only (d = 2 or 3, vertical last)
    wall_level : float [m], height of the wall plane
    dx : float [m] particle spacing;  h : float [m] smoothing length
    side : 'both' | 'left' | 'right' — 2D: which contact point(s); 3D: only 'both'
    n_fit : int ≥ 2, particles per line fit (paper: 6)
    threshold : surface threshold (see :func:`surface_particles`)
    wall_band : float, thickness (in Δx) of the wall row that locates the contact point
    surface : (N,) bool array, optional — precomputed free-surface mask (e.g. from
        ``surface_particles(x, dx, h, wall_level=wall_level)``), to share between calls

    Returns
    -------
    ContactAngle
    """
    x, wall, dx, h, z = _check_wall_inputs(x_liquid, wall_level, dx, h)
    if side not in ("both", "left", "right"):
        raise ValueError(f"side must be 'both', 'left' or 'right', got {side!r}")
    n_fit = int(_check_positive(n_fit, "n_fit"))
    if n_fit < 2:
        raise ValueError(f"n_fit must be >= 2, got {n_fit}")
    wall_band = float(_check_positive(wall_band, "wall_band"))
    d = x.shape[1]
    on_wall = z < wall_band * dx
    if not np.any(on_wall):
        raise ValueError(f"no liquid particle within wall_band*dx = {wall_band * dx} of "
                         "the wall: the drop does not touch it")
    free = _surface_mask(surface, x, dx, h, threshold, wall)
    if d == 2:
        pts = np.column_stack([x[:, 0], z])[free]
        ends = {"left": (x[on_wall, 0].min() - 0.5 * dx, +1.0),
                "right": (x[on_wall, 0].max() + 0.5 * dx, -1.0)}
        sides = ("left", "right") if side == "both" else (side,)
        k_use = n_fit
    else:
        if side != "both":
            raise ValueError(f"side must be 'both' in 3D (one contact ring), got {side!r}")
        axis = x[:, :2].mean(axis=0)
        r = np.linalg.norm(x[:, :2] - axis, axis=1)
        pts = np.column_stack([r, z])[free]
        r_c = dx * np.sqrt(np.count_nonzero(on_wall) / np.pi)
        ends = {"ring": (r_c, -1.0)}
        sides = ("ring",)
        k_use = n_fit * max(1, int(round(2.0 * np.pi * r_c / dx)))
    if pts.shape[0] < max(2, k_use):
        raise ValueError(f"only {pts.shape[0]} free-surface particles away from the wall; "
                         f"need {k_use} for the line fit")
    angles, cps = [], []
    for s in sides:
        xc, into = ends[s]
        cp = np.array([xc, 0.0])
        near = np.argsort(np.hypot(pts[:, 0] - xc, pts[:, 1]))[:k_use]
        direction = _line_direction(pts[near], cp)
        angles.append(_angle_deg(into * direction[0], direction[1]))
        cps.append([xc, wall])
    return ContactAngle(float(np.mean(angles)), tuple(angles), np.asarray(cps), int(k_use))


@dataclass(frozen=True)
class CapFit:
    """Contact angle from a circle/sphere fitted to the free surface.

    angle [deg]; centre (d,) [m] and radius [m] of the fitted cap (radius includes the
    surface offset); residual [m], RMS distance of the fitted particles from the fit;
    n_used: particles fitted.
    """

    angle: float
    centre: np.ndarray
    radius: float
    residual: float
    n_used: int


def fit_sphere(p):
    """Least-squares circle (2D) / sphere (3D) through points p (n, d): (centre, radius, rms).

    Algebraic (Kåsa) fit, |p|² = 2 c·p + k, R² = k + |c|², refined by Gauss–Newton on
    the geometric residuals |p − c| − R (scipy least_squares).
    """
    p = _check_positions(p, "p")
    if p.shape[0] < p.shape[1] + 1:
        raise ValueError(f"p needs at least {p.shape[1] + 1} points, got {p.shape[0]}")
    A = np.column_stack([2.0 * p, np.ones(p.shape[0])])
    sol, *_ = np.linalg.lstsq(A, np.sum(p * p, axis=1), rcond=None)
    c0, k = sol[:-1], sol[-1]
    R0 = np.sqrt(max(k + c0 @ c0, 0.0))

    def res(q):
        return np.linalg.norm(p - q[:-1], axis=1) - q[-1]

    fit = _optimize.least_squares(res, np.append(c0, R0), method="lm")
    c, R = fit.x[:-1], abs(fit.x[-1])
    rms = float(np.sqrt(np.mean(res(np.append(c, R)) ** 2)))
    return c, float(R), rms


def contact_angle_capfit(x_liquid, wall_level, dx, h, *, min_height=2.0, threshold=None,
                         surface_offset=0.5, surface=None):
    """Contact angle from a circle (2D) / sphere (3D) fitted to the free surface [degrees].

    1. Free-surface particles (:func:`surface_particles` with the wall's kernel sum, or
       the given ``surface`` mask) higher than ``min_height``·Δx over the wall (away
       from the wall row and from the contact line, where the surface need not be
       circular).
    2. Circle/sphere fit (:func:`fit_sphere`): centre c, radius R_fit.  The surface
       particles' centres lie about Δx/2 inside the liquid's outline, so the cap radius
       is R = R_fit + ``surface_offset``·Δx.
    3. Cap geometry: cos θ = −(c_z − wall_level)/R, θ > 90° when the centre is above the
       wall.

    Parameters as in :func:`contact_angle_paper`; returns :class:`CapFit` (angle,
    centre, radius, RMS residual of the fit, number of particles used).
    """
    x, wall, dx, h, z = _check_wall_inputs(x_liquid, wall_level, dx, h)
    min_height = float(_check_finite(min_height, "min_height"))
    surface_offset = float(_check_finite(surface_offset, "surface_offset"))
    d = x.shape[1]
    use = _surface_mask(surface, x, dx, h, threshold, wall) & (z > min_height * dx)
    if np.count_nonzero(use) < d + 2:
        raise ValueError(f"only {np.count_nonzero(use)} free-surface particles above "
                         f"min_height*dx = {min_height * dx}: cannot fit a cap")
    c, R, rms = fit_sphere(x[use])
    R = R + surface_offset * dx
    cos_t = np.clip(-(c[-1] - wall) / R, -1.0, 1.0)
    return CapFit(float(np.degrees(np.arccos(cos_t))), c, R, rms, int(np.count_nonzero(use)))


# --------------------------------------------------------------------------------------
# sessile drop under gravity: Young–Laplace profile fit
# --------------------------------------------------------------------------------------
def sessile_profile(theta_deg, apex_curvature, capillary_length, dim, n=2000):
    """Young–Laplace outline of a sessile drop under gravity, from its apex down to the
    contact line, where the tangent has turned by θ.

    Arc length s from the apex, tangent angle ψ from the horizontal, horizontal distance
    r from the axis, depth ζ below the apex; the pressure jump grows with depth, so the
    curvature is K₀ + ζ/l_c² (K₀ = ``apex_curvature``, the sum of the principal
    curvatures at the apex: 1/R of a circle in 2D, 2/R of a sphere in 3D;
    l_c = √(σ/(ρg)) = ``capillary_length``, ``inf`` without gravity):

        2D (planar):          dψ/ds = K₀ + ζ/l_c²
        3D (axisymmetric):    dψ/ds = K₀ + ζ/l_c² − sin ψ / r      (Bashforth–Adams)
        dr/ds = cos ψ,  dζ/ds = sin ψ.

    Returns (r, y, psi): ``n`` points of the outline with y the height above the contact
    line (the wall), from the apex (r = 0, y = H) to the contact line (y = 0, ψ = θ).
    Units: those of the arguments ([m], [1/m]); θ in degrees, 0 < θ < 180.
    """
    from scipy.integrate import solve_ivp
    th = float(theta_deg)
    if not 0.0 < th < 180.0:
        raise ValueError(f"theta_deg must lie in (0, 180), got {theta_deg!r}")
    k0 = float(_check_positive(apex_curvature, "apex_curvature"))
    lc = float(capillary_length)
    if not lc > 0:
        raise ValueError(f"capillary_length must be positive (inf: no gravity), got {lc!r}")
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    inv_lc2 = 0.0 if np.isinf(lc) else 1.0 / (lc * lc)
    target = np.radians(th)

    def rhs(s, y):
        r, zeta, psi = y
        k = k0 + zeta * inv_lc2
        if dim == 3:  # at the apex sin ψ / r → dψ/ds: both curvatures k/2
            k = k - np.sin(psi) / r if r > 1e-12 / k0 else 0.5 * k
        return [np.cos(psi), np.sin(psi), k]

    def reached(s, y):
        return y[2] - target
    reached.terminal = True
    reached.direction = 1
    s_max = 4.0 * np.pi / k0 * (dim - 1)  # ψ' ≥ K₀/(d−1) along a sessile outline
    sol = solve_ivp(rhs, (0.0, s_max), [0.0, 0.0, 0.0], events=reached, dense_output=True,
                    rtol=1e-10, atol=1e-12 / k0)
    if sol.status != 1:
        raise ValueError(f"the profile did not turn to θ = {th}° within s = {s_max:.3g} "
                         f"(apex curvature {k0:.4g}, capillary length {lc:.4g})")
    s = np.linspace(0.0, sol.t_events[0][0], int(n))
    r, zeta, psi = sol.sol(s)
    r[0] = 0.0
    return r, zeta[-1] - zeta, psi


@dataclass(frozen=True)
class GravityFit:
    """Contact angle from a Young–Laplace profile fitted to a drop under gravity.

    angle [deg]; apex_curvature [1/m] (K₀ of :func:`sessile_profile`); height [m] of the
    outline above the wall; axis (d − 1,) [m], the fitted horizontal position of the
    drop's axis; residual [m], RMS distance of the fitted particles from the profile
    (offset inwards by the surface offset); n_used: particles fitted.
    """

    angle: float
    apex_curvature: float
    height: float
    axis: np.ndarray
    residual: float
    n_used: int


def contact_angle_gravity_fit(x_liquid, wall_level, dx, h, capillary_length, *,
                              min_height=2.0, threshold=None, surface_offset=0.5,
                              surface=None):
    """Contact angle of a sessile drop under gravity from its whole outline [degrees].

    Under gravity a drop is not a cap: at a Bond number ρgR₀²/σ = 0.5 a 150° drop's
    circle fit reads 129°.  This fits the Young–Laplace profile
    (:func:`sessile_profile`, gravity along −z, into the wall) instead: the same
    free-surface particles as :func:`contact_angle_capfit` (above ``min_height``·Δx),
    compared with the outline shifted ``surface_offset``·Δx inwards along its normal;
    θ, the apex curvature K₀ and the axis position are fitted (least squares on the
    particles' distances from the shifted outline), starting from the cap fit.  The
    outline meets the wall (y = 0) at the contact line; the drop's volume is not used.
    With ``capillary_length`` = inf (no gravity) the profile is a circle and the fit
    gives the cap fit's angle.

    ``capillary_length`` = √(σ/(ρ g)) [m], g the gravity component into the wall.
    Returns :class:`GravityFit`.
    """
    from scipy.spatial import cKDTree
    x, wall, dx, h, z = _check_wall_inputs(x_liquid, wall_level, dx, h)
    lc = float(capillary_length)
    if not lc > 0:  # also NaN
        raise ValueError(f"capillary_length must be positive (inf: no gravity), got "
                         f"{capillary_length!r}")
    min_height = float(_check_finite(min_height, "min_height"))
    off = float(_check_finite(surface_offset, "surface_offset")) * dx
    d = x.shape[1]
    surf = _surface_mask(surface, x, dx, h, threshold, wall)
    use = surf & (z > min_height * dx)
    if np.count_nonzero(use) < d + 3:
        raise ValueError(f"only {np.count_nonzero(use)} free-surface particles above "
                         f"min_height*dx = {min_height * dx}: cannot fit a profile")
    cap = contact_angle_capfit(x, wall, dx, h, min_height=min_height,
                               surface_offset=surface_offset, surface=surf)
    p = x[use]
    hp, yp = p[:, :-1], p[:, -1] - wall

    def curve(q):
        r, y, psi = sessile_profile(q[0], q[1], lc, d, n=1500)
        return r - off * np.sin(psi), y - off * np.cos(psi)

    def res(q):
        try:
            rc, yc = curve(q)
        except ValueError:
            return np.full(len(p), 10.0 * dx)
        rad = np.linalg.norm(hp - q[2:], axis=1)
        dist, _ = cKDTree(np.column_stack([rc, yc])).query(np.column_stack([rad, yp]))
        return dist

    k0 = (d - 1) / cap.radius
    q0 = np.concatenate([[np.clip(cap.angle, 1.0, 179.0), k0], cap.centre[:-1]])
    lo = np.concatenate([[0.5, 1e-3 * k0], q0[2:] - cap.radius])
    hi = np.concatenate([[179.5, 1e3 * k0], q0[2:] + cap.radius])
    fit = _optimize.least_squares(res, q0, bounds=(lo, hi), x_scale=np.concatenate(
        [[5.0, 0.1 * k0], np.full(d - 1, dx)]), diff_step=1e-4)
    if fit.status <= 0:
        raise ValueError(f"the Young–Laplace fit did not converge: {fit.message}")
    q = fit.x
    _, y, _ = sessile_profile(q[0], q[1], lc, d, n=2)
    rms = float(np.sqrt(np.mean(fit.fun ** 2)))  # fit.fun: the residuals at q
    return GravityFit(float(q[0]), float(q[1]), float(y[0]), q[2:].copy(), rms, len(p))
