# The study against the paper: every number of SPEC.md's table next to ours, with a verdict.


rule summary:
    input:
        tables=rules.stress_curves.output,
        angles=all_tables(),
        collisions=rules.validation_collisions.output.csv,
        fig4=rules.fig4.input.summary,
        # beside it: Fig. 4c's smoothed P_xx
        fig4_profiles=[f.replace("summary.json", "profiles_paper.csv") for f in rules.fig4.input.summary],
        fig3=[f"{ROOT}/runs/{name}/stickslip.json" for name in FIGURES.get("fig3", [])[:1]],
    output:
        md=report(f"{ROOT}/summary.md", caption="../report/summary.rst", category="0. Summary"),
        csv=f"{ROOT}/summary.csv",
    log:
        f"{ROOT}/logs/summary.log",
    run:
        from granflow_wf.analysis import summary

        summary.write(output.md, input.tables[0], input.collisions, input.fig4[0], input.fig3)
