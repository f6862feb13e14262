r"""The one time loop: projection ISPH in velocity-Verlet (kick–drift–kick) form.

Each step (paper Eqs. 4–10):

1. **Δt** from Eq. 10: min(0.25 h/(3|u|max), 0.25 √(h/(3|a|max)), 0.25 ρh²/(9μ)),
   |a| the non-pressure (pairwise + viscous + body) acceleration, × ``dt_safety``,
   capped by ``dt_max`` and the time left to the next frame.
2. **Kick–drift** (Eq. 8): r^{n+1} = r^n + Δt u^n + ½Δt² f^n, f^n the total
   acceleration (pressure included) of the last step; rigid bodies likewise.
3. **Neighbours** at r^{n+1} (CSR list, also the PPE sparsity pattern).
4. **Predict** a*^{n+1} (viscous, pairwise, gravity) and, by Eq. 9 for the
   non-pressure part, u** = u^n + ½Δt (a*^n + a*^{n+1}).
5. **PPE** assemble (Eqs. 5–7 with Neumann walls) and solve ∇·(∇p/ρ) = ∇·u**/Δt.
6. **Correct** u^{n+1} = u** − Δt ∇p/ρ (so ∇·u^{n+1} = 0); f^{n+1} = a*^{n+1} − ∇p/ρ.
7. **Advance** time; stability guard; frame output.  ``bodies.stop_reason()`` (if
   it returns a message) ends the run early with status ``ok`` after a last frame.
   Frames are written at t = k·``output.every`` and, when ``t_end`` is off that grid,
   once more at ``t_end`` (a resumed run then goes on to the grid's next frame); a
   ``t_end`` less than half a step past a frame time takes that frame's place.
   After each frame the fluid particles are re-sorted in memory for locality
   (``numerics.reorder``, :mod:`isph.ordering`); frames are written in id order.

Why the pressure is a full-step projection and not averaged like the other forces:
with u^{n+1} = u^n + ½Δt(f^n + f^{n+1}) and p^{n+1} chosen so that ∇·u^{n+1} = 0, the
PPE corrects the half-kick of the previous pressure and p^{n+1} ≈ 2p̄ − p^n: an
undamped odd–even pressure mode (seen in tests).  Treating p as the Lagrange
multiplier of ∇·u = 0 over the full step (Cummins & Rudman 1999) removes it while
positions keep the velocity-Verlet update of Eq. 8.

The loop stops with status ``unstable`` (non-finite values, a particle leaving the
domain, Δt collapse) or ``failed`` (PPE did not converge: PressureSolveError), and
never writes silent garbage.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from . import forces, neighbors, ordering, shifting
from .io import Frame
from .kinds import FLUID
from .pressure import PPE, PressureSolveError

PHASES = ("neighbours", "forces", "ppe_assemble", "ppe_solve", "integrate", "output", "shifting")


class Unstable(RuntimeError):
    pass


def _fault_injection(n_frames):
    """Test hook: ISPH_FAULT_KILL_AFTER_FRAME=k SIGKILLs this process once k frames are
    on disk (used by the restart test to interrupt a run exactly like a killed job)."""
    import os
    k = os.environ.get("ISPH_FAULT_KILL_AFTER_FRAME")
    if k and n_frames >= int(k):
        import signal
        os.kill(os.getpid(), signal.SIGKILL)


@dataclass
class State:
    t: float
    step: int
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray  # total acceleration f^n (fluid); zero on walls
    p: np.ndarray  # raw PPE pressure (walls: p_o)
    kind: np.ndarray
    id: np.ndarray
    dt: float = 0.0
    a_star_max: float = 0.0
    a_star: np.ndarray | None = None  # non-pressure acceleration a*^n


@dataclass
class Timings:
    seconds: dict = field(default_factory=lambda: {k: 0.0 for k in PHASES})

    def add(self, k, t0):
        t1 = time.perf_counter()
        self.seconds[k] += t1 - t0
        return t1


class Progress:
    """A throttled one-line progress report on stderr."""

    def __init__(self, t_end, enabled=True, stream=sys.stderr, t_start=0.0):
        self.t_end, self.enabled, self.stream = t_end, enabled, stream
        self.t_start = t_start  # simulated time this process began at (a resumed run)
        self.t0 = time.perf_counter()
        self.last = -1e9

    def update(self, st, ppe_it, force=False):
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.5:
            return
        self.last = now
        frac = min(1.0, st.t / self.t_end) if self.t_end > 0 else 1.0
        el = now - self.t0
        done = st.t - self.t_start  # the ETA from this process's own pace
        eta = el * (self.t_end - st.t) / done if done > 0 else float("nan")
        bar = "#" * int(20 * frac) + "-" * (20 - int(20 * frac))
        self.stream.write(f"\r[{bar}] t={st.t:.4e}/{self.t_end:.4e} s  step={st.step}  "
                          f"dt={st.dt:.2e}  ppe_it={ppe_it}  elapsed={el:.0f}s  "
                          f"eta={eta:.0f}s   ")
        self.stream.flush()

    def close(self):
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


class Simulation:
    """Runs one scene.  ``cfg``: resolved Config; ``der``: Derived; ``setup``: Setup."""

    def __init__(self, cfg, der, setup, writer=None, state=None, bodies_state=None):
        self.cfg, self.der, self.setup, self.writer = cfg, der, setup, writer
        self.dim = der.dim
        self.box = setup.box
        self.lengths = self.box.lengths
        self.kind = setup.kind
        self.nf = int(np.sum(setup.kind == FLUID))
        # rows for fluid only: every pair term is evaluated from the fluid row (fluid
        # indices come first), so wall and solid rows (solid–solid pairs) are never read
        self.need_row = setup.kind == FLUID
        self.cut = 2.0 * der.h
        # keeps its buffers; rows split at nf so the PPE reuses the list's columns
        skin = cfg["numerics.neighbour_skin"] * der.h
        self.nsearch = (neighbors.SkinNeighborSearch(self.box, self.cut, skin, nsplit=self.nf)
                        if skin > 0 else
                        neighbors.NeighborSearch(self.box, self.cut, nsplit=self.nf))
        self.ppe = PPE(self.dim, der.dx, der.h, der.rho, der.eps,
                       mode=cfg["numerics.free_surface"], p_o=cfg["numerics.p_ambient"],
                       tol=cfg["numerics.ppe_tol"], maxiter=cfg["numerics.ppe_maxiter"],
                       solver=cfg["numerics.solver"], preconditioner=cfg["numerics.preconditioner"],
                       heuristic_threshold=cfg["numerics.heuristic_threshold"],
                       clip=cfg["numerics.kappa_clip"],
                       density_relaxation=cfg["numerics.density_relaxation"])
        self.p_o = cfg["numerics.p_ambient"]
        self.renormalise = cfg["numerics.pressure_gradient"] == "renormalised"
        self.shifting = cfg["numerics.shifting"]
        self.shift_max = 0.0
        self.wall_slip = cfg["wall.slip"] == "free_slip"
        self.wall_normal = cfg["wall.adhesion"] == "normal"
        self.wall_smooth = (forces.smooth_wall(cfg["wall.adhesion_points"], self.der.dx,
                                               self.der.h, self.dim)
                            if cfg["wall.adhesion"] == "smooth" else None)
        # wetting deficit per fluid particle (numerics.wall_pressure: deficit), else None
        self.fdef = (np.zeros((self.nf, 3)) if cfg["numerics.wall_pressure"] == "deficit"
                     else None)
        # L = M⁻¹ per fluid particle, only where it is used (72 B a particle)
        self._Lm = (np.empty((self.nf, 3, 3)) if self.renormalise
                    else forces.identity_correction(1))
        # kernel fill per fluid particle, from the a* pass, where the PPE's density
        # relaxation or the shifting reads it (both at the a* pass's positions)
        self._fill = (np.empty(self.nf) if (cfg["numerics.density_relaxation"] > 0
                                             or self.shifting > 0) else None)
        self.bodies = setup.bodies
        self.timings = Timings()
        self.log = {k: [] for k in ("step", "t", "dt", "ppe_iterations", "ppe_residual",
                                    "ppe_amg", "ppe_deflated", "max_speed",
                                    "neighbours_mean")}
        if self.shifting > 0:
            self.log["shift_max"] = []  # largest shift of the step [m]
        self.dt0 = None
        self.reorder = bool(cfg["numerics.reorder"])
        n = len(setup.x)
        if state is None:
            x = setup.x.copy()
            v = setup.v.copy()
            self.state = State(t=0.0, step=0, x=x, v=v, a=np.zeros_like(x),
                               p=np.full(n, self.p_o), kind=setup.kind,
                               id=np.arange(n, dtype=np.int64))
            self._initial_forces()
        else:
            self.state = state
            if bodies_state is not None and self.bodies is not None:
                self.bodies.load_state(bodies_state)
        # sorted from the start (frames are written in id order either way) and after
        # every frame; a resumed state is sorted as the run that wrote its frame had it
        if (self.reorder and self._reorder()) or state is not None:
            self._neighbours()
        self.gw = np.zeros_like(self.state.x)  # g − a_wall per particle
        self._update_gw()

    # ------------------------------------------------------------------ helpers
    def _update_gw(self):
        self.gw[:] = self.der.g
        if self.bodies is not None:
            self.bodies.wall_accelerations(self.state, self.gw, self.der.g)

    def _reorder(self):
        """Sort the fluid rows of every per-particle array along the Morton curve
        (:func:`isph.ordering.locality_order`; walls and solids keep their rows).  Returns
        whether anything moved; then the neighbour list is stale (the caller rebuilds it)
        and the PPE's kept AMG hierarchy, which is tied to the row order, is dropped."""
        st, nf = self.state, self.nf
        if nf < 2:
            return False
        perm = ordering.locality_order(st.x[:nf], self.der.h, st.id[:nf])
        if np.array_equal(perm, np.arange(nf)):
            return False
        arrays = [st.x, st.v, st.a, st.p, st.id]  # (gw, fdef, L: recomputed every step)
        if st.a_star is not None:
            arrays.append(st.a_star)
        for arr in arrays:
            arr[:nf] = arr[:nf][perm]
        self.ppe.reset_preconditioner()
        self.nsearch.invalidate()
        return True

    def _neighbours(self):
        t0 = time.perf_counter()
        if np.any(self.lengths > 0):
            neighbors.wrap_positions(self.state.x, self.box.lo, self.lengths)
        self.indptr, self.indices = self.nsearch.build(self.state.x, self.need_row)
        self.timings.add("neighbours", t0)

    def _a_star(self, vel):
        st, d = self.state, self.der
        out = np.empty_like(st.x)
        # one pair loop: a*, and where asked for the wetting deficit with its fill weight
        # and the renormalisation L of the pressure force (same positions as the
        # pressure force of this step)
        forces._nonpressure(st.x, vel, st.kind, self.nf, self.indptr, self.indices,
                            self.lengths, d.h, d.m, d.V, d.rho, d.mu, d.eps ** 2,
                            d.s_ll, d.s_ls, d.g, out, fdef=self.fdef,
                            Lm=self._Lm if self.renormalise else None,
                            ksum_full=self.ppe.ksum_full, wall_slip=self.wall_slip,
                            wall_normal=self.wall_normal, wall_smooth=self.wall_smooth,
                            fill_out=self._fill)
        return out

    def _pressure_acc(self, p):
        """Pressure acceleration at the positions of the last :meth:`_a_star` (which
        computed the renormalisation L)."""
        st, d = self.state, self.der
        out = np.empty_like(st.x)
        forces._pressure_acc(st.x, p, st.kind, self.nf, self.indptr, self.indices,
                             self.lengths, d.h, d.m, d.rho, self.p_o, self.gw, self._Lm, out,
                             renorm=self.renormalise, fdef=self.fdef)
        return out

    def _initial_forces(self):
        """f^0 from a* and a projection of the initial state (so f^0 is consistent)."""
        st = self.state
        self._neighbours()
        a_star = self._a_star(st.v)
        st.a_star_max = float(np.max(np.linalg.norm(a_star[: self.nf], axis=1), initial=0.0))
        dt = self.time_step()
        self.gw = np.zeros_like(st.x)
        self._update_gw()
        p = self._solve(st.v, dt)
        ap = self._pressure_acc(p)
        st.a = np.zeros_like(st.x)
        st.a[: self.nf] = a_star[: self.nf] + ap[: self.nf]
        st.p = p
        st.a_star = a_star

    def time_step(self):
        """Eq. 10 (× dt_safety), capped by numerics.dt_max."""
        st, d, cfg = self.state, self.der, self.cfg
        vmax = float(np.max(np.linalg.norm(st.v[: self.nf], axis=1), initial=0.0))
        lim = [d.dt_visc]
        if vmax > 0:
            lim.append(0.25 * d.h / (3.0 * vmax))
        if st.a_star_max > 0:
            lim.append(0.25 * math.sqrt(d.h / (3.0 * st.a_star_max)))
        if self.bodies is not None:
            lim.append(self.bodies.dt_limit())
        dt = cfg["numerics.dt_safety"] * min(lim)
        return min(dt, cfg["numerics.dt_max"])

    def _solve(self, u_star, dt_half):
        st = self.state
        t0 = time.perf_counter()
        self.ppe.assemble(st.x, u_star, st.kind, self.nf, self.indptr, self.indices,
                          self.lengths, self.gw, dt_half, fdef=self.fdef, fill=self._fill)
        t0 = self.timings.add("ppe_assemble", t0)
        pf = self.ppe.solve(st.p)
        self.timings.add("ppe_solve", t0)
        p = np.full(len(st.x), self.p_o)
        p[: self.nf] = pf
        return p

    # ------------------------------------------------------------------ the step
    def step(self, dt):
        st, nf = self.state, self.nf
        t0 = time.perf_counter()
        # 2.-3. kick (total force, Eq. 8) and drift: r^{n+1} = r^n + Δt u^n + ½Δt² f^n
        v_half = st.v.copy()
        v_half[:nf] += 0.5 * dt * st.a[:nf]
        st.x[:nf] += dt * v_half[:nf]
        if self.bodies is not None:
            self.bodies.kick_drift(dt, st, v_half)
        self.timings.add("integrate", t0)
        # 4. neighbours at r^{n+1}
        self._neighbours()
        # 5. predict: u** = u^n + ½Δt (a*^n + a*^{n+1})  (Eq. 9 for the non-pressure part)
        t0 = time.perf_counter()
        a_star = self._a_star(v_half)
        st.a_star_max = float(np.max(np.linalg.norm(a_star[:nf], axis=1), initial=0.0))
        u_star = v_half
        u_star[:nf] = st.v[:nf] + 0.5 * dt * (st.a_star[:nf] + a_star[:nf])
        self._update_gw()
        self.timings.add("forces", t0)
        # 6. PPE: ∇·(∇p/ρ) = ∇·u** / Δt
        p = self._solve(u_star, dt)
        # 7. correct: u^{n+1} = u** − Δt ∇p/ρ ; f^{n+1} = a*^{n+1} − ∇p/ρ
        t0 = time.perf_counter()
        ap = self._pressure_acc(p)
        st.v = u_star
        st.v[:nf] += dt * ap[:nf]
        st.a[:nf] = a_star[:nf] + ap[:nf]
        st.a_star = a_star
        if self.bodies is not None:
            self.bodies.finish_step(dt, st, a_star, ap)
        st.p = p
        # 7b. optional particle shifting (isph/shifting.py), at r^{n+1} on this step's list
        if self.shifting > 0:
            t0 = self.timings.add("forces", t0)  # the correction, then the shift on its own
            dr, du = shifting.shift(st.x, st.v, st.kind, nf, self.indptr, self.indices,
                                    self.lengths, self.der.h, self.der.dx, self.shifting,
                                    self.ppe.ksum_full, phi=self._fill)
            st.x[:nf] += dr
            st.v[:nf] += du
            self.shift_max = float(np.max(np.linalg.norm(dr, axis=1), initial=0.0))
            t0 = self.timings.add("shifting", t0)
        # 8. advance
        st.t += dt
        st.step += 1
        st.dt = dt
        self.timings.add("forces", t0)

    def check_stable(self):
        st = self.state
        if not (np.all(np.isfinite(st.x)) and np.all(np.isfinite(st.v))
                and np.all(np.isfinite(st.p))):
            raise Unstable("non-finite position, velocity or pressure")
        d = self.dim
        lo, hi, per = self.box.lo[:d], self.box.hi[:d], self.box.periodic[:d]
        out = np.any(((st.x < lo) | (st.x > hi)) & ~per, axis=1)
        if np.any(out):
            raise Unstable(f"{int(out.sum())} particle(s) left the domain")
        if self.dt0 is not None and st.dt < self.cfg["numerics.dt_min_ratio"] * self.dt0:
            raise Unstable(f"time step collapsed to {st.dt:.3e} s "
                           f"(first step {self.dt0:.3e} s)")

    def frame(self):
        """The state as a Frame, rows in id order (whatever the order in memory)."""
        st = self.state
        rows = np.empty(len(st.id), dtype=np.int64)
        rows[st.id] = np.arange(len(st.id))  # rows[k]: the row holding particle id k
        p_phys = st.p.copy()
        p_phys[: self.nf] += self.der.p_virial
        bodies = self.bodies.state_dict() if self.bodies is not None else {}
        return Frame(t=st.t, step=st.step, dt=st.dt, x=st.x[rows], v=st.v[rows],
                     p=p_phys[rows], p_raw=st.p[rows], kind=st.kind[rows], id=st.id[rows],
                     a=st.a[rows], a_star=st.a_star[rows],
                     bodies=bodies, extra={"a_star_max": st.a_star_max,
                                           "dt0": self.dt0 if self.dt0 is not None else 0.0,
                                           "ppe_amg": 1.0 if self.ppe.use_amg else 0.0,
                                           "ppe_deflation": (1.0 if self.ppe.use_deflation
                                                             else 0.0)})

    def _flush_log(self):
        if self.writer is not None and self.log["step"]:
            self.writer.append_log(self.log)
        for k in self.log:
            self.log[k] = []

    def run(self, progress=True, callback=None):
        """Advance to t_end.  Returns (status, message)."""
        cfg = self.cfg
        t_end = cfg["numerics.t_end"]
        every = cfg["output.every"]
        st = self.state
        prog = Progress(t_end, enabled=progress and cfg["output.progress"], t_start=st.t)
        nframes = self.writer.n_frames() if self.writer is not None else 0
        if self.writer is not None and nframes == 0:
            self.writer.write_frame(self.frame())
            nframes = 1
        eps_t = 1e-9 * every
        # the next frame on the grid k·every after the state's time (a run resumed from
        # a final frame off the grid, t_end not a whole number of frames, goes on to the
        # grid's next frame; on the grid this is the frame count times every)
        next_out = (math.floor(st.t / every + 1e-6) + 1) * every
        status, message = "ok", ""
        try:
            while st.t < t_end - eps_t:
                if st.step >= cfg["numerics.max_steps"]:
                    raise Unstable(f"numerics.max_steps={cfg['numerics.max_steps']} reached")
                dt = self.time_step()
                # land on the next frame / t_end in equal steps: never a sliver of a step,
                # since the projection pressure scales with 1/Δt
                # (a t_end on the frame grid, to rounding, is landed on as that frame's
                # k·every: a run to t_end then steps exactly as the start of a longer one,
                # so a run extended by --resume ends bitwise where the longer one does)
                target = next_out if next_out <= t_end + eps_t else t_end
                # a t_end less than half a step past the frame ends the run there instead
                # (it is written as the last frame): landing on the frame would leave a
                # sliver of a step, whose projection pressure is ~ 1/Δt and which the
                # collapse guard (numerics.dt_min_ratio) reads as an unstable run
                if target == next_out and eps_t < t_end - next_out < 0.5 * min(dt, every):
                    target = t_end
                rem = target - st.t
                if rem > eps_t:
                    dt = rem / math.ceil(rem / dt - 1e-9)
                if self.dt0 is None:
                    self.dt0 = dt
                self.step(dt)
                self.log["step"].append(st.step)
                self.log["t"].append(st.t)
                self.log["dt"].append(dt)
                self.log["ppe_iterations"].append(self.ppe.last_iterations)
                self.log["ppe_residual"].append(self.ppe.last_residual)
                self.log["ppe_amg"].append(1.0 if self.ppe.last_preconditioner == "amg" else 0.0)
                self.log["ppe_deflated"].append(
                    1.0 if self.ppe.last_preconditioner == "deflation" else 0.0)
                self.log["max_speed"].append(float(np.max(np.linalg.norm(st.v[: self.nf],
                                                                         axis=1), initial=0)))
                self.log["neighbours_mean"].append(self.indptr[self.nf] / max(self.nf, 1))
                if self.shifting > 0:
                    self.log["shift_max"].append(self.shift_max)
                self.check_stable()
                if callback is not None:
                    callback(self)
                # a rigid-body monitor may end the run early (e.g. bridge outcome decided)
                stop = self.bodies.stop_reason() if self.bodies is not None else None
                # a frame on the grid, at an early stop, and at t_end (also off the grid)
                if st.t >= next_out - eps_t or stop or st.t >= t_end - eps_t:
                    t0 = time.perf_counter()
                    self._flush_log()
                    if self.writer is not None:
                        self.writer.write_frame(self.frame())
                        _fault_injection(self.writer.n_frames())
                    next_out += every
                    # a run resumed from this frame starts with a fresh AMG hierarchy:
                    # so does this one (bitwise resumes)
                    self.ppe.reset_preconditioner()
                    # a resumed run sorts this frame's state alike, and searches its
                    # neighbours there (a skin list: searched again at the frame)
                    moved = self.reorder and self._reorder()
                    self.timings.add("output", t0)
                    if moved or self.nsearch.keeps_list:
                        self.nsearch.invalidate()
                        self._neighbours()  # (timed as neighbours, not output)
                prog.update(st, self.ppe.last_iterations)
                if stop:
                    message = f"stopped early: {stop}"
                    break
        except Unstable as e:
            status, message = "unstable", str(e)
        except PressureSolveError as e:
            status, message = "failed", str(e)
        prog.update(st, self.ppe.last_iterations, force=True)
        prog.close()
        self._flush_log()
        return status, message
