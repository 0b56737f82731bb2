# The collision geometry's verification of Eq. (1) (granflow_wf.geometries.collision.verification):
# every cross-check collision on every engine, and the table of e and the contact times.
from granflow_wf.geometries.collision import Collision, verification
from granflow_wf.params import DECK_ENGINES


localrules:
    validation_collisions,


rule collision:
    wildcard_constraints:
        case="|".join(verification.COLLISIONS),
    input:
        # the collision deck on every engine: a changed template or dialect runs them again
        templates=[os.path.relpath(t) for e in DECK_ENGINES for t in render.template_chain(Collision, e)],
    output:
        f"{ROOT}/validation/runs/collisions/{{case}}/{verification.CONTACTS}",
    params:
        python=sys.executable,
        run_dir=output_dir,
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
        CONDA_ENV
    shell:
        # each engine in its own run directory beside the contacts
        "{params.python:q} -m granflow_wf.geometries.collision.verification collision {wildcards.case:q}"
        " {params.run_dir:q} > {log:q} 2>&1"


rule validation_collisions:
    input:
        [f"{ROOT}/validation/runs/collisions/{case}/{verification.CONTACTS}" for case in verification.COLLISIONS],
    output:
        table=f"{ROOT}/validation/collisions.md",
        csv=report(f"{ROOT}/validation/collisions.csv", caption="report/collisions.rst", category="4. Validation"),
    log:
        f"{ROOT}/logs/validation/collisions.log",
    run:
        verification.collisions_report(input, output.table)


VALIDATION_TARGETS.append(f"{ROOT}/validation/collisions.md")
