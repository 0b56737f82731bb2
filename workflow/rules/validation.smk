# The engines against each other (granflow_wf.studies.validation): LAMMPS's deck on LAMMPS and on
# the reference DEM (the same run directory), the LIGGGHTS deck of the same state point on
# LIGGGHTS, once a seed; then a table of each pair and a figure in results/PROFILE/validation/.
# And the MPI check: one state point on 1 and on 2 ranks; and the time-step check: one state point
# at the paper's dt and at the profile's.


localrules:
    validation,
    render_validation,
    validation_report,
    mpi_check,
    dt_check,



rule render_validation:
    input:
        templates=template_files,
    output:
        deck=f"{ROOT}/validation/runs/{{geometry}}/{{engine}}/{{name}}/in.lammps",
    params:
        run=validation_params,
        python=sys.executable,
        args=lambda wildcards: render_args(validation_params(wildcards)),
        run_dir=output_dir,
    log:
        f"{ROOT}/logs/render_validation/{{geometry}}/{{engine}}/{{name}}.log",
    conda:
        CONDA_ENV
    shell:
        RENDER


rule simulate_validation:
    input:
        deck=f"{ROOT}/validation/runs/{{geometry}}/{{engine}}/{{name}}/in.lammps",
    output:
        done=f"{ROOT}/validation/runs/{{geometry}}/{{engine}}/{{name}}/run.json",
    params:
        python=sys.executable,
        run_dir=input_dir,
    log:
        f"{ROOT}/logs/simulate_validation/{{geometry}}/{{engine}}/{{name}}.log",
    benchmark:
        f"{ROOT}/benchmarks/simulate_validation/{{geometry}}/{{engine}}/{{name}}.tsv"
    threads: 1
    resources:
        runtime=lambda wildcards, attempt: cluster.runtime_minutes(validation_params(wildcards), 1, attempt, wildcards.engine),
    conda:
        CONDA_ENV
    shell:
        "{params.python:q} -m granflow_wf.cli run {params.run_dir:q} --engine {wildcards.engine:q} > {log:q} 2>&1"


rule validation_report:
    wildcard_constraints:
        # no validation in the profile: a pattern that matches no name ("" would match any)
        geometry="|".join(VALIDATION) or "(?!)",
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
        from granflow_wf.studies import validation

        validation.report(params.spec, [os.path.dirname(f) for f in input], output.table)


rule mpi_check:
    input:
        [summary_of(key) for key in MPI_CHECK["runs"]],
    output:
        table=f"{ROOT}/validation/mpi.md",
        csv=report(f"{ROOT}/validation/mpi.csv", caption="../report/mpi.rst", category="4. Validation"),
    log:
        f"{ROOT}/logs/validation/mpi.log",
    run:
        from granflow_wf.studies import validation

        validation.ranks_report(MPI_CHECK, [os.path.dirname(f) for f in input], output.table)


rule dt_check:
    input:
        [summary_of(key) for key in DT_CHECK["runs"]],
    output:
        table=f"{ROOT}/validation/dt.md",
        csv=report(f"{ROOT}/validation/dt.csv", caption="../report/dt.rst", category="4. Validation"),
    log:
        f"{ROOT}/logs/validation/dt.log",
    run:
        from granflow_wf.studies import validation

        validation.dt_report(DT_CHECK, [os.path.dirname(f) for f in input], output.table)


VALIDATION_TARGETS.extend([f"{ROOT}/validation/{geometry}.md" for geometry in VALIDATION])
# the study's own time step holds only with its check
VALIDATION_TARGETS.extend([f"{ROOT}/validation/dt.md"] if DT_CHECK["runs"] else [])
BEYOND_TARGETS.extend([f"{ROOT}/validation/mpi.md"] if MPI_CHECK["runs"] else [])
