r"""Liquid bridge between two colliding wet spheres (paper §4, Figs. 15–17).

Bridge state.  Liquid particles closer than ``link`` (1.5 Δx by default) are connected
(``scipy.spatial.cKDTree`` pairs → connected components).  A component *wets* a sphere
when one of its particles lies within R + ``monitor.wet_reach``·h of the sphere centre
(default h = 3 Δx); the spheres are *bridged* when one component wets both.  Why h and
not the link: the liquid rests on the wall particles ≈ 2 Δx from R (the wall carries
the liquid's full PPE pressure but only s_ls of the cohesion; ``wall_standoff_launch``
2.0 and 2.2 Δx at Δx = 1 and 0.75 µm), so a reach of R + 1.5 Δx saw an intact bridge
flicker "broken" and flagged ruptures (session 4; until then the reach was R + link).

Outcome (the same rules online, in :class:`BridgeMonitor`, which can end a run, and
offline from the frames in :func:`measure_bridge`):

* ``ruptured`` — a bridge existed, the spheres rebounded (u > u_tol), and then no
  component wets both spheres for ``rupture_hold`` [s]; the rupture time is the first
  check without a bridge.  A break while the spheres still approach (the first touch of
  the two drops flickers) is not a rupture.  ``rupture_mode`` says how it broke:
  ``pinch-off`` (each sphere keeps its share of liquid) or ``detachment`` (the liquid
  let go of both solids — a wetting failure of the model, seen at Δx ≤ 1 µm;
  :func:`rupture_mode`, from the liquid within the wetting reach);
* ``agglomerated`` — a bridge exists, the spheres have separated (relative normal speed
  u = (v_B − v_A)·n̂ > u_tol) and approach again (u < −u_tol) with the bridge intact;
* ``undecided`` — a bridge formed but neither happened by the end of the run;
* ``no_bridge`` — no bridge ever formed (the drops fell apart: a numerical failure at
  too coarse a Δx, not a physical outcome; searches leave such runs out).

``isph measure bridge FILE --json`` reports the centre distance and relative velocity
over time (Fig. 17; at step resolution from the bodies' trace), the bridge state per
frame, rupture time and outcome, the pressure on the mid-plane and along the axis just
before rupture (Fig. 16), snapshot data (Fig. 15), particle counts and the cost saved
by the cap shell.  Search helpers (:func:`next_round`) and Richardson extrapolation
(:func:`richardson`) serve workflow/rules/bridge.smk.
"""
from __future__ import annotations

import math

import numpy as np

OUTCOMES = ("undecided", "agglomerated", "ruptured", "no_bridge")


# ----------------------------------------------------------------------------- state
def components(x, link):
    """Connected components of points linked closer than ``link``: (n, labels)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(x)
    if n == 0:
        return 0, np.zeros(0, dtype=np.int64)
    pairs = cKDTree(x).query_pairs(link, output_type="ndarray")
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(g, directed=False)


def bridge_state(x, centres, radius, link, reach=None):
    """Bridge state of liquid positions x (n, 3) between spheres at ``centres`` (2, 3).

    Returns dict: bridged (bool), n_components, n_bridge (particles in components that
    wet both spheres), wet_a / wet_b (particles in components wetting only A / only B),
    free (particles in components wetting neither), contact_a / contact_b (particles
    within ``reach`` of each centre: the liquid touching each sphere), labels (n,) and
    bridge_mask (n,) bool.  A component wets a sphere when one of its particles lies
    within ``reach`` of the centre (default R + link).
    """
    n = len(x)
    ncomp, labels = components(x, link)
    reach = radius + link if reach is None else reach
    near = [np.linalg.norm(x - c, axis=1) < reach for c in centres]
    ca = set(np.unique(labels[near[0]]).tolist())
    cb = set(np.unique(labels[near[1]]).tolist())
    both = np.array(sorted(ca & cb), dtype=np.int64)
    mask = np.isin(labels, both)
    only_a = np.isin(labels, np.array(sorted(ca - cb), dtype=np.int64))
    only_b = np.isin(labels, np.array(sorted(cb - ca), dtype=np.int64))
    return {"bridged": bool(len(both)), "n_components": int(ncomp),
            "n_bridge": int(mask.sum()), "wet_a": int(only_a.sum()), "wet_b": int(only_b.sum()),
            "free": int(n - mask.sum() - only_a.sum() - only_b.sum()),
            "contact_a": int(near[0].sum()), "contact_b": int(near[1].sum()),
            "labels": labels, "bridge_mask": mask}


def rupture_mode(contact_after, contact_launch, keep=0.25):
    """How a broken bridge broke: ``pinch-off`` or ``detachment``.

    contact_after: liquid particles touching the spheres (within the wetting reach of a
    centre, both spheres together) at the first frame after the break; contact_launch:
    the same at launch (the settled drops).  ``pinch-off`` — the neck broke and each
    sphere kept its share of liquid (the paper's rupture); ``detachment`` — fewer than
    ``keep`` of the launch contact remain: the liquid let go of the solids (a wetting
    failure of the model, not a neck rupture).
    """
    if contact_launch <= 0:
        return "detachment"
    return "pinch-off" if contact_after >= keep * contact_launch else "detachment"


def kinematics(com, v):
    """Centre distance d [m] and relative normal speed u = (v_B − v_A)·n̂ [m/s]."""
    n = com[1] - com[0]
    d = float(np.linalg.norm(n))
    return d, float(np.dot(v[1] - v[0], n) / d)


class _Rules:
    """The outcome state machine shared by the monitor and the offline measure."""

    KEYS = ("outcome", "t_outcome", "t_bridge", "t_separate", "t_break", "t_rupture",
            "n_break_checks", "d_min", "t_contact_min")

    def __init__(self, rupture_hold, u_tol):
        self.rupture_hold, self.u_tol = float(rupture_hold), float(u_tol)
        self.outcome = 0
        self.t_outcome = self.t_bridge = self.t_separate = math.nan
        self.t_break = self.t_rupture = math.nan
        self.n_break_checks = 0
        self.d_min, self.t_contact_min = math.inf, math.nan

    def kin(self, t, d, u):
        if d < self.d_min:
            self.d_min, self.t_contact_min = d, t
        if self.outcome or math.isnan(self.t_bridge):
            return
        if math.isnan(self.t_separate) and u > self.u_tol:
            self.t_separate = t
        elif not math.isnan(self.t_separate) and u < -self.u_tol and math.isnan(self.t_break):
            self.outcome, self.t_outcome = 1, t

    def bridge(self, t, bridged):
        if self.outcome:
            return
        if bridged:
            if math.isnan(self.t_bridge):
                self.t_bridge = t
            self.t_break, self.n_break_checks = math.nan, 0
            return
        if math.isnan(self.t_bridge):
            return
        if math.isnan(self.t_separate):
            # still approaching: the first touch of the two drops flickers (a few
            # particles link and unlink) — only a break after the rebound is a rupture
            self.t_break, self.n_break_checks = math.nan, 0
            return
        if math.isnan(self.t_break):
            self.t_break = t
        self.n_break_checks += 1
        if self.n_break_checks >= 2 and t - self.t_break >= self.rupture_hold:
            self.outcome, self.t_outcome, self.t_rupture = 2, t, self.t_break

    def state(self):
        return {k: float(getattr(self, k)) for k in self.KEYS}

    def load(self, d):
        for k in self.KEYS:
            if k in d:
                val = float(np.asarray(d[k]))
                setattr(self, k, int(val) if k in ("outcome", "n_break_checks") else val)


class BridgeMonitor:
    """Online outcome detection for :class:`isph.bodies.BodySystem` (``monitor=``).

    dx [m]; radius R [m] of both spheres; link [m] linking distance; reach [m]: liquid
    closer than this to a centre wets the sphere (default R + link); every: steps between
    connectivity checks (kinematics every step); rupture_hold [s]; linger [s] to keep
    running after the outcome; u_tol [m/s]; stop: ask to end the run; n_fluid: the
    liquid particles are state.x[:n_fluid].
    """

    def __init__(self, dx, radius, link, every=5, rupture_hold=1e-6, linger=2e-6, u_tol=1e-3,
                 stop=True, n_fluid=None, reach=None):
        self.dx, self.radius, self.link = float(dx), float(radius), float(link)
        self.reach = None if reach is None else float(reach)   # None: bridge_state's default
        self.every, self.linger, self.stop = int(every), float(linger), bool(stop)
        self.n_fluid = n_fluid
        self.rules = _Rules(rupture_hold, u_tol)
        self.calls = 0
        self.t = 0.0

    def update(self, t, state, bodies):
        self.t = t
        if not bodies.released:
            return
        self.calls += 1
        rb = bodies.rb
        d, u = kinematics(rb.com, rb.v)
        self.rules.kin(t, d, u)
        if self.calls % self.every == 0 and not self.rules.outcome:
            nf = self.n_fluid if self.n_fluid is not None else int(np.sum(state.kind == 0))
            st = bridge_state(state.x[:nf], rb.com, self.radius, self.link, self.reach)
            self.rules.bridge(t, st["bridged"])

    def stop_reason(self):
        r = self.rules
        if self.stop and r.outcome and self.t >= r.t_outcome + self.linger:
            return f"{OUTCOMES[r.outcome]} at t={r.t_outcome:.4e} s"
        return None

    def state_dict(self):
        return {**self.rules.state(), "calls": float(self.calls), "t": self.t}

    def load_state(self, d):
        self.rules.load(d)
        if "calls" in d:
            self.calls = int(float(np.asarray(d["calls"])))
        if "t" in d:
            self.t = float(np.asarray(d["t"]))


# ----------------------------------------------------------------------------- measure
def _slab_profile(x, p, m, n, half, nbins, rmax):
    """Particles with |(x − m)·n| < half: radial distance from the axis and pressure."""
    rel = x - m
    s = rel @ n
    sel = np.abs(s) < half
    rr = np.linalg.norm(rel[sel] - np.outer(s[sel], n), axis=1)
    edges = np.linspace(0.0, rmax, nbins + 1)
    idx = np.digitize(rr, edges) - 1
    prof = [float(p[sel][idx == i].mean()) if np.any(idx == i) else None for i in range(nbins)]
    return sel, rr, edges, prof


def _cap_reach(x, com, q, R, h, axes0):
    """Largest angle (deg) from each sphere's (rotated) cap axis of liquid within R + 2h."""
    from ..rigid import rotation_matrices
    Rm = rotation_matrices(q)
    out = []
    for b in range(2):
        rel = x - com[b]
        dist = np.linalg.norm(rel, axis=1)
        near = dist < R + 2 * h
        if not np.any(near):
            out.append(0.0)
            continue
        ax = Rm[b] @ axes0[b]
        cosang = np.clip(rel[near] @ ax / dist[near], -1, 1)
        out.append(float(np.degrees(np.arccos(cosang)).max()))
    return out


def measure_bridge(path, snapshots=6):
    """Bridge metrics of a liquid_bridge run file (see module docstring)."""
    from ..io import read_config, read_frames, read_meta
    from ..kinds import FLUID
    from ..scenes.liquid_bridge import layout, particle_counts
    from .capillary import wall_standoff

    cfg = read_config(path)
    meta = read_meta(path)
    frames = list(read_frames(path))
    if not frames or "com" not in frames[0].bodies:
        raise ValueError(f"{path} holds no frame with rigid bodies (not a liquid_bridge run?)")
    num, geo = cfg["numerics"], cfg.get("geometry", {})
    dx = float(num["dx"])
    h = float(num.get("h_ratio", 3.0)) * dx
    mon = cfg.get("monitor", {})
    link = float(mon.get("link", 1.5)) * dx
    v0 = float(cfg.get("initial", {}).get("approach_velocity", 1.0))
    settle = float(cfg.get("initial", {}).get("settle_time", 0.0))
    from .. import config as _config
    flat = _config.resolve(cfg).values
    L = layout(flat, h, dx)
    R = L["R"]
    wet = R + flat["monitor.wet_reach"] * h
    rules = _Rules(float(mon.get("rupture_hold", 1e-6)), max(0.01 * v0, 1e-4))

    # time series at step resolution from the trace (Fig. 17), frames in between
    tt, dd, uu = [], [], []
    for fr in frames:
        b = fr.bodies
        if "trace_t" in b:
            for t, c, v in zip(b["trace_t"], b["trace_com"], b["trace_v"]):
                d, u = kinematics(c, v)
                tt.append(float(t))
                dd.append(d)
                uu.append(u)
    kin_t, kin_d, kin_u = np.array(tt), np.array(dd), np.array(uu)

    rows = []
    axes0 = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    cap_reach = [0.0, 0.0]
    k = 0
    for fr in frames:
        f = fr.kind == FLUID
        x, com = fr.x[f], fr.bodies["com"]
        st = bridge_state(x, com, R, link, wet)
        d, u = kinematics(com, fr.bodies["v"])
        released = fr.t >= settle * (1 - 1e-12) and fr.t > 0
        if released:
            while k < len(kin_t) and kin_t[k] <= fr.t + 1e-15:
                rules.kin(kin_t[k], kin_d[k], kin_u[k])
                k += 1
            rules.bridge(fr.t, st["bridged"])
        reach = _cap_reach(x, com, fr.bodies["q"], R, h, axes0)
        cap_reach = [max(a, b) for a, b in zip(cap_reach, reach)]
        rows.append({"t": fr.t, "step": fr.step, "d": d, "u": u, "bridged": st["bridged"],
                     "n_components": st["n_components"], "n_bridge": st["n_bridge"],
                     "wet_a": st["wet_a"], "wet_b": st["wet_b"], "free": st["free"],
                     "contact_a": st["contact_a"], "contact_b": st["contact_b"]})
    last_b = frames[-1].bodies
    online = {kk[len("monitor_"):]: float(np.asarray(v)) for kk, v in last_b.items()
              if kk.startswith("monitor_")}
    off = rules.state()
    use = online if online.get("outcome", 0) else off
    outcome = OUTCOMES[int(use.get("outcome", 0))]
    if outcome == "undecided" and not math.isfinite(use.get("t_bridge", math.nan)):
        outcome = "no_bridge"
    t_rupture = use.get("t_rupture", math.nan)

    # liquid touching the spheres (within the wetting reach): at launch, and its least
    # value while the bridge is judged (launch to outcome)
    t_stop = use.get("t_outcome", math.nan)
    t_stop = t_stop if math.isfinite(t_stop) else rows[-1]["t"]
    judged = [r for r in rows if settle * (1 - 1e-12) <= r["t"] <= t_stop + 1e-15]
    contact_launch = (judged[0]["contact_a"] + judged[0]["contact_b"]) if judged else 0
    contact_min = min((r["contact_a"] + r["contact_b"] for r in judged), default=0)
    # how far the settled liquid rests from the wall particles, at launch [Δx]
    standoff = wall_standoff(frames[int(np.argmin([abs(fr.t - settle) for fr in frames]))], dx)
    # how it broke: the first unbridged frame at or after the rupture time
    mode, free_fraction, contact_after = None, math.nan, None
    if outcome == "ruptured":
        after = [r for r in rows if r["t"] >= t_rupture - 1e-15 and not r["bridged"]]
        if after:
            r = after[0]
            contact_after = r["contact_a"] + r["contact_b"]
            mode = rupture_mode(contact_after, contact_launch)
            free_fraction = r["free"] / max(1, r["free"] + r["wet_a"] + r["wet_b"])

    # pressure just before rupture: the last bridged frame before t_rupture (Fig. 16)
    before = None
    if outcome == "ruptured":
        for i, r in enumerate(rows):
            if r["bridged"] and r["t"] < t_rupture:
                before = i
    pressure = None
    if before is not None:
        fr = frames[before]
        f = fr.kind == FLUID
        st = bridge_state(fr.x[f], fr.bodies["com"], R, link, wet)
        xb, pb = fr.x[f][st["bridge_mask"]], fr.p[f][st["bridge_mask"]]
        com = fr.bodies["com"]
        n = (com[1] - com[0]) / np.linalg.norm(com[1] - com[0])
        m = 0.5 * (com[0] + com[1])
        sel, rr, edges, prof = _slab_profile(xb, pb, m, n, dx, 8, 4 * h)
        area = sel.sum() * dx ** 3 / (2 * dx)
        s_ax = (xb - m) @ n
        ends = np.abs(s_ax) > 0.5 * (np.abs(s_ax).max() if len(s_ax) else 0)
        yz = np.abs(xb[:, 1]) < dx
        pressure = {
            "t": fr.t, "frame": before, "n_mid": int(sel.sum()),
            "neck_radius": float(math.sqrt(area / math.pi)) if sel.any() else 0.0,
            "p_mid_mean": float(pb[sel].mean()) if sel.any() else None,
            "p_mid_profile": prof, "profile_r_edges": edges.tolist(),
            "p_ends_mean": float(pb[ends].mean()) if ends.any() else None,
            "axial_section": {"s": s_ax[yz].tolist(), "z": xb[yz, 2].tolist(),
                              "p": pb[yz].tolist()},
        }

    # snapshots (Fig. 15): launch, bridge formed, closest approach, before/at rupture, last
    times = [settle, use.get("t_bridge", math.nan), use.get("t_contact_min", math.nan),
             frames[before].t if before is not None else math.nan, t_rupture, frames[-1].t]
    ft = np.array([fr.t for fr in frames])
    picks = []
    for t in times:
        if math.isfinite(t):
            i = int(np.argmin(np.abs(ft - t)))
            if i not in picks:
                picks.append(i)
    picks = sorted(picks)[:max(1, snapshots)]
    snaps = []
    for i in picks:
        fr = frames[i]
        f = fr.kind == FLUID
        snaps.append({"t": fr.t, "frame": i, "centres": fr.bodies["com"].tolist(),
                      "bridged": rows[i]["bridged"],
                      "x": np.round(fr.x[f] / dx, 3).tolist(), "p": np.round(fr.p[f], 2).tolist()})

    n_cap, n_full = particle_counts(flat, h, dx)
    n_total = len(frames[0].x)
    n_fluid = int(np.sum(frames[0].kind == FLUID))
    lg = meta.get("log", {})
    out = {
        "status": meta["status"], "message": meta["message"],
        "approach_velocity": v0, "dx": dx, "outcome": outcome,
        "outcome_offline": OUTCOMES[int(off["outcome"])],
        "outcome_consistent": (OUTCOMES[int(off["outcome"])] == outcome or not online
                               or outcome == "no_bridge"),
        "t_rupture": t_rupture, "t_outcome": use.get("t_outcome", math.nan),
        "rupture_mode": mode, "free_fraction_at_rupture": free_fraction,
        "contact_at_launch": int(contact_launch), "contact_min": int(contact_min),
        "contact_after_rupture": contact_after, "wet_reach": wet - R,
        "wall_standoff_launch": standoff,
        "t_bridge": use.get("t_bridge", math.nan), "t_separate": use.get("t_separate", math.nan),
        "d_min": use.get("d_min", math.nan), "min_gap": use.get("d_min", math.nan) - 2 * R,
        "t_end": frames[-1].t, "steps": int(frames[-1].step),
        "series": {"t": kin_t.tolist(), "d": kin_d.tolist(), "u": kin_u.tolist()},
        "frames": rows, "pressure_before_rupture": pressure, "snapshots": snaps,
        "snapshot_units": "x in units of dx, p in Pa",
        "geometry": {k_: float(v) for k_, v in L.items() if k_ != "centres"},
        "particles": {"total": n_total, "fluid": n_fluid, "solid": n_total - n_fluid,
                      "solid_full_shell": 2 * n_full,
                      "solid_saved_fraction": 1 - 2 * n_cap / (2 * n_full),
                      "total_if_full_shell": n_fluid + 2 * n_full},
        "cap_reach_deg": cap_reach,
        "cap_half_angle_deg": float(geo.get("cap_half_angle_deg", 70.0)),
        "kernel_reach_deg": math.degrees(2 * h / R),
        "cap_ok": max(cap_reach) + math.degrees(2 * h / R)
        <= float(geo.get("cap_half_angle_deg", 70.0)) + 1e-9,
    }
    if "dt" in lg and len(lg["dt"]):
        out["dt_mean"] = float(np.mean(lg["dt"]))
        out["dt_min"] = float(np.min(lg["dt"]))
        out["ppe_iterations_mean"] = float(np.mean(lg["ppe_iterations"]))
    return out


# ----------------------------------------------------------------------------- search
def bracket_of(results):
    """(lo, hi, monotone) from {velocity: outcome}: lo the fastest agglomeration, hi the
    slowest rupture above it — v_c is the upper edge of the agglomeration region, the
    velocity above which the spheres "stop agglomerating" (paper §4).  Without an
    agglomeration, hi is the slowest rupture.  monotone is False if a rupture lies below
    lo (seen at dx = 1.25 um with the renormalised pressure force: 0.2667 m/s ruptures,
    0.3555 agglomerates; results/bridge_study/README.md).  In the monotone case this is
    the usual bracket (every agglomeration below every rupture)."""
    agg = sorted(v for v, o in results.items() if o == "agglomerated")
    rup = sorted(v for v, o in results.items() if o == "ruptured")
    lo = agg[-1] if agg else -math.inf
    above = [v for v in rup if v > lo]
    hi = above[0] if above else math.inf
    monotone = not any(v < lo for v in rup)
    return lo, hi, monotone


def next_round(results, k, tolerance, expand=2.0, v_min=0.0, v_max=math.inf):
    """Velocities for the next round of a k-section search, or [] when done.

    results {velocity: outcome} (agglomerated / ruptured only).  With a bracket
    [lo, hi] of width ≥ tolerance: k points lo + (hi − lo) i/(k+1).  Without a
    rupture (agglomeration) yet: k points above the largest v by factors expand^i
    (below the smallest, by 1/expand^i), kept within [v_min, v_max]; none left there
    → [] (the search stops at its floor / ceiling).  Returns (velocities, lo, hi,
    converged).
    """
    lo, hi, _ = bracket_of(results)
    if math.isinf(hi) and math.isinf(lo):
        raise ValueError("next_round: no decided run yet")
    tried = set(results)
    if math.isinf(hi):
        vs = [min(lo * expand ** i, v_max) for i in range(1, k + 1)]
    elif math.isinf(lo):
        vs = [max(hi / expand ** i, v_min) for i in range(1, k + 1)]
    elif hi - lo < tolerance:
        return [], lo, hi, True
    else:
        return [lo + (hi - lo) * i / (k + 1) for i in range(1, k + 1)], lo, hi, False
    vs = sorted({v for v in vs if not any(abs(v - t) <= 1e-9 * max(v, t) for t in tried)})
    return vs, lo, hi, False


def richardson_interval(dx, lo, hi):
    """Range of the Richardson limit over the search brackets: :func:`richardson` at every
    corner of the box [lo_i, hi_i]³ (and at the mid-points); returns (f0_min, f0_max,
    p_min, p_max) over the corners that converge monotonically (nan if none).  An honest
    error bar for v_c(dx → 0) when each v_c is only known to a bracket."""
    import itertools
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    f0s, ps = [], []
    for pick in itertools.product((0, 1, 2), repeat=len(lo)):
        vals = [(lo[i], 0.5 * (lo[i] + hi[i]), hi[i])[k] for i, k in enumerate(pick)]
        f0, p = richardson(dx, vals)
        if np.isfinite(f0):
            f0s.append(f0)
            ps.append(p)
    if not f0s:
        return math.nan, math.nan, math.nan, math.nan
    return float(min(f0s)), float(max(f0s)), float(min(ps)), float(max(ps))


def richardson(dx, values):
    """Richardson extrapolation of values(dx) → dx = 0 from three resolutions.

    Solves (f1 − f2)/(f2 − f3) = (h1^p − h2^p)/(h2^p − h3^p) for the order p (bisection
    on p ∈ [0.05, 8]), then f0 = f3 − (f2 − f3) h3^p/(h2^p − h3^p).  Returns
    (f0, p); (nan, nan) if the sequence is not monotone-convergent.
    """
    h = np.asarray(dx, dtype=float)
    f = np.asarray(values, dtype=float)
    order = np.argsort(-h)
    h, f = h[order], f[order]
    if len(h) != 3 or not np.all(np.isfinite(f)):
        return math.nan, math.nan
    r = (f[0] - f[1]) / (f[1] - f[2]) if f[1] != f[2] else math.inf
    if not (np.isfinite(r) and r > 0):
        return math.nan, math.nan

    def g(p):
        return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - r
    lo, hi = 0.05, 8.0
    if g(lo) * g(hi) > 0:
        return math.nan, math.nan
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    f0 = f[2] - (f[1] - f[2]) * h[2] ** p / (h[1] ** p - h[2] ** p)
    return float(f0), float(p)
