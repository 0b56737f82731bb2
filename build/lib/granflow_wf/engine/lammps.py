"""LAMMPS in this process, through its ``lammps`` Python module.

The PyPI wheel's ``liblammps.so`` needs ``libmpi.so.12``, which the ``mpich`` wheel installs
in ``<venv>/lib``, outside the loader's search path. :func:`lammps_module` preloads it with
``RTLD_GLOBAL`` before importing ``lammps``, so neither a user nor Snakemake has to set
``LD_LIBRARY_PATH``.
"""
from __future__ import annotations

import ctypes
import os
import sysconfig
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

from .. import atomic, stopping
from ..rundir import RunDir

_MPI_LIBRARY = "libmpi.so.12"


def _mpi_library() -> Path | None:
    """Where the mpich wheel put libmpi.so.12, if it is installed."""
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name == _MPI_LIBRARY:
            return Path(f.locate()).resolve()
    return None


_loaded = None


def lammps_module():
    """The ``lammps`` module, with the wheel's MPI library preloaded."""
    global _loaded
    if _loaded is None:
        lib = _mpi_library()
        if lib is not None and lib.exists():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        import lammps  # here, after the preload: liblammps.so loads libmpi.so.12 as it is imported

        _loaded = lammps
    return _loaded


#: the file in the environment's site-packages that preloads the MPI library at start-up
PRELOAD = "granflow-libmpi.pth"


def install_preload() -> Path | None:
    """Make a plain ``import lammps`` work in this environment, as LAMMPS's Python docs show it:
    a .pth file in site-packages (Python runs its import line at every start-up) that preloads
    the mpich wheel's libmpi.so.12, which liblammps.so needs and the loader cannot find. Returns
    the file, or None where the mpich wheel is not installed."""
    lib = _mpi_library()
    if lib is None or not lib.exists():
        return None
    path = Path(sysconfig.get_paths()["purelib"]) / PRELOAD
    atomic.write_text(path, f"import os, ctypes; os.path.exists({str(lib)!r}) and ctypes.CDLL({str(lib)!r}, "
                            "mode=ctypes.RTLD_GLOBAL)\n")
    return path


def lammps_version() -> int:
    lmp = lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        return lmp.version()
    finally:
        lmp.close()


@contextmanager
def _inside(run_dir: Path):
    """LAMMPS resolves the deck's file names against the working directory."""
    here = os.getcwd()
    os.chdir(run_dir)
    try:
        yield
    finally:
        os.chdir(here)


def _execute(run_dir: Path, args: list[str], before: list[str], deck: str) -> int:
    """Run the deck in this process (on every rank, under MPI); the last step."""
    lmp = lammps_module().lammps(cmdargs=args)
    try:
        with _inside(run_dir):
            lmp.commands_list(before)
            lmp.file(deck)
            run = RunDir(run_dir)
            if stopping.checks(run.params):  # the deck stopped at the rule's first check
                return stopping.shear_until_precise(lmp, run.params, run.series)
            return int(lmp.extract_global("ntimestep"))
    finally:
        lmp.close()

