"""Run a scene: build, simulate, write — the API behind ``isph run``."""
from __future__ import annotations


from .integrator import Simulation, State
from .io import RunFile
from .scenes import get_scene
from .setup import derive

EXIT_OK, EXIT_USAGE, EXIT_UNSTABLE, EXIT_FAILED = 0, 2, 3, 4


def build(cfg):
    der = derive(cfg)
    scene = get_scene(cfg["scene"])
    setup = scene.build(cfg, der).ordered()
    if cfg["initial.packing"] == "relaxed":
        from .packing import relax
        setup.info["packing"] = relax(setup, der, seed=cfg["initial.seed"])
    return der, setup


def simulation_from_frame(cfg, der, setup, fr, writer=None):
    """The Simulation a run resumed from the written Frame ``fr`` continues with: its
    state, rigid bodies, first Δt (the collapse guard) and, for ``auto``, the
    preconditioner the run had reached."""
    state = State(t=fr.t, step=fr.step, x=fr.x.copy(), v=fr.v.copy(), a=fr.a.copy(),
                  p=fr.p_raw.copy(), kind=fr.kind.copy(), id=fr.id.copy(), dt=fr.dt,
                  a_star_max=float(fr.extra.get("a_star_max", 0.0)), a_star=fr.a_star.copy())
    sim = Simulation(cfg, der, setup, writer=writer, state=state,
                     bodies_state=fr.bodies or None)
    dt0 = float(fr.extra.get("dt0", 0.0))
    if dt0:
        sim.dt0 = dt0
    sim.ppe.use_amg = bool(fr.extra.get("ppe_amg", 0.0)) and sim.ppe._auto_can_switch()
    sim.ppe.use_deflation = (bool(fr.extra.get("ppe_deflation", 0.0))
                             and sim.ppe.preconditioner == "auto")
    return sim


def simulation_from_run(path, over=None):
    """A Simulation at the last frame of the run file ``path`` (as a resumed run would
    continue), its config with the overrides ``over`` (flat dotted keys), progress bar
    off; for diagnostics and benchmarks that step or analyse a written state."""
    from . import config
    from .io import read_config, read_last_frame
    cfg = config.resolve(read_config(path), dict(over or {}, **{"output.progress": False}))
    der, setup = build(cfg)
    fr = read_last_frame(path)
    if fr is None:
        raise ValueError(f"{path}: no frame to step from")
    return simulation_from_frame(cfg, der, setup, fr)


def run(cfg, out=None, resume=False, progress=True):
    """Run ``cfg`` (a resolved Config).  Returns (status, message, sim)."""
    der, setup = build(cfg)
    writer = RunFile(out, cfg, cfg["scene"], cfg["dim"], resume=resume) if out else None
    fr = writer.last_frame() if resume else None
    if fr is not None:
        writer.truncate_log(fr.step)
    try:
        sim = (Simulation(cfg, der, setup, writer=writer) if fr is None
               else simulation_from_frame(cfg, der, setup, fr, writer=writer))
        status, message = sim.run(progress=progress)
    except BaseException as e:
        if writer is not None:
            writer.finish("failed", f"{type(e).__name__}: {e}")
        raise
    if writer is not None:
        writer.finish(status, message)
    return status, message, sim


def exit_code(status):
    return {"ok": EXIT_OK, "unstable": EXIT_UNSTABLE, "failed": EXIT_FAILED}[status]
