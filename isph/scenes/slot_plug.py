"""A liquid plug in a 2D slot, without gravity: the capillary-rise meniscus on its own.

Geometry (SI units, y along the slot).  Two plates of wall particles, thickness t =
``geometry.plate_thickness`` (default ``wall_layers``·Δx ≥ 2h), inner faces at x = ±w/2
(w = ``geometry.width``), run from y = −``geometry.overhang`` to y = ℓ + overhang.  Between
them a plug of liquid of length ℓ = ``geometry.plug_length`` (default 2w + 8h) at rest,
its two ends cut as circular arcs that meet the plates at θ = ``wall.contact_angle_deg``
(``initial.ends: arc``; ``flat`` cuts them straight).  No gravity.

What it measures (``isph measure plug``).  At rest both ends are arcs of curvature
k = 2 cos θ_m / w (θ_m the apparent angle), and the liquid between them stands at the
capillary suction p − p_o = −σ k.  That suction is what a column in the slot hangs from:
Jurin's ρ g h_b = 2σ cos θ / w is the same balance with gravity, so (p_flat − (p − p_o))
w / (2σ cos θ), p_flat the bulk pressure under a flat surface, is the ratio h_b/h_J of a
column held by this meniscus (``isph measure plug``; rise runs started below Jurin stop
1.6–6 points lower, README) — the rise's meniscus without its reservoir, its gravity, or
its slow viscous approach (a column
creeps to its height with τ ≈ 12μh/(ρgw²), 0.1–0.2 s; a plug settles in the meniscus's
own time).  Slots of w/Δx = 8 … 32 at one h/Δx show how the slot's apparent angle and
suction converge with the meniscus radius in kernel units.

Liquid: that of ``capillary_rise`` (ρ = 1000 kg/m³, σ = 0.01419 N/m, μ = 5 mPa·s), θ 30°.
"""
import math

import numpy as np

from ..config import ConfigError, Param
from ..kinds import FLUID, WALL
from ..neighbors import Box
from . import capillary_rise as _rise
from .base import Setup, lattice, wall_layers

NAME = "slot_plug"
DIMS = (2,)
PARAMS = {
    "geometry.width": Param(0.5e-3, "float", "m", "slot width w between the plates' inner faces "
                            "(a whole number of Δx)", lo=0, lo_open=True),
    "geometry.plug_length": Param(None, "float", "m", "plug length ℓ along the slot, between the "
                                  "ends' contact lines (default 2w + 8h)", lo=0, lo_open=True,
                                  nullable=True),
    "geometry.plate_thickness": _rise.PARAMS["geometry.plate_thickness"],
    "geometry.overhang": Param(None, "float", "m", "how far the plates reach beyond the plug's "
                               "ends (default w/2 + 4h)", lo=0, lo_open=True, nullable=True),
    "initial.ends": Param("arc", "choice", "-", "plug ends at the start: arc (circular, meeting "
                          "the plates at wall.contact_angle_deg) or flat", choices=("arc", "flat")),
}
DEFAULTS = {
    "dim": 2, "fluid.rho": 1000.0, "fluid.sigma": 0.01419, "fluid.mu": 5e-3,
    "gravity": [0.0, 0.0], "wall.contact_angle_deg": 30.0,
    "numerics.dx": 0.0625e-3, "numerics.h_ratio": 3.5, "numerics.t_end": 0.1,
    "output.every": 0.0025,
}


def check(values):
    if values["fluid.sigma"] <= 0:
        raise ConfigError("config key 'fluid.sigma' must be > 0 for a slot plug")
    if any(g != 0 for g in values["gravity"]):
        raise ConfigError("config key 'gravity' must be [0, 0] for a slot plug (its suction "
                          "is read as a uniform pressure between the ends)")
    _rise.check_whole_dx(values, ("geometry.width",))


def layout(cfg, der):
    """Plate and plug dimensions [m] after defaults and lattice rounding (dict)."""
    dx, h = der.dx, der.h
    w = cfg["geometry.width"]
    nl = wall_layers(h, dx)
    t = _rise.plate_thickness(cfg, der)
    ell = cfg["geometry.plug_length"] or 2.0 * w + 8.0 * h
    over = cfg["geometry.overhang"] or 0.5 * w + 4.0 * h
    return {"width": w, "plate_thickness": t, "plug_length": ell, "overhang": over,
            "wall_layers": nl}


def end_depth(theta_deg, width):
    """Sag of a circular end that meets the plates at θ: R(1 − sin θ), R = w/(2 cos θ) [m]
    (0 at θ = 90°; negative, a bulge, above 90°)."""
    c = math.cos(math.radians(theta_deg))
    if abs(c) < 1e-12:
        return 0.0
    R = 0.5 * width / c
    return R * (1.0 - math.sin(math.radians(theta_deg)))


def build(cfg, der):
    dx = der.dx
    lay = layout(cfg, der)
    w, t, ell, over = lay["width"], lay["plate_thickness"], lay["plug_length"], lay["overhang"]
    theta = cfg["wall.contact_angle_deg"]
    fluid = lattice([-0.5 * w, 0.0], [0.5 * w, ell], dx)
    if cfg["initial.ends"] == "arc":
        c = math.cos(math.radians(theta))
        if abs(c) > 1e-12:
            R = 0.5 * w / c  # signed: < 0 for a convex (non-wetting) end
            # the arc's height above its lowest point at x: R − √(R² − x²) (signed R)
            u = fluid[:, 0]
            sag = end_depth(theta, w)
            z = R - np.sign(R) * np.sqrt(np.maximum(R * R - u * u, 0.0))
            keep = (fluid[:, 1] >= sag - z) & (fluid[:, 1] <= ell - sag + z)
            fluid = fluid[keep]
    plate = lattice([0.5 * w, -over], [0.5 * w + t, ell + over], dx)
    left = plate.copy()
    left[:, 0] *= -1.0
    walls = np.concatenate([left, plate])
    x = np.concatenate([fluid, walls])
    kind = np.concatenate([np.full(len(fluid), FLUID), np.full(len(walls), WALL)]).astype(np.int8)
    m = 4.0 * der.h
    half = 0.5 * w + t
    box = Box([-half - m, -over - m], [half + m, ell + over + m], [False, False], 2)
    return Setup(x, np.zeros_like(x), kind, box, info=dict(lay))
