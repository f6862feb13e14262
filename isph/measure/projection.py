"""``isph measure projection FILE``: the projection's extreme eigenvalues at a run's
last frame (:func:`isph.stability.projection_extremes`; what they mean:
:mod:`isph.stability`).  An eigenvalue near −1 is a mode the pressure step flips every
step with little decay (an odd–even ringing), one below −1 grows."""
from __future__ import annotations


def simulation_at_last_frame(path):
    """The Simulation a resumed run would continue with, at the last frame of ``path``."""
    from ..config import resolve
    from ..io import read_config, read_last_frame
    from ..run import build, simulation_from_frame
    fr = read_last_frame(path)
    if fr is None:
        raise ValueError(f"{path} holds no complete frame")
    cfg = resolve(read_config(path))
    der, setup = build(cfg)
    return simulation_from_frame(cfg, der, setup, fr)


def measure_projection(path):
    from ..stability import projection_extremes
    sim = simulation_at_last_frame(path)
    return {"t": sim.state.t, "step": sim.state.step, **projection_extremes(sim)}
