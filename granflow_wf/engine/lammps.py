"""LAMMPS in this process, through its ``lammps`` Python module.

The PyPI wheel's ``liblammps.so`` needs ``libmpi.so.12``, which the ``mpich`` wheel installs
in ``<venv>/lib``, outside the loader's search path. :func:`lammps_module` preloads it with
``RTLD_GLOBAL`` before importing ``lammps``, so neither a user nor Snakemake has to set
``LD_LIBRARY_PATH``.
"""
from __future__ import annotations

import ctypes
import os
import signal
import sysconfig
import threading
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

from .. import atomic, stopping
from ..rundir import CHECKSUM, PACKING_STATE, RunDir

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
    """Run the deck in this process (on every rank, under MPI); the last step. On one rank, a
    SIGINT or SIGTERM stops it within a step (:class:`Interrupted`)."""
    lmp = lammps_module().lammps(cmdargs=args)
    try:
        with _inside(run_dir):
            run = RunDir(run_dir)
            # under MPI the ranks would stop at different steps, each on its own signal, and
            # wait on each other for ever: there the runner stops them (engine.mpi)
            if lmp.extract_setting("world_size") > 1 or threading.current_thread() is not threading.main_thread():
                return _deck(lmp, run, before, deck, run.series)
            return _interruptible(lmp, run, before, deck)
    finally:
        lmp.close()


def _deck(lmp, run: RunDir, before: list[str], deck: str, read_series) -> int:
    """The deck, and the stopping rule's shear after it (reading the series by ``read_series``)."""
    lmp.commands_list(before)
    lmp.file(deck)
    if stopping.checks(run.params):  # the deck stopped at the rule's first check
        return stopping.shear_until_precise(lmp, run.params, read_series)
    return int(lmp.extract_global("ntimestep"))


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal (SIGINT, Ctrl-C; or SIGTERM) at ``step``: its directory is
    left to resume from its last whole restart file."""

    def __init__(self, signum: int, step: int):
        super().__init__(f"{signal.Signals(signum).name} at step {step}")
        self.signum, self.step = signum, step


def _interruptible(lmp, run: RunDir, before: list[str], deck: str) -> int:
    """The deck in a thread of its own, so that this, the main thread, takes SIGINT and SIGTERM
    at once: a signal handler runs only between Python's bytecodes, never inside ``lmp.file``.
    The handler asks LAMMPS to stop (``force_timeout``: the run ends at its next step, and the
    deck's later runs are skipped); the stopping rule's loop stops at its next check."""
    stopped, result = [], {}

    def handler(signum, frame):
        stopped.append(signum)
        lmp.force_timeout()

    def read_series():
        if stopped:
            raise Interrupted(stopped[0], int(lmp.extract_global("ntimestep")))
        return run.series()

    def work():
        try:
            result["steps"] = _deck(lmp, run, before, deck, read_series)
        except BaseException as err:  # handed to the main thread, which raises it
            result["error"] = err

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        worker = threading.Thread(target=work, name="lammps")
        worker.start()
        while worker.is_alive():
            worker.join(0.1)
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
    if stopped:
        # after the stop the deck went on past its skipped runs to its final restart: a state
        # of an unfinished run, which no packing may start from
        for name in (PACKING_STATE, PACKING_STATE + CHECKSUM):
            (run / name).unlink(missing_ok=True)
        raise Interrupted(stopped[0], int(lmp.extract_global("ntimestep")))
    if "error" in result:
        raise result["error"]
    return result["steps"]
