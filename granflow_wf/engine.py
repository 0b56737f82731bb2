"""Run a rendered deck in-process through the ``lammps`` Python module.

The PyPI wheel's ``liblammps.so`` needs ``libmpi.so.12``, which the ``mpich`` wheel installs
in ``<venv>/lib``, outside the loader's search path. :func:`lammps_module` preloads it with
``RTLD_GLOBAL`` before importing ``lammps``, so neither a user nor Snakemake has to set
``LD_LIBRARY_PATH``.

A run is finished when ``run.json`` exists beside the deck; files that LAMMPS writes while it
runs are partial until then and never count as a result.
"""
from __future__ import annotations

import ctypes
import json
import os
import time
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

from .render import DECK, load_params

LOG = "log.lammps"
DONE = "run.json"
_MPI_LIBRARY = "libmpi.so.12"


class RunError(RuntimeError):
    """A run that failed: carries LAMMPS's own message, the run directory and the parameters."""

    def __init__(self, run_dir: Path, message: str, params: dict | None = None, log: str = LOG):
        self.run_dir, self.lammps_message, self.params = Path(run_dir), message, params or {}
        shown = ", ".join(f"{k}={v}" for k, v in self.params.items())
        super().__init__(f"run {self.run_dir} failed: {message}\n  parameters: {shown}\n  see {self.run_dir / log}")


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
        import lammps

        _loaded = lammps
    return _loaded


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


def is_done(run_dir: Path) -> bool:
    return (Path(run_dir) / DONE).exists()


ENGINES = ("lammps", "reference")


def run(run_dir: Path, screen: bool = True, engine: str = "lammps") -> dict:
    """Run ``run_dir/in.lammps`` with LAMMPS, or the same run directory on the reference DEM;
    write ``run.json`` (timings) when it finishes."""
    if engine not in ENGINES:
        raise RunError(run_dir, f"unknown engine {engine!r}: choose one of {', '.join(ENGINES)}")
    run_dir = Path(run_dir).resolve()
    if engine == "reference":
        from . import reference

        try:
            return reference.run(run_dir)
        except (OSError, ValueError, KeyError, NotImplementedError) as err:
            raise RunError(run_dir, f"reference engine: {err}", load_params(run_dir).get("params"),
                           log=reference.LOG) from err
    if not (run_dir / DECK).exists():
        raise RunError(run_dir, f"no {DECK} here: render the run first (granflow render ...)")
    record = load_params(run_dir)
    (run_dir / DONE).unlink(missing_ok=True)
    args = ["-log", str(run_dir / LOG), "-nocite"] + ([] if screen else ["-screen", "none"])
    lmp = lammps_module().lammps(cmdargs=args)
    start = time.perf_counter()
    try:
        with _inside(run_dir):
            lmp.file(DECK)
            steps = lmp.extract_global("ntimestep")
    except Exception as err:  # the lammps module raises its own exception with LAMMPS's text
        raise RunError(run_dir, str(err).strip(), record.get("params")) from err
    finally:
        lmp.close()
    wall = time.perf_counter() - start
    result = dict(engine="lammps", steps=int(steps), wall_seconds=wall, steps_per_second=steps / wall)
    (run_dir / DONE).write_text(json.dumps(result, indent=2) + "\n")
    return result
