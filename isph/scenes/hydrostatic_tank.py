"""Hydrostatic tank: fluid of depth H at rest in a box of walls, under gravity.

Reference: p(y) = ρ g (H − y) with p = p_o at the free surface (y = H; bottom of the
fluid at y = 0).  Walls: ``wall_layers`` rows of static particles on the same lattice
(enough to fill the kernel).  2D or 3D (z is vertical in 3D).
"""
import numpy as np

from ..config import Param
from ..kinds import FLUID, WALL
from ..neighbors import Box
from .base import Setup, lattice, wall_layers

NAME = "hydrostatic_tank"
DIMS = (2, 3)
PARAMS = {
    "geometry.width": Param(0.1, "float", "m", "tank width (x, and y in 3D)", lo=0, lo_open=True),
    "geometry.depth": Param(0.1, "float", "m", "fluid depth H", lo=0, lo_open=True),
    "geometry.height": Param(None, "float", "m", "wall height (default 1.2 H)", lo=0,
                             lo_open=True, nullable=True),
    "geometry.periodic_x": Param(False, "bool", "-", "periodic side walls in x instead of walls"),
}
DEFAULTS = {
    "fluid.rho": 1000.0, "fluid.mu": 0.1, "numerics.dx": 0.005, "numerics.h_ratio": 2.0,
    "numerics.t_end": 0.5, "output.every": 0.05,
}


def build(cfg, der):
    dim = cfg["dim"]
    W = cfg["geometry.width"]
    H = cfg["geometry.depth"]
    top = cfg["geometry.height"] or 1.2 * H
    dx = der.dx
    nl = wall_layers(der.h, dx)
    t = nl * dx
    per = cfg["geometry.periodic_x"]
    lo_f = [0.0] * (dim - 1) + [0.0]
    hi_f = [W] * (dim - 1) + [H]
    fluid = lattice(lo_f, hi_f, dx)
    if per:
        lo_w = [0.0] * (dim - 1) + [-t]
        hi_w = [W] * (dim - 1) + [top]
    else:
        lo_w = [-t] * (dim - 1) + [-t]
        hi_w = [W + t] * (dim - 1) + [top]
    allw = lattice(lo_w, hi_w, dx)
    inside = np.all((allw[:, :-1] > 0) & (allw[:, :-1] < W), axis=1) & (allw[:, -1] > 0)
    walls = allw[~inside]
    x = np.concatenate([fluid, walls])
    kind = np.concatenate([np.full(len(fluid), FLUID), np.full(len(walls), WALL)]).astype(np.int8)
    v = np.zeros_like(x)
    margin = 4 * t
    lo = [0.0 if per else -margin] * (dim - 1) + [-margin]
    hi = [W if per else W + margin] * (dim - 1) + [top + margin]
    box = Box(lo, hi, [per] * (dim - 1) + [False], dim)
    g = float(np.linalg.norm(cfg["gravity"]))
    return Setup(x, v, kind, box, info={"depth": H, "width": W, "g": g})


def exact_pressure(y, H, rho, g, p_o=0.0):
    return p_o + rho * g * (H - y)
