# isph studies: Nair & Pöschel (Chem. Eng. Sci. 2018) reproduced with Snakemake.
#
#   snakemake --cores all              # `quick`: every study at a coarse setting
#   snakemake --cores all paper        # the paper's resolutions
#   snakemake --report results/report.html
#
# A study is one workflow/rules/<study>.smk plus one section of config/config.yaml
# (see config/README.md).  Every workflow/rules/*.smk is included, so other studies
# (bridge, splash) plug in by adding their file; their `<name>_quick` / `<name>_paper`
# rules, if present, are pulled into the `quick` / `paper` targets.
from pathlib import Path

from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


# With --directory elsewhere config/config.yaml is looked up there; the workflow's own
# copy is then the base that a --configfile is layered on (see config/README.md).
include: "workflow/rules/common.smk"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


for _smk in sorted(Path(workflow.basedir, "workflow", "rules").glob("*.smk")):
    if _smk.name != "common.smk":

        include: str(_smk.relative_to(workflow.basedir))


rule all:
    default_target: True
    input:
        quick=lambda wc: suite_targets("quick"),


rule quick:
    input:
        targets=lambda wc: suite_targets("quick"),


rule paper:
    input:
        targets=lambda wc: suite_targets("paper"),
