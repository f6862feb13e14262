# Wetting calibration (isph/wetting.py): the macroscopic contact angle of sessile drops
# with Eq. 24's s_ls and with the calibrated one, beside the tabulated calibration curve.
# Runs and tables: runs.smk; config: wetting.


add_outputs(["wetting"], "results/figures/{suite}/wetting.png")


rule fig_wetting:
    input:
        table=TABLE_CSV.replace("{study}", "wetting"),
        calibration=repo_file("isph/data/wetting_calibration.csv"),
        plots=PLOTS_PY,
    output:
        png=report(
            "results/figures/{suite}/wetting.png",
            caption="../report/wetting.rst",
            category="Wetting",
            subcategory="{suite}",
        ),
        pdf="results/figures/{suite}/wetting.pdf",
    log:
        "results/logs/figures/{suite}/wetting.log",
    benchmark:
        "results/benchmarks/figures/{suite}/wetting.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/fig_wetting.py"
