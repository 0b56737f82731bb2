# Stick-slip (Fig. 3): each run's slips, Fig. 3, and the amplitude against U_sp.


rule fig3:
    input:
        [analysis_outputs(name)[0] for name in FIGURES.get("fig3", [])],
    output:
        report(f"{ROOT}/figures/fig3.png", caption="../report/fig3.rst", category="2. Stick-slip"),
    log:
        f"{ROOT}/logs/figures/fig3.log",
    run:
        from granflow_wf import figures

        runs = [os.path.dirname(f) for f in input]
        figures.fig3(runs[0], output[0], contrast=runs[1] if len(runs) > 1 else None)


rule stickslip_transition:
    input:
        stickslip_summaries,
    output:
        table=report(f"{ROOT}/tables/stickslip_transition.csv", caption="../report/stickslip_transition_table.rst", category="5. Tables"),
        figure=report(f"{ROOT}/figures/stickslip_transition.png", caption="../report/stickslip_transition.rst", category="2. Stick-slip"),
    log:
        f"{ROOT}/logs/tables/stickslip_transition.log",
    run:
        from granflow_wf import figures
        from granflow_wf.analysis import stickslip

        table = stickslip.write_transition([os.path.dirname(f) for f in input], output.table)
        figures.stickslip_transition(table, output.figure)
