# Shared helpers of the isph studies: config base, run tables, paths, targets.
#
# Only functions and constants live here; every rule is in another workflow/rules/*.smk
# (snakemake --lint asks to keep the two apart).
#
# A *generic study* is a config section with a `scene` key (see config/README.md):
# its runs are the points of `<suite>.grid` (a product) times `<suite>.cases` (a list),
# for suite = quick | paper.  workflow/rules/runs.smk runs, measures and tabulates
# them; the study's own .smk adds figures with `add_outputs`.
import copy
import itertools
import json
import shlex
import sys
from functools import lru_cache
from pathlib import Path

import yaml
from snakemake.iocontainers import Wildcards

REPO = Path(workflow.basedir)
PY = sys.executable  # the same interpreter on the submit host and in (Slurm) jobs
SUITES = ("quick", "paper")

# keys of a study / suite / case that set job resources, not engine config
RESOURCE_KEYS = ("threads", "mem_mb", "runtime")

RUN_H5 = "results/runs/{study}/{suite}/{run}.h5"
RUN_JSON = "results/runs/{study}/{suite}/{run}.json"
RUN_LOG = "results/logs/run/{study}/{suite}/{run}.log"
RUN_BENCH = "results/benchmarks/run/{study}/{suite}/{run}.tsv"
TABLE_CSV = "results/tables/{suite}/{study}.csv"
TABLE_MD = "results/tables/{suite}/{study}.md"


# --------------------------------------------------------------------------- config
def _deep_merge(base, over):
    """``over`` layered on ``base``: mappings merge key by key, anything else replaces
    (Snakemake's own rule for --configfile)."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _apply_config_base():
    """Layer the loaded config on the workflow's own config/config.yaml, so that a run
    with --directory elsewhere (tests, Slurm sweeps) and a partial --configfile still
    sees every default."""
    with open(REPO / "config" / "config.yaml") as fh:
        base = yaml.safe_load(fh)
    merged = _deep_merge(base, dict(config))
    config.clear()
    config.update(merged)


_apply_config_base()


# ---------------------------------------------------------------------- run tables
def generic_studies():
    """Names of every config section that is a generic study (has a `scene`)."""
    return sorted(k for k, v in config.items() if isinstance(v, dict) and "scene" in v)


def enabled_studies():
    return [s for s in config["studies"] if s in generic_studies()]


def _fmt(v):
    """A value in a run id: 2.75, 1e-05, true, heuristic, 0,-0.1 (lists)."""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return ",".join(_fmt(x) for x in v)
    return str(v).replace(" ", "")


def _alias(study, key):
    aliases = {**config.get("aliases", {}), **config[study].get("aliases", {})}
    return aliases.get(key, key.split(".")[-1])


@lru_cache(maxsize=None)
def _run_table(study, suite):
    sc = config[study]
    su = sc.get(suite) or {}
    grid = su.get("grid") or {}
    cases = su.get("cases") or [{}]
    points = [dict(zip(grid, vals)) for vals in itertools.product(*grid.values())]
    runs = {}
    for case in cases:
        case = dict(case)
        name = case.pop("name", None)
        for point in points or [{}]:
            axes = {**case, **point}
            sets = {**(sc.get("set") or {}), **(su.get("set") or {})}
            sets.update(axes)
            res = {k: sets.pop(k) for k in RESOURCE_KEYS if k in sets}
            derived = {k: sets[k] for k in ("resolution", "periods", "frames_per_period")
                       if k in sets}
            if "resolution" in sets:
                sets["numerics.dx"] = float(sc["length"]) / float(sets.pop("resolution"))
            if "periods" in sets or "frames_per_period" in sets:
                _in_periods(study, sets)
            named = {} if name else case
            parts = [name] if name else []
            parts += [f"{_alias(study, k)}={_fmt(v)}" for k, v in {**named, **point}.items()
                      if k not in RESOURCE_KEYS]
            rid = "_".join(parts) or "base"
            if rid in runs:
                raise WorkflowError(f"config {study}.{suite}: two runs are both named {rid!r}")
            if name:
                axes["name"] = name
            runs[rid] = {"axes": axes, "derived": derived, "set": sets, "resources": res}
    return runs


# the config keys the Rayleigh period of a drop depends on
PERIOD_KEYS = ("dim", "fluid.rho", "fluid.sigma", "geometry.major", "geometry.minor")


@lru_cache(maxsize=None)
def _period(study, overrides):
    from isph.aggregate import drop_period

    return drop_period(scene_path(study), dict(overrides))


def _in_periods(study, sets):
    """`periods` / `frames_per_period` -> numerics.t_end / output.every, in units of
    the Rayleigh period of the study's drop (isph.aggregate.drop_period)."""
    periods = sets.pop("periods", None)
    fpp = sets.pop("frames_per_period", None)
    T = _period(study, tuple((k, sets[k]) for k in PERIOD_KEYS if k in sets))
    if fpp is not None:
        sets["output.every"] = float(f"{T / fpp:.6g}")
    if periods is not None:
        if fpp is not None and abs(periods * fpp - round(periods * fpp)) < 1e-9:
            # a whole number of frames: t_end on the frame grid exactly (rounded on
            # its own it fell a hair before the last frame, which was then not written,
            # or a hair after it, a sliver of a step)
            sets["numerics.t_end"] = round(periods * fpp) * sets["output.every"]
        else:
            sets["numerics.t_end"] = float(f"{periods * T:.6g}")


def run_table(study, suite):
    """{run id: {"axes": grid/case values, "set": config overrides}} of a study's suite."""
    if study not in config or suite not in SUITES:
        raise WorkflowError(f"no study {study!r} / suite {suite!r} in the config")
    return copy.deepcopy(_run_table(study, suite))


def run_spec(wc):
    table = _run_table(wc.study, wc.suite)
    if wc.run not in table:
        raise WorkflowError(f"run {wc.run!r} is not in config {wc.study}.{wc.suite}; "
                            f"runs: {sorted(table)}")
    return table[wc.run]


def run_paths(study, suite, pattern):
    return [pattern.format(study=study, suite=suite, run=r) for r in _run_table(study, suite)]


def _yaml_value(v):
    """A value as YAML that `isph run --set` reads back exactly: JSON, except floats in
    exponent form get a mantissa dot (YAML 1.1 reads 1e-05 as a string, 1.0e-05 not)."""
    if isinstance(v, float):
        r = repr(v)
        if "e" in r and "." not in r.split("e")[0]:
            r = r.replace("e", ".0e", 1)
        return r
    if isinstance(v, (list, tuple)):
        return f"[{', '.join(_yaml_value(x) for x in v)}]"
    return json.dumps(v)


def set_args(wc):
    """`--set KEY=VALUE` arguments of one run."""
    sets = run_spec(wc)["set"]
    return " ".join(f"--set {shlex.quote(f'{k}={_yaml_value(v)}')}" for k, v in sorted(sets.items()))


def scene_path(study):
    """<scenes_dir>/<scene>.yaml of a study (scenes_dir relative to this workflow)."""
    return REPO / config["scenes_dir"] / f"{config[study]['scene']}.yaml"


def scene_file(wc):
    """Input function: the scene YAML of the job's study, relative if possible."""
    p = scene_path(wc.study)
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def repo_file(rel):
    """A file of this repository as an input path (relative to the working directory if
    it lies below it).  Figures and tables list the library modules that draw / compute
    them (isph/plots.py, isph/aggregate.py) as inputs, so editing those remakes them;
    runs do not depend on the engine's source (use --forcerun run after engine fixes)."""
    p = REPO / rel
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


PLOTS_PY = repo_file("isph/plots.py")
AGGREGATE_PY = repo_file("isph/aggregate.py")


def study_value(study, key):
    """A per-study setting (threads, mem_mb, runtime) or its top-level default."""
    return config[study].get(key, config["defaults"][key])


def run_resource(key):
    """Resource function of the run rule: the run's case, its suite, its study, or the
    top-level default -- in that order."""

    def get(wc):
        spec = run_spec(wc)
        if key in spec["resources"]:
            return spec["resources"][key]
        suite = config[wc.study].get(wc.suite) or {}
        return suite.get(key, study_value(wc.study, key))

    return get


def study_regex():
    return "|".join(generic_studies()) or "no-study"


# ------------------------------------------------------------------------- targets
_OUTPUTS = []  # (studies the outputs need, path patterns with {suite})


def add_outputs(needs, *patterns):
    """Register per-suite outputs (patterns with `{suite}`) of a study .smk; they join
    the `quick` / `paper` targets when every study in `needs` is enabled."""
    _OUTPUTS.append((tuple(needs), patterns))


def _hook_inputs(name):
    """Input files of another study's target rule `name` (e.g. bridge_quick), if any."""
    found = [r for r in workflow.rules if r.name == name]
    if not found:
        return []
    out = []
    for item in found[0].input:
        val = item(Wildcards()) if callable(item) else item
        out += [val] if isinstance(val, str) else list(val)
    return out


def suite_targets(suite):
    """Everything a suite target builds: each enabled study's table (+ figures), the
    speed-vs-accuracy charts and summary, and other studies' `<name>_<suite>` rules."""
    enabled = set(config["studies"])
    out = [TABLE_CSV.format(study=s, suite=suite) for s in enabled_studies()]
    for needs, patterns in _OUTPUTS:
        if set(needs) <= enabled:
            out += [p.format(suite=suite) for p in patterns]
    mine = set(generic_studies())
    for name in config["studies"]:
        if name not in mine:
            out += _hook_inputs(f"{name}_{suite}")
    return list(dict.fromkeys(out))


def study_param(key, default=None):
    """Params function: config[<study>][key] of the job's study wildcard."""
    return lambda wc: config[wc.study].get(key, default)
