"""Soft sphere–sphere (disc–disc in 2D) contact between rigid bodies: linear spring–dashpot.

For bodies i, j with contact radii R_i, R_j > 0, centres c_i, c_j and velocities v_i, v_j:

    n = (c_j − c_i)/|c_j − c_i|,   δ = R_i + R_j − |c_j − c_i|   (overlap, > 0 in contact)
    δ̇ = −(v_j − v_i) · n          (approach rate; rotation adds nothing along n)
    F_n = k δ + c δ̇,              force on j = +F_n n, on i = −F_n n   (equal, opposite)

with c = 2 ζ √(k m_eff), m_eff = m_i m_j/(m_i + m_j) (m_i if j is fixed) and

    ζ = −ln e / √(π² + ln² e)                                          (damping ratio)

chosen so that the normal restitution coefficient of an isolated collision is exactly e
(the force is not clipped at zero: the dashpot may pull near the end of the contact,
which is what makes e exact; Cundall & Strack, Géotechnique 29 (1979); Schwager &
Pöschel, Phys. Rev. E 78, 051304 (2008) discuss the alternative).  The contact lasts

    t_c = π / √(k/m_eff (1 − ζ²))                                        (half period)

and an undamped contact reaching speed v has its largest overlap δ_max = v √(m_eff/k), so
``stiffness_for`` returns k = m_eff v²/δ_max² (damping only lowers the overlap).

The forces are central, so the torques are zero; the (nb, 3) torque array is returned to
keep the signature of a future tangential (friction) model.  In the paper (§4) the
collision of the wet spheres is purely elastic, e = 1.  Units SI (2D: per unit depth).
"""
import math

import numpy as np

from ._numba import njit
from .rigid import RigidBodies

__all__ = ["damping_ratio", "stiffness_for", "contact_time", "contact_dt",
           "contact_forces", "overlaps"]

STEPS_PER_CONTACT = 20  #: default Δt ≤ t_c / STEPS_PER_CONTACT (see contact_dt)


def _positive(x, name):
    if not (isinstance(x, (int, float, np.integer, np.floating)) and np.isfinite(x) and x > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {x!r}")
    return float(x)


def _restitution(e):
    if not (isinstance(e, (int, float, np.integer, np.floating)) and np.isfinite(e)
            and 0 < e <= 1):
        raise ValueError(f"restitution coefficient e must be in (0, 1], got {e!r}")
    return float(e)


def damping_ratio(e):
    """ζ = −ln e / √(π² + ln² e) for a restitution coefficient e ∈ (0, 1]; ζ(1) = 0."""
    e = _restitution(e)
    le = math.log(e)
    return -le / math.sqrt(math.pi ** 2 + le * le)


def stiffness_for(v_max, m_eff, max_overlap):
    """Spring constant k = m_eff v_max² / δ_max² [N/m] (2D: N/m per unit depth).

    v_max [m/s] the largest normal impact speed expected, m_eff [kg] the reduced mass of
    the pair, max_overlap δ_max [m] the overlap allowed at that speed (e.g. a fraction of
    the sphere radius: δ_max = 0.01 R).  Energy balance ½ m_eff v² = ½ k δ_max² (e = 1).
    """
    v_max = _positive(v_max, "v_max")
    m_eff = _positive(m_eff, "m_eff")
    max_overlap = _positive(max_overlap, "max_overlap")
    return m_eff * v_max ** 2 / max_overlap ** 2


def contact_time(k, m_eff, e=1.0):
    """Duration of a binary contact, t_c = π / √(k/m_eff (1 − ζ²)) [s]."""
    k = _positive(k, "k")
    m_eff = _positive(m_eff, "m_eff")
    z = damping_ratio(e)
    return math.pi / math.sqrt(k / m_eff * (1.0 - z * z))


def contact_dt(k, m_eff, e=1.0, steps_per_contact=STEPS_PER_CONTACT):
    """Time-step limit from contact resolution, Δt_c = t_c / steps_per_contact [s].

    Pass the smallest m_eff of all pairs.  Accuracy of the rebound velocity of an
    isolated collision with kick–drift–kick (measured, n = t_c/Δt):
    e = 1: ≈ 0.15/n² relative (3e-4 at the default n = 20);
    e < 1, dashpot fed the half-step velocity v_{n+½} in the closing kick: first order,
    ≈ 0.35/n at e = 0.5 and ≈ 1/n at e = 0.1 (1.9e-2, 5e-2 at n = 20);
    e < 1, dashpot fed the predicted v_{n+1} ≈ v_{n+½} + F_n Δt/(2M) (``velocity=`` of
    :func:`contact_forces`): second order, 5e-3 at n = 20, 8e-4 at n = 50 (e = 0.5).
    """
    if not (isinstance(steps_per_contact, (int, float, np.integer, np.floating))
            and np.isfinite(steps_per_contact) and steps_per_contact >= 1):
        raise ValueError(f"steps_per_contact must be >= 1, got {steps_per_contact!r}")
    return contact_time(k, m_eff, e) / float(steps_per_contact)


@njit
def _contact_kernel(com, v, mass, radius, fixed, k, zeta, dim):
    nb = com.shape[0]
    F = np.zeros((nb, dim))
    T = np.zeros((nb, 3))
    n = np.zeros(dim)
    for i in range(nb):
        if radius[i] <= 0.0:
            continue
        for j in range(i + 1, nb):
            if radius[j] <= 0.0 or (fixed[i] and fixed[j]):
                continue
            dist2 = 0.0
            for a in range(dim):
                n[a] = com[j, a] - com[i, a]
                dist2 += n[a] * n[a]
            reach = radius[i] + radius[j]
            if dist2 >= reach * reach:
                continue
            dist = math.sqrt(dist2)
            if dist == 0.0:
                continue            # coincident centres: no normal defined
            delta = reach - dist
            ddot = 0.0
            for a in range(dim):
                n[a] /= dist
                ddot -= (v[j, a] - v[i, a]) * n[a]
            if fixed[i]:
                m_eff = mass[j]
            elif fixed[j]:
                m_eff = mass[i]
            else:
                m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
            fn = k * delta + 2.0 * zeta * math.sqrt(k * m_eff) * ddot
            for a in range(dim):
                F[i, a] -= fn * n[a]
                F[j, a] += fn * n[a]
    return F, T


def contact_forces(bodies, k, e, velocity=None):
    """Normal contact forces between all pairs of bodies with radius > 0.

    bodies: :class:`~isph.rigid.RigidBodies`; k [N/m] spring constant (see
    :func:`stiffness_for`); e ∈ (0, 1] restitution coefficient; ``velocity`` (nb, d)
    [m/s], optional, the body velocities fed to the dashpot instead of ``bodies.v`` (in the
    closing half-kick pass the predicted v_{n+1}, see :func:`contact_dt`).  Returns
    (force (nb, d) [N], torque (nb, 3) [N m], zero: central forces).  Pairs of two fixed
    bodies are skipped.  O(nb²), serial (nb is small here).
    """
    if not isinstance(bodies, RigidBodies):
        raise ValueError(f"bodies must be a RigidBodies, got {type(bodies).__name__}")
    k = _positive(k, "k")
    zeta = damping_ratio(e)
    if velocity is None:
        vel = bodies.v
    else:
        vel = np.ascontiguousarray(velocity, dtype=np.float64)
        if vel.shape != bodies.v.shape or not np.all(np.isfinite(vel)):
            raise ValueError(f"velocity must be a finite {bodies.v.shape} array")
    return _contact_kernel(bodies.com, vel, bodies.mass, bodies.radius, bodies.fixed,
                           k, zeta, bodies.dim)


def overlaps(bodies):
    """Overlap δ_ij = R_i + R_j − |c_j − c_i| (nb, nb) [m] of bodies with radius > 0.

    −inf on the diagonal and for pairs with a radius-0 body.  For monitoring the largest
    overlap against the δ_max used for k."""
    if not isinstance(bodies, RigidBodies):
        raise ValueError(f"bodies must be a RigidBodies, got {type(bodies).__name__}")
    c = bodies.com
    dist = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=-1)
    out = bodies.radius[:, None] + bodies.radius[None, :] - dist
    has = bodies.radius > 0
    out[~(has[:, None] & has[None, :])] = -np.inf
    np.fill_diagonal(out, -np.inf)
    return out
