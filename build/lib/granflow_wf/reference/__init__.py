"""An independent pure-Python (numpy) implementation of Eq. (1) with the paper's Gear
predictor-corrector. It reads a rendered run directory (params.json and the data file) and
writes the same outputs as the LAMMPS deck, so that every analysis works on both engines.
It shares only granflow_wf.model, the params classes and the data-file layout with the
LAMMPS side: nothing it computes comes from LAMMPS."""
from .run import LOG, run

__all__ = ["LOG", "run"]
