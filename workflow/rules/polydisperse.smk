# The polydispersity study: the paper's claims about crystals against grains of unequal size
# (granflow_wf.studies.polydisperse).
from granflow_wf.studies.polydisperse import TABLE as POLYDISPERSE


localrules:
    polydisperse,


rule polydisperse:
    input:
        side_summaries("polydisperse"),
    output:
        table=report(f"{ROOT}/tables/{POLYDISPERSE}", caption="../report/polydisperse.rst", category="5. Tables"),
        figure=report(f"{ROOT}/figures/polydisperse.png", caption="../report/polydisperse.rst", category="7. Polydispersity"),
    log:
        f"{ROOT}/logs/tables/polydisperse.log",
    run:
        from granflow_wf.studies import polydisperse

        polydisperse.write([os.path.dirname(f) for f in input], output.table, output.figure)
