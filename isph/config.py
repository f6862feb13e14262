"""Configuration: every key defined once, with its unit and meaning.

A scene file (YAML, loaded with ``yaml.safe_load`` only) overrides the defaults it
needs; ``--set key=value`` overrides on the command line.  Unknown keys, wrong types,
non-finite numbers and out-of-range values raise :class:`ConfigError` naming the key.
Scene-specific keys live under ``geometry.*`` and ``initial.*`` and are declared by the
scene module (``PARAMS``).  Derived quantities (mass, h, κ, force strengths, Δt
limits) are computed once, in :func:`isph.setup.derive`, never per scene.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import Any

import re

import yaml


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``2e-6`` / ``1E5`` as floats (YAML 1.2 style; PyYAML's
    YAML 1.1 rule needs a dot, ``2.0e-6``, and would hand the engine the string '2e-6')."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)
                |[-+]?\.[0-9_]+(?:[eE][-+][0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def yaml_load(text_or_stream):
    """``yaml.load`` with :class:`_Loader` (safe; numbers like 2e-6 are floats)."""
    return yaml.load(text_or_stream, Loader=_Loader)


class ConfigError(ValueError):
    """Bad configuration: the message names the offending key."""


@dataclass(frozen=True)
class Param:
    default: Any
    kind: str  # float | int | str | bool | vec | choice | floats
    unit: str
    doc: str
    lo: float | None = None  # inclusive lower bound
    hi: float | None = None  # inclusive upper bound
    lo_open: bool = False  # exclude lo
    hi_open: bool = False  # exclude hi
    choices: tuple = ()
    nullable: bool = False


CORE: dict[str, Param] = {
    "scene": Param(None, "str", "-", "scene builder (see `isph scenes`)"),
    "dim": Param(2, "choice", "-", "spatial dimension", choices=(2, 3)),
    # numerics
    "numerics.dx": Param(None, "float", "m", "initial particle spacing Δx", lo=0, lo_open=True),
    "numerics.h_ratio": Param(3.0, "float", "-", "smoothing resolution h/Δx (paper: 1.25–3.75); "
                              "kernel support is 2h", lo=1.0, hi=6.0),
    "numerics.t_end": Param(None, "float", "s", "simulated end time", lo=0, lo_open=True),
    "numerics.dt_safety": Param(1.0, "float", "-", "multiplies every Δt limit of Eq. 10 "
                                "(>1 exceeds the paper's limit; used by stability maps)",
                                lo=0, lo_open=True, hi=100),
    "numerics.dt_max": Param(None, "float", "s", "upper bound on Δt (default: output.every)",
                             lo=0, lo_open=True, nullable=True),
    "numerics.dt_min_ratio": Param(1e-4, "float", "-", "Δt below this × the first Δt counts as "
                                   "collapsed (run ends `unstable`)", lo=0, lo_open=True, hi=1),
    "numerics.free_surface": Param("nair_tomar", "choice", "-",
                                   "free-surface pressure model: nair_tomar (Eqs. 6–7, κ), "
                                   "heuristic (p = p_o on particles whose kernel sum is below "
                                   "numerics.heuristic_threshold), none (closed/periodic domain)",
                                   choices=("nair_tomar", "heuristic", "none")),
    "numerics.heuristic_threshold": Param(0.9, "float", "-", "heuristic model: kernel-sum fraction "
                                          "below which a particle is a free-surface particle",
                                          lo=0, lo_open=True, hi=1, hi_open=True),
    "numerics.p_ambient": Param(0.0, "float", "Pa", "ambient (Dirichlet) pressure p_o"),
    "numerics.eps_factor": Param(0.01, "float", "-", "ε = eps_factor·h in r²+ε² (paper: 0.01)",
                                 lo=0, lo_open=True, hi=0.5),
    "numerics.ppe_tol": Param(1e-8, "float", "-", "PPE relative residual ‖b−Ap‖/‖b‖",
                              lo=0, lo_open=True, hi=1e-2),
    "numerics.ppe_maxiter": Param(5000, "int", "-", "PPE iteration limit (exceeded → run fails)",
                                  lo=1),
    "numerics.solver": Param("cg", "choice", "-", "PPE solver: cg (numba, parallel Jacobi-PCG), "
                             "scipy-cg, scipy-bicgstab (optionally preconditioned by AMG)",
                             choices=("cg", "scipy-cg", "scipy-bicgstab", "scipy-minres")),
    "numerics.pressure_gradient": Param("symmetric", "choice", "-",
                                        "pressure force: symmetric (paper Eq. 3, "
                                        "(p_a + p_b)∇W) or renormalised ((p_a L_a + p_b L_b)∇W, "
                                        "L = M⁻¹ the kernel-gradient correction; its pair stress "
                                        "is isotropic, so the pressure adds no spurious surface "
                                        "tension — see isph/forces.py)",
                                        choices=("symmetric", "renormalised")),
    "numerics.wall_pressure": Param("mirror", "choice", "-",
                                    "pressure of wall/solid particles: mirror (the liquid's, "
                                    "plus hydrostatic: Neumann ∂p/∂n = ρ(g − a_w)·n) or deficit "
                                    "(also carries the pairwise force's wetting deficit "
                                    "s_ls − s_ll, so liquid rests at the lattice spacing from "
                                    "the wall instead of ≈ 2Δx at 90°; faded out at free "
                                    "surfaces; experimental: the capillary rise at Δx 0.0625 mm "
                                    "still goes unstable — see isph/pressure.py)",
                                    choices=("mirror", "deficit")),
    "numerics.kappa_clip": Param(True, "bool", "-", "Nair–Tomar model: drop the p_o coupling of "
                                 "particles whose kernel is overfull (κ − Σc > 0), which keeps the "
                                 "PPE matrix diagonally dominant; false = paper's Eq. 6 as printed"),
    "numerics.density_relaxation": Param(0.0, "float", "-", "α of the one-sided "
                                          "density-invariant PPE source α (φ − 1)_+/Δt² "
                                          "(φ the kernel fill): pushes out a fraction α of "
                                          "an overfull kernel's excess per step; 0 = the "
                                          "paper's divergence-free source (isph/pressure.py)",
                                          lo=0.0, hi=1.0),
    "numerics.shifting": Param(0.0, "float", "-", "A of Fickian particle shifting "
                               "(Lind et al. 2012) after each step, δr = −A h² ∇C, tangential "
                               "only at free surfaces, velocity carried by a Taylor step; 0 = "
                               "off, the paper's method (isph/shifting.py)", lo=0.0, hi=2.0),
    "numerics.neighbour_skin": Param(0.0, "float", "h", "Verlet skin of the neighbour "
                                     "list: search to 2h + skin only when a particle has "
                                     "moved skin/2 since the last search, and filter that "
                                     "list to 2h every step (the same pairs: results change "
                                     "only by round-off); 0 = search every step.  Pays where "
                                     "particles move little per step (drops: ~0.01 h); costs "
                                     "a second list in memory (isph/neighbors.py)",
                                     lo=0.0, hi=1.0),
    "numerics.reorder": Param(True, "bool", "-", "sort the fluid particles in memory along a "
                              "Morton curve of cells of edge h after every output frame "
                              "(cache locality; frames are written in id order, results "
                              "change only by round-off; isph/ordering.py)"),
    "numerics.preconditioner": Param("auto", "choice", "-", "PPE preconditioner: auto "
                                     "(default: jacobi until a solve needs more than 25 (2D) / "
                                     "20 (3D) iterations, then deflation for the rest of the "
                                     "run; a jacobi solve that runs out of iterations moves "
                                     "the run to amg where pyamg is present); jacobi; "
                                     "deflation = with solver cg, Jacobi-PCG deflated by "
                                     "aggregates of side 2h (iterations independent of N; "
                                     "isph/deflation.py); amg = with solver cg, an AMG "
                                     "V-cycle (pyamg hierarchy, compiled cycle, kept over 5 "
                                     "solves) of the matrix's nearest-neighbour part, with "
                                     "scipy solvers AMG of the full matrix; none (scipy "
                                     "solvers); auto = jacobi with the scipy solvers",
                                     choices=("auto", "jacobi", "amg", "deflation", "none")),
    "numerics.max_steps": Param(10_000_000, "int", "-", "hard cap on the number of steps", lo=1),
    # materials
    "fluid.rho": Param(1000.0, "float", "kg/m^3", "liquid density ρ", lo=0, lo_open=True),
    "fluid.mu": Param(1e-3, "float", "Pa s", "dynamic viscosity μ (0 = inviscid)", lo=0),
    "fluid.sigma": Param(0.0, "float", "N/m", "surface tension σ (0 = no pairwise force)", lo=0),
    "fluid.sigma_model": Param("kirkwood_buff", "choice", "-",
                               "σ → s_ll: kirkwood_buff = Eqs. 20–21 with the lattice λ (the "
                               "paper); slab = σ divided first by the tabulated surface tension "
                               "factor χ of the relaxed interface (isph/calibration.py)",
                               choices=("kirkwood_buff", "slab")),
    "wall.contact_angle_deg": Param(90.0, "float", "deg", "static contact angle θ on walls "
                                    "and solids (Eq. 24)", lo=0, hi=180, lo_open=True, hi_open=True),
    "wall.wetting_model": Param("eq24", "choice", "-",
                                "θ → s_ls: eq24 = s_ll (1 + cos θ)/2 (the paper); calibrated = "
                                "the strength ratio s_ls/s_ll whose relaxed sessile drop meets "
                                "the wall at θ macroscopically (circle fit), interpolated in "
                                "the table of isph/wetting.py", choices=("eq24", "calibrated")),
    "wall.slip": Param("no_slip", "choice", "-", "viscous condition on wall particles: no_slip "
                       "(Morris viscosity against walls at rest, the paper) or free_slip (no "
                       "viscous term with wall particles)", choices=("no_slip", "free_slip")),
    "wall.adhesion": Param("lattice", "choice", "-", "wall–liquid pair force: lattice (summed "
                           "over the wall particles, the paper); normal (experimental: its "
                           "component along the wall normal only; README: a capillary column "
                           "falls with it); smooth (experimental: its normal part from the wall "
                           "particles, its tangential part from the wall as the continuum of "
                           "its cells, wall.adhesion_points^dim points each: no tangential "
                           "grip from the lattice, the pull of the wall's edges kept; "
                           "isph/forces.py). "
                           "The wetting calibration was measured with lattice",
                           choices=("lattice", "normal", "smooth")),
    "wall.adhesion_points": Param(3, "int", "-", "points per axis of a wall particle's cell "
                                  "for wall.adhesion smooth", lo=2, hi=6),
    "wall.strength_ratio": Param(None, "float", "-", "s_ls/s_ll set directly (overrides "
                                 "wall.contact_angle_deg; used by the wetting calibration)",
                                 lo=0, hi=2.0, lo_open=True, nullable=True),
    "gravity": Param(None, "vec", "m/s^2", "body acceleration vector (length = dim; "
                     "default zero)", nullable=True),
    # initial condition (all scenes)
    "initial.packing": Param("lattice", "choice", "-", "liquid start: lattice (the scene's "
                             "square/cubic lattice) or relaxed (a disordered packing of the "
                             "same particles, isph/packing.py)", choices=("lattice", "relaxed")),
    "initial.seed": Param(0, "int", "-", "random seed of initial.packing relaxed", lo=0),
    # output
    "output.every": Param(None, "float", "s", "simulated time between frames (t_end off "
                          "the grid: also a last frame at t_end)", lo=0, lo_open=True),
    "output.progress": Param(True, "bool", "-", "progress line on stderr"),
}

SECTIONS_FOR_SCENES = ("geometry", "initial")


def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise ConfigError(f"config key {prefix}{k!r} is not a string")
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            if not v:
                raise ConfigError(f"config section '{key}' is empty")
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _unflatten(flat):
    out: dict = {}
    for key, v in flat.items():
        parts = key.split(".")
        cur = out
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
        cur[parts[-1]] = v
    return out


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_value(key, p: Param, v):
    """Return the validated (and converted) value or raise ConfigError naming key."""
    if v is None:
        if p.nullable or p.default is None and p.kind in ("vec",):
            return None
        raise ConfigError(f"config key '{key}' is required ({p.doc}) [{p.unit}]")
    if p.kind == "float":
        if not _is_num(v):
            raise ConfigError(f"config key '{key}' must be a number [{p.unit}], got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise ConfigError(f"config key '{key}' must be finite, got {v!r}")
        _range(key, p, v)
        return v
    if p.kind == "int":
        if not (isinstance(v, int) and not isinstance(v, bool)):
            if _is_num(v) and math.isfinite(v) and float(v).is_integer():
                v = int(v)
            else:
                raise ConfigError(f"config key '{key}' must be an integer, got {v!r}")
        _range(key, p, v)
        return int(v)
    if p.kind == "bool":
        if not isinstance(v, bool):
            raise ConfigError(f"config key '{key}' must be true or false, got {v!r}")
        return v
    if p.kind == "str":
        if not isinstance(v, str) or not v:
            raise ConfigError(f"config key '{key}' must be a non-empty string, got {v!r}")
        return v
    if p.kind == "choice":
        if v not in p.choices or isinstance(v, bool):
            raise ConfigError(f"config key '{key}' must be one of {list(p.choices)}, got {v!r}")
        return v
    if p.kind in ("vec", "floats"):
        if not isinstance(v, (list, tuple)) or not all(_is_num(e) for e in v):
            raise ConfigError(f"config key '{key}' must be a list of numbers [{p.unit}], got {v!r}")
        v = [float(e) for e in v]
        if not all(math.isfinite(e) for e in v):
            raise ConfigError(f"config key '{key}' must contain finite numbers, got {v!r}")
        for e in v:
            _range(key, p, e)
        return v
    raise AssertionError(p.kind)


def _range(key, p, v):
    if p.lo is not None and (v < p.lo or (p.lo_open and v == p.lo)):
        op = ">" if p.lo_open else ">="
        raise ConfigError(f"config key '{key}' must be {op} {p.lo} [{p.unit}], got {v!r}")
    if p.hi is not None and (v > p.hi or (p.hi_open and v == p.hi)):
        op = "<" if p.hi_open else "<="
        raise ConfigError(f"config key '{key}' must be {op} {p.hi} [{p.unit}], got {v!r}")


def parse_set(items):
    """Parse ``KEY=VALUE`` strings (VALUE read as YAML) into a flat dict."""
    out = {}
    for it in items or ():
        if "=" not in it:
            raise ConfigError(f"--set expects KEY=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        k = k.strip()
        if not k:
            raise ConfigError(f"--set expects KEY=VALUE, got {it!r}")
        try:
            out[k] = yaml_load(v) if v.strip() else None
        except yaml.YAMLError as e:
            raise ConfigError(f"--set {k}: cannot parse value {v!r}: {e}") from None
    return out


@dataclass
class Config:
    """A resolved, validated configuration (flat dotted keys → values)."""

    values: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.values[key]

    def get(self, key, default=None):
        return self.values.get(key, default)

    def nested(self):
        return _unflatten(self.values)

    def to_yaml(self):
        return yaml.safe_dump(self.nested(), sort_keys=True)

    def digest(self):
        blob = json.dumps(self.values, sort_keys=True, default=str).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def have_pyamg():
    """Whether pyamg (the AMG preconditioner's library) can be imported."""
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return False
    return True


def ppe_option_error(solver, preconditioner, free_surface):
    """Why this PPE solver / preconditioner / free-surface combination cannot run, or
    None.  One rule for config.resolve (which names the key) and isph.pressure.PPE."""
    if preconditioner == "amg" and not have_pyamg():
        return "'amg' needs pyamg (pip install pyamg; a dependency of isph)"
    if solver == "cg" and preconditioner == "none":
        return ("'none' is only available with the scipy solvers (numerics.solver: "
                "scipy-cg, scipy-bicgstab, scipy-minres)")
    if preconditioner == "deflation" and solver != "cg":
        return "'deflation' is only available with numerics.solver: cg"
    if solver == "cg" and preconditioner == "deflation" and free_surface == "none":
        return ("'deflation' needs a free surface (numerics.free_surface: nair_tomar or "
                "heuristic): the pure-Neumann system is singular")
    if solver == "cg" and preconditioner == "amg" and free_surface == "none":
        return ("'amg' with solver cg needs a free surface (numerics.free_surface: "
                "nair_tomar or heuristic): the pure-Neumann system is singular")
    return None


def resolve(raw: dict, overrides: dict | None = None) -> Config:
    """Validate a raw nested dict (from YAML) plus flat overrides into a Config."""
    from .scenes import get_scene

    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError("a scene file must be a mapping of keys to values")
    flat = _flatten(copy.deepcopy(raw))
    for k, v in (overrides or {}).items():
        flat[k] = v
    scene_name = flat.get("scene")
    if not isinstance(scene_name, str):
        raise ConfigError("config key 'scene' is required (a scene name, e.g. elliptical_drop)")
    try:
        scene = get_scene(scene_name)
    except KeyError:
        from .scenes import SCENES
        raise ConfigError(f"config key 'scene': unknown scene {scene_name!r}; "
                          f"known: {sorted(SCENES)}") from None
    params = dict(CORE)
    params.update(scene.PARAMS)
    scene_defaults = getattr(scene, "DEFAULTS", {})
    for k in list(flat):
        if k not in params:
            close = [p for p in params if p.split(".")[-1] == k.split(".")[-1]]
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(f"unknown config key '{k}'{hint}")
    values = {}
    for k, p in params.items():
        if k in flat:
            v = flat[k]
        elif k in scene_defaults:
            v = scene_defaults[k]
        else:
            v = p.default
        values[k] = check_value(k, p, v)
    dim = values["dim"]
    allowed = getattr(scene, "DIMS", (2, 3))
    if dim not in allowed:
        raise ConfigError(f"config key 'dim': scene {scene_name} supports dim in {list(allowed)}")
    g = values["gravity"]
    if g is None:
        values["gravity"] = [0.0] * dim
    elif len(g) != dim:
        raise ConfigError(f"config key 'gravity' must have {dim} components (dim={dim}), got {g}")
    if values["numerics.dt_max"] is None:
        values["numerics.dt_max"] = values["output.every"]
    msg = ppe_option_error(values["numerics.solver"], values["numerics.preconditioner"],
                           values["numerics.free_surface"])
    if msg:
        raise ConfigError(f"config key 'numerics.preconditioner': {msg}")
    if values["wall.strength_ratio"] is not None and values["wall.wetting_model"] != "eq24":
        raise ConfigError("config key 'wall.strength_ratio' sets s_ls/s_ll directly and cannot "
                          "be combined with wall.wetting_model: "
                          f"{values['wall.wetting_model']}")
    if hasattr(scene, "check"):
        scene.check(values)
    return Config(values)


def load(path, overrides: dict | None = None) -> Config:
    """Load a scene YAML (safe loader) and resolve it."""
    try:
        with open(path) as fh:
            raw = yaml_load(fh)
    except FileNotFoundError:
        raise ConfigError(f"scene file not found: {path}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"scene file {path} is not valid YAML: {e}") from None
    return resolve(raw, overrides)


def describe(params: dict[str, Param]) -> str:
    """Human-readable table of keys (for docs and `isph keys`)."""
    lines = []
    for k, p in params.items():
        lines.append(f"{k:32s} [{p.unit}] default={p.default!r}: {p.doc}")
    return "\n".join(lines)
