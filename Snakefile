# granflow: the Thompson & Grest (1991) study. `snakemake -j2`, or `--config profile=smoke`.
configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/stickslip.smk"
include: "workflow/rules/chute.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/summary.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        all_summaries(),
        all_figures(),
        all_tables(),
        all_validation(),
        rules.summary.output,
    default_target: True


rule validation:
    input:
        all_validation(),
