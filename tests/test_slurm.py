"""Run a tiny sweep through a real Slurm and check it matches a local run.

Needs a working Slurm on this machine (CI: ``.ci/slurm-up.sh`` starts a
single-node one on localhost) and snakemake-executor-plugin-slurm; otherwise
the test is skipped with the reason.  The same sweep is run twice, in separate
temporary working directories:

* locally:       ``snakemake --cores 2``
* through Slurm: ``snakemake --profile workflow/profiles/slurm --executor slurm``

and then it checks that the jobs really went through ``sbatch`` (job ids in
the output, one plugin log per job under ``.snakemake/slurm_logs``, and
``squeue`` reporting them COMPLETED) and that every result file is
byte-identical between the two runs.

The driver is generic: add a :class:`Sweep` to ``SWEEPS`` (Snakefile, target,
config file) to push another workflow through the same comparison, e.g. the
real pipeline's tiny target.  ``ISPH_SLURM_SNAKEFILE`` / ``ISPH_SLURM_TARGET``
/ ``ISPH_SLURM_CONFIG`` replace the default sweep from the environment.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import importlib.util
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slurm

REPO = Path(__file__).resolve().parents[1]
SLURM_PROFILE = REPO / "workflow" / "profiles" / "slurm"
DEFAULT_WORKFLOW_PROFILE = REPO / "workflow" / "profiles" / "default"

LOCAL_TIMEOUT_S = 180
SLURM_TIMEOUT_S = 420  # both runs together stay below 10 minutes


@dataclasses.dataclass(frozen=True)
class Sweep:
    name: str
    snakefile: Path
    targets: tuple[str, ...]
    configfile: Path | None = None
    # files (relative to the working directory) that must be byte-identical
    compare: tuple[str, ...] = ("results/**/*",)
    ignore: tuple[str, ...] = ("results/logs/**", "results/benchmarks/**")
    # workflow profile layered on top (workflow/Snakefile picks it up implicitly)
    workflow_profile: Path | None = DEFAULT_WORKFLOW_PROFILE
    extra_args: tuple[str, ...] = ()


def _sweeps() -> list[Sweep]:
    env_snakefile = os.environ.get("ISPH_SLURM_SNAKEFILE")
    if env_snakefile:
        cfg = os.environ.get("ISPH_SLURM_CONFIG")
        return [
            Sweep(
                name="env",
                snakefile=Path(env_snakefile).resolve(),
                targets=tuple(os.environ.get("ISPH_SLURM_TARGET", "all").split()),
                configfile=Path(cfg).resolve() if cfg else None,
            )
        ]
    return [
        Sweep(
            name="tiny-sweep",
            snakefile=REPO / "tests" / "slurm" / "Snakefile",
            configfile=REPO / "tests" / "slurm" / "config.yaml",
            targets=("results/sweep.csv",),
        ),
        # the real pipeline (Snakefile, workflow/rules/*.smk): two coarse elliptical-drop
        # runs, their measurements and tidy table (tests/workflow/tiny.yaml).  Compared:
        # the per-run measurements (the tables carry wall times, the run files
        # provenance, which differ between the two runs by design)
        Sweep(
            name="isph-tiny",
            snakefile=REPO / "Snakefile",
            configfile=REPO / "tests" / "workflow" / "tiny.yaml",
            targets=("results/tables/quick/elliptical.csv",),
            compare=("results/runs/**/*.json",),
        ),
    ]


SWEEPS = _sweeps()


# --------------------------------------------------------------------------- skip
def _slurm_unavailable_reason() -> str | None:
    for tool in ("sbatch", "sinfo", "squeue"):
        if shutil.which(tool) is None:
            return f"{tool} not on PATH (start a local Slurm with .ci/slurm-up.sh)"
    if importlib.util.find_spec("snakemake") is None:
        return "snakemake is not installed"
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return "snakemake-executor-plugin-slurm is not installed"
    try:
        out = subprocess.run(
            ["sinfo", "--noheader", "--format=%t"],
            capture_output=True, text=True, timeout=20,
        )
    except subprocess.TimeoutExpired:
        return "sinfo does not respond within 20 s (slurmctld down? run .ci/slurm-up.sh)"
    if out.returncode != 0:
        return f"sinfo failed (rc={out.returncode}): {out.stderr.strip()[:300]}"
    states = {s.strip().rstrip("*~#$@+-") for s in out.stdout.split()}
    if not states & {"idle", "mix", "mixed", "alloc", "allocated"}:
        return f"no usable Slurm node (sinfo states: {sorted(states) or 'none'})"
    return None


# ------------------------------------------------------------------------- driver
def _snakemake(sweep: Sweep, workdir: Path, args: list[str], timeout: float, log: Path):
    """Run snakemake for `sweep` in `workdir`; return (rc, output, seconds)."""
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(sweep.snakefile),
           "--directory", str(workdir)]
    if sweep.configfile is not None:
        cmd += ["--configfile", str(sweep.configfile)]
    cmd += ["--workflow-profile",
            str(sweep.workflow_profile) if sweep.workflow_profile else "none"]
    cmd += [*args, *sweep.extra_args, *sweep.targets]
    env = dict(os.environ)
    env.pop("SNAKEMAKE_PROFILE", None)
    t0 = time.monotonic()
    with open(log, "w") as fh:
        fh.write("$ " + " ".join(cmd) + "\n")
        fh.flush()
        proc = subprocess.Popen(cmd, cwd=workdir, stdout=fh, stderr=subprocess.STDOUT,
                                env=env, start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            # SIGINT lets the slurm executor scancel its jobs before exiting
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            rc = None
    output = log.read_text(errors="replace")
    return rc, output, time.monotonic() - t0


def _files(workdir: Path, sweep: Sweep) -> dict[str, bytes]:
    found = {}
    for pattern in sweep.compare:
        for p in workdir.glob(pattern):
            rel = p.relative_to(workdir).as_posix()
            if p.is_file() and not any(fnmatch.fnmatch(rel, ig) for ig in sweep.ignore):
                found[rel] = p.read_bytes()
    return found


def _tail(text: str, n: int = 80) -> str:
    return "\n".join(text.splitlines()[-n:])


# --------------------------------------------------------------------------- test
@pytest.mark.parametrize("sweep", SWEEPS, ids=[s.name for s in SWEEPS])
def test_slurm_sweep_matches_local(sweep: Sweep, tmp_path: Path, record_property):
    reason = _slurm_unavailable_reason()
    if reason:
        pytest.skip(reason)
    assert (SLURM_PROFILE / "config.yaml").is_file()

    local_dir = tmp_path / "local"
    slurm_dir = tmp_path / "slurm"
    local_dir.mkdir()
    slurm_dir.mkdir()

    rc, out, dt_local = _snakemake(sweep, local_dir, ["--cores", "2"],
                                   LOCAL_TIMEOUT_S, tmp_path / "local.log")
    record_property("local_seconds", round(dt_local, 1))
    assert rc == 0, f"local run failed (rc={rc}):\n{_tail(out)}"

    rc, out, dt_slurm = _snakemake(
        sweep, slurm_dir,
        ["--profile", str(SLURM_PROFILE), "--executor", "slurm",
         # poll sooner than the profile's 20 s so the test stays short
         "--slurm-init-seconds-before-status-checks", "5",
         "--seconds-between-status-checks", "5"],
        SLURM_TIMEOUT_S, tmp_path / "slurm.log",
    )
    record_property("slurm_seconds", round(dt_slurm, 1))
    print(f"[{sweep.name}] local {dt_local:.1f} s, slurm {dt_slurm:.1f} s")
    if rc is None:
        pytest.fail(f"slurm run timed out after {SLURM_TIMEOUT_S} s:\n{_tail(out)}")
    assert rc == 0, f"slurm run failed (rc={rc}):\n{_tail(out)}"

    # --- the jobs really went through sbatch ---------------------------------
    assert "Using profiles " in out and str(SLURM_PROFILE) in out, _tail(out)
    submitted = re.findall(r"submitted with SLURM jobid (\d+)(?: \(log: ([^)]+)\))?", out)
    assert submitted, f"no job was submitted to Slurm:\n{_tail(out)}"
    job_ids = [j for j, _ in submitted]
    done = re.findall(r"(\d+) of (\d+) steps \(100%\) done", out)
    assert done, _tail(out)
    assert len(job_ids) <= int(done[-1][1])
    for job_id, log in submitted:
        # slurm-keep-successful-logs is set in the profile
        logfile = Path(log) if log else None
        if logfile is None:
            hits = list((slurm_dir / ".snakemake" / "slurm_logs").rglob(f"{job_id}.log"))
            logfile = hits[0] if hits else slurm_dir / f"missing-{job_id}.log"
        assert logfile.is_file(), f"no Slurm log for job {job_id}: {logfile}"
        assert slurm_dir in logfile.parents
    sq = subprocess.run(
        ["squeue", "--noheader", "--states=all", "--format=%i|%T",
         "--jobs", ",".join(job_ids)],
        capture_output=True, text=True, timeout=30,
    )
    states = dict(line.split("|", 1) for line in sq.stdout.split() if "|" in line)
    # jobs older than MinJobAge may have left squeue; those still listed must be done
    assert states, f"squeue knows none of {job_ids}: {sq.stdout}{sq.stderr}"
    assert all(s == "COMPLETED" for s in states.values()), states

    # --- same results, byte for byte ----------------------------------------
    local_files = _files(local_dir, sweep)
    slurm_files = _files(slurm_dir, sweep)
    assert local_files, f"local run produced no files matching {sweep.compare}"
    assert sorted(slurm_files) == sorted(local_files)
    differing = [f for f in local_files if local_files[f] != slurm_files[f]]
    assert not differing, f"files differ between local and Slurm run: {differing}"
