"""The contact dump (``contacts.dump``, a LAMMPS local dump): for every contact at a dumped step,
the IDs of the two atoms, and the normal and tangential parts of the force on the first."""
from __future__ import annotations

from pathlib import Path

import numpy as np

FILE = "contacts.dump"


def read(path: Path) -> dict[int, np.ndarray]:
    """``{step: array of (id1, id2, fn_x, fn_y, ft_x, ft_y)}``, touching contacts only (LAMMPS also
    lists neighbours within the cutoff that do not touch, with zero force)."""
    frames: dict[int, np.ndarray] = {}
    with open(path) as f:
        while line := f.readline():
            if not line.startswith("ITEM: TIMESTEP"):
                raise ValueError(f"{path}: not a LAMMPS local dump")
            step = int(f.readline())
            f.readline()
            n = int(f.readline())
            for _ in range(5):  # box bounds and the column header
                f.readline()
            rows = [f.readline() for _ in range(n)]
            if n and (not rows[-1].endswith("\n") or len(rows[-1].split()) != 6):
                raise ValueError(f"{path}: the frame at step {step} is cut short ({n} contacts announced); "
                                 "the dump is truncated or corrupt")
            a = np.loadtxt(rows, ndmin=2) if n else np.zeros((0, 6))
            touching = np.any(a[:, 2:] != 0.0, axis=1)
            frames[step] = a[touching]
    return frames
