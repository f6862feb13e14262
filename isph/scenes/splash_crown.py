"""Splash crown: a drop impacts a thin film of the same liquid (paper §3.4, Figs. 11–14).

Geometry (3D, z vertical, SI units):

* a square trough of side L (``geometry.trough_width``), periodic in x and y;
* a film of thickness h_f (``geometry.film_thickness``) on a bottom wall at z = 0, the
  wall made of ``wall_layers(h, Δx)`` = ⌈2h/Δx⌉ layers of static wall particles — just
  enough to fill the kernel of the lowest film particles, no more;
* a spherical drop of diameter D (``geometry.drop_diameter``) centred on the trough
  axis (x, y) = (L/2, L/2), its lowest point a gap (``geometry.gap``, default Δx)
  above the film surface, moving down at V (``initial.impact_velocity``); the film is
  at rest.  Gravity acts (−9.81 m/s² in z by default) but is irrelevant at this Froude
  number (Fr = V²/(gD) ≈ 110).

Drop, film and wall share one cubic lattice of spacing Δx (the number of cells across
L is made even, so the drop axis is a lattice symmetry axis).  No perturbation is
imposed: the initial state has the square lattice's D4 symmetry about the drop axis,
and the crown's azimuthal undulation must grow from round-off and SPH noise, as in the
paper.  D4 symmetry means the dynamics favour mode numbers divisible by 4 until noise
breaks it; 20 fingers (the paper's count) is compatible with it.

Dimensionless numbers: We = ρV²D/σ (paper: 273), α = D/h_f (7.5), Re = ρVD/μ,
We_film = ρV²h_f/σ (36.5), t̂ = tV/D.  The scene records them in ``Setup.info``.

Reference (REFERENCES.md): crown base radius r_b/D = k t̂^(1/2) (Yarin & Weiss 1995;
paper measures exponent 0.482); ≈ 20 fingers (Krechetnikov & Homsy 2009, paper
Fig. 11d).  Analysis: :mod:`isph.measure.crown`.
"""
import numpy as np

from ..config import ConfigError, Param
from ..kinds import FLUID, WALL
from ..neighbors import Box
from .base import Setup, wall_layers

NAME = "splash_crown"
DIMS = (3,)
PARAMS = {
    "geometry.drop_diameter": Param(3e-3, "float", "m", "drop diameter D (paper: 3 mm)",
                                    lo=0, lo_open=True),
    "geometry.film_thickness": Param(4e-4, "float", "m", "film thickness h_f on the wall "
                                     "(paper: 0.4 mm)", lo=0, lo_open=True),
    "geometry.trough_width": Param(15e-3, "float", "m", "side L of the square trough, "
                                   "periodic in x and y (paper: not stated)", lo=0, lo_open=True),
    "geometry.gap": Param(None, "float", "m", "initial gap between the drop's lowest point "
                          "and the film surface (default Δx)", lo=0, nullable=True),
    "geometry.height": Param(None, "float", "m", "top of the domain above the wall: a "
                             "particle above it ends the run as unstable (default 10 D)",
                             lo=0, lo_open=True, nullable=True),
    "initial.impact_velocity": Param(1.8, "float", "m/s", "drop velocity V at t = 0 "
                                     "(downwards; paper: 1.8 m/s)", lo=0, lo_open=True),
}
DEFAULTS = {
    # milk (Krechetnikov & Homsy 2009, paper §3.4): σ = 0.03505 N/m from the paper.
    # ρ and μ are not given there.  ρ = 985 kg/m³ is what both of the paper's Weber
    # numbers imply (We = ρV²D/σ = 273, We_film = ρV²h_f/σ = 36.5); whole milk is
    # ≈ 1030 kg/m³ (We 286).  μ ≈ 2 mPa·s (milk).
    "dim": 3, "fluid.rho": 985.0, "fluid.mu": 2e-3, "fluid.sigma": 0.03505,
    "wall.contact_angle_deg": 90.0, "gravity": [0.0, 0.0, -9.81],
    "numerics.dx": 5e-5, "numerics.h_ratio": 3.0, "numerics.t_end": 4.5e-3,
    "output.every": 2.5e-4,
}


def check(values):
    dx = values["numerics.dx"]
    hf = values["geometry.film_thickness"]
    D = values["geometry.drop_diameter"]
    L = values["geometry.trough_width"]
    if hf < 2.0 * dx:
        raise ConfigError(f"config key 'geometry.film_thickness' ({hf:g} m) must span at "
                          f"least 2 particle layers (numerics.dx = {dx:g} m)")
    if D < 6.0 * dx:
        raise ConfigError(f"config key 'geometry.drop_diameter' ({D:g} m) must span at least "
                          f"6 particles (numerics.dx = {dx:g} m)")
    if L < D + 4.0 * values["numerics.h_ratio"] * dx:
        raise ConfigError(f"config key 'geometry.trough_width' ({L:g} m) must exceed the drop "
                          f"diameter plus one kernel support on each side")


def n_cells(L, dx):
    """Even number of lattice cells across the trough (drop axis on a symmetry axis)."""
    n = int(np.floor(L / dx + 1e-9))
    return n - (n % 2)


def build(cfg, der):
    dx, h = der.dx, der.h
    D = cfg["geometry.drop_diameter"]
    hf = cfg["geometry.film_thickness"]
    V = cfg["initial.impact_velocity"]
    gap = cfg["geometry.gap"]
    gap = dx if gap is None else gap
    n = n_cells(cfg["geometry.trough_width"], dx)
    L = n * dx
    c = 0.5 * L
    ax = (np.arange(n) + 0.5) * dx
    # geometry: film layers (cell centres in (0, h_f)) and the wall layers below z = 0
    nz = int(np.floor(hf / dx + 1e-9))
    nl = wall_layers(h, dx)
    zf = (np.arange(nz) + 0.5) * dx
    zw = -(np.arange(nl) + 0.5) * dx

    def slab(zs):
        X, Y, Z = np.meshgrid(ax, ax, zs, indexing="ij")
        return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)

    film = slab(zf)
    wall = slab(zw)
    # the drop: lattice points inside the sphere (same x, y lattice as the film)
    top_film = nz * dx
    R = 0.5 * D
    zc = top_film + gap + R
    m = int(np.ceil(R / dx)) + 1
    k = np.arange(-m, m)
    xs = c + (k + 0.5) * dx  # lattice-aligned: n even, so c sits on a cell face
    zs = zc + (k + 0.5) * dx
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    r2 = ((pts - [c, c, zc]) ** 2).sum(1)
    drop = pts[r2 < R * R]
    drop = drop[drop[:, 2] > top_film + 0.5 * dx]
    vd = np.zeros_like(drop)
    vd[:, 2] = -V
    x = np.concatenate([drop, film, wall])
    v = np.concatenate([vd, np.zeros_like(film), np.zeros_like(wall)])
    kind = np.concatenate([np.full(len(drop) + len(film), FLUID),
                           np.full(len(wall), WALL)]).astype(np.int8)
    top = cfg["geometry.height"] or 10.0 * D
    box = Box([0.0, 0.0, -nl * dx - 4 * h], [L, L, top], [True, True, False], 3)
    rho, sigma, mu = cfg["fluid.rho"], cfg["fluid.sigma"], cfg["fluid.mu"]
    info = {"drop_diameter": D, "film_thickness": nz * dx, "trough_width": L,
            "impact_velocity": V, "centre": [c, c], "film_top": top_film,
            "drop_centre_z": zc, "n_drop": int(len(drop)), "n_film": int(len(film)),
            "n_wall": int(len(wall)), "wall_layers": nl,
            "weber": rho * V * V * D / sigma if sigma > 0 else float("inf"),
            "weber_film": rho * V * V * nz * dx / sigma if sigma > 0 else float("inf"),
            "reynolds": rho * V * D / mu if mu > 0 else float("inf"),
            "inertia_ratio": D / (nz * dx)}
    return Setup(x, v, kind, box, info=info)
