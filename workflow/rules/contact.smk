# Wetting (paper §3.2): Fig. 7 (sessile-drop profiles and angles for several strength
# ratios, Eq. 24) and Fig. 8 (contact angle over time).  Runs and tables: runs.smk;
# config: contact_angle.


add_outputs(
    ["contact_angle"],
    "results/figures/{suite}/fig7_profiles.png",
    "results/figures/{suite}/fig8_angle_time.png",
)


rule fig_contact:
    input:
        table=TABLE_CSV.replace("{study}", "contact_angle"),
        records=lambda wc: run_paths("contact_angle", wc.suite, RUN_JSON),
        h5=lambda wc: run_paths("contact_angle", wc.suite, RUN_H5),
        plots=PLOTS_PY,
        aggregate=AGGREGATE_PY,
    output:
        png=report(
            "results/figures/{suite}/{figure}.png",
            caption="../report/contact.rst",
            category="Wetting",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/{figure}.pdf",
    log:
        "results/logs/figures/{suite}/{figure}.log",
    benchmark:
        "results/benchmarks/figures/{suite}/{figure}.tsv"
    wildcard_constraints:
        figure="fig7_profiles|fig8_angle_time",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_contact.py"
