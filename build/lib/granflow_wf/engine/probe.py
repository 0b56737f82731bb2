"""The restart probe: the step a restart file holds, or None where the engine cannot read it.
LAMMPS reads it in a child process (``python -m granflow_wf.engine --probe FILE``), LIGGGHTS in
a tiny deck of its own; both print the step on a tagged line."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from .. import atomic
from ..rundir import RESTART_PROBE
from .lammps import lammps_module
from .liggghts import _liggghts

_PROBE_LINE = "granflow-step "


def restart_step(path: Path, dialect: str = "lammps") -> int | None:
    """The step a restart file holds, or None if the engine cannot read it (a file cut short by
    a kill while it was written, or damaged). It is read in a child process: a restart with a
    damaged header makes LAMMPS abort the whole process, which must not be the runner."""
    if dialect == "liggghts":
        return _liggghts_restart_step(path)
    try:
        out = subprocess.run([sys.executable, "-m", "granflow_wf.engine", "--probe", path.name], cwd=path.parent,
                             capture_output=True, text=True, errors="replace", timeout=120)
    except subprocess.TimeoutExpired:
        return None
    steps = [int(line[len(_PROBE_LINE):]) for line in out.stdout.splitlines() if line.startswith(_PROBE_LINE)]
    return steps[0] if out.returncode == 0 and steps else None


def _probe_main(name: str) -> int:
    """The child of :func:`restart_step`: read the restart file, print its step."""
    lmp = lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        lmp.command(f"read_restart {name}")
        print(f"{_PROBE_LINE}{int(lmp.extract_global('ntimestep'))}", flush=True)
        return 0
    except Exception:
        return 1
    finally:
        lmp.close()


def _liggghts_restart_step(path: Path) -> int | None:
    """The step of a LIGGGHTS restart file: a tiny deck reads it and prints its step."""
    probe = path.parent / RESTART_PROBE
    atomic.write_text(probe, f'atom_modify map array\nread_restart ${{file}}\nprint "{_PROBE_LINE}$(step)"\n')
    try:
        code, lines = _liggghts(path.parent, probe.name, {"file": path.name}, screen=False)
    finally:
        probe.unlink(missing_ok=True)
    steps = [int(line[len(_PROBE_LINE):]) for line in lines if line.startswith(_PROBE_LINE)]
    return steps[0] if code == 0 and steps else None

