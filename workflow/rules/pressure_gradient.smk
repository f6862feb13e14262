# Pressure force, symmetric (paper Eq. 3) vs renormalised (isph/forces.py), on the 2D
# oscillating drop: σ from the period and the period error against h/Δx.
# Runs and tables: runs.smk; config: pressure_gradient.


add_outputs(["pressure_gradient"], "results/figures/{suite}/pressure_gradient.png")


rule fig_pressure_gradient:
    input:
        table=TABLE_CSV.replace("{study}", "pressure_gradient"),
        plots=PLOTS_PY,
    output:
        png=report(
            "results/figures/{suite}/pressure_gradient.png",
            caption="../report/pressure_gradient.rst",
            category="Oscillating drops",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/pressure_gradient.pdf",
    log:
        "results/logs/figures/{suite}/pressure_gradient.log",
    benchmark:
        "results/benchmarks/figures/{suite}/pressure_gradient.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_pressure_gradient.py"
