"""Scene registry.  A scene is one module that declares its keys and builds particles.

Each scene module defines ``NAME``, ``DIMS`` (supported dimensions), ``PARAMS``
(``geometry.*`` and ``initial.*`` keys as :class:`isph.config.Param`), optionally
``DEFAULTS`` (scene defaults for core keys) and ``check(values)``, and
``build(cfg, derived) -> Setup``.
"""
import importlib

SCENES = {
    "elliptical_drop": "isph.scenes.elliptical_drop",
    "hydrostatic_tank": "isph.scenes.hydrostatic_tank",
    "sphere_in_box": "isph.scenes.sphere_in_box",
    "liquid_bridge": "isph.scenes.liquid_bridge",
    "splash_crown": "isph.scenes.splash_crown",
    "oscillating_drop": "isph.scenes.oscillating_drop",
    "static_drop": "isph.scenes.static_drop",
    "sessile_drop": "isph.scenes.sessile_drop",
    "capillary_rise": "isph.scenes.capillary_rise",
    "slot_plug": "isph.scenes.slot_plug",
}


def get_scene(name):
    return importlib.import_module(SCENES[name])


def register(name, module):
    SCENES[name] = module
