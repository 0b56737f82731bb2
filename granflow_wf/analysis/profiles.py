"""Profiles normal to the walls, averaged along x and over time, from the dumps via MDAnalysis.

Usage, on any run directory of ours (LAMMPS or reference engine)::

    from granflow_wf.analysis.profiles import CouetteProfiles, universe
    u = universe("results/runs/couette/e0.92_P24_U10")
    prof = CouetteProfiles(u, bin_width=0.5).run(start=20)
    prof.results.y, prof.results.V_x, prof.results.V_x_err
"""
from __future__ import annotations

import json
from pathlib import Path

import MDAnalysis as mda
import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from .. import build
from . import stats

#: per-atom columns of our dumps beyond id, type, x, y, z, vx, vy, vz
EXTRA_COLUMNS = ["omegaz", "radius", "mass", "fx", "fy"]
DUMP = "dump.lammpstrj"


def universe(run_dir: Path) -> mda.Universe:
    """The run's dump as an MDAnalysis Universe (topology from the data file).

    MDAnalysis stores positions as float32 and shifted by the box's lower corner; the layout in
    params.json gives that corner back (``CouetteProfiles`` uses it)."""
    run_dir = Path(run_dir)
    record = json.loads((run_dir / "params.json").read_text())
    u = mda.Universe(str(run_dir / build.DATA_FILE), str(run_dir / DUMP), format="LAMMPSDUMP",
                     atom_style="id type diameter density x y z", additional_columns=EXTRA_COLUMNS,
                     dt=record["params"]["dt"], to_guess=())
    u.granflow = record
    return u


class CouetteProfiles(AnalysisBase):
    """Area fraction nu(y) and velocity V_x(y) of the grains, in bins spanning the cell's length.

    nu in a bin is the area of the disks inside the bin (each disk cut exactly by the bin's
    edges) over the bin's area; V_x is the mass-weighted mean of the grains whose centres lie in
    the bin. Errors are standard errors from block averages over the frames.
    """

    def __init__(self, u: mda.Universe, bin_width: float = 0.5, n_blocks: int = stats.N_BLOCKS, **kwargs):
        super().__init__(u.trajectory, **kwargs)
        self.u, self.bin_width, self.n_blocks = u, bin_width, n_blocks
        layout = u.granflow["layout"]
        self.y0 = layout["ylo"]
        self.L = u.granflow["params"]["L"]
        self.grains = u.select_atoms(f"type {build.GRAIN}")

    def _prepare(self):
        top = self.u.granflow["layout"]["y_top0"]
        # up to well above the top wall's starting height: the cell dilates under shear
        self.edges = np.arange(0.0, 2 * top + self.bin_width, self.bin_width)
        nb = len(self.edges) - 1
        self._mass = np.zeros((self.n_frames, nb))
        self._px = np.zeros((self.n_frames, nb))
        self._area = np.zeros((self.n_frames, nb))

    def _single_frame(self):
        y = self.grains.positions[:, 1].astype(float) + self.y0
        r = self._ts.data["radius"][self.grains.ix].astype(float)
        m = self._ts.data["mass"][self.grains.ix].astype(float)
        vx = self.grains.velocities[:, 0].astype(float)
        b = np.digitize(y, self.edges) - 1
        ok = (b >= 0) & (b < len(self.edges) - 1)
        nb = len(self.edges) - 1
        self._mass[self._frame_index] = np.bincount(b[ok], m[ok], nb)
        self._px[self._frame_index] = np.bincount(b[ok], m[ok] * vx[ok], nb)
        self._area[self._frame_index] = disk_area_in_bins(y, r, self.edges)

    def _conclude(self):
        res = self.results
        res.y = (self.edges[:-1] + self.edges[1:]) / 2
        res.V_x, res.V_x_err = stats.ratio_mean_sem(self._px, self._mass, self.n_blocks)
        nu = self._area / (self.bin_width * self.L)
        res.nu, res.nu_err = stats.mean_sem(nu, self.n_blocks)
        res.n_frames = self.n_frames


def disk_area_in_bins(y: np.ndarray, r: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Area of each disk (centre height y, radius r) between consecutive edges, summed per bin.

    The area of a disk below height y + z is r^2 (asin(u) + u sqrt(1 - u^2) + pi/2) with
    u = z/r clipped to [-1, 1]."""
    u = np.clip((edges[None, :] - y[:, None]) / r[:, None], -1.0, 1.0)
    below = r[:, None] ** 2 * (np.arcsin(u) + u * np.sqrt(1 - u * u) + np.pi / 2)
    return np.diff(below, axis=1).sum(axis=0)
