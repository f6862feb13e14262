"""Free rigid bodies made of wall particles (SOLID kind), 2D and 3D.

A rigid body is a set of SOLID particles that move together.  Its state is the centre
of mass ``com`` [m], velocity ``v`` [m/s], orientation quaternion ``q`` = (w, x, y, z)
and angular velocity ``omega`` [rad/s] (world frame, always 3 components; in 2D only
the z component is used).  Each particle carries a fixed body-frame offset ``s`` from
the com, so at any time

    x_p = com + R(q) s_p,        v_p = v + ω × (x_p − com).                      (1)

Hydrodynamic forces f_p on the body particles (from the fluid engine) are reduced to

    F = Σ_p f_p,                 T = Σ_p (x_p − com) × f_p,                      (2)

and the body is advanced with a kick–drift–kick (velocity Verlet) splitting:

* ``kick``:  v += F/M Δt½ ;  world angular momentum L = R I_b Rᵀ ω gets L += T Δt½,
  then ω = R I_b⁻¹ Rᵀ L (exact for the torque part, orientation frozen).
* ``drift``: com += v Δt ;  the torque-free Euler equations in the body frame,
  I_b ω̇_b = −ω_b × (I_b ω_b) (the gyroscopic term), are integrated together with q by
  the symplectic splitting of Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107,
  5840 (1997) (the NO_SQUISH scheme of Miller et al., J. Chem. Phys. 116, 8649 (2002)):
  exact rotations about the principal axes 1(½Δt) 2(½Δt) 3(Δt) 2(½Δt) 1(½Δt).  World L
  is conserved to round-off, kinetic energy has a bounded O(Δt²) error.  An isotropic
  body (a sphere) is rotated exactly by the angle |ω|Δt about ω instead.  In 2D the
  rotation is about z only and is exact: θ += ω_z Δt.

Body frame = principal axes.  ``inertia_body`` (nb, 3, 3) is diagonal: in 3D the
principal moments [kg m²]; in 2D only ``[2, 2]`` is non-zero and holds the moment
about z per unit depth [kg m] (mass in 2D is per unit depth too, [kg/m]).  ``q`` maps
body to world; at construction it is the rotation onto the principal axes (the identity
for an isotropic body and always in 2D).

The paper (Nair & Pöschel 2018, §2 and §4; Nair & Tomar 2014) models free solids by wall
particles belonging to rigid bodies; momentum is conserved by the force balance across
the solid–liquid interface, i.e. (2) with f_p the reaction of the fluid on particle p.

Also here: ``solid_sphere`` (analytic mass/inertia), ``sphere_shell_lattice`` and
``count_full_shell`` (particle generators for a spherical shell or cap of wall particles).

Kernels are serial ``njit``: nb is a handful and np a few 10⁴, so each call costs
microseconds next to the pressure solve, while ``parallel=True`` would triple the
compile time.  Each body's sums run over its own contiguous particle rows in a fixed
order, so results are bitwise reproducible for any thread count.
"""
from dataclasses import dataclass, field
import math

import numpy as np

from ._numba import njit

__all__ = [
    "RigidBodies", "particle_mass_properties", "solid_sphere", "kick", "drift",
    "particle_state", "sum_forces", "kinetic_energy", "linear_momentum",
    "angular_momentum", "sphere_shell_lattice", "count_full_shell",
]

_ISO_TOL = 1e-12      # relative spread of principal moments below which a body is isotropic
_QNORM_TOL = 1e-10    # allowed |‖q‖ − 1| on input

_ARRAY_KEYS = ("mass", "inertia_body", "com", "q", "v", "omega", "radius", "fixed",
               "pid", "body_of", "offset_body")


# ----------------------------------------------------------------------------- kernels
@njit
def _quat_mat(q, R):
    """R(q) for a unit quaternion q = (w, x, y, z), written into R (3, 3)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit
def _quat_mul(a, b, out):
    """Hamilton product out = a ⊗ b (out may not alias a or b)."""
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]


@njit
def _normalise(q):
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for k in range(4):
        q[k] /= n


@njit
def _isotropic(Ib, b):
    a, c, e = Ib[b, 0, 0], Ib[b, 1, 1], Ib[b, 2, 2]
    hi = max(a, max(c, e))
    lo = min(a, min(c, e))
    return hi - lo <= _ISO_TOL * hi


@njit
def _kick_kernel(mass, Ib, q, v, omega, fixed, force, torque, dt, dim):
    nb = mass.shape[0]
    R = np.empty((3, 3))
    for b in range(nb):
        if fixed[b]:
            for k in range(dim):
                v[b, k] = 0.0
            for k in range(3):
                omega[b, k] = 0.0
            continue
        for k in range(dim):
            v[b, k] += force[b, k] / mass[b] * dt
        if dim == 2:
            omega[b, 2] += torque[b, 2] / Ib[b, 2, 2] * dt
            continue
        _quat_mat(q[b], R)
        # body-frame angular momentum π = I_b Rᵀ ω, kicked by the body-frame torque Rᵀ T
        pi = np.zeros(3)
        for i in range(3):
            wb = 0.0
            tb = 0.0
            for j in range(3):
                wb += R[j, i] * omega[b, j]
                tb += R[j, i] * torque[b, j]
            pi[i] = Ib[b, i, i] * wb + tb * dt
        for i in range(3):
            s = 0.0
            for j in range(3):
                s += R[i, j] * pi[j] / Ib[b, j, j]
            omega[b, i] = s


@njit
def _drift_kernel(com, q, v, omega, Ib, fixed, dt, dim):
    nb = com.shape[0]
    R = np.empty((3, 3))
    dq = np.zeros(4)
    tmp = np.zeros(4)
    pi = np.zeros(3)
    axes = (0, 1, 2, 1, 0)
    fracs = (0.5, 0.5, 1.0, 0.5, 0.5)
    for b in range(nb):
        if fixed[b]:
            continue
        for k in range(dim):
            com[b, k] += v[b, k] * dt
        if dim == 2:
            half = 0.5 * omega[b, 2] * dt
            dq[0] = math.cos(half)
            dq[1] = 0.0
            dq[2] = 0.0
            dq[3] = math.sin(half)
            _quat_mul(dq, q[b], tmp)
            for k in range(4):
                q[b, k] = tmp[k]
            _normalise(q[b])
            continue
        if _isotropic(Ib, b):
            # torque-free isotropic body: ω constant, exact rotation by |ω|Δt about ω
            wn = math.sqrt(omega[b, 0] ** 2 + omega[b, 1] ** 2 + omega[b, 2] ** 2)
            if wn == 0.0:
                continue
            half = 0.5 * wn * dt
            sh = math.sin(half) / wn
            dq[0] = math.cos(half)
            for k in range(3):
                dq[k + 1] = omega[b, k] * sh
            _quat_mul(dq, q[b], tmp)   # world-frame rotation: left multiply
            for k in range(4):
                q[b, k] = tmp[k]
            _normalise(q[b])
            continue
        # asymmetric body: DLM / NO_SQUISH splitting in the principal frame
        _quat_mat(q[b], R)
        for i in range(3):
            wb = 0.0
            for j in range(3):
                wb += R[j, i] * omega[b, j]
            pi[i] = Ib[b, i, i] * wb
        for s in range(5):
            a = axes[s]
            phi = pi[a] / Ib[b, a, a] * fracs[s] * dt
            c = math.cos(phi)
            sn = math.sin(phi)
            # π ← Rot_a(−φ) π  (body-frame components orthogonal to axis a)
            i1 = (a + 1) % 3
            i2 = (a + 2) % 3
            p1 = pi[i1]
            p2 = pi[i2]
            pi[i1] = c * p1 + sn * p2
            pi[i2] = -sn * p1 + c * p2
            # q ← q ⊗ (cos φ/2, sin φ/2 e_a)  (body-frame rotation: right multiply)
            dq[0] = math.cos(0.5 * phi)
            dq[1] = 0.0
            dq[2] = 0.0
            dq[3] = 0.0
            dq[a + 1] = math.sin(0.5 * phi)
            _quat_mul(q[b], dq, tmp)
            for k in range(4):
                q[b, k] = tmp[k]
        _normalise(q[b])
        _quat_mat(q[b], R)
        for i in range(3):
            sacc = 0.0
            for j in range(3):
                sacc += R[i, j] * pi[j] / Ib[b, j, j]
            omega[b, i] = sacc


@njit
def _rotations(q):
    nb = q.shape[0]
    Rs = np.empty((nb, 3, 3))
    for b in range(nb):
        _quat_mat(q[b], Rs[b])
    return Rs


@njit
def _particle_state_kernel(com, q, v, omega, body_of, offset, dim):
    n = body_of.shape[0]
    Rs = _rotations(q)
    x_out = np.empty((n, dim))
    v_out = np.empty((n, dim))
    for p in range(n):              # serial: O(np) flops, microseconds; see module doc
        b = body_of[p]
        r0 = Rs[b, 0, 0] * offset[p, 0] + Rs[b, 0, 1] * offset[p, 1]
        r1 = Rs[b, 1, 0] * offset[p, 0] + Rs[b, 1, 1] * offset[p, 1]
        wz = omega[b, 2]
        if dim == 2:
            x_out[p, 0] = com[b, 0] + r0
            x_out[p, 1] = com[b, 1] + r1
            v_out[p, 0] = v[b, 0] - wz * r1
            v_out[p, 1] = v[b, 1] + wz * r0
        else:
            r0 += Rs[b, 0, 2] * offset[p, 2]
            r1 += Rs[b, 1, 2] * offset[p, 2]
            r2 = (Rs[b, 2, 0] * offset[p, 0] + Rs[b, 2, 1] * offset[p, 1]
                  + Rs[b, 2, 2] * offset[p, 2])
            wx = omega[b, 0]
            wy = omega[b, 1]
            x_out[p, 0] = com[b, 0] + r0
            x_out[p, 1] = com[b, 1] + r1
            x_out[p, 2] = com[b, 2] + r2
            v_out[p, 0] = v[b, 0] + wy * r2 - wz * r1       # v + ω × r
            v_out[p, 1] = v[b, 1] + wz * r0 - wx * r2
            v_out[p, 2] = v[b, 2] + wx * r1 - wy * r0
    return x_out, v_out


@njit
def _sum_forces_kernel(body_ptr, com, f, x, dim):
    nb = body_ptr.shape[0] - 1
    F = np.zeros((nb, dim))
    T = np.zeros((nb, 3))
    for b in range(nb):             # each body owns its rows; serial over bodies
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for p in range(body_ptr[b], body_ptr[b + 1]):   # fixed order: deterministic sums
            rx = x[p, 0] - com[b, 0]
            ry = x[p, 1] - com[b, 1]
            gx = f[p, 0]
            gy = f[p, 1]
            fx += gx
            fy += gy
            if dim == 3:
                rz = x[p, 2] - com[b, 2]
                gz = f[p, 2]
                fz += gz
                tx += ry * gz - rz * gy
                ty += rz * gx - rx * gz
            tz += rx * gy - ry * gx
        F[b, 0] = fx
        F[b, 1] = fy
        if dim == 3:
            F[b, 2] = fz
        T[b, 0] = tx
        T[b, 1] = ty
        T[b, 2] = tz
    return F, T


# ----------------------------------------------------------------------------- helpers
def _mat_to_quat(P):
    """Unit quaternion (w, x, y, z) of a proper rotation matrix P (Shepperd's method)."""
    t = np.trace(P)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (P[2, 1] - P[1, 2]) / s, (P[0, 2] - P[2, 0]) / s,
             (P[1, 0] - P[0, 1]) / s]
    elif P[0, 0] > P[1, 1] and P[0, 0] > P[2, 2]:
        s = 2.0 * math.sqrt(1.0 + P[0, 0] - P[1, 1] - P[2, 2])
        q = [(P[2, 1] - P[1, 2]) / s, 0.25 * s, (P[0, 1] + P[1, 0]) / s,
             (P[0, 2] + P[2, 0]) / s]
    elif P[1, 1] > P[2, 2]:
        s = 2.0 * math.sqrt(1.0 + P[1, 1] - P[0, 0] - P[2, 2])
        q = [(P[0, 2] - P[2, 0]) / s, (P[0, 1] + P[1, 0]) / s, 0.25 * s,
             (P[1, 2] + P[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + P[2, 2] - P[0, 0] - P[1, 1])
        q = [(P[1, 0] - P[0, 1]) / s, (P[0, 2] + P[2, 0]) / s, (P[1, 2] + P[2, 1]) / s,
             0.25 * s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q


def rotation_matrices(q):
    """R(q) (n, 3, 3) for unit quaternions q (n, 4) = (w, x, y, z); body → world."""
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != 4 or not np.all(np.isfinite(q)):
        raise ValueError(f"q must be a finite (n, 4) array, got shape {q.shape}")
    return _rotations(np.ascontiguousarray(q))


def _dim_of(x, name):
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise ValueError(f"{name} must have shape (n, 2) or (n, 3), got {x.shape}")
    return x.shape[1]


def _finite(a, name):
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")


def _body_ids(body_id, n):
    body_id = np.asarray(body_id)
    if body_id.shape != (n,) or not np.issubdtype(body_id.dtype, np.integer):
        raise ValueError(f"body_id must be an integer array of shape ({n},), got "
                         f"{body_id.dtype} {body_id.shape}")
    if np.any(body_id < -1):
        raise ValueError("body_id must be -1 (not in a body) or a body index >= 0")
    members = np.flatnonzero(body_id >= 0)
    if members.size == 0:
        raise ValueError("body_id assigns no particle to a body")
    nb = int(body_id.max()) + 1
    counts = np.bincount(body_id[members], minlength=nb)
    if np.any(counts == 0):
        raise ValueError(f"body_id: bodies {np.flatnonzero(counts == 0).tolist()} have "
                         "no particles (ids must be 0..nb-1, each used)")
    order = np.argsort(body_id[members], kind="stable")
    members = members[order]
    return members.astype(np.int64), body_id[members].astype(np.int64), nb


def _particle_masses(particle_mass, n):
    pm = np.asarray(particle_mass, dtype=np.float64)
    if pm.ndim == 0:
        pm = np.full(n, float(pm))
    if pm.shape != (n,) or not np.all(np.isfinite(pm)) or np.any(pm <= 0):
        raise ValueError(f"particle_mass must be a positive finite scalar or ({n},) array")
    return pm


def particle_mass_properties(x, body_id, particle_mass, com=None):
    """Mass, inertia and com of each body from its particles (point masses).

        M_b = Σ_p m_p,   c_b = Σ_p m_p x_p / M_b,
        I_b = Σ_p m_p (|r_p|² 1 − r_p ⊗ r_p),  r_p = x_p − c_b   (3D, world frame)
        I_b = Σ_p m_p |r_p|²                                  (2D, about z, per depth)

    x (N, d) [m]; body_id (N,) int, −1 for particles in no body; particle_mass [kg]
    (kg/m in 2D), scalar or (N,).  ``com`` (nb, d), if given, is used as the reference
    point instead of the centroid.  Returns (mass (nb,), inertia, com (nb, d)) with
    inertia (nb, 3, 3) in 3D and (nb,) in 2D.
    """
    x = np.asarray(x, dtype=np.float64)
    d = _dim_of(x, "x")
    _finite(x, "x")
    members, bof, nb = _body_ids(body_id, x.shape[0])
    pm = _particle_masses(particle_mass, x.shape[0])[members]
    xm = x[members]
    mass = np.bincount(bof, weights=pm, minlength=nb)
    if com is None:
        com = np.stack([np.bincount(bof, weights=pm * xm[:, k], minlength=nb)
                        for k in range(d)], axis=1) / mass[:, None]
    else:
        com = np.asarray(com, dtype=np.float64)
        if com.shape != (nb, d):
            raise ValueError(f"com must have shape ({nb}, {d}), got {com.shape}")
        _finite(com, "com")
    r = xm - com[bof]
    r2 = np.einsum("pk,pk->p", r, r)
    if d == 2:
        return mass, np.bincount(bof, weights=pm * r2, minlength=nb), com
    inertia = np.zeros((nb, 3, 3))
    for i in range(3):
        for j in range(3):
            w = pm * ((r2 if i == j else 0.0) - r[:, i] * r[:, j])
            inertia[:, i, j] = np.bincount(bof, weights=w, minlength=nb)
    return mass, inertia, com


def solid_sphere(radius, density, dim):
    """Mass and moment of inertia of a homogeneous solid ball (3D) or disc (2D).

    3D: M = 4/3 π R³ ρ [kg],  I = 2/5 M R² [kg m²] (about any axis through the centre).
    2D: per unit depth, M = π R² ρ [kg/m],  I = 1/2 M R² [kg m] (about z).
    radius [m], density [kg/m³].  Returns (M, I) as floats.
    """
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be finite and > 0, got {radius!r}")
    if not (np.isfinite(density) and density > 0):
        raise ValueError(f"density must be finite and > 0, got {density!r}")
    radius = float(radius)
    density = float(density)
    if dim == 3:
        m = 4.0 / 3.0 * math.pi * radius ** 3 * density
        return m, 0.4 * m * radius ** 2
    m = math.pi * radius ** 2 * density
    return m, 0.5 * m * radius ** 2


# ----------------------------------------------------------------------------- state
@dataclass(eq=False)
class RigidBodies:
    """State of nb rigid bodies built from np SOLID particles (SI units).

    Body arrays: ``mass`` (nb,) [kg, 2D kg/m]; ``inertia_body`` (nb, 3, 3) diagonal
    principal moments [kg m², 2D only [2, 2] in kg m]; ``com`` (nb, d) [m]; ``q``
    (nb, 4) unit quaternions (w, x, y, z), body → world (2D: x = y = 0); ``v`` (nb, d)
    [m/s]; ``omega`` (nb, 3) world-frame [rad/s] (2D: x = y = 0); ``radius`` (nb,)
    contact radius [m], 0 = takes no part in contact; ``fixed`` (nb,) bool, held
    still (``kick`` zeroes its v and ω, ``drift`` does not move it).

    Particle arrays: ``pid`` (np,) int64 indices of the body particles in the global
    particle arrays, grouped by body; ``body_of`` (np,) int64 body of each, sorted;
    ``offset_body`` (np, d) body-frame offset s from the com [m].  ``body_ptr`` (nb+1,)
    is derived: the particles of body b are rows body_ptr[b]:body_ptr[b+1].

    Build with :meth:`from_particles`; ``kick``/``drift`` update it in place.
    """
    mass: np.ndarray
    inertia_body: np.ndarray
    com: np.ndarray
    q: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    fixed: np.ndarray
    pid: np.ndarray
    body_of: np.ndarray
    offset_body: np.ndarray
    body_ptr: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        f64 = ("mass", "inertia_body", "com", "q", "v", "omega", "radius", "offset_body")
        for name in f64:
            a = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            _finite(a, name)
            setattr(self, name, a)
        for name in ("pid", "body_of"):
            a = np.asarray(getattr(self, name))
            if not np.issubdtype(a.dtype, np.integer):
                raise ValueError(f"{name} must be an integer array, got {a.dtype}")
            setattr(self, name, np.ascontiguousarray(a, dtype=np.int64))
        fx = np.asarray(self.fixed)
        if fx.dtype != np.bool_:
            raise ValueError(f"fixed must be a bool array, got {fx.dtype}")
        self.fixed = np.ascontiguousarray(fx)
        self._check()
        self.body_ptr = np.searchsorted(self.body_of, np.arange(self.nb + 1)).astype(np.int64)

    # -- shape/consistency checks
    def _check(self):
        if self.mass.ndim != 1 or self.mass.size == 0:
            raise ValueError(f"mass must have shape (nb,) with nb >= 1, got {self.mass.shape}")
        nb = self.mass.size
        if self.com.ndim != 2 or self.com.shape[0] != nb or self.com.shape[1] not in (2, 3):
            raise ValueError(f"com must have shape ({nb}, 2|3), got {self.com.shape}")
        d = self.com.shape[1]
        want = dict(inertia_body=(nb, 3, 3), q=(nb, 4), v=(nb, d), omega=(nb, 3),
                    radius=(nb,), fixed=(nb,))
        for name, shp in want.items():
            if getattr(self, name).shape != shp:
                raise ValueError(f"{name} must have shape {shp}, got {getattr(self, name).shape}")
        if np.any(self.mass <= 0):
            raise ValueError("mass must be > 0")
        if np.any(self.radius < 0):
            raise ValueError("radius must be >= 0")
        diag = np.einsum("bii->bi", self.inertia_body)
        if np.any(self.inertia_body - np.einsum("bi,ij->bij", diag, np.eye(3)) != 0):
            raise ValueError("inertia_body must be diagonal (principal body frame)")
        if d == 2:
            if np.any(diag[:, :2] != 0) or np.any(diag[:, 2] <= 0):
                raise ValueError("inertia_body in 2D: only [2, 2] (> 0) may be non-zero")
            if np.any(self.q[:, 1:3] != 0) or np.any(self.omega[:, :2] != 0):
                raise ValueError("2D bodies rotate about z only: "
                                 "q[:, 1:3] and omega[:, :2] must be 0")
        else:
            if np.any(diag <= 0):
                raise ValueError("inertia_body principal moments must be > 0")
            s = diag.sum(axis=1, keepdims=True)
            if np.any(2 * diag > s * (1 + 1e-9)):
                raise ValueError("inertia_body violates the triangle inequality I_i <= I_j + I_k")
        if np.any(np.abs(np.linalg.norm(self.q, axis=1) - 1) > _QNORM_TOL):
            raise ValueError("q must be unit quaternions")
        n = self.pid.size
        if self.pid.shape != (n,) or self.body_of.shape != (n,):
            raise ValueError("pid and body_of must be 1D arrays of equal length")
        if self.offset_body.shape != (n, d):
            raise ValueError(f"offset_body must have shape ({n}, {d}), "
                             f"got {self.offset_body.shape}")
        if n and (self.pid.min() < 0 or np.unique(self.pid).size != n):
            raise ValueError("pid must be unique non-negative particle indices")
        if n and (self.body_of.min() < 0 or self.body_of.max() >= nb):
            raise ValueError(f"body_of must be in 0..{nb - 1}")
        if np.any(np.diff(self.body_of) < 0):
            raise ValueError("body_of must be sorted (particles grouped by body)")

    @property
    def nb(self):
        """Number of bodies."""
        return self.mass.shape[0]

    @property
    def dim(self):
        """Spatial dimension d (2 or 3)."""
        return self.com.shape[1]

    @property
    def n_particles(self):
        """Number of body particles np."""
        return self.pid.shape[0]

    @classmethod
    def from_particles(cls, x, body_id, particle_mass, mass=None, inertia=None, com=None,
                       radius=None, fixed=None):
        """Bodies from the SOLID particles of a scene; at rest, q from the principal axes.

        x (N, d) [m] global positions; body_id (N,) int, −1 = in no body, else
        0..nb−1; particle_mass scalar or (N,) [kg].  By default mass, com and inertia
        come from :func:`particle_mass_properties`.  ``mass`` (nb,) and ``inertia``
        must be given together (e.g. from :func:`solid_sphere` for a sphere modelled by
        a thin cap of particles): inertia (nb,) is an isotropic moment I·1 in 3D / the
        z-moment in 2D, or (nb, 3, 3) a symmetric world-frame tensor about the com
        (3D only).  ``com`` (nb, d) overrides the particle centroid: give it whenever
        the particles do not fill the body symmetrically (a cap's centroid is not the
        sphere's centre).  ``radius`` (nb,)
        contact radius [m] (default 0), ``fixed`` (nb,) bool (default False).
        """
        x = np.asarray(x, dtype=np.float64)
        d = _dim_of(x, "x")
        _finite(x, "x")
        members, bof, nb = _body_ids(body_id, x.shape[0])
        if (mass is None) != (inertia is None):
            raise ValueError("mass and inertia must be given together (or neither)")
        m_p, I_p, c = particle_mass_properties(x, body_id, particle_mass, com=com)
        if mass is not None:
            mass = np.asarray(mass, dtype=np.float64)
            if mass.shape != (nb,) or not np.all(np.isfinite(mass)) or np.any(mass <= 0):
                raise ValueError(f"mass must be a positive finite ({nb},) array")
            I = np.asarray(inertia, dtype=np.float64)
            _finite(I, "inertia")
            if I.shape == (nb,):
                if np.any(I <= 0):
                    raise ValueError("inertia must be > 0")
                if d == 3:
                    I = np.einsum("b,ij->bij", I, np.eye(3))
            elif not (d == 3 and I.shape == (nb, 3, 3)):
                raise ValueError(f"inertia must have shape ({nb},)" +
                                 (f" or ({nb}, 3, 3)" if d == 3 else "") + f", got {I.shape}")
        else:
            mass, I = m_p, I_p
        if radius is None:
            radius = np.zeros(nb)
        radius = np.asarray(radius, dtype=np.float64)
        if radius.shape != (nb,):
            raise ValueError(f"radius must have shape ({nb},), got {radius.shape}")
        if fixed is None:
            fixed = np.zeros(nb, dtype=bool)
        fixed = np.asarray(fixed)
        if fixed.shape != (nb,) or fixed.dtype != np.bool_:
            raise ValueError(f"fixed must be a bool array of shape ({nb},)")

        r = x[members] - c[bof]
        Ib = np.zeros((nb, 3, 3))
        q = np.zeros((nb, 4))
        q[:, 0] = 1.0
        offset = r.copy()
        if d == 2:
            if np.any(I <= 0):
                raise ValueError("inertia about z must be > 0 (body of one particle on its com?)")
            Ib[:, 2, 2] = I
        else:
            for b in range(nb):
                Ibw = I[b]
                if not np.allclose(Ibw, Ibw.T, rtol=1e-12, atol=0):
                    raise ValueError(f"inertia of body {b} must be symmetric")
                tr = np.trace(Ibw)
                if tr <= 0:
                    raise ValueError(f"inertia of body {b} is zero")
                iso = np.max(np.abs(Ibw - tr / 3 * np.eye(3))) <= _ISO_TOL * tr
                if iso:
                    lam, P = np.diag(Ibw).copy(), np.eye(3)
                else:
                    lam, P = np.linalg.eigh(Ibw)
                    if np.linalg.det(P) < 0:
                        P[:, 2] = -P[:, 2]
                if lam.min() <= 1e-12 * lam.max():
                    raise ValueError(f"inertia of body {b} is singular (collinear particles?); "
                                     "give mass= and inertia=")
                Ib[b] = np.diag(lam)
                q[b] = _mat_to_quat(P)
                sel = bof == b
                offset[sel] = r[sel] @ P          # s = Pᵀ r
        return cls(mass=mass, inertia_body=Ib, com=c, q=q, v=np.zeros((nb, d)),
                   omega=np.zeros((nb, 3)), radius=radius, fixed=fixed, pid=members,
                   body_of=bof, offset_body=offset)

    # -- serialisation
    def to_arrays(self):
        """Full state as a dict name → numpy array (copies), for HDF5 output/restart."""
        return {k: getattr(self, k).copy() for k in _ARRAY_KEYS}

    @classmethod
    def from_arrays(cls, arrays):
        """Inverse of :meth:`to_arrays`; bitwise round trip.  Unknown/missing keys raise."""
        if not hasattr(arrays, "keys"):
            raise ValueError("arrays must be a mapping name -> array")
        keys = set(arrays.keys())
        if keys != set(_ARRAY_KEYS):
            raise ValueError(f"arrays: missing {sorted(set(_ARRAY_KEYS) - keys)}, "
                             f"unknown {sorted(keys - set(_ARRAY_KEYS))}")
        return cls(**{k: np.array(arrays[k]) for k in _ARRAY_KEYS})


# ----------------------------------------------------------------------------- stepping
def _check_bodies(bodies):
    if not isinstance(bodies, RigidBodies):
        raise ValueError(f"bodies must be a RigidBodies, got {type(bodies).__name__}")


def _check_dt(dt, name):
    if not (isinstance(dt, (int, float, np.floating, np.integer)) and np.isfinite(dt)):
        raise ValueError(f"{name} must be a finite number, got {dt!r}")
    return float(dt)


def _force_torque(bodies, force, torque):
    nb, d = bodies.nb, bodies.dim
    force = np.ascontiguousarray(force, dtype=np.float64)
    torque = np.ascontiguousarray(torque, dtype=np.float64)
    if force.shape != (nb, d):
        raise ValueError(f"force must have shape ({nb}, {d}), got {force.shape}")
    if torque.shape != (nb, 3):
        raise ValueError(f"torque must have shape ({nb}, 3), got {torque.shape}")
    _finite(force, "force")
    _finite(torque, "torque")
    return force, torque


def kick(bodies, force, torque, dt_half):
    """Velocity half step, in place:  v += F/M Δt½,  L += T Δt½,  ω = R I_b⁻¹ Rᵀ L.

    force (nb, d) [N] and torque (nb, 3) [N m] about the com, world frame (2D: per unit
    depth, torque[:, 2] only; x, y are ignored).  dt_half [s] (normally Δt/2).  The
    gyroscopic term of Euler's equations is integrated in :func:`drift`.  Fixed bodies
    get v = ω = 0.
    """
    _check_bodies(bodies)
    force, torque = _force_torque(bodies, force, torque)
    dt_half = _check_dt(dt_half, "dt_half")
    _kick_kernel(bodies.mass, bodies.inertia_body, bodies.q, bodies.v, bodies.omega,
                 bodies.fixed, force, torque, dt_half, bodies.dim)


def drift(bodies, dt):
    """Position full step, in place:  com += v Δt;  q (and ω, L fixed) by torque-free rotation.

    3D asymmetric bodies: DLM/NO_SQUISH splitting of the free rigid body (module
    docstring); isotropic bodies: exact rotation by |ω|Δt about ω; 2D: exact rotation
    θ += ω_z Δt.  q is renormalised.  dt [s].  Fixed bodies do not move.
    """
    _check_bodies(bodies)
    dt = _check_dt(dt, "dt")
    _drift_kernel(bodies.com, bodies.q, bodies.v, bodies.omega, bodies.inertia_body,
                  bodies.fixed, dt, bodies.dim)


def particle_state(bodies, dim=None):
    """Positions and velocities of the body particles, Eq. (1).

    Returns (x (np, d) [m], v (np, d) [m/s]) in the order of ``bodies.pid``; the caller
    scatters them: ``x[bodies.pid], v[bodies.pid] = particle_state(bodies)``.  ``dim``
    is optional and only checked against ``bodies.dim``.
    """
    _check_bodies(bodies)
    if dim is not None and dim != bodies.dim:
        raise ValueError(f"dim={dim!r} does not match the bodies' dimension {bodies.dim}")
    return _particle_state_kernel(bodies.com, bodies.q, bodies.v, bodies.omega,
                                  bodies.body_of, bodies.offset_body, bodies.dim)


def sum_forces(bodies, f_particles, x_particles):
    """Total force and torque on each body, Eq. (2).

    f_particles (np, d) [N] forces on the body particles and x_particles (np, d) [m]
    their (unwrapped) positions, both in ``bodies.pid`` order.  Returns (force (nb, d),
    torque (nb, 3)) with the torque about the com (2D: torque[:, 2] only).  The sums run
    over each body's particles in a fixed order, so results do not depend on threads.
    """
    _check_bodies(bodies)
    n, d = bodies.n_particles, bodies.dim
    f = np.ascontiguousarray(f_particles, dtype=np.float64)
    x = np.ascontiguousarray(x_particles, dtype=np.float64)
    if f.shape != (n, d):
        raise ValueError(f"f_particles must have shape ({n}, {d}), got {f.shape}")
    if x.shape != (n, d):
        raise ValueError(f"x_particles must have shape ({n}, {d}), got {x.shape}")
    _finite(f, "f_particles")
    _finite(x, "x_particles")
    return _sum_forces_kernel(bodies.body_ptr, bodies.com, f, x, d)


# ----------------------------------------------------------------------------- observers
def _spin(bodies):
    """World-frame spin angular momentum R I_b Rᵀ ω (nb, 3)."""
    R = _rotations(bodies.q)
    wb = np.einsum("bji,bj->bi", R, bodies.omega)
    return np.einsum("bij,bj->bi", R, np.einsum("bii->bi", bodies.inertia_body) * wb)


def kinetic_energy(bodies):
    """Kinetic energy per body, ½ M |v|² + ½ ω · (R I_b Rᵀ ω)  [J] (2D: J/m), (nb,)."""
    _check_bodies(bodies)
    return (0.5 * bodies.mass * np.einsum("bk,bk->b", bodies.v, bodies.v)
            + 0.5 * np.einsum("bk,bk->b", bodies.omega, _spin(bodies)))


def linear_momentum(bodies):
    """Linear momentum per body, M v  [kg m/s] (2D: per depth), (nb, d)."""
    _check_bodies(bodies)
    return bodies.mass[:, None] * bodies.v


def angular_momentum(bodies, origin=None):
    """Angular momentum per body about ``origin`` (default 0), (nb, 3) [kg m²/s].

        L = M (com − origin) × v + R I_b Rᵀ ω       (2D: z component only, per depth)
    """
    _check_bodies(bodies)
    d = bodies.dim
    o = np.zeros(d) if origin is None else np.asarray(origin, dtype=np.float64)
    if o.shape != (d,) or not np.all(np.isfinite(o)):
        raise ValueError(f"origin must be a finite ({d},) array")
    r = np.zeros((bodies.nb, 3))
    u = np.zeros((bodies.nb, 3))
    r[:, :d] = bodies.com - o
    u[:, :d] = bodies.v
    return bodies.mass[:, None] * np.cross(r, u) + _spin(bodies)


# ----------------------------------------------------------------------------- generators
def _shell_args(center, radius, dx, thickness, dim):
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    c = np.asarray(center, dtype=np.float64)
    if c.shape != (dim,) or not np.all(np.isfinite(c)):
        raise ValueError(f"center must be a finite ({dim},) array, got {center!r}")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be finite and > 0, got {radius!r}")
    if not (np.isfinite(dx) and 0 < dx < radius):
        raise ValueError(f"dx must be finite with 0 < dx < radius, got {dx!r}")
    if not (np.isfinite(thickness) and 0 < thickness <= radius):
        raise ValueError("thickness must be finite with 0 < thickness <= radius, "
                         f"got {thickness!r}")
    return c, float(radius), float(dx), float(thickness)


def sphere_shell_lattice(center, radius, dx, thickness, dim, cap_axis=None,
                         cap_half_angle_deg=None):
    """Lattice points filling a spherical (circular in 2D) shell, optionally a cap only.

    Points c + dx (i + ½) for integer vectors i (cubic/square lattice, cell-centred, so
    the set is symmetric under reflection through every coordinate plane of the
    centre) with  R − t ≤ |x − c| < R:  the shell lies inside the solid surface |x−c| = R
    so that the wall particles fill the kernel support of liquid outside (take t ≥ 2h).
    With ``cap_axis`` (d,) and ``cap_half_angle_deg`` α (both or neither) only points
    with angle(x − c, axis) ≤ α are kept, i.e. (x − c)·â ≥ |x − c| cos α: model only
    where liquid can reach.  A full cap keeps the fraction (1 − cos α)/2 (3D) or α/π (2D)
    of the shell.  center [m], radius R [m], dx [m], thickness t [m] (t = R: full ball).
    Returns (M, d) float64, in lexicographic lattice order.
    """
    c, R, dx, t = _shell_args(center, radius, dx, thickness, dim)
    if (cap_axis is None) != (cap_half_angle_deg is None):
        raise ValueError("cap_axis and cap_half_angle_deg must be given together")
    if cap_axis is not None:
        a = np.asarray(cap_axis, dtype=np.float64)
        if a.shape != (dim,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0:
            raise ValueError(f"cap_axis must be a finite non-zero ({dim},) vector")
        a = a / np.linalg.norm(a)
        if not (np.isfinite(cap_half_angle_deg) and 0 < cap_half_angle_deg <= 180):
            raise ValueError(f"cap_half_angle_deg must be in (0, 180], got {cap_half_angle_deg!r}")
        cos_a = math.cos(math.radians(cap_half_angle_deg))
    n = int(math.ceil(R / dx))              # i + ½ ∈ [−n + ½, n − ½] covers [−R, R]
    g = (np.arange(-n, n) + 0.5) * dx
    r_in2, r_out2 = (R - t) ** 2, R * R
    out = []
    if dim == 2:
        slabs = [np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)]
    else:
        gy, gz = np.meshgrid(g, g, indexing="ij")
        yz = np.stack([gy.ravel(), gz.ravel()], axis=1)
        slabs = (np.column_stack([np.full(len(yz), gx), yz]) for gx in g)
    for p in slabs:
        r2 = np.einsum("pk,pk->p", p, p)
        keep = (r2 >= r_in2) & (r2 < r_out2)
        if cap_axis is not None:
            keep &= p @ a >= np.sqrt(r2) * cos_a
        out.append(p[keep])
    return np.concatenate(out) + c


def count_full_shell(center, radius, dx, thickness, dim):
    """Number of points :func:`sphere_shell_lattice` gives without a cap (to report savings)."""
    return int(sphere_shell_lattice(center, radius, dx, thickness, dim).shape[0])
