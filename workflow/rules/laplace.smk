# Static drop (Young–Laplace): a square relaxes to a circle; Δp = σ/R (2D), 2σ/R (3D).
# Runs and tables: runs.smk; config: laplace.


add_outputs(["laplace"], "results/figures/{suite}/laplace.png")


rule fig_laplace:
    input:
        table=TABLE_CSV.replace("{study}", "laplace"),
        records=lambda wc: run_paths("laplace", wc.suite, RUN_JSON),
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        png=report(
            "results/figures/{suite}/laplace.png",
            caption="../report/laplace.rst",
            category="Static drop",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/laplace.pdf",
    log:
        "results/logs/figures/{suite}/laplace.log",
    benchmark:
        "results/benchmarks/figures/{suite}/laplace.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_laplace.py"
