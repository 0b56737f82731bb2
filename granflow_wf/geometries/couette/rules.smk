# The Couette cell's figures and tables: Fig. 4 and Figs. 1(a, b) from the runs the config's
# `figures` names; the rheology tables (Figs. 2, 5, mu(I)) from every Couette run of the study.
from granflow_wf.geometries.couette.rheology import TABLES as RHEOLOGY


localrules:
    fig4,
    fig1,
    stress_curves,
    stress_figures,


rule fig4:
    input:
        summary=[summary_of(name) for name in [FIGURES.get("fig4")] if name],
    output:
        report(f"{ROOT}/figures/fig4.png", caption="report/fig4.rst", category="1. Couette"),
    log:
        f"{ROOT}/logs/figures/fig4.log",
    run:
        from granflow_wf.geometries.couette import figures

        figures.fig4_from_run(os.path.dirname(input.summary[0]), output[0])


rule fig1:
    input:
        [f"{ROOT}/runs/{name}/run.json" for name in FIGURES.get("fig1", [])],
    output:
        report(f"{ROOT}/figures/fig1ab.png", caption="report/fig1ab.rst", category="1. Couette"),
    log:
        f"{ROOT}/logs/figures/fig1ab.log",
    run:
        from granflow_wf.geometries.couette import figures

        figures.fig1_from_runs([os.path.dirname(f) for f in input], output[0])


rule stress_curves:
    input:
        lambda wildcards: study_summaries("couette"),
    output:
        table=report(f"{ROOT}/tables/{RHEOLOGY['stress']}", caption="report/stress_vs_U.rst", category="5. Tables"),
        runs=f"{ROOT}/tables/{RHEOLOGY['runs']}",
        flow=report(f"{ROOT}/tables/{RHEOLOGY['flow']}", caption="report/flow_curves.rst", category="5. Tables"),
        points=f"{ROOT}/tables/{RHEOLOGY['points']}",
        summary=f"{ROOT}/tables/{RHEOLOGY['summary']}",
    log:
        f"{ROOT}/logs/tables/stress_curves.log",
    run:
        from granflow_wf.geometries.couette import rheology

        rheology.write_tables([os.path.dirname(f) for f in input], os.path.dirname(output.table))


from granflow_wf.studies.angles import TABLE as ANGLES_TABLE


rule stress_figures:
    input:
        tables=rules.stress_curves.output,
        # Fig. 5's static yield at our theta_m, from the chute, when the profile has one
        angles=[f"{ROOT}/tables/{ANGLES_TABLE}"] if study_runs("chute") else [],
    output:
        fig2=report(f"{ROOT}/figures/fig2.png", caption="report/fig2.rst", category="1. Couette"),
        fig5=report(f"{ROOT}/figures/fig5.png", caption="report/fig5.rst", category="1. Couette"),
        mu_I=report(f"{ROOT}/figures/mu_I.png", caption="report/mu_I.rst", category="1. Couette"),
    log:
        f"{ROOT}/logs/figures/stress_curves.log",
    run:
        from granflow_wf.studies import angles

        angles.stress_figures(input.tables, output, input.angles)


TARGETS.extend(
    [f"{ROOT}/figures/{name}.png" for name, key in (("fig4", "fig4"), ("fig1ab", "fig1")) if key in FIGURES]
    + ([f"{ROOT}/figures/{name}.png" for name in ("fig2", "fig5", "mu_I")] if study_runs("couette") else [])
)
