# The chute's figures: Fig. 1(c) from the runs the config's `figures` names, and the profiles of
# the fixed angles it selects.


localrules:
    fig1c,
    chute_profiles,


rule fig1c:
    input:
        [summary_of(name) for name in FIGURES.get("fig1c", [])],
    output:
        report(f"{ROOT}/figures/fig1c.png", caption="report/fig1c.rst", category="3. Chute"),
    log:
        f"{ROOT}/logs/figures/fig1c.log",
    run:
        from granflow_wf.geometries.chute import figures

        figures.fig1c([os.path.dirname(f) for f in input], output[0])


rule chute_profiles:
    input:
        lambda wildcards: study_summaries("chute"),
    output:
        report(f"{ROOT}/figures/chute_profiles.png", caption="report/chute_profiles.rst", category="3. Chute"),
    log:
        f"{ROOT}/logs/figures/chute_profiles.log",
    run:
        from granflow_wf.geometries.chute import figures

        figures.chute_profiles([os.path.dirname(f) for f in input], output[0], **FIGURES["chute_profiles"])


TARGETS.extend([f"{ROOT}/figures/{name}.png" for name in ("fig1c", "chute_profiles") if name in FIGURES])
