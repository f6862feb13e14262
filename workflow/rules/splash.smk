# Splash crown (paper §3.4, Figs. 11-14; issue 6): a 3 mm drop hits a 0.4 mm film at
# 1.8 m/s (We = 273).  Crown base radius r_b(t) and its power law, fingers, tracked film
# points, snapshots.  Self-contained: its config, rules and scripts are all here.
#
#   snakemake --cores all splash          preview (dx 0.1 mm, 79,128 particles, about an hour
#                                         on one thread) -> figures + table, and the paper-run
#                                         projection (a 5-step run at the paper's dx)
#   snakemake --cores all splash_quick    quick check, a few minutes (dx 0.133 mm, 7 mm, 1 ms)
#   snakemake --profile workflow/profiles/slurm splash_paper
#                                         paper resolution (1,373,104 particles): see
#                                         results/splash/paper_projection.md for its cost
#
# Outputs (variant = quick | preview | paper | bench):
#   results/splash/{variant}/run.h5      the run (isph run); run.json: its status and timings
#   results/splash/{variant}/crown.json  isph.measure.crown.measure_crown
#   results/splash/{variant}/table.csv   one row: particles, speed, exponent, fingers (+ .md)
#   results/splash/paper_projection.json particle count, memory, wall time of the paper run
#   results/figures/splash_{variant}_{snapshots,profiles,evolution,trajectories}.png
#                                        Figs. 11, 12, 13 and 14
#
# Config: the `splash:` section of config/config.yaml.  Every key is optional; the
# defaults are DEFAULTS in workflow/scripts/splash_config.py, merged key by key (a variant given in the config
# replaces only the keys it names).  Unknown keys are rejected.
#   splash:
#     measure:
#       base_height: 1.5          # crown base level z_b, in film thicknesses above the wall
#       plane_angle: 0.0          # azimuth [rad] of the vertical plane of Fig. 13
#       tracked_radii: [0.6, 0.9] # initial radii / D of the two film points of Fig. 14
#     figure_frames: 4            # snapshots in Figs. 11 and 12 (evenly spaced in time)
#     variants:
#       <name>:                   # quick, preview, paper, bench, or a new one
#         scene_file: config/scenes/splash_crown_preview.yaml
#         set: {numerics.dx: 1.0e-4}   # engine overrides (isph run --set KEY=VALUE)
#         threads: 1              # numba threads = the job's cores
#         mem_mb: 2000            # Slurm --mem
#         runtime: 120            # minutes, Slurm -t
#     bench_variant: bench        # short run at the paper's dx, for the projection
#     project_variant: paper      # the run the projection is for
#     reference_variant: preview  # whose time-step history scales the step count
import sys as _splash_sys
from pathlib import Path as _SplashPath

_splash_sys.path.insert(0, str(_SplashPath(str(workflow.current_basedir)).parent / "scripts"))
from splash_config import SplashConfig  # noqa: E402

SPLASH = SplashConfig(config.get("splash"))
SPLASH_PY = _splash_sys.executable


rule splash:
    input:
        SPLASH.outputs("preview"),
        "results/splash/paper_projection.json",


rule splash_quick:
    input:
        SPLASH.outputs("quick"),


rule splash_paper:
    input:
        SPLASH.outputs("paper"),


rule splash_run:
    input:
        scene=SPLASH.scene,
    output:
        h5="results/splash/{variant}/run.h5",
        json="results/splash/{variant}/run.json",
    log:
        "results/logs/splash/{variant}/run.log",
    benchmark:
        "results/benchmarks/splash/{variant}/run.tsv"
    params:
        py=SPLASH_PY,
        sets=SPLASH.sets,
    threads: SPLASH.resource("threads")
    resources:
        mem_mb=SPLASH.resource("mem_mb"),
        runtime=SPLASH.resource("runtime"),
    wildcard_constraints:
        variant=SPLASH.variant_regex,
    conda:
        "../envs/isph.yaml"
    shell:
        # exit 3 (unstable) and 4 (PPE failed) are results: the status is in the file
        "rc=0; {params.py:q} -m isph.cli run {input.scene:q} {params.sets} "
        "-o {output.h5:q} --threads {threads} -q > {output.json:q} 2> {log:q} || rc=$?; "
        'echo "isph run: exit code $rc" >> {log:q}; '
        "case $rc in 0|3|4) ;; *) exit $rc ;; esac"


rule splash_measure:
    input:
        h5="results/splash/{variant}/run.h5",
    output:
        json="results/splash/{variant}/crown.json",
    log:
        "results/logs/splash/{variant}/measure.log",
    benchmark:
        "results/benchmarks/splash/{variant}/measure.tsv"
    params:
        measure=SPLASH.measure,
    threads: 1
    resources:
        mem_mb=SPLASH.resource("mem_mb", half=True),
        runtime=30,
    wildcard_constraints:
        variant=SPLASH.variant_regex,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/splash_measure.py"


rule splash_figures:
    input:
        h5="results/splash/{variant}/run.h5",
        crown="results/splash/{variant}/crown.json",
    output:
        snapshots="results/figures/splash_{variant}_snapshots.png",
        profiles="results/figures/splash_{variant}_profiles.png",
        evolution="results/figures/splash_{variant}_evolution.png",
        trajectories="results/figures/splash_{variant}_trajectories.png",
    log:
        "results/logs/splash/{variant}/figures.log",
    benchmark:
        "results/benchmarks/splash/{variant}/figures.tsv"
    params:
        frames=SPLASH["figure_frames"],
        plane_angle=SPLASH.measure["plane_angle"],
    threads: 1
    resources:
        mem_mb=SPLASH.resource("mem_mb", half=True),
        runtime=30,
    wildcard_constraints:
        variant=SPLASH.variant_regex,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/splash_figures.py"


rule splash_table:
    input:
        h5="results/splash/{variant}/run.h5",
        run="results/splash/{variant}/run.json",
        crown="results/splash/{variant}/crown.json",
    output:
        csv="results/splash/{variant}/table.csv",
        md="results/splash/{variant}/table.md",
    log:
        "results/logs/splash/{variant}/table.log",
    benchmark:
        "results/benchmarks/splash/{variant}/table.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    wildcard_constraints:
        variant=SPLASH.variant_regex,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/splash_table.py"


rule splash_projection:
    input:
        bench_h5=SPLASH.run_file("bench", "run.h5"),
        bench_run=SPLASH.run_file("bench", "run.json"),
        ref_h5=SPLASH.run_file("reference", "run.h5"),
        scene=SPLASH.variants[SPLASH["project_variant"]]["scene_file"],
    output:
        json="results/splash/paper_projection.json",
        md="results/splash/paper_projection.md",
    log:
        "results/logs/splash/projection.log",
    benchmark:
        "results/benchmarks/splash/projection.tsv"
    params:
        sets=SPLASH.variants[SPLASH["project_variant"]]["set"],
        threads=SPLASH.variants[SPLASH["project_variant"]]["threads"],
        bench_rss=f"results/benchmarks/splash/{SPLASH['bench_variant']}/run.tsv",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/splash_projection.py"
