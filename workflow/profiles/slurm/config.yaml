# granflow on a SLURM cluster: Snakemake 9 with snakemake-executor-plugin-slurm (checked
# against plugin 2.8.0, jobstep plugin 0.6.1). Run from the repository root:
#
#     snakemake --profile workflow/profiles/slurm
#
# Each key is a Snakemake command-line option without its leading "--"; an option given on
# the command line replaces the whole key here. See README.md beside this file.

# Submit every job with sbatch, except the Snakefile's `localrules` (the small rules, below).
executor: slurm

# The most MPI ranks a run may ask for. Without it the config check caps ranks at the cores of
# the host that runs Snakemake (the login node); set it to the cores of one compute node. A
# --config on the command line replaces this whole key: repeat max_ranks there.
config:
  - max_ranks=64

# How the plugin asks for the jobs' states. Its default, sacct, needs SLURM's accounting
# (slurmdbd). On a cluster without it (`sacct` says "Slurm accounting storage is disabled"),
# uncomment this line: otherwise plugin 2.8.0 loses every job after five failed queries and
# waits forever on "No active jobs" (measured). squeue keeps a finished job for MinJobAge
# (300 s by default), long enough to see how it ended.
# slurm-status-command: squeue

# How many SLURM jobs may be queued or running at once. The paper study has about 100 LAMMPS
# jobs (runs and their settled packings). Lower this if your cluster caps jobs per user
# (MaxSubmitJobs).
jobs: 100

# Cores on the submit host for the local rules (render, figures, tables: seconds each).
local-cores: 1

# Seconds to wait for a finished job's outputs to show up on the submit host. NFS and
# Lustre metadata can lag a job's end by tens of seconds; 5 s, the default, is too short.
latency-wait: 60

# Resubmit a failed job up to twice, with `attempt` = 2 and 3 (runtime expressions below
# grow with it). A simulate job killed at its time limit keeps its restart files (they are
# not declared outputs), and `granflow run` continues from the last one. A run that fails
# for a physical reason (lost atoms) fails again within seconds of its restart.
retries: 2

# A failed run (e.g. lost atoms) must not stop the other independent runs. Its log names it.
keep-going: true

# If this Snakemake process was killed (e.g. the login session ended), run unfinished jobs
# again instead of refusing to start. A simulate job continues from its restart files.
rerun-incomplete: true

# Print every shell command, so that a job's SLURM log shows the exact granflow call.
printshellcmds: true

# Resources for every job that sets nothing else: the short rules. Snakemake starts from
# its own defaults (mem_mb from input size, disk_mb, tmpdir); these entries replace those
# of the same name.
default-resources:
  # Your site's settings, from the environment where Snakemake starts (the workflow stops with
  # a message naming the variable when one is not set): export GRANFLOW_SLURM_ACCOUNT and
  # GRANFLOW_SLURM_PARTITION, or write the values here instead. An empty value leaves the
  # choice to the plugin: it guesses the account from your recent jobs (sacct) and takes the
  # partition that `sinfo` marks with "*", with a warning.
  slurm_account: "'$GRANFLOW_SLURM_ACCOUNT'"
  slurm_partition: "'$GRANFLOW_SLURM_PARTITION'"
  # Wall time in minutes (sbatch -t) for a job that sets none. render, the figures and the
  # tables run on this host; the simulations ask for their own, from their steps.
  runtime: 10
  # Memory in MB (sbatch --mem). A granflow process with LAMMPS loaded needs ~60 MB, and the
  # figure modules (pandas, matplotlib, MDAnalysis) ~150 MB.
  mem_mb: 1000

# Per-rule resources (--set-resources RULE:RESOURCE=VALUE). Snakemake ignores a rule named
# here that the workflow lacks, without a warning: check spellings.
set-resources:
  # The LAMMPS runs, and the settle-only packings that they start from (kind "packings", the
  # same rule). Their time limit comes from the rule: the run's steps x grains at the slowest
  # cost per grain-step measured (granflow_wf/cluster.py), times 3, at least 10 min, and twice,
  # then three times that on a retry (a run killed at its limit continues from its last restart
  # file). Each run's MPI ranks come from its config block (`ranks`, default 1) through the
  # rule's `tasks` resource and threads, not from here.
  simulate:
    # sbatch --mem-per-cpu. With one CPU per rank this grows with the ranks (each rank is a
    # separate Python process with LAMMPS loaded). It takes precedence over mem_mb.
    mem_mb_per_cpu: 1000
    # The rule sets threads = ranks, and the plugin passes threads as --cpus-per-task; with
    # --ntasks = ranks as well, a job would ask for ranks x ranks cores. One CPU per MPI task.
    cpus_per_task: 1
    # sbatch --nodes=1: all ranks on one node. The runs are small (750 or 7,500 grains), and
    # ranks on one node need no interconnect.
    nodes: 1
    # The MPI launcher `granflow run --mpi` uses when ranks > 1. A plain `srun` starts the
    # mpich wheel's ranks as separate 1-rank copies unless the cluster's MpiDefault gives them
    # a PMI (measured on Slurm 22.05 with MpiDefault=none); --mpi=pmi2 does, and granflow
    # refuses to run when the ranks do not form one job. `threads` stands for the ranks here
    # because resource expressions can read threads but not tasks. The value is empty for one
    # rank because the plugin treats any non-empty `mpi` as an MPI job, and it rejects an MPI
    # job with tasks = 1 ("For MPI jobs, 'tasks' must be greater than 1."). Snakemake caps
    # threads at --cores: do not pass --cores or --max-threads below the largest `ranks`. A
    # dry run sets --cores 1, so it shows mpi= for every run; add --cores 64 to see the real
    # values. On MPI jobs, see README.md.
    mpi: "'srun --mpi=pmi2' if threads > 1 else ''"
  # The reference DEM of the validation: pure Python, one core. Its time limit comes from its
  # steps, like simulate's; it cannot resume, so a retry starts over with more time.
  simulate_validation:
    mem_mb: 2000

# The collision checks (28 cases, seconds each) go to the queue as one job, not 28.
group-components:
  collisions: 28

# Small rules. render, render_validation, the figures and tables, the validation reports,
# mpi_check and summary take seconds: the Snakefile declares them `localrules`, so they run on
# this host (local-cores above) and never wait in the queue. The analyze rules (up to a
# minute, 4 GB, set in the rule) and the simulations are submitted.

# Other plugin options that exist in 2.8.0, if your site needs them:
# slurm-qos: "normal"              # sbatch --qos for every job
# slurm-reservation: "my_resv"     # sbatch --reservation
# slurm-logdir: "logs/slurm"       # default .snakemake/slurm_logs; kept 10 days
# slurm-keep-successful-logs: true # by default the SLURM log of a successful job is deleted
# Any other sbatch flag goes into the `slurm_extra` resource, e.g. under default-resources:
#   slurm_extra: "'--mail-type=FAIL'"
# The plugin refuses flags it sets itself (--time, --mem, --ntasks, --partition, ...).
