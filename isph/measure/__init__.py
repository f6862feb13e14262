"""Metrics computed from run files: ``isph measure METRIC FILE``.

Each metric is a function ``f(path) -> dict`` of plain numbers/lists (JSON-able),
registered in :data:`METRICS`.  The array-level functions live in the submodules.
"""
from . import capillary as _capillary
from . import bridge as _bridge
from . import core as _core
from . import crown as _crown
from . import packing as _packing
from . import projection as _projection

METRICS = {
    "bridge": _bridge.measure_bridge,
    "contact_angle": _capillary.measure_contact_angle,
    "fluctuation": _capillary.measure_fluctuation,
    "laplace": _capillary.measure_laplace,
    "oscillation": _capillary.measure_oscillation,
    "plug": _capillary.measure_plug,
    "rise": _capillary.measure_rise,
    "crown": _crown.measure_crown,
    "ellipse": _core.measure_ellipse,
    "hydrostatic": _core.measure_hydrostatic,
    "packing": _packing.measure_packing,
    "projection": _projection.measure_projection,
    "rest": _core.measure_rest,
    "status": _core.measure_status,
}


def register(name, fn):
    METRICS[name] = fn
