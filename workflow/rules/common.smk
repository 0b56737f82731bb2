# Validate the config, and expand it into the study's runs (granflow_wf.study).
import os
import sys

from snakemake.utils import validate

from granflow_wf import render, study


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
    return [os.path.relpath(t) for t in render.template_chain(wildcards.geometry)]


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


def chute_summaries(wildcards=None):
    return [f"{ROOT}/runs/{key}/chute.json" for key in RUNS if key.startswith("chute/")]


def angle_couette_summaries(wildcards=None):
    """The stress route to theta_r: the Couette runs at the Fig. 4 shear (U = 33.5), both e."""
    return [f"{ROOT}/runs/{key}/summary.json" for key, p in RUNS.items()
            if key.startswith("couette/") and p.U == 33.5 and p.P_ext == 24]


def all_tables():
    return [f"{ROOT}/tables/angles.csv"] if chute_summaries() else []


def all_figures():
    names = [name for key, name in (("fig4", "fig4"), ("fig1", "fig1ab")) if key in FIGURES]
    if all_summaries():
        names += ["fig2", "fig5", "mu_I"]
    if "fig1c" in FIGURES:
        names.append("fig1c")
    if chute_summaries():
        names.append("chute_profiles")
    if "fig3" in FIGURES:
        names.append("fig3")
    if stickslip_summaries():
        names.append("stickslip_transition")
    return [f"{ROOT}/figures/{name}.png" for name in names]


def all_validation():
    return [f"{ROOT}/validation/{geometry}.md" for geometry in VALIDATION] + [f"{ROOT}/validation/collisions.md"]
