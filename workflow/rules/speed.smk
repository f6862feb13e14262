# Speed vs accuracy: per study, |error| against wall time (from the run benchmarks) with
# the Pareto front, and one table naming the cheapest setting that meets each study's
# `target`.  One job draws every chart of a suite (a job per chart costs more than the
# chart).  Config: each study's `target` and `columns.error`.

add_outputs([], "results/tables/{suite}/speed_accuracy.csv")


rule speed_accuracy:
    input:
        tables=lambda wc: [TABLE_CSV.format(study=s, suite=wc.suite) for s in enabled_studies()],
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        csv="results/tables/{suite}/speed_accuracy.csv",
        md=report(
            "results/tables/{suite}/speed_accuracy.md",
            caption="../report/speed_table.rst",
            category="Speed vs accuracy",
            subcategory="{suite}",
        ),
        png=report(
            expand("results/figures/{{suite}}/speed/{study}.png", study=enabled_studies()),
            caption="../report/speed.rst",
            category="Speed vs accuracy",
            subcategory="{suite}",
        ),
        pdf=expand("results/figures/{{suite}}/speed/{study}.pdf", study=enabled_studies()),
    log:
        "results/logs/tables/{suite}/speed_accuracy.log",
    benchmark:
        "results/benchmarks/tables/{suite}/speed_accuracy.tsv"
    params:
        studies=enabled_studies(),
        targets=lambda wc: {s: config[s].get("target") for s in enabled_studies()},
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/speed_accuracy.py"
