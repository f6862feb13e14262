# Core benchmark (issues 2 and 7): seconds per step by phase against a bare pair-loop
# ceiling, scaling in N, memory per particle, 1 -> 2 thread speed-up, the speed-up over
# the engine before the kernel rewrite, and (optional) a side-by-side with PySPH.
# Self-contained: its config defaults, rules and scripts are here and in isph/bench.py,
# benchmarks/baseline_compare.py, benchmarks/amg_vcycle.py, benchmarks/pysph_compare.py.
#
#   snakemake --cores 2 bench          core cases + scaling (2D and 3D to 1e6; 3D 1e6 ≈ 8 GiB) +
#                                      threads + baseline: about an hour on 2 cores
#   snakemake --cores 2 bench_quick    small sizes, a few minutes
#   snakemake --cores 2 bench_pysph    elliptical drop vs PySPH (installs PySPH into
#                                      bench.pysph_venv, outside the repo, where missing)
#   snakemake --cores 2 bench_all      bench, bench_pysph and the benchmark scripts of
#                                      BENCH_SCRIPTS below in one command (not: the
#                                      comparisons read from rise run files)
#
# Outputs:
#   results/bench/{core,scaling,scaling_fit,threads}.csv, results/bench/bench.png
#   results/bench/baseline.csv          old vs new engine, interleaved in one process
#   results/bench/amg_vcycle.csv        AMG preconditioner: compiled cycle, kept hierarchy
#   results/bench/reorder.csv           particle order in memory: lattice, shuffled, sorted
#   results/bench/neighbour_skin.csv    Verlet skin of the neighbour list on the drops
#   results/bench/pysph.csv, pysph.png  semi-axis error vs wall time, particle-steps/s
#   results/bench/{fused_pass,ppe_float32,ppe_warm_start,ppe_preconditioners,ppe_deflation}.csv
#                                       (bench_all)
#   (bench_quick: the same under results/bench/quick/)
#
# Config: an optional `bench:` section of config/config.yaml.  Every key is optional;
# defaults are WORKFLOW_DEFAULTS in isph/bench.py, unknown keys are rejected.
#   bench:
#     threads: 2              # numba threads (and the jobs' cores)
#     compare_threads: 1      # threads of each code in bench_pysph (OpenMP / numba)
#     steps: 5                # timed steps per size (after two warm-up steps)
#     max_n: null             # skip sizes above this particle count (memory / time)
#     baseline_rev: 78f9793   # engine revision for baseline.csv (before the rewrite)
#     pysph_python: null      # python of an existing venv with PySPH (outside the repo)
#     pysph_venv: ~/.cache/isph/pysph-1.0b2   # else bench_pysph installs PySPH here
#     pysph_schemes: [iisph]  # PySPH 1.0b2's elliptical_drop has wcsph and iisph only
#     pysph_nx: [20, 30, 40]  # PySPH --nx (Δx = 1/nx)
#     isph_dx: [0.1, 0.07, 0.05, 0.035, 0.025]   # isph Δx for the same drop (R = 1)
#     isph_h_ratio: [1.3, 3.0]
#     runtime: 120            # minutes per job (Slurm -t)
#     mem_mb: 16000           # Slurm --mem (the 1e6-particle sizes need ~3 GB in 2D, ~8 GiB in 3D)
import sys as _bench_sys
from pathlib import Path as _BenchPath

BENCH_REPO = str(_BenchPath(str(workflow.current_basedir)).parents[1])
if BENCH_REPO not in _bench_sys.path:
    _bench_sys.path.insert(0, BENCH_REPO)
from isph.bench import workflow_config as _bench_workflow_config  # noqa: E402

BENCH = _bench_workflow_config(config.get("bench"))
BENCH_PY = _bench_sys.executable
BENCH_FILES = ["core.csv", "scaling.csv", "scaling_fit.csv", "threads.csv", "bench.png"]


rule bench:
    input:
        expand("results/bench/{f}", f=BENCH_FILES),
        "results/bench/t1/core.csv",
        "results/bench/baseline.csv",
        "results/bench/amg_vcycle.csv",
        "results/bench/reorder.csv",
        "results/bench/neighbour_skin.csv",
        "results/bench/ppe_tolerance.csv",


# results/bench/{name}.csv <- python benchmarks/{name}.py ARGS --out ... (each a
# before/after or side-by-side in one process; minutes on 1-2 cores)
BENCH_SCRIPTS = {
    "fused_pass": "--threads 1",                            # the a* pass with its row sums
    "ppe_float32": "--threads 2",                           # float32 PPE coefficients
    "ppe_warm_start": "--threads 1 --cases drop2d_a80,drop3d",  # extrapolated warm start
    "ppe_preconditioners": "--threads 1,2 --reps 5",        # Jacobi vs IC(0) vs AMG
    "ppe_deflation": "--threads 1,2",                       # deflated vs Jacobi-PCG steps
}


rule bench_all:
    input:
        rules.bench.input,
        expand("results/bench/{name}.csv", name=BENCH_SCRIPTS),
        "results/bench/pysph.csv",


rule bench_script:
    """One of BENCH_SCRIPTS (benchmarks/{name}.py) with its arguments."""
    output:
        "results/bench/{name}.csv",
    wildcard_constraints:
        name="|".join(BENCH_SCRIPTS),
    log:
        "results/logs/bench/{name}.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
        args=lambda wc: BENCH_SCRIPTS[wc.name],
    threads: 2
    resources:
        mem_mb=6000,
        runtime=60,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/{wildcards.name}.py {params.args} "
        "--out {output} > {log} 2>&1"


rule bench_quick:
    input:
        expand("results/bench/quick/{f}", f=BENCH_FILES),


rule bench_paper:
    input:
        rules.bench.input,


rule bench_core:
    output:
        expand("results/bench/{f}", f=BENCH_FILES),
    log:
        "results/logs/bench/core.log",
    params:
        py=BENCH_PY,
        steps=BENCH["steps"],
        max_n=f"--max-n {BENCH['max_n']}" if BENCH["max_n"] else "",
    threads: BENCH["threads"]
    resources:
        mem_mb=BENCH["mem_mb"],
        runtime=BENCH["runtime"],
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} -m isph.bench --out-dir results/bench --threads {threads} "
        "--steps {params.steps} {params.max_n} > {log} 2>&1"


rule bench_core_t1:
    """The issue's two cases on one thread: the step in bare pair loops (issue 7's
    "≤ 4 ceilings" is a one-thread figure)."""
    output:
        "results/bench/t1/core.csv",
        "results/bench/t1/bench.png",
    log:
        "results/logs/bench/core_t1.log",
    params:
        py=BENCH_PY,
        steps=BENCH["steps"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} -m isph.bench --parts core --out-dir results/bench/t1 --threads 1 "
        "--steps {params.steps} > {log} 2>&1"


rule bench_core_quick:
    output:
        expand("results/bench/quick/{f}", f=BENCH_FILES),
    log:
        "results/logs/bench/quick.log",
    params:
        py=BENCH_PY,
    threads: BENCH["threads"]
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} -m isph.bench --quick --out-dir results/bench/quick --threads {threads} "
        "--steps 3 > {log} 2>&1"


rule bench_baseline:
    output:
        "results/bench/baseline.csv",
    log:
        "results/logs/bench/baseline.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
        rev=BENCH["baseline_rev"],
        steps=BENCH["steps"],
    threads: BENCH["threads"]
    resources:
        mem_mb=BENCH["mem_mb"],
        runtime=BENCH["runtime"],
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/baseline_compare.py --rev {params.rev} --steps {params.steps} "
        "--threads {threads} --out {output} > {log} 2>&1"


rule bench_amg:
    """The compiled AMG V-cycle and the kept hierarchy against pyamg's own cycle with a
    fresh hierarchy every solve (benchmarks/amg_vcycle.py; ~3 min on 2 cores)."""
    output:
        "results/bench/amg_vcycle.csv",
    log:
        "results/logs/bench/amg_vcycle.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
    threads: BENCH["threads"]
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/amg_vcycle.py --threads {threads} "
        "--out {output} > {log} 2>&1"


rule bench_reorder:
    """Particle order in memory: a drop in lattice order, shuffled and Morton-sorted
    (numerics.reorder), stepped alternately in one process (benchmarks/reorder.py;
    ~5 min on 1 core)."""
    output:
        "results/bench/reorder.csv",
    log:
        "results/logs/bench/reorder.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
    threads: BENCH["compare_threads"]
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/reorder.py --threads {threads} "
        "--out {output} > {log} 2>&1"


rule bench_skin:
    """Verlet skin of the neighbour list (numerics.neighbour_skin 0, 0.1, 0.2, 0.3 h) on
    the 3D and 2D drops, stepped alternately in one process, mean of 16 steps
    (benchmarks/neighbour_skin.py; ~16 min on 1 core)."""
    output:
        "results/bench/neighbour_skin.csv",
    log:
        "results/logs/bench/neighbour_skin.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
    threads: BENCH["compare_threads"]
    resources:
        mem_mb=4000,
        runtime=40,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/neighbour_skin.py --threads {threads} "
        "--steps 16 --out {output} > {log} 2>&1"


rule bench_ppe_tol:
    """PPE tolerance against accuracy: the 2D drop, 2D Laplace, sessile 60° and 3D drop
    validations run to their ends at each numerics.ppe_tol, and the 3D / 2D drops stepped
    from one state at five tolerances (benchmarks/ppe_tolerance.py; ~25 min on 1 core)."""
    output:
        csv="results/bench/ppe_tolerance.csv",
        png="results/bench/ppe_tolerance.png",
    log:
        "results/logs/bench/ppe_tolerance.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
    threads: BENCH["compare_threads"]
    resources:
        mem_mb=6000,
        runtime=60,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/ppe_tolerance.py --threads {threads} "
        "--tols 1e-10,1e-9,1e-8,1e-7,1e-6,1e-5,1e-4,1e-3 "
        "--cases drop2d_a40,laplace2d,sessile60,drop3d_a20 --tmp $(mktemp -d) "
        "--out {output.csv} > {log} 2>&1"


rule bench_pysph:
    output:
        csv="results/bench/pysph.csv",
        png="results/bench/pysph.png",
    log:
        "results/logs/bench/pysph.log",
    params:
        py=BENCH_PY,
        repo=BENCH_REPO,
        pysph=(f"--pysph-python '{BENCH['pysph_python']}'" if BENCH["pysph_python"]
               else f"--pysph-venv '{BENCH['pysph_venv']}'"),
        schemes=",".join(BENCH["pysph_schemes"]),
        nx=",".join(str(v) for v in BENCH["pysph_nx"]),
        dx=",".join(str(v) for v in BENCH["isph_dx"]),
        hr=",".join(str(v) for v in BENCH["isph_h_ratio"]),
    threads: BENCH["compare_threads"]
    resources:
        mem_mb=4000,
        runtime=BENCH["runtime"],
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} {params.repo}/benchmarks/pysph_compare.py {params.pysph} "
        "--schemes {params.schemes} --nx {params.nx} --isph-dx {params.dx} "
        "--isph-h-ratio {params.hr} --threads {threads} --out {output.csv} "
        "--figure {output.png} > {log} 2>&1"
