# granflow: the Thompson & Grest (1991) study. `snakemake -j2`, or `--config profile=smoke`.
from granflow_wf.geometries import rule_files


configfile: "config/config.yaml"


# the generic arrows: config -> runs, render -> simulate -> analyze, for every geometry
include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"


# each geometry's own figures and tables, from its folder (granflow_wf/geometries/NAME/rules.smk)
for _rules in rule_files():

    include: str(_rules)


# the studies that cut across geometries, and the summary against the paper
include: "workflow/rules/angles.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/walls.smk"
include: "workflow/rules/polydisperse.smk"
include: "workflow/rules/summary.smk"


report: "workflow/report/workflow.rst"


# seconds each: on a cluster they run on the submit host, not as jobs in the queue (each rules
# file declares its own)
localrules:
    all,


rule all:
    input:
        all_analyses(),
        TARGETS,
        all_side_studies(),
        VALIDATION_TARGETS,
        rules.summary.output if "fig4" in FIGURES else [],
    default_target: True


rule validation:
    input:
        VALIDATION_TARGETS,
