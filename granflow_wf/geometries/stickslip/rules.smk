# The stick-slip cell's figures and table: Fig. 3 from the runs the config's `figures` names, and
# the transition (stick-slip against U_sp) from every stick-slip run of the study; the spring
# scan's (a side study, `beyond`) from its runs beside the study's.
from granflow_wf.geometries.stickslip.analysis import TRANSITION


localrules:
    fig3,
    stickslip_transition,
    spring,



rule fig3:
    input:
        [summary_of(name) for name in FIGURES.get("fig3", [])],
    output:
        report(f"{ROOT}/figures/fig3.png", caption="report/fig3.rst", category="2. Stick-slip"),
    log:
        f"{ROOT}/logs/figures/fig3.log",
    run:
        from granflow_wf.geometries.stickslip import figures

        runs = [os.path.dirname(f) for f in input]
        figures.fig3(runs[0], output[0], contrast=runs[1] if len(runs) > 1 else None)


rule stickslip_transition:
    input:
        lambda wildcards: study_summaries("stickslip"),
    output:
        table=report(f"{ROOT}/tables/{TRANSITION}", caption="report/stickslip_transition_table.rst", category="5. Tables"),
        figure=report(f"{ROOT}/figures/stickslip_transition.png", caption="report/stickslip_transition.rst", category="2. Stick-slip"),
    log:
        f"{ROOT}/logs/tables/stickslip_transition.log",
    run:
        from granflow_wf.geometries.stickslip import figures

        figures.transition([os.path.dirname(f) for f in input], output.table, output.figure)


# the same table and figure, a curve a spring (the side study's tables/spring.csv, figures/spring.png)
rule spring:
    input:
        lambda wildcards: study_summaries("stickslip") + side_summaries("spring"),
    output:
        table=report(f"{ROOT}/tables/spring.csv", caption="report/spring.rst", category="5. Tables"),
        figure=report(f"{ROOT}/figures/spring.png", caption="report/spring.rst", category="2. Stick-slip"),
    log:
        f"{ROOT}/logs/tables/spring.log",
    run:
        from granflow_wf.geometries.stickslip import figures

        figures.transition([os.path.dirname(f) for f in input], output.table, output.figure)


TARGETS.extend(([f"{ROOT}/figures/fig3.png"] if "fig3" in FIGURES else [])
               + ([f"{ROOT}/figures/stickslip_transition.png"] if study_runs("stickslip") else []))
