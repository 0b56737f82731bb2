"""Profiles across parallel planes (normal to the walls), averaged along them and over time,
from the dumps via MDAnalysis, in the manner of MAICoS's planar analyses.

Usage, on any run directory of ours with a grain dump (LAMMPS, LIGGGHTS or reference engine)::

    from granflow_wf.rundir import RunDir
    from granflow_wf.analysis.profiles import PlanarProfiles
    u = RunDir("results/runs/couette/e0.92_P24_U10").universe()
    prof = PlanarProfiles(u).run(start=20)
    r = prof.results
    r.y, r.nu, r.V_x, r.V_x_err, r.P_xy, r.P_xy_err, r.P_yy_kinetic, r.paper.P_xx
    r.rho, r.y_c   # the centres' mass per area and mean height in each bin: the layers

``dim`` is the axis normal to the planes (1, y, in every geometry of granflow: the walls are
horizontal); the other axis, along which the cell is periodic, is the tangential one. The
results are named in that frame: ``y`` is the height along ``dim``, ``V_x`` the mean velocity
along the tangential axis, ``P_yy`` the normal stress on the planes and ``P_xy`` the shear stress.

The stress is the pressure tensor P_ab = (1/A) [sum m dv_a dv_b + sum r_ij,a f_ij,b] (positive in
compression), with dv the velocity about the local mean flow and f_ij the force on i from j,
r_ij = r_i - r_j. The shear stress is quoted as the paper does, positive in the direction of
the shear: P_xy = -P_yx, the flux of x momentum across a horizontal plane, which in a steady
state equals the traction on the walls.

Two ways of binning, side by side:

* exact (``results``): each contact's f r is spread along its branch vector, so that a bin gets
  the part of the segment r_j -> r_i that lies inside it (the line integral of Irving-Kirkwood
  and Goldhirsch's coarse-graining, with a flat kernel). Forces crossing a plane are counted
  exactly, so the profile holds momentum balance bin by bin. nu counts the part of each disk
  inside the bin. The kinetic part counts each grain in the bin of its centre.
* the paper's protocol (``results.paper``): each grain gets its own velocity term and half of
  each of its contacts' f r (the per-atom stress LAMMPS would give), in fine bins by centre,
  and then nu and P are smoothed by a Gaussian of sigma = 0.5 d.

Errors are standard errors of block averages over the frames.
"""
from __future__ import annotations

import math

import numpy as np
from MDAnalysis.analysis.base import AnalysisBase, Results
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks

from .. import build
from ..rundir import CONTACTS
from . import stats

#: a bin is inside the packing when its area fraction exceeds this: a dense flow's nu is 0.6 to
#: 0.9, and the bins of a free surface or of the gap at a wall hold less
INSIDE_PACKING = 0.3
#: the paper's smoothing of nu and P (Fig. 4): a Gaussian of this standard deviation, in d
PAPER_SIGMA = 0.5
#: the fine bins that the paper's protocol smooths, in d
PAPER_BIN = 0.05
# the components of the stress accumulated, in the order of the arrays below
COMPONENTS = ("xx", "yy", "xy")


def inside_packing(nu) -> np.ndarray:
    """The bins that lie inside the packing (see INSIDE_PACKING)."""
    return np.asarray(nu) > INSIDE_PACKING


def grain_momentum(u) -> tuple[np.ndarray, np.ndarray]:
    """(t, P_x): the grains' total momentum along x in every frame of a run's universe. The
    slowest observable of a sheared cell (the flowing layers speed up long after h and the wall
    stress have settled), read in a quick pass before the profiles choose their frames."""
    grains = u.select_atoms(build.GRAINS)
    t, p = [], []
    for ts in u.trajectory:
        t.append(ts.time)
        p.append(float(np.dot(ts.data["mass"][grains.ix], grains.velocities[:, 0])))
    return np.array(t), np.array(p)


class PlanarProfiles(AnalysisBase):
    """nu, V_x and the stress profiles across the planes normal to ``dim``; see the module
    docstring. The universe is a run's (``RunDir.universe``).

    Parameters: ``dim``, the normal axis (0 or 1); ``bin_width`` of the exact profiles (d);
    ``n_blocks`` for the errors. The bins span the box along ``dim`` from its lower corner to the
    initial box's top (a cell dilates, a chute's surface rises as it flows). The contact forces
    come from the run's contact dump, written at the same steps; without it (``stress=False``)
    only nu and V_x are computed.
    """

    def __init__(self, u, dim: int = 1, bin_width: float = 0.25, n_blocks: int = stats.N_BLOCKS,
                 stress: bool = True, **kwargs):
        super().__init__(u.trajectory, **kwargs)
        if dim not in (0, 1):
            raise ValueError(f"dim = {dim!r}: the normal axis of a 2D cell is 0 (x) or 1 (y)")
        run = u.granflow_run
        self.u, self.bin_width, self.n_blocks = u, bin_width, n_blocks
        self.normal, self.along = dim, 1 - dim
        self.origin = run.origin
        # the periodic length along the planes (the tangential axis)
        self.L = float(u.dimensions[self.along])
        self.y0 = self.origin[dim]
        self.top = run.layout["y_max"] if dim == 1 else self.y0 + float(u.dimensions[dim])
        self.grains = u.select_atoms(build.GRAINS)
        self.id_index = np.full(u.atoms.ids.max() + 1, -1)
        self.id_index[u.atoms.ids] = np.arange(u.atoms.n_atoms)
        self.contacts = run.contacts() if stress else None

    def _prepare(self):
        # from the box's bottom (below the wall centres, so that the paper's smoothing keeps all
        # of the wall grains' halves) to the top of the range
        self.edges = np.arange(self.y0, self.top + self.bin_width, self.bin_width)
        self.fine = np.arange(self.y0 - 3 * PAPER_SIGMA, self.top + PAPER_BIN, PAPER_BIN)
        nb, nf, n = len(self.edges) - 1, len(self.fine) - 1, self.n_frames
        # grain sums by bin: mass, momentum (along, normal), second moments, disk area
        self._kin = np.zeros((n, 7, nb))
        self._kin_fine = np.zeros((n, 7, nf))
        self._area = np.zeros((n, nb))
        self._area_fine = np.zeros((n, nf))
        self._contact = np.zeros((n, 3, nb))
        self._contact_fine = np.zeros((n, 3, nf))
        self._steps = np.zeros(n, dtype=int)

    def _single_frame(self):
        i = self._frame_index
        step = self._steps[i] = int(self._ts.data["step"])
        frame = [self.along, self.normal]
        # the deck's frame (MDAnalysis's positions are relative to the box's lower corner), as
        # (along, normal)
        pos = (self.u.atoms.positions[:, :2].astype(float) + self.origin)[:, frame]
        r = self._ts.data["radius"].astype(float)
        m = self._ts.data["mass"].astype(float)
        g = self.grains.ix
        v = self.grains.velocities[:, :2].astype(float)[:, frame]
        y = pos[g, 1]
        self._kin[i] = _kinetic_sums(y, m[g], v, self.edges)
        self._kin_fine[i] = _kinetic_sums(y, m[g], v, self.fine)
        self._area[i] = disk_area_in_bins(y, r[g], self.edges)
        self._area_fine[i] = np.histogram(y, self.fine, weights=np.pi * r[g] ** 2)[0]

        if self.contacts is None:
            return
        if step not in self.contacts:
            raise ValueError(f"step {step} is in the dump but not in {CONTACTS}")
        c = self.contacts[step]
        a, b = self.id_index[c[:, 0].astype(int)], self.id_index[c[:, 1].astype(int)]
        branch = pos[a] - pos[b]
        branch[:, 0] -= self.L * np.round(branch[:, 0] / self.L)
        f = (c[:, 2:4] + c[:, 4:6])[:, frame]
        rf = np.stack([branch[:, 0] * f[:, 0], branch[:, 1] * f[:, 1], branch[:, 1] * f[:, 0]])
        self._contact[i] = rf @ _segment_fractions(pos[b, 1], pos[a, 1], self.edges)
        # the paper's protocol: half of each contact to each grain, in the bin of its centre
        for end in (a, b):
            k = np.digitize(pos[end, 1], self.fine) - 1
            ok = (k >= 0) & (k < len(self.fine) - 1)
            for comp in range(3):
                self._contact_fine[i, comp] += np.bincount(k[ok], 0.5 * rf[comp, ok], len(self.fine) - 1)

    def _conclude(self):
        res = self.results
        res.y = (self.edges[:-1] + self.edges[1:]) / 2
        res.n_frames = self.n_frames
        res.steps = self._steps
        area = self.bin_width * self.L
        _fill(res, self._kin, self._contact, self._area, area, self.n_blocks, smooth=None)
        paper = Results()
        paper.y = (self.fine[:-1] + self.fine[1:]) / 2
        _fill(paper, self._kin_fine, self._contact_fine, self._area_fine, PAPER_BIN * self.L, self.n_blocks,
              smooth=PAPER_SIGMA / PAPER_BIN)
        res.paper = paper


def _kinetic_sums(y, m, v, edges) -> np.ndarray:
    """Per bin: sum m, sum m v_x, sum m v_y, sum m v_x^2, sum m v_y^2, sum m v_x v_y, and sum m y
    (the centres' mean height in a bin, which places a layer more finely than its bin)."""
    w = [m, m * v[:, 0], m * v[:, 1], m * v[:, 0] ** 2, m * v[:, 1] ** 2, m * v[:, 0] * v[:, 1], m * y]
    k = np.digitize(y, edges) - 1
    ok = (k >= 0) & (k < len(edges) - 1)
    return np.stack([np.bincount(k[ok], x[ok], len(edges) - 1) for x in w])


def _segment_fractions(y_from: np.ndarray, y_to: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(n_contacts, n_bins): the fraction of each segment's height span inside each bin; a
    horizontal segment goes whole to the bin that holds it."""
    lo, hi = np.minimum(y_from, y_to), np.maximum(y_from, y_to)
    span = hi - lo
    overlap = np.clip(np.minimum(hi[:, None], edges[None, 1:]) - np.maximum(lo[:, None], edges[None, :-1]), 0, None)
    flat = span < 1e-9
    frac = np.divide(overlap, span[:, None], out=np.zeros_like(overlap), where=~flat[:, None])
    if flat.any():
        k = np.clip(np.digitize(lo[flat], edges) - 1, 0, len(edges) - 2)
        frac[np.nonzero(flat)[0], k] = 1.0
    return frac


def _profiles_of(kin, contact, area_sum, bin_area, smooth):
    """nu, V_x and P (kinetic, contact, total) from sums over a set of frames."""
    n = kin.shape[0]
    k = kin.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mass = k[0]
        vx, vy = k[1] / mass, k[2] / mass
        # y_c: the centres' mean height in each bin
        y_c = k[6] / mass
        # fluctuations about the mean flow of these frames, bin by bin
        kinetic = np.stack([k[3] - mass * vx * vx, k[4] - mass * vy * vy, k[5] - mass * vx * vy])
    kinetic = np.nan_to_num(kinetic) / (n * bin_area)
    contact_p = contact.sum(axis=0) / (n * bin_area)
    nu = area_sum.sum(axis=0) / (n * bin_area)
    # shear stress positive along the shear: P_xy = -P_yx
    sign = np.array([1.0, 1.0, -1.0])[:, None]
    kinetic, contact_p = kinetic * sign, contact_p * sign
    if smooth is not None:
        nu = gaussian_filter1d(nu, smooth, mode="constant")
        kinetic = gaussian_filter1d(kinetic, smooth, axis=1, mode="constant")
        contact_p = gaussian_filter1d(contact_p, smooth, axis=1, mode="constant")
    # rho: the grains' mass per area by centres, which shows the layers (nu smears each disk)
    rho = mass / (n * bin_area)
    return dict(nu=nu, rho=rho, y_c=y_c, V_x=vx, kinetic=kinetic, contact=contact_p, total=kinetic + contact_p)


def _fill(res, kin, contact, area_sum, bin_area, n_blocks, smooth):
    """Profiles over all frames in ``res``, with errors from the spread over blocks of frames."""
    whole = _profiles_of(kin, contact, area_sum, bin_area, smooth)
    size = kin.shape[0] // n_blocks
    if size < 1:
        raise stats.TooShort(f"{kin.shape[0]} frames cannot fill {n_blocks} blocks")
    blocks = [_profiles_of(kin[b * size:(b + 1) * size], contact[b * size:(b + 1) * size],
                           area_sum[b * size:(b + 1) * size], bin_area, smooth) for b in range(n_blocks)]

    def err(key):
        return np.stack([bl[key] for bl in blocks]).std(axis=0, ddof=1) / np.sqrt(n_blocks)

    res.nu, res.nu_err = whole["nu"], err("nu")
    res.rho, res.y_c = whole["rho"], whole["y_c"]
    res.V_x, res.V_x_err = whole["V_x"], err("V_x")
    # each block's profiles, so that numbers derived from them get errors the same way
    res.blocks = [dict(nu=bl["nu"], rho=bl["rho"], y_c=bl["y_c"], V_x=bl["V_x"],
                       **{f"P_{c}": bl["total"][k] for k, c in enumerate(COMPONENTS)}) for bl in blocks]
    if not contact.any():  # no contact forces were read
        return
    for part in ("kinetic", "contact", "total"):
        e = err(part)
        for c, comp in enumerate(COMPONENTS):
            suffix = "" if part == "total" else f"_{part}"
            res[f"P_{comp}{suffix}"] = whole[part][c]
            res[f"P_{comp}{suffix}_err"] = e[c]


def disk_area_in_bins(y: np.ndarray, r: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Area of each disk (centre height y, radius r) between consecutive edges, summed per bin.

    The area of a disk below height y + z is r^2 (asin(u) + u sqrt(1 - u^2) + pi/2) with
    u = z/r clipped to [-1, 1]."""
    u = np.clip((edges[None, :] - y[:, None]) / r[:, None], -1.0, 1.0)
    below = r[:, None] ** 2 * (np.arcsin(u) + u * np.sqrt(1 - u * u) + np.pi / 2)
    return np.diff(below, axis=1).sum(axis=0)


#: two layers' centres are at least this far apart, in d (a triangular crystal's rows: 0.87)
MIN_LAYER_SPACING = 0.7


def layers(y_c: np.ndarray, rho: np.ndarray, v_x: np.ndarray, bin_width: float) -> tuple[np.ndarray, np.ndarray]:
    """(heights, V_x) of the layers of grains: the peaks of the centres' mass density rho, each
    layer the bins between the minima around its peak. Its height and V_x are its grains' mean
    centre height and momentum over its mass (y_c: each bin's mean centre height)."""
    rho = np.nan_to_num(np.asarray(rho, float))
    peaks, _ = find_peaks(rho, distance=max(1, math.ceil(MIN_LAYER_SPACING / bin_width)))
    if len(peaks) == 0:
        return np.array([]), np.array([])
    cuts = [0] + [a + int(np.argmin(rho[a:b])) for a, b in zip(peaks[:-1], peaks[1:])] + [len(rho)]
    momentum, moment = rho * np.nan_to_num(v_x), rho * np.nan_to_num(y_c)
    sums = [(rho[a:b].sum(), moment[a:b].sum(), momentum[a:b].sum()) for a, b in zip(cuts[:-1], cuts[1:])]
    return np.array([h / m for m, h, _ in sums]), np.array([p / m for m, _, p in sums])
