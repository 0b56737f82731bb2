# analyze (raw outputs -> each geometry's profiles and numbers), then the Couette figures.


# one rule a geometry that declares an analysis: its OUTPUTS, from granflow_wf.geometries
for _geometry, _cls in GEOMETRIES.items():
    if not _cls.OUTPUTS:
        continue

    rule:
        name:
            f"analyze_{_geometry}"
        input:
            done=f"{ROOT}/runs/{_geometry}/{{name}}/run.json",
        output:
            [f"{ROOT}/runs/{_geometry}/{{name}}/{output}" for output in _cls.OUTPUTS],
        params:
            python=sys.executable,
        log:
            f"{ROOT}/logs/analyze/{_geometry}/{{name}}.log",
        benchmark:
            f"{ROOT}/benchmarks/analyze_{_geometry}/{{name}}.tsv"
        # pandas over the dumps: seconds to a minute, and ~300 MB of dump at 7,500 grains
        resources:
            runtime=15,
            mem_mb=4000,
        conda:
            "../envs/granflow.yaml"
        shell:
            "'{params.python}' -m granflow_wf.cli analyze $(dirname {input.done}) > {log} 2>&1"


rule fig4:
    input:
        summary=[analysis_outputs(name)[-1] for name in [FIGURES.get("fig4")] if name],
    output:
        report(f"{ROOT}/figures/fig4.png", caption="../report/fig4.rst", category="1. Couette"),
    log:
        f"{ROOT}/logs/figures/fig4.log",
    run:
        from granflow_wf import figures

        figures.fig4_from_run(os.path.dirname(input.summary[0]), output[0])


rule fig1:
    input:
        [f"{ROOT}/runs/{name}/run.json" for name in FIGURES.get("fig1", [])],
    output:
        report(f"{ROOT}/figures/fig1ab.png", caption="../report/fig1ab.rst", category="1. Couette"),
    log:
        f"{ROOT}/logs/figures/fig1ab.log",
    run:
        from granflow_wf import figures

        figures.fig1_from_runs([os.path.dirname(f) for f in input], output[0])


rule stress_curves:
    input:
        couette_summaries,
    output:
        table=report(f"{ROOT}/tables/stress_vs_U.csv", caption="../report/stress_vs_U.rst", category="5. Tables"),
        runs=f"{ROOT}/tables/stress_vs_U_runs.csv",
        flow=report(f"{ROOT}/tables/flow_curves.csv", caption="../report/flow_curves.rst", category="5. Tables"),
        points=f"{ROOT}/tables/mu_I_points.csv",
        summary=f"{ROOT}/tables/rheology.json",
    log:
        f"{ROOT}/logs/tables/stress_curves.log",
    run:
        from granflow_wf.analysis import rheology

        rheology.write_tables([os.path.dirname(f) for f in input], os.path.dirname(output.table))


rule stress_figures:
    input:
        rules.stress_curves.output,
    output:
        fig2=report(f"{ROOT}/figures/fig2.png", caption="../report/fig2.rst", category="1. Couette"),
        fig5=report(f"{ROOT}/figures/fig5.png", caption="../report/fig5.rst", category="1. Couette"),
        mu_I=report(f"{ROOT}/figures/mu_I.png", caption="../report/mu_I.rst", category="1. Couette"),
    log:
        f"{ROOT}/logs/figures/stress_curves.log",
    run:
        from granflow_wf import figures

        figures.stress_figures(os.path.dirname(input[0]), output.fig2, output.fig5, output.mu_I)
