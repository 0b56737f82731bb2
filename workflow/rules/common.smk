# Validate the config, and expand it into the study's runs (granflow_wf.study).
import os
import shlex
import sys

from granflow_wf import cluster, render, study, validation
from granflow_wf.geometries import GEOMETRIES
from granflow_wf.params import DECK_ENGINES


study.check_yaml_numbers(workflow.configfiles)
study.validate(config)
# a profile's site settings from the environment (the SLURM profile's account and partition)
cluster.check_environment(getattr(workflow.resource_settings.default_resources, "args", None))
# the runs of the study, plus the MPI check: one state point run on 1 and on 2 ranks
MPI_CHECK = study.mpi_check(config)
STUDY_RUNS = study.runs(config)
# the side studies' runs (the walls, grains of unequal size): simulated and analysed like the
# others, read only by their own tables
SIDE_STUDIES = {section: study.side_study(config, section) for section in study.SIDE_STUDIES}
RUNS = {**{k: p for runs in SIDE_STUDIES.values() for k, p in runs.items()}, **STUDY_RUNS, **MPI_CHECK["runs"]}
RANKS = {**study.ranks(config), **MPI_CHECK["ranks"]}
# one settled packing per set of fields that runs share before their drive starts
PACKINGS = study.packings(RUNS)
VALIDATION = study.validation(config)
FIGURES = study.figures(config)
# each profile writes to its own directory, so that profiles never share a run
ROOT = study.root(config)


wildcard_constraints:
    kind="runs|packings",
    geometry="|".join(GEOMETRIES),
    name="[A-Za-z0-9_.+-]+",
    engine="lammps|liggghts|reference",


def template_files(wildcards):
    """The templates a run's deck comes from, its engine's dialect included."""
    p = validation_params(wildcards) if hasattr(wildcards, "engine") else run_params(wildcards)
    return [os.path.relpath(t) for t in render.template_chain(type(p), p.engine)]


def run_params(wildcards):
    return (RUNS if wildcards.kind == "runs" else PACKINGS)[f"{wildcards.geometry}/{wildcards.name}"]


def run_derived(wildcards):
    """What the deck is rendered from besides the fields: a change in granflow_wf's model or
    derived values renders the run again (Snakemake compares a rule's params between runs)."""
    return run_params(wildcards).derived()


#: the render rules' command: in a process of its own, not a run: block, which Snakemake runs
#: by parsing the whole study again (10 s a job, measured); a run rendered again (its template
#: or parameters changed) starts over
RENDER = "'{params.python}' -m granflow_wf.cli render {params.args} --out $(dirname {output.deck}) --overwrite > {log} 2>&1"


def render_args(p):
    """`granflow render`'s arguments for a run's parameters ``p``: its geometry, and its
    settings, each checked by its params class already (numbers and plain tokens; quoted all
    the same)."""
    return " ".join([p.geometry] + [shlex.quote(f"--set={k}={v}") for k, v in p.settings().items()])


def run_packing(wildcards):
    """A run starts from its shared settled packing; a packing settles from its own data file."""
    if wildcards.kind == "packings":
        return []
    return [f"{ROOT}/packings/{study.packing_key(run_params(wildcards))}/run.json"]


def run_ranks(wildcards):
    return RANKS.get(f"{wildcards.geometry}/{wildcards.name}", 1) if wildcards.kind == "runs" else 1


def validation_params(wildcards):
    return VALIDATION[wildcards.geometry]["runs"][f"{wildcards.engine}/{wildcards.name}"]


def validation_runs(wildcards):
    return [f"{ROOT}/validation/runs/{wildcards.geometry}/{key}/run.json" for key in VALIDATION[wildcards.geometry]["runs"]]


def analysis_outputs(key):
    """What a run's analysis writes (its geometry's OUTPUTS), in the run directory."""
    return [f"{ROOT}/runs/{key}/{name}" for name in GEOMETRIES[key.split("/")[0]].OUTPUTS]


def study_runs(geometry):
    """The keys of a geometry's runs of the study (not the MPI check's, nor the wall study's)."""
    return [key for key, p in STUDY_RUNS.items() if p.geometry == geometry]


def side_summaries(section):
    """A side study's runs, by their analysis (a Couette run's summary.json, a chute's chute.json)."""
    return [analysis_outputs(key)[-1 if p.geometry == "couette" else 0] for key, p in SIDE_STUDIES[section].items()]


def couette_summaries(wildcards=None):
    """The Couette runs of the paper's figures and tables, by their summary.json."""
    return [analysis_outputs(key)[-1] for key in study_runs("couette")]


def stickslip_summaries(wildcards=None):
    return [analysis_outputs(key)[0] for key in study_runs("stickslip")]


def chute_summaries(wildcards=None):
    return [analysis_outputs(key)[0] for key in study_runs("chute")]


def stress_route_summaries(wildcards=None):
    """The stress route to theta_r: the Couette runs at the Fig. 4 shear and load, every e."""
    fig4 = RUNS.get(FIGURES.get("fig4"))
    return [analysis_outputs(key)[-1] for key in study_runs("couette")
            if fig4 is not None and (RUNS[key].U, RUNS[key].P_ext) == (fig4.U, fig4.P_ext)]


def all_analyses():
    """Every run's analysis, whatever its geometry: a new geometry's runs are analysed too."""
    return [f for key in RUNS for f in analysis_outputs(key)]


def all_tables():
    return [f"{ROOT}/tables/angles.csv"] if chute_summaries() else []


def all_side_studies():
    """Each side study's table and figure, named after its section."""
    return [f"{ROOT}/{kind}/{section}.{ext}" for section, runs in SIDE_STUDIES.items() if runs
            for kind, ext in (("tables", "csv"), ("figures", "png"))]


def all_figures():
    names = [name for key, name in (("fig4", "fig4"), ("fig1", "fig1ab")) if key in FIGURES]
    if couette_summaries():
        names += ["fig2", "fig5", "mu_I"]
    if "fig1c" in FIGURES:
        names.append("fig1c")
    if "chute_profiles" in FIGURES:
        names.append("chute_profiles")
    if "fig3" in FIGURES:
        names.append("fig3")
    if stickslip_summaries():
        names.append("stickslip_transition")
    return [f"{ROOT}/figures/{name}.png" for name in names]


def all_validation():
    mpi = [f"{ROOT}/validation/mpi.md"] if MPI_CHECK["runs"] else []
    return [f"{ROOT}/validation/{geometry}.md" for geometry in VALIDATION] + [f"{ROOT}/validation/collisions.md"] + mpi
