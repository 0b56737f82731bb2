"""Initial configurations, written as LAMMPS data files (atom_style sphere), and the builders
that make them: rows and rings of wall grains, and grains filling a region (a box or a disk) as
a triangular lattice or at random. Every configuration that is rendered is checked for overlaps
(``overlaps``): two disks that start inside each other blow a run up at its first step.

Atom types are species of the model: 1 is a free grain, 2 a fixed wall grain (the bottom wall,
or a wall target), 3 a grain of the top wall (or a collision's target grain), 4 the stick-slip
cell's stage (one atom that touches nothing: the far end of the spring), and 5 on the other size
classes of a polydisperse assembly (``grain_type``). Masses are not taken from the data file: LAMMPS
turns its density column into the mass of a *sphere*, also in 2D, so the deck sets the mass of
each type explicitly from the geometry's ``species()``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import model

GRAIN, FIXED_WALL, TOP_WALL, STAGE = 1, 2, 3, 4
#: the types that are not grains: what an analysis leaves out to select every grain, whatever
#: its size class
NOT_GRAINS = (FIXED_WALL, TOP_WALL, STAGE)
GRAINS = "not type " + " ".join(str(t) for t in NOT_GRAINS)


def is_grain(types: np.ndarray) -> np.ndarray:
    """Which of these atom types are grains, whatever their size class."""
    return ~np.isin(types, NOT_GRAINS)


def grain_type(size_class: int) -> int:
    """The atom type of a size class of grains: the first is GRAIN, the others follow the stage."""
    return GRAIN if size_class == 0 else STAGE + size_class


def species(fixed: tuple[str, float, float] | tuple[str, float, float, str],
            third: tuple[str, float, float, str] | None = None,
            grain: float | tuple[float, ...] = model.D) -> dict[int, dict]:
    """The atom types: a free grain of diameter ``grain`` (d unless given; a tuple gives one
    type a size class, ``grain_type``) and the mass its area gives; the wall grains of type 2
    (name, diameter, mass, and motion: "fixed" unless given, or "moved" for a wall whose grains
    a fix moves on a prescribed path); the third type, if any (name, diameter, mass, motion:
    "fixed", "wall" for a wall that moves as one body, or "free" for a second kind of grain).
    With more than one size class the third and the stage's types, which they follow, are
    declared even where they hold no atom."""
    sizes = grain if isinstance(grain, tuple) else (grain,)
    out = {
        GRAIN: dict(name="grain" if len(sizes) == 1 else f"grain {sizes[0]:g} d", d=sizes[0],
                    m=float(model.grain_mass(sizes[0])), motion="free"),
        FIXED_WALL: dict(name=fixed[0], d=fixed[1], m=fixed[2], motion=fixed[3] if len(fixed) > 3 else "fixed"),
    }
    if third is not None:
        out[TOP_WALL] = dict(name=third[0], d=third[1], m=third[2], motion=third[3])
    elif len(sizes) > 1:
        out[TOP_WALL] = dict(name="unused type", d=model.D, m=model.M, motion="fixed")
    if len(sizes) > 1:
        out[STAGE] = dict(name="unused stage type", d=model.D, m=model.M, motion="stage")
    for k, d in enumerate(sizes[1:], start=1):
        out[grain_type(k)] = dict(name=f"grain {d:g} d", d=d, m=float(model.grain_mass(d)), motion="free")
    return out


@dataclass
class Configuration:
    """Positions and velocities of every atom, and the box (2D, z from -0.5 to 0.5)."""

    box: tuple[float, float, float, float]  # xlo, xhi, ylo, yhi
    type: np.ndarray
    diameter: np.ndarray
    x: np.ndarray  # (n, 2)
    v: np.ndarray  # (n, 2)
    omega: np.ndarray  # (n,)
    info: dict  # numbers the template needs about the layout (wall heights, ...)
    n_types: int = 3  # the atom types the data file declares: the geometry's species
    periodic_x: bool = True  # the box is periodic along x (the slab), which the overlap check must know

    def with_stage(self) -> Configuration:
        """The same configuration and one more atom, the stage (type 4): at rest where the top
        wall's centre of mass starts, so that a spring between the two starts unstretched."""
        def more(a, value):
            return np.concatenate([a, np.asarray([value], dtype=a.dtype)])
        return Configuration(box=self.box, type=more(self.type, STAGE), diameter=more(self.diameter, model.D),
                             x=np.vstack([self.x, [self.info["x_top0"], self.info["y_top0"]]]),
                             v=np.vstack([self.v, [0.0, 0.0]]), omega=more(self.omega, 0.0), info=self.info,
                             n_types=max(STAGE, self.n_types), periodic_x=self.periodic_x)

    def overlaps(self, touching: set[int] = frozenset(), tolerance: float = 1e-9) -> list[tuple[int, int, float]]:
        """Every pair of disks that overlap by more than ``tolerance`` (in d), as (i, j, overlap)
        with 0-based atom indices, the worst first; disks that just touch (wall grains in a row,
        a glued layer) do not count. Atoms of the types in ``touching`` never interact (the
        stick-slip stage) and are left out."""
        keep = np.nonzero(~np.isin(self.type, list(touching)))[0]
        xy, r = self.x[keep], self.diameter[keep] / 2
        if len(keep) < 2:
            return []
        reach = 2 * r.max()
        # the periodic images within reach of the box's x edges, so that pairs across it are seen
        images, owner = [xy], [np.arange(len(xy))]
        if self.periodic_x:
            length = self.box[1] - self.box[0]
            for shift in (-length, length):
                near = np.nonzero(np.abs(xy[:, 0] + shift - (self.box[0] + length / 2)) < length / 2 + reach)[0]
                images.append(xy[near] + [shift, 0.0])
                owner.append(near)
        allxy, allown = np.concatenate(images), np.concatenate(owner)
        # a grid of cells of the largest diameter: each disk meets only disks of its own and the
        # eight neighbouring cells
        cells: dict[tuple[int, int], list[int]] = {}
        for k, key in enumerate(map(tuple, np.floor(allxy / reach).astype(int))):
            cells.setdefault(key, []).append(k)
        found = {}
        for (cx, cy), members in cells.items():
            near = [m for dx in (-1, 0, 1) for dy in (-1, 0, 1) for m in cells.get((cx + dx, cy + dy), [])]
            a = np.array(members)[:, None]
            b = np.array(near)[None, :]
            ia, ib = allown[a], allown[b]
            gap = np.hypot(*(allxy[a] - allxy[b]).transpose(2, 0, 1)) - r[ia] - r[ib]
            pairs = zip(np.broadcast_to(ia, gap.shape).ravel(), np.broadcast_to(ib, gap.shape).ravel(), gap.ravel(),
                        strict=True)
            for i, j, g in pairs:
                if i < j and g < -tolerance:
                    found[(int(keep[i]), int(keep[j]))] = float(-g)
        return sorted(((i, j, o) for (i, j), o in found.items()), key=lambda t: -t[2])

    def write(self, path: Path, title: str) -> None:
        def f(value) -> str:  # shortest text that reads back as the same double
            return repr(float(value))

        xlo, xhi, ylo, yhi = self.box
        n = len(self.type)
        ids = np.arange(1, n + 1)
        lines = [
            f"LAMMPS data file, granflow: {title}",
            "",
            f"{n} atoms",
            f"{self.n_types} atom types",
            "",
            f"{f(xlo)} {f(xhi)} xlo xhi",
            f"{f(ylo)} {f(yhi)} ylo yhi",
            "-0.5 0.5 zlo zhi",
            "",
            "Atoms # sphere",
            "",
        ]
        # density 1: the deck overrides the mass (see the module docstring)
        lines += [f"{i} {t} {f(d)} 1.0 {f(x)} {f(y)} 0.0"
                  for i, t, d, (x, y) in zip(ids, self.type, self.diameter, self.x)]
        lines += ["", "Velocities", ""]
        lines += [f"{i} {f(vx)} {f(vy)} 0.0 0.0 0.0 {f(w)}" for i, (vx, vy), w in zip(ids, self.v, self.omega)]
        path.write_text("\n".join(lines) + "\n")


@dataclass(frozen=True)
class Box:
    """A rectangular region: [xlo, xhi] x [ylo, yhi]."""

    xlo: float
    xhi: float
    ylo: float
    yhi: float

    def bounds(self) -> tuple[float, float, float, float]:
        return self.xlo, self.xhi, self.ylo, self.yhi

    def holds(self, xy: np.ndarray, r) -> np.ndarray:
        """Which disks of radii ``r`` at ``xy`` lie wholly inside."""
        x, y = xy[:, 0], xy[:, 1]
        return (x - r >= self.xlo) & (x + r <= self.xhi) & (y - r >= self.ylo) & (y + r <= self.yhi)


@dataclass(frozen=True)
class Disk:
    """A circular region of radius ``radius`` about (xc, yc), cut below ``y_max`` if given (the
    inside of a ring of wall grains, filled up to a height)."""

    xc: float
    yc: float
    radius: float
    y_max: float = math.inf

    def bounds(self) -> tuple[float, float, float, float]:
        return (self.xc - self.radius, self.xc + self.radius, self.yc - self.radius,
                min(self.yc + self.radius, self.y_max))

    def holds(self, xy: np.ndarray, r) -> np.ndarray:
        return (np.hypot(xy[:, 0] - self.xc, xy[:, 1] - self.yc) + r <= self.radius) & (xy[:, 1] + r <= self.y_max)


class FillError(ValueError):
    """A region too small for the grains asked of it."""


def lattice_fill(region: Box | Disk, diameters: np.ndarray, spacing: float | None = None) -> np.ndarray:
    """Centres for grains of the given ``diameters`` on a triangular lattice of ``spacing`` (the
    largest diameter, just apart, unless given) inside ``region``, filled from the bottom row up
    and, in each row, from the left: the static assembly of monodisperse disks, settled. A
    region that holds fewer sites than grains is a ``FillError`` that says how many it holds."""
    diameters = np.asarray(diameters, float)
    dx = float(spacing if spacing is not None else diameters.max() * 1.002)
    xlo, xhi, ylo, yhi = region.bounds()
    dy = math.sqrt(3.0) / 2 * dx
    rows = np.arange(0, int((yhi - ylo) / dy) + 1)
    cols = np.arange(0, int((xhi - xlo) / dx) + 2)
    gx, gy = np.meshgrid(cols, rows)
    # the first site a largest radius in from the region's lower left corner
    r = diameters.max() / 2
    sites = np.column_stack([xlo + r + (gx + 0.5 * (gy % 2)).ravel() * dx, ylo + r + gy.ravel() * dy])
    sites = sites[region.holds(sites, r)]
    if len(sites) < len(diameters):
        raise FillError(f"the region holds {len(sites)} lattice sites at a spacing of {dx:.4g} d, fewer than the "
                        f"{len(diameters)} grains")
    order = np.lexsort((sites[:, 0], sites[:, 1]))
    return sites[order[: len(diameters)]]


def random_fill(region: Box | Disk, diameters: np.ndarray, rng: np.random.Generator, tries: int = 2000,
                periodic_x: bool = False) -> np.ndarray:
    """Centres for grains of the given ``diameters`` at random inside ``region``, none
    overlapping another (random sequential addition: each grain at a uniform draw, drawn again
    while it overlaps one placed before it, at most ``tries`` times). A random packing, with no
    crystal in it; it is loose (random addition jams near an area fraction of 0.55), so a deck
    settles it. ``periodic_x``: the region (a Box) is periodic along x, as the slab is, so that
    grains near its two x edges must not overlap across them. A region too small for the grains
    is a ``FillError``."""
    diameters = np.asarray(diameters, float)
    xlo, xhi, ylo, yhi = region.bounds()
    length = xhi - xlo
    cell = diameters.max()
    # cells a largest diameter wide; along a periodic x, a whole number of them over the length
    columns = max(1, int(length // cell)) if periodic_x else None
    width = length / columns if periodic_x else cell
    grid: dict[tuple[int, int], list[int]] = {}
    placed = np.zeros((len(diameters), 2))

    def key(x, y):
        cx = int((x - xlo) // width)
        return (cx % columns if periodic_x else cx), int((y - ylo) // cell)

    for k, d in enumerate(diameters):
        for _ in range(tries):
            xy = np.array([[rng.uniform(xlo, xhi), rng.uniform(ylo, yhi)]])
            inside = region.holds(xy, d / 2)[0] if not periodic_x else ylo + d / 2 <= xy[0, 1] <= yhi - d / 2
            if not inside:
                continue
            cx, cy = key(*xy[0])
            near = [m for ix in (-1, 0, 1) for iy in (-1, 0, 1)
                    for m in grid.get(((cx + ix) % columns if periodic_x else cx + ix, cy + iy), [])]
            if near:
                gap = placed[near] - xy
                if periodic_x:
                    gap[:, 0] -= length * np.round(gap[:, 0] / length)
                if (np.hypot(*gap.T) < (diameters[near] + d) / 2).any():
                    continue
            placed[k] = xy[0]
            grid.setdefault((cx, cy), []).append(k)
            break
        else:
            raise FillError(f"no room for grain {k + 1} of {len(diameters)} after {tries} random draws: the region "
                            "is too small for them at random (random addition jams near an area fraction of 0.55)")
    return placed


def ring(xc: float, yc: float, radius: float, d_w: float, n: int | None = None) -> np.ndarray:
    """Centres of wall grains of diameter ``d_w`` evenly spaced on the circle of ``radius`` about
    (xc, yc), as many as fit without overlapping unless ``n`` is given; the first at angle 0."""
    if n is None:
        n = int(math.floor(math.pi / math.asin(min(1.0, d_w / (2 * radius)))))
    angle = 2 * math.pi * np.arange(n) / n
    return np.column_stack([xc + radius * np.cos(angle), yc + radius * np.sin(angle)])


def wall_row(p, which: int) -> tuple[np.ndarray, np.ndarray]:
    """The centres and diameters of one wall's grains (``which``: 0 the bottom, 1 the top),
    about y = 0, as ``p.row(which)`` designs it: a row evenly spaced over L, each grain shifted
    by seeded uniform draws in ±wall_jitter along x and ±wall_offset along y (``p`` has the
    fields of ``params.Walls``). The draws come from their own stream, so the grains' start is
    the same whatever the wall. A second layer glues a unit grain into every pocket of the row,
    touching both of its neighbours, on the grains' side (below the top wall, above the bottom
    one)."""
    d_w, n_w, spacing, layers = p.row(which)
    xy = np.column_stack([(np.arange(n_w) + 0.5) * spacing, np.zeros(n_w)])
    if p.wall_jitter or p.wall_offset:
        draw = np.random.default_rng([p.seed, which]).uniform(-1.0, 1.0, (n_w, 2))
        xy += draw * [p.wall_jitter, p.wall_offset]
    diam = np.full(n_w, d_w)
    if layers == 2:
        # each pocket between a grain and its right-hand neighbour (periodic in x): the unit
        # grain whose centre is (d_w + d)/2 from both
        right = np.roll(xy, -1, axis=0)
        right[-1, 0] += p.L
        mid, half = (xy + right) / 2, (right - xy) / 2
        up = np.column_stack([-half[:, 1], half[:, 0]]) / np.hypot(*half.T)[:, None]
        depth = np.sqrt(((d_w + model.D) / 2) ** 2 - (half**2).sum(axis=1))[:, None]
        glued = mid + (-1.0 if which == 1 else 1.0) * up * depth
        glued[:, 0] %= p.L
        xy, diam = np.concatenate([xy, glued]), np.concatenate([diam, np.full(n_w, model.D)])
    return xy, diam


#: the area fraction at which the random preparation deposits its grains: loose enough for
#: random sequential addition to place them at once (it jams near 0.55), so that they fall about
#: as far again as the packed height while the deck settles them
RANDOM_FILL = 0.4


def cell(p, top: bool) -> Configuration:
    """Bottom wall centres on y = 0 (as in Fig. 4); the grains (``p.preparation``) as a perfect
    triangular array commensurate with L, the static assembly of monodisperse disks, or
    deposited at random above the wall; a row of top-wall grains just above when ``top``. ``p``
    has the fields of ``params.Walls``.

    The deck settles the grains under the load before shearing; random velocities seed the
    chaos. The lattice is the same for every seed but for those velocities: realisations that
    start from it are not independent preparations (three chute ramps gave theta_m to 0.002
    degree, measured). A random deposition is a packing of each seed's own.
    """
    rng = np.random.default_rng(p.seed)
    bottom, bottom_d = wall_row(p, 0)
    n_w = len(bottom)
    sizes = np.asarray(p.grain_sizes)
    size_class = p.size_class()
    d_max = sizes.max()

    # the grains' lowest edge clears the bottom wall's highest by 0.1 d
    floor = bottom[:, 1].max() + bottom_d.max() / 2 + 0.1
    if p.preparation == "random":
        # deposited at random over a region where they fill RANDOM_FILL of the area, from a
        # stream of their own: each seed its own packing, which the settling compacts
        area = float(np.sum(np.pi * sizes[size_class] ** 2 / 4))
        region = Box(0.0, p.L, floor, floor + area / (p.L * RANDOM_FILL))
        gx, gy = random_fill(region, sizes[size_class], np.random.default_rng([p.seed, 3]), periodic_x=True).T
    else:
        # lattice sites a largest grain apart, so that no two grains overlap at the start
        per_row = int(np.floor(p.L / d_max))
        dx = p.L / per_row
        row_gap = np.sqrt(3.0) / 2 * dx * 1.002  # just apart: the load closes the gaps while it settles
        y0 = bottom[:, 1].max() + bottom_d.max() / 2 + d_max / 2 + 0.1
        k = np.arange(p.N)
        row = k // per_row
        gx = ((k % per_row) + 0.5 * (row % 2) + 0.25) * dx
        gy = y0 + row * row_gap
    top_row, top_d = wall_row(p, 1)
    # the wall's lowest grain clears the highest grain by 0.1 d
    low = np.argmin(top_row[:, 1] - top_d / 2)
    y_top = gy.max() + d_max / 2 + top_d[low] / 2 + 0.1 - top_row[low, 1]
    top_row += [0.0, y_top]
    n_top = len(top_row) if top else 0

    parts = [bottom, np.column_stack([gx, gy])]
    if top:
        parts.append(top_row)
    grain_types = np.array([grain_type(k) for k in range(len(sizes))])[size_class]
    typ = np.concatenate([np.full(n_w, FIXED_WALL), grain_types, np.full(n_top, TOP_WALL)])
    diam = np.concatenate([bottom_d, sizes[size_class], top_d[:n_top]])
    v = np.zeros((len(typ), 2))
    v[n_w:n_w + p.N] = rng.normal(0.0, 0.1, (p.N, 2))
    info = dict(y_bottom=float(bottom[:, 1].mean()), xlo=0.0, ylo=-p.d_w, y_max=float(2.0 * y_top + p.d_w))
    if top:
        info.update(y_top0=float(y_top), x_top0=float(top_row[:, 0].mean()))
    # room for dilation: the cell may open by as much again as it is tall (a chute's box also
    # grows with its grains: boundary "fm")
    return Configuration(
        box=(0.0, p.L, -p.d_w, info["y_max"]),
        type=typ, diameter=diam, x=np.concatenate(parts), v=v, omega=np.zeros(len(typ)), info=info,
        n_types=int(max(3, typ.max())),
    )
