# The angles table (granflow_wf.studies.angles): the chute's theta_m and theta_r, with the stress
# route from the Couette boundary beside them.
from granflow_wf.studies.angles import TABLE as ANGLES


def stress_route_summaries(wildcards=None):
    """The stress route to theta_r: the Couette runs at the Fig. 4 shear and load, every e."""
    fig4 = RUNS.get(FIGURES.get("fig4"))
    return [summary_of(key) for key in study_runs("couette")
            if fig4 is not None and (RUNS[key].U, RUNS[key].P_ext) == (fig4.U, fig4.P_ext)]


localrules:
    angles,



rule angles:
    input:
        chute=lambda wildcards: study_summaries("chute"),
        couette=stress_route_summaries,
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


TARGETS.extend([f"{ROOT}/tables/{ANGLES}"] if study_runs("chute") else [])
