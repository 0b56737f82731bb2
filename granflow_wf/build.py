"""Initial configurations, written as LAMMPS data files (atom_style sphere).

Atom types are species of the model: 1 is a free grain, 2 a fixed wall grain (the bottom wall,
or a wall target), 3 a grain of the top wall (or a collision's target grain), 4 the stick-slip
cell's stage (one atom that touches nothing: the far end of the spring), and 5 on the other size
classes of a polydisperse assembly (``grain_type``). Masses are not taken from the data file: LAMMPS
turns its density column into the mass of a *sphere*, also in 2D, so the deck sets the mass of
each type explicitly from the geometry's ``species()``.
"""
from __future__ import annotations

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


def species(fixed: tuple[str, float, float], third: tuple[str, float, float, str],
            grain: float | tuple[float, ...] = model.D) -> dict[int, dict]:
    """The atom types: a free grain of diameter ``grain`` (d unless given; a tuple gives one
    type a size class, ``grain_type``) and the mass its area gives; the fixed wall grains
    (name, diameter, mass); the third type (name, diameter, mass, motion: "fixed", "wall" for a
    wall that moves as one body, or "free" for a second kind of grain). With more than one size
    class the stage's type, which they follow, holds no atom unless a stage is added."""
    sizes = grain if isinstance(grain, tuple) else (grain,)
    out = {
        GRAIN: dict(name="grain" if len(sizes) == 1 else f"grain {sizes[0]:g} d", d=sizes[0],
                    m=float(model.grain_mass(sizes[0])), motion="free"),
        FIXED_WALL: dict(name=fixed[0], d=fixed[1], m=fixed[2], motion="fixed"),
        TOP_WALL: dict(name=third[0], d=third[1], m=third[2], motion=third[3]),
    }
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

    def with_stage(self) -> "Configuration":
        """The same configuration and one more atom, the stage (type 4): at rest where the top
        wall's centre of mass starts, so that a spring between the two starts unstretched."""
        def more(a, value):
            return np.concatenate([a, np.asarray([value], dtype=a.dtype)])
        return Configuration(box=self.box, type=more(self.type, STAGE), diameter=more(self.diameter, model.D),
                             x=np.vstack([self.x, [self.info["x_top0"], self.info["y_top0"]]]),
                             v=np.vstack([self.v, [0.0, 0.0]]), omega=more(self.omega, 0.0), info=self.info,
                             n_types=max(STAGE, self.n_types))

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
        lines += [f"{i} {t} {f(d)} 1.0 {f(x)} {f(y)} 0.0" for i, t, d, (x, y) in zip(ids, self.type, self.diameter, self.x)]
        lines += ["", "Velocities", ""]
        lines += [f"{i} {f(vx)} {f(vy)} 0.0 0.0 0.0 {f(w)}" for i, (vx, vy), w in zip(ids, self.v, self.omega)]
        path.write_text("\n".join(lines) + "\n")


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


def cell(p, top: bool) -> Configuration:
    """Bottom wall centres on y = 0 (as in Fig. 4); the grains as a perfect triangular array
    commensurate with L (the static assembly of monodisperse disks); a row of top-wall grains
    just above when ``top``. ``p`` has the fields of ``params.Walls``.

    The array matters: a jittered, polycrystalline start let the whole crystal slide over the
    d_w = 2 bottom wall (V_x = 0.8 at U = 10, measured), while this one stays static. The
    deck settles it under the load before shearing; random velocities seed the chaos.
    """
    rng = np.random.default_rng(p.seed)
    bottom, bottom_d = wall_row(p, 0)
    n_w = len(bottom)
    # each grain's size class, from its own stream: the monodisperse start is the same as ever
    sizes = np.asarray(p.grain_sizes)
    size_class = (np.random.default_rng([p.seed, 2]).choice(len(sizes), p.N, p=p.size_weights)
                  if len(sizes) > 1 else np.zeros(p.N, int))
    d_max = sizes.max()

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
