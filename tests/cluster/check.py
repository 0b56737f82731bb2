"""Check a study that ran through the SLURM profile against the scheduler's own accounting and
against the same profile run locally (`snakemake -j2`).

    python tests/cluster/check.py CLUSTER_ROOT LOCAL_ROOT

CLUSTER_ROOT and LOCAL_ROOT are two results/PROFILE directories. It checks that every run (the
simulations, the validation runs, the collisions) records the SLURM job it ran in, that sacct
shows each such job COMPLETED under the rule that ran it, that a 2-rank run ran as one 2-rank
MPI job inside its allocation, and that every file a deterministic run (one rank) and the
analyses wrote is identical to the local run's, byte for byte. Exits 1 with a list of what
failed.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

from granflow_wf import cluster
from granflow_wf.rundir import CHECKSUM, DONE, LOCK, LOG, PARAMS_FILE, REFERENCE_LOG, RESTARTS, SHA256, RunDir

#: what a run writes that depends on where and when it ran, not on its physics: its record
#: (wall time, job id, the packing's absolute path), the engines' logs (timings), the lock; and
#: the restart files, which a run rewrites as it goes. params.json is compared without its
#: versions (the git commit of a copy that is not a repository), and so without its own hash
_NOT_COMPARED = {DONE, LOG, REFERENCE_LOG, LOCK, *RESTARTS, *(name + CHECKSUM for name in RESTARTS)}


def _same(a: Path, b: Path) -> bool:
    if not b.exists():
        return False
    if a.name == PARAMS_FILE:
        return _comparable(a) == _comparable(b)
    if a.name.endswith(CHECKSUM):
        # a checksum names its file's hash and then its run's params.json hash, which covers the
        # versions (the git commit of a copy that is not a repository): the file's hash alone
        return a.read_text().split()[:1] == b.read_text().split()[:1]
    return a.read_bytes() == b.read_bytes()


def _comparable(params: Path) -> dict:
    record = json.loads(params.read_text())
    return {**record, "versions": None, SHA256: {k: v for k, v in record[SHA256].items() if k != PARAMS_FILE}}


def _runs(root: Path) -> list[Path]:
    return sorted(p.parent for p in root.glob("**/" + DONE))


def _minutes(limit: str) -> int | None:
    """sacct's Timelimit ([D-]HH:MM:SS) in minutes; None for a step (no limit of its own)."""
    m = re.fullmatch(r"(?:(\d+)-)?(\d+):(\d+):(\d+)", limit)
    return None if not m else int(m[1] or 0) * 1440 + int(m[2]) * 60 + int(m[3])


def _sacct(job_ids: list[str]) -> dict[str, list[dict]]:
    """sacct's rows (the job and its steps) for each job id."""
    out = subprocess.run(["sacct", "-n", "-P", "-j", ",".join(job_ids),
                          "-o", "JobID,State,NTasks,Timelimit,SubmitLine"],
                         capture_output=True, text=True, check=True).stdout
    rows: dict[str, list[dict]] = {}
    for line in out.splitlines():
        job, state, ntasks, limit, submitted = line.split("|", 4)
        # the plugin names the rule in sbatch's --comment (sacct stores comments only with
        # AccountingStoreFlags=job_comment; the submit line is always there)
        comment = re.search(r"--comment (\S+)", submitted)
        rows.setdefault(job.split(".")[0], []).append(dict(id=job, state=state, ntasks=ntasks, limit=_minutes(limit),
                                                           comment=comment.group(1) if comment else ""))
    return rows


def check(remote: Path, local: Path) -> list[str]:
    failures = []
    runs = _runs(remote)
    if not runs:
        return [f"{remote}: no finished run"]
    records = {d: json.loads((d / DONE).read_text()) for d in runs}
    jobs = {}
    for d, r in records.items():
        sched = r.get("scheduler")
        if not sched or sched.get("system") != "slurm":
            failures.append(f"{d}: its record names no SLURM job ({sched!r}): it did not run in one")
        else:
            jobs[d] = sched["job_id"]
    accounting = _sacct(sorted(set(jobs.values())))
    for d, job in jobs.items():
        rows = accounting.get(job)
        if not rows:
            failures.append(f"{d}: sacct knows no job {job}")
            continue
        head = rows[0]
        if head["state"] != "COMPLETED":
            failures.append(f"{d}: SLURM job {job} is {head['state']}")
        if not head["comment"].startswith(("rule_simulate", "rule_collisions")):
            failures.append(f"{d}: SLURM job {job} ran {head['comment']!r}, not a simulation rule")
        if head["comment"].startswith("rule_simulate_wildcards"):  # the time limit the rule asked for
            run = RunDir(d)
            engine = "reference" if (d / REFERENCE_LOG).exists() else run.params.engine
            want = cluster.runtime_minutes(run.params, records[d].get("ranks", 1), 1, engine)
            if head["limit"] != want:
                failures.append(f"{d}: SLURM job {job} had a time limit of {head['limit']} min, not {want}")
    mpi = [d for d, r in records.items() if r.get("ranks", 1) > 1]
    if not mpi:
        failures.append("no run on more than one rank: the MPI check did not run")
    for d in mpi:
        ranks = records[d]["ranks"]
        if f"on {ranks} procs" not in (d / LOG).read_text():
            failures.append(f"{d}: LAMMPS's log does not say 'on {ranks} procs'")
        steps = [row for row in accounting.get(jobs.get(d), []) if row["id"].split(".")[-1].isdigit()]
        if not any(row["ntasks"] == str(ranks) and row["state"] == "COMPLETED" for row in steps):
            failures.append(f"{d}: no completed step of {ranks} tasks in SLURM job {jobs.get(d)}: {steps}")
    compared = 0
    for d, r in records.items():
        if r.get("ranks", 1) > 1:
            continue  # the sums over ranks may be ordered differently: not deterministic
        twin = local / d.relative_to(remote)
        if not (twin / DONE).exists():
            failures.append(f"{d}: the local run has no {twin / DONE}")
            continue
        names = {p.name for p in d.iterdir() if p.is_file()} - _NOT_COMPARED
        for name in sorted(names):
            if not _same(d / name, twin / name):
                failures.append(f"{d / name}: differs from the local run's")
            compared += 1
    for table in sorted((remote / "tables").glob("*.csv")):
        twin = local / "tables" / table.name
        if not _same(table, twin):
            failures.append(f"{table}: differs from the local run's")
        compared += 1
    print(f"{len(runs)} runs in {len(set(jobs.values()))} SLURM jobs, {len(mpi)} on more than one rank; "
          f"{compared} files compared with the local run's")
    return failures


if __name__ == "__main__":
    failed = check(Path(sys.argv[1]), Path(sys.argv[2]))
    for f in failed:
        print("FAIL", f)
    sys.exit(1 if failed else 0)
