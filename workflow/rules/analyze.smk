# analyze (raw outputs -> each geometry's profiles and numbers); each geometry's figures and tables
# are in its folder's rules.smk.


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
            [f"{ROOT}/runs/{_geometry}/{{name}}/{output}" for output in _cls.OUTPUTS.values()],
        params:
            python=sys.executable,
            run_dir=input_dir,
        log:
            f"{ROOT}/logs/analyze/{_geometry}/{{name}}.log",
        benchmark:
            f"{ROOT}/benchmarks/analyze_{_geometry}/{{name}}.tsv"
        # pandas over the dumps: seconds to a minute, and ~300 MB of dump at 7,500 grains
        resources:
            runtime=15,
            mem_mb=4000,
        conda:
            CONDA_ENV
        shell:
            "{params.python:q} -m granflow_wf.cli analyze {params.run_dir:q} > {log:q} 2>&1"
