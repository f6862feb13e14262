"""``isph measure projection FILE``: the projection's extreme eigenvalues at a run's
last frame (:func:`isph.stability.projection_extremes`; what they mean:
:mod:`isph.stability`).  An eigenvalue near −1 is a mode the pressure step flips every
step with little decay (an odd–even ringing), one below −1 grows."""
from __future__ import annotations


def measure_projection(path):
    from ..run import simulation_from_run
    from ..stability import projection_extremes
    sim = simulation_from_run(path)
    return {"t": sim.state.t, "step": sim.state.step, **projection_extremes(sim)}
