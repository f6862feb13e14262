"""Sessile drop (paper §3.2, Figs. 7–9): a semicircle / hemisphere relaxing on a flat wall.

Geometry.  A flat wall whose top face is the plane y = 0 (2D) / z = 0 (3D), made of
``wall_layers(h, Δx)`` rows of static wall particles at −Δx/2, −3Δx/2, … (enough to fill
the kernel, so fluid next to the wall sees a full neighbourhood).  On it a semicircle /
hemisphere of radius R₀ = ``geometry.radius``: the lattice points (cell centres, spacing
Δx) with |x| < R₀ above the wall (or, with ``geometry.initial_angle_deg`` θ₀ ≠ 90°, a cap
of the same area / volume meeting the wall at θ₀: a drop that must recede or advance to
θ, the test of contact-angle hysteresis).  The wall spans |x| ≤ W/2 (and |y| ≤ W/2 in 3D),
W = ``geometry.wall_width``; by default W is 1.5× the equilibrium base diameter plus 4h,
and at least 2R₀ + 4h, so a spreading drop never reaches the wall's edge.  The drop
starts at rest, i.e. at a 90° contact angle.

Wetting.  The liquid–wall strength is s_ls = s_ll (1 + cos θ)/2 (Eq. 24), with
θ = ``wall.contact_angle_deg``.  For dewetting angles (θ > 90°) the paper applies gravity
"to prevent it from bouncing off"; set ``gravity`` for those (the YAML file suggests a
Bond number ρgR₀²/σ = 0.1) and leave it zero otherwise.  Measured at R₀/Δx = 20,
h/Δx = 3.75: at 150° the drop leaves the wall with Bo = 0.1, and with Bo = 1 it settles
≈ 3Δx above it, held off by the wall particles' pressure (they carry the liquid's
pressure, ≈ −P_v, through the Neumann condition); the metric reports it detached.

Reference.  Without gravity the drop at rest is a circular cap of the drop's area /
volume meeting the wall at θ (Eq. 24).  :func:`exact` gives its radius, height and base
(half-)width; the measured angle is compared with θ.

Units: arbitrary and consistent (ρ = 1, σ = 1 by default, as in the paper's §3.2).
"""
import math

import numpy as np

from ..config import ConfigError, Param
from ..kinds import FLUID, WALL
from ..neighbors import Box
from .base import Setup, centred_lattice, lattice, wall_layers

NAME = "sessile_drop"
DIMS = (2, 3)
PARAMS = {
    "geometry.radius": Param(1.0, "float", "m", "radius R₀ of the initial semicircle (2D) / "
                             "hemisphere (3D)", lo=0, lo_open=True),
    "geometry.wall_width": Param(None, "float", "m", "extent W of the wall along x (and y in 3D), "
                                 "centred under the drop (default: 1.5× the equilibrium base "
                                 "diameter + 4h, at least 2R₀ + 4h)", lo=0, lo_open=True,
                                 nullable=True),
    "geometry.initial_angle_deg": Param(90.0, "float", "deg", "cap only: contact angle θ₀ of "
                                        "the initial cap, of the semicircle's / hemisphere's "
                                        "area / volume (90: the semicircle / hemisphere; "
                                        "< θ the drop must recede, > θ advance: hysteresis)",
                                        lo=0, hi=180, lo_open=True, hi_open=True),
    "geometry.shape": Param("cap", "choice", "-", "cap (the semicircle / hemisphere) or film "
                            "(a flat layer of thickness R₀ on a wall periodic in x (and y), "
                            "period W, default 2R₀ + 4h: the standoff and adhesion of a "
                            "flat wetted wall, benchmarks/film_adhesion.py)", choices=("cap", "film")),
}
DEFAULTS = {
    "dim": 2, "fluid.rho": 1.0, "fluid.sigma": 1.0, "fluid.mu": 0.05,
    "numerics.dx": 0.05, "numerics.h_ratio": 3.75, "numerics.t_end": 15.0,
    "output.every": 0.1, "wall.contact_angle_deg": 60.0,
}


def check(values):
    if values["fluid.sigma"] <= 0:
        raise ConfigError("config key 'fluid.sigma' must be > 0 for a sessile drop")
    if values["geometry.initial_angle_deg"] != 90.0 and values["geometry.shape"] != "cap":
        raise ConfigError("config key 'geometry.initial_angle_deg' applies to geometry.shape: "
                          f"cap only, not {values['geometry.shape']!r}")


def cap_volume(R, theta, dim):
    """Area (2D) / volume (3D) of a circular cap of radius R and contact angle θ [rad]."""
    c = math.cos(theta)
    if dim == 2:
        return R * R * (theta - math.sin(theta) * c)
    return math.pi * R ** 3 * (2.0 - 3.0 * c + c ** 3) / 3.0


def exact(volume, theta_deg, dim):
    """Equilibrium cap (no gravity) of the given area (2D) / volume (3D) at angle θ.

    Returns the contact angle [deg], cap radius R, height R(1 − cos θ) and base half-width
    (2D) / base radius (3D) R sin θ [m]."""
    th = math.radians(theta_deg)
    R = (volume / cap_volume(1.0, th, dim)) ** (1.0 / dim)
    return {"angle": float(theta_deg), "radius": R, "height": R * (1.0 - math.cos(th)),
            "base": R * math.sin(th)}


def build(cfg, der):
    if cfg["geometry.shape"] == "film":
        return _film(cfg, der)
    dim = cfg["dim"]
    dx, h = der.dx, der.h
    R0 = cfg["geometry.radius"]
    th0 = cfg["geometry.initial_angle_deg"]
    if th0 == 90.0:
        x = centred_lattice(R0, dx, dim)
        x = x[(x[:, -1] > 0) & ((x ** 2).sum(1) < R0 * R0)]
        start = {"base": R0, "height": R0}
    else:
        start = exact(cap_volume(R0, math.pi / 2, dim), th0, dim)
        Rc, zc = start["radius"], -start["radius"] * math.cos(math.radians(th0))
        x = centred_lattice(Rc + abs(zc), dx, dim)
        c = np.zeros(dim)
        c[-1] = zc
        x = x[(x[:, -1] > 0) & (((x - c) ** 2).sum(1) < Rc * Rc)]
        if len(x) < 2:
            raise ConfigError(f"config key 'geometry.initial_angle_deg': a {th0}° cap of "
                              f"radius {Rc} holds no lattice point at dx = {dx}")
    vol = len(x) * dx ** dim
    eq = exact(vol, cfg["wall.contact_angle_deg"], dim)
    W = cfg["geometry.wall_width"]
    if W is None:
        W = max(1.5 * 2.0 * eq["base"] + 4.0 * h, 2.0 * R0 + 4.0 * h,
                2.0 * start["base"] + 4.0 * h)
    nl = wall_layers(h, dx)
    n = int(math.ceil(0.5 * W / dx))
    lo = [-n * dx] * (dim - 1) + [-nl * dx]
    hi = [n * dx] * (dim - 1) + [0.0]
    wall = lattice(lo, hi, dx)
    xs = np.concatenate([x, wall])
    kind = np.concatenate([np.full(len(x), FLUID), np.full(len(wall), WALL)]).astype(np.int8)
    top = max(2.0 * eq["height"], 2.0 * R0, 2.0 * start["height"]) + 4.0 * h
    margin = 4.0 * h
    box = Box([-n * dx - margin] * (dim - 1) + [-nl * dx - margin],
              [n * dx + margin] * (dim - 1) + [top + margin], [False] * dim, dim)
    return Setup(xs, np.zeros_like(xs), kind, box,
                 info={"wall_level": 0.0, "volume": vol, **eq})


def _film(cfg, der):
    """Flat layer of thickness R₀ on the wall, periodic along the wall."""
    dim = cfg["dim"]
    dx, h = der.dx, der.h
    R0 = cfg["geometry.radius"]
    W = cfg["geometry.wall_width"]
    if W is None:
        W = 2.0 * R0 + 4.0 * h
    n = int(math.floor(W / dx + 1e-9))
    P = n * dx  # period = the lattice's extent
    if P <= 4.0 * h:
        raise ConfigError(f"config key 'geometry.wall_width': the film period {P} must exceed "
                          f"the kernel diameter 4h = {4.0 * h}")
    rows = int(math.floor(R0 / dx + 1e-9))
    if rows * dx < 4.0 * h:
        raise ConfigError(f"config key 'geometry.radius': a film of {rows} rows has no bulk "
                          f"between the wall and its free surface (needs >= 4h = {4.0 * h})")
    nl = wall_layers(h, dx)
    x = lattice([0.0] * (dim - 1) + [0.0], [P] * (dim - 1) + [rows * dx], dx)
    wall = lattice([0.0] * (dim - 1) + [-nl * dx], [P] * (dim - 1) + [0.0], dx)
    xs = np.concatenate([x, wall])
    kind = np.concatenate([np.full(len(x), FLUID), np.full(len(wall), WALL)]).astype(np.int8)
    margin = 4.0 * h
    box = Box([0.0] * (dim - 1) + [-nl * dx - margin], [P] * (dim - 1) + [2.0 * rows * dx + margin],
              [True] * (dim - 1) + [False], dim)
    return Setup(xs, np.zeros_like(xs), kind, box,
                 info={"wall_level": 0.0, "volume": len(x) * dx ** dim, "period": P,
                       "thickness": rows * dx})
