"""Monaghan (1994) elliptical drop: a free-surface test of the PPE alone.

An initially circular 2D drop of radius ``geometry.radius`` has the velocity field
u = −A₀x, v = +A₀y (A₀ = ``initial.strain_rate``), no gravity, no viscosity, no
surface tension.  It stretches into an ellipse of semi-axes a (x) and b = R²/a (y):

    dA/dt = A² (a⁴ − R⁴)/(a⁴ + R⁴),   da/dt = −a A,   A(0) = A₀, a(0) = R
    (written for R = 1 in REFERENCES.md; here scaled),
    centre pressure p₀ = ½ ρ (a/R)² R² (A² − dA/dt)  → for R = 1: ½ρa²(A² − Ȧ).

Reference at t = 0.0076 s for R = 1, A₀ = 100 s⁻¹, ρ = 1: a = 0.514266, p₀ = 1221.97.
"""
import numpy as np
from scipy.integrate import solve_ivp

from ..config import Param
from ..kinds import FLUID
from ..neighbors import Box
from .base import Setup, centred_lattice

NAME = "elliptical_drop"
DIMS = (2,)
PARAMS = {
    "geometry.radius": Param(1.0, "float", "m", "initial drop radius R", lo=0, lo_open=True),
    "initial.strain_rate": Param(100.0, "float", "1/s", "A₀ of u = −A₀x, v = A₀y"),
}
DEFAULTS = {
    "dim": 2, "fluid.rho": 1.0, "fluid.mu": 0.0, "numerics.dx": 0.025,
    "numerics.h_ratio": 1.3, "numerics.t_end": 0.0075, "output.every": 0.0025,
}


def build(cfg, der):
    R = cfg["geometry.radius"]
    A0 = cfg["initial.strain_rate"]
    x = centred_lattice(R, der.dx, 2)
    x = x[(x ** 2).sum(1) < R * R]
    v = np.stack([-A0 * x[:, 0], A0 * x[:, 1]], axis=1)
    kind = np.full(len(x), FLUID, dtype=np.int8)
    L = 6.0 * R + 4.0 * der.h
    box = Box([-L, -L], [L, L], [False, False], 2)
    return Setup(x, v, kind, box, info={"radius": R, "strain_rate": A0})


def exact(t, R=1.0, A0=100.0, rho=1.0):
    """Semi-axes (a, b) and centre pressure of the exact solution at time t [s]."""
    def rhs(_, y):
        A, a = y
        a4 = (a / R) ** 4
        return [A * A * (a4 - 1.0) / (a4 + 1.0), -a * A]
    sol = solve_ivp(rhs, (0.0, t), [A0, R], rtol=1e-11, atol=1e-13)
    A, a = sol.y[:, -1]
    dA = rhs(t, [A, a])[0]
    p0 = 0.5 * rho * a * a * (A * A - dA)
    return {"a": a, "b": R * R / a, "p_centre": p0, "A": A}
