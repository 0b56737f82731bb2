"""LAMMPS on several MPI ranks: the runner starts ``mpi -n ranks python -m granflow_wf.engine
JOB_JSON``, and every rank runs the deck in-process; the ranks die with the runner."""
from __future__ import annotations

import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from .lammps import _execute, lammps_module
from .liggghts import _die_with_parent  # the same guard as LIGGGHTS's: a child that dies with the runner


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity: a scheduler's share of a node), at
    most one rank each: ranks that share a core wait on each other at every step."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


_STEPS_LINE = "granflow-mpi: last step "
_ERROR_LINE = "granflow-mpi: error: "


def mpi_launcher(ranks: int, mpi: str) -> list[str]:
    """The launcher's command line, its program found: the one beside this interpreter first,
    the mpich wheel's mpiexec, which matches the wheel's libmpi (a system mpiexec, e.g.
    OpenMPI's, cannot start it)."""
    launcher = shlex.split(mpi)
    found = launcher and (shutil.which(launcher[0], path=str(Path(sys.executable).parent)) or shutil.which(launcher[0]))
    if not found:
        raise RuntimeError(f"ranks = {ranks} needs the MPI launcher {mpi!r}, which is not on PATH "
                           "(the mpich wheel of the lammps[mpi] extra installs mpiexec)")
    return [found, *launcher[1:]]


def _execute_mpi(run_dir: Path, args: list[str], before: list[str], deck: str, ranks: int, mpi: str) -> int:
    """Run the deck under ``mpi -n ranks`` with the engine's ``__main__`` on every rank. The
    LAMMPS output passes through to ours; the last step and any error come back as tagged lines."""
    launcher = mpi_launcher(ranks, mpi)
    # the ranks watch this runner: when it is gone, however it ended, they stop (_watch_runner)
    job = json.dumps(dict(run_dir=str(run_dir), args=args, before=before, deck=deck, runner=os.getpid(),
                          ranks=ranks, mpi=mpi))
    cmd = [*launcher, "-n", str(ranks), sys.executable, "-m", "granflow_wf.engine", job]
    steps, error = None, None
    # one core a rank: Snakemake sets OMP_NUM_THREADS to the job's threads (= ranks)
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    # the launcher in a process group of its own, which dies with this runner: by SIGKILL from
    # the kernel if the runner is killed (PDEATHSIG), by the group's SIGTERM if it stops otherwise
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                          start_new_session=True, preexec_fn=_die_with_parent) as proc:
        try:
            for line in proc.stdout:
                if line.startswith(_STEPS_LINE):
                    steps = int(line[len(_STEPS_LINE):])
                elif line.startswith(_ERROR_LINE):
                    error = line[len(_ERROR_LINE):].strip()
                else:
                    print(line, end="", flush=True)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
                proc.wait()
    if proc.returncode != 0 or steps is None:
        raise RuntimeError(error or f"{' '.join(cmd[:3])} exited with status {proc.returncode}")
    return steps


def _watch_runner(pid: int, every: float = 0.5) -> None:
    """In each MPI rank: a thread that ends the rank once the runner that launched it is gone,
    so that no rank of a killed run goes on writing into the run directory that a rerun
    resumes. The lammps module calls LAMMPS through ctypes, which releases the GIL, so the
    thread runs while LAMMPS does."""
    def watch():
        while True:
            time.sleep(every)
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _mpi_rank_main(job: str) -> int:
    """One MPI rank of :func:`_execute_mpi`: LAMMPS splits the work over MPI_COMM_WORLD."""
    job = json.loads(job)
    _watch_runner(job["runner"])
    probe = lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    rank, size = probe.extract_setting("world_rank"), probe.extract_setting("world_size")
    probe.close()
    if size != job["ranks"]:
        # copies that each think they are the whole job would all write the same run directory
        print(f"{_ERROR_LINE}{job['mpi']!r} started {job['ranks']} separate copies of a {size}-rank job instead of "
              f"one {job['ranks']}-rank job: the launcher gave the ranks no process-management interface that "
              "the mpich wheel speaks. On SLURM, launch with 'srun --mpi=pmi2' (srun --mpi=list shows what "
              "the cluster offers)", flush=True)
        return 1
    try:
        steps = _execute(Path(job["run_dir"]), job["args"], job["before"], job["deck"])
    except Exception as err:
        if rank == 0:
            print(f"{_ERROR_LINE}{str(err).strip()}", flush=True)
        return 1
    if rank == 0:
        print(f"{_STEPS_LINE}{steps}", flush=True)
    return 0


