r"""Free rigid bodies in the time loop: the adapter the integrator calls (``Setup.bodies``).

:class:`BodySystem` wraps :class:`isph.rigid.RigidBodies` (mechanics) and
:mod:`isph.contact` (sphere contact) behind the five hooks of
:class:`isph.integrator.Simulation`:

``wall_accelerations(state, gw, g)``
    gw[pid] = g − a_p with a_p = A + α × r + ω × (ω × r) the rigid acceleration of each
    body particle from the force and torque of the last step (A = F/M, α = I⁻¹(T − ω ×
    Iω)); it enters the wall Neumann condition ∂p/∂n = ρ (g − a_w)·n of the PPE.  By
    default (``wall_acceleration="nonpressure"``) F and T leave out the fluid pressure
    force: that part of the wall's acceleration is the added-mass reaction of the fluid
    to the wall's own motion, and feeding it back one step late through the Neumann term
    closes an explicit added-mass loop — a free disc of density 1000–10000 kg/m³ in
    water went unstable within 10–100 steps with ``"full"`` (stable at 20000), while
    ``"nonpressure"`` is stable down to a neutrally buoyant disc and ``"none"`` (gw = g)
    gives disc velocities within 2–7 % of it (tests/test_bodies.py).  The kinematic
    condition of the moving wall is imposed anyway by its velocity in ∇·u of the PPE.
``kick_drift(dt, state, v_half)``
    first half kick with the stored force/torque, drift (com and orientation), then
    writes the particle positions x_p = c + R s_p into ``state.x[pid]`` and velocities
    v_p = v + ω × r into ``v_half[pid]`` (what the fluid sees during the step).
``finish_step(dt, state, a_star, ap)``
    ``a_star[pid]``, ``ap[pid]`` hold the fluid → particle forces [N] (non-pressure and
    pressure; each the exact reaction of the fluid pair terms, see :mod:`isph.forces`).
    They are reduced to body force/torque (``rigid.sum_forces``), contact (``contact.
    contact_forces``, dashpot fed the predicted v^{n+1}) and gravity M g are added, the
    second half kick is applied and ``state.v[pid]`` written.
``dt_limit()``
    contact resolution Δt_c = t_c/steps_per_contact while two bodies touch or are about
    to; while apart, half the time to close the gap (so Δt shrinks smoothly to Δt_c).
``state_dict()`` / ``load_state(d)``
    everything for a bitwise restart (``RigidBodies.to_arrays`` + stored forces + flags
    + the monitor's state), plus the per-step trace since the last call (see below).

**Momentum: the body mirrors the fluid update.**  The integrator advances fluid
velocities with the non-pressure acceleration averaged over the step and the pressure
as a full-step projection (see :mod:`isph.integrator`):

    u_f^{n+1} = u_f^n + ½Δt (a*^n + a*^{n+1}) + Δt a_p^{n+1} .

A plain velocity-Verlet body, v^{n+1} = v^n + ½Δt (F^n + F^{n+1})/M, would then receive
½Δt (F_p^n + F_p^{n+1}) of pressure impulse while the fluid lost Δt F_p^{n+1}: total
momentum would wander by ½Δt (F_p^{n+1} − F_p^n) every step.  So the closing kick uses

    F_kick = F^{n+1} + (F_p^{n+1} − F_p^n)        (torque likewise),

which gives v^{n+1} = v^n + Δt [½(F*^n + F*^{n+1}) + F_p^{n+1} + ½(F_c^n + F_c^{n+1}) + M g]/M,
the exact mirror of the fluid: every fluid–solid pair impulse is cancelled and the
total linear momentum of fluid + bodies is conserved to round-off (contact forces are
internal and equal-opposite).  Positions keep Eq. 8, c^{n+1} = c^n + Δt v^n + ½Δt² F^n/M
with the full force, exactly as the fluid.  The torque kick is additive in the world
frame, so the same holds for angular momentum up to the integrator's own Δt² term
(pressure of step n applied at the positions of step n+1; see tests/test_bodies.py).

**Launch.**  ``release_time`` holds every body fixed (``RigidBodies.fixed``) until that
time — e.g. to let sessile drops settle — then sets ``launch_v``/``launch_omega`` and
gives the fluid particles listed in ``carry`` (body index per particle, −1 = none) the
rigid velocity of their body, so a wet sphere is launched together with its liquid.

**Monitor.**  An optional ``monitor`` (``update(t, state, bodies)``, ``stop_reason()``,
``state_dict()``, ``load_state(d)``) is called after every step; the integrator ends the
run early when ``stop_reason()`` returns a message (e.g. the liquid bridge outcome).

**Trace.**  Body com, velocity and ω after every step are buffered and handed over with
the next ``state_dict()`` (one call per frame) as ``trace_*`` arrays, so a run file holds
the bodies' motion at step resolution between frames (Fig. 17).  They are not needed
for restart.

Units SI (2D: per unit depth, as :mod:`isph.rigid`).
"""
from __future__ import annotations

import math

import numpy as np

from . import contact as _contact
from . import rigid as _rigid
from .rigid import RigidBodies

__all__ = ["BodySystem", "total_momentum", "total_angular_momentum"]

_RB_KEYS = _rigid._ARRAY_KEYS
_FORCE_KEYS = ("force", "torque", "force_p", "torque_p")
WALL_ACCELERATION = ("nonpressure", "full", "none")


class BodySystem:
    """Rigid bodies + contact + launch schedule, as seen by the time loop.

    rigid: :class:`RigidBodies` (its ``pid`` index the global, fluid-first particle
    arrays); restitution e ∈ (0, 1]; stiffness k [N/m] (None: no contact); steps_per_
    contact: Δt ≤ t_c/steps_per_contact during contact; gravity (d,) [m/s²];
    release_time [s] (None: free from the start); launch_v (nb, d) [m/s] and
    launch_omega (nb, 3) [rad/s] set at release; carry (N,) int body index per particle
    whose velocity is set to its body's rigid velocity at release (−1: untouched);
    monitor: see module docstring; h [m] smoothing length (enables the advection Δt
    limit of the body particles); wall_acceleration: "nonpressure" | "full" | "none",
    which body force enters the wall Neumann pressure (module docstring).
    """

    def __init__(self, rigid: RigidBodies, restitution=1.0, stiffness=None,
                 steps_per_contact=_contact.STEPS_PER_CONTACT, gravity=None,
                 release_time=None, launch_v=None, launch_omega=None, carry=None,
                 monitor=None, h=None, wall_acceleration="nonpressure"):
        if not isinstance(rigid, RigidBodies):
            raise ValueError(f"rigid must be a RigidBodies, got {type(rigid).__name__}")
        self.rb = rigid
        d, nb = rigid.dim, rigid.nb
        self.e = _contact._restitution(restitution)
        self.k = None if stiffness is None else _contact._positive(stiffness, "stiffness")
        self.steps_per_contact = float(steps_per_contact)
        _contact.contact_dt(1.0, 1.0, self.e, self.steps_per_contact)  # validates
        g = np.zeros(d) if gravity is None else np.asarray(gravity, dtype=np.float64)
        if g.shape != (d,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be a finite ({d},) vector")
        self.g = g
        if release_time is not None and not (np.isfinite(release_time) and release_time >= 0):
            raise ValueError(f"release_time must be finite and >= 0, got {release_time!r}")
        self.release_time = None if release_time is None else float(release_time)
        self.launch_v = self._opt(launch_v, (nb, d), "launch_v")
        self.launch_omega = self._opt(launch_omega, (nb, 3), "launch_omega")
        if d == 2 and self.launch_omega is not None and np.any(self.launch_omega[:, :2] != 0):
            raise ValueError("2D bodies rotate about z only: launch_omega[:, :2] must be 0")
        self.carry = None if carry is None else np.asarray(carry, dtype=np.int64)
        if self.carry is not None and (self.carry.ndim != 1 or self.carry.max(initial=-1) >= nb
                                       or self.carry.min(initial=-1) < -1):
            raise ValueError(f"carry must be a 1D array of body indices in -1..{nb - 1}")
        self.monitor = monitor
        if h is not None and not (np.isfinite(h) and h > 0):
            raise ValueError(f"h must be finite and > 0, got {h!r}")
        self.h = None if h is None else float(h)
        if wall_acceleration not in WALL_ACCELERATION:
            raise ValueError(f"wall_acceleration must be one of {WALL_ACCELERATION}, "
                             f"got {wall_acceleration!r}")
        self.wall_acceleration = wall_acceleration
        self.released = self.release_time is None
        self.held = rigid.fixed.copy()          # fixed by the scene, kept after release
        if not self.released:
            rigid.fixed[:] = True
        self.force = np.zeros((nb, d))
        self.torque = np.zeros((nb, 3))
        self.force_p = np.zeros((nb, d))
        self.torque_p = np.zeros((nb, 3))
        self.have_forces = False
        self._m_eff = self._min_reduced_mass()
        self._trace = []

    @staticmethod
    def _opt(a, shape, name):
        if a is None:
            return None
        a = np.asarray(a, dtype=np.float64)
        if a.shape != shape or not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be a finite {shape} array")
        return a

    def _min_reduced_mass(self):
        rb = self.rb
        m = rb.mass
        live = np.flatnonzero(rb.radius > 0)
        best = math.inf
        for a in range(len(live)):
            for b in range(a + 1, len(live)):
                i, j = live[a], live[b]
                best = min(best, m[i] * m[j] / (m[i] + m[j]))
        return best

    # --------------------------------------------------------------- properties
    @property
    def pid(self):
        return self.rb.pid

    @property
    def nb(self):
        return self.rb.nb

    def contact_time(self):
        """Duration t_c [s] of a binary contact of the lightest pair (inf: no contact)."""
        if self.k is None or not math.isfinite(self._m_eff):
            return math.inf
        return _contact.contact_time(self.k, self._m_eff, self.e)

    # --------------------------------------------------------------- hooks
    def _bootstrap(self, state):
        """Forces of step 0: the fluid's first half kick used a*^0 (in state.a_star),
        so the body takes the same non-pressure reaction; the initial pressure force is
        not kept by the integrator and enters neither fluid nor body velocities."""
        rb = self.rb
        x, _ = _rigid.particle_state(rb)
        if getattr(state, "a_star", None) is not None:
            fs, ts = _rigid.sum_forces(rb, state.a_star[rb.pid], x)
        else:
            fs, ts = np.zeros((rb.nb, rb.dim)), np.zeros((rb.nb, 3))
        fc, tc = self._contact(None, 0.0)
        self.force = fs + fc + rb.mass[:, None] * self.g
        self.torque = ts + tc
        self.force_p = np.zeros_like(self.force)
        self.torque_p = np.zeros_like(self.torque)
        self.have_forces = True

    def _contact(self, v_pred, _dt):
        rb = self.rb
        if self.k is None or rb.nb < 2:
            return np.zeros((rb.nb, rb.dim)), np.zeros((rb.nb, 3))
        return _contact.contact_forces(rb, self.k, self.e, velocity=v_pred)

    def wall_accelerations(self, state, gw, g):
        """gw[pid] = g − a_p, a_p the rigid acceleration of each body particle."""
        rb = self.rb
        if self.wall_acceleration == "none":
            gw[rb.pid] = np.asarray(g)[None, :]
            return
        x, _ = _rigid.particle_state(rb)
        r = x - rb.com[rb.body_of]
        d = rb.dim
        force, torque = self.force, self.torque
        if self.wall_acceleration == "nonpressure":
            force, torque = force - self.force_p, torque - self.torque_p
        A = force / rb.mass[:, None]
        w = rb.omega
        if d == 2:
            alpha_z = torque[:, 2] / rb.inertia_body[:, 2, 2]
            az = alpha_z[rb.body_of]
            wz = w[rb.body_of, 2]
            a = A[rb.body_of].copy()
            a[:, 0] += -az * r[:, 1] - wz * wz * r[:, 0]
            a[:, 1] += az * r[:, 0] - wz * wz * r[:, 1]
        else:
            R = _rigid.rotation_matrices(rb.q)
            Ib = np.einsum("bii->bi", rb.inertia_body)
            Iw = np.einsum("bij,bj,bkj->bik", R, Ib, R)           # R I_b Rᵀ
            L = np.einsum("bij,bj->bi", Iw, w)
            alpha = np.linalg.solve(Iw, (torque - np.cross(w, L))[..., None])[..., 0]
            wb = w[rb.body_of]
            a = (A[rb.body_of] + np.cross(alpha[rb.body_of], r)
                 + np.cross(wb, np.cross(wb, r)))
        a[rb.fixed[rb.body_of]] = 0.0
        gw[rb.pid] = np.asarray(g)[None, :] - a

    def kick_drift(self, dt, state, v_half):
        """First half kick (stored force), drift; particle x → state.x, v → v_half."""
        rb = self.rb
        if not self.have_forces:
            self._bootstrap(state)
        _rigid.kick(rb, self.force, self.torque, 0.5 * dt)
        _rigid.drift(rb, dt)
        x, v = _rigid.particle_state(rb)
        state.x[rb.pid] = x
        v_half[rb.pid] = v

    def finish_step(self, dt, state, a_star, ap):
        """Closing half kick from the fluid forces of this step (+ contact, gravity)."""
        rb = self.rb
        x, _ = _rigid.particle_state(rb)
        fs, ts = _rigid.sum_forces(rb, a_star[rb.pid], x)
        fp, tp = _rigid.sum_forces(rb, ap[rb.pid], x)
        # dashpot fed the predicted v^{n+1} ≈ v^{n+½} + F^n Δt/(2M) (second order in e)
        v_pred = rb.v + self.force / rb.mass[:, None] * (0.5 * dt)
        fc, tc = self._contact(v_pred, dt)
        force = fs + fp + fc + rb.mass[:, None] * self.g
        torque = ts + tp + tc
        _rigid.kick(rb, force + (fp - self.force_p), torque + (tp - self.torque_p), 0.5 * dt)
        self.force, self.torque, self.force_p, self.torque_p = force, torque, fp, tp
        t_new = state.t + dt
        if not self.released and t_new >= self.release_time * (1.0 - 1e-12):
            self._release(state)
        _, v = _rigid.particle_state(rb)
        state.v[rb.pid] = v
        self._trace.append((t_new, rb.com.copy(), rb.v.copy(), rb.omega.copy()))
        if self.monitor is not None:
            self.monitor.update(t_new, state, self)

    def _release(self, state):
        rb = self.rb
        rb.fixed[:] = self.held
        free = ~self.held
        if self.launch_v is not None:
            rb.v[free] = self.launch_v[free]
        if self.launch_omega is not None:
            rb.omega[free] = self.launch_omega[free]
        if self.carry is not None:
            sel = np.flatnonzero(self.carry >= 0)
            b = self.carry[sel]
            ok = free[b]
            sel, b = sel[ok], b[ok]
            r = np.zeros((len(sel), 3))
            # positions may be wrapped on periodic axes: rigid velocity uses the offset
            # from the com only through ω × r; bridge scenes are not periodic
            r[:, :rb.dim] = state.x[sel] - rb.com[b]
            u = rb.v[b] + np.cross(rb.omega[b], r)[:, :rb.dim]
            state.v[sel] = u
        self.released = True

    def dt_limit(self):
        """min of the advection limit of Eq. 10 for the body particles, 0.25 h/(3|v_p|)
        (the integrator's covers fluid speeds only), and the contact limit: Δt_c =
        t_c/steps_per_contact while a pair touches or is about to, else half the time to
        close the smallest gap (never below Δt_c).  inf if neither applies."""
        rb = self.rb
        lim_v = math.inf
        if self.h is not None:
            _, v = _rigid.particle_state(rb)
            vmax = float(np.sqrt(np.max(np.einsum("pk,pk->p", v, v), initial=0.0)))
            if vmax > 0:
                lim_v = 0.25 * self.h / (3.0 * vmax)
        return min(lim_v, self._dt_contact())

    def _dt_contact(self):
        rb = self.rb
        if self.k is None or not math.isfinite(self._m_eff):
            return math.inf
        dtc = _contact.contact_dt(self.k, self._m_eff, self.e, self.steps_per_contact)
        live = np.flatnonzero(rb.radius > 0)
        lim = math.inf
        for a in range(len(live)):
            for b in range(a + 1, len(live)):
                i, j = live[a], live[b]
                if rb.fixed[i] and rb.fixed[j]:
                    continue
                n = rb.com[j] - rb.com[i]
                dist = float(np.linalg.norm(n))
                gap = dist - rb.radius[i] - rb.radius[j]
                if gap <= 0:
                    return dtc
                w = -float(np.dot(rb.v[j] - rb.v[i], n)) / dist   # approach speed
                if w > 0:
                    lim = min(lim, max(dtc, 0.5 * gap / w))
        return lim

    def stop_reason(self):
        """A message when the monitor asks to end the run, else None."""
        return None if self.monitor is None else self.monitor.stop_reason()

    # --------------------------------------------------------------- restart
    def state_dict(self):
        """Arrays for the run file: bitwise restart state + ``trace_*`` since last call."""
        d = self.rb.to_arrays()
        for k in _FORCE_KEYS:
            d[k] = getattr(self, k).copy()
        d["flags"] = np.array([self.have_forces, self.released], dtype=np.int8)
        d["held"] = self.held.copy()
        if self.monitor is not None:
            for k, v in self.monitor.state_dict().items():
                d["monitor_" + k] = np.asarray(v)
        if self._trace:
            d["trace_t"] = np.array([r[0] for r in self._trace])
            d["trace_com"] = np.stack([r[1] for r in self._trace])
            d["trace_v"] = np.stack([r[2] for r in self._trace])
            d["trace_omega"] = np.stack([r[3] for r in self._trace])
        self._trace = []
        return d

    def load_state(self, d):
        """Restore from :meth:`state_dict` output (e.g. a frame's ``bodies`` group)."""
        rb = RigidBodies.from_arrays({k: d[k] for k in _RB_KEYS})
        if not np.array_equal(rb.pid, self.rb.pid):
            raise ValueError("load_state: body particles (pid) differ from the scene's")
        self.rb = rb
        for k in _FORCE_KEYS:
            setattr(self, k, np.array(d[k], dtype=np.float64))
        flags = np.asarray(d["flags"])
        self.have_forces, self.released = bool(flags[0]), bool(flags[1])
        self.held = np.array(d["held"], dtype=bool)
        if self.monitor is not None:
            self.monitor.load_state({k[len("monitor_"):]: d[k] for k in d
                                     if k.startswith("monitor_")})
        self._trace = []


# ----------------------------------------------------------------------------- observers
def total_momentum(state, nf, m, bodies):
    """Linear momentum of fluid (particle mass m) + rigid bodies, (d,) [kg m/s]."""
    p = m * state.v[:nf].sum(axis=0)
    if bodies is not None:
        p = p + _rigid.linear_momentum(bodies.rb).sum(axis=0)
    return p


def total_angular_momentum(x_fluid, v_fluid, m, bodies, origin=None):
    """Angular momentum about ``origin`` of fluid + bodies, (3,) [kg m²/s] (2D: z only).

    x_fluid must be unwrapped positions (periodic boxes: integrate the displacements)."""
    d = x_fluid.shape[1]
    o = np.zeros(d) if origin is None else np.asarray(origin, dtype=np.float64)
    r = np.zeros((len(x_fluid), 3))
    u = np.zeros((len(x_fluid), 3))
    r[:, :d] = x_fluid - o
    u[:, :d] = v_fluid
    L = m * np.cross(r, u).sum(axis=0)
    if bodies is not None:
        L = L + _rigid.angular_momentum(bodies.rb, origin=o).sum(axis=0)
    return L
