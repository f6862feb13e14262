"""The Snakemake workflow (Snakefile, workflow/rules/*.smk, config/config.yaml).

* ``snakemake --lint`` is clean;
* the config schema rejects a misspelt key and names it;
* a dry run of the default target (``quick``) plans every study;
* a tiny config (tests/workflow/tiny.yaml) runs end to end in a temporary directory,
  produces its tidy table, and a second invocation has nothing to do;
* the same tiny run goes through a real Slurm via tests/test_slurm.py's driver
  (``test_slurm.py::test_slurm_sweep_matches_local[isph-tiny]``; skipped without Slurm).

Runs in separate working directories (``--directory``) so the repository's results/
stay untouched; the workflow's own config/config.yaml is the base every --configfile is
layered on (workflow/rules/common.smk), and config/ is linked in so that studies with
repository-relative inputs resolve.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
TINY = REPO / "tests" / "workflow" / "tiny.yaml"
TIMEOUT = 300

pytest.importorskip("snakemake")


def smk(args, workdir, timeout=TIMEOUT):
    """Run snakemake on the repository's Snakefile in ``workdir``; (rc, output)."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile"),
           "--directory", str(workdir), "--workflow-profile", "none", *args]
    env = dict(os.environ)
    env.pop("SNAKEMAKE_PROFILE", None)
    p = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout,
                       env=env)
    return p.returncode, p.stdout + p.stderr


@pytest.fixture
def workdir(tmp_path):
    (tmp_path / "config").symlink_to(REPO / "config", target_is_directory=True)
    return tmp_path


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory):
    """``dry_run(*targets)``: (rc, output) of ``snakemake -n -p *targets``, run once per
    target list in this module (a dry run of a suite takes 10–15 s)."""
    cache = {}

    def get(*targets):
        if targets not in cache:
            wd = tmp_path_factory.mktemp("dry")
            (wd / "config").symlink_to(REPO / "config", target_is_directory=True)
            cache[targets] = smk(["-n", "-p", *targets], wd, timeout=240)
        return cache[targets]
    return get


def test_lint_is_clean(tmp_path):
    rc, out = smk(["--lint"], REPO)
    assert rc == 0, out[-3000:]
    assert "Lints for" not in out, out[-3000:]


def test_misspelt_config_key_is_named(workdir):
    cfg = workdir / "bad.yaml"
    cfg.write_text(yaml.safe_dump({"stability": {"quick": {"gird": {"numerics.h_ratio": [2.0]}}}}))
    rc, out = smk(["-n", "--configfile", str(cfg)], workdir, timeout=120)
    assert rc != 0, out[-2000:]
    assert "Error validating config file" in out, out[-2000:]
    assert "'gird' was unexpected" in out, out[-2000:]


def _merged(over):
    def merge(a, b):
        out = dict(a)
        for k, v in b.items():
            out[k] = merge(a[k], v) if isinstance(v, dict) and isinstance(a.get(k), dict) else v
        return out
    return merge(yaml.safe_load((REPO / "config" / "config.yaml").read_text()), over)


@pytest.mark.parametrize("bad, name", [
    ({"studys": ["elliptical"]}, "studys"),
    ({"drop_resolution": {"targte": 0.1}}, "targte"),
    ({"laplace": {"paper": {"cases": [{"numerics.h-ratio": 3.0}]}}}, "numerics.h-ratio"),
    ({"defaults": {"threads": 0}}, "threads"),
    ({"elliptical": {"columns": {"measure": "ellipse.p_centre"}}}, "measure"),
])
def test_schema_rejects_and_names(bad, name):
    """The same schema in process (fast): every mapping rejects unknown keys."""
    import jsonschema
    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
    jsonschema.Draft202012Validator(schema).validate(_merged({}))  # the shipped config is valid
    with pytest.raises(jsonschema.ValidationError) as e:
        jsonschema.Draft202012Validator(schema).validate(_merged(bad))
    assert name in str(e.value.message) or name in str(list(e.value.path)), e.value.message


def test_config_is_valid_and_has_both_suites():
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    studies = [k for k, v in cfg.items() if isinstance(v, dict) and "scene" in v]
    for s in studies:
        assert cfg[s]["quick"] and cfg[s]["paper"], s
        assert (REPO / "config" / "scenes" / f"{cfg[s]['scene']}.yaml").is_file(), s
    # the paper's Fig. 4 sweep
    g = cfg["drop_resolution"]["paper"]["grid"]
    assert g["numerics.h_ratio"] == [1.25, 1.75, 2.25, 2.75, 3.25, 3.75]
    assert g["resolution"] == [40, 80, 160]
    # Fig. 3: sigma (hence s) over at least three decades, two densities
    sig = cfg["sigma_scaling"]["quick"]["grid"]["fluid.sigma"]
    assert max(sig) / min(sig) >= 1e3
    assert len({c["fluid.rho"] for c in cfg["sigma_scaling"]["quick"]["cases"]}) >= 2
    # stability map goes above the Eq. 10 limit
    assert max(cfg["stability"]["quick"]["grid"]["numerics.dt_safety"]) > 1


def test_dry_run_of_default_target(dry_run):
    rc, out = dry_run()
    assert rc == 0, out[-3000:]
    for rule in ("run", "measure", "table", "fig_oscillation", "fig_contact", "table1_rise",
                 "fig_stability", "fig_free_surface", "speed_accuracy", "fig_engine",
                 "fig_laplace"):
        assert f"\n{rule} " in out, f"rule {rule} not planned:\n{out[-3000:]}"
    for path in ("results/figures/quick/fig4_resolution.png",
                 "results/figures/quick/drop3d_convergence.png",
                 "results/figures/quick/drop2d_decay.png",
                 "results/tables/quick/table1_rise.csv",
                 "results/figures/quick/stability_map.png",
                 "results/tables/quick/speed_accuracy.csv"):
        assert path in out, path
    # drop runs set in periods / frames_per_period end on their frame grid, so that the
    # last frame is the last period's (a t_end rounded on its own missed it by a hair)
    import re
    drops = [c for c in out.splitlines() if "oscillating_drop" in c and "isph.cli run" in c]
    assert drops
    for c in drops:
        t_end = float(re.search(r"numerics\.t_end=([0-9.e+-]+)", c).group(1))
        every = float(re.search(r"output\.every=([0-9.e+-]+)", c).group(1))
        assert abs(t_end / every - round(t_end / every)) < 1e-9, c


@pytest.mark.parametrize("suite", ["quick", "paper"])
def test_every_planned_run_config_builds_its_parameters(dry_run, suite):
    """Each `isph run` the suite plans (dry run, printed commands; the quick suite is the
    default target's, whose dry run the test above reads too) loads and derives its
    parameters (isph.setup.derive: strengths, calibrated wetting ratio, time-step limits)
    without error — a calibrated case whose wetting table has no rows for its numerics
    fails here, not hours into the paper suite (session 25 made α a table key and left
    two h/Δx 3.75 rise cases without rows)."""
    import shlex

    from isph import config
    from isph.setup import derive
    rc, out = dry_run() if suite == "quick" else dry_run(suite)
    assert rc == 0, out[-3000:]
    runs = [c for c in out.splitlines() if "isph.cli run " in c]
    assert len(runs) > (50 if suite == "quick" else 150), len(runs)
    bad = []
    for c in runs:
        toks = shlex.split(c.split("isph.cli run ", 1)[1].split(" -o ")[0])
        sets = [toks[i + 1] for i, t in enumerate(toks) if t == "--set"]
        try:
            derive(config.load(toks[0], config.parse_set(sets)))
        except Exception as e:  # noqa: BLE001  (every failure is reported with its run)
            bad.append(f"{toks[0]} {sets}: {e}")
    assert not bad, "\n".join(bad)


def test_tiny_end_to_end(workdir):
    target = "results/tables/quick/elliptical.csv"
    rc, out = smk(["quick", "--cores", "2", "--configfile", str(TINY)], workdir)
    assert rc == 0, out[-4000:]
    df = pd.read_csv(workdir / target)
    assert len(df) == 2
    for col in ("run", "resolution", "numerics.h_ratio", "measured", "reference", "error",
                "wall_s", "steps", "status", "class"):
        assert col in df.columns, col
    assert set(df["status"]) == {"ok"}
    assert (df["wall_s"] > 0).all() and (df["steps"] > 0).all()
    assert (workdir / "results/figures/quick/engine.png").stat().st_size > 10_000
    summary = pd.read_csv(workdir / "results/tables/quick/speed_accuracy.csv")
    assert list(summary["study"]) == ["elliptical"]
    # a second invocation has nothing to do
    rc, out = smk(["quick", "-n", "--configfile", str(TINY)], workdir)
    assert rc == 0 and "Nothing to be done" in out, out[-2000:]


# ------------------------------------------------------------ isph.aggregate (unit)
def test_pareto_front_and_cheapest():
    from isph.aggregate import cheapest_meeting, pareto_front
    cost = [1.0, 2.0, 3.0, 4.0, float("nan")]
    err = [0.5, 0.1, 0.2, 0.05, 0.01]
    assert list(pareto_front(cost, err)) == [True, True, False, True, False]
    df = pd.DataFrame({"run": list("abcde"), "wall_s": cost, "abs_error": err,
                       "status": ["ok", "ok", "ok", "unstable", "ok"]})
    assert cheapest_meeting(df, 0.15)["run"] == "b"
    assert cheapest_meeting(df, 0.06) is None  # d is unstable, e has no wall time
    assert cheapest_meeting(df, None) is None


def test_classify():
    from isph.aggregate import classify
    assert classify("failed") == "failed"
    assert classify("unstable", False) == "unstable"
    assert classify("ok", True) == "over-damped"
    assert classify("ok", False, error=0.4, tolerance=0.25) == "over-damped"
    assert classify("ok", False, error=0.1, tolerance=0.25) == "stable"
    assert classify("ok", None) == "stable"


def test_tidy_table_row_per_run():
    from isph.aggregate import tidy_table
    runs = {"hr=2": {"axes": {"numerics.h_ratio": 2.0}, "derived": {"resolution": 20},
                     "set": {"numerics.h_ratio": 2.0, "numerics.dx": 0.1, "fluid.sigma": 1.0}},
            "hr=3": {"axes": {"numerics.h_ratio": 3.0}, "derived": {"resolution": 20},
                     "set": {"numerics.h_ratio": 3.0, "numerics.dx": 0.1, "fluid.sigma": 1.0}}}
    status = {"status": "ok", "message": "", "steps": 10}
    records = {"hr=2": {"status": status, "oscillation": {"period": 2.2, "period_error": 0.1,
                                                          "sigma_measured": 0.8,
                                                          "overdamped": False}},
               "hr=3": {"status": {**status, "status": "unstable"},
                        "oscillation": {"error": "ValueError: no period"}}}
    bench = {"hr=2": {"wall_s": 3.0, "cpu_s": 2.5, "max_rss_mb": 100.0}}
    df = tidy_table("s", "quick", runs, records, bench,
                    columns={"measured": "oscillation.sigma_measured",
                             "reference": "fluid.sigma", "error": "oscillation.period_error"})
    assert list(df["run"]) == ["hr=2", "hr=3"]
    r0, r1 = df.iloc[0], df.iloc[1]
    assert (r0["measured"], r0["reference"], r0["error"], r0["wall_s"]) == (0.8, 1.0, 0.1, 3.0)
    assert r0["class"] == "stable" and r1["class"] == "unstable"
    assert r0["resolution"] == 20 and r0["oscillation.period"] == 2.2
    assert pd.isna(r1["measured"]) and pd.isna(r1["wall_s"])


def test_bench_names_an_unknown_case(capsys):
    from isph import bench
    with pytest.raises(SystemExit):
        bench.main(["--parts", "scaling", "--cases", "drop3d,drop4d", "--out-dir", "unused"])
    assert "drop4d" in capsys.readouterr().err


def test_benchmark_case_lists_are_checked():
    """isph.bench.parse_cases (benchmarks/reorder.py, neighbour_skin.py): case:N with
    the script's default N, 'none', and errors naming a bad case or N."""
    from isph import bench
    assert bench.parse_cases("drop3d:500,drop2d", {"drop2d": 7}) == [("drop3d", 500),
                                                                    ("drop2d", 7)]
    assert bench.parse_cases("none", {}) == []
    for bad, word in (("drop4d", "drop4d"), ("drop2d:x", "integer"), ("drop2d:0", ">= 1")):
        with pytest.raises(ValueError, match=word):
            bench.parse_cases(bad, {"drop2d": 7})


def test_dry_run_of_bench_all_plans_every_benchmark(workdir):
    """``snakemake bench_all``: the one command behind results/bench/README.md plans the
    bench target, each benchmark script of BENCH_SCRIPTS and the PySPH comparison, which
    installs PySPH outside the repository where bench.pysph_python is not given."""
    rc, out = smk(["bench_all", "-n", "-p"], workdir, timeout=180)
    assert rc == 0, out[-3000:]
    for rule in ("bench_core", "bench_core_t1", "bench_script", "bench_pysph", "bench_ppe_tol"):
        assert f"\n{rule}" in out, f"rule {rule} not planned:\n{out[-3000:]}"
    for name in ("fused_pass", "ppe_float32", "ppe_warm_start", "ppe_preconditioners",
                 "ppe_deflation"):
        assert f"results/bench/{name}.csv" in out, name
        assert f"benchmarks/{name}.py" in out, name
    assert "--pysph-venv '~/.cache/isph/pysph-1.0b2'" in out, out[-3000:]
    assert "--parts core --out-dir results/bench/t1 --threads 1" in out, out[-3000:]
