"""A rotating drum: a ring of frozen wall grains of diameter d_w, evenly spaced on a circle of
radius R about the axis, half filled with grains under gravity along -y. The grains settle in
the drum at rest for t_settle; then ``fix move rotate`` turns the ring about the axis at the
constant angular velocity omega for t_run.

Not in the paper: the second example of docs/extending.md, the first on the ``Grains`` base
(grains with no planar wall: the container is the geometry's own) and the first whose wall is
moved by a fix on a prescribed path (species motion "moved").

In steady rotation the grains' angular momentum about the axis does not grow, so the torque of
the drum on them balances gravity's torque; the free surface stands at the dynamic angle of
repose. ``analysis`` measures both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ... import build, model
from ...params import Grains, ParamError, _f

#: the grains start as a random gas filling the drum (build.random_fill) at an area fraction of
#: at most this: random sequential addition jams near 0.55 in the bulk, and in drums of R = 6-15
#: d it placed grains at 0.40 of the inner disk in 5 seeds of 5 but failed at 0.45-0.50 in some
#: (measured). The settled pile packs at about 0.87 (measured at R = 15, N = 300, where it filled
#: 42% of the drum), so that many grains fill about half the drum
RANDOM_FILL_MAX = 0.40


#: the most grains a drum's wall ring may hold: beyond it the ring alone is more than any cell
MAX_WALL_GRAINS = 100_000


@dataclass(frozen=True)
class Drum(Grains):
    """A drum of radius R turned at omega about the z axis, with N grains in it."""

    geometry: ClassVar[str] = "drum"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "R", "omega")
    # the drum is at rest while the grains settle: runs that differ in how it turns share that
    # packing
    PROTOCOL: ClassVar[dict[str, Any]] = {"omega": 0.0, "t_run": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("N",)
    #: per window: the drum's angle, the grains' centre-of-mass angle, the torques about the axis
    #: (of the grains on the drum, its wall grains' own, gravity's on the grains), the grains'
    #: angular momentum and kinetic energy
    SERIES: ClassVar[tuple[str, ...]] = ("drum.dat",)
    OUTPUTS: ClassVar[dict[str, str]] = {"summary": "drum.json", "surface": "drum_surface.csv",
                                         "figure": "drum.png", "figure_data": "drum.csv"}

    N: int = _f(300, "number of grains", lo=1, hi=10**7)
    # unequal grains by default: the paper's monodisperse disks crystallise in the drum, and the
    # crystal slides over the ring (measured at R = 15, N = 300, omega = 0.05: the bulk turned at
    # 0.23-0.77 of the drum's omega r, the surface swung between 0 and 30 degrees), while at
    # delta = 0.2 the bulk turns with the drum (0.81-0.99 of omega r) under a flat surface
    polydispersity: float = _f(0.2, "half-width delta of the grains' diameters, which lie in [1 - delta, 1 + delta] "
                                    "d (0: monodisperse, the paper's)", lo=0.0, hi=0.5, unit="d")
    R: float = _f(15.0, "radius of the circle through the wall grains' centres", lo=1.0, unit="d")
    d_w: float = _f(1.0, "diameter of the wall grains", lo=0.0, lo_open=True, unit="d")
    wall_gap: float = _f(0.0, "the least gap between neighbouring wall grains: the ring holds as many as fit with "
                              "it, spaced evenly", lo=0.0, unit="d")
    omega: float = _f(0.05, "angular velocity of the drum about z, counter-clockwise > 0 (0: at rest)",
                      unit="(g/d)^1/2")
    t_settle: float = _f(20.0, "settling time of the grains in the drum at rest, under gravity along -y", lo=0.0,
                         unit="(d/g)^1/2")
    t_run: float = _f(100.0, "time with the drum turning (0: settle only)", lo=0.0, unit="(d/g)^1/2")
    t_dump: float = _f(0.5, "interval between dumps of the grains (each gives the surface's angle)", lo=0.0,
                       lo_open=True, unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        smallest = min(self.grain_sizes)
        if self.d_w + self.wall_gap >= 2 * self.R:
            raise ParamError(f"R = {self.R:g}, d_w = {self.d_w:g}, wall_gap = {self.wall_gap:g}: a wall grain and its "
                             f"gap span more than the drum's diameter; R must be > (d_w + wall_gap)/2 = "
                             f"{(self.d_w + self.wall_gap) / 2:g}")
        ratio = (self.d_w + self.wall_gap) / (2 * self.R)
        if ratio < 1.0 / MAX_WALL_GRAINS:
            # asin(ratio) is 0 or the ring is millions of grains: a ZeroDivisionError, or hundreds of GiB
            many = f"about {math.pi / ratio:.3g}" if ratio > 0 else "uncountably many"
            raise ParamError(f"R = {self.R:g}, d_w = {self.d_w:g}: the ring would hold {many} wall grains, more than "
                             f"{MAX_WALL_GRAINS:,}; choose a smaller R or a larger d_w")
        if self.n_wall < 3:
            raise ParamError(f"R = {self.R:g}, d_w = {self.d_w:g}, wall_gap = {self.wall_gap:g}: the ring holds "
                             f"{self.n_wall} wall grains, too few to make a drum; make R larger or d_w, wall_gap "
                             "smaller")
        if not self.ring_gap < smallest:
            raise ParamError(f"R = {self.R:g}, d_w = {self.d_w:g}, wall_gap = {self.wall_gap:g}: {self.n_wall} wall "
                             f"grains evenly spaced on the circle leave gaps of {self.ring_gap:.4g} d, and a grain of "
                             f"{smallest:g} d falls through them; the gap must be < {smallest:g} d: make wall_gap "
                             "smaller")
        if self.N > self.most_grains:
            raise ParamError(f"N = {self.N} is too many for the drum of R = {self.R:g}, d_w = {self.d_w:g}: at most "
                             f"{self.most_grains} fit (a random start at an area fraction of {RANDOM_FILL_MAX:g} of "
                             f"the drum's inside, which settled fills about half of it); make N smaller or R larger")
        if self.froude >= 1.0:
            raise ParamError(f"omega = {self.omega:g} is not allowed for R = {self.R:g}: its Froude number omega^2 R / "
                             f"g = {self.froude:.3g} is ≥ 1, and the grains centrifuge onto the wall; |omega| must "
                             f"be < (g/R)^1/2 = {math.sqrt(model.G / self.R):.4g}")

    # ---- the ring ------------------------------------------------------------------------
    @property
    def n_wall(self) -> int:
        """Wall grains on the ring: as many as fit with at least wall_gap between neighbours
        (their centres a chord of d_w + wall_gap or more apart)."""
        return int(math.floor(math.pi / math.asin((self.d_w + self.wall_gap) / (2 * self.R))))

    @property
    def ring_gap(self) -> float:
        """The gap that the evenly spaced wall grains leave between neighbours: the chord
        between their centres, less d_w."""
        return 2 * self.R * math.sin(math.pi / self.n_wall) - self.d_w

    @property
    def inner_radius(self) -> float:
        """The radius inside the wall grains: a grain wholly within it touches no wall grain."""
        return self.R - self.d_w / 2

    @property
    def mean_grain_area(self) -> float:
        return float(sum(w * math.pi * d**2 / 4 for w, d in zip(self.size_weights, self.grain_sizes, strict=True)))

    @property
    def most_grains(self) -> int:
        """The most grains the drum takes: RANDOM_FILL_MAX of its inside, by their mean area."""
        return int(RANDOM_FILL_MAX * math.pi * self.inner_radius**2 / self.mean_grain_area)

    @property
    def froude(self) -> float:
        """omega^2 R / g: centrifugal over gravitational acceleration at the wall (inf where it
        overflows, which check_derived refuses naming the field)."""
        try:
            return self.omega**2 * self.R / model.G
        except OverflowError:
            return math.inf

    # ---- what the renderer asks ---------------------------------------------------------
    def configuration(self) -> build.Configuration:
        """The ring about the axis at the origin, wall grain 1 at angle 0 (the deck reads the
        drum's angle from it), then the grains at random in the disk inside it, at rest: they
        fall and settle into a disordered packing. A random start rather than a lattice: a
        triangular crystal filled from the bottom row up would put the pile's first avalanches
        on the builder's lattice planes, and a disordered packing is what a drum filled by
        pouring holds. The box is the square around the ring."""
        ring = build.ring(0.0, 0.0, self.R, self.d_w, self.n_wall)
        sizes = np.asarray(self.grain_sizes)[self.size_class()]
        try:
            grains = build.random_fill(build.Disk(0.0, 0.0, self.inner_radius), sizes,
                                       np.random.default_rng(self.seed))
        except build.FillError as err:
            raise ParamError(f"N = {self.N} grains found no room in the drum of R = {self.R:g} at random ({err}); "
                             "make N smaller, or try another seed") from None
        grain_types = np.array([build.grain_type(k) for k in range(len(self.grain_sizes))])[self.size_class()]
        typ = np.concatenate([np.full(self.n_wall, build.FIXED_WALL), grain_types])
        half = self.R + self.d_w
        n = len(typ)
        return build.Configuration(
            box=(-half, half, -half, half), type=typ, diameter=np.concatenate([np.full(self.n_wall, self.d_w), sizes]),
            x=np.concatenate([ring, grains]), v=np.zeros((n, 2)), omega=np.zeros(n),
            info=dict(xc=0.0, yc=0.0, xlo=-half, ylo=-half, n_wall=self.n_wall),
            n_types=max(self.species()), periodic_x=False)

    def species(self) -> dict[int, dict]:
        # the wall grains' mass enters only LAMMPS's m_eff, which the pair table compensates
        return build.species(("drum wall", self.d_w, model.M, "moved"), grain=self.grain_sizes)

    def context(self) -> dict[str, Any]:
        # a disk's moment of inertia over m r^2 (the deck has each grain's radius)
        return dict(inertia=model.disk_inertia(model.M, 2 * model.D) / (model.M * model.D**2))

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        run = self.steps(self.t_run) if self.t_run > 0 else 0
        turning = run > 0 and self.omega != 0.0
        out.update(
            run_steps=run,
            # the drum turns from the end of the settling: the prescribed angle is omega (t - t_turn0)
            t_turn0=out["settle_steps"] * self.dt,
            turning=turning,
            # fix move rotate takes a period and an axis: the sign of omega is the axis's
            period=2 * math.pi / abs(self.omega) if self.omega else 0.0,
            axis_z=1.0 if self.omega >= 0 else -1.0,
            n_wall=self.n_wall, ring_gap=self.ring_gap, inner_radius=self.inner_radius,
            rim_speed=self.omega * self.R, froude=self.froude,
            # the grains' area over the drum's inside
            area_fraction=self.N * self.mean_grain_area / (math.pi * self.inner_radius**2),
        )
        return out
