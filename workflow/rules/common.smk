# Validate the config, and expand it into the study's runs (granflow_wf.study).
import sys

from snakemake.utils import validate

from granflow_wf import study


validate(config, "../schemas/config.schema.yaml")
RUNS = study.runs(config)
VALIDATION = study.validation(config)
FIGURES = study.figures(config)
# the paper profile writes to results/, any other beside it, so that profiles never share a run
ROOT = "results" if config["profile"] == "paper" else f"results/{config['profile']}"


wildcard_constraints:
    geometry="[a-z]+",
    name="[A-Za-z0-9_.+-]+",
    engine="lammps|reference",


def template_files(wildcards):
    return ["templates/base.lmp.j2", f"templates/{wildcards.geometry}.lmp.j2"]


def run_params(wildcards):
    return RUNS[f"{wildcards.geometry}/{wildcards.name}"]


def validation_params(wildcards):
    return VALIDATION[wildcards.geometry]["runs"][wildcards.name]


def validation_runs(wildcards):
    runs = VALIDATION[wildcards.geometry]["runs"]
    return [
        f"{ROOT}/validation/runs/{wildcards.geometry}/{engine}/{name}/run.json"
        for engine in ("lammps", "reference")
        for name in runs
    ]


def all_summaries(wildcards=None):
    return [f"{ROOT}/runs/{key}/summary.json" for key in RUNS if key.startswith("couette/")]


def stickslip_summaries(wildcards=None):
    return [f"{ROOT}/runs/{key}/stickslip.json" for key in RUNS if key.startswith("stickslip/")]


def all_figures():
    names = ["fig4", "fig1ab", "fig2", "fig5", "mu_I"]
    if "fig3" in FIGURES:
        names.append("fig3")
    if stickslip_summaries():
        names.append("stickslip_transition")
    return [f"{ROOT}/figures/{name}.png" for name in names]


def all_validation():
    return [f"{ROOT}/validation/{geometry}.md" for geometry in VALIDATION] + [f"{ROOT}/validation/collisions.md"]
