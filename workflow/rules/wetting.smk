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


# ---------------------------------------------------------------- regenerate the table
# Rerun every row of the shipped wetting table isph/data/wetting_calibration.csv (one
# relaxed sessile drop each, at the row's own R0/dx and t_end) and compare the angles.
# Not part of the default target.
#
#   snakemake --cores 2 wetting_calibration    ~2.4 h on 2 cores: 90 rows, 4.8 h on one
#                                              core by the table's wall_s column (2D
#                                              rows 15-50 s at R0/dx 20, 4-7 min at 40;
#                                              3D rows ~2 min at R0/dx 10, 32-44 min at 20)
#
# Outputs:
#   results/wetting_calibration/rows/d{dim}_hr{h}_{gradient}_{wall}_r{ratio}_n{R0/dx}_t{t_end}_bo{Bond}_a{alpha}.csv
#   results/wetting_calibration/wetting_calibration.csv   the regenerated table
#   results/wetting_calibration/compare.md                regenerated angle beside the shipped one
# To ship the regenerated table: cp results/wetting_calibration/wetting_calibration.csv isph/data/
import sys as _wet_sys

if str(REPO) not in _wet_sys.path:
    _wet_sys.path.insert(0, str(REPO))
from isph import wetting as _wet  # noqa: E402

WET_ROW = ("results/wetting_calibration/rows/"
           "d{dim}_hr{h_ratio}_{gradient}_{wall}_r{ratio}_n{radius_dx}_t{t_end}_bo{bond}_a{alpha}.csv")
# (the stem is isph.wetting.row_name's; WET_ROW spells the same fields as wildcards)
WET_ROWS = [f"results/wetting_calibration/rows/{_wet.row_name(r)}.csv"
            for r in _wet.read_table()]


rule wetting_calibration:
    input:
        "results/wetting_calibration/compare.md",


rule wetting_calibration_row:
    output:
        WET_ROW,
    log:
        "results/logs/wetting_calibration/"
        "d{dim}_hr{h_ratio}_{gradient}_{wall}_r{ratio}_n{radius_dx}_t{t_end}_bo{bond}_a{alpha}.log",
    benchmark:
        ("results/benchmarks/wetting_calibration/"
         "d{dim}_hr{h_ratio}_{gradient}_{wall}_r{ratio}_n{radius_dx}_t{t_end}_bo{bond}_a{alpha}.tsv")
    wildcard_constraints:
        dim="[23]",
        gradient="symmetric|renormalised",
        wall="mirror|deficit",
        radius_dx=r"\d+",
        h_ratio=r"[0-9.]+",
        ratio=r"[0-9.]+",
        t_end=r"[0-9.]+",
        bond=r"[0-9.]+",
        alpha=r"[0-9.]+",
    params:
        py=PY,
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/isph.yaml"
    shell:
        "{params.py} -m isph.wetting --dim {wildcards.dim} --h-ratio {wildcards.h_ratio} "
        "--pressure-gradient {wildcards.gradient} --wall-pressure {wildcards.wall} "
        "--ratios {wildcards.ratio} --radius-dx {wildcards.radius_dx} "
        "--t-end {wildcards.t_end} --bond {wildcards.bond} "
        "--density-relaxation {wildcards.alpha} --write --table {output} > {log} 2>&1"


rule wetting_calibration_compare:
    input:
        WET_ROWS,
    output:
        table="results/wetting_calibration/wetting_calibration.csv",
        md="results/wetting_calibration/compare.md",
    log:
        "results/logs/wetting_calibration/compare.log",
    conda:
        "../envs/isph.yaml"
    script:
        "../scripts/wetting_compare.py"
