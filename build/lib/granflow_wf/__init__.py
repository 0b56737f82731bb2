"""granflow: sheared granular matter in LAMMPS, after Thompson & Grest, PRL 67, 1751 (1991)."""
__version__ = "0.1.0"
