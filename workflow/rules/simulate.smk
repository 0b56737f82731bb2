# One chain a run: render (params -> deck) -> simulate (deck -> raw outputs).


rule render:
    input:
        # a changed template renders the run again
        templates=template_files,
    output:
        deck=f"{ROOT}/runs/{{geometry}}/{{name}}/in.lammps",
        params=f"{ROOT}/runs/{{geometry}}/{{name}}/params.json",
    params:
        run=run_params,
    log:
        f"{ROOT}/logs/render/{{geometry}}/{{name}}.log",
    run:
        from granflow_wf import render

        render.render(params.run, os.path.dirname(output.deck))


rule simulate:
    input:
        deck=f"{ROOT}/runs/{{geometry}}/{{name}}/in.lammps",
    output:
        done=f"{ROOT}/runs/{{geometry}}/{{name}}/run.json",
    params:
        # the interpreter that runs Snakemake has granflow installed: no PATH needed
        python=sys.executable,
    log:
        f"{ROOT}/logs/simulate/{{geometry}}/{{name}}.log",
    threads: 1
    conda:
        "../envs/granflow.yaml"
    shell:
        # LAMMPS runs in its own process; its progress lines go to the log
        "'{params.python}' -m granflow_wf.cli run $(dirname {input.deck}) > {log} 2>&1"
