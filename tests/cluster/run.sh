#!/usr/bin/env bash
# The cluster test: the smoke profile through the SLURM profile on a real one-node SLURM cluster
# on this host, checked against SLURM's accounting and against the local smoke run.
#
#     tests/cluster/run.sh [LOCAL_ROOT]
#
# LOCAL_ROOT (default results/smoke) is the same profile run locally (`make smoke`); it must
# exist. Needs root (it installs slurm-wlm, munge, slurmdbd and mariadb-server from the Debian
# packages when they are missing, and starts their daemons). It works in a copy of the tracked
# files in a temporary directory (kept for a look when KEEP=1), and stops the daemons it started
# when it ends.
#  1. a part of the smoke DAG through `snakemake --profile workflow/profiles/slurm`, 66 of its
#     163 jobs: the MPI check, the validation on three engines, the collisions (one grouped job)
#     and the Couette stress curves with their runs and packings. It checks the executor, not the
#     physics, which the local smoke run has checked: every run in a SLURM job (check.py: the job
#     ids in the runs' records, sacct, the time limits, the 2-rank MPI run under srun, the
#     outputs identical to the local run's);
#  2. a simulation killed at its time limit: Snakemake reports it with its SLURM log and its own
#     log, finishes the rest, resubmits it with more time, and the new job resumes the run from
#     its restart file (kill_and_resume.py).
set -euo pipefail
REPO="$(cd "$(dirname "$0")/../.." && pwd)"
HERE="$REPO/tests/cluster"
PY="$REPO/.venv/bin/python"
LOCAL="$(cd "${1:-$REPO/results/smoke}" && pwd)"
say() { echo "[cluster test] $*"; }
start=$SECONDS

STARTED_HERE=0
[[ -s /run/local-slurm/slurmctld.pid ]] && kill -0 "$(cat /run/local-slurm/slurmctld.pid)" 2>/dev/null || STARTED_HERE=1
WORK="$(mktemp -d /tmp/granflow-cluster.XXXXXX)"
finish() {
  code=$?
  [[ $STARTED_HERE == 1 ]] && "$HERE/stop-local-slurm.sh"
  if [[ "${KEEP:-0}" == 1 ]]; then say "kept $WORK"; else rm -rf "$WORK"; fi
  say "$( ((code == 0)) && echo passed || echo FAILED) in $((SECONDS - start)) s"
  exit $code
}
trap finish EXIT
WITH_DBD=1 "$HERE/start-local-slurm.sh"

# the files git knows or would (a CI checkout, or a work tree with its changes), not the results
git -C "$REPO" ls-files -z --cached --others --exclude-standard | rsync -a --files-from=- --from0 "$REPO/" "$WORK/"
cd "$WORK"
export GRANFLOW_SLURM_ACCOUNT=local GRANFLOW_SLURM_PARTITION=debug
# --cores 2: the MPI check's 2-rank run keeps its 2 threads (Snakemake caps threads at --cores);
# a status check 5 s after a submission instead of 40: the smoke jobs take seconds
SLURM=("$REPO/.venv/bin/snakemake" --profile workflow/profiles/slurm --cores 2
       --slurm-init-seconds-before-status-checks 5)

say "1. a part of the smoke profile through SLURM"
TARGETS=(results/smoke/validation/mpi.md results/smoke/validation/couette.md
         results/smoke/validation/collisions.md results/smoke/tables/stress_vs_U.csv)
"${SLURM[@]}" "${TARGETS[@]}" --config profile=smoke max_ranks=2 > "$WORK/smoke.log" 2>&1 || { tail -40 "$WORK/smoke.log"; exit 1; }
"$PY" "$HERE/check.py" "$WORK/results/smoke" "$LOCAL"
say "1 passed at $((SECONDS - start)) s"

say "2. a run killed at its time limit, then resumed"
"$PY" "$HERE/kill_and_resume.py" "${SLURM[@]}"
