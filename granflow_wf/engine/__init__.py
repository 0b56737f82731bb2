"""Run a rendered deck: in-process through the ``lammps`` Python module, or with the
``liggghts`` executable for a deck in the LIGGGHTS dialect (LIGGGHTS has no Python module).

A run is finished when ``run.json`` exists beside the deck; files that LAMMPS writes while it
runs are partial until then and never count as a result. A run that was killed resumes: the
runner finds the newer restart file that LAMMPS can read, cuts the time series and dumps back
to its step, and runs ``resume.lammps``, which appends to them. Only restart files that this
deck wrote are used: a fresh start records the deck's hash in ``deck.sha256``, and a resume
needs the same hash (Snakemake deletes a deck before it renders it again, so the renderer
alone cannot tell that old restart files belong to another deck).

The package's modules, one concern each: ``runner`` (:func:`run` under the run directory's
lock, :func:`finished`, ``run.json``), ``lammps`` (the MPI library's preload, LAMMPS in this
process), ``mpi`` (LAMMPS on several ranks), ``liggghts`` (the LIGGGHTS subprocess), ``probe``
(the step a restart file holds),
``checksums`` (restart files checksummed once whole), ``restarts`` (where a run starts from:
a resume or a shared packing), ``progress`` (the progress line), ``errors`` (:class:`RunError`);
``__main__`` is the entry point of the children that the probe and the MPI launcher start.
"""
from .checksums import checksum_holds, write_checksum
from .errors import RunError
from .lammps import _inside, install_preload, lammps_module, lammps_version  # _inside: benchmarks/deck_overhead.py
from .liggghts import liggghts_executable
from .probe import restart_step
from .progress import Progress
from .restarts import Restart, resume_point
from .runner import ENGINES, finished, run

__all__ = ["ENGINES", "Progress", "Restart", "RunError", "_inside", "checksum_holds", "finished", "install_preload",
           "lammps_module", "lammps_version", "liggghts_executable", "restart_step", "resume_point", "run",
           "write_checksum"]
