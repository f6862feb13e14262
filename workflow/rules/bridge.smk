# Liquid bridge between colliding wet spheres (paper §4, Figs. 15-17; issue 5): the
# critical approach velocity v_c for agglomeration by a parallel k-section search over
# rounds (Snakemake checkpoints), against 1.1 m/s (paper), 2.6 m/s (Kan et al. 2015) and
# Ennis et al. (1991) Eq. 30.  Self-contained: its config, rules and scripts are here.
#
#   snakemake --cores 2 bridge                  search at dx = 1.5 um (<= 30 min on 2 cores)
#                                               + a 5 m/s showcase run -> tables, figures
#   snakemake --cores 2 bridge_quick            dx = 2 um, two rounds (a few minutes)
#   snakemake --cores 2 bridge_cap_check        60-degree wall cap vs full shell, one run each
#   snakemake --cores 2 bridge_convergence_projection
#                                               cost of the resolution study (short bench runs)
#   snakemake --profile workflow/profiles/slurm bridge_convergence   (= bridge_paper)
#                                               searches at dx = 1.5, 1.0, 0.75 um and the
#                                               Richardson extrapolation of v_c
#
# Outputs (search = search | quick | dx1.0 | dx0.75 | any name under bridge.searches):
#   results/bridge/{search}/runs/v{v}.h5          one run (temp unless bridge.keep_runs)
#   results/bridge/{search}/runs/v{v}.run.json    isph run status and phase timings
#   results/bridge/{search}/runs/v{v}.bridge.json isph measure bridge (outcome, Fig. 15-17 data)
#   results/bridge/{search}/round{r}.json         checkpoint: the bracket after round r
#   results/bridge/{search}/runs.csv              every run: round, v, outcome, t_rupture, cost
#   results/bridge/{search}/rounds.csv            every round: velocities, bracket after it
#   results/bridge/{search}/bracket.csv           final bracket vs the references (+ .json)
#   results/figures/bridge_{search}_{search,fig15,fig16,fig17}.{png,pdf}
#   results/bridge/convergence.{csv,json}, results/figures/bridge_convergence.{png,pdf}
#   results/bridge/convergence_projection.{json,md}, results/bridge/cap_check.{csv,json}
#
# Run files are temp(): after editing a bridge script or rule, add
# `--rerun-triggers mtime`, or Snakemake re-runs every simulation of a finished search.
#
# Config: the `bridge:` section of config/config.yaml.  Every key is optional; defaults
# are DEFAULTS in workflow/scripts/bridge_config.py (a search given in the config
# replaces only the keys it names).  Unknown keys are rejected.
#   bridge:
#     scene_file: config/scenes/liquid_bridge.yaml
#     set: {output.every: 2.0e-6}       # engine overrides of every run
#     keep_runs: false                  # keep search run files (.h5)
#     t_end: {base: 2.0e-5, distance: 8.0e-5}   # t_end = settle + base + distance/v [s]
#     references: {paper: 1.1, kan2015: 2.6, ennis_paper: 0.16}   # m/s
#     searches:
#       <name>:                         # search, quick, dx1.0, dx0.75, or a new one
#         dx: 1.5e-6                    # m
#         bracket: [0.1, 0.5]           # m/s, initial [lo, hi]
#         v_min: 0.1                    # m/s, floor of a downward expansion (v_max: ceiling)
#         k: 2                          # velocities per round (parallel runs)
#         tolerance: 0.05               # m/s: stop when hi - lo < tolerance
#         max_rounds: 8                 # round 0 included
#         verify: true                  # round 0 runs the bracket ends
#         set: {}                       # engine overrides of this search
#         showcase: [5.0]               # extra velocities for the figures
#         threads: 1                    # numba threads per run (= the job's cores)
#         mem_mb: 2000                  # Slurm --mem per run
#         runtime: 60                   # minutes, Slurm -t per run
#     convergence: {searches: [search, dx1.0, dx0.75], bench_steps: 10}
#     cap_check: {dx: 2.0e-6, velocity: 0.5, cap_half_angle_deg: [60.0, 70.0, 180.0]}
import sys as _bridge_sys
from pathlib import Path as _BridgePath

_bridge_sys.path.insert(0, str(_BridgePath(str(workflow.current_basedir)).parent / "scripts"))
from bridge_config import RUN as BRIDGE_RUN, BridgeConfig  # noqa: E402

BRIDGE = BridgeConfig(config.get("bridge"), checkpoints=checkpoints)
BRIDGE_PY = _bridge_sys.executable


rule bridge:
    input:
        BRIDGE.outputs("search"),


rule bridge_quick:
    input:
        BRIDGE.outputs("quick"),


rule bridge_paper:
    input:
        "results/bridge/convergence.csv",
        "results/figures/bridge_convergence.png",


rule bridge_convergence:
    input:
        "results/bridge/convergence.csv",
        "results/figures/bridge_convergence.png",


rule bridge_run:
    input:
        scene=BRIDGE["scene_file"],
    output:
        h5=(
            f"{BRIDGE_RUN}.h5"
            if BRIDGE["keep_runs"]
            else temp(f"{BRIDGE_RUN}.h5")
        ),
        json=f"{BRIDGE_RUN}.run.json",
    log:
        "results/logs/bridge/{search}/v{v}.run.log",
    benchmark:
        "results/benchmarks/bridge/{search}/v{v}.run.tsv"
    params:
        py=BRIDGE_PY,
        sets=BRIDGE.set_args,
    threads: BRIDGE.resource("threads")
    resources:
        mem_mb=BRIDGE.resource("mem_mb"),
        runtime=BRIDGE.resource("runtime"),
    wildcard_constraints:
        search=BRIDGE.search_regex,
        v=r"\d+\.\d{4}",
    conda:
        "../envs/isph.yaml"
    shell:
        # exit 3 (unstable) and 4 (PPE failed) are results: the status is in the file
        "rc=0; {params.py:q} -m isph.cli run {input.scene:q} {params.sets} "
        "-o {output.h5:q} --threads {threads} -q > {output.json:q} 2> {log:q} || rc=$?; "
        'echo "isph run: exit code $rc" >> {log:q}; '
        "case $rc in 0|3|4) ;; *) exit $rc ;; esac"


rule bridge_measure:
    input:
        h5=f"{BRIDGE_RUN}.h5",
        run=f"{BRIDGE_RUN}.run.json",
    output:
        json=f"{BRIDGE_RUN}.bridge.json",
    log:
        "results/logs/bridge/{search}/v{v}.measure.log",
    benchmark:
        "results/benchmarks/bridge/{search}/v{v}.measure.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    wildcard_constraints:
        search=BRIDGE.search_regex,
        v=r"\d+\.\d{4}",
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_measure.py"


checkpoint bridge_round:
    input:
        unpack(BRIDGE.round_inputs),
    output:
        json="results/bridge/{search}/round{r}.json",
    log:
        "results/logs/bridge/{search}/round{r}.log",
    benchmark:
        "results/benchmarks/bridge/{search}/round{r}.tsv"
    params:
        search=BRIDGE.search_param(),
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    wildcard_constraints:
        search=BRIDGE.search_regex,
        r=r"\d+",
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_round.py"


rule bridge_table:
    input:
        rounds=lambda wc: BRIDGE.rounds(wc.search),
        runs=BRIDGE.all_runs,
    output:
        runs="results/bridge/{search}/runs.csv",
        rounds="results/bridge/{search}/rounds.csv",
        bracket="results/bridge/{search}/bracket.csv",
        json="results/bridge/{search}/bracket.json",
    log:
        "results/logs/bridge/{search}/table.log",
    benchmark:
        "results/benchmarks/bridge/{search}/table.tsv"
    params:
        search=BRIDGE.search_param(),
        references=BRIDGE["references"],
        scene=BRIDGE["scene_file"],
        sets=BRIDGE.table_sets,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    wildcard_constraints:
        search=BRIDGE.search_regex,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_table.py"


rule bridge_figures:
    input:
        bracket="results/bridge/{search}/bracket.json",
        runs=BRIDGE.all_runs,
    output:
        BRIDGE.figures(),
    log:
        "results/logs/bridge/{search}/figures.log",
    benchmark:
        "results/benchmarks/bridge/{search}/figures.tsv"
    params:
        references=BRIDGE["references"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    wildcard_constraints:
        search=BRIDGE.search_regex,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_figures.py"


rule bridge_convergence_table:
    input:
        brackets=[f"results/bridge/{s}/bracket.json" for s in BRIDGE["convergence"]["searches"]],
    output:
        csv="results/bridge/convergence.csv",
        json="results/bridge/convergence.json",
        png="results/figures/bridge_convergence.png",
        pdf="results/figures/bridge_convergence.pdf",
    log:
        "results/logs/bridge/convergence.log",
    benchmark:
        "results/benchmarks/bridge/convergence.tsv"
    params:
        references=BRIDGE["references"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_convergence.py"


rule bridge_convergence_projection:
    input:
        scene=BRIDGE["scene_file"],
    output:
        json="results/bridge/convergence_projection.json",
        md="results/bridge/convergence_projection.md",
    log:
        "results/logs/bridge/convergence_projection.log",
    benchmark:
        "results/benchmarks/bridge/convergence_projection.tsv"
    params:
        searches={s: BRIDGE.search(s) for s in BRIDGE["convergence"]["searches"]},
        sets=BRIDGE["set"],
        steps=BRIDGE["convergence"]["bench_steps"],
        # the runs of the first search scale the step counts (not an input, so that the
        # projection never re-runs the search; run `bridge` first)
        reference=f"results/bridge/{BRIDGE['convergence']['searches'][0]}/runs.csv",
    threads: 1
    resources:
        mem_mb=8000,
        runtime=60,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_projection.py"


rule bridge_cap_check:
    input:
        scene=BRIDGE["scene_file"],
    output:
        csv="results/bridge/cap_check.csv",
        json="results/bridge/cap_check.json",
    log:
        "results/logs/bridge/cap_check.log",
    benchmark:
        "results/benchmarks/bridge/cap_check.tsv"
    params:
        check=BRIDGE["cap_check"],
        sets=BRIDGE["set"],
        t_end=BRIDGE["t_end"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/bridge_cap_check.py"
