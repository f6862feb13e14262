# Numerics: the stability map (h/Δx × Δt safety factor, Eq. 10) and the heuristic
# free-surface model vs Nair–Tomar (Eqs. 6–7) on the elliptical and the oscillating
# drop.  Runs and tables: runs.smk; config: stability, free_surface_ellipse,
# free_surface_drop.


add_outputs(["stability"], "results/figures/{suite}/stability_map.png")
add_outputs(
    ["free_surface_ellipse", "free_surface_drop"],
    "results/figures/{suite}/free_surface.png",
)


rule fig_stability:
    input:
        table=TABLE_CSV.replace("{study}", "stability"),
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        png=report(
            "results/figures/{suite}/stability_map.png",
            caption="../report/stability.rst",
            category="Numerics",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/stability_map.pdf",
    log:
        "results/logs/figures/{suite}/stability_map.log",
    benchmark:
        "results/benchmarks/figures/{suite}/stability_map.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_stability.py"


rule fig_free_surface:
    input:
        ell=TABLE_CSV.replace("{study}", "free_surface_ellipse"),
        ell_h5=lambda wc: run_paths("free_surface_ellipse", wc.suite, RUN_H5),
        drop=TABLE_CSV.replace("{study}", "free_surface_drop"),
        drop_h5=lambda wc: run_paths("free_surface_drop", wc.suite, RUN_H5),
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        png=report(
            "results/figures/{suite}/free_surface.png",
            caption="../report/free_surface.rst",
            category="Numerics",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/free_surface.pdf",
    log:
        "results/logs/figures/{suite}/free_surface.log",
    benchmark:
        "results/benchmarks/figures/{suite}/free_surface.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_free_surface.py"
