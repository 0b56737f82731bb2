# One chain a run: render (params -> deck) -> simulate (deck -> raw outputs). A settled packing
# (kind "packings") is a run of the same chain with the drive off; the runs that share it start
# from its final state (kind "runs").


localrules:
    render,


rule render:
    input:
        # a changed template renders the run again
        templates=template_files,
    output:
        deck=f"{ROOT}/{{kind}}/{{geometry}}/{{name}}/in.lammps",
        params=f"{ROOT}/{{kind}}/{{geometry}}/{{name}}/params.json",
    params:
        run=run_params,
        derived=run_derived,
        python=sys.executable,
        args=lambda wildcards: render_args(run_params(wildcards)),
        run_dir=output_dir,
    log:
        f"{ROOT}/logs/render/{{kind}}/{{geometry}}/{{name}}.log",
    benchmark:
        f"{ROOT}/benchmarks/render/{{kind}}/{{geometry}}/{{name}}.tsv"
    conda:
        CONDA_ENV
    shell:
        RENDER


rule simulate:
    input:
        deck=f"{ROOT}/{{kind}}/{{geometry}}/{{name}}/in.lammps",
        packing=run_packing,
    output:
        done=f"{ROOT}/{{kind}}/{{geometry}}/{{name}}/run.json",
    params:
        # the interpreter that runs Snakemake has granflow installed: no PATH needed
        python=sys.executable,
        run_dir=input_dir,
        packing=lambda wildcards, input: ["--packing", os.path.dirname(input.packing[0])] if input.packing else [],
        # the launcher is a resource that a user or a profile sets (--set-resources): quoted for
        # the shell, it stays one argument whatever it holds (an empty one, for one rank, too)
        mpi=lambda wildcards, resources: shlex.quote(resources.mpi),
        # what the config allows (max_ranks, or this machine's cores): granflow run refuses more
        max_ranks=study.max_ranks(config),
    log:
        f"{ROOT}/logs/simulate/{{kind}}/{{geometry}}/{{name}}.log",
    # the job's own wall and CPU time (its MPI ranks included), for benchmarks/study_breakdown.py
    benchmark:
        f"{ROOT}/benchmarks/simulate/{{kind}}/{{geometry}}/{{name}}.tsv"
    # an MPI run holds one core a rank
    threads: run_ranks
    resources:
        # MPI ranks (the SLURM executor plugin's name), and the launcher: srun on a cluster
        tasks=run_ranks,
        mpi="mpiexec",
        # a scheduler's time limit (minutes) from the run's steps at the measured speed
        runtime=lambda wildcards, attempt: cluster.runtime_minutes(run_params(wildcards), run_ranks(wildcards), attempt),
    conda:
        CONDA_ENV
    shell:
        # LAMMPS runs in its own process; its progress lines go to the log
        "{params.python:q} -m granflow_wf.cli run {params.run_dir:q} {params.packing:q}"
        " --ranks {resources.tasks:q} --max-ranks {params.max_ranks:q} --mpi {params.mpi} > {log:q} 2>&1"
