"""Part 2 of the cluster test (run.sh), in its copy of the repository: a simulation killed at its
time limit. Snakemake reports it with its SLURM log and its rule's log (which names the run's
LAMMPS log), goes on with the other run, resubmits the killed one with more time (the profile's
retries), and the new job resumes the run from its restart file.

    python tests/cluster/kill_and_resume.py SNAKEMAKE_COMMAND...

The limit is lowered to one minute (SLURM's least) with scontrol once the run has written a
restart file of its own; SLURM then ends the job as at any time limit (TIMEOUT).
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
#: two Couette runs of the smoke cell; the one to kill runs for minutes (1,500 (d/g)^1/2, about
#: 2 min at 110,000 steps/s, a restart file every 100, some 7 s), so that it is still running when it reaches
#: its cut limit: SLURM counts limits in whole minutes
RUNS = {"couette": [
    {"fixed": {"N": 150, "L": 15, "d_w": 2, "t_settle": 2, "t_shear": 1500, "t_dump": 5, "t_restart": 100},
     "sweep": {"e": [0.92], "P_ext": [24], "U": [5]}},
    {"fixed": {"N": 150, "L": 15, "d_w": 2, "t_settle": 2, "t_shear": 10, "t_dump": 0.5},
     "sweep": {"e": [0.92], "P_ext": [24], "U": [10]}}]}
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
    # the two runs' analyses: what a user's figures would wait for
    targets = [str(ROOT / "runs" / name / "summary.json") for name in (KILLED, OTHER)]
    command = [*snakemake, "--config", f"profile={PROFILE}", "max_ranks=2", "--", *targets]
    killed = ROOT / "runs" / KILLED
    with open("kill.log", "w") as log:
        snake = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 600
        # restart.a is the settled packing's state, copied in; restart.b is the run's own
        while not (killed / (RESTARTS[1] + CHECKSUM)).exists():
            if snake.poll() is not None or time.monotonic() > deadline:
                fail(f"{killed} wrote no restart file of its own: see {Path('kill.log').resolve()}")
            time.sleep(0.5)
        job = job_of(KILLED)
        if job is None:
            fail(f"no running SLURM job for {KILLED}")
        subprocess.run(["scontrol", "update", f"JobId={job}", "TimeLimit=1"], check=True)
        code = snake.wait(timeout=900)
    out = Path("kill.log").read_text()
    state = subprocess.run(["sacct", "-n", "-X", "-P", "-j", job, "-o", "State"], capture_output=True,
                           text=True).stdout.strip()
    if state != "TIMEOUT":
        fail(f"SLURM job {job} ended {state!r}, not at its time limit")
    if not re.search(rf"SLURM-job '{job}' failed, SLURM status is: 'TIMEOUT'", out):
        fail(f"Snakemake did not report SLURM job {job} as timed out: see {Path('kill.log').resolve()}")
    slurm_log = re.search(rf"\S*\.snakemake/slurm_logs/\S*/{job}\.log", out)
    rule_log = re.search(rf"\S*logs/simulate/runs/{KILLED}\.log", out)
    if not (slurm_log and rule_log):
        fail("Snakemake's error report names neither the SLURM log nor the rule's log")
    if str(killed / LOG) not in Path(rule_log.group(0).rstrip(",")).read_text():
        fail(f"the rule's log {rule_log.group(0)} does not name the run's LAMMPS log")
    if code != 0:
        fail(f"Snakemake exited {code}: the resubmitted job did not finish the run (see {Path('kill.log').resolve()})")
    if not (ROOT / "runs" / OTHER / DONE).exists():
        fail(f"{OTHER} did not finish")
    record = json.loads((killed / DONE).read_text())
    packing_step = RunDir(killed).derived["settle_steps"]
    if not record["resumed_from"] or record["resumed_from"]["step"] <= packing_step:
        fail(f"the resubmitted job did not resume {killed} from a restart file of its own: {record['resumed_from']}")
    if record["scheduler"]["job_id"] == job:
        fail(f"{killed} finished in the killed job {job}")
    RunDir(killed).verify()
    print(f"SLURM job {job} killed at its time limit and reported (logs {slurm_log.group(0)}, {rule_log.group(0)}); "
          f"SLURM job {record['scheduler']['job_id']} resumed the run from {record['resumed_from']['file']} at "
          f"step {record['resumed_from']['step']} and finished it")


if __name__ == "__main__":
    main(sys.argv[1:])
