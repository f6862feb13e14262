"""Derived quantities, computed once per run from a resolved config.

Particle volume V = Δx^d, mass m = ρ V, h = h_ratio·Δx, ε = eps_factor·h,
s_ll from σ (Eqs. 20–21; with ``fluid.sigma_model: slab`` from σ/χ, χ the relaxed-slab
factor of :mod:`isph.calibration`), s_ls from θ (Eq. 24, or the wetting calibration of :mod:`isph.wetting`), the virial pressure (Eqs. 22–23),
and the viscous Δt limit of Eq. 10.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import capillary


@dataclass(frozen=True)
class Derived:
    dim: int
    dx: float
    h: float
    V: float
    m: float
    rho: float
    mu: float
    eps: float
    sigma: float
    s_ll: float
    s_ls: float
    p_virial: float
    g: np.ndarray
    dt_visc: float
    chi: float = 1.0  #: σ factor of the relaxed interface used for s_ll (1 = Kirkwood–Buff)

    def as_dict(self):
        d = dict(self.__dict__)
        d["g"] = list(map(float, self.g))
        return d


def strength_ratio(cfg):
    """s_ls/s_ll of the run: ``wall.strength_ratio`` if set, else from θ by Eq. 24 or by
    the wetting calibration (``wall.wetting_model: calibrated``, :mod:`isph.wetting`)."""
    if cfg["wall.strength_ratio"] is not None:
        return float(cfg["wall.strength_ratio"])
    theta = cfg["wall.contact_angle_deg"]
    if cfg["wall.wetting_model"] == "calibrated":
        from .wetting import ratio_for_angle
        return ratio_for_angle(theta, cfg["dim"], cfg["numerics.h_ratio"],
                               cfg["numerics.pressure_gradient"], cfg["numerics.wall_pressure"],
                               gravity=cfg["gravity"],
                               density_relaxation=cfg["numerics.density_relaxation"])
    return capillary.solid_strength(1.0, theta)


def derive(cfg) -> Derived:
    dim = cfg["dim"]
    dx = cfg["numerics.dx"]
    h = cfg["numerics.h_ratio"] * dx
    V = dx ** dim
    rho = cfg["fluid.rho"]
    mu = cfg["fluid.mu"]
    sigma = cfg["fluid.sigma"]
    chi = 1.0
    if sigma > 0 and cfg["fluid.sigma_model"] == "slab":
        from .calibration import check_settings, lookup
        check_settings(cfg)
        chi = lookup(dim, cfg["numerics.h_ratio"], cfg["numerics.pressure_gradient"])
    s_ll = capillary.strength_from_sigma(sigma / chi, dim, dx, h) if sigma > 0 else 0.0
    s_ls = s_ll * strength_ratio(cfg) if sigma > 0 else 0.0
    p_v = capillary.virial_pressure(s_ll, dim, dx, h) if sigma > 0 else 0.0
    dt_visc = 0.25 * rho * h * h / (9.0 * mu) if mu > 0 else math.inf
    return Derived(dim=dim, dx=dx, h=h, V=V, m=rho * V, rho=rho, mu=mu,
                   eps=cfg["numerics.eps_factor"] * h, sigma=sigma, s_ll=s_ll, s_ls=s_ls,
                   p_virial=p_v, g=np.asarray(cfg["gravity"], dtype=np.float64), dt_visc=dt_visc,
                   chi=chi)
