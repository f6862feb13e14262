# Run, measure and tabulate the runs of every generic study (config sections with a
# `scene`; helpers in common.smk).  One job per run:
#
#   run      isph run <scene> --set ... -o results/runs/<study>/<suite>/<run>.h5
#            exit 0 (ok), 3 (unstable), 4 (failed PPE) are all results: the status is
#            recorded in the run file; exit 2 (config error) or 1 stops the workflow.
#   measure  the study's metrics (with their time series) and diagnostics -> <run>.json
#   table    one tidy row per run -> results/tables/<suite>/<study>.csv (+ .md)


rule run:
    input:
        scene=scene_file,
    output:
        h5=RUN_H5,
    log:
        RUN_LOG,
    benchmark:
        RUN_BENCH
    params:
        py=PY,
        sets=set_args,
    threads: run_resource("threads")
    resources:
        mem_mb=run_resource("mem_mb"),
        runtime=run_resource("runtime"),
    wildcard_constraints:
        study=study_regex(),
        suite="quick|paper",
    conda:
        "../envs/isph.yaml"
    shell:
        "rc=0; {params.py:q} -m isph.cli run {input.scene:q} {params.sets} "
        "-o {output.h5:q} --threads {threads} -q > {log:q} 2>&1 || rc=$?; "
        'echo "isph run: exit code $rc" >> {log:q}; '
        "case $rc in 0|3|4) ;; *) exit $rc ;; esac"


rule measure:
    input:
        h5=RUN_H5,
        code=AGGREGATE_PY,
    output:
        json=RUN_JSON,
    log:
        "results/logs/measure/{study}/{suite}/{run}.log",
    benchmark:
        "results/benchmarks/measure/{study}/{suite}/{run}.tsv"
    params:
        metrics=study_param("metrics", []),
        diagnostics=study_param("diagnostics", []),
    threads: 1
    resources:
        mem_mb=lambda wc: study_value(wc.study, "mem_mb"),
        runtime=10,
    wildcard_constraints:
        study=study_regex(),
        suite="quick|paper",
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/measure.py"


rule table:
    input:
        measures=lambda wc: run_paths(wc.study, wc.suite, RUN_JSON),
        benchmarks=lambda wc: run_paths(wc.study, wc.suite, RUN_BENCH),
        code=AGGREGATE_PY,
    output:
        csv=TABLE_CSV,
        md=TABLE_MD,
    log:
        "results/logs/table/{suite}/{study}.log",
    benchmark:
        "results/benchmarks/table/{suite}/{study}.tsv"
    params:
        runs=lambda wc: run_table(wc.study, wc.suite),
        columns=study_param("columns", {}),
        stability_tol=study_param("stability_tolerance"),
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    wildcard_constraints:
        study=study_regex(),
        suite="quick|paper",
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/table.py"
