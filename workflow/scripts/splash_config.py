"""The `splash:` config section of the workflow (workflow/rules/splash.smk): defaults,
validation (unknown keys are rejected) and the per-variant helpers of its rules."""
import copy
import json
import shlex

from snakemake.exceptions import WorkflowError

DEFAULTS = {
    "measure": {"base_height": 1.5, "plane_angle": 0.0, "tracked_radii": [0.6, 0.9]},
    "figure_frames": 4,
    "bench_variant": "bench",
    "project_variant": "paper",
    "reference_variant": "preview",
    "variants": {
        # a few minutes: the preview's scene, coarser (film = 3 layers), a 7 mm trough, 1 ms
        "quick": {"scene_file": "config/scenes/splash_crown_preview.yaml",
                  "set": {"numerics.dx": 1.3333e-4, "geometry.trough_width": 7.0e-3,
                          "numerics.t_end": 1.0e-3, "output.every": 1.0e-4},
                  "threads": 1, "mem_mb": 1000, "runtime": 20},
        # one long run: two numba threads (1 -> 2 threads: 2.0x per step at N = 1e4, 3D)
        "preview": {"scene_file": "config/scenes/splash_crown_preview.yaml", "set": {},
                    "threads": 2, "mem_mb": 2000, "runtime": 180},
        # paper resolution; mem_mb / runtime from results/splash/paper_projection.md
        # (measured projection: 6.5-16 GiB; 1-3 h on 32 dedicated cores, 24 h on one)
        "paper": {"scene_file": "config/scenes/splash_crown.yaml", "set": {},
                  "threads": 32, "mem_mb": 24000, "runtime": 720},
        # the paper's dx and h/dx on a 4 mm trough, about 5 steps: cost per particle-step
        "bench": {"scene_file": "config/scenes/splash_crown.yaml",
                  "set": {"geometry.trough_width": 4.0e-3, "numerics.t_end": 2.0e-5,
                          "output.every": 2.0e-5},
                  "threads": 1, "mem_mb": 4000, "runtime": 60},
    },
}
VARIANT_KEYS = ("scene_file", "set", "threads", "mem_mb", "runtime")
FIGURES = ("snapshots", "profiles", "evolution", "trajectories")


def yaml_value(v):
    """JSON text of v that YAML 1.1 (PyYAML, the engine's --set parser) reads back as the
    same value: json.dumps(2e-05) == "2e-05" is a *string* to PyYAML (its float pattern
    needs a dot), so the mantissa gets one ("2.0e-05")."""
    if isinstance(v, float):
        t = repr(v)
        if "e" in t and "." not in t.split("e")[0]:
            t = t.replace("e", ".0e", 1)
        return t
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(yaml_value(e) for e in v) + "]"
    return json.dumps(v)


class SplashConfig:
    """Merged, validated `splash:` section (``user``: the section from the config)."""

    def __init__(self, user):
        user = user or {}
        if not isinstance(user, dict):
            raise WorkflowError("config splash: must be a mapping")
        unknown = set(user) - set(DEFAULTS)
        if unknown:
            raise WorkflowError(f"config splash: unknown key(s) {sorted(unknown)}; "
                                f"known: {sorted(DEFAULTS)}")
        cfg = copy.deepcopy(DEFAULTS)
        for k, v in user.items():
            if k == "measure":
                bad = set(v) - set(DEFAULTS["measure"])
                if bad:
                    raise WorkflowError(f"config splash.measure: unknown key(s) {sorted(bad)}")
                cfg["measure"].update(v)
            elif k == "variants":
                for name, var in v.items():
                    bad = set(var) - set(VARIANT_KEYS)
                    if bad:
                        raise WorkflowError(f"config splash.variants.{name}: unknown key(s) "
                                            f"{sorted(bad)}; known: {list(VARIANT_KEYS)}")
                    base = cfg["variants"].get(name, {"set": {}, "threads": 1,
                                                       "mem_mb": 2000, "runtime": 60})
                    cfg["variants"][name] = {**base, **var}
                    if "scene_file" not in cfg["variants"][name]:
                        raise WorkflowError(f"config splash.variants.{name}: needs scene_file")
            else:
                cfg[k] = v
        for k in ("bench_variant", "project_variant", "reference_variant"):
            if cfg[k] not in cfg["variants"]:
                raise WorkflowError(f"config splash.{k}: no variant {cfg[k]!r}")
        self.cfg = cfg
        self.measure = cfg["measure"]
        self.variants = cfg["variants"]
        self.variant_regex = "|".join(self.variants)

    def __getitem__(self, key):
        return self.cfg[key]

    def variant(self, wc):
        if wc.variant not in self.variants:
            raise WorkflowError(f"splash: no variant {wc.variant!r}; known: "
                                f"{sorted(self.variants)}")
        return self.variants[wc.variant]

    def scene(self, wc):
        return self.variant(wc)["scene_file"]

    def sets(self, wc):
        """`--set KEY=VALUE` arguments (VALUE as JSON, which is YAML)."""
        return " ".join("--set " + shlex.quote(f"{k}={yaml_value(v)}")
                        for k, v in sorted(self.variant(wc)["set"].items()))

    def resource(self, key, half=False):
        if half:
            return lambda wc: max(1000, self.variant(wc)[key] // 2)
        return lambda wc: self.variant(wc)[key]

    def outputs(self, variant):
        """Figures and table of a variant."""
        return [f"results/figures/splash_{variant}_{f}.png" for f in FIGURES] + [
            f"results/splash/{variant}/table.{ext}" for ext in ("csv", "md")]

    def run_file(self, role, name):
        """results/splash/<variant of role>/<name> (role: bench | reference | project)."""
        return f"results/splash/{self.cfg[role + '_variant']}/{name}"
