# Validate the config, and expand it into the study's runs (granflow_wf.study).
import os
import shlex
import sys

from granflow_wf import cluster, render, study
from granflow_wf.geometries import GEOMETRIES


# the schema first: it refuses an unknown key before anything walks what the key holds
study.validate(config)
study.check_config_files(workflow.configfiles)
# a profile's site settings from the environment (the SLURM profile's account and partition)
cluster.check_environment(getattr(workflow.resource_settings.default_resources, "args", None))
# the runs of the study, plus the MPI check: one state point run on 1 and on 2 ranks
MPI_CHECK = study.mpi_check(config)
STUDY_RUNS = study.runs(config)
# the side studies' runs (the walls, grains of unequal size): simulated and analysed like the
# others, read only by their own tables
SIDE_STUDIES = {section: study.side_study(config, section) for section in study.SIDE_STUDIES}
# the time-step check: one state point at the paper's dt and at the profile's
DT_CHECK = study.dt_check(config)
RUNS = {**{k: p for runs in SIDE_STUDIES.values() for k, p in runs.items()}, **STUDY_RUNS, **MPI_CHECK["runs"],
        **DT_CHECK["runs"]}
RANKS = {**study.ranks(config), **MPI_CHECK["ranks"]}
# one settled packing per set of fields that runs share before their drive starts
PACKINGS = study.packings(RUNS)
VALIDATION = study.validation(config)
FIGURES = study.figures(config)
# each profile writes to its own directory, so that profiles never share a run
ROOT = study.root(config)
# the environment of every shell job under --software-deployment-method conda, by an absolute path,
# since a geometry's rules live in its folder of the package
CONDA_ENV = os.path.join(workflow.basedir, "workflow", "envs", "granflow.yaml")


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
#: or parameters changed) starts over. Every rule's shell command quotes what it interpolates
#: (Snakemake's :q is shlex.quote, a list's words one by one): a path, a resource or a setting
#: stays one argument whatever it holds (tests/test_injection.py plants a quote in each)
RENDER = "{params.python:q} -m granflow_wf.cli render {params.args:q} --out {params.run_dir:q} --overwrite > {log:q} 2>&1"


def output_dir(wildcards, output):
    """A run's directory, as a rule's param: the folder of its first output."""
    return os.path.dirname(output[0])


def input_dir(wildcards, input):
    """A run's directory, as a rule's param: the folder of its first input."""
    return os.path.dirname(input[0])


def render_args(p):
    """`granflow render`'s arguments for a run's parameters ``p``: its geometry, and its
    settings, each checked by its params class already (numbers and plain tokens; quoted all
    the same, by the command's :q)."""
    return [p.geometry] + [f"--set={k}={v}" for k, v in p.settings().items()]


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


def outputs_of(key):
    """A run's geometry's OUTPUTS (a run's key is GEOMETRY/NAME)."""
    geometry, _, _ = key.partition("/")
    return GEOMETRIES[geometry].OUTPUTS


def analysis_outputs(key):
    """What a run's analysis writes (its geometry's OUTPUTS), in the run directory."""
    return [f"{ROOT}/runs/{key}/{name}" for name in outputs_of(key).values()]


def summary_of(key):
    """A run's numbers: its geometry's OUTPUTS["summary"], in the run directory."""
    return f"{ROOT}/runs/{key}/{outputs_of(key)['summary']}"


def study_runs(geometry):
    """The keys of a geometry's runs of the study (not the MPI check's, nor the wall study's)."""
    return [key for key, p in STUDY_RUNS.items() if p.geometry == geometry]


def study_summaries(geometry):
    """A geometry's runs of the study, by their numbers (``summary_of``)."""
    return [summary_of(key) for key in study_runs(geometry)]


def side_summaries(section):
    """A side study's runs, by their numbers (``summary_of``)."""
    return [summary_of(key) for key in SIDE_STUDIES[section]]


def study_analyses():
    """Every analysis of the study's runs, whatever their geometry: a new geometry's runs are
    analysed too (the side studies' and the MPI check's belong to `beyond`)."""
    return [f for key in STUDY_RUNS for f in analysis_outputs(key)]


#: the figures and tables of the study: each geometry's rules.smk, and each study's rules, add theirs
TARGETS = []
#: the checks of the engines and of Eq. (1) (`snakemake validation`): the rules that make them add them
VALIDATION_TARGETS = []
#: what `snakemake beyond` makes besides the side studies (the MPI check)
BEYOND_TARGETS = []


def all_side_studies():
    """Each side study's table and figure, named after its section."""
    return [f"{ROOT}/{kind}/{section}.{ext}" for section, runs in SIDE_STUDIES.items() if runs
            for kind, ext in (("tables", "csv"), ("figures", "png"))]
