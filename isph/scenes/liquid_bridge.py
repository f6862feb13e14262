r"""Two wet spheres collide head-on; their drops form a liquid bridge (paper §4, Figs. 15–17).

Geometry (3D, axis x).  Two spheres of diameter ``geometry.sphere_diameter`` (paper
50 µm) each carry half of ``geometry.liquid_volume`` (paper 1072 µm³) as a sessile drop
on the facing side: a spherical cap of radius r whose centre lies at distance δ from
the sphere centre, with the static contact angle θ (``wall.contact_angle_deg``; the
paper gives none; default 90°: at Δx = 1.5 µm a drop of θ ≤ 75° is two to three
particles thick and sinks into the wall particles — 60 % of the liquid inside R
within 3 µs at 30°, a third at 60° — with this engine's wall model, which the sessile-
drop scene shows too at R₀/Δx = 4; at 90° no liquid enters the wall while settling),

    δ² = R² + r² − 2 R r cos θ,
    V_drop = 4/3 π r³ − V_lens(R, r, δ),
    V_lens = π (R + r − δ)² (δ² + 2δr − 3r² + 2δR + 6rR − 3R²) / (12 δ),

r solved for V_drop = V/2, then adjusted so that the lattice holds round(V/2 / Δx³)
particles (the liquid mass is exact).  The apex stands H = δ + r − R above the sphere;
the apices start ``geometry.gap`` apart (default 2h + Δx: just beyond the pair-force
range, so the drops settle without touching).

Model no more than the scene needs.  Fluid is lattice points (the spheres' own cell-
centred lattices) outside the sphere and inside the cap.  Wall particles fill only a
shell of the kernel support, thickness 2h (``geometry.shell_thickness``), and only the
cap of half-angle ``geometry.cap_half_angle_deg`` about the facing axis that liquid can
reach: the wetted half-angle of a bridge of volume V between touching spheres is about
(2V/(πR³))^¼ (≈ 26° here), but liquid squeezed out of the gap at contact spreads to a
ring reaching 44° (measured, 0.2 m/s at Δx = 1.5 µm; 22° at 1 m/s), plus the kernel
reach 2h/R (≈ 21° at Δx = 1.5 µm): default 70°, i.e. (1 − cos 70°)/2 = 33 % of the
full shell (180° = full shell, for the check that the outcome does not change;
``isph measure bridge`` reports ``cap_ok``).  Mass and inertia are those of the full solid
sphere of ``solid.density`` (default glass, 2500 kg/m³), via ``rigid.solid_sphere``.

Dynamics.  For ``initial.settle_time`` the spheres are held fixed and the drops relax
from the lattice cap to their equilibrium shape (default 3 µs ≈ 2 capillary times
√(ρ r³/σ) at Δx = 1.5 µm; the launch transient is then below the velocity noise of the
pair-force fluid).  At the end of it each sphere is launched with ±½ ``initial.
approach_velocity`` along x, its drop with it (the paper launches one sphere at the
other at rest: the same collision in the centre-of-mass frame).  Contact: linear
spring–dashpot of restitution ``solid.restitution`` (paper: e = 1), stiffness such that
a head-on collision at ``solid.contact_speed`` overlaps ``solid.contact_overlap``·R.

The run ends early (``monitor.stop``) once the outcome is decided, ``monitor.linger``
later: *ruptured* — no connected liquid component (particles linked within
``monitor.link`` Δx) comes within ``monitor.wet_reach``·h of both spheres' surfaces
for ``monitor.rupture_hold`` after a bridge
existed; *agglomerated* — after a bridge formed, the spheres separated and then
approach again (relative normal speed below −1 % of the approach velocity) with the
bridge intact.  See :mod:`isph.measure.bridge` (``isph measure bridge``).

References: critical velocity 1.1 m/s (paper), 2.6 m/s (Kan et al. 2015, CIP/VOF);
Ennis et al. (1991) Eq. 30, v_c = (3πμR²/(2M)) (1 + 1/e) ln(y/y_a), with y the
liquid layer (here the drop height H) and y_a the asperity height
(``geometry.asperity_height``, default 0.06 µm, which with H ≈ 5 µm gives the paper's
≈ 0.16 m/s for glass; the paper does not state its y, y_a).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .. import contact
from ..bodies import BodySystem
from ..config import ConfigError, Param
from ..kinds import FLUID, SOLID
from ..neighbors import Box
from ..rigid import RigidBodies, count_full_shell, solid_sphere, sphere_shell_lattice
from .base import Setup

NAME = "liquid_bridge"
DIMS = (3,)
PARAMS = {
    "geometry.sphere_diameter": Param(50e-6, "float", "m", "sphere diameter d = 2R (paper: "
                                      "50 µm)", lo=0, lo_open=True),
    "geometry.liquid_volume": Param(1072e-18, "float", "m^3", "total liquid volume, half on "
                                    "each sphere (paper: 1072 µm³)", lo=0, lo_open=True),
    "geometry.gap": Param(None, "float", "m", "initial distance between the drop apices "
                          "(default 2h + Δx)", lo=0, lo_open=True, nullable=True),
    "geometry.shell_thickness": Param(None, "float", "m", "wall-particle shell thickness "
                                      "inside R (default: kernel support 2h)", lo=0,
                                      lo_open=True, nullable=True),
    "geometry.cap_half_angle_deg": Param(70.0, "float", "deg", "half-angle of the modelled "
                                         "wall cap about the facing axis (180: full shell)",
                                         lo=0, lo_open=True, hi=180),
    "geometry.asperity_height": Param(0.06e-6, "float", "m", "asperity height y_a of Ennis "
                                      "Eq. 30 (reference only)", lo=0, lo_open=True),
    "solid.density": Param(2500.0, "float", "kg/m^3", "sphere density (glass); mass and "
                           "inertia of the full solid sphere", lo=0, lo_open=True),
    "solid.restitution": Param(1.0, "float", "-", "normal restitution coefficient e of the "
                               "sphere contact (paper: 1)", lo=0, lo_open=True, hi=1),
    "solid.contact_speed": Param(5.0, "float", "m/s", "impact speed at which the contact "
                                 "overlap is solid.contact_overlap·R (sets the stiffness)",
                                 lo=0, lo_open=True),
    "solid.contact_overlap": Param(0.01, "float", "-", "overlap / R at solid.contact_speed",
                                   lo=0, lo_open=True, hi=0.5),
    "solid.steps_per_contact": Param(20, "int", "-", "Δt ≤ contact time / this", lo=1),
    "solid.wall_acceleration": Param("nonpressure", "choice", "-", "body force entering the "
                                     "wall Neumann pressure (see isph.bodies)",
                                     choices=("nonpressure", "full", "none")),
    "initial.approach_velocity": Param(1.0, "float", "m/s", "relative velocity of the "
                                       "spheres at launch (each gets ±half)", lo=0),
    "initial.settle_time": Param(3e-6, "float", "s", "spheres held fixed while the drops "
                                 "settle; launch at this time", lo=0),
    "monitor.stop": Param(True, "bool", "-", "end the run once the outcome is decided"),
    "monitor.link": Param(1.5, "float", "Δx", "liquid particles closer than this × Δx are "
                          "connected (bridge detection)", lo=1.0, hi=4.0),
    "monitor.wet_reach": Param(1.0, "float", "h", "liquid within R + this × h of a sphere's "
                               "centre wets it (the liquid rests ≈ 2 Δx = 0.67 h off R)",
                               lo=0, lo_open=True, hi=2.0),
    "monitor.every": Param(5, "int", "-", "steps between bridge-connectivity checks", lo=1),
    "monitor.rupture_hold": Param(1e-6, "float", "s", "a bridge counts as ruptured once "
                                  "broken this long", lo=0),
    "monitor.linger": Param(2e-6, "float", "s", "keep running this long after the outcome "
                            "(frames for Figs. 15–17)", lo=0),
}
DEFAULTS = {
    "dim": 3, "fluid.rho": 1000.0, "fluid.mu": 1e-3, "fluid.sigma": 0.071,
    "wall.contact_angle_deg": 90.0, "numerics.dx": 1.5e-6, "numerics.h_ratio": 3.0,
    "numerics.t_end": 80e-6, "output.every": 1e-6,
}


def check(values):
    if values["numerics.t_end"] <= values["initial.settle_time"]:
        raise ConfigError("config key 'numerics.t_end' must exceed initial.settle_time")


# ----------------------------------------------------------------------------- geometry
def lens_volume(R, r, d):
    """Volume of the intersection of balls of radii R, r with centres d apart [m³]."""
    if d >= R + r:
        return 0.0
    if d <= abs(R - r):
        return 4.0 / 3.0 * math.pi * min(R, r) ** 3
    return (math.pi * (R + r - d) ** 2
            * (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) / (12 * d))


def cap_centre_distance(R, r, theta_deg):
    """δ of a liquid ball of radius r meeting a sphere R at contact angle θ."""
    c = math.cos(math.radians(theta_deg))
    return math.sqrt(R * R + r * r - 2.0 * R * r * c)


def drop_volume(R, r, theta_deg):
    """Volume of the sessile cap (liquid ball minus the lens inside the sphere) [m³]."""
    d = cap_centre_distance(R, r, theta_deg)
    return 4.0 / 3.0 * math.pi * r ** 3 - lens_volume(R, r, d)


def sessile_cap(R, V, theta_deg):
    """(r, δ, H, β): cap radius, centre distance, apex height, wetted half-angle [rad]."""
    r = brentq(lambda r: drop_volume(R, r, theta_deg) - V, 1e-6 * R, 100 * R, xtol=1e-15 * R)
    d = cap_centre_distance(R, r, theta_deg)
    beta = math.acos(max(-1.0, min(1.0, (R * R + d * d - r * r) / (2 * R * d))))
    return r, d, d + r - R, beta


def _grid(centre, reach, dx):
    n = int(math.ceil(reach / dx)) + 1
    g = (np.arange(-n, n) + 0.5) * dx
    pts = np.stack([a.ravel() for a in np.meshgrid(g, g, g, indexing="ij")], axis=1)
    return pts + centre


def cap_particles(centre, axis, R, V, theta_deg, dx):
    """Fluid lattice points of one sessile drop: |x − c| ≥ R, |x − c − δ â| < r, with r
    adjusted (bisection) so that their number is round(V/Δx³).  Returns (x, r, δ, H, β)."""
    r0, d0, H0, beta = sessile_cap(R, V, theta_deg)
    n_target = max(1, int(round(V / dx ** 3)))
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    pts = _grid(np.zeros(3), R + 2 * r0 + 2 * dx, dx)
    rc = np.linalg.norm(pts, axis=1)
    pts, rc = pts[rc >= R], rc[rc >= R]

    def inside(r):
        d = cap_centre_distance(R, r, theta_deg)
        return np.linalg.norm(pts - d * axis, axis=1) < r

    lo, hi = 0.5 * r0, 1.5 * r0
    for _ in range(60):                     # smallest r holding n_target points
        mid = 0.5 * (lo + hi)
        if inside(mid).sum() >= n_target:
            hi = mid
        else:
            lo = mid
    sel = inside(hi)
    x = pts[sel]
    if len(x) > n_target:                   # ties on the lattice: drop the outermost
        d = cap_centre_distance(R, hi, theta_deg)
        far = np.argsort(np.linalg.norm(x - d * axis, axis=1), kind="stable")
        x = x[np.sort(far[:n_target])]
    d = cap_centre_distance(R, hi, theta_deg)
    _, _, _, beta = sessile_cap(R, V, theta_deg)
    return x + centre, hi, d, d + hi - R, beta


def layout(cfg, h, dx):
    """Sphere radius, centres, shell thickness and cap geometry of a config (no particles)."""
    R = 0.5 * cfg["geometry.sphere_diameter"]
    V = 0.5 * cfg["geometry.liquid_volume"]
    theta = cfg["wall.contact_angle_deg"]
    r, d, H, beta = sessile_cap(R, V, theta)
    gap = cfg["geometry.gap"] if cfg["geometry.gap"] is not None else 2.0 * h + dx
    a = R + H + 0.5 * gap
    t = cfg["geometry.shell_thickness"] or min(2.0 * h, R)
    return {"R": R, "V_drop": V, "r_cap": r, "delta": d, "H": H, "beta_deg": math.degrees(beta),
            "gap": gap, "half_distance": a, "shell": t,
            "centres": np.array([[-a, 0.0, 0.0], [a, 0.0, 0.0]])}


def ennis_critical_velocity(mu, R, M, e, y, y_a):
    """Ennis et al. (1991) Eq. 30: v_c = (3πμR²/(2M)) (1 + 1/e) ln(y/y_a) [m/s]."""
    return 3.0 * math.pi * mu * R * R / (2.0 * M) * (1.0 + 1.0 / e) * math.log(y / y_a)


def particle_counts(cfg, h, dx):
    """Wall particles modelled (cap shell) and of the full shell, per sphere."""
    L = layout(cfg, h, dx)
    cap = sphere_shell_lattice(np.zeros(3), L["R"], dx, L["shell"], 3, cap_axis=[1.0, 0, 0],
                               cap_half_angle_deg=cfg["geometry.cap_half_angle_deg"])
    return len(cap), count_full_shell(np.zeros(3), L["R"], dx, L["shell"], 3)


# ----------------------------------------------------------------------------- build
def build(cfg, der):
    from ..measure.bridge import BridgeMonitor

    dx, h = der.dx, der.h
    L = layout(cfg, h, dx)
    R, c = L["R"], L["centres"]
    axes = np.array([[1.0, 0, 0], [-1.0, 0, 0]])          # each faces the other
    theta = cfg["wall.contact_angle_deg"]
    drops = [cap_particles(c[b], axes[b], R, L["V_drop"], theta, dx)[0] for b in range(2)]
    shells = [sphere_shell_lattice(c[b], R, dx, L["shell"], 3, cap_axis=axes[b],
                                   cap_half_angle_deg=cfg["geometry.cap_half_angle_deg"])
              for b in range(2)]
    fluid = np.concatenate(drops)
    nf = len(fluid)
    x = np.concatenate([fluid] + shells)
    kind = np.concatenate([np.full(nf, FLUID)] + [np.full(len(s), SOLID) for s in shells])
    kind = kind.astype(np.int8)
    body = np.concatenate([np.full(nf, -1)] + [np.full(len(s), b) for b, s in enumerate(shells)])
    carry = np.concatenate([np.full(len(drops[0]), 0), np.full(len(drops[1]), 1),
                            np.full(len(x) - nf, -1)])
    M, I = solid_sphere(R, cfg["solid.density"], 3)
    rb = RigidBodies.from_particles(x, body, der.m, mass=[M, M], inertia=[I, I], com=c,
                                    radius=[R, R])
    m_eff = 0.5 * M
    k = contact.stiffness_for(cfg["solid.contact_speed"], m_eff,
                              cfg["solid.contact_overlap"] * R)
    v0 = cfg["initial.approach_velocity"]
    launch = np.array([[0.5 * v0, 0.0, 0.0], [-0.5 * v0, 0.0, 0.0]])
    monitor = BridgeMonitor(dx=dx, radius=R, link=cfg["monitor.link"] * dx,
                            every=cfg["monitor.every"], rupture_hold=cfg["monitor.rupture_hold"],
                            linger=cfg["monitor.linger"], u_tol=max(0.01 * v0, 1e-4),
                            stop=cfg["monitor.stop"], n_fluid=nf,
                            reach=R + cfg["monitor.wet_reach"] * h)
    bodies = BodySystem(rb, restitution=cfg["solid.restitution"], stiffness=k,
                        steps_per_contact=cfg["solid.steps_per_contact"], gravity=cfg["gravity"],
                        release_time=cfg["initial.settle_time"], launch_v=launch, carry=carry,
                        monitor=monitor, h=h, wall_acceleration=cfg["solid.wall_acceleration"])
    span = L["half_distance"] + R
    box = Box([-span - 20 * R, -6 * R, -6 * R], [span + 20 * R, 6 * R, 6 * R],
              [False] * 3, 3)
    n_cap, n_full = particle_counts(cfg, h, dx)
    info = {**{k_: v for k_, v in L.items() if k_ != "centres"}, "mass": M, "inertia": I,
            "stiffness": k, "contact_time": contact.contact_time(k, m_eff, cfg["solid.restitution"]),
            "n_fluid": nf, "n_solid": len(x) - nf, "n_solid_full_shell": 2 * n_full,
            "ennis_v_c": ennis_critical_velocity(der.mu, R, M, cfg["solid.restitution"], L["H"],
                                                 cfg["geometry.asperity_height"])}
    return Setup(x, np.zeros_like(x), kind, box, body=body, bodies=bodies, info=info)
