# Validate the config, and expand it into the study's runs (granflow_wf.study).
import sys

from snakemake.utils import validate

from granflow_wf import study


validate(config, "../schemas/config.schema.yaml")
RUNS = study.runs(config)


wildcard_constraints:
    geometry="[a-z]+",
    name="[A-Za-z0-9_.+-]+",


def run_params(wildcards):
    return RUNS[f"{wildcards.geometry}/{wildcards.name}"]


def all_runs():
    return [f"results/runs/{key}/run.json" for key in RUNS]
