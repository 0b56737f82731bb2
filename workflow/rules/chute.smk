# The chute (Fig. 1c): theta_m from raised angles, theta_r from lowered ones, steady flow at
# fixed angles; the angles table, with the stress route from the Couette boundary beside them.


rule analyze_chute:
    input:
        done=f"{ROOT}/runs/chute/{{name}}/run.json",
    output:
        summary=f"{ROOT}/runs/chute/{{name}}/chute.json",
    params:
        python=sys.executable,
    log:
        f"{ROOT}/logs/analyze/chute/{{name}}.log",
    conda:
        "../envs/granflow.yaml"
    shell:
        "'{params.python}' -m granflow_wf.cli analyze $(dirname {input.done}) > {log} 2>&1"


rule angles:
    input:
        chute=chute_summaries,
        couette=angle_couette_summaries,
    output:
        report(f"{ROOT}/tables/angles.csv", caption="../report/angles.rst", category="5. Tables"),
    log:
        f"{ROOT}/logs/tables/angles.log",
    run:
        from granflow_wf import atomic
        from granflow_wf.analysis import chute

        runs = [os.path.dirname(f) for f in input.chute]
        atomic.to_csv(chute.angles_table(runs, list(input.couette)), output[0])


rule fig1c:
    input:
        [f"{ROOT}/runs/{name}/chute.json" for name in FIGURES.get("fig1c", [])],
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

        figures.chute_profiles([os.path.dirname(f) for f in input], output[0])
