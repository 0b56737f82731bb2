# granflow: the Thompson & Grest (1991) study. `snakemake -j2`, or `--config profile=smoke`.
configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/stickslip.smk"
include: "workflow/rules/chute.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/walls.smk"
include: "workflow/rules/polydisperse.smk"
include: "workflow/rules/summary.smk"


report: "workflow/report/workflow.rst"


# seconds each: on a cluster they run on the submit host, not as jobs in the queue
localrules:
    all,
    validation,
    render,
    render_validation,
    validation_report,
    validation_collisions,
    mpi_check,
    fig1,
    fig1c,
    fig3,
    fig4,
    stress_curves,
    stress_figures,
    angles,
    chute_profiles,
    stickslip_transition,
    summary,
    walls,
    polydisperse,


rule all:
    input:
        all_analyses(),
        all_figures(),
        all_tables(),
        all_side_studies(),
        all_validation(),
        rules.summary.output if "fig4" in FIGURES else [],
    default_target: True


rule validation:
    input:
        all_validation(),
