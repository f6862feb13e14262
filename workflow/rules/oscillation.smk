# Oscillating drops (paper §3.1): Fig. 2 (2D and 3D radii), Fig. 3 (σ measured from the
# period vs the force strength s), Fig. 4 (resolution study), Fig. 5 (fluctuation
# energy, from the Fig. 4 runs).  Runs and tables: runs.smk; config: drop_resolution,
# sigma_scaling, drop_3d, drop_convergence.

# figure -> the studies whose runs it draws (Fig. 2: the 2D trace is the finest
# drop_resolution run, the 3D one drop_3d's)
OSCILLATION_FIGURES = {
    "fig2_radii": ["drop_resolution", "drop_3d"],
    "fig3_sigma": ["sigma_scaling"],
    "fig4_resolution": ["drop_resolution"],
    "fig5_fluctuation": ["drop_resolution"],
    # period error against A/Δx, per h/Δx and pressure force (isph.plots)
    "drop3d_convergence": ["drop_3d"],
    "drop2d_convergence": ["drop_convergence"],
    # the mode-2 signal with its damped-sine fit and Lamb's envelope, per A/Δx (isph.plots)
    "drop3d_decay": ["drop_3d"],
    "drop2d_decay": ["drop_convergence"],
}
for _fig, _studies in OSCILLATION_FIGURES.items():
    add_outputs(_studies, f"results/figures/{{suite}}/{_fig}.png")


rule fig_oscillation:
    input:
        tables=lambda wc: [
            TABLE_CSV.format(study=s, suite=wc.suite) for s in OSCILLATION_FIGURES[wc.figure]
        ],
        records=lambda wc: [
            p for s in OSCILLATION_FIGURES[wc.figure] for p in run_paths(s, wc.suite, RUN_JSON)
        ],
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        png=report(
            "results/figures/{suite}/{figure}.png",
            caption="../report/oscillation.rst",
            category="Oscillating drops",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/{figure}.pdf",
    log:
        "results/logs/figures/{suite}/{figure}.log",
    benchmark:
        "results/benchmarks/figures/{suite}/{figure}.tsv"
    wildcard_constraints:
        figure="|".join(OSCILLATION_FIGURES),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_oscillation.py"
