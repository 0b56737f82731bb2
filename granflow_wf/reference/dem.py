"""The reference DEM: disks with rotation under Eq. (1), rigid walls of grains, gravity,
periodic along x, integrated with a third-order Gear predictor-corrector.

Eq. (1), for grains i and j in contact, r_ij = r_i - r_j, n = r_ij/|r_ij|, s = (n_y, -n_x):

    F_i = {k_n delta - gamma_n (m/2)(rdot_ij . n)} n + {min(-gamma_s (m/2) v_rel, mu |F . n|)} s
    v_rel = rdot_ij . s + (d_i phidot_i + d_j phidot_j)/2

with m/2 for every contact, wall grains included (wall grains have phidot = 0); for grains of
unequal mass, m/2 becomes each pair's ``model.contact_mass``. The tangential
force acts at the contact point on both grains, so each gets the torque (d/2) F_s.

Neighbours come from a Verlet list with a skin, built with scipy's periodic k-d tree and
rebuilt when any atom has moved more than half the skin: never O(N^2) per step.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import model

#: Gear corrector coefficients for a second-order equation carried with four values
#: (r, dt r', dt^2/2 r'', dt^3/6 r'''): Gear (1971); Allen & Tildesley, Table E.2
GEAR = np.array([1.0 / 6.0, 5.0 / 6.0, 1.0, 1.0 / 3.0])


class Gear:
    """Third-order Gear predictor-corrector for q'' = a(q, q'), q of any shape.

    The state is the scaled Taylor series r0 = q, r1 = dt q', r2 = dt^2/2 q'', r3 = dt^3/6 q'''.
    """

    def __init__(self, q: np.ndarray, v: np.ndarray, dt: float):
        self.dt = dt
        self.r = np.zeros((4,) + np.shape(q))
        self.r[0], self.r[1] = q, dt * np.asarray(v)

    def set_acceleration(self, a: np.ndarray) -> None:
        """Start from the true acceleration, so the first correction is not a jolt."""
        self.r[2] = self.dt**2 / 2 * a

    @property
    def q(self) -> np.ndarray:
        return self.r[0]

    @property
    def v(self) -> np.ndarray:
        return self.r[1] / self.dt

    def predict(self) -> None:
        r = self.r
        r[0] += r[1] + r[2] + r[3]
        r[1] += 2 * r[2] + 3 * r[3]
        r[2] += 3 * r[3]

    def correct(self, a: np.ndarray) -> None:
        delta = self.dt**2 / 2 * a - self.r[2]
        self.r += GEAR.reshape((4,) + (1,) * delta.ndim) * delta


@dataclass
class Contacts:
    """The result of one force evaluation."""

    force: np.ndarray  # (n, 2) on every atom, walls included
    torque: np.ndarray  # (n,)
    i: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    j: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    f_n: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # normal force on i from j
    f_t: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # tangential force on i from j


class ContactModel:
    """Eq. (1) between every pair of touching atoms in a periodic-in-x slab."""

    def __init__(self, diameter: np.ndarray, interacts: np.ndarray, L: float | None,
                 k_n: float, gamma_n: float, gamma_s: float, mu: float, mass: np.ndarray,
                 skin: float = 0.3):
        self.d = np.asarray(diameter, float)
        self.interacts = interacts  # (n,) bool: free grains; wall-wall pairs never interact
        self.mass = np.asarray(mass, float)  # (n,) the free grains' masses (a wall's is unused)
        self.L = L
        self.k_n, self.mu = k_n, mu
        self.gamma_n, self.gamma_s = gamma_n, gamma_s
        self.skin = skin
        self.cutoff = self.d.max()  # largest (d_i + d_j)/2
        self._ref = None

    def _minimum_image(self, dx: np.ndarray) -> np.ndarray:
        if self.L is not None:
            dx[:, 0] -= self.L * np.round(dx[:, 0] / self.L)
        return dx

    def _build(self, x: np.ndarray) -> None:
        # imported here: every LAMMPS job's runner imports this module, and scipy.spatial took a
        # quarter of a second of each one's start
        from scipy.spatial import cKDTree

        pts = x.copy()
        if self.L is not None:
            pts[:, 0] %= self.L
            pts[pts[:, 0] >= self.L, 0] = 0.0  # -1e-17 % L rounds to L, outside the k-d tree's box
            span = pts[:, 1].max() - pts[:, 1].min() + 10 * self.cutoff
            pts[:, 1] -= pts[:, 1].min()
            tree = cKDTree(pts, boxsize=[self.L, span])  # y is never wrapped: span is ample
        else:
            tree = cKDTree(pts)
        pairs = tree.query_pairs(self.cutoff + self.skin, output_type="ndarray")
        pairs = pairs[self.interacts[pairs[:, 0]] | self.interacts[pairs[:, 1]]]
        # the tree's radius is the widest pair's (a grain and a d_w = 2 wall grain); each pair
        # keeps only its own contact distance plus the skin, which drops about two thirds of the
        # grain-grain candidates beside a d_w = 2 wall. No pair can touch before the next build.
        rc = (self.d[pairs[:, 0]] + self.d[pairs[:, 1]]) / 2
        dx = self._minimum_image(x[pairs[:, 0]] - x[pairs[:, 1]])
        near = np.einsum("ij,ij->i", dx, dx) < (rc + self.skin) ** 2
        self.pi, self.pj, self.rc = pairs[near, 0], pairs[near, 1], rc[near]
        # Eq. (1)'s damping mass of each pair: m/2 between grains of mass m, and against a wall
        m_i, m_j = self.mass[self.pi], self.mass[self.pj]
        both = self.interacts[self.pi] & self.interacts[self.pj]
        grain = np.where(self.interacts[self.pi], m_i, m_j)
        m_c = np.where(both, model.contact_mass(m_i, m_j), model.contact_mass(grain))
        self.c_n, self.c_s = self.gamma_n * m_c, self.gamma_s * m_c
        self._ref = x.copy()

    def forces(self, x: np.ndarray, v: np.ndarray, omega: np.ndarray) -> Contacts:
        if self._ref is None or np.max(np.sum((x - self._ref) ** 2, axis=1)) > (self.skin / 2) ** 2:
            self._build(x)
        n = len(x)
        dx = self._minimum_image(x[self.pi] - x[self.pj])
        r2 = np.einsum("ij,ij->i", dx, dx)
        touch = np.nonzero(r2 < self.rc**2)[0]
        force, torque = np.zeros((n, 2)), np.zeros(n)
        if len(touch) == 0:
            return Contacts(force, torque)
        i, j, dx = self.pi[touch], self.pj[touch], dx[touch]
        r = np.sqrt(r2[touch])
        nx, ny = dx[:, 0] / r, dx[:, 1] / r
        sx, sy = ny, -nx
        delta = self.rc[touch] - r
        dv = v[i] - v[j]
        vn = dv[:, 0] * nx + dv[:, 1] * ny
        v_rel = dv[:, 0] * sx + dv[:, 1] * sy + (self.d[i] * omega[i] + self.d[j] * omega[j]) / 2
        f_n = self.k_n * delta - self.c_n[touch] * vn
        # the viscous shear force, its magnitude capped at mu |F.n|, its sign that of -v_rel
        f_s = -np.sign(v_rel) * np.minimum(self.c_s[touch] * np.abs(v_rel), self.mu * np.abs(f_n))
        fx, fy = f_n * nx + f_s * sx, f_n * ny + f_s * sy
        force[:, 0] = np.bincount(i, fx, n) - np.bincount(j, fx, n)
        force[:, 1] = np.bincount(i, fy, n) - np.bincount(j, fy, n)
        torque = np.bincount(i, self.d[i] / 2 * f_s, n) + np.bincount(j, self.d[j] / 2 * f_s, n)
        return Contacts(force, torque, i, j, np.column_stack([f_n * nx, f_n * ny]),
                        np.column_stack([f_s * sx, f_s * sy]))
