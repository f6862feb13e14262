"""Static drop: a square (2D) / cube (3D) of liquid relaxing to a circle / sphere.

Geometry.  A square/cube of side L = ``geometry.side`` centred on the origin, filled with
the lattice (cell centres, spacing Δx), at rest, no gravity.  Surface tension pulls it
round; viscosity (``fluid.mu``) damps the shape oscillation so that it comes to rest.

Reference (Young–Laplace; REFERENCES.md): once at rest the pressure jumps by

    Δp = σ/R (2D cylinder),   Δp = 2σ/R (3D sphere)

across the surface, R the radius of the equal-area circle / equal-volume sphere of the
particles (R = L/√π in 2D, L (3/(4π))^(1/3) in 3D, up to the lattice).  The pressure is
the physical one, Frame.p = p_ISPH + P_v: the ISPH pressure holds the cohesion of the
pairwise force as well as the curvature, p_ISPH(centre) − p_o = −P_v + Δp with the
virial pressure P_v (Eqs. 22–23, negative), which is ≈ 6σ/(2h) in size and so 10–20×
Δp.  This scene therefore also checks the sign and the size of P_v
(``isph measure laplace`` reports the P_v that the measurement implies).

Slab (``geometry.shape: slab``): the cleanest check of the virial term.  A layer of
thickness L, periodic in x with period L, free surfaces at y = ±L/2: no curvature, so the
bulk pressure must be exactly p_ISPH − p_o = −P_v (Δp = 0), and the mechanical surface
tension of the configuration can be summed directly from the pair forces
(``isph measure laplace`` reports it for slabs).

Bubble (``geometry.shape: bubble``): the concave counterpart of the drop, the shape of a
meniscus.  A periodic square/cube of side ``geometry.box`` filled with the lattice, with a
square/cube hole of side L at its centre; the hole relaxes to a circle/sphere and the
liquid's pressure settles at p_o − σ/R (2D) / p_o − 2σ/R (3D), R the radius of the
equal-area / equal-volume hole.  A drop and a bubble of the same R share any error of
the bulk pressure (the virial pressure P_v, 10–20× the jump), so half the difference of
their two jumps is free of it and measures the pairwise force's tension at ±1/R
(``isph measure laplace`` → ``dp``, ``sigma_implied``).  Measured at h/Δx 3.5,
renormalised: README.

Units: arbitrary and consistent (ρ = 1, σ = 1 by default).
"""
import numpy as np

from ..config import ConfigError, Param
from ..kinds import FLUID
from ..measure.laplace import laplace_jump
from ..measure.oscillation import equivalent_radius
from ..neighbors import Box
from .base import Setup, lattice

NAME = "static_drop"
DIMS = (2, 3)
PARAMS = {
    "geometry.side": Param(1.6, "float", "m", "side L of the initial square (2D) / cube (3D); "
                           "slab: thickness and x-period", lo=0, lo_open=True),
    "geometry.shape": Param("square", "choice", "-", "square (square/cube → circle/sphere), slab "
                            "(flat layer periodic in x; 2D and 3D) or bubble (square/cube hole "
                            "of side L in a periodic box of liquid)",
                            choices=("square", "slab", "bubble")),
    "geometry.box": Param(0.0, "float", "m", "bubble only: side of the periodic box "
                          "(0: L + 16h, so that liquid lies ≥ 4h from the relaxed hole)", lo=0),
}
DEFAULTS = {
    "dim": 2, "fluid.rho": 1.0, "fluid.sigma": 1.0, "fluid.mu": 0.05,
    "numerics.dx": 0.05, "numerics.h_ratio": 3.75, "numerics.t_end": 10.0,
    "output.every": 0.1,
}


def check(values):
    if values["fluid.sigma"] <= 0:
        raise ConfigError("config key 'fluid.sigma' must be > 0 for a static drop")
    if values["geometry.box"] and values["geometry.shape"] != "bubble":
        raise ConfigError("config key 'geometry.box' applies to geometry.shape: bubble only, "
                          f"not {values['geometry.shape']!r}")


def build(cfg, der):
    dim = cfg["dim"]
    L = cfg["geometry.side"]
    x = lattice([-0.5 * L] * dim, [0.5 * L] * dim, der.dx)
    kind = np.full(len(x), FLUID, dtype=np.int8)
    B = 1.5 * L + 4.0 * der.h
    if cfg["geometry.shape"] == "slab":
        n = int(np.floor(L / der.dx + 1e-9))
        Lp = n * der.dx  # period = the lattice's extent, so the images tile exactly
        if Lp <= 4.0 * der.h:
            raise ConfigError(f"config key 'geometry.side': the slab period {Lp} must exceed "
                              f"the kernel diameter 4h = {4.0 * der.h}")
        box = Box([-0.5 * L] * (dim - 1) + [-B], [-0.5 * L + Lp] * (dim - 1) + [B],
                  [True] * (dim - 1) + [False], dim)
        return Setup(x, np.zeros_like(x), kind, box, info={"R": np.inf, "dp": 0.0,
                                                          "p_centre": 0.0, "period": Lp})
    if cfg["geometry.shape"] == "bubble":
        return _bubble(cfg, der, dim, L)
    box = Box([-B] * dim, [B] * dim, [False] * dim, dim)
    R = float(equivalent_radius(len(x), der.dx, dim))
    return Setup(x, np.zeros_like(x), kind, box, info={"R": R, **exact(R, der.sigma, dim)})


def _bubble(cfg, der, dim, L):
    side = cfg["geometry.box"] or L + 16.0 * der.h
    n = int(np.floor(side / der.dx + 1e-9))
    Lp = n * der.dx  # period = the lattice's extent, so the images tile exactly
    if L <= 2.0 * der.dx:
        raise ConfigError(f"config key 'geometry.side': a bubble of side {L} must span more than "
                          f"2 dx = {2.0 * der.dx}")
    if Lp - L < 8.0 * der.h:
        raise ConfigError(f"config key 'geometry.box': the box {Lp} must exceed the hole "
                          f"(geometry.side = {L}) by 8h = {8.0 * der.h}")
    x = lattice([-0.5 * Lp] * dim, [0.5 * Lp] * dim, der.dx)
    x = x[np.any(np.abs(x) > 0.5 * L, axis=1)]
    kind = np.full(len(x), FLUID, dtype=np.int8)
    box = Box([-0.5 * Lp] * dim, [0.5 * Lp] * dim, [True] * dim, dim)
    R = float(bubble_radius(len(x), der.dx, dim, Lp))
    return Setup(x, np.zeros_like(x), kind, box,
                 info={"R": R, "period": Lp, **exact(-R, der.sigma, dim)})


def bubble_radius(n_liquid, dx, dim, period):
    """Radius [m] of the circle / sphere with the area / volume of a periodic box of side
    ``period`` that ``n_liquid`` particles of volume Δx^d leave empty."""
    hole = period**dim - n_liquid * dx**dim
    if not hole > 0:
        raise ValueError(f"{n_liquid} particles of spacing {dx} fill the box of side {period}: "
                         "no bubble")
    return float(np.sqrt(hole / np.pi) if dim == 2 else np.cbrt(3.0 * hole / (4.0 * np.pi)))


def exact(R, sigma, dim, p_o=0.0):
    """Young–Laplace reference: centre pressure p_o + σ/R (2D) or p_o + 2σ/R (3D) [Pa].

    A negative R is a bubble: the liquid's pressure p_o − σ/|R| (2D), p_o − 2σ/|R| (3D)."""
    dp = float(np.sign(R) * laplace_jump(sigma, abs(R), dim))
    return {"dp": dp, "p_centre": p_o + dp}
