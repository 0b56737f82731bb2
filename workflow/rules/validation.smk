# The engines against each other: LAMMPS's deck on LAMMPS and on the reference DEM (the same run
# directory), the LIGGGHTS deck of the same state point on LIGGGHTS, once a seed; then a table of
# each pair and a figure in results/PROFILE/validation/.


rule render_validation:
    input:
        templates=template_files,
    output:
        deck=f"{ROOT}/validation/runs/{{geometry}}/{{engine}}/{{name}}/in.lammps",
    params:
        run=validation_params,
        python=sys.executable,
        args=lambda wildcards: render_args(validation_params(wildcards)),
    log:
        f"{ROOT}/logs/render_validation/{{geometry}}/{{engine}}/{{name}}.log",
    conda:
        "../envs/granflow.yaml"
    shell:
        RENDER


rule simulate_validation:
    input:
        deck=f"{ROOT}/validation/runs/{{geometry}}/{{engine}}/{{name}}/in.lammps",
    output:
        done=f"{ROOT}/validation/runs/{{geometry}}/{{engine}}/{{name}}/run.json",
    params:
        python=sys.executable,
    log:
        f"{ROOT}/logs/simulate_validation/{{geometry}}/{{engine}}/{{name}}.log",
    benchmark:
        f"{ROOT}/benchmarks/simulate_validation/{{geometry}}/{{engine}}/{{name}}.tsv"
    threads: 1
    resources:
        runtime=lambda wildcards, attempt: cluster.runtime_minutes(validation_params(wildcards), 1, attempt, wildcards.engine),
    conda:
        "../envs/granflow.yaml"
    shell:
        "'{params.python}' -m granflow_wf.cli run $(dirname {input.deck}) --engine {wildcards.engine} > {log} 2>&1"


rule validation_report:
    wildcard_constraints:
        geometry="|".join(VALIDATION),
    input:
        validation_runs,
    output:
        table=f"{ROOT}/validation/{{geometry}}.md",
        csv=report(f"{ROOT}/validation/{{geometry}}.csv", caption="../report/validation_table.rst", category="4. Validation"),
        figure=report(f"{ROOT}/validation/{{geometry}}_profiles.png", caption="../report/validation_profiles.rst", category="4. Validation"),
    params:
        spec=lambda wc: VALIDATION[wc.geometry],
    log:
        f"{ROOT}/logs/validation/{{geometry}}.log",
    run:
        from granflow_wf import validation

        validation.report(params.spec, [os.path.dirname(f) for f in input], output.table)


rule collision:
    wildcard_constraints:
        case="|".join(validation.COLLISIONS),
    input:
        # the collision deck on every engine: a changed template or dialect runs them again
        templates=[os.path.relpath(t) for e in DECK_ENGINES for t in render.template_chain(GEOMETRIES["collision"], e)],
    output:
        f"{ROOT}/validation/runs/collisions/{{case}}/{validation.CONTACTS}",
    params:
        python=sys.executable,
    log:
        f"{ROOT}/logs/validation/collisions/{{case}}.log",
    benchmark:
        f"{ROOT}/benchmarks/collision/{{case}}.tsv"
    # seconds each on three engines: on a cluster the profile bundles them into one job
    # (group-components), instead of one queue wait a case
    group:
        "collisions"
    resources:
        runtime=2,
    conda:
        "../envs/granflow.yaml"
    shell:
        # each engine in its own run directory beside the contacts
        "'{params.python}' -m granflow_wf.validation collision {wildcards.case} $(dirname {output}) > {log} 2>&1"


rule validation_collisions:
    input:
        [f"{ROOT}/validation/runs/collisions/{case}/{validation.CONTACTS}" for case in validation.COLLISIONS],
    output:
        table=f"{ROOT}/validation/collisions.md",
        csv=report(f"{ROOT}/validation/collisions.csv", caption="../report/collisions.rst", category="4. Validation"),
    log:
        f"{ROOT}/logs/validation/collisions.log",
    run:
        from granflow_wf import validation

        validation.collisions_report(input, output.table)


rule mpi_check:
    input:
        [f"{ROOT}/runs/{key}/summary.json" for key in MPI_CHECK["runs"]],
    output:
        table=f"{ROOT}/validation/mpi.md",
        csv=report(f"{ROOT}/validation/mpi.csv", caption="../report/mpi.rst", category="4. Validation"),
    log:
        f"{ROOT}/logs/validation/mpi.log",
    run:
        from granflow_wf import validation

        validation.ranks_report(MPI_CHECK, [os.path.dirname(f) for f in input], output.table)
