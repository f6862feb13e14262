# Engine checks without surface tension: Monaghan's elliptical drop (free-surface PPE
# alone) and a hydrostatic tank.  Runs and tables: runs.smk; config: elliptical,
# hydrostatic.


add_outputs(["elliptical"], "results/figures/{suite}/engine.png")


rule fig_engine:
    input:
        ell=TABLE_CSV.replace("{study}", "elliptical"),
        ell_json=lambda wc: run_paths("elliptical", wc.suite, RUN_JSON),
        ell_h5=lambda wc: run_paths("elliptical", wc.suite, RUN_H5),
        hyd=lambda wc: (
            [TABLE_CSV.format(study="hydrostatic", suite=wc.suite)]
            if "hydrostatic" in enabled_studies()
            else []
        ),
        hyd_h5=lambda wc: (
            run_paths("hydrostatic", wc.suite, RUN_H5)
            if "hydrostatic" in enabled_studies()
            else []
        ),
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        png=report(
            "results/figures/{suite}/engine.png",
            caption="../report/engine.rst",
            category="Engine checks",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/engine.pdf",
    log:
        "results/logs/figures/{suite}/engine.log",
    benchmark:
        "results/benchmarks/figures/{suite}/engine.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_engine.py"
