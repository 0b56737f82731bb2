"""What a batch scheduler needs to know about the study's jobs: how long a run may take, and the
site settings that the SLURM profile (``workflow/profiles/slurm``) reads from the environment."""
from __future__ import annotations

import math
import os
import re

from .params import ParamError, Params

#: wall seconds per grain and step on one core, the slowest measured on a 2-core VM with both
#: cores busy (run.json wall time x ranks / (steps x N), over the paper study's runs): LAMMPS's
#: decks 0.08-0.11 µs at their median and 0.31 µs at the slowest; LIGGGHTS's chute decks 0.25 µs
#: (5,260 steps/s at 750 grains); the reference DEM 0.95 µs (1,409 steps/s at 750 grains)
GRAIN_STEP_SECONDS = {"lammps": 0.31e-6, "liggghts": 0.25e-6, "reference": 0.95e-6}
#: a time limit is this many times the estimate: cluster cores differ from the VM's, a rank's
#: share of the work is uneven, and a run killed at its limit costs a resubmission
RUNTIME_MARGIN = 3
#: the shortest limit asked for: a job's start (Python, LAMMPS, the in-job Snakemake) takes
#: seconds, and a limit of minutes gains nothing in the queue
MIN_RUNTIME_MINUTES = 10


def runtime_minutes(p: Params, ranks: int = 1, attempt: int = 1, engine: str | None = None) -> int:
    """The time limit (sbatch -t, minutes) for a run of ``p`` on ``ranks`` ranks: its steps at
    the measured cost per grain-step, times the margin; a retry (``attempt`` 2, 3) asks for
    that many times more."""
    seconds = p.total_steps() * p.N * GRAIN_STEP_SECONDS[engine or p.engine] / ranks
    return max(MIN_RUNTIME_MINUTES, math.ceil(RUNTIME_MARGIN * seconds / 60)) * attempt


#: the environment variables the SLURM profile takes the user's site settings from, and where a
#: user finds their values
SITE_SETTINGS = {
    "GRANFLOW_SLURM_ACCOUNT": "the account your jobs are charged to (sacctmgr -nP show assoc user=$USER "
                              "format=account lists yours)",
    "GRANFLOW_SLURM_PARTITION": "the partition for the jobs (sinfo -s lists them)",
}


def check_environment(resources: list[str] | None) -> None:
    """Refuse a resource setting (``name=value``, from a profile) that names an environment
    variable that is not set: Snakemake would pass ``$NAME`` to sbatch as the value. An empty
    value is allowed: it leaves the choice to the scheduler plugin, which says so."""
    for setting in resources or []:
        for name in re.findall(r"\$\{?([A-Za-z_][A-Za-z0-9_]*)", setting):
            if name not in os.environ:
                what = SITE_SETTINGS.get(name, "a value the profile reads from the environment")
                raise ParamError(f"the resource setting {setting!r} needs the environment variable {name}, which is "
                                 f"not set: export {name}=... with {what}, or {name}= (empty) to let the SLURM "
                                 "plugin choose (workflow/profiles/slurm/README.md)")
