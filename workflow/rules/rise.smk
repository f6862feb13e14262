# Capillary rise in a 2D slot (paper §3.3, Table 1).  Runs and the tidy table:
# runs.smk; config: capillary_rise.


add_outputs(
    ["capillary_rise"],
    "results/tables/{suite}/table1_rise.csv",
    "results/figures/{suite}/table1_rise.png",
)


rule table1_rise:
    input:
        table=TABLE_CSV.replace("{study}", "capillary_rise"),
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        csv="results/tables/{suite}/table1_rise.csv",
        md=report(
            "results/tables/{suite}/table1_rise.md",
            caption="../report/table1.rst",
            category="Wetting",
            subcategory="{suite}",
        ),
        png=report(
            "results/figures/{suite}/table1_rise.png",
            caption="../report/table1.rst",
            category="Wetting",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/table1_rise.pdf",
    log:
        "results/logs/figures/{suite}/table1_rise.log",
    benchmark:
        "results/benchmarks/figures/{suite}/table1_rise.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/table1_rise.py"
