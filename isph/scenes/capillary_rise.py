"""Capillary rise in a 2D slot (paper §3.3, Fig. 10, Table 1).

Geometry (x periodic, y up, SI units).  A reservoir of liquid of depth D =
``geometry.depth`` on a flat bottom wall (top face y = 0, ``wall_layers`` rows below).
Two vertical plates of wall particles, thickness t = ``geometry.plate_thickness``
(default ``wall_layers``·Δx ≥ 2h, so the liquid on either face sees a full kernel), form
a slot of width w = ``geometry.width`` between their inner faces x = ±w/2.  The plates
dip ``geometry.immersion`` below the reservoir surface and reach
``geometry.plate_height`` above it.  The domain is periodic in x with length
L = ``geometry.domain_width`` (default w + 2t + 10 ℓ_c, ℓ_c = √(σ/(ρg)), so the outer
meniscus on a plate face has decayed to e⁻⁵ ≈ 0.7 % of its height half-way to the next
periodic image).  The liquid starts at rest with a flat surface at y = D everywhere,
except inside the slot where it stands ``initial.column_height`` higher (0 = the
paper's flat start; a value near the expected rise shortens the transient).

Wetting: contact angle θ = ``wall.contact_angle_deg`` on all walls (paper: 30°).

Liquid (the paper gives neither σ, ρ nor g): ρ = 1000 kg/m³, g = 9.81 m/s²,
σ = 0.01419 N/m, so ℓ_c = √(σ/(ρg)) = 1.2026 mm and Jurin's height for w = 0.50 mm is
5.01 mm, the paper's analytical value.  (The paper's 2.78 mm at 0.75 mm and 1.56 mm at
1.00 mm do not follow Jurin's 1/w with any single σ: with this liquid Jurin gives 3.34 and
2.51 mm.)  μ = 5 mPa·s (five times water) damps the column's oscillation so that it
settles in ≈ 0.1–0.3 s; the static height does not depend on μ.

Reference (REFERENCES.md, :mod:`isph.measure.rise`): Jurin for a slot,
h_b = 2σ cos θ/(ρ g w), the meniscus bottom above the outer level, and with the meniscus
correction the mean column height h̄ = h_b + A_men/w.
"""
import math

import numpy as np

from ..config import ConfigError, Param
from ..kinds import FLUID, WALL
from ..measure.rise import jurin_height, jurin_mean_height
from ..neighbors import Box
from .base import Setup, lattice, wall_layers

NAME = "capillary_rise"
DIMS = (2,)
PARAMS = {
    "geometry.width": Param(0.5e-3, "float", "m", "slot width w between the plates' inner faces",
                            lo=0, lo_open=True),
    "geometry.depth": Param(1.0e-3, "float", "m", "reservoir depth D (initial level above the "
                            "bottom wall)", lo=0, lo_open=True),
    "geometry.immersion": Param(0.5e-3, "float", "m", "how far the plates dip below the initial "
                                "level (< depth)", lo=0, lo_open=True),
    "geometry.plate_height": Param(None, "float", "m", "plate top above the initial level "
                                   "(default 1.5× Jurin's height + 4h)", lo=0, lo_open=True,
                                   nullable=True),
    "geometry.plate_thickness": Param(None, "float", "m", "plate thickness t (default "
                                      "wall_layers·Δx ≥ 2h)", lo=0, lo_open=True, nullable=True),
    "geometry.domain_width": Param(None, "float", "m", "periodic length L in x (default "
                                   "w + 2t + 10 ℓ_c)", lo=0, lo_open=True, nullable=True),
    "initial.column_height": Param(0.0, "float", "m", "initial liquid height in the slot above "
                                   "the reservoir level (0: flat start)", lo=0),
}
DEFAULTS = {
    "dim": 2, "fluid.rho": 1000.0, "fluid.sigma": 0.01419, "fluid.mu": 5e-3,
    "gravity": [0.0, -9.81], "wall.contact_angle_deg": 30.0,
    "numerics.dx": 0.03125e-3, "numerics.h_ratio": 3.5, "numerics.t_end": 0.3,
    "output.every": 0.005,
}


def check(values):
    if values["fluid.sigma"] <= 0:
        raise ConfigError("config key 'fluid.sigma' must be > 0 for capillary rise")
    g = values["gravity"]
    if g is None or len(g) != 2 or not g[1] < 0 or g[0] != 0:
        raise ConfigError("config key 'gravity' must point down, [0, -g] with g > 0")
    if values["geometry.immersion"] >= values["geometry.depth"]:
        raise ConfigError("config key 'geometry.immersion' must be less than geometry.depth")
    check_whole_dx(values, ("geometry.width", "geometry.depth", "geometry.immersion"))


def check_whole_dx(values, keys):
    """ConfigError naming the first of ``keys`` that is not a whole number of numerics.dx
    (plates and liquid share one lattice)."""
    dx = values["numerics.dx"]
    for k in keys:
        n = values[k] / dx
        if abs(n - round(n)) > 1e-6 * max(1.0, n):
            raise ConfigError(f"config key '{k}' must be a whole number of numerics.dx "
                              f"(= {dx}) so that plates and liquid share the lattice; "
                              f"got {values[k]} = {n:.4f} dx")


def plate_thickness(cfg, der):
    """Plate thickness [m]: geometry.plate_thickness (default wall_layers·Δx ≥ 2h), rounded
    to whole Δx."""
    t = cfg["geometry.plate_thickness"] or wall_layers(der.h, der.dx) * der.dx
    return max(1, round(t / der.dx)) * der.dx


def capillary_length(sigma, rho, g):
    """ℓ_c = √(σ/(ρg)) [m]."""
    return math.sqrt(sigma / (rho * g))


def layout(cfg, der):
    """Plate and domain dimensions [m] after defaults and lattice rounding (dict)."""
    dx, h = der.dx, der.h
    g = -cfg["gravity"][1]
    w = cfg["geometry.width"]
    nl = wall_layers(h, dx)
    t = plate_thickness(cfg, der)
    lc = capillary_length(der.sigma, der.rho, g)
    hj = jurin_height(der.sigma, cfg["wall.contact_angle_deg"], der.rho, g, w)
    top = cfg["geometry.plate_height"] or 1.5 * max(hj, 0.0) + 4.0 * h
    L = cfg["geometry.domain_width"] or (w + 2.0 * t + 10.0 * lc)
    # outer liquid spans a whole number of cells on each side
    n_out = max(1, int(math.ceil((0.5 * L - 0.5 * w - t) / dx)))
    L = 2.0 * (0.5 * w + t + n_out * dx)
    return {"width": w, "plate_thickness": t, "plate_top": top, "domain_width": L,
            "wall_layers": nl, "capillary_length": lc, "g": g,
            "jurin": hj, "jurin_mean": jurin_mean_height(der.sigma, cfg["wall.contact_angle_deg"],
                                                         der.rho, g, w)}


def build(cfg, der):
    dx = der.dx
    lay = layout(cfg, der)
    w, t, L, top = lay["width"], lay["plate_thickness"], lay["domain_width"], lay["plate_top"]
    D = cfg["geometry.depth"]
    imm = cfg["geometry.immersion"]
    col = cfg["initial.column_height"]
    nl = lay["wall_layers"]
    half = 0.5 * L
    # liquid: reservoir (outside the plates, and below them), slot column
    res = lattice([-half, 0.0], [half, D], dx)
    in_plate = (np.abs(res[:, 0]) > 0.5 * w) & (np.abs(res[:, 0]) < 0.5 * w + t) & \
               (res[:, 1] > D - imm)
    res = res[~in_plate]
    # slot column above the level: cells of the slot lattice, aligned with the reservoir's
    slot = lattice([-half, D], [half, D + col], dx) if col > 0 else np.empty((0, 2))
    slot = slot[np.abs(slot[:, 0]) < 0.5 * w]
    fluid = np.concatenate([res, slot])
    # walls: bottom rows over the whole period; two plates
    bottom = lattice([-half, -nl * dx], [half, 0.0], dx)
    plate_y = [D - imm, D + top]
    right = lattice([0.5 * w, plate_y[0]], [0.5 * w + t, plate_y[1]], dx)
    left = right.copy()
    left[:, 0] *= -1.0
    walls = np.concatenate([bottom, left, right])
    x = np.concatenate([fluid, walls])
    kind = np.concatenate([np.full(len(fluid), FLUID), np.full(len(walls), WALL)]).astype(np.int8)
    margin = 4.0 * der.h
    box = Box([-half, -nl * dx - margin], [half, D + top + margin], [True, False], 2)
    return Setup(x, np.zeros_like(x), kind, box, info={"level": D, **lay})


def exact(sigma, theta_deg, rho, g, width):
    """Jurin heights above the outer level [m]: meniscus bottom and mean column height."""
    return {"height_bottom": jurin_height(sigma, theta_deg, rho, g, width),
            "height_mean": jurin_mean_height(sigma, theta_deg, rho, g, width)}
