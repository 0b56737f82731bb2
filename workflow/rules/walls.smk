# The wall study: every wall design against the slip criteria (granflow_wf.studies.walls).
from granflow_wf.studies.walls import TABLE as WALLS


localrules:
    walls,


rule walls:
    input:
        side_summaries("walls"),
    output:
        table=report(f"{ROOT}/tables/{WALLS}", caption="../report/walls.rst", category="5. Tables"),
        figure=report(f"{ROOT}/figures/walls.png", caption="../report/walls.rst", category="6. Walls"),
    log:
        f"{ROOT}/logs/tables/walls.log",
    run:
        from granflow_wf.studies import walls

        walls.write([os.path.dirname(f) for f in input], output.table, output.figure)
