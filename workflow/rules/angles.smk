# The angles table (granflow_wf.studies.angles): the chute's theta_m and theta_r, with the stress
# route from the Couette boundary beside them.
from granflow_wf.studies.angles import TABLE as ANGLES


# the stress route to theta_r: the Couette runs at the Fig. 4 shear and load, every e
FIG4_RUN = RUNS.get(FIGURES.get("fig4"))
STRESS_ROUTE = [summary_of(key) for key in study_runs("couette")
                if FIG4_RUN is not None and (RUNS[key].U, RUNS[key].P_ext) == (FIG4_RUN.U, FIG4_RUN.P_ext)]


localrules:
    angles,
    angles_figure,



rule angles:
    input:
        chute=lambda wildcards: study_summaries("chute"),
        couette=STRESS_ROUTE,
    output:
        report(f"{ROOT}/tables/{ANGLES}", caption="../report/angles.rst", category="5. Tables"),
    log:
        f"{ROOT}/logs/tables/angles.log",
    run:
        from granflow_wf import atomic
        from granflow_wf.studies import angles

        runs = [os.path.dirname(f) for f in input.chute]
        couette = [os.path.dirname(f) for f in input.couette]
        atomic.to_csv(angles.angles_table(runs, couette), output[0])


# theta_m against the ramp rate, and theta_r's brackets
rule angles_figure:
    input:
        table=rules.angles.output,
        chute=lambda wildcards: study_summaries("chute"),
    output:
        report(f"{ROOT}/figures/angles.png", caption="../report/angles_figure.rst", category="3. Chute"),
    log:
        f"{ROOT}/logs/figures/angles.log",
    run:
        import pandas as pd

        from granflow_wf.studies import angles

        angles.figure(pd.read_csv(input.table[0]), [os.path.dirname(f) for f in input.chute], output[0])


TARGETS.extend([f"{ROOT}/tables/{ANGLES}", f"{ROOT}/figures/angles.png"] if study_runs("chute") else [])
