"""The children of the engine: ``python -m granflow_wf.engine --probe FILE`` reads a restart
file's step (:func:`~granflow_wf.engine.probe.restart_step`), and ``python -m
granflow_wf.engine JOB_JSON`` is one MPI rank (:func:`~granflow_wf.engine.mpi._execute_mpi`)."""
import sys

from .mpi import _mpi_rank_main
from .probe import _probe_main

if __name__ == "__main__":  # an MPI rank (_execute_mpi), or a restart file's probe (restart_step)
    sys.exit(_probe_main(sys.argv[2]) if sys.argv[1] == "--probe" else _mpi_rank_main(sys.argv[1]))
