"""The `bridge:` config section of the workflow (workflow/rules/bridge.smk): defaults,
validation (unknown keys are rejected) and the helpers of its rules.

A *search* finds the critical approach velocity v_c by parallel k-section: round 0 runs
the two bracket ends (``verify: true``) or k points inside the bracket (``verify:
false``, the ends are then assumed: lo agglomerates, hi ruptures); every later round
runs k velocities evenly inside the current bracket [lo, hi] (lo the fastest
agglomeration, hi the slowest rupture above it: v_c is the upper edge of the
agglomeration region, isph.measure.bridge.bracket_of); a search ends when hi − lo < tolerance
or after max_rounds rounds.  Without a rupture (agglomeration) yet, a round goes up
(down) by factors of 2.
"""
import copy
import json
import math
import shlex

from snakemake.exceptions import WorkflowError

SEARCH_DEFAULTS = {
    "dx": 1.5e-6,             # m, particle spacing of every run of the search
    "bracket": [0.1, 0.5],    # m/s, initial [lo, hi]
    "v_min": 0.1,             # m/s, never below (slow runs are the costly ones)
    "v_max": 10.0,            # m/s, never above
    "k": 2,                   # velocities per round (run in parallel)
    "tolerance": 0.05,        # m/s, stop when hi - lo < tolerance
    "max_rounds": 8,          # rounds at most (round 0 included)
    "verify": True,           # round 0 runs the bracket ends
    "set": {},                # engine overrides (isph run --set) for this search
    "showcase": [],           # extra velocities run for the figures (Figs. 15-17)
    "threads": 1,             # numba threads per run (= the job's cores)
    "mem_mb": 2000,           # Slurm --mem per run
    "runtime": 60,            # minutes, Slurm -t per run
}
DEFAULTS = {
    "scene_file": "config/scenes/liquid_bridge.yaml",
    "set": {"output.every": 2.0e-6},     # engine overrides for every run of every search
    "keep_runs": False,       # keep the run files (.h5) of search runs (else temp())
    # numerics.t_end = initial.settle_time + base + distance / v  (runs stop at the outcome)
    "t_end": {"base": 2.0e-5, "distance": 8.0e-5},
    "references": {"paper": 1.1, "kan2015": 2.6, "ennis_paper": 0.16},
    "searches": {
        # the `bridge` target: <= 30 min on 2 cores at dx = 1.5 um
        "search": {"showcase": [5.0]},
        # the `bridge_quick` target (quick suite): dx = 2 um, two rounds, bracket ends
        # assumed (at 2.5 um the 30-particle drops fall apart while settling)
        "quick": {"dx": 2.0e-6, "bracket": [0.1, 0.5], "max_rounds": 2, "verify": False,
                  "v_min": 0.05,
                  "tolerance": 0.05, "runtime": 20},
        # resolution study (bridge_convergence / bridge_paper)
        "dx1.0": {"dx": 1.0e-6, "runtime": 600, "mem_mb": 4000},
        "dx0.75": {"dx": 0.75e-6, "showcase": [5.0], "runtime": 1440, "mem_mb": 8000},
    },
    # Richardson extrapolation of v_c over these searches (3 resolutions)
    "convergence": {"searches": ["search", "dx1.0", "dx0.75"], "bench_steps": 10},
    # the wall cap against a full shell: one run each, same outcome expected
    "cap_check": {"dx": 2.0e-6, "velocity": 0.5, "cap_half_angle_deg": [60.0, 70.0, 180.0]},
}
NESTED = ("t_end", "references", "convergence", "cap_check")
RUN = "results/bridge/{search}/runs/v{v}"
FIGURES = ("search", "fig15", "fig16", "fig17")


def vname(v):
    """Velocity in a file name: 4 decimals (the searches round their velocities to it)."""
    return f"{float(v):.4f}"


class BridgeConfig:
    """Merged, validated `bridge:` section (``user``: the section from the config)."""

    def __init__(self, user, checkpoints=None):
        self.checkpoints = checkpoints      # Snakemake's, for the round walk below
        user = user or {}
        if not isinstance(user, dict):
            raise WorkflowError("config bridge: must be a mapping")
        unknown = set(user) - set(DEFAULTS)
        if unknown:
            raise WorkflowError(f"config bridge: unknown key(s) {sorted(unknown)}; "
                                f"known: {sorted(DEFAULTS)}")
        cfg = copy.deepcopy(DEFAULTS)
        for k, v in user.items():
            if k in NESTED:
                bad = set(v) - set(DEFAULTS[k])
                if bad:
                    raise WorkflowError(f"config bridge.{k}: unknown key(s) {sorted(bad)}")
                cfg[k].update(v)
            elif k == "searches":
                for name, s in v.items():
                    cfg["searches"][name] = {**cfg["searches"].get(name, {}), **s}
            else:
                cfg[k] = v
        for name, s in cfg["searches"].items():
            bad = set(s) - set(SEARCH_DEFAULTS)
            if bad:
                raise WorkflowError(f"config bridge.searches.{name}: unknown key(s) "
                                    f"{sorted(bad)}; known: {sorted(SEARCH_DEFAULTS)}")
            full = {**copy.deepcopy(SEARCH_DEFAULTS), **s}
            lo, hi = full["bracket"]
            if not (0 < lo < hi) or int(full["k"]) < 1 or full["tolerance"] <= 0:
                raise WorkflowError(f"config bridge.searches.{name}: need 0 < bracket[0] < "
                                    "bracket[1], k >= 1, tolerance > 0")
            if int(full["max_rounds"]) < 1:
                raise WorkflowError(f"config bridge.searches.{name}: max_rounds >= 1")
            cfg["searches"][name] = full
        if len(cfg["convergence"]["searches"]) < 3:
            raise WorkflowError("config bridge.convergence.searches: need at least three "
                                "searches (Richardson uses the three finest)")
        for name in cfg["convergence"]["searches"]:
            if name not in cfg["searches"]:
                raise WorkflowError(f"config bridge.convergence: no search {name!r}")
        self.cfg = cfg
        self.searches = cfg["searches"]
        self.search_regex = "|".join(sorted(self.searches, key=len, reverse=True))

    def __getitem__(self, key):
        return self.cfg[key]

    def search(self, name):
        if name not in self.searches:
            raise WorkflowError(f"bridge: no search {name!r}; known: {sorted(self.searches)}")
        return self.searches[name]

    # ---------------------------------------------------------------- runs
    def engine_sets(self, search, v):
        """Engine overrides of one run (dict)."""
        s = self.search(search)
        from isph import config as _config
        base = _config.load(self.cfg["scene_file"]).values
        sets = {**self.cfg["set"], **s["set"], "numerics.dx": float(s["dx"]),
                "initial.approach_velocity": float(v)}
        settle = float(sets.get("initial.settle_time", base["initial.settle_time"]))
        te = self.cfg["t_end"]
        if "numerics.t_end" not in {**self.cfg["set"], **s["set"]}:
            t_end = settle + te["base"] + te["distance"] / max(float(v), 1e-3)
            sets["numerics.t_end"] = float(f"{t_end:.4g}")
        return sets

    def set_args(self, wc):
        sets = self.engine_sets(wc.search, wc.v)
        return " ".join("--set " + shlex.quote(f"{k}={_yaml(v)}") for k, v in sorted(sets.items()))

    def resource(self, key):
        return lambda wc: self.search(wc.search)[key]

    def round0(self, search):
        s = self.search(search)
        lo, hi = s["bracket"]
        if s["verify"]:
            return [round(lo, 4), round(hi, 4)]
        k = int(s["k"])
        return [round(lo + (hi - lo) * i / (k + 1), 4) for i in range(1, k + 1)]


    # ---------------------------------------------------------------- rounds
    def round_velocities(self, search, r):
        """Velocities run in round r: round 0 from the config, later ones from the
        checkpoint of the round before."""
        r = int(r)
        if r == 0:
            return self.round0(search)
        prev = self.checkpoints.bridge_round.get(search=search, r=str(r - 1)).output.json
        with open(prev) as fh:
            return json.load(fh)["next"]

    def round_inputs(self, wc):
        """Input function of the round checkpoint: its runs and the round before."""
        runs = [f"{RUN.format(search=wc.search, v=vname(v))}.bridge.json"
                for v in self.round_velocities(wc.search, wc.r)]
        prev = [] if int(wc.r) == 0 else [f"results/bridge/{wc.search}/round{int(wc.r) - 1}.json"]
        return {"runs": runs, "prev": prev}

    def rounds(self, search):
        """Every round's checkpoint output up to the final one (walks the checkpoints)."""
        out, r = [], 0
        while True:
            f = self.checkpoints.bridge_round.get(search=search, r=str(r)).output.json
            out.append(f)
            with open(f) as fh:
                if json.load(fh)["final"]:
                    return out
            r += 1

    def all_runs(self, wc):
        """Run measurements of every round plus the showcase velocities."""
        vs = []
        for f in self.rounds(wc.search):
            with open(f) as fh:
                vs += json.load(fh)["velocities"]
        vs += self.search(wc.search)["showcase"]
        names = sorted({vname(v) for v in vs}, key=float)
        return [f"{RUN.format(search=wc.search, v=v)}.bridge.json" for v in names]

    def outputs(self, search):
        """Tables and figures of a search (its target)."""
        return ([f"results/bridge/{search}/{t}.csv" for t in ("runs", "rounds", "bracket")]
                + [f"results/figures/bridge_{search}_{f}.{ext}" for f in FIGURES
                   for ext in ("png", "pdf")])

    def figures(self):
        return [f"results/figures/bridge_{{search}}_{f}.{ext}" for f in FIGURES
                for ext in ("png", "pdf")]

    def search_param(self):
        return lambda wc: self.search(wc.search)

    def table_sets(self, wc):
        s = self.search(wc.search)
        return {**self.cfg["set"], **s["set"], "numerics.dx": s["dx"]}


def _yaml(v):
    """A value as YAML that `isph run --set` reads back exactly (exponent floats get a
    mantissa dot: YAML 1.1 reads 1e-05 as a string)."""
    if isinstance(v, float):
        r = repr(v)
        if "e" in r and "." not in r.split("e")[0]:
            r = r.replace("e", ".0e", 1)
        return r
    return json.dumps(v)


def finite(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)
