# The chute (Fig. 1c): theta_m from raised angles, theta_r from lowered ones, steady flow at
# fixed angles; the angles table, with the stress route from the Couette boundary beside them.


rule angles:
    input:
        chute=chute_summaries,
        couette=stress_route_summaries,
    output:
        report(f"{ROOT}/tables/angles.csv", caption="../report/angles.rst", category="5. Tables"),
    log:
        f"{ROOT}/logs/tables/angles.log",
    run:
        from granflow_wf import atomic
        from granflow_wf.analysis import chute

        runs = [os.path.dirname(f) for f in input.chute]
        couette = [os.path.dirname(f) for f in input.couette]
        atomic.to_csv(chute.angles_table(runs, couette), output[0])


rule fig1c:
    input:
        [analysis_outputs(name)[0] for name in FIGURES.get("fig1c", [])],
    output:
        report(f"{ROOT}/figures/fig1c.png", caption="../report/fig1c.rst", category="3. Chute"),
    log:
        f"{ROOT}/logs/figures/fig1c.log",
    run:
        from granflow_wf import figures

        figures.fig1_from_runs([os.path.dirname(f) for f in input], output[0])


rule chute_profiles:
    input:
        chute_summaries,
    output:
        report(f"{ROOT}/figures/chute_profiles.png", caption="../report/chute_profiles.rst", category="3. Chute"),
    log:
        f"{ROOT}/logs/figures/chute_profiles.log",
    run:
        from granflow_wf import figures

        figures.chute_profiles([os.path.dirname(f) for f in input], output[0], **FIGURES["chute_profiles"])
