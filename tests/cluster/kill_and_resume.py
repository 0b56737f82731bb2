"""Part 2 of the cluster test (run.sh), in its copy of the repository: a simulation that the
scheduler kills (scancel, as at a time limit) is reported with its SLURM log and its own log,
which names LAMMPS's; the other run finishes (--keep-going); a rerun resumes the killed run from
its restart file.

    python tests/cluster/kill_and_resume.py SNAKEMAKE_COMMAND...
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import yaml

from granflow_wf.rundir import CHECKSUM, DONE, LOG, RESTARTS, RunDir

PROFILE = "cluster_kill"
#: two Couette runs of the smoke cell, long enough (tens of seconds) to be killed in the middle,
#: with a restart file every 2 (d/g)^1/2
RUNS = {"couette": {"fixed": {"N": 150, "L": 15, "d_w": 2, "t_settle": 2, "t_shear": 40, "t_dump": 0.5,
                              "t_restart": 2},
                    "sweep": {"e": [0.92], "P_ext": [24], "U": [5, 10]}}}
KILLED, OTHER = "couette/e0.92_P24_U5", "couette/e0.92_P24_U10"
ROOT = Path("results") / PROFILE


def fail(message: str) -> None:
    print(f"FAIL {message}")
    sys.exit(1)


def job_of(name: str) -> str | None:
    """The SLURM job id of the running simulation of ``name``, from its comment (the rule and
    its wildcards, which the plugin sets)."""
    out = subprocess.run(["squeue", "-h", "-t", "RUNNING", "-o", "%i|%k"], capture_output=True, text=True).stdout
    tag = "rule_simulate_wildcards_runs_" + name.replace("/", "_")
    return next((job for job, comment in (line.split("|", 1) for line in out.splitlines()) if comment == tag), None)


def main(snakemake: list[str]) -> None:
    config = yaml.safe_load(Path("config/config.yaml").read_text())
    config["profiles"][PROFILE] = {"runs": RUNS}
    Path("config/config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    command = [*snakemake, "--config", f"profile={PROFILE}", "max_ranks=2"]
    killed = ROOT / "runs" / KILLED
    with open("kill.log", "w") as log:
        first = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 600
        while not (killed / (RESTARTS[0] + CHECKSUM)).exists():  # a whole restart file is there
            if first.poll() is not None or time.monotonic() > deadline:
                fail(f"{killed} wrote no restart file before its end: see {Path('kill.log').resolve()}")
            time.sleep(0.5)
        job = job_of(KILLED)
        if job is None:
            fail(f"no running SLURM job for {KILLED}")
        subprocess.run(["scancel", job], check=True)
        code = first.wait(timeout=600)
    out = Path("kill.log").read_text()
    if code == 0:
        fail("Snakemake succeeded although a job was cancelled")
    if not re.search(rf"SLURM-job '{job}' failed, SLURM status is: 'CANCELLED'", out):
        fail(f"Snakemake did not report SLURM job {job} as cancelled")
    slurm_log = re.search(rf"\S*\.snakemake/slurm_logs/\S*/{job}\.log", out)
    rule_log = re.search(rf"\S*logs/simulate/runs/{KILLED}\.log", out)
    if not (slurm_log and rule_log):
        fail("Snakemake's error report names neither the SLURM log nor the rule's log")
    if str(killed / LOG) not in Path(rule_log.group(0).rstrip(",")).read_text():
        fail(f"the rule's log {rule_log.group(0)} does not name the run's LAMMPS log")
    if (killed / DONE).exists() or not (ROOT / "runs" / OTHER / DONE).exists():
        fail("--keep-going: the cancelled run must be unfinished and the other one finished")
    with open("resume.log", "w") as log:
        if subprocess.run(command, stdout=log, stderr=subprocess.STDOUT).returncode != 0:
            fail(f"the rerun failed: see {Path('resume.log').resolve()}")
    record = json.loads((killed / DONE).read_text())
    if not record["resumed_from"] or record["resumed_from"]["step"] <= 0:
        fail(f"the rerun did not resume {killed} from a restart file: {record['resumed_from']}")
    RunDir(killed).verify()
    print(f"SLURM job {job} cancelled and reported (logs {slurm_log.group(0)}, {rule_log.group(0)}); "
          f"the rerun resumed from {record['resumed_from']['file']} at step {record['resumed_from']['step']} "
          f"in SLURM job {record['scheduler']['job_id']}")


if __name__ == "__main__":
    main(sys.argv[1:])
