"""Free sphere (3D) or disc (2D) of wall particles in fluid: the momentum-exchange test.

A rigid ball of radius ``geometry.radius`` R (its wall particles fill a shell of
``geometry.shell_thickness``, default the whole ball) sits at the centre of

* a fully periodic box of edge ``geometry.box`` filled with fluid (default; use
  ``numerics.free_surface: none``, the scene default), or
* a free drop of radius ``geometry.drop_radius`` around it (open domain; set
  ``numerics.free_surface: nair_tomar``), which has no periodic images, so angular
  momentum about the centre is meaningful.

The ball starts with ``initial.velocity`` [m/s] and ``initial.omega`` [rad/s]; the
fluid is at rest.  Mass and inertia are those of a homogeneous ball (disc) of
``solid.density``.  Reference (no external force, gravity zero): the total linear
momentum of fluid + ball stays at its initial value M v₀ (to round-off, see
:mod:`isph.bodies`); the angular momentum of the free-drop variant likewise, up to the
integrator's Δt² pressure term (and exactly only for μ = 0: the Morris viscous pair
force is not central).
"""
import math

import numpy as np

from ..bodies import BodySystem
from ..config import ConfigError, Param
from ..kinds import FLUID, SOLID
from ..neighbors import Box
from ..rigid import RigidBodies, solid_sphere, sphere_shell_lattice
from .base import Setup

NAME = "sphere_in_box"
DIMS = (2, 3)
PARAMS = {
    "geometry.box": Param(0.048, "float", "m", "edge of the periodic fluid box (rounded to an "
                          "even number of Δx)", lo=0, lo_open=True),
    "geometry.radius": Param(0.008, "float", "m", "radius R of the rigid ball/disc",
                             lo=0, lo_open=True),
    "geometry.shell_thickness": Param(None, "float", "m", "thickness of the wall-particle "
                                      "shell inside R (default: the full ball)", lo=0,
                                      lo_open=True, nullable=True),
    "geometry.drop_radius": Param(None, "float", "m", "instead of the periodic box: a free "
                                  "drop of this radius around the ball", lo=0, lo_open=True,
                                  nullable=True),
    "solid.density": Param(2000.0, "float", "kg/m^3", "density of the ball (mass and inertia "
                           "of the full homogeneous ball)", lo=0, lo_open=True),
    "solid.wall_acceleration": Param("nonpressure", "choice", "-", "body force entering the "
                                     "wall Neumann pressure (see isph.bodies)",
                                     choices=("nonpressure", "full", "none")),
    "initial.velocity": Param(None, "floats", "m/s", "initial ball velocity (dim components; "
                              "default zero)", nullable=True),
    "initial.omega": Param(None, "floats", "rad/s", "initial angular velocity (3 components, "
                           "2D: z only; default zero)", nullable=True),
}
DEFAULTS = {
    "dim": 2, "fluid.rho": 1000.0, "fluid.mu": 1e-3, "numerics.dx": 1e-3,
    "numerics.h_ratio": 3.0, "numerics.free_surface": "none", "numerics.t_end": 0.5,
    "output.every": 0.1,
}


def check(values):
    d = values["dim"]
    v = values["initial.velocity"]
    if v is not None and len(v) != d:
        raise ConfigError(f"config key 'initial.velocity' must have {d} components")
    w = values["initial.omega"]
    if w is not None:
        if len(w) != 3:
            raise ConfigError("config key 'initial.omega' must have 3 components")
        if d == 2 and (w[0] != 0 or w[1] != 0):
            raise ConfigError("config key 'initial.omega': in 2D only the z component")
    R = values["geometry.radius"]
    Rd = values["geometry.drop_radius"]
    if Rd is not None and Rd <= R:
        raise ConfigError("config key 'geometry.drop_radius' must exceed geometry.radius")
    if Rd is None and values["geometry.box"] <= 2 * R:
        raise ConfigError("config key 'geometry.box' must exceed the ball diameter")


def build(cfg, der):
    d, dx = cfg["dim"], der.dx
    R = cfg["geometry.radius"]
    t = cfg["geometry.shell_thickness"] or R
    Rd = cfg["geometry.drop_radius"]
    if Rd is None:
        n = 2 * max(1, int(round(cfg["geometry.box"] / (2 * dx))))   # even: centre on lattice
        L = n * dx
        c = np.full(d, 0.5 * L)
        axis = (np.arange(n) + 0.5) * dx
        fluid = np.stack([g.ravel() for g in np.meshgrid(*([axis] * d), indexing="ij")], 1)
        box = Box([0.0] * d, [L] * d, [True] * d, d)
        if L < 4 * der.h:
            raise ConfigError("config key 'geometry.box' must be at least 4h")
    else:
        c = np.zeros(d)
        m = int(math.ceil(Rd / dx)) + 1
        axis = (np.arange(-m, m) + 0.5) * dx
        fluid = np.stack([g.ravel() for g in np.meshgrid(*([axis] * d), indexing="ij")], 1)
        fluid = fluid[np.linalg.norm(fluid, axis=1) < Rd]
        box = Box([-4 * Rd] * d, [4 * Rd] * d, [False] * d, d)
    fluid = fluid[np.linalg.norm(fluid - c, axis=1) >= R]
    solid = sphere_shell_lattice(c, R, dx, t, d)
    x = np.concatenate([fluid, solid])
    nf = len(fluid)
    kind = np.concatenate([np.full(nf, FLUID), np.full(len(solid), SOLID)]).astype(np.int8)
    body = np.concatenate([np.full(nf, -1), np.zeros(len(solid), dtype=np.int64)])
    M, I = solid_sphere(R, cfg["solid.density"], d)
    rb = RigidBodies.from_particles(x, body, der.m, mass=[M], inertia=[I], com=c[None, :],
                                    radius=[R])
    v0 = np.asarray(cfg["initial.velocity"] or [0.0] * d)
    w0 = np.asarray(cfg["initial.omega"] or [0.0] * 3)
    rb.v[0] = v0
    rb.omega[0] = w0
    v = np.zeros_like(x)
    r = np.zeros((len(solid), 3))
    r[:, :d] = solid - c
    v[nf:] = v0 + np.cross(w0, r)[:, :d]
    bodies = BodySystem(rb, gravity=cfg["gravity"], h=der.h,
                        wall_acceleration=cfg["solid.wall_acceleration"])
    return Setup(x, v, kind, box, body=body, bodies=bodies,
                 info={"mass": M, "inertia": I, "n_fluid": nf, "n_solid": len(solid)})
