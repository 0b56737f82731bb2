"""LIGGGHTS, as a subprocess of the ``liggghts`` executable: a deck in the LIGGGHTS dialect
(LIGGGHTS has no Python module). It runs on one rank, and dies with the runner."""
from __future__ import annotations

import ctypes
import os
import shutil
import signal
import subprocess
from pathlib import Path

from .. import atomic
from ..rundir import LAUNCH_DECK, LOG

#: LIGGGHTS runs as a subprocess of a small deck (LAUNCH_DECK) that opens the log, says where it
#: starts, includes the run's deck and reports the last step
_LIGGGHTS_STEPS = "granflow-liggghts: last step "


def liggghts_executable() -> str:
    found = shutil.which("liggghts")
    if not found:
        raise RuntimeError("a LIGGGHTS deck needs the liggghts executable, which is not on PATH "
                           "(Debian and Ubuntu: apt-get install liggghts; docs/model.md, the LIGGGHTS dialect)")
    return found


def _die_with_parent() -> None:
    """In the child, before exec: a runner killed with SIGKILL must not leave LIGGGHTS writing
    into the run directory that the next attempt resumes (Linux prctl PR_SET_PDEATHSIG)."""
    ctypes.CDLL(None).prctl(1, signal.SIGKILL)


def _one_rank_environment() -> dict[str, str]:
    """The environment of a LIGGGHTS process, which runs on one rank: without the batch
    system's variables. Debian's LIGGGHTS is built on Open MPI, which reads SLURM_* inside a
    SLURM job step as a direct launch by srun, and with no PMI support it aborts in MPI_Init."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "PMI_", "PMIX_"))}
    return {**env, "OMP_NUM_THREADS": "1"}


def _liggghts(run_dir: Path, deck: str, variables: dict[str, str], screen: bool) -> tuple[int, list[str]]:
    """Run ``liggghts -in deck`` in ``run_dir``; its return code and its screen lines. Unbuffered
    (stdbuf), because LIGGGHTS's MPI_Abort on an ERROR throws away buffered output."""
    cmd = [liggghts_executable(), "-in", deck, "-log", "none", "-echo", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, v]
    if shutil.which("stdbuf"):
        cmd = ["stdbuf", "-o0", "-e0", *cmd]
    lines = []
    # LIGGGHTS echoes what it reads, a damaged restart's bytes too: undecodable bytes are replaced
    with subprocess.Popen(cmd, cwd=run_dir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          errors="replace", env=_one_rank_environment(), preexec_fn=_die_with_parent) as proc:
        for line in proc.stdout:
            lines.append(line)
            if screen:
                print(line, end="", flush=True)
    return proc.returncode, lines


def _execute_liggghts(run_dir: Path, restart: str | None, before: list[str], deck: str, screen: bool) -> int:
    """Run the deck with the liggghts executable, from the restart file ``restart`` if it
    resumes; the last step. LIGGGHTS's own ERROR line becomes the error."""
    resumes = restart is not None
    launch = ["log             " + LOG + (" append" if resumes else ""), *before, f"include         {deck}",
              f'print           "{_LIGGGHTS_STEPS}$(step)"']
    atomic.write_text(run_dir / LAUNCH_DECK, "\n".join(launch) + "\n")
    code, lines = _liggghts(run_dir, LAUNCH_DECK, {"restart": restart} if resumes else {}, screen)
    errors = [line.strip() for line in lines if line.startswith("ERROR")]
    steps = [int(line[len(_LIGGGHTS_STEPS):]) for line in lines if line.startswith(_LIGGGHTS_STEPS)]
    if code != 0 or errors or not steps:
        raise RuntimeError(errors[0] if errors else f"liggghts exited with status {code} before its last step")
    return steps[-1]


