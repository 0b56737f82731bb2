# The study against the paper: every number the paper reports next to ours, with a verdict
# (granflow_wf.studies.summary).


localrules:
    summary,
    summary_beyond,


rule summary:
    input:
        tables=rules.stress_curves.output,
        angles=[f"{ROOT}/tables/{ANGLES}"] if study_runs("chute") else [],
        collisions=rules.validation_collisions.output.csv,
        # the runs of the figures, whose state points and walls select the rows compared
        fig4=[analysis_outputs(FIGURES["fig4"])] if "fig4" in FIGURES else [],
        fig1=[f"{ROOT}/runs/{name}/run.json" for name in FIGURES.get("fig1", [])],
        fig1c=[summary_of(name) for name in FIGURES.get("fig1c", [])],
        fig3=[summary_of(name) for name in FIGURES.get("fig3", [])[:1]],
        # Fig. 3's row pools the slips of its state point's realisations
        stickslip=rules.stickslip_transition.output.table if FIGURES.get("fig3") else [],
        # the study's own time step, when it is not the paper's
        dt=[rules.dt_check.output.csv] if DT_CHECK["runs"] else [],
        # the runs behind the rows, whose revisions the page lists
        rendered=[f"{ROOT}/runs/{key}/params.json" for key in {**STUDY_RUNS, **DT_CHECK["runs"]}],
        # the study's figures, each checked against the CSV beside it
        pngs=[f for f in TARGETS if f.endswith(".png")],
        # Fig. 1(c)'s steady flow, from the fixed angles
        chute=[summary_of(key) for key in study_runs("chute")],
    output:
        md=report(f"{ROOT}/summary.md", caption="../report/summary.rst", category="0. Summary"),
        csv=f"{ROOT}/summary.csv",
    log:
        f"{ROOT}/logs/summary.log",
    run:
        from granflow_wf.studies import summary

        summary.write(output.md, input, DT_CHECK["factor"])


# the side studies against the paper's claims (`snakemake beyond`), apart from the paper's study
rule summary_beyond:
    input:
        polydisperse=rules.polydisperse.output.table,
        pngs=[f for f in BEYOND_TARGETS + all_side_studies() if f.endswith(".png")],
    output:
        md=report(f"{ROOT}/beyond.md", caption="../report/summary.rst", category="0. Summary"),
        csv=f"{ROOT}/beyond.csv",
    log:
        f"{ROOT}/logs/summary_beyond.log",
    run:
        from granflow_wf.studies import summary

        summary.write_beyond(output.md, input.polydisperse, input.pngs)
