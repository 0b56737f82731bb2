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
    beyond,


# the paper's study: its runs analysed, its figures and tables, the checks of the engines and of
# Eq. (1), and the summary against the paper
rule all:
    input:
        study_analyses(),
        TARGETS,
        VALIDATION_TARGETS,
        rules.summary.output if "fig4" in FIGURES else [],
    default_target: True


# beyond the paper (`snakemake -j2 beyond`): the side studies' tables and figures, the MPI check,
# and the rows of the side studies against the paper's claims
rule beyond:
    input:
        [analysis_outputs(key) for runs in SIDE_STUDIES.values() for key in runs],
        all_side_studies(),
        BEYOND_TARGETS,
        rules.summary_beyond.output if SIDE_STUDIES["polydisperse"] else [],


rule validation:
    input:
        VALIDATION_TARGETS,
